//! DeepMimic motion files (JSON: `Loop` and `Frames`, each frame = duration, root position, root
//! quaternion, then the joints of the 15-link humanoid3d: quaternions (w, x, y, z) for spherical joints,
//! one angle about the joint's z axis for the knees and elbows). y-up, facing +x, metres.
//!
//! The joint offsets are those of DeepMimic's `data/characters/humanoid3d.txt` (MIT, X. B. Peng 2018),
//! written here as numbers so the importer needs no other file.
#![allow(clippy::neg_cmp_op_on_partial_ord)] // `!(x > 0.0)` on purpose: it also rejects NaN

use std::path::Path;

use nalgebra::{Quaternion, UnitQuaternion, Vector3};
use serde::Deserialize;

use crate::error::{Error, Result};
use crate::motion::source::{AxisMap, SourceMotion, SourceSkeleton};

/// humanoid3d joints: name, parent, offset (m, DeepMimic axes), degrees of freedom in a frame (4, 1, or 0).
const JOINTS: [(&str, Option<usize>, [f64; 3], usize); 15] = [
    ("root", None, [0.0, 0.0, 0.0], 0),
    ("chest", Some(0), [0.0, 0.236151, 0.0], 4),
    ("neck", Some(1), [0.0, 0.223894, 0.0], 4),
    ("right_hip", Some(0), [0.0, 0.0, 0.084887], 4),
    ("right_knee", Some(3), [0.0, -0.421546, 0.0], 1),
    ("right_ankle", Some(4), [0.0, -0.40987, 0.0], 4),
    ("right_shoulder", Some(1), [-0.02405, 0.2435, 0.18311], 4),
    ("right_elbow", Some(6), [0.0, -0.274788, 0.0], 1),
    ("right_wrist", Some(7), [0.0, -0.258947, 0.0], 0),
    ("left_hip", Some(0), [0.0, 0.0, -0.084887], 4),
    ("left_knee", Some(9), [0.0, -0.421546, 0.0], 1),
    ("left_ankle", Some(10), [0.0, -0.40987, 0.0], 4),
    ("left_shoulder", Some(1), [-0.02405, 0.2435, -0.18311], 4),
    ("left_elbow", Some(12), [0.0, -0.274788, 0.0], 1),
    ("left_wrist", Some(13), [0.0, -0.258947, 0.0], 0),
];

/// Values per frame: duration + root position (3) + root quaternion (4) + joint DoFs.
pub const FRAME_LEN: usize = 1 + 3 + 4 + 4 * 8 + 4;

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct MotionFile {
    #[serde(rename = "Loop")]
    looping: String,
    #[serde(rename = "Frames")]
    frames: Vec<Vec<f64>>,
    /// Joint lists for mirroring (in some clips); not needed here.
    #[serde(rename = "RightJoints", default)]
    _right_joints: Option<Vec<usize>>,
    #[serde(rename = "LeftJoints", default)]
    _left_joints: Option<Vec<usize>>,
}

fn quat(v: &[f64], file: &str, field: String) -> Result<UnitQuaternion<f64>> {
    let q = Quaternion::new(v[0], v[1], v[2], v[3]);
    if !(q.norm() > 0.5 && q.norm() < 1.5) {
        return Err(Error::Invalid {
            file: file.into(),
            field,
            msg: format!("not a unit quaternion (w, x, y, z) = {v:?}"),
        });
    }
    Ok(UnitQuaternion::new_normalize(q))
}

pub fn parse(text: &str, file: &str) -> Result<SourceMotion> {
    let mf: MotionFile = serde_json::from_str(text).map_err(|e| Error::Parse {
        file: file.into(),
        msg: format!("DeepMimic motion JSON: {e}"),
    })?;
    if mf.frames.len() < 2 {
        return Err(Error::Invalid {
            file: file.into(),
            field: "Frames".into(),
            msg: format!("need at least 2 frames, got {}", mf.frames.len()),
        });
    }
    let axes = AxisMap::y_up_x_forward();
    let skeleton = SourceSkeleton {
        names: JOINTS.iter().map(|j| j.0.to_string()).collect(),
        parents: JOINTS.iter().map(|j| j.1).collect(),
        offsets: JOINTS
            .iter()
            .map(|j| axes.vector(Vector3::from(j.2)))
            .collect(),
        decl_lines: vec![0; JOINTS.len()],
    };
    let (mut times, mut root_pos, mut local_rot) = (Vec::new(), Vec::new(), Vec::new());
    let mut t = 0.0;
    let last = mf.frames.len() - 1;
    for (i, row) in mf.frames.iter().enumerate() {
        let field = |what: &str| format!("Frames[{i}]{what}");
        if row.len() != FRAME_LEN {
            return Err(Error::Invalid {
                file: file.into(),
                field: field(""),
                msg: format!("{} values, expected {FRAME_LEN}", row.len()),
            });
        }
        if let Some(k) = row.iter().position(|v| !v.is_finite()) {
            return Err(Error::Invalid {
                file: file.into(),
                field: field(&format!("[{k}]")),
                msg: "non-finite value".into(),
            });
        }
        times.push(t);
        let dur = row[0];
        if i < last && !(dur > 0.0) {
            return Err(Error::Invalid {
                file: file.into(),
                field: field("[0]"),
                msg: format!("frame duration must be positive, got {dur}"),
            });
        }
        t += dur;
        root_pos.push(axes.vector(Vector3::new(row[1], row[2], row[3])));
        let mut rots = Vec::with_capacity(JOINTS.len());
        let mut k = 4;
        for (j, (name, _, _, dofs)) in JOINTS.iter().enumerate() {
            let q = match (j, dofs) {
                (0, _) => {
                    let q = quat(&row[4..8], file, field(" root rotation"))?;
                    k = 8;
                    q
                }
                (_, 4) => {
                    let q = quat(&row[k..k + 4], file, field(&format!(" joint {name}")))?;
                    k += 4;
                    q
                }
                (_, 1) => {
                    let q = UnitQuaternion::from_axis_angle(&Vector3::z_axis(), row[k]);
                    k += 1;
                    q
                }
                _ => UnitQuaternion::identity(),
            };
            rots.push(axes.rotation(q));
        }
        local_rot.push(rots);
    }
    let motion = SourceMotion {
        file: file.to_string(),
        skeleton,
        times,
        root_pos,
        local_rot,
        notes: vec![format!(
            "DeepMimic humanoid3d, Loop={}, y-up converted to z-up",
            mf.looping
        )],
    };
    motion.validate()?;
    Ok(motion)
}

pub fn load(path: &Path) -> Result<SourceMotion> {
    let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
    parse(&text, &path.display().to_string())
}
