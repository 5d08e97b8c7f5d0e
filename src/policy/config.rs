//! The networks' settings: the `network`, `moe`, `pnn` and `progressive` sections of a training
//! config (params/train.yaml), also stored in every policy directory's spec. Range checks are
//! `TrainConfig::validate`'s (src/train_config.rs), which names each field as `section.field`.

use serde::{Deserialize, Serialize};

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
            other => Err(format!(
                "unknown architecture `{other}`, expected mlp | moe | pnn | progressive"
            )),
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
        MoeConfig {
            experts: 4,
            gate_hidden: [128, 128],
        }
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
        PnnConfig {
            columns: 4,
            composer: true,
            composer_share: 0.2,
            composer_hidden: [128, 128],
        }
    }
}

impl PnnConfig {
    /// Samples after which column `stage` (0-based) has had its share of `total` and the next stage
    /// (column `stage + 1`, or the composer after the last column) begins.
    pub fn stage_end(&self, total: u64, stage: usize) -> u64 {
        let columns_budget = if self.composer {
            (total as f64 * (1.0 - self.composer_share)) as u64
        } else {
            total
        };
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
    /// 200 updates (819k samples at 4,096 per update): with 25 the rule fired as soon as its windows
    /// allowed and froze the first expert at 205k samples (docs/learning.md); scale it with the update size.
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
            stagnation_window: 200,
            stagnation_threshold: 0.005,
        }
    }
}
