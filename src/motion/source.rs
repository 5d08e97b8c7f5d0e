//! A source skeleton and its motion, already in our world axes (z-up, x-forward, y-left) and metres:
//! what every importer (BVH, DeepMimic, AMASS, InterHuman) produces and what retargeting consumes.
#![allow(clippy::neg_cmp_op_on_partial_ord)] // `!(x > 0.0)` on purpose: it also rejects NaN

use nalgebra::{Matrix3, Point3, Rotation3, UnitQuaternion, Vector3};

use crate::error::{Error, Result};

/// A source skeleton: joints in an order where each parent comes before its children.
#[derive(Clone, Debug, PartialEq)]
pub struct SourceSkeleton {
    pub names: Vec<String>,
    pub parents: Vec<Option<usize>>,
    /// Joint position relative to the parent joint with every rotation at identity, m, our axes.
    pub offsets: Vec<Vector3<f64>>,
    /// Where in the file each joint is declared (for error messages): a line number, or 0.
    pub decl_lines: Vec<usize>,
}

impl SourceSkeleton {
    pub fn index(&self, name: &str) -> Option<usize> {
        self.names.iter().position(|n| n == name)
    }

    pub fn len(&self) -> usize {
        self.names.len()
    }

    pub fn is_empty(&self) -> bool {
        self.names.is_empty()
    }
}

/// Frame-by-frame source motion. `local_rot[f][j]` is joint j's rotation relative to its parent (the
/// root's is its world rotation); `root_pos[f]` is the root joint's world position.
#[derive(Clone, Debug, PartialEq)]
pub struct SourceMotion {
    /// File the motion came from (for errors and metadata).
    pub file: String,
    pub skeleton: SourceSkeleton,
    /// Time stamp of each frame, s, strictly increasing.
    pub times: Vec<f64>,
    pub root_pos: Vec<Vector3<f64>>,
    pub local_rot: Vec<Vec<UnitQuaternion<f64>>>,
    /// Notes on what the importer did (dropped frames, assumed units), kept in the clip description.
    pub notes: Vec<String>,
}

impl SourceMotion {
    pub fn frames(&self) -> usize {
        self.times.len()
    }

    /// World joint positions and rotations of frame `f`.
    pub fn fk(&self, f: usize) -> (Vec<Point3<f64>>, Vec<UnitQuaternion<f64>>) {
        let sk = &self.skeleton;
        let mut pos = Vec::with_capacity(sk.len());
        let mut rot: Vec<UnitQuaternion<f64>> = Vec::with_capacity(sk.len());
        for j in 0..sk.len() {
            match sk.parents[j] {
                None => {
                    pos.push(Point3::from(self.root_pos[f]));
                    rot.push(self.local_rot[f][j]);
                }
                Some(p) => {
                    pos.push(pos[p] + rot[p] * sk.offsets[j]);
                    rot.push(rot[p] * self.local_rot[f][j]);
                }
            }
        }
        (pos, rot)
    }

    /// A frame holding no captured data: the root at the origin and every joint at identity. The cgspeed
    /// BVH conversion fills the frames of a take where the capture had nothing so (CMU 20_10.bvh, frames
    /// 1-13: all 96 channels 0); read as a pose, it stands the character at the origin with its feet
    /// 0.9 m under the floor, and lifting the take onto the floor then floats every real frame.
    pub fn is_empty_frame(&self, f: usize) -> bool {
        self.root_pos[f].norm() < 1e-9 && self.local_rot[f].iter().all(|q| q.angle() < 1e-9)
    }

    /// Keep frames `first..=last` only, their times starting at 0.
    pub fn keep_frames(&mut self, first: usize, last: usize) {
        self.root_pos.truncate(last + 1);
        self.local_rot.truncate(last + 1);
        self.root_pos.drain(..first);
        self.local_rot.drain(..first);
        let t0 = self.times[first];
        self.times = self.times[first..=last].iter().map(|t| t - t0).collect();
    }

    /// Check the motion is well formed: equal lengths, finite values, increasing times.
    pub fn validate(&self) -> Result<()> {
        let invalid = |field: String, msg: String| Error::Invalid {
            file: self.file.clone(),
            field,
            msg,
        };
        if self.times.len() < 2 {
            return Err(invalid(
                "frames".into(),
                format!("need at least 2 frames, got {}", self.times.len()),
            ));
        }
        if self.root_pos.len() != self.times.len() || self.local_rot.len() != self.times.len() {
            return Err(invalid("frames".into(), "inconsistent frame counts".into()));
        }
        for f in 1..self.times.len() {
            if !(self.times[f] > self.times[f - 1]) {
                return Err(invalid(
                    format!("frame {f}"),
                    "time stamps must increase".into(),
                ));
            }
        }
        for (f, p) in self.root_pos.iter().enumerate() {
            if !p.iter().all(|v| v.is_finite()) {
                return Err(invalid(
                    format!("frame {f} root position"),
                    "non-finite value".into(),
                ));
            }
        }
        for (f, rots) in self.local_rot.iter().enumerate() {
            if rots.len() != self.skeleton.len() {
                return Err(invalid(
                    format!("frame {f}"),
                    "wrong number of joint rotations".into(),
                ));
            }
            if let Some(j) = rots
                .iter()
                .position(|q| !q.coords.iter().all(|v| v.is_finite()))
            {
                return Err(invalid(
                    format!("frame {f} joint {}", self.skeleton.names[j]),
                    "non-finite rotation".into(),
                ));
            }
        }
        Ok(())
    }
}

/// An axis change: `ours = m * theirs` for vectors; rotations become `m r m^T`.
#[derive(Clone, Copy, Debug)]
pub struct AxisMap {
    q: UnitQuaternion<f64>,
}

impl AxisMap {
    /// Rows: our x, y, z as signed source axes. Must be a proper rotation.
    pub fn from_matrix(m: Matrix3<f64>) -> AxisMap {
        debug_assert!((m.determinant() - 1.0).abs() < 1e-9);
        AxisMap {
            q: UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(m)),
        }
    }

    /// y-up sources facing +z with +x on the character's left (BVH from CMU, SMPL's body frame):
    /// ours = (z, x, y).
    pub fn y_up_z_forward() -> AxisMap {
        AxisMap::from_matrix(Matrix3::new(0.0, 0.0, 1.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0))
    }

    /// y-up sources facing +x with +z on the character's right (DeepMimic): ours = (x, -z, y).
    pub fn y_up_x_forward() -> AxisMap {
        AxisMap::from_matrix(Matrix3::new(1.0, 0.0, 0.0, 0.0, 0.0, -1.0, 0.0, 1.0, 0.0))
    }

    pub fn identity() -> AxisMap {
        AxisMap {
            q: UnitQuaternion::identity(),
        }
    }

    pub fn vector(&self, v: Vector3<f64>) -> Vector3<f64> {
        self.q * v
    }

    pub fn rotation(&self, r: UnitQuaternion<f64>) -> UnitQuaternion<f64> {
        self.q * r * self.q.inverse()
    }

    pub fn quat(&self) -> UnitQuaternion<f64> {
        self.q
    }
}
