//! `duet-train bench env`: control steps per second of one two-character world, physics alone and
//! as the full task (observation, reward, termination, a batched policy forward), on 1 and 2 threads.

use std::sync::Arc;
use std::time::Instant;

use anyhow::Result;
use candle_core::Device;
use serde_json::json;

use crate::humanoid::{Humanoid, NUM_DOFS};
use crate::motion::library::{MotionLibrary, SamplingStrategy};
use crate::policy::Policy;
use crate::ppo::{RolloutEnv, StepOutput};
use crate::sim::{Character, SimConfig, World};
use crate::task::env::TrackingEnv;
use crate::task::Goals;
use crate::task::{ObsLayout, TaskConfig, OBS_DIM};
use crate::train_config::TrainConfig;

pub struct EnvBench {
    /// Worlds stepped together (rows = 2 x worlds).
    pub worlds: usize,
    /// Control steps per world timed in each configuration.
    pub steps: usize,
    /// Rounds of the three configurations, interleaved; medians are reported (single rounds on this VM
    /// gave thread_scaling anywhere from 1.34 to 2.09).
    pub repeat: usize,
}

impl Default for EnvBench {
    fn default() -> Self {
        EnvBench {
            worlds: 16,
            steps: 150,
            repeat: 5,
        }
    }
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(|a, b| a.total_cmp(b));
    v[v.len() / 2]
}

/// Physics alone: one world tracking clip 0 with PD targets at the reference, single thread.
fn physics_only(lib: &MotionLibrary, h: &Humanoid, sim: &SimConfig, steps: usize) -> f64 {
    let mut world = World::new(h, sim);
    let dt = 1.0 / sim.control_hz;
    let duration = lib.clips[0].clip.duration();
    let start_refs = Goals::of_clip(lib, 0, 0.0).frames;
    for c in Character::ALL {
        world.set_pose(c, &start_refs[c.index()].sim_pose());
    }
    // The reference targets are precomputed so the timing is the simulation's alone.
    let n = ((duration / dt) as usize).max(1);
    let targets: Vec<[Vec<f64>; 2]> = (0..n)
        .map(|k| {
            Goals::of_clip(lib, 0, (k + 1) as f64 * dt)
                .frames
                .map(|r| r.hinge_angle.to_vec())
        })
        .collect();
    let t0 = Instant::now();
    for k in 0..steps {
        if k % n == 0 {
            for c in Character::ALL {
                world.set_pose(c, &start_refs[c.index()].sim_pose());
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
fn task_steps(
    lib: &Arc<MotionLibrary>,
    h: &Humanoid,
    sim: &SimConfig,
    bench: &EnvBench,
    threads: usize,
) -> Result<f64> {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()?;
    pool.install(|| -> Result<f64> {
        let task = TaskConfig::default();
        let mut env = TrackingEnv::new(
            lib.clone(),
            h,
            sim,
            &task,
            SamplingStrategy::Uniform,
            bench.worlds,
        );
        let cfg = TrainConfig::default();
        let spec = cfg.policy_spec(OBS_DIM, NUM_DOFS, &h.hash(), &ObsLayout::hash());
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

pub fn run(
    lib: Arc<MotionLibrary>,
    h: &Humanoid,
    sim: &SimConfig,
    bench: &EnvBench,
) -> Result<serde_json::Value> {
    let (mut physics, mut one, mut two, mut ratios, mut scalings) =
        (vec![], vec![], vec![], vec![], vec![]);
    for _ in 0..bench.repeat.max(1) {
        let p = physics_only(&lib, h, sim, bench.steps * 4);
        let t1 = task_steps(&lib, h, sim, bench, 1)?;
        let t2 = task_steps(&lib, h, sim, bench, 2)?;
        ratios.push(t1 / p);
        scalings.push(t2 / t1);
        physics.push(p);
        one.push(t1);
        two.push(t2);
    }
    let (ratio_range, scaling_range) = (
        [min(&ratios), max(&ratios)],
        [min(&scalings), max(&scalings)],
    );
    let (physics, one, two, overhead, scaling) = (
        median(physics),
        median(one),
        median(two),
        median(ratios),
        median(scalings),
    );
    println!("| figure | control steps/s (one world, both characters) |");
    println!("|---|---|");
    println!("| physics only, 1 thread | {physics:.0} |");
    println!(
        "| task (obs, reward, policy forward), 1 thread, {} worlds | {one:.0} |",
        bench.worlds
    );
    println!("| task, 2 threads | {two:.0} |");
    println!("(medians of {} interleaved rounds; per-round overhead_ratio {:.2}-{:.2}, thread_scaling {:.2}-{:.2})", bench.repeat.max(1), ratio_range[0], ratio_range[1], scaling_range[0], scaling_range[1]);
    Ok(json!({
        "physics_only_steps_per_s": physics,
        "env_steps_per_s_1t": one,
        "env_steps_per_s_2t": two,
        "overhead_ratio": overhead,
        "thread_scaling": scaling,
        "overhead_ratio_range": ratio_range,
        "thread_scaling_range": scaling_range,
        "rounds": bench.repeat.max(1),
        "worlds": bench.worlds,
        "clip": lib.clips[0].name,
    }))
}

fn min(v: &[f64]) -> f64 {
    v.iter().cloned().fold(f64::INFINITY, f64::min)
}

fn max(v: &[f64]) -> f64 {
    v.iter().cloned().fold(f64::NEG_INFINITY, f64::max)
}
