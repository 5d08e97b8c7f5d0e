//! `duet-train bench train`: end-to-end training throughput (rollouts and PPO updates together) of a
//! training config on the tracking task, on all the cores rayon is given.

use std::sync::Arc;
use std::time::Instant;

use anyhow::Result;
use candle_core::Device;
use serde_json::json;

use crate::humanoid::{Humanoid, NUM_DOFS};
use crate::motion::library::MotionLibrary;
use crate::ppo::Trainer;
use crate::sim::SimConfig;
use crate::task::env::TrackingEnv;
use crate::task::{ObsLayout, OBS_DIM};
use crate::train_config::TrainConfig;

/// Runs one warm-up update, then `updates` timed ones, and reports samples/s and where the time went.
pub fn run(
    lib: Arc<MotionLibrary>,
    h: &Humanoid,
    sim: &SimConfig,
    cfg: &TrainConfig,
    updates: usize,
) -> Result<serde_json::Value> {
    let mut env = TrackingEnv::new(
        lib.clone(),
        h,
        sim,
        &cfg.task,
        cfg.task.strategy(),
        cfg.task.worlds,
    );
    let spec = cfg.policy_spec(OBS_DIM, NUM_DOFS, &h.hash(), &ObsLayout::hash());
    let mut trainer = Trainer::new(cfg.trainer(), spec, &Device::Cpu)?;
    trainer.reset_env(&mut env)?;
    trainer.update(&mut env)?;
    let (mut samples, mut rollout_s, mut update_s) = (0u64, 0.0, 0.0);
    let t0 = Instant::now();
    for _ in 0..updates.max(1) {
        let before = trainer.progress.samples;
        let s = trainer.update(&mut env)?;
        samples += s.samples - before;
        rollout_s += s.rollout_s;
        update_s += s.update_s;
    }
    let wall = t0.elapsed().as_secs_f64();
    let samples_per_s = samples as f64 / wall;
    let threads = rayon::current_num_threads();
    println!("| figure | value |");
    println!("|---|---|");
    println!(
        "| network | {} {:?}, critic {:?} |",
        cfg.network.arch.name(),
        cfg.network.hidden,
        cfg.network.critic_hidden
    );
    println!(
        "| update | {} samples ({} worlds x 2 x horizon {}), {} epochs of minibatch {} |",
        samples / updates.max(1) as u64,
        cfg.task.worlds,
        cfg.ppo.horizon,
        cfg.ppo.epochs,
        cfg.ppo.minibatch_size
    );
    println!("| rollout (physics, task, policy forward) | {rollout_s:.2} s |");
    println!("| PPO update | {update_s:.2} s |");
    println!("| samples/s ({threads} threads) | {samples_per_s:.0} |");
    Ok(json!({
        "bench": "train",
        "samples_per_s": samples_per_s,
        "update_share": update_s / wall,
        "rollout_share": rollout_s / wall,
        "samples": samples,
        "updates": updates,
        "wall_s": wall,
        "threads": threads,
        "arch": cfg.network.arch.name(),
        "hidden": cfg.network.hidden,
        "minibatch": cfg.ppo.minibatch_size,
        "epochs": cfg.ppo.epochs,
        "worlds": cfg.task.worlds,
        "clips": lib.clips.len(),
        "load_average": super::update::load_average(),
    }))
}
