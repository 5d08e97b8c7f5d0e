//! PPO (Schulman et al. 2017) in candle: rollouts from any [`RolloutEnv`], GAE, the clipped surrogate,
//! value loss, gradient-norm clipping, Adam, minibatches and epochs, plus the progressive mixture's
//! gating update and expert schedule, and resumable checkpoints.
//!
//! Data flow of one update: `RolloutEnv::observe` -> policy (normalise, route, mean, value) -> Gaussian
//! sample -> `RolloutEnv::step` -> [`Rollout`] -> [`gae`] -> epochs of minibatch [`loss`] steps.

pub mod adam;
pub mod checkpoint;
pub mod config;
pub mod gae;
pub mod shard;
pub mod trainer;

pub use gae::gae;
pub use trainer::{Trainer, UpdateStats};

use candle_core::Tensor;

use crate::policy::{layers::Grad, Policy};
use crate::Result;

/// What one environment step reports per row, in buffers the trainer owns and the environment fills.
#[derive(Clone, Debug, Default)]
pub struct StepOutput {
    /// Reward PPO maximises (tracking terms and penalties).
    pub reward: Vec<f32>,
    /// Tracking reward in [0, 1] (no penalties): what the gating network learns to predict.
    pub track_reward: Vec<f32>,
    /// The episode failed (early termination): no bootstrap.
    pub terminated: Vec<bool>,
    /// The episode hit its time limit: bootstrapped from `final_obs`.
    pub truncated: Vec<bool>,
    /// The episode reached the end of its task (e.g. of the reference clip): done, value 0, no failure.
    pub ended: Vec<bool>,
    /// Observation reached before the automatic reset, `rows x obs_dim`; read only where truncated.
    pub final_obs: Vec<f32>,
}

impl StepOutput {
    pub fn resize(&mut self, rows: usize, obs_dim: usize) {
        self.reward.resize(rows, 0.0);
        self.track_reward.resize(rows, 0.0);
        self.terminated.resize(rows, false);
        self.truncated.resize(rows, false);
        self.ended.resize(rows, false);
        self.final_obs.resize(rows * obs_dim, 0.0);
    }
}

/// A batch of environment rows the trainer collects rollouts from. The tracking task (N worlds of
/// two characters, one row per character) implements it; so does the test's point-mass task.
///
/// Determinism contract, for exact resume: everything the environment does after `reset(seed)` is a
/// function of the seed, the state restored by `load_state`, and the actions it is given.
pub trait RolloutEnv {
    fn obs_dim(&self) -> usize;
    fn act_dim(&self) -> usize;
    /// Rows stepped together (e.g. 2 characters x N worlds).
    fn rows(&self) -> usize;
    /// Starts a fresh episode on every row. Called at the start of training and after every checkpoint.
    fn reset(&mut self, seed: u64) -> Result<()>;
    /// Current raw observations, `rows x obs_dim`.
    fn observe(&mut self, obs: &mut [f32]) -> Result<()>;
    /// Applies `rows x act_dim` actions, advances one control step, fills `out`, and restarts the
    /// episodes that ended (their observation before the restart goes to `out.final_obs`).
    fn step(&mut self, actions: &[f32], out: &mut StepOutput) -> Result<()>;
    /// PNN baseline: train on data subset `stage` from now on.
    fn set_stage(&mut self, _stage: usize) -> Result<()> {
        Ok(())
    }
    /// The largest reward one step can give, if bounded: a time-out's bootstrap value is then clamped
    /// to `max_reward / (1 - gamma)`, the most any return can be. Without the clamp the critic diverged
    /// on the hand-shake pair (value loss 2 -> 1e5 in 95 updates): every 2.5 s episode ends in a
    /// time-out whose target is the critic's own guess, and an overestimate there fed on itself.
    fn max_reward(&self) -> Option<f32> {
        None
    }
    /// Long-lived state beyond the episodes (e.g. motion-sampler statistics), saved in checkpoints.
    fn save_state(&self) -> Vec<u8> {
        Vec::new()
    }
    fn load_state(&mut self, _bytes: &[u8]) -> Result<()> {
        Ok(())
    }
}

/// One minibatch of a rollout as tensors (observations already normalised when collected).
pub struct Minibatch {
    pub obs: Tensor,
    pub actions: Tensor,
    pub old_logp: Tensor,
    pub advantages: Tensor,
    pub returns: Tensor,
    /// [B, 1]: 1 where the active progressive expert served the sample.
    pub route: Tensor,
    /// V(s) when the rollout was collected, for the clipped value loss; `None`: unclipped.
    pub old_values: Option<Tensor>,
}

/// The loss terms of one minibatch.
pub struct Losses {
    pub total: Tensor,
    pub policy: f64,
    pub value: f64,
    pub entropy: f64,
    pub adapter: f64,
    pub approx_kl: f64,
    pub clip_fraction: f64,
}

/// Weights and clip of the PPO objective.
#[derive(Clone, Copy, Debug)]
pub struct LossWeights {
    pub clip: f64,
    /// Value-loss clip (absolute, in return units); 0: plain squared error.
    pub value_clip: f64,
    pub value: f64,
    pub entropy: f64,
    pub adapter: f64,
}

/// log N(a; mean, exp(log_std)^2) summed over action dimensions: [B].
pub fn gaussian_log_prob(actions: &Tensor, mean: &Tensor, log_std: &Tensor) -> Result<Tensor> {
    let d = actions.dim(1)? as f64;
    let z = actions.sub(mean)?.broadcast_div(&log_std.exp()?)?;
    let quad = (z.sqr()?.sum(1)? * -0.5)?;
    Ok((quad.broadcast_sub(&log_std.sum_all()?)? - 0.5 * d * (2.0 * std::f64::consts::PI).ln())?)
}

/// How a minibatch's terms are reduced over its samples.
#[derive(Clone, Copy, Debug)]
pub enum Reduce {
    /// Means over this minibatch, advantages normalised by its own moments: one process.
    Mean,
    /// This rank's share of a minibatch spread over the ranks of a data-parallel run: sums divided
    /// by the whole minibatch's size `n`, advantages normalised by the whole minibatch's moments, and
    /// the parameter-only terms (entropy, adapter loss) weighted by this rank's share of the samples,
    /// so the ranks' shares add up to the one-process loss (src/ppo/shard.rs).
    Shard {
        adv_mean: f64,
        adv_std: f64,
        n: usize,
    },
}

/// The PPO loss on a minibatch: clipped surrogate on per-minibatch normalised advantages, squared
/// value error, entropy bonus, and the progressive adapter-usage loss.
pub fn loss(policy: &Policy, mb: &Minibatch, w: LossWeights) -> Result<Losses> {
    loss_reduced(policy, mb, w, Reduce::Mean)
}

/// [`loss`] with the reduction given.
pub fn loss_reduced(
    policy: &Policy,
    mb: &Minibatch,
    w: LossWeights,
    reduce: Reduce,
) -> Result<Losses> {
    let mean = policy.mean(&mb.obs, &mb.route, Grad::Track)?;
    let log_std = policy.log_std(Grad::Track);
    let d = mean.dim(1)? as f64;
    let logp = gaussian_log_prob(&mb.actions, &mean, &log_std)?;
    let log_ratio = (&logp - &mb.old_logp)?;
    let ratio = log_ratio.exp()?;
    let local_n = mb.advantages.dim(0)?;
    let (over_samples, share) = match reduce {
        Reduce::Mean => (None, 1.0),
        Reduce::Shard { n, .. } => (Some(n as f64), local_n as f64 / n as f64),
    };
    let average = |t: &Tensor| -> candle_core::Result<Tensor> {
        match over_samples {
            None => t.mean_all(),
            Some(n) => t.sum_all()? / n,
        }
    };

    let adv = &mb.advantages;
    let adv = match reduce {
        Reduce::Mean => {
            let adv_mean = adv.mean_all()?;
            let adv_std = adv.broadcast_sub(&adv_mean)?.sqr()?.mean_all()?.sqrt()?;
            adv.broadcast_sub(&adv_mean)?
                .broadcast_div(&(adv_std + 1e-8)?)?
        }
        Reduce::Shard {
            adv_mean, adv_std, ..
        } => adv.affine(1.0 / (adv_std + 1e-8), -adv_mean / (adv_std + 1e-8))?,
    };
    let unclipped = (&ratio * &adv)?;
    let clipped = (ratio.clamp(1.0 - w.clip, 1.0 + w.clip)? * &adv)?;
    let policy_loss = average(&unclipped.minimum(&clipped)?)?.neg()?;

    let value = policy.value(&mb.obs, Grad::Track)?;
    let unclipped_sq = value.sub(&mb.returns)?.sqr()?;
    // PPO's clipped value loss (as rl_games, which PHC uses): the larger of the plain error and the error
    // of a prediction kept within value_clip of the rollout's, so one update cannot carry the critic far
    // from the values its own targets were built from.
    let value_loss = match (&mb.old_values, w.value_clip > 0.0) {
        (Some(old), true) => {
            let moved = value.sub(old)?.clamp(-w.value_clip, w.value_clip)?;
            let clipped_sq = old.add(&moved)?.sub(&mb.returns)?.sqr()?;
            average(&unclipped_sq.maximum(&clipped_sq)?)?
        }
        _ => average(&unclipped_sq)?,
    };
    let mut entropy = (log_std.sum_all()? + 0.5 * d * (1.0 + (2.0 * std::f64::consts::PI).ln()))?;
    if over_samples.is_some() {
        entropy = (entropy * share)?;
    }

    let mut total = ((&policy_loss + (&value_loss * w.value)?)? - (&entropy * w.entropy)?)?;
    let mut adapter = 0.0;
    if let Some(mut la) = policy.adapter_loss()? {
        if over_samples.is_some() {
            la = (la * share)?;
        }
        adapter = la.to_scalar::<f32>()? as f64;
        total = (total + (la * w.adapter)?)?;
    }

    // Diagnostics (no gradient): KL estimate (ratio - 1) - log ratio, and the clipped share.
    let kl = average(&((ratio.detach() - 1.0)? - log_ratio.detach())?)?.to_scalar::<f32>()? as f64;
    let outside = average(
        &ratio
            .detach()
            .affine(1.0, -1.0)?
            .abs()?
            .gt(w.clip)?
            .to_dtype(candle_core::DType::F32)?,
    )?;
    Ok(Losses {
        total,
        policy: policy_loss.to_scalar::<f32>()? as f64,
        value: value_loss.to_scalar::<f32>()? as f64,
        entropy: entropy.to_scalar::<f32>()? as f64,
        adapter,
        approx_kl: kl,
        clip_fraction: outside.to_scalar::<f32>()? as f64,
    })
}
