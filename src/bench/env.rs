//! `duet-train bench env`: control steps per second of one two-character world, physics alone and
//! as the full task (observation, reward, termination, a batched policy forward), on 1 and 2 threads.

use std::sync::Arc;
use std::time::Instant;

use anyhow::Result;
use candle_core::Device;
use serde_json::json;

use crate::humanoid::{Humanoid, NUM_DOFS};
use crate::motion::library::{MotionLibrary, SamplingStrategy};
use crate::policy::{Policy, PolicySpec};
use crate::ppo::{RolloutEnv, StepOutput};
use crate::sim::{Character, SimConfig, World};
use crate::task::env::{pose_of, references, TrackingEnv};
use crate::task::{ObsLayout, TaskConfig, OBS_DIM};
use crate::train_config::TrainConfig;

pub struct EnvBench {
    /// Worlds stepped together (rows = 2 x worlds).
    pub worlds: usize,
    /// Control steps per world timed in each configuration.
    pub steps: usize,
}

impl Default for EnvBench {
    fn default() -> Self {
        EnvBench { worlds: 16, steps: 150 }
    }
}

/// Physics alone: one world tracking clip 0 with PD targets at the reference, single thread.
fn physics_only(lib: &MotionLibrary, h: &Humanoid, sim: &SimConfig, steps: usize) -> f64 {
    let mut world = World::new(h, sim);
    let dt = 1.0 / sim.control_hz;
    let duration = lib.clips[0].clip.duration();
    let start_refs = references(lib, 0, 0.0);
    for c in Character::ALL {
        world.set_pose(c, &pose_of(&start_refs[c.index()]));
    }
    // The reference targets are precomputed so the timing is the simulation's alone.
    let n = ((duration / dt) as usize).max(1);
    let targets: Vec<[Vec<f64>; 2]> = (0..n).map(|k| references(lib, 0, (k + 1) as f64 * dt).map(|r| r.hinge_angle.to_vec())).collect();
    let t0 = Instant::now();
    for k in 0..steps {
        if k % n == 0 {
            for c in Character::ALL {
                world.set_pose(c, &pose_of(&start_refs[c.index()]));
            }
        }
        for c in Character::ALL {
            world.set_pd_targets(c, &targets[k % n][c.index()]);
        }
        world.step_control();
    }
    steps as f64 / t0.elapsed().as_secs_f64()
}

/// The full task on `threads` threads: world-steps per second.
fn task_steps(lib: &Arc<MotionLibrary>, h: &Humanoid, sim: &SimConfig, bench: &EnvBench, threads: usize) -> Result<f64> {
    let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build()?;
    pool.install(|| -> Result<f64> {
        let task = TaskConfig::default();
        let mut env = TrackingEnv::new(lib.clone(), h, sim, &task, SamplingStrategy::Uniform, bench.worlds);
        let cfg = TrainConfig::default();
        let spec = PolicySpec::from_train_config(&cfg, OBS_DIM, NUM_DOFS, &h.hash(), &ObsLayout::hash());
        let policy = Policy::new(spec, 1, &Device::Cpu)?;
        env.reset(7)?;
        let rows = env.rows();
        let mut obs = vec![0.0f32; rows * OBS_DIM];
        let mut out = StepOutput::default();
        let t0 = Instant::now();
        for _ in 0..bench.steps {
            env.observe(&mut obs)?;
            let actions = policy.act(&obs)?;
            env.step(&actions, &mut out)?;
        }
        Ok((bench.steps * bench.worlds) as f64 / t0.elapsed().as_secs_f64())
    })
}

pub fn run(lib: Arc<MotionLibrary>, h: &Humanoid, sim: &SimConfig, bench: &EnvBench) -> Result<serde_json::Value> {
    let physics = physics_only(&lib, h, sim, bench.steps * 4);
    let one = task_steps(&lib, h, sim, bench, 1)?;
    let two = task_steps(&lib, h, sim, bench, 2)?;
    println!("| figure | control steps/s (one world, both characters) |");
    println!("|---|---|");
    println!("| physics only, 1 thread | {physics:.0} |");
    println!("| task (obs, reward, policy forward), 1 thread, {} worlds | {one:.0} |", bench.worlds);
    println!("| task, 2 threads | {two:.0} |");
    Ok(json!({
        "physics_only_steps_per_s": physics,
        "env_steps_per_s_1t": one,
        "env_steps_per_s_2t": two,
        "overhead_ratio": one / physics,
        "thread_scaling": two / one,
        "worlds": bench.worlds,
        "clip": lib.clips[0].name,
    }))
}
