//! The training configuration, `params/train.yaml`: PPO, network and per-architecture sections.
//!
//! Every struct is `deny_unknown_fields` with `impl Default`; the YAML in `params/` mirrors the defaults.
//! [`TrainConfig::validate`] runs after parsing with positive range checks (written so NaN fails) and names
//! the offending field as `section.field`. The lead adds a `task` section (observation, reward, episodes).

use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::{Error, Result};

/// Which policy network is trained (docs/design.md section 6 and its baselines).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Arch {
    /// One 3-layer MLP (the paper's MLP baseline).
    Mlp,
    /// Soft softmax gating over experts trained jointly (the MoE baseline).
    Moe,
    /// Progressive neural network columns on a manual data schedule (the PNN baseline, PHC's scheme).
    Pnn,
    /// The paper's progressive mixture of residual experts with reward-predicting gating.
    Progressive,
}

impl Arch {
    pub fn name(self) -> &'static str {
        match self {
            Arch::Mlp => "mlp",
            Arch::Moe => "moe",
            Arch::Pnn => "pnn",
            Arch::Progressive => "progressive",
        }
    }
}

impl std::str::FromStr for Arch {
    type Err = String;
    fn from_str(s: &str) -> std::result::Result<Arch, String> {
        match s {
            "mlp" => Ok(Arch::Mlp),
            "moe" => Ok(Arch::Moe),
            "pnn" => Ok(Arch::Pnn),
            "progressive" => Ok(Arch::Progressive),
            other => Err(format!("unknown architecture `{other}`, expected mlp | moe | pnn | progressive")),
        }
    }
}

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
    pub task: crate::task::TaskConfig,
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
            task: crate::task::TaskConfig::default(),
        }
    }
}

/// PPO. PHC's values (docs/learning.md) where they carry over; the update size is ours, sized for 2 CPU cores.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PpoConfig {
    /// Discount factor. PHC: 0.99.
    pub gamma: f64,
    /// GAE lambda. PHC: 0.95.
    pub gae_lambda: f64,
    /// Surrogate clip epsilon. PHC: 0.2.
    pub clip: f64,
    /// Initial Adam step size of actor and critic. PHC uses 2e-5 with ~98k-sample updates; our updates
    /// are ~24x smaller and more frequent, 1e-4 is the usual PPO range for that size.
    pub learning_rate: f64,
    /// KL-adaptive step size (after rl_games' "adaptive" schedule, used by IsaacGymEnvs): after each update
    /// the step size is divided by 1.5 when the mean approximate KL to the rollout policy exceeds twice this,
    /// multiplied by 1.5 when it is under half, within [1e-6, 1e-2]. 0 keeps `learning_rate` fixed.
    /// 0.008: rl_games' humanoid configs. At a fixed 1e-4 our 16 steps per update reached KL 0.022 and
    /// clipped 27-31% of the samples.
    pub desired_kl: f64,
    /// Fixed Adam step size of the critic; 0 makes it follow the actor's (KL-adaptive) step size. The KL
    /// measures the actor only: coupled, the critic's step shrank with the policy's sigma (2e-5 in the
    /// walk run) and on the hand-shake pair its loss grew from 3 to 179 in 70 updates as the returns grew.
    pub critic_learning_rate: f64,
    /// Passes over each rollout. PHC: 6; 4 here (docs/learning.md: update cost is linear in epochs).
    pub epochs: usize,
    /// Samples per gradient step. 1024: with 4096-sample rollouts, 4 steps per epoch instead of 1, and
    /// measured faster per sample than 4096 here (`duet-train bench update --rows 128 --epochs 4`:
    /// 3,925 vs 3,243 samples/s before the Adam fix, docs/learning.md).
    pub minibatch_size: usize,
    /// Control steps per environment row per rollout. PHC: 32.
    pub horizon: usize,
    /// Clip of the value loss, in return units (0: plain squared error). PPO's clipped value loss, as
    /// rl_games/PHC use it (there 0.2 on normalised values; ours are raw returns of up to ~50, rewards
    /// <= 1 per step, so 1.0). Added when the hand-shake critic's loss grew 7 -> 1e6 in 130 updates.
    pub value_clip: f64,
    /// Weight of the value loss (separate critic, so it only matters through gradient clipping).
    pub value_coef: f64,
    /// Weight of the Gaussian entropy bonus. PHC: 0.
    pub entropy_coef: f64,
    /// Global gradient-norm clip over the trained parameters. PHC: 50 (on its loss scale); 1 here.
    pub max_grad_norm: f64,
    pub adam_beta1: f64,
    pub adam_beta2: f64,
    pub adam_eps: f64,
    /// Training budget in samples (character-steps). 10M: an hour at the 3,000 samples/s.
    pub total_samples: u64,
}

impl Default for PpoConfig {
    fn default() -> PpoConfig {
        PpoConfig {
            gamma: 0.99,
            gae_lambda: 0.95,
            clip: 0.2,
            learning_rate: 1e-4,
            desired_kl: 0.008,
            critic_learning_rate: 1e-4,
            epochs: 4,
            minibatch_size: 1024,
            horizon: 32,
            value_clip: 1.0,
            value_coef: 1.0,
            entropy_coef: 0.0,
            max_grad_norm: 1.0,
            adam_beta1: 0.9,
            adam_beta2: 0.999,
            adam_eps: 1e-8,
            total_samples: 10_000_000,
        }
    }
}

/// Network shapes shared by every architecture: each expert, column or MLP is a 3-layer MLP.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct NetworkConfig {
    pub arch: Arch,
    /// Hidden widths of the actor (per expert / column). [256, 256] on 2 CPU cores: see docs/learning.md
    /// (the paper's and PHC's [1024, 512] cost ~5x the update time here).
    pub hidden: [usize; 2],
    /// Hidden widths of the critic (one for every architecture).
    pub critic_hidden: [usize; 2],
    /// Negative slope of the LeakyReLU. PyTorch's default.
    pub leaky_slope: f64,
    /// Initial log standard deviation of the action Gaussian (rad). -2.3: sigma 0.1 rad (PHC and AMP
    /// keep a fixed 0.055; 0.2 rad made the walking character fall in most early episodes).
    pub init_log_std: f64,
    /// Normalised observations are clipped to +-this (rl_games, which PHC uses, clips at 5).
    pub obs_clip: f64,
    /// Initial scale of the actor's output layer (small: first actions stay near the reference).
    pub actor_out_scale: f64,
}

impl Default for NetworkConfig {
    fn default() -> NetworkConfig {
        NetworkConfig {
            arch: Arch::Mlp,
            hidden: [256, 256],
            critic_hidden: [256, 256],
            leaky_slope: 0.01,
            init_log_std: -2.3,
            obs_clip: 5.0,
            actor_out_scale: 0.01,
        }
    }
}

/// The soft-gated MoE baseline.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct MoeConfig {
    /// Experts mixed by the softmax gate. 4, as the paper's progressive policy.
    pub experts: usize,
    /// Hidden widths of the gating MLP.
    pub gate_hidden: [usize; 2],
}

impl Default for MoeConfig {
    fn default() -> MoeConfig {
        MoeConfig { experts: 4, gate_hidden: [128, 128] }
    }
}

/// The PNN baseline: one column per data subset, trained in turn (manual schedule), then a composer.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PnnConfig {
    /// Columns = data subsets, each trained on an equal share of the columns' budget. The paper: four.
    pub columns: usize,
    /// After the columns, train a composer (PHC's scheme; the paper's PNN "gating network"): softmax
    /// weights over the frozen columns' outputs, trained by PPO on the whole data. Without it the
    /// newest column acts on every input. On by default; a `pnn` section written before the field
    /// existed (no `composer` key) means off, so older runs and policies keep their meaning.
    #[serde(default)]
    pub composer: bool,
    /// Share of `ppo.total_samples` the composer stage gets; the columns split the rest equally.
    pub composer_share: f64,
    pub composer_hidden: [usize; 2],
}

impl Default for PnnConfig {
    fn default() -> PnnConfig {
        PnnConfig { columns: 4, composer: true, composer_share: 0.2, composer_hidden: [128, 128] }
    }
}

impl PnnConfig {
    /// Samples after which column `stage` (0-based) has had its share of `total` and the next stage
    /// (column `stage + 1`, or the composer after the last column) begins.
    pub fn stage_end(&self, total: u64, stage: usize) -> u64 {
        let columns_budget = if self.composer { (total as f64 * (1.0 - self.composer_share)) as u64 } else { total };
        columns_budget / self.columns as u64 * (stage as u64 + 1)
    }
}

/// How the routed fraction beta_k is formed from the batch-mean predicted rewards (docs/design.md section 6).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum RatioRule {
    /// beta_k = min(1, r~_k / r~_{k-1}): the reading that matches the paper's text. Default.
    Min,
    /// beta_k = max(1, r~_k / r~_{k-1}) as the paper's equation is printed: always routes everything.
    PaperMax,
}

/// The progressive mixture of experts.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct ProgressiveConfig {
    /// Maximum experts. The paper: 4.
    pub max_experts: usize,
    pub ratio_rule: RatioRule,
    /// Ablation switch: false routes every sample to the active expert.
    pub progressive_sampling: bool,
    /// Ablation switch: false removes the lateral adapters.
    pub adapters: bool,
    /// Weight of the adapter-usage loss. The paper: 0.03; 0 is the "no adapter loss" ablation.
    pub adapter_loss_weight: f64,
    /// Hidden widths of the gating network (reward predictor).
    pub gating_hidden: [usize; 2],
    /// Adam step size of the gating network (trained on its own loss).
    pub gating_learning_rate: f64,
    /// Updates per stagnation window: a new expert is activated when the mean predicted reward of the
    /// active expert over the last window grew by less than `stagnation_threshold` over the window before.
    pub stagnation_window: usize,
    /// Minimum growth of the active expert's predicted reward (reward units, 0..1) per window.
    pub stagnation_threshold: f64,
}

impl Default for ProgressiveConfig {
    fn default() -> ProgressiveConfig {
        ProgressiveConfig {
            max_experts: 4,
            ratio_rule: RatioRule::Min,
            progressive_sampling: true,
            adapters: true,
            adapter_loss_weight: 0.03,
            gating_hidden: [128, 128],
            gating_learning_rate: 3e-4,
            stagnation_window: 25,
            stagnation_threshold: 0.005,
        }
    }
}

/// Checkpoints of a training run.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct CheckpointConfig {
    /// A checkpoint every this many PPO updates (and on Ctrl-C).
    pub every_updates: u64,
    /// Checkpoints kept; older ones are deleted. At least 2, so a damaged newest one has a fallback.
    pub keep: usize,
}

impl Default for CheckpointConfig {
    fn default() -> CheckpointConfig {
        CheckpointConfig { every_updates: 25, keep: 2 }
    }
}

impl TrainConfig {
    pub fn from_file(path: &Path) -> Result<TrainConfig> {
        let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
        TrainConfig::from_yaml_str(&text, &path.display().to_string())
    }

    /// Parses and validates; `source` names the file in errors.
    pub fn from_yaml_str(text: &str, source: &str) -> Result<TrainConfig> {
        let cfg: TrainConfig =
            serde_yaml::from_str(text).map_err(|e| Error::Parse { file: source.to_string(), msg: e.to_string() })?;
        cfg.validate(source)?;
        Ok(cfg)
    }

    /// Range checks, written as `!(x > 0)` style so that NaN fails too.
    pub fn validate(&self, source: &str) -> Result<()> {
        let bad = |field: &str, msg: String| Err(Error::Invalid { file: source.to_string(), field: field.to_string(), msg });
        let unit_open = |field: &str, v: f64| if v > 0.0 && v < 1.0 { Ok(()) } else { bad(field, format!("must be in (0, 1), got {v}")) };
        let unit_closed = |field: &str, v: f64| if (0.0..=1.0).contains(&v) { Ok(()) } else { bad(field, format!("must be in [0, 1], got {v}")) };
        let positive = |field: &str, v: f64| if v > 0.0 && v.is_finite() { Ok(()) } else { bad(field, format!("must be a positive number, got {v}")) };
        let non_negative = |field: &str, v: f64| if v >= 0.0 && v.is_finite() { Ok(()) } else { bad(field, format!("must be >= 0, got {v}")) };
        let at_least = |field: &str, v: usize, min: usize| if v >= min { Ok(()) } else { bad(field, format!("must be >= {min}, got {v}")) };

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
            return bad("network.init_log_std", format!("must be in (-10, 2), got {}", n.init_log_std));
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shipped_file_equals_defaults() {
        let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("params/train.yaml");
        assert_eq!(TrainConfig::from_file(&path).unwrap(), TrainConfig::default());
    }

    #[test]
    fn pnn_stages_split_the_budget_and_old_sections_keep_no_composer() {
        let p = PnnConfig::default();
        assert!(p.composer);
        // 4 columns share 80 % of 1000 samples; the composer gets the rest.
        assert_eq!((0..4).map(|k| p.stage_end(1000, k)).collect::<Vec<_>>(), [200, 400, 600, 800]);
        let plain = PnnConfig { composer: false, ..p.clone() };
        assert_eq!((0..4).map(|k| plain.stage_end(1000, k)).collect::<Vec<_>>(), [250, 500, 750, 1000]);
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
    pub train: TrainConfig,
    pub sim: crate::sim::SimConfig,
    /// Data-set manifest, relative to the repository root.
    pub manifest: String,
    /// `train`, `test` or `all`.
    pub split: String,
    /// Clip names the run was restricted to (all of the split if absent).
    #[serde(default)]
    pub clips: Option<Vec<String>>,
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
        serde_yaml::from_str(&text).map(Some).map_err(|e| Error::Invalid {
            file: path.display().to_string(),
            field: e.location().map(|l| format!("line {}", l.line())).unwrap_or_default(),
            msg: e.to_string(),
        })
    }
}
