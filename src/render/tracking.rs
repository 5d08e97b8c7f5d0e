//! A trained policy as a [`Controller`]: the same observation, action mapping and reference frames as
//! training and evaluation (`task`), so a rendered rollout is what `eval` scores.

use std::path::Path;


use super::rollout::Controller;
use crate::error::Result;
use crate::humanoid::{Humanoid, NUM_DOFS};
use crate::motion::dataset::Split;
use crate::motion::library::MotionLibrary;
use crate::motion::Clip;
use crate::policy::Policy;
use crate::sim::{Character, World};
use crate::task::env::references;
use crate::task::{action_to_targets, observe, TaskConfig, OBS_DIM};
use crate::train_config::load_policy;
use crate::policy::config::Arch;

pub struct PolicyController {
    policy: Policy,
    /// The clip alone, for the reference frames (with velocities and hinge angles) the task needs.
    library: MotionLibrary,
    task: TaskConfig,
    fps: f64,
    pair: bool,
    obs: Vec<f32>,
    targets: Vec<f64>,
}

impl PolicyController {
    /// Load `dir` (refused when its humanoid or observation layout is not this run's) to track `clip`
    /// (`name` labels it) with the action mapping and partner switch of its run.yaml.
    pub fn load(dir: &Path, humanoid: &Humanoid, clip: Clip, name: &str) -> Result<PolicyController> {
        let (policy, task) = load_policy(dir, humanoid)?;
        let fps = clip.meta.fps;
        let pair = clip.is_pair();
        let mut library = MotionLibrary::new(humanoid);
        library.add(name, clip, Split::Test, Vec::new());
        Ok(PolicyController { policy, library, task, fps, pair, obs: vec![0.0; 2 * OBS_DIM], targets: vec![0.0; NUM_DOFS] })
    }
}

impl Controller for PolicyController {
    fn start_poses(&self) -> Option<Vec<crate::sim::Pose3d>> {
        Some(references(&self.library, 0, 0.0).iter().map(crate::motion::RefFrame::sim_pose).collect())
    }

    fn act(&mut self, world: &World, frame: usize, targets: &mut [[f64; NUM_DOFS]], experts: &mut [Option<usize>]) -> Result<()> {
        let goal = references(&self.library, 0, frame as f64 / self.fps);
        for c in Character::ALL {
            let partner = (self.pair && self.task.partner_obs).then(|| world.state(c.partner()));
            observe(world.state(c), &goal[c.index()], partner, &mut self.obs[c.index() * OBS_DIM..(c.index() + 1) * OBS_DIM]);
        }
        // Routing is shown for progressive experts only (the other architectures have one network).
        let (actions, routing) = self.policy.act_with_routing(&self.obs)?;
        let progressive = self.policy.spec.arch == Arch::Progressive;
        for c in 0..targets.len() {
            action_to_targets(&actions[c * NUM_DOFS..(c + 1) * NUM_DOFS], &goal[c], &self.task, &mut self.targets);
            targets[c].copy_from_slice(&self.targets);
            experts[c] = progressive.then(|| routing[c].expert);
        }
        Ok(())
    }
}
