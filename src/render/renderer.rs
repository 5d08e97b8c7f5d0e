//! Drawing one [`Frame`]: ray-cast ground with grid and blob shadows, shaded solid characters, the
//! translucent reference ghost, then (at output resolution) contacts and the caption.
//!
//! The renderer owns its meshes and scratch layers and reuses them every frame (nothing is allocated
//! per frame once the first frame is drawn).

use nalgebra::{Point3, Vector3};

use super::camera::{Camera, NEAR};
use super::font;
use super::mesh::Mesh;
use super::raster::{linear, Image, Layer, ScreenVertex};
use super::scene::{BodyPoses, Frame};
use crate::error::{Error, Result};
use crate::humanoid::{Humanoid, NUM_BODIES};

/// Character colours (sRGB): `a` blue, `b` orange; any other name grey-green.
pub const COLOUR_A: [u8; 3] = [60, 120, 230];
pub const COLOUR_B: [u8; 3] = [240, 120, 40];
const COLOUR_OTHER: [u8; 3] = [120, 160, 120];
/// The reference ghost: a pale surface at this opacity over whatever lies behind it.
const GHOST_COLOUR: [u8; 3] = [235, 240, 255];
const GHOST_ALPHA: f32 = 0.45;
/// A ghost surface this close behind a solid one (m) still shows, so a perfectly tracked body is tinted
/// rather than hiding its reference.
const GHOST_DEPTH_SLACK: f32 = 0.03;
/// Thrown balls: green, so they are never mistaken for either character.
const OBJECT_COLOUR: [u8; 3] = [90, 170, 90];
/// Coverage tag of thrown objects (characters are 1, 2, ...).
pub const OBJECT_TAG: u8 = 255;
const GROUND: [u8; 3] = [196, 196, 192];
const GRID: [u8; 3] = [120, 120, 118];
const SKY_HORIZON: [u8; 3] = [226, 228, 232];
const SKY_TOP: [u8; 3] = [182, 188, 198];
pub const CONTACT: [u8; 3] = [220, 30, 40];
const CAPTION_BAND: [u8; 3] = [20, 22, 30];
const CAPTION_TEXT: [u8; 3] = [245, 245, 245];
/// Grid spacing (m), every second line drawn darker.
const GRID_SPACING: f64 = 0.5;
/// Force arrows: metres of arrow per newton, and the longest arrow drawn (m).
const ARROW_M_PER_N: f64 = 0.002;
const ARROW_MAX_M: f64 = 0.6;

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RenderOptions {
    /// Output size in pixels.
    pub width: usize,
    pub height: usize,
    /// Internal resolution factor for anti-aliasing (1 = none; 2 = 4 samples per pixel).
    pub supersample: usize,
}

impl Default for RenderOptions {
    fn default() -> RenderOptions {
        // 640 x 400 keeps a two-person scene and a readable caption; 2x supersampling smooths edges and
        // still renders 300 frames well under their 10 s (docs/render.md has the figure).
        RenderOptions {
            width: 640,
            height: 400,
            supersample: 2,
        }
    }
}

impl RenderOptions {
    pub fn validate(&self) -> Result<()> {
        let bad = |field: &str, msg: String| Error::Invalid {
            file: "render options".into(),
            field: field.into(),
            msg,
        };
        if !(64..=4096).contains(&self.width) {
            return Err(bad(
                "width",
                format!("must be 64..=4096 pixels, got {}", self.width),
            ));
        }
        if !(64..=4096).contains(&self.height) {
            return Err(bad(
                "height",
                format!("must be 64..=4096 pixels, got {}", self.height),
            ));
        }
        if !(1..=4).contains(&self.supersample) {
            return Err(bad(
                "supersample",
                format!("must be 1..=4, got {}", self.supersample),
            ));
        }
        Ok(())
    }

    /// Font scale of the caption: 2 from 400 px wide, else 1.
    pub fn font_scale(&self) -> usize {
        if self.width >= 400 {
            2
        } else {
            1
        }
    }

    /// Height of the caption band holding `lines` lines of text.
    pub fn caption_height(&self, lines: usize) -> usize {
        let s = self.font_scale();
        2 * CAPTION_PAD * s + lines * line_height(s)
    }
}

const CAPTION_PAD: usize = 3;

fn line_height(scale: usize) -> usize {
    (font::GLYPH_H + 3) * scale
}

/// The colour a character is drawn in.
pub fn character_colour(name: &str) -> [u8; 3] {
    match name {
        "a" => COLOUR_A,
        "b" => COLOUR_B,
        _ => COLOUR_OTHER,
    }
}

pub struct Renderer {
    opts: RenderOptions,
    meshes: Vec<Mesh>,
    /// A unit sphere for thrown objects.
    ball: Mesh,
    solid: Layer,
    ghost: Layer,
    image: Image,
    scratch: Vec<ScreenVertex>,
    scratch_world: Vec<Point3<f32>>,
    ground: GroundCache,
    /// Blob-shadow darkening per output pixel (1 = none).
    shadow: Vec<f32>,
    /// Whether the ghost layer holds anything from the last frame.
    ghost_drawn: bool,
}

impl Renderer {
    pub fn new(humanoid: &Humanoid, opts: RenderOptions) -> Result<Renderer> {
        opts.validate()?;
        let (w, h) = (
            opts.width * opts.supersample,
            opts.height * opts.supersample,
        );
        Ok(Renderer {
            opts,
            meshes: Mesh::for_humanoid(humanoid),
            ball: {
                let mut m = Mesh::default();
                m.add_shape(&crate::humanoid::Shape::Sphere {
                    center: [0.0; 3],
                    radius: 1.0,
                });
                m
            },
            solid: Layer::new(w, h),
            ghost: Layer::new(w, h),
            image: Image::new(opts.width, opts.height, [0; 3]),
            scratch: Vec::new(),
            scratch_world: Vec::new(),
            ground: GroundCache::default(),
            shadow: vec![1.0; opts.width * opts.height],
            ghost_drawn: false,
        })
    }

    pub fn options(&self) -> &RenderOptions {
        &self.opts
    }

    /// Draw `frame` as seen by `camera` (made for the output size) and return the picture.
    pub fn render(&mut self, frame: &Frame, camera: &Camera) -> Result<&Image> {
        if (camera.width, camera.height) != (self.opts.width, self.opts.height) {
            return Err(Error::setup(
                "camera",
                format!(
                    "made for {}x{} but the renderer draws {}x{}",
                    camera.width, camera.height, self.opts.width, self.opts.height
                ),
            ));
        }
        for c in frame.characters.iter().chain(&frame.ghosts) {
            c.validate(&frame.caption.clip)?;
        }
        let hi = camera.scaled(self.opts.supersample);
        let shadow_casters = if frame.characters.is_empty() {
            &frame.ghosts
        } else {
            &frame.characters
        };
        self.ground.factor = self.opts.supersample;
        self.ground.update(&hi);
        // Bodies are depth-tested against the ground; its colours join in `resolve`.
        self.solid.inv_z.copy_from_slice(&self.ground.inv_z);
        self.solid.tag.fill(0);
        blob_shadows(
            &mut self.shadow,
            &self.ground,
            &hi,
            self.opts.supersample,
            shadow_casters,
        );
        for (k, c) in frame.characters.iter().enumerate() {
            let base = linear(character_colour(&c.name));
            self.draw_character(c, &hi, base, tag(k), false);
        }
        for ball in &frame.objects {
            let pose = (
                [nalgebra::Matrix3::identity() * ball.radius as f32],
                [ball.center.coords.cast::<f32>()],
            );
            self.draw_mesh(
                MeshRef::Ball,
                &pose.0,
                &pose.1,
                &hi,
                linear(OBJECT_COLOUR),
                OBJECT_TAG,
                false,
            );
        }
        if self.ghost_drawn || !frame.ghosts.is_empty() {
            self.ghost.clear();
        }
        for (k, g) in frame.ghosts.iter().enumerate() {
            self.draw_character(g, &hi, linear(GHOST_COLOUR), tag(k), true);
        }
        self.ghost_drawn = !frame.ghosts.is_empty();
        resolve(
            &self.solid,
            self.ghost_drawn.then_some(&self.ghost),
            &self.ground,
            &self.shadow,
            self.opts.supersample,
            &mut self.image,
        );
        draw_contacts(&mut self.image, frame, camera);
        draw_caption(&mut self.image, frame, &self.opts);
        Ok(&self.image)
    }

    /// What the last [`Renderer::render`] drew at each output pixel (row-major): 0 for ground, sky or
    /// nothing, `k + 1` for the frame's `k`-th solid character (or, with `ghosts`, its `k`-th ghost,
    /// whether or not a solid body hides it). A pixel counts when at least half its samples agree.
    pub fn coverage(&self, ghosts: bool) -> Vec<u8> {
        let layer = if ghosts { &self.ghost } else { &self.solid };
        layer.majority_tags(self.opts.supersample)
    }

    fn draw_character(
        &mut self,
        c: &BodyPoses,
        cam: &Camera,
        base: [f32; 3],
        tag: u8,
        ghost: bool,
    ) {
        let rot: [nalgebra::Matrix3<f32>; NUM_BODIES] =
            std::array::from_fn(|b| c.rot[b].to_rotation_matrix().matrix().cast::<f32>());
        let pos: [Vector3<f32>; NUM_BODIES] =
            std::array::from_fn(|b| c.pos[b].coords.cast::<f32>());
        self.draw_mesh(MeshRef::Bodies, &rot, &pos, cam, base, tag, ghost);
    }

    /// Draw the body meshes (one transform per body) or the ball (one transform) into the solid or
    /// the ghost layer. `transform` is linear (rotation, or rotation times scale for the ball).
    #[allow(clippy::too_many_arguments)]
    fn draw_mesh(
        &mut self,
        which: MeshRef,
        transform: &[nalgebra::Matrix3<f32>],
        offset: &[Vector3<f32>],
        cam: &Camera,
        base: [f32; 3],
        tag: u8,
        ghost: bool,
    ) {
        let target = if ghost {
            &mut self.ghost
        } else {
            &mut self.solid
        };
        let eye = cam.eye.cast::<f32>();
        let fwd = cam.forward.cast::<f32>();
        let (right, up) = (cam.right.cast::<f32>(), cam.up.cast::<f32>());
        // Key light from above, left and behind the camera; the view direction for the highlight.
        let light = (up * 0.7 - fwd * 0.5 - right * 0.5).normalize();
        let view = -fwd;
        let half = (light + view).normalize();
        let shade = move |n: [f32; 3]| -> [f32; 3] {
            let n = Vector3::new(n[0], n[1], n[2]);
            let n = n / n.norm().max(1e-12);
            let diffuse = n.dot(&light).max(0.0);
            let ambient = 0.22 + 0.12 * (0.5 + 0.5 * n.z);
            let spec = n.dot(&half).max(0.0).powi(32) * 0.25;
            let k = ambient + 0.78 * diffuse;
            [base[0] * k + spec, base[1] * k + spec, base[2] * k + spec]
        };
        for (b, (m, pos)) in transform.iter().zip(offset).enumerate() {
            let mesh = match which {
                MeshRef::Bodies => &self.meshes[b],
                MeshRef::Ball => &self.ball,
            };
            // Normals go through the inverse transpose; for rotation times uniform scale that is the
            // rotation itself up to scale, which normalisation in `shade` removes.
            self.scratch.clear();
            self.scratch_world.clear();
            for (p, n) in mesh.positions.iter().zip(&mesh.normals) {
                let w = m * p.coords + pos;
                let nw = m * n;
                let q = w - eye.coords;
                let z = q.dot(&fwd);
                let sv = if z < NEAR as f32 {
                    ScreenVertex {
                        inv_z: -1.0,
                        ..Default::default()
                    }
                } else {
                    let iz = 1.0 / z;
                    ScreenVertex {
                        x: cam.cx as f32 + cam.focal as f32 * q.dot(&right) * iz,
                        y: cam.cy as f32 - cam.focal as f32 * q.dot(&up) * iz,
                        inv_z: iz,
                        n_over_z: [nw.x * iz, nw.y * iz, nw.z * iz],
                    }
                };
                self.scratch.push(sv);
                self.scratch_world.push(Point3::from(w));
            }
            for t in &mesh.triangles {
                let v = [
                    self.scratch[t[0] as usize],
                    self.scratch[t[1] as usize],
                    self.scratch[t[2] as usize],
                ];
                if v.iter().any(|v| v.inv_z < 0.0) {
                    continue; // crosses the near plane: the camera is inside the scene there
                }
                // Back faces (outward normal pointing away from the eye) are hidden on closed shapes.
                let n = m
                    * (mesh.normals[t[0] as usize]
                        + mesh.normals[t[1] as usize]
                        + mesh.normals[t[2] as usize]);
                let to_eye = eye - self.scratch_world[t[0] as usize];
                if n.dot(&to_eye) < -0.25 * n.norm() * to_eye.norm() {
                    continue;
                }
                target.triangle(v, tag, &shade);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::fit_line;

    #[test]
    fn long_clip_names_give_way_in_the_middle() {
        assert_eq!(fit_line("walk  t = 1.00 s", 30), "walk  t = 1.00 s");
        let line = "cmu_18_01_19_01_handshake  t = 0.50 s";
        let short = fit_line(line, 30);
        assert_eq!(short.chars().count(), 30);
        assert!(
            short.starts_with("cmu_18_0")
                && short.contains("..")
                && short.ends_with("shake  t = 0.50 s"),
            "{short}"
        );
    }
}

#[derive(Clone, Copy)]
enum MeshRef {
    Bodies,
    Ball,
}

/// The coverage tag of the `k`-th character of a frame.
fn tag(k: usize) -> u8 {
    (k + 1).min(255) as u8
}

/// The ground and sky as one camera sees them: depth per sample (bodies are depth-tested against it),
/// colour per output pixel (the grid is anti-aliased analytically from each pixel's footprint, so it needs
/// no supersampling). What depends only on the camera's orientation, lens and height is kept while those
/// stay; the colours while the camera does not move at all (fixed rigs draw the ground once per clip;
/// `follow` only slides, so it redoes the grid lines alone).
#[derive(Default)]
struct GroundCache {
    /// The camera the geometry was made for (its eye's x and y do not matter) and the one the colours were.
    geometry_of: Option<Camera>,
    colour_of: Option<Camera>,
    /// Samples per output pixel along each axis.
    factor: usize,
    /// Per sample: inverse depth of the ground (0 for sky).
    inv_z: Vec<f32>,
    /// Per output pixel: ground point minus eye (x, y), footprint on the ground (m; NaN for sky), haze,
    /// linear colour, and the ground point (x, y).
    offset: Vec<[f32; 2]>,
    footprint: Vec<f32>,
    fog: Vec<f32>,
    colour: Vec<[f32; 3]>,
    xy: Vec<[f32; 2]>,
}

impl GroundCache {
    /// `cam` is the supersampled camera.
    fn update(&mut self, cam: &Camera) {
        if self.colour_of == Some(*cam) {
            return;
        }
        let slid = |c: &Camera| Camera {
            eye: nalgebra::Point3::new(0.0, 0.0, c.eye.z),
            ..*c
        };
        let f = self.factor.max(1);
        let (w, h) = (cam.width, cam.height);
        let (ow, oh) = (w / f, h / f);
        let (sky_h, sky_t, ground, grid) = (
            linear(SKY_HORIZON),
            linear(SKY_TOP),
            linear(GROUND),
            linear(GRID),
        );
        let above = cam.eye.z > 0.0;
        if self.geometry_of.map(|c| slid(&c)) != Some(slid(cam)) {
            self.inv_z.resize(w * h, 0.0);
            for py in 0..h {
                for px in 0..w {
                    let d = cam.ray(px as f64 + 0.5, py as f64 + 0.5);
                    self.inv_z[py * w + px] = if above && d.z < -1e-6 * d.norm() {
                        (-d.z / cam.eye.z) as f32
                    } else {
                        0.0
                    };
                }
            }
            let n = ow * oh;
            self.offset.resize(n, [0.0; 2]);
            self.footprint.resize(n, 0.0);
            self.fog.resize(n, 0.0);
            self.colour.resize(n, [0.0; 3]);
            self.xy.resize(n, [f32::NAN; 2]);
            for py in 0..oh {
                for px in 0..ow {
                    let i = py * ow + px;
                    // The output pixel's centre, in supersampled pixel coordinates.
                    let d = cam.ray((px as f64 + 0.5) * f as f64, (py as f64 + 0.5) * f as f64);
                    let dn = d.norm();
                    if !above || d.z >= -1e-6 * dn {
                        let k = ((d.z / dn).clamp(0.0, 1.0) as f32).sqrt();
                        self.colour[i] = [0, 1, 2].map(|c| sky_h[c] + (sky_t[c] - sky_h[c]) * k);
                        self.footprint[i] = f32::NAN;
                        self.xy[i] = [f32::NAN; 2];
                        continue;
                    }
                    let t = -cam.eye.z / d.z; // camera depth, since d's forward component is 1
                    self.offset[i] = [(d.x * t) as f32, (d.y * t) as f32];
                    // Ground footprint of one output pixel (m), to anti-alias and fade the grid.
                    self.footprint[i] =
                        (t * dn * f as f64 / cam.focal / (-d.z / dn).max(0.15)) as f32;
                    // Haze towards the horizon: half way to the sky colour at 30 m.
                    self.fog[i] = (t / (t + 30.0)) as f32;
                }
            }
            self.geometry_of = Some(*cam);
        }
        let (ex, ey) = (cam.eye.x as f32, cam.eye.y as f32);
        let spacing = GRID_SPACING as f32;
        for i in 0..ow * oh {
            let fp = self.footprint[i];
            if fp.is_nan() {
                continue; // sky, coloured with the geometry
            }
            let (x, y) = (ex + self.offset[i][0], ey + self.offset[i][1]);
            let line = |v: f32, spacing: f32| -> f32 {
                let f = v / spacing;
                let dist = (f - round(f)).abs() * spacing;
                (0.5 + (0.008 + 0.5 * fp - dist) / fp).clamp(0.0, 1.0)
            };
            let fade = (1.5 - fp / (0.2 * spacing)).clamp(0.0, 1.0);
            let major = line(x, 2.0 * spacing).max(line(y, 2.0 * spacing));
            let minor = line(x, spacing).max(line(y, spacing));
            let ink = (0.45 * minor).max(0.85 * major) * fade;
            let fog = self.fog[i];
            let mut c = [0.0f32; 3];
            for k in 0..3 {
                let g = ground[k] + (grid[k] - ground[k]) * ink;
                c[k] = g + (sky_h[k] - g) * fog;
            }
            self.colour[i] = c;
            self.xy[i] = [x, y];
        }
        self.colour_of = Some(*cam);
    }
}

/// Nearest integer, by truncation (cheaper than `f32::round` in unoptimised builds).
fn round(f: f32) -> f32 {
    let t = (f + 0.5) as i64 as f32;
    if t > f + 0.5 {
        t - 1.0
    } else {
        t
    }
}

/// Soft blob shadows under each pelvis and ankle of `casters`, as darkening factors per output pixel,
/// visiting only the pixels each blob can reach.
fn blob_shadows(
    shadow: &mut [f32],
    ground: &GroundCache,
    cam: &Camera,
    factor: usize,
    casters: &[BodyPoses],
) {
    shadow.fill(1.0);
    let (w, h) = (cam.width / factor, cam.height / factor);
    for c in casters {
        for (body, radius) in [(0, 0.45), (3, 0.16), (7, 0.16)] {
            let p = c.pos[body];
            // Wider (and so fainter per area) the higher the body is above the ground.
            let r = radius * (1.0 + 0.3 * p.z.max(0.0));
            let corners = [(-r, -r), (-r, r), (r, -r), (r, r)]
                .map(|(dx, dy)| cam.project(&Point3::new(p.x + dx, p.y + dy, 0.0)));
            let (mut x0, mut y0, mut x1, mut y1) = (0usize, 0usize, w, h);
            if corners.iter().all(|c| c.is_some()) {
                let f = factor as f64;
                let xs = corners.map(|c| c.expect("checked")[0] / f);
                let ys = corners.map(|c| c.expect("checked")[1] / f);
                let clamp = |v: f64, hi: usize| v.clamp(0.0, hi as f64) as usize;
                x0 = clamp(xs.iter().cloned().fold(f64::INFINITY, f64::min).floor(), w);
                x1 = clamp(
                    xs.iter().cloned().fold(f64::NEG_INFINITY, f64::max).ceil() + 1.0,
                    w,
                );
                y0 = clamp(ys.iter().cloned().fold(f64::INFINITY, f64::min).floor(), h);
                y1 = clamp(
                    ys.iter().cloned().fold(f64::NEG_INFINITY, f64::max).ceil() + 1.0,
                    h,
                );
            }
            let (bx, by, inv_r2) = (p.x as f32, p.y as f32, (1.0 / (r * r)) as f32);
            for py in y0..y1 {
                for px in x0..x1 {
                    let [x, y] = ground.xy[py * w + px];
                    let q2 = ((x - bx) * (x - bx) + (y - by) * (y - by)) * inv_r2;
                    if q2 < 1.0 {
                        shadow[py * w + px] *= 1.0 - 0.35 * (1.0 - q2);
                    }
                }
            }
        }
    }
}

/// Each output pixel from its `factor` x `factor` samples: the solid layer where a body was drawn, else
/// the ground (shadowed); the ghost blended over at [`GHOST_ALPHA`] wherever it is in front of that, or
/// within [`GHOST_DEPTH_SLACK`] behind it; averaged in linear light, then to 8 bits.
fn resolve(
    solid: &Layer,
    ghost: Option<&Layer>,
    ground: &GroundCache,
    shadow: &[f32],
    factor: usize,
    out: &mut Image,
) {
    let (w, h) = (solid.width / factor, solid.height / factor);
    out.width = w;
    out.height = h;
    out.rgb.resize(w * h * 3, 0);
    let norm = 1.0 / (factor * factor) as f32;
    let table = super::raster::gamma_table();
    for y in 0..h {
        for x in 0..w {
            let sh = shadow[y * w + x];
            let o = 3 * (y * w + x);
            // Most pixels show only ground or sky: take them from the camera's cached average.
            let untouched = (0..factor).all(|sy| {
                let row = (y * factor + sy) * solid.width + x * factor;
                solid.tag[row..row + factor].iter().all(|t| *t == 0)
                    && ghost.is_none_or(|g| g.tag[row..row + factor].iter().all(|t| *t == 0))
            });
            let g = ground.colour[y * w + x];
            if untouched {
                for (dst, v) in out.rgb[o..o + 3].iter_mut().zip(g) {
                    *dst = super::raster::to_srgb(table, v * sh);
                }
                continue;
            }
            let mut sum = [0.0f32; 3];
            for sy in 0..factor {
                let row = (y * factor + sy) * solid.width + x * factor;
                for i in row..row + factor {
                    let mut c = if solid.tag[i] != 0 {
                        solid.colour[i]
                    } else {
                        [g[0] * sh, g[1] * sh, g[2] * sh]
                    };
                    if let Some(gl) = ghost {
                        let (g, s) = (gl.inv_z[i], solid.inv_z[i]);
                        if g > 0.0 && (s <= 0.0 || 1.0 / g <= 1.0 / s + GHOST_DEPTH_SLACK) {
                            let gc = gl.colour[i];
                            c = [0, 1, 2].map(|k| c[k] + (gc[k] - c[k]) * GHOST_ALPHA);
                        }
                    }
                    sum[0] += c[0];
                    sum[1] += c[1];
                    sum[2] += c[2];
                }
            }
            for (dst, v) in out.rgb[o..o + 3].iter_mut().zip(sum) {
                *dst = super::raster::to_srgb(table, v * norm);
            }
        }
    }
}

/// Contact points as red discs with a white rim, forces as red arrows (drawn over everything).
fn draw_contacts(img: &mut Image, frame: &Frame, cam: &Camera) {
    for c in &frame.contacts {
        let Some([x, y, _]) = cam.project(&c.point) else {
            continue;
        };
        let mag = c.force.norm();
        if mag > 1e-9 {
            let len = (mag * ARROW_M_PER_N).min(ARROW_MAX_M);
            let tip = c.point + c.force / mag * len;
            if let Some([tx, ty, _]) = cam.project(&tip) {
                img.line(x, y, tx, ty, 2.5, CONTACT);
                let (dx, dy) = (tx - x, ty - y);
                let l = (dx * dx + dy * dy).sqrt().max(1e-9);
                let (ux, uy) = (dx / l, dy / l);
                let head = 8.0f64.min(0.5 * l);
                for s in [-1.0, 1.0] {
                    let (hx, hy) = (
                        tx - head * (ux + s * 0.5 * uy),
                        ty - head * (uy - s * 0.5 * ux),
                    );
                    img.line(tx, ty, hx, hy, 2.5, CONTACT);
                }
            }
        }
        img.disc(x, y, 5.5, [255, 255, 255]);
        img.disc(x, y, 4.0, CONTACT);
    }
}

/// `line` shortened to `room` characters: the middle of its first word (the clip name) gives way to
/// `..`, so the start of the name and the figures after it stay readable.
fn fit_line(line: &str, room: usize) -> String {
    let n = line.chars().count();
    if n <= room {
        return line.to_string();
    }
    let name_len = line.find(' ').map_or(n, |i| line[..i].chars().count());
    let cut = n - room + 2; // characters to drop, plus room for `..`
    if name_len < cut + 4 {
        return line.chars().take(room).collect();
    }
    let keep_head = (name_len - cut) / 2;
    let tail_from = keep_head + cut;
    line.chars()
        .take(keep_head)
        .chain("..".chars())
        .chain(line.chars().skip(tail_from))
        .collect()
}

/// The caption band: clip and time, then per character a colour swatch, MPJPE and routed expert; and
/// a `ghost = reference` note when a ghost is drawn.
fn draw_caption(img: &mut Image, frame: &Frame, opts: &RenderOptions) {
    let lines = frame.caption.lines();
    let s = opts.font_scale();
    let band = opts.caption_height(lines.len());
    img.blend_rect(0, 0, img.width, band, CAPTION_BAND, 0.8);
    let pad = (CAPTION_PAD * s) as i64;
    let swatch = (font::GLYPH_H * s) as i64;
    let room = (img.width.saturating_sub(2 * pad as usize + s)) / (font::ADVANCE * s);
    for (k, line) in lines.iter().enumerate() {
        let line = &fit_line(line, if k == 0 { room } else { room.saturating_sub(3) });
        let y = pad + (k * line_height(s)) as i64 + s as i64;
        let mut x = pad + s as i64;
        if k > 0 {
            let name = &frame.caption.characters[k - 1].name;
            img.fill_rect(
                x,
                y - 1,
                swatch as usize,
                swatch as usize,
                character_colour(name),
            );
            x += swatch + 2 * s as i64;
        }
        font::draw_text(img, x, y, line, s, CAPTION_TEXT);
    }
    if !frame.ghosts.is_empty() {
        let note = "ghost = reference";
        let x = img.width as i64 - font::text_width(note, s) as i64 - pad;
        let y = img.height as i64 - (font::GLYPH_H * s) as i64 - pad;
        img.blend_rect(
            x - pad,
            y - pad,
            font::text_width(note, s) + 2 * pad as usize,
            (font::GLYPH_H * s) + 2 * pad as usize,
            CAPTION_BAND,
            0.6,
        );
        font::draw_text(img, x, y, note, s, CAPTION_TEXT);
    }
}
