//! Where the node's PD targets come from. A trained policy plugs in behind [`Controller`]; until one is
//! loaded the node uses [`ReferencePose`]: the reference frame's own hinge angles as PD targets, which
//! is what `/duet/status` reports as controller `reference-pose`.

use crate::humanoid::{hinge_angles, BodyId, NUM_DOFS};
use crate::sim::{Character, Pose3d, World};

/// What a controller says about one character besides its targets (mirrored in `/duet/status`).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Routing {
    /// Predicted tracking reward of each expert (empty without a gating network).
    pub expert_predicted_reward: Vec<f64>,
    /// Expert the character was routed through; -1 when no policy chose it.
    pub routed_expert: i32,
}

/// Makes the 69 PD targets of one character from the simulated state and the reference frame.
pub trait Controller: Send {
    /// Shown in `/duet/status` (`controller`).
    fn name(&self) -> &str;
    /// Fills `targets` (hinge angles, rad) for `character` and says how it routed.
    fn targets(&mut self, world: &World, character: Character, reference: &Pose3d, targets: &mut [f64; NUM_DOFS])
        -> Routing;
}

/// PD targets = the reference pose's hinge angles (no learned correction; the characters will not keep
/// their balance for long, which is why the node resets a character that falls).
#[derive(Default)]
pub struct ReferencePose;

impl Controller for ReferencePose {
    fn name(&self) -> &str {
        "reference-pose"
    }

    fn targets(&mut self, _world: &World, _character: Character, reference: &Pose3d, targets: &mut [f64; NUM_DOFS])
        -> Routing {
        reference_hinge_angles(reference, targets);
        Routing { expert_predicted_reward: Vec::new(), routed_expert: -1 }
    }
}

/// The 69 hinge angles of a pose's local rotations (intrinsic x-y-z, the simulation's convention).
pub fn reference_hinge_angles(pose: &Pose3d, out: &mut [f64; NUM_DOFS]) {
    for b in BodyId::all().skip(1) {
        let a = hinge_angles(&pose.local_rot[b.0]);
        let d = b.dofs().expect("non-root body has dofs");
        for k in 0..3 {
            out[d[k].0] = a[k];
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::humanoid::hinge_rotation;
    use nalgebra::Vector3;

    #[test]
    fn reference_pose_targets_reproduce_the_local_rotations() {
        let mut pose = Pose3d::rest(Vector3::new(0.0, 0.0, 1.0), 0.0);
        let knee = BodyId::from_name("L_Knee").unwrap();
        pose.local_rot[knee.0] = hinge_rotation([0.3, -0.2, 0.1]);
        let mut t = [0.0; NUM_DOFS];
        reference_hinge_angles(&pose, &mut t);
        let d = knee.dofs().unwrap();
        assert!((t[d[0].0] - 0.3).abs() < 1e-9 && (t[d[1].0] + 0.2).abs() < 1e-9 && (t[d[2].0] - 0.1).abs() < 1e-9);
        assert_eq!(t.iter().filter(|x| x.abs() > 1e-12).count(), 3);
    }
}
