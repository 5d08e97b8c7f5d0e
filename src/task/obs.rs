//! The observation of one character (one row of the policy batch), in its own heading frame: the
//! frame at its pelvis, rotated by the pelvis's yaw only (so the observation does not depend on where
//! the pair stands or which way it faces).
//!
//! | block | size | content |
//! |---|---|---|
//! | `root_height` | 1 | pelvis height above the ground, m |
//! | `body_pos` | 69 | bodies 1..23 relative to the pelvis |
//! | `body_vel` | 72 | linear velocities of the 24 bodies |
//! | `goal_dpos` | 72 | reference minus simulated body positions (next reference frame) |
//! | `goal_drot` | 144 | rotation difference R_ref R_sim^T per body, first two matrix columns (6D) |
//! | `goal_dvel` | 72 | reference minus simulated linear velocities |
//! | `goal_dangvel` | 72 | reference minus simulated angular velocities |
//! | `goal_joint_pos` | 69 | reference hinge angles, rad |
//! | `goal_joint_vel` | 69 | reference hinge velocities, rad/s |
//! | `partner_pos` | 72 | the partner's bodies relative to own pelvis (zeros if off or alone) |
//! | `partner_vel` | 72 | the partner's body velocities (zeros if off or alone) |
//!
//! 784 floats. The layout's hash is stored with every policy so the node refuses a policy trained on
//! another observation.

use nalgebra::{Matrix3, UnitQuaternion, Vector3};

use crate::humanoid::{fnv1a, NUM_BODIES, NUM_DOFS};
use crate::motion::library::RefFrame;
use crate::sim::CharacterState;

/// The blocks in order, with their sizes.
pub const BLOCKS: [(&str, usize); 11] = [
    ("root_height", 1),
    ("body_pos", 3 * (NUM_BODIES - 1)),
    ("body_vel", 3 * NUM_BODIES),
    ("goal_dpos", 3 * NUM_BODIES),
    ("goal_drot", 6 * NUM_BODIES),
    ("goal_dvel", 3 * NUM_BODIES),
    ("goal_dangvel", 3 * NUM_BODIES),
    ("goal_joint_pos", NUM_DOFS),
    ("goal_joint_vel", NUM_DOFS),
    ("partner_pos", 3 * NUM_BODIES),
    ("partner_vel", 3 * NUM_BODIES),
];

pub const OBS_DIM: usize = 784;

/// Names and offsets of the observation's blocks.
pub struct ObsLayout;

impl ObsLayout {
    /// Offset and size of a block.
    pub fn block(name: &str) -> Option<(usize, usize)> {
        let mut offset = 0;
        for (n, size) in BLOCKS {
            if n == name {
                return Some((offset, size));
            }
            offset += size;
        }
        None
    }

    /// Hash of the layout (block names and sizes), stored with policies.
    pub fn hash() -> String {
        let text: String = BLOCKS.iter().map(|(n, s)| format!("{n}:{s};")).collect();
        format!("{:016x}", fnv1a(text.as_bytes()))
    }
}

/// The heading frame's rotation: the yaw of the pelvis.
pub fn heading(root_rot: &UnitQuaternion<f64>) -> UnitQuaternion<f64> {
    let forward = root_rot * Vector3::x();
    UnitQuaternion::from_axis_angle(&Vector3::z_axis(), forward.y.atan2(forward.x))
}

/// Write the observation of `own` tracking `goal` (the next reference frame), with `partner` the other
/// character's state (or `None`), into `out` (length [`OBS_DIM`]).
pub fn observe(
    own: &CharacterState,
    goal: &RefFrame,
    partner: Option<&CharacterState>,
    out: &mut [f32],
) {
    assert_eq!(out.len(), OBS_DIM, "observation buffer");
    let inv = heading(&own.body_rot[0]).inverse();
    let root = own.body_pos[0];
    let mut w = Writer { out, i: 0 };
    w.push(root.z);
    for j in 1..NUM_BODIES {
        w.vec(inv * (own.body_pos[j] - root));
    }
    for j in 0..NUM_BODIES {
        w.vec(inv * own.body_linvel[j]);
    }
    for j in 0..NUM_BODIES {
        w.vec(inv * (goal.body_pos[j] - own.body_pos[j]));
    }
    let h: Matrix3<f64> = inv.to_rotation_matrix().into_inner();
    for j in 0..NUM_BODIES {
        let diff = (goal.body_rot[j] * own.body_rot[j].inverse())
            .to_rotation_matrix()
            .into_inner();
        let local = h * diff * h.transpose();
        w.vec(local.column(0).into());
        w.vec(local.column(1).into());
    }
    for j in 0..NUM_BODIES {
        w.vec(inv * (goal.body_linvel[j] - own.body_linvel[j]));
    }
    for j in 0..NUM_BODIES {
        w.vec(inv * (goal.body_angvel[j] - own.body_angvel[j]));
    }
    for d in 0..NUM_DOFS {
        w.push(goal.hinge_angle[d]);
    }
    for d in 0..NUM_DOFS {
        w.push(goal.hinge_vel[d]);
    }
    match partner {
        Some(p) => {
            for j in 0..NUM_BODIES {
                w.vec(inv * (p.body_pos[j] - root));
            }
            for j in 0..NUM_BODIES {
                w.vec(inv * p.body_linvel[j]);
            }
        }
        None => {
            for _ in 0..6 * NUM_BODIES {
                w.push(0.0);
            }
        }
    }
    debug_assert_eq!(w.i, OBS_DIM);
}

struct Writer<'a> {
    out: &'a mut [f32],
    i: usize,
}

impl Writer<'_> {
    fn push(&mut self, v: f64) {
        self.out[self.i] = v as f32;
        self.i += 1;
    }

    fn vec(&mut self, v: Vector3<f64>) {
        self.push(v.x);
        self.push(v.y);
        self.push(v.z);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn blocks_add_up_to_the_dimension() {
        assert_eq!(BLOCKS.iter().map(|b| b.1).sum::<usize>(), OBS_DIM);
        assert_eq!(
            ObsLayout::block("goal_joint_pos"),
            Some((1 + 69 + 72 + 72 + 144 + 72 + 72, 69))
        );
    }
}
