//! The `task` section of `params/train.yaml`: reward weights and coefficients, episodes, actions.

use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};

/// Reward terms (docs/design.md section 5): r = w_p r_p + w_q r_q + w_v r_v + w_a r_a + w_jp r_jp + w_jv r_jv
/// + energy_weight r_energy, each tracking term exp(-k * mean squared error).
///
/// Sources: the four body terms' coefficients are PHC's (100, 10, 0.1, 0.1; docs/learning.md); PHC
/// weights them 0.5/0.3/0.1/0.1. The paper adds joint-position and joint-velocity terms without
/// publishing weights (its supplement): we take 0.1 and 0.05 from the body terms' share (ours, so the
/// weights sum to 1 and the tracking reward stays in [0, 1] for the gating network). Energy: 1e-4 per W,
/// between PHC's 5e-4 and ProtoMotions' 1e-5 (measured: PD tracking of the CMU walk draws 100-900 W,
/// and with the initial exploration noise ~1,600 W, where PHC's value made the penalty 4x the
/// tracking reward), weighted 0.5 as in the paper's r = r_track + 0.5 r_energy.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct RewardConfig {
    pub w_pos: f64,
    pub k_pos: f64,
    pub w_rot: f64,
    pub k_rot: f64,
    pub w_vel: f64,
    pub k_vel: f64,
    pub w_angvel: f64,
    pub k_angvel: f64,
    pub w_joint_pos: f64,
    pub k_joint_pos: f64,
    pub w_joint_vel: f64,
    pub k_joint_vel: f64,
    /// r_energy = -energy_coef * sum |torque * hinge velocity| (W).
    pub energy_coef: f64,
    /// The paper's 0.5.
    pub energy_weight: f64,
}

impl Default for RewardConfig {
    fn default() -> Self {
        RewardConfig {
            w_pos: 0.4,
            k_pos: 100.0,
            w_rot: 0.25,
            k_rot: 10.0,
            w_vel: 0.1,
            k_vel: 0.1,
            w_angvel: 0.1,
            k_angvel: 0.1,
            w_joint_pos: 0.1,
            k_joint_pos: 5.0,
            w_joint_vel: 0.05,
            k_joint_vel: 0.05,
            energy_coef: 0.0001,
            energy_weight: 0.5,
        }
    }
}

/// Which clip an episode starts from (docs/design.md section 5).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Sampling {
    Uniform,
    Duration,
    SuccessRate,
    /// p_m = softmax(-mean tracking reward_m / `temperature`).
    Softmax,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct TaskConfig {
    /// Motion sampling strategy. Duration: every second of data equally likely (the paper samples by
    /// its softmax rule; that is `softmax` with `temperature`).
    pub sampling: Sampling,
    /// Temperature of the softmax strategy (tracking rewards are in [0, 1]).
    pub temperature: f64,
    /// Two-character worlds stepped in parallel: rows = 2 x worlds; ppo.horizon x rows samples per update.
    pub worlds: usize,
    pub reward: RewardConfig,
    /// Early termination when a character's mean body distance to its reference exceeds this, m.
    pub termination_distance: f64,
    /// Training only: also end an episode when any single body of a character is further than this
    /// from its reference, m (PHC's rule, 0.25 m); 0 = off, the mean rule alone. Evaluation's success
    /// test is unchanged by it (`eval::SUCCESS_DISTANCE` on the mean). docs/learning.md measures it:
    /// on by default since 2026-12-18; a `task` section written before the field existed (no key)
    /// means off, so older runs and policies keep their meaning.
    #[serde(default)]
    pub termination_any_body_m: f64,
    /// Training only: the share of episode starts drawn where episodes have failed instead of uniformly
    /// in the clip (0 = off). The clip is chosen by `sampling` as always; the start time is then drawn
    /// in proportion to the failures recorded at each frame of that clip, `failure_start_lead_s` before
    /// the failure, so the policy practises the approach to its hardest moments. docs/learning.md.
    pub failure_start_share: f64,
    /// How long before a recorded failure such an episode starts, s.
    pub failure_start_lead_s: f64,
    /// Episode limit in control steps (PHC: 300 = 10 s). A time-out: bootstrapped from the critic.
    pub episode_steps: usize,
    /// Whether reaching the end of the clip is a time-out (bootstrapped from the critic) or the end of
    /// the task (value 0, not a failure; DeepMimic's "success" termination). false: on the 2.5 s
    /// hand-shake pair nearly every episode ends at the clip's end, and bootstrapping there made the
    /// critic's targets its own guesses (value loss 2 -> 1e5 in 95 updates uncapped, ~100 capped);
    /// without it every value is a sum of rewards still to come in the clip.
    pub bootstrap_clip_end: bool,
    /// PD target = reference hinge angle + action_scale * action (else action_scale * action alone).
    /// Residual actions start the policy at the reference pose; chosen as default before a
    /// measurement of both (to be measured with the trainer).
    pub residual_action: bool,
    /// rad per unit of action.
    pub action_scale: f64,
    /// Include the partner's body positions and velocities in the observation (ablation switch).
    pub partner_obs: bool,
    /// Standard deviation of Gaussian noise added to observations (robustness runs: 0.1, 0.3, 0.7).
    pub obs_noise: f64,
    /// Masses of objects thrown at the characters, kg, one drawn per throw; empty: none (robustness
    /// runs: the paper's 3, 7, 15). src/task/perturb.rs.
    pub throw_masses: Vec<f64>,
    /// Mean time between throws in each world, s. 1.0: about two throws per hand-shake (2.5 s).
    pub throw_interval_s: f64,
    /// Speed of a thrown object, m/s (a 15 kg object at 5 m/s carries 75 N s, a hard shove).
    pub throw_speed: f64,
}

impl Default for TaskConfig {
    fn default() -> Self {
        TaskConfig {
            sampling: Sampling::Duration,
            temperature: 0.1,
            worlds: 64,
            reward: RewardConfig::default(),
            termination_distance: 0.5,
            termination_any_body_m: 0.25,
            failure_start_share: 0.0,
            failure_start_lead_s: 0.5,
            episode_steps: 300,
            bootstrap_clip_end: false,
            residual_action: true,
            action_scale: 1.0,
            partner_obs: true,
            obs_noise: 0.0,
            throw_masses: Vec::new(),
            throw_interval_s: 1.0,
            throw_speed: 5.0,
        }
    }
}

impl TaskConfig {
    /// Range checks, written so NaN fails; `file` names the config in errors.
    pub fn validate(&self, file: &str) -> Result<()> {
        let bad = |field: &str, v: f64, what: &str| Error::Invalid {
            file: file.into(),
            field: format!("task.{field}"),
            msg: format!("must be {what}, got {v}"),
        };
        let r = &self.reward;
        for (name, v) in [
            ("reward.w_pos", r.w_pos),
            ("reward.w_rot", r.w_rot),
            ("reward.w_vel", r.w_vel),
            ("reward.w_angvel", r.w_angvel),
            ("reward.w_joint_pos", r.w_joint_pos),
            ("reward.w_joint_vel", r.w_joint_vel),
            ("reward.k_pos", r.k_pos),
            ("reward.k_rot", r.k_rot),
            ("reward.k_vel", r.k_vel),
            ("reward.k_angvel", r.k_angvel),
            ("reward.k_joint_pos", r.k_joint_pos),
            ("reward.k_joint_vel", r.k_joint_vel),
            ("reward.energy_coef", r.energy_coef),
            ("reward.energy_weight", r.energy_weight),
            ("obs_noise", self.obs_noise),
        ] {
            if !(v >= 0.0 && v.is_finite()) {
                return Err(bad(name, v, "a non-negative number"));
            }
        }
        let w = r.w_pos + r.w_rot + r.w_vel + r.w_angvel + r.w_joint_pos + r.w_joint_vel;
        if !((w - 1.0).abs() < 1e-6) {
            return Err(bad("reward", w, "weights summing to 1 (the tracking reward is a [0, 1] score the gating network predicts)"));
        }
        if !(self.termination_distance > 0.0 && self.termination_distance.is_finite()) {
            return Err(bad(
                "termination_distance",
                self.termination_distance,
                "a positive number of metres",
            ));
        }
        if !(self.termination_any_body_m >= 0.0 && self.termination_any_body_m.is_finite()) {
            return Err(bad(
                "termination_any_body_m",
                self.termination_any_body_m,
                "0 (off) or a positive number of metres",
            ));
        }
        if !((0.0..=1.0).contains(&self.failure_start_share)) {
            return Err(bad(
                "failure_start_share",
                self.failure_start_share,
                "a share between 0 and 1",
            ));
        }
        if !(self.failure_start_lead_s >= 0.0 && self.failure_start_lead_s.is_finite()) {
            return Err(bad(
                "failure_start_lead_s",
                self.failure_start_lead_s,
                "a non-negative number of seconds",
            ));
        }
        if !(self.action_scale > 0.0 && self.action_scale.is_finite()) {
            return Err(bad("action_scale", self.action_scale, "a positive number"));
        }
        if !(self.temperature > 0.0 && self.temperature.is_finite()) {
            return Err(bad("temperature", self.temperature, "a positive number"));
        }
        for (i, m) in self.throw_masses.iter().enumerate() {
            if !(*m > 0.0 && m.is_finite()) {
                return Err(bad(
                    &format!("throw_masses[{i}]"),
                    *m,
                    "a positive mass in kg",
                ));
            }
        }
        if !(self.throw_interval_s > 0.0 && self.throw_interval_s.is_finite()) {
            return Err(bad(
                "throw_interval_s",
                self.throw_interval_s,
                "a positive number of seconds",
            ));
        }
        if !(self.throw_speed > 0.0 && self.throw_speed.is_finite()) {
            return Err(bad(
                "throw_speed",
                self.throw_speed,
                "a positive speed in m/s",
            ));
        }
        if self.worlds == 0 {
            return Err(bad("worlds", 0.0, "at least 1"));
        }
        if self.episode_steps == 0 {
            return Err(bad("episode_steps", 0.0, "at least 1"));
        }
        Ok(())
    }
}

impl TaskConfig {
    /// The motion library's strategy for this config.
    pub fn strategy(&self) -> crate::motion::library::SamplingStrategy {
        use crate::motion::library::SamplingStrategy as S;
        match self.sampling {
            Sampling::Uniform => S::Uniform,
            Sampling::Duration => S::Duration,
            Sampling::SuccessRate => S::SuccessRate,
            Sampling::Softmax => S::Softmax {
                temperature: self.temperature,
            },
        }
    }
}
