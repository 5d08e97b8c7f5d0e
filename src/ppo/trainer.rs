//! The training loop: collect a rollout, estimate advantages, run PPO epochs, train the gating network,
//! grow the expert set, checkpoint. All randomness comes from one ChaCha stream whose state is saved in
//! every checkpoint, so a resumed run continues exactly as the uninterrupted one would.

use std::path::Path;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::Instant;

use candle_core::{DType, Device, Tensor};
use rand::seq::SliceRandom;
use rand::{Rng, RngCore, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::StandardNormal;
use serde::Serialize;

use super::adam::{clip_factor, Adam, Gradients};
use super::config::TrainerConfig;
use super::shard::{self, Layout};
use super::{
    gae, gaussian_log_prob, loss_reduced, LossWeights, Minibatch, Reduce, RolloutEnv, StepOutput,
};
use crate::collective::{Collective, Single};
use crate::policy::config::Arch;
use crate::policy::experts::{stagnated, Gating};
use crate::policy::normalizer::BatchMoments;
use crate::policy::{layers::Grad, Policy, PolicySpec};
use crate::{Error, Result};

/// Figures of one update, for the progress display, the metrics CSV and the curves.
#[derive(Clone, Debug, Default, Serialize)]
pub struct UpdateStats {
    pub update: u64,
    pub samples: u64,
    pub mean_reward: f64,
    pub mean_track_reward: f64,
    /// Episodes that ended in this rollout, and how many of them by early termination.
    pub episodes_ended: usize,
    pub terminated: usize,
    pub policy_loss: f64,
    pub value_loss: f64,
    pub entropy: f64,
    pub adapter_loss: f64,
    pub gating_loss: f64,
    pub approx_kl: f64,
    pub clip_fraction: f64,
    pub grad_norm: f64,
    /// Minibatches skipped because a gradient was not finite (the parameters stay as they were).
    pub skipped_minibatches: usize,
    /// Routed fraction beta_k (1 when not progressive), mean over the rollout.
    pub beta: f64,
    /// Mean predicted reward of the active expert (progressive), the stagnation signal.
    pub predicted_active: f64,
    pub experts_in_use: usize,
    /// A new expert (column) was activated after this update.
    pub activated: bool,
    pub rollout_s: f64,
    pub update_s: f64,
    /// Adam step size after this update (moves under the KL-adaptive schedule).
    pub learning_rate: f64,
    /// Largest critic value a time-out was bootstrapped from (before the `max_reward` clamp); NaN if none.
    pub bootstrap_max: f64,
    /// Mean action sigma of the active expert after this update (rad).
    pub action_std: f64,
}

/// Everything besides tensors that a checkpoint restores.
#[derive(Clone, Debug, Default, PartialEq, Serialize, serde::Deserialize)]
pub struct Progress {
    pub updates: u64,
    pub samples: u64,
    /// PNN data subset being trained (`pnn.columns`: the composer's stage, on the whole data).
    pub stage: usize,
    /// Seed of the last environment reset.
    pub env_seed: u64,
    /// Active expert's predicted reward per update since its activation.
    pub predicted_history: Vec<f64>,
    /// Updates after which an expert was activated (for the reward figure).
    pub activations: Vec<u64>,
    /// Current step size under the KL-adaptive schedule; 0 until the first step (then `ppo.learning_rate`).
    #[serde(default)]
    pub learning_rate: f64,
    /// Processes the run trains on (data-parallel ranks); 0 in checkpoints from before there were any,
    /// which were single-process runs. A run resumes with as many as it had.
    #[serde(default)]
    pub ranks: usize,
}

/// The rollout of one update, time-major (`t * rows + row`).
#[derive(Default)]
struct Rollout {
    raw_obs: Vec<f32>,
    obs: Vec<Tensor>,
    actions: Vec<f32>,
    logp: Vec<f32>,
    values: Vec<f32>,
    rewards: Vec<f32>,
    track: Vec<f32>,
    dones: Vec<bool>,
    route: Vec<f32>,
    chain: Vec<usize>,
}

pub struct Trainer {
    pub cfg: TrainerConfig,
    pub policy: Policy,
    pub progress: Progress,
    pub(crate) adam: Adam,
    pub(crate) gating_adam: Adam,
    pub(crate) rng: ChaCha8Rng,
    step_out: StepOutput,
    obs_buf: Vec<f32>,
    /// The ranks this trainer trains with ([`Single`] unless [`Trainer::with_collective`]).
    comm: Arc<dyn Collective>,
}

impl Trainer {
    /// A fresh run: parameters from `cfg.seed`.
    pub fn new(cfg: TrainerConfig, spec: PolicySpec, device: &Device) -> Result<Trainer> {
        let policy = Policy::new(spec, cfg.seed, device)?;
        let rng = ChaCha8Rng::seed_from_u64(cfg.seed.wrapping_add(0x5eed));
        Ok(Trainer::assemble(cfg, policy, Progress::default(), rng))
    }

    pub(crate) fn assemble(
        cfg: TrainerConfig,
        policy: Policy,
        progress: Progress,
        rng: ChaCha8Rng,
    ) -> Trainer {
        let p = &cfg.ppo;
        let adam = Adam::new(p.adam_beta1, p.adam_beta2, p.adam_eps);
        let gating_adam = Adam::new(p.adam_beta1, p.adam_beta2, p.adam_eps);
        Trainer {
            cfg,
            policy,
            progress,
            adam,
            gating_adam,
            rng,
            step_out: StepOutput::default(),
            obs_buf: Vec::new(),
            comm: Arc::new(Single),
        }
    }

    /// Trains as one rank of a data-parallel run (src/ppo/shard.rs). Every rank must be built with the
    /// same config and seed, or resumed from the same checkpoint, which must have as many ranks.
    pub fn with_collective(mut self, comm: Arc<dyn Collective>) -> Result<Trainer> {
        let had = self.progress.ranks.max(1);
        if self.progress.updates > 0 && had != comm.size() {
            return Err(Error::resume(
                "--resume",
                format!(
                    "the run was trained on {had} rank(s); resume it with as many, not {}",
                    comm.size()
                ),
            ));
        }
        self.progress.ranks = comm.size();
        self.comm = comm;
        Ok(self)
    }

    /// This trainer's rank (0 for one process): only rank 0 writes files.
    pub fn rank(&self) -> usize {
        self.comm.rank()
    }

    /// Starts fresh episodes on every row with a seed drawn from the run's stream.
    pub fn reset_env(&mut self, env: &mut dyn RolloutEnv) -> Result<()> {
        self.progress.env_seed = self.rng.next_u64();
        self.apply_env_seed(env)
    }

    pub(crate) fn apply_env_seed(&mut self, env: &mut dyn RolloutEnv) -> Result<()> {
        if self.cfg.network.arch == Arch::Pnn {
            env.set_stage(self.progress.stage)?;
        }
        env.reset(self.progress.env_seed)
    }

    /// Trains until `ppo.total_samples`, checkpointing into `ckpt_dir` every `checkpoint.every_updates`
    /// updates and when `stop` is raised (Ctrl-C), after which it returns. `env` must have been reset
    /// by [`Trainer::reset_env`] (fresh run) or restored by [`Trainer::resume`].
    pub fn run(
        &mut self,
        env: &mut dyn RolloutEnv,
        ckpt_dir: Option<&Path>,
        stop: &AtomicBool,
        on_update: &mut dyn FnMut(&UpdateStats, &Policy),
    ) -> Result<()> {
        while self.progress.samples < self.cfg.ppo.total_samples {
            let stats = self.update(env)?;
            on_update(&stats, &self.policy);
            let stopping = self.comm.any(stop.load(Ordering::SeqCst));
            if let Some(dir) = ckpt_dir {
                if stopping || self.progress.updates % self.cfg.checkpoint.every_updates == 0 {
                    self.checkpoint(env, dir)?;
                }
            }
            if stopping {
                break;
            }
        }
        Ok(())
    }

    /// Writes a checkpoint and then starts fresh episodes from a newly drawn seed (saved in it), so a
    /// run resumed from this checkpoint sees exactly the environment the uninterrupted run sees.
    /// With several ranks, rank 0 writes it and every rank first checks that it holds rank 0's weights.
    pub fn checkpoint(&mut self, env: &mut dyn RolloutEnv, dir: &Path) -> Result<()> {
        self.progress.env_seed = self.rng.next_u64();
        if self.comm.size() > 1 {
            self.check_ranks_agree()?;
        }
        if self.comm.rank() == 0 {
            self.write_checkpoint(dir, &env.save_state())?;
        }
        self.apply_env_seed(env)
    }

    /// Every rank's weights hash against rank 0's: an error on every rank, naming those that differ.
    fn check_ranks_agree(&self) -> Result<()> {
        let hashes = self
            .comm
            .gather_u64(&[shard::weights_hash(&self.policy.named_tensors()?)?]);
        let differ: Vec<String> = hashes
            .iter()
            .enumerate()
            .filter(|(_, h)| **h != hashes[0])
            .map(|(r, _)| r.to_string())
            .collect();
        if differ.is_empty() {
            Ok(())
        } else {
            Err(Error::Mpi(format!(
                "at update {}: the weights of rank(s) {} differ from rank 0's; the ranks no longer train one policy (stopping before the checkpoint)",
                self.progress.updates,
                differ.join(", ")
            )))
        }
    }

    /// One PPO update: rollout, advantages, epochs, gating, expert schedule.
    pub fn update(&mut self, env: &mut dyn RolloutEnv) -> Result<UpdateStats> {
        let t0 = Instant::now();
        let (rows, obs_dim, act_dim) = (env.rows(), env.obs_dim(), env.act_dim());
        let spec = &self.policy.spec;
        if obs_dim != spec.obs_dim || act_dim != spec.act_dim {
            return Err(Error::setup(
                "environment",
                format!(
                    "{obs_dim} observations and {act_dim} actions, the policy {} and {}",
                    spec.obs_dim, spec.act_dim
                ),
            ));
        }
        let horizon = self.cfg.ppo.horizon;
        let mut stats = UpdateStats::default();
        let ro = self.collect(env, rows, horizon, &mut stats)?;
        let dev = self.policy.device().clone();

        let last = self.observe_normalized(env, rows)?;
        let last_values: Vec<f32> = self.policy.value(&last, Grad::Frozen)?.to_vec1()?;
        let (adv, ret) = gae(
            &ro.rewards,
            &ro.values,
            &ro.dones,
            &last_values,
            self.cfg.ppo.gamma,
            self.cfg.ppo.gae_lambda,
        );
        if self.comm.size() == 1 {
            self.policy.update_normalizer(&ro.raw_obs)?;
        } else {
            let flat = self
                .comm
                .gather_f64(&BatchMoments::of(&ro.raw_obs, obs_dim).to_flat());
            self.policy
                .merge_normalizer(&BatchMoments::combine_flat(&flat, obs_dim))?;
        }
        stats.rollout_s = t0.elapsed().as_secs_f64();

        let t1 = Instant::now();
        let m = rows * horizon;
        let all = Batch {
            obs: Tensor::cat(&ro.obs, 0)?,
            actions: Tensor::from_vec(ro.actions, (m, act_dim), &dev)?,
            logp: Tensor::from_vec(ro.logp, m, &dev)?,
            adv: Tensor::from_vec(adv, m, &dev)?,
            ret: Tensor::from_vec(ret, m, &dev)?,
            values: Tensor::from_slice(&ro.values, m, &dev)?,
            route: Tensor::from_vec(ro.route, (m, 1), &dev)?,
            track: Tensor::from_vec(ro.track, m, &dev)?,
            chain: one_hot(&ro.chain, self.policy.spec.expert_slots, &dev)?,
        };
        let layout = Layout::of(self.comm.as_ref(), rows);
        self.ppo_epochs(&all, layout, m * layout.size, &mut stats)?;
        if self.policy.gating().is_some() {
            stats.gating_loss = self.gating_epochs(&all, layout, m * layout.size)?;
        }
        stats.update_s = t1.elapsed().as_secs_f64();
        stats.learning_rate = self.step_size();
        stats.action_std = self
            .policy
            .log_std(Grad::Frozen)
            .exp()?
            .mean_all()?
            .to_scalar::<f32>()? as f64;

        self.progress.updates += 1;
        self.progress.samples += (m * layout.size) as u64;
        stats.activated = self.schedule_experts(env, stats.predicted_active)?;
        stats.update = self.progress.updates;
        stats.samples = self.progress.samples;
        stats.experts_in_use = self.policy.spec.experts_in_use;
        Ok(stats)
    }

    fn observe_normalized(&mut self, env: &mut dyn RolloutEnv, rows: usize) -> Result<Tensor> {
        self.obs_buf.resize(rows * env.obs_dim(), 0.0);
        env.observe(&mut self.obs_buf)?;
        let raw = Tensor::from_slice(&self.obs_buf, (rows, env.obs_dim()), self.policy.device())?;
        self.policy.normalize(&raw)
    }

    /// Steps the environment `horizon` times with actions sampled from the current policy.
    fn collect(
        &mut self,
        env: &mut dyn RolloutEnv,
        rows: usize,
        horizon: usize,
        stats: &mut UpdateStats,
    ) -> Result<Rollout> {
        let (obs_dim, act_dim) = (env.obs_dim(), env.act_dim());
        let dev = self.policy.device().clone();
        let gamma = self.cfg.ppo.gamma as f32;
        let mut ro = Rollout::default();
        let log_std = self.policy.log_std(Grad::Frozen);
        let std: Vec<f32> = log_std.exp()?.to_vec1()?;
        let active = self.policy.active();
        let mut actions = vec![0.0f32; rows * act_dim];
        // Every rank draws the noise of all ranks' rows and keeps its own, so the random stream (and
        // with it the minibatch shuffles) stays the same on every rank and equal to one process's.
        let (size, rank) = (self.comm.size(), self.comm.rank());
        let own = rank * rows * act_dim..(rank + 1) * rows * act_dim;
        let mut beta_sum = 0.0;
        let mut pred_sum = 0.0;
        stats.bootstrap_max = f64::NAN; // stays NaN when no episode timed out
        self.step_out.resize(rows, obs_dim);
        for _ in 0..horizon {
            let x = self.observe_normalized(env, rows)?;
            ro.raw_obs.extend_from_slice(&self.obs_buf);
            let route = if size == 1 {
                self.policy.route(&x)?
            } else {
                self.route_all_ranks(&x, rows)?
            };
            beta_sum += route.beta;
            pred_sum += route.predicted_active.unwrap_or(0.0);
            let route_t = Tensor::from_slice(&route.mask, (rows, 1), &dev)?;
            let mean = self.policy.mean(&x, &route_t, Grad::Frozen)?;
            let mean_v: Vec<f32> = mean.flatten_all()?.to_vec1()?;
            for j in 0..size * rows * act_dim {
                let z: f32 = self.rng.sample(StandardNormal);
                if own.contains(&j) {
                    let i = j - own.start;
                    actions[i] = mean_v[i] + std[i % act_dim] * z;
                }
            }
            let a_t = Tensor::from_slice(&actions, (rows, act_dim), &dev)?;
            ro.logp
                .extend(gaussian_log_prob(&a_t, &mean, &log_std)?.to_vec1::<f32>()?);
            ro.values
                .extend(self.policy.value(&x, Grad::Frozen)?.to_vec1::<f32>()?);
            ro.actions.extend_from_slice(&actions);
            ro.obs.push(x);

            env.step(&actions, &mut self.step_out)?;
            let out = &self.step_out;
            let mut reward = out.reward.clone();
            let cut: Vec<usize> = (0..rows)
                .filter(|&r| out.truncated[r] && !out.terminated[r])
                .collect();
            if !cut.is_empty() {
                // A time-out is not a failure: bootstrap the reward with the value of where it stopped.
                let fin: Vec<f32> = cut
                    .iter()
                    .flat_map(|&r| {
                        out.final_obs[r * obs_dim..(r + 1) * obs_dim]
                            .iter()
                            .copied()
                    })
                    .collect();
                let fin =
                    self.policy
                        .normalize(&Tensor::from_vec(fin, (cut.len(), obs_dim), &dev)?)?;
                let v: Vec<f32> = self.policy.value(&fin, Grad::Frozen)?.to_vec1()?;
                let cap = env
                    .max_reward()
                    .map_or(f32::INFINITY, |m| m / (1.0 - gamma));
                for (&r, v) in cut.iter().zip(v) {
                    stats.bootstrap_max = stats.bootstrap_max.max(v as f64);
                    reward[r] += gamma * v.min(cap);
                }
            }
            for r in 0..rows {
                let done = out.terminated[r] || out.truncated[r] || out.ended[r];
                stats.episodes_ended += done as usize;
                stats.terminated += out.terminated[r] as usize;
                stats.mean_reward += out.reward[r] as f64;
                stats.mean_track_reward += out.track_reward[r] as f64;
                ro.dones.push(done);
                ro.chain.push(if route.mask[r] > 0.5 || active == 0 {
                    active
                } else {
                    active - 1
                });
            }
            ro.rewards.extend(reward);
            ro.track.extend_from_slice(&out.track_reward);
            ro.route.extend_from_slice(&route.mask);
        }
        if size > 1 {
            let mut sums = [
                stats.mean_reward,
                stats.mean_track_reward,
                stats.episodes_ended as f64,
                stats.terminated as f64,
            ];
            self.comm.sum_f64(&mut sums);
            [stats.mean_reward, stats.mean_track_reward] = [sums[0], sums[1]];
            [stats.episodes_ended, stats.terminated] = [sums[2] as usize, sums[3] as usize];
            stats.bootstrap_max = self
                .comm
                .gather_f64(&[stats.bootstrap_max])
                .into_iter()
                .fold(f64::NAN, f64::max);
        }
        let n = (size * rows * horizon) as f64;
        stats.mean_reward /= n;
        stats.mean_track_reward /= n;
        stats.beta = beta_sum / horizon as f64;
        stats.predicted_active = pred_sum / horizon as f64;
        Ok(ro)
    }

    /// The routing of this rank's rows decided over all ranks' rows, as one process would route them.
    fn route_all_ranks(&self, x: &Tensor, rows: usize) -> Result<crate::policy::Route> {
        let Some(pred) = self.policy.gating_predictions(x)? else {
            return self.policy.route(x);
        };
        let slots = pred.first().map_or(0, Vec::len);
        let flat: Vec<f32> = pred.into_iter().flatten().collect();
        let everyone: Vec<Vec<f32>> = self
            .comm
            .gather_f32(&flat)
            .chunks(slots)
            .map(<[f32]>::to_vec)
            .collect();
        let mut route = self.policy.route_predicted(&everyone);
        let start = self.comm.rank() * rows;
        route.mask = route.mask[start..start + rows].to_vec();
        Ok(route)
    }

    /// The loss of one minibatch of global sample indices and its gradients: on one process as always;
    /// over several ranks, each rank's share summed (src/ppo/shard.rs). `None`: no minibatch.
    fn minibatch_gradients(
        &self,
        all: &Batch,
        layout: Layout,
        chunk: &[u32],
        weights: LossWeights,
        params: &[(String, candle_core::Var)],
    ) -> Result<(Box<dyn Gradients>, [f64; 6])> {
        let dev = self.policy.device();
        let terms = |l: &super::Losses| {
            [
                l.policy,
                l.value,
                l.entropy,
                l.adapter,
                l.approx_kl,
                l.clip_fraction,
            ]
        };
        if layout.size == 1 {
            let l = loss_reduced(
                &self.policy,
                &all.select(chunk, dev)?,
                weights,
                Reduce::Mean,
            )?;
            return Ok((Box::new(l.total.backward()?), terms(&l)));
        }
        let local = layout.local_indices(chunk);
        let mb = if local.is_empty() {
            None
        } else {
            Some(all.select(&local, dev)?)
        };
        let (adv_mean, adv_std) = shard::advantage_moments(
            mb.as_ref().map(|m| &m.advantages),
            chunk.len(),
            self.comm.as_ref(),
        )?;
        let reduce = Reduce::Shard {
            adv_mean,
            adv_std,
            n: chunk.len(),
        };
        let (grads, mut sums) = match mb {
            Some(mb) => {
                let l = loss_reduced(&self.policy, &mb, weights, reduce)?;
                (Some(l.total.backward()?), terms(&l))
            }
            None => (None, [0.0; 6]),
        };
        let summed = shard::sum_gradients(params, grads.as_ref(), &mut sums, self.comm.as_ref())?;
        Ok((Box::new(summed), sums))
    }

    /// `ppo.epochs` passes over the rollout in shuffled minibatches (`m` samples over all ranks).
    fn ppo_epochs(
        &mut self,
        all: &Batch,
        layout: Layout,
        m: usize,
        stats: &mut UpdateStats,
    ) -> Result<()> {
        let p = self.cfg.ppo.clone();
        let weights = LossWeights {
            clip: p.clip,
            value_clip: p.value_clip,
            value: p.value_coef,
            entropy: p.entropy_coef,
            adapter: self.cfg.progressive.adapter_loss_weight,
        };
        let groups = self.policy.trainable_groups();
        let params: Vec<(String, candle_core::Var)> = groups.iter().flatten().cloned().collect();
        // Critic warm-up (`ppo.critic_warmup_updates`): the actor stays as it is, only the critic steps.
        let warming = self.progress.updates < p.critic_warmup_updates;
        let mut n = 0.0;
        let mut order: Vec<u32> = (0..m as u32).collect();
        for _ in 0..p.epochs {
            order.shuffle(&mut self.rng);
            for chunk in order.chunks(p.minibatch_size.min(m)) {
                let (grads, [policy, value, entropy, adapter, approx_kl, clip_fraction]) =
                    self.minibatch_gradients(all, layout, chunk, weights, &params)?;
                let grads = grads.as_ref();
                let clips = [
                    clip_factor(&groups[0], grads, p.max_grad_norm)?,
                    clip_factor(&groups[1], grads, p.max_grad_norm)?,
                ];
                if clips.iter().any(|(norm, _)| !norm.is_finite()) {
                    stats.skipped_minibatches += 1;
                    continue;
                }
                let actor_lr = self.step_size();
                let critic_lr = if p.critic_learning_rate > 0.0 {
                    p.critic_learning_rate
                } else {
                    actor_lr
                };
                for ((group, (_, factor)), lr) in groups
                    .iter()
                    .zip(clips)
                    .zip([actor_lr, critic_lr])
                    .skip(warming as usize)
                {
                    self.adam.step(group, grads, lr, factor)?;
                }
                n += 1.0;
                stats.policy_loss += policy;
                stats.value_loss += value;
                stats.entropy += entropy;
                stats.adapter_loss += adapter;
                stats.approx_kl += approx_kl;
                stats.clip_fraction += clip_fraction;
                stats.grad_norm += clips[0].0;
            }
        }
        if n > 0.0 {
            for v in [
                &mut stats.policy_loss,
                &mut stats.value_loss,
                &mut stats.entropy,
                &mut stats.adapter_loss,
                &mut stats.approx_kl,
                &mut stats.clip_fraction,
                &mut stats.grad_norm,
            ] {
                *v /= n;
            }
            if !warming {
                self.adapt_step_size(stats.approx_kl);
            }
        }
        Ok(())
    }

    /// The Adam step size for the next minibatch.
    fn step_size(&mut self) -> f64 {
        if self.progress.learning_rate <= 0.0 {
            self.progress.learning_rate = self.cfg.ppo.learning_rate;
        }
        self.progress.learning_rate
    }

    /// The adaptive schedule of `PpoConfig::desired_kl`, once per update on the update's mean KL. (Per
    /// minibatch, as rl_games does, it oscillated here: the KL to the rollout policy only grows within an
    /// update, so a cut step size cannot bring it back and the next update restarts from a tiny one.)
    /// The value lives in `Progress` so a resumed run continues with it.
    fn adapt_step_size(&mut self, approx_kl: f64) {
        let target = self.cfg.ppo.desired_kl;
        if target <= 0.0 || !approx_kl.is_finite() {
            return;
        }
        let lr = &mut self.progress.learning_rate;
        if approx_kl > 2.0 * target {
            *lr = (*lr / 1.5).max(1e-6);
        } else if approx_kl < 0.5 * target {
            *lr = (*lr * 1.5).min(1e-2);
        }
    }

    /// Trains the gating network on its own loss against the observed tracking rewards.
    fn gating_epochs(&mut self, all: &Batch, layout: Layout, m: usize) -> Result<f64> {
        let p = self.cfg.ppo.clone();
        let vars = self.policy.gating_vars();
        let lr = self.cfg.progressive.gating_learning_rate;
        let mut order: Vec<u32> = (0..m as u32).collect();
        let (mut sum, mut n) = (0.0, 0.0);
        for _ in 0..p.epochs {
            order.shuffle(&mut self.rng);
            for chunk in order.chunks(p.minibatch_size.min(m)) {
                let (grads, l) = self.gating_gradients(all, layout, chunk, &vars)?;
                let (norm, factor) = clip_factor(&vars, grads.as_ref(), p.max_grad_norm)?;
                if !norm.is_finite() {
                    continue;
                }
                self.gating_adam.step(&vars, grads.as_ref(), lr, factor)?;
                sum += l;
                n += 1.0;
            }
        }
        Ok(if n > 0.0 { sum / n } else { 0.0 })
    }

    /// The gating loss of one minibatch and its gradients, over all ranks as in [`Trainer::minibatch_gradients`].
    /// The loss is the root of a sum, so each rank's share of the sum is differentiated, the shares'
    /// gradients summed, and the chain rule's 1 / (2 L) applied to the sum.
    fn gating_gradients(
        &self,
        all: &Batch,
        layout: Layout,
        chunk: &[u32],
        vars: &[(String, candle_core::Var)],
    ) -> Result<(Box<dyn Gradients>, f64)> {
        let dev = self.policy.device();
        let gating = self
            .policy
            .gating()
            .expect("progressive policy has a gating network");
        let select = |idx: &[u32]| -> Result<(Tensor, Tensor, Tensor)> {
            let idx = Tensor::from_slice(idx, idx.len(), dev)?;
            let pred = gating.predict(&all.obs.index_select(&idx, 0)?, Grad::Track)?;
            Ok((
                pred,
                all.track.index_select(&idx, 0)?,
                all.chain.index_select(&idx, 0)?,
            ))
        };
        if layout.size == 1 {
            let (pred, track, chain) = select(chunk)?;
            let l = Gating::loss(&pred, &track, &chain)?;
            return Ok((Box::new(l.backward()?), l.to_scalar::<f32>()? as f64));
        }
        let local = layout.local_indices(chunk);
        let slots = self.policy.spec.expert_slots;
        let picked = if local.is_empty() {
            None
        } else {
            Some(select(&local)?)
        };
        let mut counts = match &picked {
            Some((_, _, chain)) => chain.sum(0)?.to_vec1::<f32>()?,
            None => vec![0.0; slots],
        };
        self.comm.sum_f32(&mut counts);
        let counts = Tensor::from_vec(counts, slots, dev)?;
        let (grads, mut sq) = match picked {
            Some((pred, track, chain)) => {
                let part = Gating::squared_loss(&pred, &track, &chain, &counts)?;
                let value = part.to_scalar::<f32>()? as f64;
                (Some(part.backward()?), [value])
            }
            None => (None, [0.0]),
        };
        let mut summed = shard::sum_gradients(vars, grads.as_ref(), &mut sq, self.comm.as_ref())?;
        let l = sq[0].sqrt();
        let chain_rule = 0.5 / l.max(1e-12);
        for g in summed.0.values_mut() {
            *g = (&*g * chain_rule)?;
        }
        Ok((Box::new(summed), l))
    }

    /// Progressive: activate the next expert when the active one's predicted reward stagnates.
    /// PNN: the next column and data subset after each equal share of the columns' budget, then the
    /// composer on the whole data.
    fn schedule_experts(
        &mut self,
        env: &mut dyn RolloutEnv,
        predicted_active: f64,
    ) -> Result<bool> {
        let activated = match self.cfg.network.arch {
            Arch::Progressive => {
                self.progress.predicted_history.push(predicted_active);
                let g = &self.cfg.progressive;
                stagnated(
                    &self.progress.predicted_history,
                    g.stagnation_window,
                    g.stagnation_threshold,
                ) && self.policy.activate_next_expert()?
            }
            Arch::Pnn => {
                // Each column gets its share; then the composer (stage `columns`), if configured.
                let due = self.progress.samples
                    >= self
                        .cfg
                        .pnn
                        .stage_end(self.cfg.ppo.total_samples, self.progress.stage);
                let next = due
                    && self.progress.stage + 1 < self.cfg.pnn.columns
                    && self.policy.activate_next_expert()?;
                let composer = due
                    && !next
                    && self.progress.stage + 1 == self.cfg.pnn.columns
                    && self.policy.start_composer()?;
                if next || composer {
                    self.progress.stage += 1;
                    env.set_stage(self.progress.stage)?;
                }
                next || composer
            }
            Arch::Mlp | Arch::Moe => false,
        };
        if activated {
            self.progress.predicted_history.clear();
            self.progress.activations.push(self.progress.updates);
        }
        Ok(activated)
    }
}

/// The whole rollout as tensors, from which minibatches are gathered.
struct Batch {
    obs: Tensor,
    actions: Tensor,
    logp: Tensor,
    adv: Tensor,
    ret: Tensor,
    values: Tensor,
    route: Tensor,
    track: Tensor,
    chain: Tensor,
}

impl Batch {
    fn select(&self, idx: &[u32], dev: &Device) -> Result<Minibatch> {
        let idx = Tensor::from_slice(idx, idx.len(), dev)?;
        Ok(Minibatch {
            obs: self.obs.index_select(&idx, 0)?,
            actions: self.actions.index_select(&idx, 0)?,
            old_logp: self.logp.index_select(&idx, 0)?,
            old_values: Some(self.values.index_select(&idx, 0)?),
            advantages: self.adv.index_select(&idx, 0)?,
            returns: self.ret.index_select(&idx, 0)?,
            route: self.route.index_select(&idx, 0)?,
        })
    }
}

fn one_hot(chain: &[usize], slots: usize, dev: &Device) -> Result<Tensor> {
    let mut v = vec![0.0f32; chain.len() * slots];
    for (i, &c) in chain.iter().enumerate() {
        v[i * slots + c] = 1.0;
    }
    Ok(Tensor::from_vec(v, (chain.len(), slots), dev)?.to_dtype(DType::F32)?)
}
