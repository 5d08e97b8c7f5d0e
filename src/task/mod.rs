//! The tracking task (docs/design.md section 5, paper section 3.1) as pure functions over plain data, used
//! unchanged by the trainer's environments and by the node: observation, action mapping, reward terms,
//! termination. `step` is the one tracking step built from them; `agent` drives it with a policy or the
//! reference pose (render, node); `env` steps N worlds with it for PPO; `eval` measures success and MPJPE.

pub mod agent;
pub mod config;
pub mod env;
pub mod eval;
pub mod obs;
pub mod perturb;
pub mod reward;
pub mod schedule;
pub mod step;

pub use agent::{Agent, Routing};
pub use config::{RewardConfig, TaskConfig};
pub use obs::{observe, ObsLayout, OBS_DIM};
pub use reward::{reward, RewardTerms};
pub use step::{Goals, Score, SOLO_OFFSET};

use nalgebra::Point3;

use crate::humanoid::NUM_BODIES;
use crate::motion::library::RefFrame;
use crate::sim::CharacterState;

/// Mean distance between simulated and reference body positions, m (termination and success use it).
pub fn mean_body_distance(sim: &CharacterState, reference: &RefFrame) -> f64 {
    mean_position_distance(&sim.body_pos, &reference.body_pos)
}

/// Mean distance between corresponding body positions, m: one frame's MPJPE (docs/design.md section 5) from
/// positions alone, so a recorded bag (`duet::ros::bag`) is scored as evaluation scores a world.
pub fn mean_position_distance(
    sim: &[Point3<f64>; NUM_BODIES],
    reference: &[Point3<f64>; NUM_BODIES],
) -> f64 {
    (0..NUM_BODIES)
        .map(|j| (sim[j] - reference[j]).norm())
        .sum::<f64>()
        / NUM_BODIES as f64
}

/// docs/design.md section 5: an episode ends early when a character's mean body distance to its reference
/// exceeds the threshold (0.5 m; the paper's "lower than 0.5 m" is a typo).
pub fn terminated(sim: &CharacterState, reference: &RefFrame, threshold: f64) -> bool {
    !(mean_body_distance(sim, reference) <= threshold)
}

/// Largest distance of any one body from its reference, m (PHC's termination measure).
pub fn max_body_distance(sim: &CharacterState, reference: &RefFrame) -> f64 {
    (0..NUM_BODIES)
        .map(|j| (sim.body_pos[j] - reference.body_pos[j]).norm())
        .fold(0.0, f64::max)
}

/// Training's early termination: the mean rule, and with `task.termination_any_body_m` > 0 also any
/// single body beyond that distance. NaN distances terminate.
pub fn training_terminated(sim: &CharacterState, reference: &RefFrame, task: &TaskConfig) -> bool {
    terminated(sim, reference, task.termination_distance)
        || (task.termination_any_body_m > 0.0
            && !(max_body_distance(sim, reference) <= task.termination_any_body_m))
}

/// PD targets from a policy action: the reference's hinge angles plus `scale * action` when `residual`,
/// else `scale * action` alone. The simulation clamps the result to the joint limits.
pub fn action_to_targets(action: &[f32], reference: &RefFrame, cfg: &TaskConfig, out: &mut [f64]) {
    for (d, (o, a)) in out.iter_mut().zip(action).enumerate() {
        let base = if cfg.residual_action {
            reference.hinge_angle[d]
        } else {
            0.0
        };
        *o = base + cfg.action_scale * *a as f64;
    }
}
