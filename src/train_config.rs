//! The training configuration, `params/train.yaml`: the run's record above the modules whose sections it
//! holds (PPO's in `ppo::config`, the networks' in `policy::config`, the task's in `task::config`).
//!
//! Every struct is `deny_unknown_fields` with `impl Default`; the YAML in `params/` mirrors the defaults.
//! [`TrainConfig::validate`] runs after parsing with positive range checks (written so NaN fails) and names
//! the offending field as `section.field`. The lead adds a `task` section (observation, reward, episodes).

use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::error::parse_yaml;
use crate::policy::config::{Arch, MoeConfig, NetworkConfig, PnnConfig, ProgressiveConfig};
use crate::policy::PolicySpec;
use crate::ppo::config::{CheckpointConfig, PpoConfig, TrainerConfig};
use crate::task::config::TaskConfig;
use crate::task::Agent;
use crate::{Error, Result};

/// The whole file.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct TrainConfig {
    /// Seed of every random choice of a run (initial weights, action noise, minibatches, environments).
    pub seed: u64,
    pub ppo: PpoConfig,
    pub network: NetworkConfig,
    pub moe: MoeConfig,
    pub pnn: PnnConfig,
    pub progressive: ProgressiveConfig,
    pub checkpoint: CheckpointConfig,
    /// The tracking task: reward, episodes, actions, sampling, worlds (src/task/config.rs).
    pub task: TaskConfig,
}

impl Default for TrainConfig {
    fn default() -> TrainConfig {
        TrainConfig {
            seed: 1,
            ppo: PpoConfig::default(),
            network: NetworkConfig::default(),
            moe: MoeConfig::default(),
            pnn: PnnConfig::default(),
            progressive: ProgressiveConfig::default(),
            checkpoint: CheckpointConfig::default(),
            task: TaskConfig::default(),
        }
    }
}

impl TrainConfig {
    pub fn from_file(path: &Path) -> Result<TrainConfig> {
        let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
        TrainConfig::from_yaml_str(&text, &path.display().to_string())
    }

    /// Parses and validates; `source` names the file in errors.
    pub fn from_yaml_str(text: &str, source: &str) -> Result<TrainConfig> {
        let cfg: TrainConfig = parse_yaml(text, source)?;
        cfg.validate(source)?;
        Ok(cfg)
    }

    /// Range checks, written as `!(x > 0)` style so that NaN fails too.
    pub fn validate(&self, source: &str) -> Result<()> {
        let bad = |field: &str, msg: String| {
            Err(Error::Invalid {
                file: source.to_string(),
                field: field.to_string(),
                msg,
            })
        };
        let unit_open = |field: &str, v: f64| {
            if v > 0.0 && v < 1.0 {
                Ok(())
            } else {
                bad(field, format!("must be in (0, 1), got {v}"))
            }
        };
        let unit_closed = |field: &str, v: f64| {
            if (0.0..=1.0).contains(&v) {
                Ok(())
            } else {
                bad(field, format!("must be in [0, 1], got {v}"))
            }
        };
        let positive = |field: &str, v: f64| {
            if v > 0.0 && v.is_finite() {
                Ok(())
            } else {
                bad(field, format!("must be a positive number, got {v}"))
            }
        };
        let non_negative = |field: &str, v: f64| {
            if v >= 0.0 && v.is_finite() {
                Ok(())
            } else {
                bad(field, format!("must be >= 0, got {v}"))
            }
        };
        let at_least = |field: &str, v: usize, min: usize| {
            if v >= min {
                Ok(())
            } else {
                bad(field, format!("must be >= {min}, got {v}"))
            }
        };

        let p = &self.ppo;
        unit_closed("ppo.gamma", p.gamma)?;
        unit_closed("ppo.gae_lambda", p.gae_lambda)?;
        unit_open("ppo.clip", p.clip)?;
        positive("ppo.learning_rate", p.learning_rate)?;
        non_negative("ppo.desired_kl", p.desired_kl)?;
        non_negative("ppo.critic_learning_rate", p.critic_learning_rate)?;
        at_least("ppo.epochs", p.epochs, 1)?;
        at_least("ppo.minibatch_size", p.minibatch_size, 1)?;
        at_least("ppo.horizon", p.horizon, 1)?;
        non_negative("ppo.value_coef", p.value_coef)?;
        non_negative("ppo.value_clip", p.value_clip)?;
        non_negative("ppo.entropy_coef", p.entropy_coef)?;
        positive("ppo.max_grad_norm", p.max_grad_norm)?;
        unit_open("ppo.adam_beta1", p.adam_beta1)?;
        unit_open("ppo.adam_beta2", p.adam_beta2)?;
        positive("ppo.adam_eps", p.adam_eps)?;
        if p.total_samples == 0 {
            return bad("ppo.total_samples", "must be >= 1".into());
        }

        let n = &self.network;
        at_least("network.hidden[0]", n.hidden[0], 1)?;
        at_least("network.hidden[1]", n.hidden[1], 1)?;
        at_least("network.critic_hidden[0]", n.critic_hidden[0], 1)?;
        at_least("network.critic_hidden[1]", n.critic_hidden[1], 1)?;
        unit_closed("network.leaky_slope", n.leaky_slope)?;
        if !(n.init_log_std > -10.0 && n.init_log_std < 2.0) {
            return bad(
                "network.init_log_std",
                format!("must be in (-10, 2), got {}", n.init_log_std),
            );
        }
        positive("network.obs_clip", n.obs_clip)?;
        non_negative("network.actor_out_scale", n.actor_out_scale)?;

        at_least("moe.experts", self.moe.experts, 1)?;
        at_least("moe.gate_hidden[0]", self.moe.gate_hidden[0], 1)?;
        at_least("moe.gate_hidden[1]", self.moe.gate_hidden[1], 1)?;
        at_least("pnn.columns", self.pnn.columns, 1)?;
        unit_open("pnn.composer_share", self.pnn.composer_share)?;
        at_least("pnn.composer_hidden[0]", self.pnn.composer_hidden[0], 1)?;
        at_least("pnn.composer_hidden[1]", self.pnn.composer_hidden[1], 1)?;

        let g = &self.progressive;
        at_least("progressive.max_experts", g.max_experts, 1)?;
        non_negative("progressive.adapter_loss_weight", g.adapter_loss_weight)?;
        at_least("progressive.gating_hidden[0]", g.gating_hidden[0], 1)?;
        at_least("progressive.gating_hidden[1]", g.gating_hidden[1], 1)?;
        positive("progressive.gating_learning_rate", g.gating_learning_rate)?;
        at_least("progressive.stagnation_window", g.stagnation_window, 1)?;
        non_negative("progressive.stagnation_threshold", g.stagnation_threshold)?;

        if self.checkpoint.every_updates == 0 {
            return bad("checkpoint.every_updates", "must be >= 1".into());
        }
        at_least("checkpoint.keep", self.checkpoint.keep, 2)?;
        self.task.validate(source)
    }

    /// The sections the PPO trainer reads.
    pub fn trainer(&self) -> TrainerConfig {
        TrainerConfig {
            seed: self.seed,
            ppo: self.ppo.clone(),
            network: self.network.clone(),
            moe: self.moe.clone(),
            pnn: self.pnn.clone(),
            progressive: self.progressive.clone(),
            checkpoint: self.checkpoint.clone(),
        }
    }

    /// The spec of a fresh policy of this config's networks for a task of these widths, trained on the
    /// humanoid and observation layout of these hashes.
    pub fn policy_spec(
        &self,
        obs_dim: usize,
        act_dim: usize,
        humanoid_hash: &str,
        obs_layout_hash: &str,
    ) -> PolicySpec {
        PolicySpec {
            obs_dim,
            act_dim,
            network: self.network.clone(),
            moe: self.moe.clone(),
            pnn: self.pnn.clone(),
            progressive: self.progressive.clone(),
            expert_slots: self.expert_slots(),
            experts_in_use: 1,
            humanoid_hash: humanoid_hash.to_string(),
            obs_layout_hash: obs_layout_hash.to_string(),
            composing: false,
        }
    }

    /// The number of experts (columns) the chosen architecture allocates.
    pub fn expert_slots(&self) -> usize {
        match self.network.arch {
            Arch::Mlp => 1,
            Arch::Moe => self.moe.experts,
            Arch::Pnn => self.pnn.columns,
            Arch::Progressive => self.progressive.max_experts,
        }
    }

    /// The configuration with the sections the architecture does not read (`moe`, `pnn`,
    /// `progressive` of the others) at their defaults: two runs of one architecture are the same run
    /// when these are equal.
    pub fn effective(&self) -> TrainConfig {
        let mut c = self.clone();
        if c.network.arch != Arch::Moe {
            c.moe = MoeConfig::default();
        }
        if c.network.arch != Arch::Pnn {
            c.pnn = PnnConfig::default();
        }
        if c.network.arch != Arch::Progressive {
            c.progressive = ProgressiveConfig::default();
        }
        c
    }
}

/// The control rate a policy directory was trained at (its run.yaml's `sim.control_hz`), if it says.
pub fn policy_control_hz(dir: &Path) -> Result<Option<f64>> {
    Ok(RunRecord::load(dir)?.map(|r| r.sim.control_hz))
}

/// A policy directory as an [`Agent`] for this task, named `policy DIR (ARCH)`: refused, naming the
/// directory, when it was trained for another humanoid, observation layout, or observation/action width.
/// Its task settings and control rate are its run.yaml's (the default task and any rate without one).
pub fn load_agent(dir: &Path, humanoid: &crate::humanoid::Humanoid) -> Result<Agent> {
    use crate::humanoid::NUM_DOFS;
    use crate::task::{ObsLayout, OBS_DIM};
    let policy = crate::policy::Policy::load_dir(
        dir,
        &humanoid.hash(),
        &ObsLayout::hash(),
        &candle_core::Device::Cpu,
    )?;
    if policy.spec.act_dim != NUM_DOFS || policy.spec.obs_dim != OBS_DIM {
        return Err(Error::Invalid {
            file: dir.join("policy.yaml").display().to_string(),
            field: "obs_dim/act_dim".into(),
            msg: format!("the policy maps {} observations to {} actions; the task has {OBS_DIM} and {NUM_DOFS}", policy.spec.obs_dim, policy.spec.act_dim),
        });
    }
    let record = RunRecord::load(dir)?;
    let control_hz = record.as_ref().map(|r| r.sim.control_hz);
    let task = record.map(|r| r.train.task).unwrap_or_default();
    let name = format!("policy {} ({})", dir.display(), policy.spec.arch().name());
    Ok(Agent::policy(policy, task, control_hz, name))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shipped_file_equals_defaults() {
        let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("params/train.yaml");
        assert_eq!(
            TrainConfig::from_file(&path).unwrap(),
            TrainConfig::default()
        );
    }

    #[test]
    fn pnn_stages_split_the_budget_and_old_sections_keep_no_composer() {
        let p = PnnConfig::default();
        assert!(p.composer);
        // 4 columns share 80 % of 1000 samples; the composer gets the rest.
        assert_eq!(
            (0..4).map(|k| p.stage_end(1000, k)).collect::<Vec<_>>(),
            [200, 400, 600, 800]
        );
        let plain = PnnConfig {
            composer: false,
            ..p.clone()
        };
        assert_eq!(
            (0..4).map(|k| plain.stage_end(1000, k)).collect::<Vec<_>>(),
            [250, 500, 750, 1000]
        );
        // A section from before the composer existed.
        let old: PnnConfig = serde_yaml::from_str("columns: 4").unwrap();
        assert!(!old.composer);
        // Sections an architecture does not read do not make two runs differ.
        let (mut a, mut b) = (TrainConfig::default(), TrainConfig::default());
        a.network.arch = Arch::Mlp;
        b.network.arch = Arch::Mlp;
        b.pnn = old;
        assert_ne!(a, b);
        assert_eq!(a.effective(), b.effective());
        a.network.arch = Arch::Pnn;
        b.network.arch = Arch::Pnn;
        assert_ne!(a.effective(), b.effective());
    }
}

/// What a policy directory records about the run that made it (`run.yaml`), so `eval`, `render` and
/// the node rebuild the same task, simulation and data without being told.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RunRecord {
    pub train: RunSettings,
    pub sim: crate::sim::SimConfig,
    /// Data-set manifest, relative to the repository root.
    pub manifest: String,
    /// `train`, `test` or `all`.
    pub split: String,
    /// Clip names the run was restricted to (all of the split if absent).
    #[serde(default)]
    pub clips: Option<Vec<String>>,
    /// The policy the run started from (`train --init-policy`), if not from fresh weights.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub init_policy: Option<String>,
}

/// The training config as run.yaml records it: the run's own sections. The networks' sections
/// (`network`, `moe`, `pnn`, `progressive`) belong to the policy and are stated once, in its
/// policy.yaml; run.yaml files written before 2026-12-17 repeat them, and they are read and ignored.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RunSettings {
    pub seed: u64,
    pub ppo: PpoConfig,
    pub checkpoint: CheckpointConfig,
    pub task: TaskConfig,
    #[serde(default, skip_serializing, rename = "network")]
    _network: Option<serde::de::IgnoredAny>,
    #[serde(default, skip_serializing, rename = "moe")]
    _moe: Option<serde::de::IgnoredAny>,
    #[serde(default, skip_serializing, rename = "pnn")]
    _pnn: Option<serde::de::IgnoredAny>,
    #[serde(default, skip_serializing, rename = "progressive")]
    _progressive: Option<serde::de::IgnoredAny>,
}

impl RunSettings {
    pub fn of(cfg: &TrainConfig) -> RunSettings {
        RunSettings {
            seed: cfg.seed,
            ppo: cfg.ppo.clone(),
            checkpoint: cfg.checkpoint.clone(),
            task: cfg.task.clone(),
            _network: None,
            _moe: None,
            _pnn: None,
            _progressive: None,
        }
    }
}

impl RunRecord {
    /// `dir/run.yaml` if the directory has one; a file that is there but unreadable is an error.
    pub fn load(dir: &Path) -> Result<Option<RunRecord>> {
        let path = dir.join("run.yaml");
        let text = match std::fs::read_to_string(&path) {
            Ok(t) => t,
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(None),
            Err(e) => return Err(Error::io(&path, e)),
        };
        serde_yaml::from_str(&text)
            .map(Some)
            .map_err(|e| Error::Invalid {
                file: path.display().to_string(),
                field: e
                    .location()
                    .map(|l| format!("line {}", l.line()))
                    .unwrap_or_default(),
                msg: e.to_string(),
            })
    }
}
