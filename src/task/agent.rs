//! An agent: what chooses the characters' PD targets, with the task settings it was made for. Either a
//! trained policy (its observation, action mapping, termination distance and control rate from its own
//! run record) or none: the reference pose, every hinge's PD target the reference's own angle. The
//! render rollout and the node drive the characters through one, with the one step of [`super::step`].

use rand_chacha::ChaCha8Rng;

use super::step::{advance, track_step, Goals, Score};
use super::{TaskConfig, OBS_DIM};
use crate::humanoid::NUM_DOFS;
use crate::policy::config::Arch;
use crate::policy::Policy;
use crate::sim::{Character, World};
use crate::Result;

/// How the agent chose one character's targets (mirrored in the node's `/duet/status`, drawn in renders).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Routing {
    /// Predicted tracking reward of each expert (empty without a gating network).
    pub expert_predicted_reward: Vec<f64>,
    /// Expert the character was routed through; `None` when no policy chose its targets.
    pub routed_expert: Option<usize>,
}

impl Routing {
    /// The routed expert as `/duet/status` writes it: -1 when no policy chose the targets.
    pub fn expert_or_minus_one(&self) -> i32 {
        self.routed_expert.map_or(-1, |e| e as i32)
    }
}

pub struct Agent {
    policy: Option<Policy>,
    task: TaskConfig,
    /// The control rate the policy was trained at (its run record), if it says.
    control_hz: Option<f64>,
    name: String,
    obs: Vec<f32>,
    routing: [Routing; 2],
}

impl Agent {
    /// No policy: PD targets = the reference's hinge angles (the servos unaided; the characters do not
    /// keep their balance for long). Named `reference-pose`.
    pub fn reference_pose() -> Agent {
        Agent {
            policy: None,
            task: TaskConfig::default(),
            control_hz: None,
            name: "reference-pose".into(),
            obs: Vec::new(),
            routing: Default::default(),
        }
    }

    /// A trained policy with the task settings and control rate it was trained with; `name` labels it.
    pub fn policy(
        policy: Policy,
        task: TaskConfig,
        control_hz: Option<f64>,
        name: String,
    ) -> Agent {
        Agent {
            policy: Some(policy),
            task,
            control_hz,
            name,
            obs: vec![0.0; 2 * OBS_DIM],
            routing: Default::default(),
        }
    }

    /// Shown in `/duet/status` (`controller`) and the node's banner.
    pub fn name(&self) -> &str {
        &self.name
    }

    pub fn task(&self) -> &TaskConfig {
        &self.task
    }

    /// The control rate the agent was made for; `None`: any.
    pub fn control_hz(&self) -> Option<f64> {
        self.control_hz
    }

    /// Mean body distance above which a character counts as fallen: the policy's own
    /// `task.termination_distance` (what ended its training episodes), the task's default otherwise.
    pub fn fall_distance(&self) -> f64 {
        self.task.termination_distance
    }

    /// Whether its routing names progressive experts (the other architectures have one network).
    pub fn has_experts(&self) -> bool {
        self.policy
            .as_ref()
            .is_some_and(|p| p.spec.arch() == Arch::Progressive)
    }

    /// How the last step chose each character's targets.
    pub fn routing(&self, c: Character) -> &Routing {
        &self.routing[c.index()]
    }

    /// One control step of `world` towards `goals` (no perturbations): the policy observes and acts, or
    /// the reference pose is held. On an error (a forward pass that failed) the world has not moved.
    pub fn step(&mut self, world: &mut World, goals: &Goals) -> Result<[Score; 2]> {
        let Some(policy) = &self.policy else {
            return Ok(self.step_reference_pose(world, goals));
        };
        let routing = &mut self.routing;
        let mut act = |obs: &[f32]| -> Result<Vec<f32>> {
            let (actions, rows) = policy.act_with_routing(obs)?;
            for (r, row) in routing.iter_mut().zip(rows) {
                *r = Routing {
                    expert_predicted_reward: row.predicted,
                    routed_expert: Some(row.expert),
                };
            }
            Ok(actions)
        };
        track_step(
            world,
            goals,
            &self.task,
            &mut act,
            None::<&mut ChaCha8Rng>,
            &mut self.obs,
        )
    }

    /// A step on the reference pose whatever the agent: what the node does when a policy's forward pass
    /// fails, so that it stays up and says so.
    pub fn step_reference_pose(&mut self, world: &mut World, goals: &Goals) -> [Score; 2] {
        self.routing = Default::default();
        advance(
            world,
            goals,
            &reference_targets(goals),
            &self.task,
            None::<&mut ChaCha8Rng>,
        )
    }
}

/// PD targets = the goals' own hinge angles.
pub fn reference_targets(goals: &Goals) -> [[f64; NUM_DOFS]; 2] {
    [goals.frames[0].hinge_angle, goals.frames[1].hinge_angle]
}
