//! Cameras: a pinhole camera with a look direction, and the three rigs the `--camera` flag names.
//!
//! - `side`: fixed, looking along +y (from the characters' right when `a` faces +x), so the line
//!   between two facing characters runs across the picture.
//! - `front`: fixed, looking along -x, at `a`'s front.
//! - `follow`: a three-quarter view from above that moves with the characters' mean pelvis each frame.
//!
//! Fixed rigs frame every body of every frame; `follow` keeps one distance (the largest any frame needs)
//! so the zoom does not pump.

use std::str::FromStr;

use nalgebra::{Point3, Vector3};

use super::scene::Frame;
use crate::error::{Error, Result};

/// Vertical field of view, degrees.
const FOV_Y_DEG: f64 = 40.0;
/// Space kept around the outermost joint: the largest shape radius plus a little air (m).
const BODY_MARGIN: f64 = 0.25;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum CameraKind {
    Side,
    Front,
    Follow,
}

impl CameraKind {
    pub const ALL: [CameraKind; 3] = [CameraKind::Side, CameraKind::Front, CameraKind::Follow];

    pub fn name(self) -> &'static str {
        match self {
            CameraKind::Side => "side",
            CameraKind::Front => "front",
            CameraKind::Follow => "follow",
        }
    }

    /// Unit look direction (world).
    fn forward(self) -> Vector3<f64> {
        match self {
            CameraKind::Side => Vector3::new(0.0, 1.0, -0.12),
            CameraKind::Front => Vector3::new(-1.0, 0.0, -0.12),
            CameraKind::Follow => Vector3::new(-0.45, 1.0, -0.35),
        }
        .normalize()
    }
}

impl FromStr for CameraKind {
    type Err = Error;
    fn from_str(s: &str) -> Result<CameraKind> {
        CameraKind::ALL
            .into_iter()
            .find(|k| k.name() == s)
            .ok_or_else(|| {
                Error::usage(
                    "--camera",
                    format!("unknown camera `{s}`; expected one of: side, front, follow"),
                )
            })
    }
}

/// A pinhole camera producing pixel coordinates in an image of `width` x `height`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Camera {
    pub eye: Point3<f64>,
    pub forward: Vector3<f64>,
    pub right: Vector3<f64>,
    pub up: Vector3<f64>,
    /// Focal length in pixels.
    pub focal: f64,
    /// Principal point in pixels.
    pub cx: f64,
    pub cy: f64,
    pub width: usize,
    pub height: usize,
}

/// Nearest depth drawn (m).
pub const NEAR: f64 = 0.05;

impl Camera {
    /// Pixel coordinates (x right, y down, pixel centres at +0.5) and camera depth of a world point, or
    /// `None` when it lies behind the near plane.
    pub fn project(&self, p: &Point3<f64>) -> Option<[f64; 3]> {
        let q = p - self.eye;
        let z = q.dot(&self.forward);
        if z < NEAR {
            return None;
        }
        Some([
            self.cx + self.focal * q.dot(&self.right) / z,
            self.cy - self.focal * q.dot(&self.up) / z,
            z,
        ])
    }

    /// The same camera for an image `factor` times larger in each direction.
    pub fn scaled(&self, factor: usize) -> Camera {
        let f = factor as f64;
        Camera {
            focal: self.focal * f,
            cx: self.cx * f,
            cy: self.cy * f,
            width: self.width * factor,
            height: self.height * factor,
            ..*self
        }
    }

    /// Unnormalised ray direction through pixel coordinates (x, y), scaled so its forward component is 1.
    pub fn ray(&self, x: f64, y: f64) -> Vector3<f64> {
        self.forward + self.right * ((x - self.cx) / self.focal)
            - self.up * ((y - self.cy) / self.focal)
    }
}

/// The camera of each frame of a clip, for one image size.
#[derive(Clone, Debug)]
pub struct CameraRig {
    kind: CameraKind,
    base: Camera,
    /// `follow` only: the target of each frame.
    targets: Vec<Point3<f64>>,
    distance: f64,
}

impl CameraRig {
    /// Fit a rig to `frames` for an image of `width` x `height` whose top `top_band` pixels hold the
    /// caption (the characters are framed in the rest).
    pub fn fit(
        kind: CameraKind,
        frames: &[Frame],
        width: usize,
        height: usize,
        top_band: usize,
    ) -> Result<CameraRig> {
        if frames.is_empty() {
            return Err(Error::motion(
                "camera",
                "cannot fit a camera to a clip with no frames",
            ));
        }
        let forward = kind.forward();
        let right = forward.cross(&Vector3::z()).normalize();
        let up = right.cross(&forward);
        let focal = (height as f64 / 2.0) / (FOV_Y_DEG.to_radians() / 2.0).tan();
        let band = top_band.min(height / 2) as f64;
        let (cx, cy) = (width as f64 / 2.0, band + (height as f64 - band) / 2.0);
        let (half_w, half_h) = (width as f64 / 2.0, (height as f64 - band) / 2.0);

        // Fixed rigs aim at the middle of everything; follow aims at each frame's mean pelvis, at the
        // clip's middle height.
        let (lo, hi) = bounds(frames.iter().flat_map(|f| f.body_positions()));
        let middle = Point3::from((lo.coords + hi.coords) / 2.0);
        let mid_z = (lo.z.min(0.0) + hi.z) / 2.0;
        let targets: Vec<Point3<f64>> = frames
            .iter()
            .map(|f| match kind {
                CameraKind::Follow => {
                    let pelvises: Vec<&Point3<f64>> = if f.characters.is_empty() {
                        f.ghosts.iter()
                    } else {
                        f.characters.iter()
                    }
                    .map(|c| &c.pos[0])
                    .collect();
                    match pelvises.len() {
                        0 => middle,
                        n => {
                            let mean = pelvises.iter().fold(Vector3::zeros(), |s, p| s + p.coords)
                                / n as f64;
                            Point3::new(mean.x, mean.y, mid_z)
                        }
                    }
                }
                _ => Point3::new(middle.x, middle.y, mid_z),
            })
            .collect();

        // Smallest distance at which every body (plus margin) of every frame falls inside the picture:
        // for a point at (x, y, z) in camera axes about the target, |x| f / (d + z) <= half width.
        let mut distance: f64 = 1.0;
        for (f, target) in frames.iter().zip(&targets) {
            // The ground below the target stays in view so the feet and the grid are framed.
            let ground = Point3::new(target.x, target.y, 0.0);
            for p in f.body_positions().chain(std::iter::once(&ground)) {
                let q = p - target;
                let (x, y, z) = (
                    q.dot(&right).abs() + BODY_MARGIN,
                    q.dot(&up).abs() + BODY_MARGIN,
                    q.dot(&forward),
                );
                distance = distance
                    .max(x * focal / half_w - z)
                    .max(y * focal / half_h - z);
            }
        }
        let base = Camera {
            eye: targets[0] - forward * distance,
            forward,
            right,
            up,
            focal,
            cx,
            cy,
            width,
            height,
        };
        Ok(CameraRig {
            kind,
            base,
            targets,
            distance,
        })
    }

    pub fn kind(&self) -> CameraKind {
        self.kind
    }

    /// The camera of frame `i` (clamped to the clip).
    pub fn camera(&self, i: usize) -> Camera {
        let target = self.targets[i.min(self.targets.len() - 1)];
        Camera {
            eye: target - self.base.forward * self.distance,
            ..self.base
        }
    }
}

fn bounds<'a>(points: impl Iterator<Item = &'a Point3<f64>>) -> (Point3<f64>, Point3<f64>) {
    let mut lo = Point3::new(f64::INFINITY, f64::INFINITY, f64::INFINITY);
    let mut hi = Point3::new(f64::NEG_INFINITY, f64::NEG_INFINITY, f64::NEG_INFINITY);
    let mut any = false;
    for p in points {
        any = true;
        for k in 0..3 {
            lo[k] = lo[k].min(p[k]);
            hi[k] = hi[k].max(p[k]);
        }
    }
    if any {
        (lo, hi)
    } else {
        (Point3::new(-1.0, -1.0, 0.0), Point3::new(1.0, 1.0, 1.8))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn unknown_camera_names_the_choices() {
        let err = "top".parse::<CameraKind>().unwrap_err().to_string();
        assert!(
            err.contains("unknown camera `top`") && err.contains("side, front, follow"),
            "{err}"
        );
        for k in CameraKind::ALL {
            assert_eq!(k.name().parse::<CameraKind>().unwrap(), k);
        }
    }

    #[test]
    fn projection_puts_the_target_at_the_principal_point() {
        let frames = vec![Frame::default()];
        let rig = CameraRig::fit(CameraKind::Side, &frames, 640, 400, 0).unwrap();
        let cam = rig.camera(0);
        let target = cam.eye + cam.forward * rig.distance;
        let [x, y, z] = cam.project(&target).unwrap();
        assert!(
            (x - 320.0).abs() < 1e-9 && (y - 200.0).abs() < 1e-9 && (z - rig.distance).abs() < 1e-9
        );
        // World +x is to the right and +z up in the side view.
        let [x2, y2, _] = cam
            .project(&(target + Vector3::new(0.1, 0.0, 0.1)))
            .unwrap();
        assert!(x2 > x && y2 < y);
        assert!(cam.project(&(cam.eye - cam.forward)).is_none());
    }
}
