//! Reward terms (docs/design.md section 5): each tracking term exp(-k * mean squared error) against the
//! reference frame the step aimed at, plus the energy penalty.

use crate::humanoid::{NUM_BODIES, NUM_DOFS};
use crate::motion::library::RefFrame;
use crate::sim::CharacterState;

use super::config::RewardConfig;

/// Every term of one character's reward at one step.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct RewardTerms {
    pub pos: f64,
    pub rot: f64,
    pub vel: f64,
    pub angvel: f64,
    pub joint_pos: f64,
    pub joint_vel: f64,
    /// -energy_coef * sum |torque * hinge velocity| (<= 0).
    pub energy: f64,
    /// Weighted tracking terms, in [0, 1].
    pub track: f64,
    /// track + energy_weight * energy: what PPO maximises.
    pub total: f64,
}

fn wrap(a: f64) -> f64 {
    use std::f64::consts::{PI, TAU};
    let r = (a + PI).rem_euclid(TAU) - PI;
    if r == -PI {
        PI
    } else {
        r
    }
}

pub fn reward(sim: &CharacterState, reference: &RefFrame, cfg: &RewardConfig) -> RewardTerms {
    let n = NUM_BODIES as f64;
    let mean_body = |f: &dyn Fn(usize) -> f64| (0..NUM_BODIES).map(f).sum::<f64>() / n;
    let dp = mean_body(&|j| (reference.body_pos[j] - sim.body_pos[j]).norm_squared());
    let dq = mean_body(&|j| {
        (reference.body_rot[j] * sim.body_rot[j].inverse())
            .angle()
            .powi(2)
    });
    let dv = mean_body(&|j| (reference.body_linvel[j] - sim.body_linvel[j]).norm_squared());
    let da = mean_body(&|j| (reference.body_angvel[j] - sim.body_angvel[j]).norm_squared());
    let m = NUM_DOFS as f64;
    let djp = (0..NUM_DOFS)
        .map(|d| wrap(reference.hinge_angle[d] - sim.hinge_angle[d]).powi(2))
        .sum::<f64>()
        / m;
    let djv = (0..NUM_DOFS)
        .map(|d| (reference.hinge_vel[d] - sim.hinge_vel[d]).powi(2))
        .sum::<f64>()
        / m;
    let power: f64 = (0..NUM_DOFS)
        .map(|d| (sim.torque[d] * sim.hinge_vel[d]).abs())
        .sum();
    let mut t = RewardTerms {
        pos: (-cfg.k_pos * dp).exp(),
        rot: (-cfg.k_rot * dq).exp(),
        vel: (-cfg.k_vel * dv).exp(),
        angvel: (-cfg.k_angvel * da).exp(),
        joint_pos: (-cfg.k_joint_pos * djp).exp(),
        joint_vel: (-cfg.k_joint_vel * djv).exp(),
        energy: -cfg.energy_coef * power,
        ..Default::default()
    };
    t.track = cfg.w_pos * t.pos
        + cfg.w_rot * t.rot
        + cfg.w_vel * t.vel
        + cfg.w_angvel * t.angvel
        + cfg.w_joint_pos * t.joint_pos
        + cfg.w_joint_vel * t.joint_vel;
    t.total = t.track + cfg.energy_weight * t.energy;
    t
}
