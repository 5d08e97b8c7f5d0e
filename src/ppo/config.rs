//! PPO's settings: the `ppo` and `checkpoint` sections of a training config (params/train.yaml), and
//! [`TrainerConfig`], the sections of it the trainer reads.

use serde::{Deserialize, Serialize};

use crate::policy::config::{MoeConfig, NetworkConfig, PnnConfig, ProgressiveConfig};

/// What the trainer reads of a training config (`TrainConfig::trainer`): everything but the task,
/// which belongs to the environment. Stored in every checkpoint. Not `deny_unknown_fields`: the
/// checkpoints written before this type existed hold the whole training config, `task` included, and
/// still resume; it is never read from a user's file (those are `TrainConfig`s, validated there).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TrainerConfig {
    /// Seed of every random choice of the run (initial weights, action noise, minibatches, environments).
    pub seed: u64,
    pub ppo: PpoConfig,
    pub network: NetworkConfig,
    pub moe: MoeConfig,
    pub pnn: PnnConfig,
    pub progressive: ProgressiveConfig,
    pub checkpoint: CheckpointConfig,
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
    /// Updates at the start of a run in which only the critic (and gating network) learn, the actor's
    /// step skipped. For a run started from a trained policy (`train --init-policy`): its critic is
    /// untrained, and advantages from an untrained critic would move a good actor by noise. 0: off.
    pub critic_warmup_updates: u64,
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
            critic_warmup_updates: 0,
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
        CheckpointConfig {
            every_updates: 25,
            keep: 2,
        }
    }
}
