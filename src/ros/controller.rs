//! Where the node's PD targets come from: a trained policy ([`PolicyController`], parameter `policy`)
//! or, without one, [`ReferencePose`]: the reference frame's own hinge angles as PD targets, which
//! `/duet/status` reports as controller `reference-pose`.

use std::path::Path;

use crate::error::Result;
use crate::humanoid::{Humanoid, NUM_DOFS};
use crate::motion::fk::Skeleton;
use crate::motion::library::{RefFrame, RootAndLocal};
use crate::policy::Policy;
use crate::sim::{Character, Pose3d, World};
use crate::task::env::SOLO_OFFSET;
use crate::task::{action_to_targets, observe, RewardConfig, TaskConfig, OBS_DIM};
use crate::train_config::load_policy;

/// What a controller says about one character besides its targets (mirrored in `/duet/status`).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Routing {
    /// Predicted tracking reward of each expert (empty without a gating network).
    pub expert_predicted_reward: Vec<f64>,
    /// Expert the character was routed through; -1 when no policy chose it.
    pub routed_expert: i32,
}

/// Makes the 69 PD targets of one character from the simulated state and the reference frame (with
/// velocities and hinge angles, as the task defines it).
pub trait Controller: Send {
    /// Shown in `/duet/status` (`controller`).
    fn name(&self) -> &str;
    /// Fills `targets` (hinge angles, rad) for `character` and says how it routed.
    fn targets(&mut self, world: &World, character: Character, goal: &RefFrame, targets: &mut [f64; NUM_DOFS]) -> Routing;
    /// Reward settings for the tracking reward in `/duet/status` (a policy's own; defaults otherwise).
    fn reward_config(&self) -> RewardConfig {
        RewardConfig::default()
    }
    /// Mean body distance above which a character counts as fallen and is reset: a policy's own
    /// `task.termination_distance` (what ended its training episodes), the task's default otherwise.
    fn fall_distance(&self) -> f64 {
        TaskConfig::default().termination_distance
    }
    /// The control rate the controller was made for (a policy's training rate); `None`: any.
    fn control_hz(&self) -> Option<f64> {
        None
    }
}

/// PD targets = the reference pose's hinge angles (no learned correction; the characters will not keep
/// their balance for long, which is why the node resets a character that falls).
#[derive(Default)]
pub struct ReferencePose;

impl Controller for ReferencePose {
    fn name(&self) -> &str {
        "reference-pose"
    }

    fn targets(&mut self, _world: &World, _character: Character, goal: &RefFrame, targets: &mut [f64; NUM_DOFS]) -> Routing {
        targets.copy_from_slice(&goal.hinge_angle);
        Routing { expert_predicted_reward: Vec::new(), routed_expert: -1 }
    }
}

/// A trained policy: the task's observation and action mapping (`task`), so the node runs what
/// `duet-train eval` scores.
pub struct PolicyController {
    policy: Policy,
    task: TaskConfig,
    /// The control rate it was trained at (its run.yaml), if recorded.
    control_hz: Option<f64>,
    label: String,
    obs: Vec<f32>,
    targets: Vec<f64>,
}

/// The control rate a policy directory was trained at (its run.yaml's `sim.control_hz`), if it says.
pub fn policy_control_hz(dir: &Path) -> Result<Option<f64>> {
    Ok(crate::train_config::RunRecord::load(dir)?.map(|r| r.sim.control_hz))
}

impl PolicyController {
    /// Loads a policy directory (policy.safetensors, policy.yaml, and run.yaml for the task settings);
    /// refused, naming the directory, when it was trained for another humanoid or observation layout.
    pub fn load(dir: &Path, humanoid: &Humanoid) -> Result<PolicyController> {
        let (policy, task) = load_policy(dir, humanoid)?;
        let control_hz = policy_control_hz(dir)?;
        let label = format!("policy {} ({})", dir.display(), policy.spec.arch.name());
        Ok(PolicyController { policy, task, control_hz, label, obs: vec![0.0; OBS_DIM], targets: vec![0.0; NUM_DOFS] })
    }
}

impl Controller for PolicyController {
    fn name(&self) -> &str {
        &self.label
    }

    fn targets(&mut self, world: &World, character: Character, goal: &RefFrame, targets: &mut [f64; NUM_DOFS]) -> Routing {
        // Training observes the partner only in two-person clips; single clips put the second
        // character SOLO_OFFSET away with no partner term. The node matches that by distance.
        let (own, other) = (world.state(character), world.state(character.partner()));
        let near = (own.body_pos[0] - other.body_pos[0]).norm() < 0.5 * SOLO_OFFSET;
        observe(own, goal, (self.task.partner_obs && near).then_some(other), &mut self.obs);
        match self.policy.act_with_routing(&self.obs) {
            Ok((action, routing)) => {
                action_to_targets(&action, goal, &self.task, &mut self.targets);
                targets.copy_from_slice(&self.targets);
                let r = &routing[0];
                Routing { expert_predicted_reward: r.predicted.clone(), routed_expert: r.expert as i32 }
            }
            Err(e) => {
                // A forward pass cannot fail on a loaded policy short of a bug; keep the node up on the
                // reference pose and say so.
                log::error!("{}: {e}; PD targets = reference pose this step", self.label);
                targets.copy_from_slice(&goal.hinge_angle);
                Routing { expert_predicted_reward: Vec::new(), routed_expert: -1 }
            }
        }
    }

    fn reward_config(&self) -> RewardConfig {
        self.task.reward.clone()
    }

    fn fall_distance(&self) -> f64 {
        self.task.termination_distance
    }

    fn control_hz(&self) -> Option<f64> {
        self.control_hz
    }
}

/// Root speed above which consecutive reference poses count as a jump, not motion, m/s (sprinting
/// humans reach ~10; mocap roots at 30 Hz rarely exceed 5).
const MAX_REFERENCE_SPEED: f64 = 12.0;

/// Reference frames from a stream of poses: FK, and velocities differenced from the previous pose of
/// the same character (zero on the first frame after a reset), the same quantities the motion library
/// gives the trainer.
pub struct ReferenceFrames {
    skeleton: Skeleton,
    /// Spacing of consecutive poses, s (the control period).
    dt: f64,
    previous: [Option<RootAndLocal>; 2],
}

impl ReferenceFrames {
    pub fn new(humanoid: &Humanoid, control_hz: f64) -> ReferenceFrames {
        ReferenceFrames { skeleton: Skeleton::new(humanoid), dt: 1.0 / control_hz, previous: [None, None] }
    }

    /// Forget the previous poses (the characters were teleported).
    pub fn reset(&mut self) {
        self.previous = [None, None];
    }

    pub fn next(&mut self, c: Character, pose: &Pose3d) -> RefFrame {
        let now = root_and_local(pose);
        let before = self.previous[c.index()].replace(now).unwrap_or(now);
        // A jump (a looping demo wrapping around, a new stream) is not motion: zero velocities there.
        let jumped = (now.0 - before.0).norm() > MAX_REFERENCE_SPEED * self.dt;
        let dt = if before == now || jumped { 0.0 } else { self.dt };
        RefFrame::from_poses(&self.skeleton, now, before, now, dt)
    }

    /// The frame of `pose` with velocities differenced forward to `next` (one period later), as the
    /// first frame of a playback; the history restarts at `pose`.
    pub fn start(&mut self, c: Character, pose: &Pose3d, next: &Pose3d) -> RefFrame {
        let (now, after) = (root_and_local(pose), root_and_local(next));
        self.previous[c.index()] = Some(now);
        let jumped = (after.0 - now.0).norm() > MAX_REFERENCE_SPEED * self.dt;
        RefFrame::from_poses(&self.skeleton, now, now, after, if jumped { 0.0 } else { self.dt })
    }
}

fn root_and_local(pose: &Pose3d) -> RootAndLocal {
    let mut local = pose.local_rot;
    local[0] = pose.root_rot;
    (pose.root_pos, local)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::humanoid::{hinge_rotation, BodyId};
    use crate::task::ObsLayout;
    use candle_core::Device;
    use nalgebra::Vector3;

    #[test]
    fn reference_pose_targets_reproduce_the_local_rotations() {
        let h = Humanoid::default_description();
        let world = World::new(&h, &crate::sim::SimConfig::default());
        let mut pose = Pose3d::rest(Vector3::new(0.0, 0.0, 1.0), 0.0);
        let knee = BodyId::from_name("L_Knee").unwrap();
        pose.local_rot[knee.0] = hinge_rotation([0.3, -0.2, 0.1]);
        let goal = ReferenceFrames::new(&h, 30.0).next(Character::A, &pose);
        let mut t = [0.0; NUM_DOFS];
        ReferencePose.targets(&world, Character::A, &goal, &mut t);
        let d = knee.dofs().unwrap();
        assert!((t[d[0].0] - 0.3).abs() < 1e-9 && (t[d[1].0] + 0.2).abs() < 1e-9 && (t[d[2].0] - 0.1).abs() < 1e-9);
        assert_eq!(t.iter().filter(|x| x.abs() > 1e-12).count(), 3);
    }

    /// A saved untrained policy (actor output ~0) loads, runs through the task's residual mapping (PD
    /// targets = reference hinge angles + a small correction), reports its expert, and a policy made
    /// for another humanoid is refused naming the directory.
    #[test]
    fn policy_controller_runs_a_saved_policy_as_a_residual_on_the_reference() {
        use crate::humanoid::NUM_DOFS;
        use crate::train_config::TrainConfig;
        let h = Humanoid::default_description();
        let dir = std::env::temp_dir().join(format!("duet-policy-controller-{}", std::process::id()));
        let cfg = TrainConfig::default();
        let spec = cfg.policy_spec(OBS_DIM, NUM_DOFS, &h.hash(), &ObsLayout::hash());
        Policy::new(spec.clone(), 3, &Device::Cpu).unwrap().save_dir(&dir).unwrap();
        let mut ctl = PolicyController::load(&dir, &h).unwrap();
        let mut frames = ReferenceFrames::new(&h, 30.0);
        assert!(ctl.name().contains("mlp"), "{}", ctl.name());

        let world = World::new(&h, &crate::sim::SimConfig::default());
        let s = world.state(Character::A);
        let mut reference = Pose3d::rest(s.body_pos[0].coords, 0.0);
        reference.local_rot[BodyId::from_name("L_Knee").unwrap().0] = hinge_rotation([0.4, 0.0, 0.0]);
        let (mut policy_t, mut ref_t) = ([0.0; NUM_DOFS], [0.0; NUM_DOFS]);
        for _ in 0..2 {
            let goal = frames.next(Character::A, &reference);
            let r = ctl.targets(&world, Character::A, &goal, &mut policy_t);
            assert_eq!((r.routed_expert, r.expert_predicted_reward.len()), (0, 0));
        }
        ReferencePose.targets(&world, Character::A, &frames.next(Character::A, &reference), &mut ref_t);
        let max_dev = policy_t.iter().zip(&ref_t).map(|(p, r)| (p - r).abs()).fold(0.0, f64::max);
        assert!(policy_t.iter().all(|x| x.is_finite()) && max_dev < 0.2, "residual on the reference: max deviation {max_dev}");
        assert!(max_dev > 0.0, "the policy's output is added");

        let other = crate::policy::PolicySpec { humanoid_hash: "another-body".into(), ..spec };
        Policy::new(other, 3, &Device::Cpu).unwrap().save_dir(&dir).unwrap();
        let e = PolicyController::load(&dir, &h).err().expect("refused").to_string();
        assert!(e.contains("humanoid") || e.contains(&dir.display().to_string()), "{e}");
        std::fs::remove_dir_all(&dir).ok();
    }
}
