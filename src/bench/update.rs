//! `duet-train bench update`: PPO update throughput of a network on this machine, for sizing the
//! default network (docs/learning.md). It runs the real [`Trainer::update`] on a load generator
//! environment whose observations are Gaussian noise (its cost is in the rollout time, not the update
//! time), and prints one JSON line.
//!
//! The levers: `fast-gemm` (AVX-512 GEMM) and `mimalloc` are cargo features (compare a default build
//! with `--no-default-features`); the fused LeakyReLU is switched at run time (`--stock-activation`).

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::StandardNormal;
use serde::Serialize;

use crate::policy::config::Arch;
use crate::ppo::{RolloutEnv, StepOutput, Trainer};
use crate::train_config::TrainConfig;
use crate::Result;

/// What to time: the network, the update's shape, and where it runs.
#[derive(Clone, Debug)]
pub struct BenchArgs {
    /// Hidden widths of actor and critic.
    pub hidden: Vec<usize>,
    pub minibatch: usize,
    pub epochs: usize,
    /// Environment rows per rollout step (samples per update = rows x horizon 32).
    pub rows: usize,
    /// Observation width (the tracking task's is `task::OBS_DIM`).
    pub obs_dim: usize,
    /// Timed updates (after one warm-up update).
    pub updates: usize,
    pub arch: Arch,
    /// candle_nn's LeakyReLU instead of the fused one.
    pub stock_activation: bool,
    /// Where the networks run: cpu, cuda or cuda:N (`--features cuda`; the fused LeakyReLU is CPU-only,
    /// so a GPU runs candle's).
    pub device: String,
}

#[derive(Clone, Debug, Serialize)]
pub struct BenchResult {
    pub bench: &'static str,
    pub arch: &'static str,
    pub hidden: Vec<usize>,
    pub obs_dim: usize,
    pub act_dim: usize,
    pub minibatch: usize,
    pub epochs: usize,
    pub samples_per_update: usize,
    pub threads: usize,
    pub fast_gemm: bool,
    pub mimalloc: bool,
    pub fused_leaky_relu: bool,
    pub device: String,
    /// Rollout samples per second of PPO update time (all epochs): the figure the update sets.
    pub update_samples_per_s: f64,
    /// Minibatch rows through forward + backward + Adam per second (= update_samples_per_s x epochs).
    pub gradient_samples_per_s: f64,
    /// Policy + value forward during rollouts, per row-step, microseconds.
    pub rollout_forward_us_per_sample: f64,
    /// Rollout samples per CPU-second of this process (user + system) during the timed updates: less
    /// sensitive than wall time to other processes sharing the cores (Linux only, else null).
    pub samples_per_cpu_s: Option<f64>,
    /// 1-minute load average when the benchmark ended (Linux only): how busy the machine was.
    pub load_average: Option<f64>,
}

/// CPU seconds (user + system) used by this process so far, from /proc/self/stat (clock ticks of 1/100 s).
fn process_cpu_s() -> Option<f64> {
    let stat = std::fs::read_to_string("/proc/self/stat").ok()?;
    // Fields after the parenthesised command name; utime and stime are fields 14 and 15.
    let rest = &stat[stat.rfind(')')? + 2..];
    let f: Vec<&str> = rest.split_whitespace().collect();
    let ticks: f64 = f.get(11)?.parse::<f64>().ok()? + f.get(12)?.parse::<f64>().ok()?;
    Some(ticks / 100.0)
}

pub fn load_average() -> Option<f64> {
    std::fs::read_to_string("/proc/loadavg")
        .ok()?
        .split_whitespace()
        .next()?
        .parse()
        .ok()
}

/// A load generator: Gaussian observations (drawn once into a pool and cycled, so the generator costs
/// next to nothing), a reward that depends on the action so the update has something to fit, episodes
/// of 300 steps.
struct NoiseEnv {
    rows: usize,
    obs_dim: usize,
    act_dim: usize,
    t: Vec<u32>,
    pool: Vec<f32>,
    offset: usize,
}

const POOL_ROWS: usize = 4096;

impl RolloutEnv for NoiseEnv {
    fn obs_dim(&self) -> usize {
        self.obs_dim
    }
    fn act_dim(&self) -> usize {
        self.act_dim
    }
    fn rows(&self) -> usize {
        self.rows
    }
    fn reset(&mut self, seed: u64) -> Result<()> {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        self.pool = (0..POOL_ROWS * self.obs_dim)
            .map(|_| rng.sample(StandardNormal))
            .collect();
        self.t.iter_mut().for_each(|t| *t = 0);
        Ok(())
    }
    fn observe(&mut self, obs: &mut [f32]) -> Result<()> {
        for row in obs.chunks_exact_mut(self.obs_dim) {
            let start = (self.offset % POOL_ROWS) * self.obs_dim;
            row.copy_from_slice(&self.pool[start..start + self.obs_dim]);
            self.offset += 1;
        }
        Ok(())
    }
    fn step(&mut self, actions: &[f32], out: &mut StepOutput) -> Result<()> {
        for r in 0..self.rows {
            let a = &actions[r * self.act_dim..(r + 1) * self.act_dim];
            let err = a.iter().map(|x| x * x).sum::<f32>() / self.act_dim as f32;
            out.reward[r] = (-err).exp();
            out.track_reward[r] = out.reward[r];
            self.t[r] += 1;
            out.terminated[r] = false;
            out.truncated[r] = self.t[r] >= 300;
            if out.truncated[r] {
                self.t[r] = 0;
            }
        }
        Ok(())
    }
}

/// Measures PPO update throughput; the result is also printed by the subcommand as one JSON line.
pub fn bench_update(args: &BenchArgs) -> Result<BenchResult> {
    let mut cfg = TrainConfig::default();
    cfg.network.arch = args.arch;
    let hidden = [
        args.hidden[0],
        *args.hidden.get(1).unwrap_or(&args.hidden[0]),
    ];
    cfg.network.hidden = hidden;
    cfg.network.critic_hidden = hidden;
    cfg.ppo.minibatch_size = args.minibatch;
    cfg.ppo.epochs = args.epochs;
    cfg.validate("bench-update arguments")?;
    let act_dim = crate::humanoid::NUM_DOFS;
    let spec = cfg.policy_spec(args.obs_dim, act_dim, "bench", "bench");
    let device = crate::policy::device_named(&args.device)?;
    let mut trainer = Trainer::new(cfg.trainer(), spec, &device)?;
    trainer.policy.set_fused_activation(!args.stock_activation);
    let mut env = NoiseEnv {
        rows: args.rows,
        obs_dim: args.obs_dim,
        act_dim,
        t: vec![0; args.rows],
        pool: Vec::new(),
        offset: 0,
    };
    trainer.reset_env(&mut env)?;
    trainer.update(&mut env)?;
    let (mut update_s, mut rollout_s) = (0.0, 0.0);
    let cpu_start = process_cpu_s();
    for _ in 0..args.updates.max(1) {
        let s = trainer.update(&mut env)?;
        update_s += s.update_s;
        rollout_s += s.rollout_s;
    }
    let cpu_s = cpu_start.zip(process_cpu_s()).map(|(a, b)| b - a);
    let samples = (args.rows * cfg.ppo.horizon * args.updates.max(1)) as f64;
    Ok(BenchResult {
        bench: "ppo_update",
        arch: args.arch.name(),
        hidden: hidden.to_vec(),
        obs_dim: args.obs_dim,
        act_dim,
        minibatch: args.minibatch,
        epochs: args.epochs,
        samples_per_update: args.rows * cfg.ppo.horizon,
        threads: candle_core::utils::get_num_threads(),
        fast_gemm: cfg!(feature = "fast-gemm"),
        mimalloc: cfg!(feature = "mimalloc"),
        fused_leaky_relu: !args.stock_activation && device.is_cpu(),
        device: args.device.clone(),
        update_samples_per_s: samples / update_s,
        gradient_samples_per_s: samples * args.epochs as f64 / update_s,
        rollout_forward_us_per_sample: rollout_s / samples * 1e6,
        samples_per_cpu_s: cpu_s.filter(|&c| c > 0.0).map(|c| samples / c),
        load_average: load_average(),
    })
}
