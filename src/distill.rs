//! Online distillation (DAgger; the pattern of MoCapAct, InterMimic and PULSE): the student acts in
//! the tracking task, every state a row visits is labelled with the action mean of the teacher of the
//! clip that row tracks, and the student's action mean regresses (mean squared error) onto the labels
//! of a buffer of recent samples. Supervised targets for every action dimension of every visited state
//! teach far more per sample than PPO's one scalar advantage, which is the lever of docs/learning.md.
//!
//! Early on the teacher's own action is executed on a share of the rows that falls from 1 to 0 over
//! `teacher_steer_samples` (DAgger's beta), so the buffer first holds the states the teacher visits
//! and then those the student drifts into, which only its own rollouts can show it.

use candle_core::Tensor;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};

use crate::humanoid::NUM_DOFS;
use crate::policy::layers::Grad;
use crate::policy::Policy;
use crate::ppo::adam::{clip_factor, Adam};
use crate::ppo::{RolloutEnv, StepOutput};
use crate::task::env::TrackingEnv;
use crate::task::OBS_DIM;
use crate::{Error, Result};

/// How a distillation run trains.
#[derive(Clone, Debug, PartialEq)]
pub struct DistillConfig {
    /// Student rollout samples (character-steps) to spend.
    pub total_samples: u64,
    /// Control steps per round of rollout before the student is trained on the buffer.
    pub horizon: usize,
    /// Samples the buffer holds (the newest; older ones are overwritten).
    pub buffer_samples: usize,
    pub minibatch: usize,
    /// Gradient steps per round.
    pub steps_per_round: usize,
    pub learning_rate: f64,
    /// The learning rate at the last sample: it falls linearly from `learning_rate` to this (equal:
    /// constant). A student's figures swing between evaluations at a constant rate.
    pub final_learning_rate: f64,
    pub max_grad_norm: f64,
    /// Samples over which the share of rows executing the teacher's action falls from 1 to 0.
    pub teacher_steer_samples: u64,
    /// Standard deviation of the Gaussian noise added to the executed action (states off the
    /// teacher's path, so the student learns to come back), in action units.
    pub action_noise: f64,
    /// Polyak averaging of the student's weights: after every round, average = decay * average +
    /// (1 - decay) * weights; `on_round` sees (evaluates, saves) the average, the rollouts and the
    /// training use the weights themselves. 0: off. A student's figures swing from one evaluation to
    /// the next at a constant rate (docs/learning.md); the average smooths the last 1 / (1 - decay)
    /// rounds.
    pub average_decay: f64,
    pub seed: u64,
}

impl Default for DistillConfig {
    fn default() -> Self {
        DistillConfig {
            total_samples: 1_000_000,
            horizon: 32,
            buffer_samples: 65_536,
            minibatch: 1024,
            steps_per_round: 8,
            learning_rate: 3e-4,
            final_learning_rate: 3e-4,
            max_grad_norm: 1.0,
            teacher_steer_samples: 200_000,
            action_noise: 0.05,
            average_decay: 0.0,
            seed: 1,
        }
    }
}

impl DistillConfig {
    pub fn validate(&self) -> Result<()> {
        let bad = |field: &str, msg: &str| Error::Invalid {
            file: "distill settings".into(),
            field: field.into(),
            msg: msg.into(),
        };
        if self.horizon == 0 || self.minibatch == 0 || self.steps_per_round == 0 {
            return Err(bad(
                "horizon/minibatch/steps_per_round",
                "must be at least 1",
            ));
        }
        if self.buffer_samples < self.minibatch {
            return Err(bad("buffer_samples", "must hold at least one minibatch"));
        }
        if ![
            self.learning_rate,
            self.final_learning_rate,
            self.max_grad_norm,
        ]
        .iter()
        .all(|v| *v > 0.0 && v.is_finite())
        {
            return Err(bad(
                "learning_rate/final_learning_rate/max_grad_norm",
                "must be positive",
            ));
        }
        if !(self.action_noise >= 0.0 && self.action_noise.is_finite()) {
            return Err(bad("action_noise", "must be a non-negative number"));
        }
        if !(0.0..1.0).contains(&self.average_decay) {
            return Err(bad("average_decay", "must be in [0, 1) (0: off)"));
        }
        Ok(())
    }

    /// The learning rate of a round that starts after `samples`: linear from `learning_rate` to
    /// `final_learning_rate` over the run.
    pub fn learning_rate_at(&self, samples: u64) -> f64 {
        let progress = (samples as f64 / self.total_samples as f64).min(1.0);
        self.learning_rate + (self.final_learning_rate - self.learning_rate) * progress
    }
}

/// The teachers: per clip of the environment's library, the policy whose action labels its rows.
pub struct Teachers {
    pub policies: Vec<Policy>,
    /// `of_clip[c]` = index into `policies` of clip c's teacher.
    pub of_clip: Vec<usize>,
}

impl Teachers {
    /// Labels `rows x OBS_DIM` observations whose rows track `clips`: each teacher acts on its rows.
    pub fn label(&self, obs: &[f32], clips: &[usize]) -> Result<Vec<f32>> {
        let mut labels = vec![0.0f32; clips.len() * NUM_DOFS];
        for (t, teacher) in self.policies.iter().enumerate() {
            let rows: Vec<usize> = (0..clips.len())
                .filter(|&r| self.of_clip[clips[r]] == t)
                .collect();
            if rows.is_empty() {
                continue;
            }
            let batch: Vec<f32> = rows
                .iter()
                .flat_map(|&r| obs[r * OBS_DIM..(r + 1) * OBS_DIM].iter().copied())
                .collect();
            let acts = teacher.act(&batch)?;
            for (k, &r) in rows.iter().enumerate() {
                labels[r * NUM_DOFS..(r + 1) * NUM_DOFS]
                    .copy_from_slice(&acts[k * NUM_DOFS..(k + 1) * NUM_DOFS]);
            }
        }
        Ok(labels)
    }
}

/// The newest `capacity` (observation, label) pairs.
struct Buffer {
    obs: Vec<f32>,
    labels: Vec<f32>,
    capacity: usize,
    len: usize,
    next: usize,
}

impl Buffer {
    fn new(capacity: usize) -> Buffer {
        Buffer {
            obs: vec![0.0; capacity * OBS_DIM],
            labels: vec![0.0; capacity * NUM_DOFS],
            capacity,
            len: 0,
            next: 0,
        }
    }

    fn push(&mut self, obs: &[f32], labels: &[f32]) {
        for (o, l) in obs.chunks(OBS_DIM).zip(labels.chunks(NUM_DOFS)) {
            self.obs[self.next * OBS_DIM..(self.next + 1) * OBS_DIM].copy_from_slice(o);
            self.labels[self.next * NUM_DOFS..(self.next + 1) * NUM_DOFS].copy_from_slice(l);
            self.next = (self.next + 1) % self.capacity;
            self.len = (self.len + 1).min(self.capacity);
        }
    }

    fn batch(&self, n: usize, rng: &mut ChaCha8Rng) -> (Vec<f32>, Vec<f32>) {
        let mut obs = Vec::with_capacity(n * OBS_DIM);
        let mut labels = Vec::with_capacity(n * NUM_DOFS);
        for _ in 0..n {
            let i = rng.random_range(0..self.len);
            obs.extend_from_slice(&self.obs[i * OBS_DIM..(i + 1) * OBS_DIM]);
            labels.extend_from_slice(&self.labels[i * NUM_DOFS..(i + 1) * NUM_DOFS]);
        }
        (obs, labels)
    }
}

/// What one round did.
#[derive(Clone, Debug)]
pub struct RoundStats {
    pub round: u64,
    pub samples: u64,
    /// Mean squared error of the student's mean against the labels over the round's gradient steps.
    pub loss: f64,
    /// Share of rows that executed the teacher's action this round.
    pub teacher_share: f64,
    /// The round's mean tracking reward (what the executed actions achieved).
    pub mean_track_reward: f64,
}

/// Distils `teachers` into `student` on `env` until `cfg.total_samples`; `on_round` sees every round.
/// The environment must have been reset.
pub fn distill(
    env: &mut TrackingEnv,
    student: &mut Policy,
    teachers: &Teachers,
    cfg: &DistillConfig,
    on_round: &mut dyn FnMut(&RoundStats, &Policy) -> Result<()>,
) -> Result<()> {
    cfg.validate()?;
    if student.spec.obs_dim != OBS_DIM || student.spec.act_dim != NUM_DOFS {
        return Err(Error::setup(
            "student",
            format!(
                "{} observations and {} actions, the task {OBS_DIM} and {NUM_DOFS}",
                student.spec.obs_dim, student.spec.act_dim
            ),
        ));
    }
    let rows = env.rows();
    let mut rng = ChaCha8Rng::seed_from_u64(cfg.seed);
    let noise = Normal::new(0.0, cfg.action_noise.max(1e-12)).expect("finite, positive");
    let mut buffer = Buffer::new(cfg.buffer_samples);
    let mut adam = Adam::new(0.9, 0.999, 1e-8);
    let mut obs = vec![0.0f32; rows * OBS_DIM];
    let mut out = StepOutput::default();
    let (mut samples, mut round) = (0u64, 0u64);
    let mut average: Option<Vec<Tensor>> = None;
    while samples < cfg.total_samples {
        round += 1;
        let share = if cfg.teacher_steer_samples == 0 {
            0.0
        } else {
            (1.0 - samples as f64 / cfg.teacher_steer_samples as f64).max(0.0)
        };
        let (mut steered, mut track_sum) = (0usize, 0.0f64);
        for _ in 0..cfg.horizon {
            env.observe(&mut obs)?;
            let clips = env.row_clips();
            let labels = teachers.label(&obs, &clips)?;
            let own = student.act(&obs)?;
            let mut exec = Vec::with_capacity(rows * NUM_DOFS);
            for r in 0..rows {
                let teacher_acts = rng.random::<f64>() < share;
                steered += teacher_acts as usize;
                let src = if teacher_acts { &labels } else { &own };
                for d in 0..NUM_DOFS {
                    let n = if cfg.action_noise > 0.0 {
                        noise.sample(&mut rng) as f32
                    } else {
                        0.0
                    };
                    exec.push(src[r * NUM_DOFS + d] + n);
                }
            }
            student.update_normalizer(&obs)?;
            buffer.push(&obs, &labels);
            env.step(&exec, &mut out)?;
            track_sum += out.track_reward.iter().map(|v| *v as f64).sum::<f64>();
            samples += rows as u64;
        }
        let vars: Vec<_> = student.trainable_groups()[0]
            .iter()
            .filter(|(name, _)| !name.contains("log_std"))
            .cloned()
            .collect();
        let mut loss_sum = 0.0;
        let learning_rate = cfg.learning_rate_at(samples);
        for _ in 0..cfg.steps_per_round {
            let n = cfg.minibatch.min(buffer.len);
            let (bo, bl) = buffer.batch(n, &mut rng);
            let x = student.normalize(&Tensor::from_vec(bo, (n, OBS_DIM), student.device())?)?;
            let y = Tensor::from_vec(bl, (n, NUM_DOFS), student.device())?;
            let all = Tensor::ones((n, 1), candle_core::DType::F32, student.device())?;
            let mean = student.mean(&x, &all, Grad::Track)?;
            let loss = (mean - y)?.sqr()?.mean_all()?;
            loss_sum += loss.to_scalar::<f32>()? as f64;
            let grads = loss.backward()?;
            let (_, factor) = clip_factor(&vars, &grads, cfg.max_grad_norm)?;
            adam.step(&vars, &grads, learning_rate, factor)?;
        }
        let stats = RoundStats {
            round,
            samples,
            loss: loss_sum / cfg.steps_per_round as f64,
            teacher_share: steered as f64 / (rows * cfg.horizon) as f64,
            mean_track_reward: track_sum / (rows * cfg.horizon) as f64,
        };
        if cfg.average_decay > 0.0 {
            let avg = match average.take() {
                None => vars
                    .iter()
                    .map(|(_, v)| v.as_tensor().copy())
                    .collect::<candle_core::Result<Vec<_>>>()?,
                Some(avg) => avg
                    .iter()
                    .zip(&vars)
                    .map(|(a, (_, v))| {
                        (a * cfg.average_decay)? + (v.as_tensor() * (1.0 - cfg.average_decay))?
                    })
                    .collect::<candle_core::Result<Vec<_>>>()?,
            };
            // The average in the student's place while `on_round` looks, then the weights back.
            let own = vars
                .iter()
                .map(|(_, v)| v.as_tensor().copy())
                .collect::<candle_core::Result<Vec<_>>>()?;
            for ((_, v), a) in vars.iter().zip(&avg) {
                v.set(a)?;
            }
            let seen = on_round(&stats, student);
            for ((_, v), w) in vars.iter().zip(&own) {
                v.set(w)?;
            }
            seen?;
            average = Some(avg);
        } else {
            on_round(&stats, student)?;
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_learning_rate_falls_linearly_to_its_final_value_or_stays() {
        let cfg = DistillConfig {
            total_samples: 1000,
            learning_rate: 3e-4,
            final_learning_rate: 3e-5,
            ..DistillConfig::default()
        };
        assert_eq!(cfg.learning_rate_at(0), 3e-4);
        assert!((cfg.learning_rate_at(500) - 1.65e-4).abs() < 1e-12);
        assert!((cfg.learning_rate_at(1000) - 3e-5).abs() < 1e-12);
        assert!(
            (cfg.learning_rate_at(5000) - 3e-5).abs() < 1e-12,
            "past the budget it stays at the final rate"
        );
        let constant = DistillConfig::default();
        assert_eq!(
            constant.learning_rate_at(constant.total_samples / 2),
            constant.learning_rate
        );
        let bad = DistillConfig {
            final_learning_rate: 0.0,
            ..DistillConfig::default()
        };
        assert!(bad
            .validate()
            .unwrap_err()
            .to_string()
            .contains("final_learning_rate"));
    }
}
