//! The tracking environment on the shipped data set: finite observations, rewards in range, early
//! termination and restart, determinism from the seed, and the evaluation's bookkeeping (issue 7).

use std::path::Path;
use std::sync::Arc;

use duet::humanoid::{Humanoid, NUM_DOFS};
use duet::motion::library::{MotionLibrary, SamplingStrategy};
use duet::ppo::{RolloutEnv, StepOutput};
use duet::sim::SimConfig;
use duet::task::env::TrackingEnv;
use duet::task::{eval, TaskConfig, OBS_DIM};

fn library(h: &Humanoid) -> Arc<MotionLibrary> {
    Arc::new(
        MotionLibrary::from_manifest(Path::new("data/manifest.yaml"), h, None)
            .expect("shipped data set"),
    )
}

/// A library of the shipped real two-person clip alone.
fn handshake_library(h: &Humanoid) -> MotionLibrary {
    let full = library(h);
    let hs = full
        .clips
        .iter()
        .find(|c| c.clip.is_pair() && !c.clip.meta.synthetic)
        .expect("the real pair");
    let mut lib = MotionLibrary::new(h);
    lib.add(&hs.name, hs.clip.clone(), hs.split, hs.tags.clone());
    lib
}

/// Zero residual actions: PD targets at the reference, no balance, so characters fall and restart.
fn run(env: &mut TrackingEnv, steps: usize) -> (Vec<f32>, Vec<f32>, usize) {
    let rows = env.rows();
    let mut obs = vec![0.0f32; rows * OBS_DIM];
    let mut out = StepOutput::default();
    let actions = vec![0.0f32; rows * NUM_DOFS];
    let (mut all_obs, mut rewards, mut ended) = (Vec::new(), Vec::new(), 0);
    for _ in 0..steps {
        env.observe(&mut obs).unwrap();
        assert!(obs.iter().all(|v| v.is_finite()), "observation not finite");
        all_obs.extend_from_slice(&obs[..OBS_DIM]);
        env.step(&actions, &mut out).unwrap();
        for r in 0..rows {
            assert!(
                out.track_reward[r] >= 0.0 && out.track_reward[r] <= 1.0 + 1e-6,
                "track {}",
                out.track_reward[r]
            );
            assert!(
                out.reward[r] <= out.track_reward[r] + 1e-6,
                "energy is a penalty"
            );
            if out.terminated[r] || out.truncated[r] {
                ended += 1;
                assert!(out.final_obs[r * OBS_DIM..(r + 1) * OBS_DIM]
                    .iter()
                    .all(|v| v.is_finite()));
            }
        }
        rewards.extend_from_slice(&out.reward);
    }
    (all_obs, rewards, ended)
}

#[test]
fn episodes_run_end_and_restart_with_finite_observations() {
    let h = Humanoid::default_description();
    let mut env = TrackingEnv::new(
        library(&h),
        &h,
        &SimConfig::default(),
        &TaskConfig::default(),
        SamplingStrategy::Uniform,
        3,
    );
    env.reset(5).unwrap();
    let (_, rewards, ended) = run(&mut env, 90);
    assert!(
        ended > 0,
        "without a policy the characters must fall or reach a clip's end within 3 s"
    );
    let mean: f32 = rewards.iter().sum::<f32>() / rewards.len() as f32;
    assert!(mean > 0.05 && mean < 1.0, "mean reward {mean}");
    assert!(
        env.clip_stats().iter().any(|s| s.success_rate.is_some()),
        "finished episodes update the clip statistics"
    );
}

#[test]
fn the_same_seed_gives_the_same_rollout() {
    let h = Humanoid::default_description();
    let lib = library(&h);
    let mk = || {
        TrackingEnv::new(
            lib.clone(),
            &h,
            &SimConfig::default(),
            &TaskConfig::default(),
            SamplingStrategy::Duration,
            2,
        )
    };
    let (mut e1, mut e2) = (mk(), mk());
    e1.reset(9).unwrap();
    e2.reset(9).unwrap();
    let (o1, r1, _) = run(&mut e1, 40);
    let (o2, r2, _) = run(&mut e2, 40);
    assert_eq!(o1, o2);
    assert_eq!(r1, r2);
}

#[test]
fn evaluation_runs_every_clip_to_its_end() {
    let h = Humanoid::default_description();
    // The hand-shake pair only, to keep the test short.
    let lib = handshake_library(&h);
    let hs = &lib.clips[0];
    let mut zero =
        |obs: &[f32]| -> duet::Result<Vec<f32>> { Ok(vec![0.0; obs.len() / OBS_DIM * NUM_DOFS]) };
    let report = eval::evaluate(
        &lib,
        &h,
        &SimConfig::default(),
        &TaskConfig::default(),
        &mut zero,
    )
    .unwrap();
    assert_eq!(report.clips.len(), 1);
    let frames = (hs.clip.duration() * 30.0 + 1e-9).floor() as usize;
    assert_eq!(report.frames, frames);
    assert!(
        report.mpjpe_mm.is_finite() && report.mpjpe_mm > 0.0,
        "{}",
        report.mpjpe_mm
    );
    assert!(report.success == 0.0 || report.success == 1.0);
    // Per-frame errors: one per frame, and (both characters scored equally) their mean is the MPJPE.
    let per_frame = &report.clips[0].frame_error_mm;
    assert_eq!(per_frame.len(), frames);
    let mean = per_frame.iter().sum::<f64>() / frames as f64;
    assert!(
        (mean - report.mpjpe_mm).abs() < 1e-6 * report.mpjpe_mm,
        "{mean} vs {}",
        report.mpjpe_mm
    );
    assert!(
        report.clips[0].success == per_frame.iter().all(|e| *e < 500.0),
        "success means every frame under 0.5 m"
    );
}

/// Reaching the clip's end ends the task (value 0, no failure) unless `bootstrap_clip_end`; the
/// episode limit is always a time-out (bootstrapped).
#[test]
fn clip_end_ends_the_task_and_the_episode_limit_times_out() {
    let h = Humanoid::default_description();
    let lib = Arc::new(handshake_library(&h));
    // Counts of (terminated, truncated, ended) over 100 steps of one world; nobody may fail.
    let count = |episode_steps: usize, bootstrap_clip_end: bool| {
        let task = TaskConfig {
            termination_distance: 1e9,
            termination_any_body_m: 0.0,
            episode_steps,
            bootstrap_clip_end,
            ..TaskConfig::default()
        };
        let mut env = TrackingEnv::new(
            lib.clone(),
            &h,
            &SimConfig::default(),
            &task,
            SamplingStrategy::Uniform,
            1,
        );
        env.reset(3).unwrap();
        let mut obs = vec![0.0f32; 2 * OBS_DIM];
        let mut out = StepOutput::default();
        out.resize(2, OBS_DIM);
        let mut n = (0, 0, 0);
        for _ in 0..100 {
            env.observe(&mut obs).unwrap();
            env.step(&vec![0.0f32; 2 * NUM_DOFS], &mut out).unwrap();
            for r in 0..2 {
                assert!(
                    [out.terminated[r], out.truncated[r], out.ended[r]]
                        .iter()
                        .filter(|x| **x)
                        .count()
                        <= 1
                );
                n.0 += out.terminated[r] as usize;
                n.1 += out.truncated[r] as usize;
                n.2 += out.ended[r] as usize;
            }
        }
        n
    };
    let (fail, timeout, ended) = count(1000, false);
    assert!(
        fail == 0 && timeout == 0 && ended >= 2,
        "clip ends end the task: {fail} {timeout} {ended}"
    );
    let (fail, timeout, ended) = count(1000, true);
    assert!(
        fail == 0 && timeout >= 2 && ended == 0,
        "bootstrapped clip ends: {fail} {timeout} {ended}"
    );
    let (fail, timeout, ended) = count(5, false);
    // (An episode that starts within 5 steps of the clip's end still ends there.)
    assert!(
        fail == 0 && timeout >= 30 && ended < timeout / 4,
        "the episode limit times out: {fail} {timeout} {ended}"
    );
}

/// Thrown objects and observation noise apply in evaluation from a fixed seed: a perturbed score
/// repeats exactly and differs from the clean one.
#[test]
fn perturbed_evaluation_repeats_and_differs_from_clean() {
    let h = Humanoid::default_description();
    let lib = handshake_library(&h);
    let score = |task: &TaskConfig| {
        let mut seen = Vec::new();
        let mut zero = |obs: &[f32]| -> duet::Result<Vec<f32>> {
            seen.extend_from_slice(obs);
            Ok(vec![0.0; obs.len() / OBS_DIM * NUM_DOFS])
        };
        let r = eval::evaluate(&lib, &h, &SimConfig::default(), task, &mut zero).unwrap();
        (r.mpjpe_mm, seen)
    };
    let clean = score(&TaskConfig::default());
    let throws = TaskConfig {
        throw_masses: vec![15.0],
        throw_interval_s: 0.5,
        ..TaskConfig::default()
    };
    let (hit, hit_obs) = score(&throws);
    assert_eq!(hit, score(&throws).0, "the same throws every time");
    assert!(
        (hit - clean.0).abs() > 1.0,
        "15 kg objects change the tracking: {hit} vs {}",
        clean.0
    );
    // The first observation precedes any throw; noise changes it.
    assert_eq!(hit_obs[..OBS_DIM], clean.1[..OBS_DIM]);
    let noisy = TaskConfig {
        obs_noise: 0.3,
        ..TaskConfig::default()
    };
    let (_, noisy_obs) = score(&noisy);
    let d: Vec<f32> = noisy_obs[..OBS_DIM]
        .iter()
        .zip(&clean.1[..OBS_DIM])
        .map(|(a, b)| a - b)
        .collect();
    let sd = (d.iter().map(|x| x * x).sum::<f32>() / d.len() as f32).sqrt();
    assert!(
        (sd - 0.3).abs() < 0.05,
        "noise of scale 0.3 on every entry: measured {sd}"
    );
}

/// The PNN baseline's schedule: the interaction clips cut into 1 s windows, grouped into one subset per
/// column of about equal duration, far-apart windows before close ones; each stage's episodes start in
/// its own subset only.
#[test]
fn pnn_subsets_tile_the_data_in_schedule_order() {
    use duet::task::schedule::{pnn_subsets, sample_start, WINDOW_S};
    use rand::SeedableRng;
    let h = Humanoid::default_description();
    let full = library(&h);
    let mut lib = MotionLibrary::new(&h);
    for name in [
        "cmu_18_01_19_01_handshake",
        "composed_punch_vs_wave",
        "composed_kick_vs_stand",
    ] {
        let c = full.clips.iter().find(|c| c.name == name).unwrap();
        lib.add(&c.name, c.clip.clone(), c.split, c.tags.clone());
    }
    let subsets = pnn_subsets(&lib, 4).unwrap();
    assert_eq!(subsets.len(), 4);
    let total: f64 = lib.durations().iter().sum();
    for s in &subsets {
        let d: f64 = s.iter().map(|w| w.duration()).sum();
        assert!(
            !s.is_empty() && (d - total / 4.0).abs() <= WINDOW_S,
            "subset of {d:.2} s, a quarter is {:.2}",
            total / 4.0
        );
    }
    // Every clip tiled exactly once.
    for (ci, entry) in lib.clips.iter().enumerate() {
        let mut ws: Vec<_> = subsets.iter().flatten().filter(|w| w.clip == ci).collect();
        ws.sort_by(|a, b| a.start.total_cmp(&b.start));
        assert_eq!(ws[0].start, 0.0);
        assert!(ws.windows(2).all(|p| (p[0].end - p[1].start).abs() < 1e-12));
        assert!((ws.last().unwrap().end - entry.clip.duration()).abs() < 1e-12);
    }
    // Pairs by falling distance between the characters: subset k is no closer than subset k + 1.
    for k in 0..3 {
        let closest = subsets[k]
            .iter()
            .map(|w| w.score)
            .fold(f64::INFINITY, f64::min);
        let farthest_next = subsets[k + 1]
            .iter()
            .map(|w| w.score)
            .fold(f64::NEG_INFINITY, f64::max);
        assert!(
            closest >= farthest_next,
            "subset {k}: {closest:.3} m vs {farthest_next:.3} m next"
        );
    }
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(2);
    for _ in 0..200 {
        let (clip, t) = sample_start(&subsets[2], &mut rng);
        assert!(subsets[2]
            .iter()
            .any(|w| w.clip == clip && w.start <= t && t < w.end));
    }
    // Too many columns for the data, and stages outside the schedule, are refused.
    let err = pnn_subsets(&handshake_library(&h), 4)
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("pnn.columns 4") && err.contains("3 windows"),
        "{err}"
    );
    let lib = Arc::new(lib);
    let mut env = TrackingEnv::new(
        lib.clone(),
        &h,
        &SimConfig::default(),
        &TaskConfig::default(),
        SamplingStrategy::Uniform,
        2,
    )
    .with_pnn_schedule(4)
    .unwrap();
    env.set_stage(3).unwrap();
    env.reset(1).unwrap();
    // Stage 4, one past the last subset, is the composer's: episodes start anywhere in the data.
    env.set_stage(4).unwrap();
    env.reset(1).unwrap();
    assert!(env
        .set_stage(5)
        .unwrap_err()
        .to_string()
        .contains("4 subsets"));
    let mut plain = TrackingEnv::new(
        lib,
        &h,
        &SimConfig::default(),
        &TaskConfig::default(),
        SamplingStrategy::Uniform,
        2,
    );
    assert!(plain.set_stage(1).is_err());
}

/// The failure-start lever: a start time drawn in proportion to the failures per frame, `lead` before.
#[test]
fn failure_starts_are_drawn_in_proportion_to_failures_before_them() {
    use duet::task::env::failure_start;
    assert_eq!(
        failure_start(&[0.0; 10], 0.5, 30.0, 0.3),
        None,
        "no failure yet: the uniform start stands"
    );
    // 1 failure at frame 30 (1 s), 3 at frame 60 (2 s): a quarter of the draws start at 0.5 s.
    let mut counts = vec![0.0; 90];
    counts[30] = 1.0;
    counts[60] = 3.0;
    let starts: Vec<f64> = (0..1000)
        .map(|k| failure_start(&counts, 0.5, 30.0, k as f64 / 1000.0).unwrap())
        .collect();
    let early = starts.iter().filter(|t| (**t - 0.5).abs() < 1e-9).count();
    let late = starts.iter().filter(|t| (**t - 1.5).abs() < 1e-9).count();
    assert_eq!((early, late), (250, 750));
    assert_eq!(
        failure_start(&counts, 2.0, 30.0, 0.0),
        Some(0.0),
        "never before the clip's start"
    );
}

#[test]
fn failed_episodes_are_counted_at_their_frame_and_kept_by_a_checkpoint() {
    let h = Humanoid::default_description();
    let lib = Arc::new(handshake_library(&h));
    let task = TaskConfig {
        failure_start_share: 1.0,
        ..TaskConfig::default()
    };
    let mut env = TrackingEnv::new(
        lib.clone(),
        &h,
        &SimConfig::default(),
        &task,
        SamplingStrategy::Duration,
        4,
    );
    env.reset(3).unwrap();
    run(&mut env, 150);
    let failed = env.metrics.lock().unwrap().failures;
    let counted: f64 = env.failure_counts()[0].iter().sum();
    assert!(counted > 0.0, "zero actions fall: some episodes fail");
    assert_eq!(counted as u64, failed, "every failed episode counted once");
    // A checkpoint's state restores the counts into a new environment.
    let saved = env.save_state();
    let mut other = TrackingEnv::new(
        lib,
        &h,
        &SimConfig::default(),
        &task,
        SamplingStrategy::Duration,
        4,
    );
    other.load_state(&saved).unwrap();
    assert_eq!(other.failure_counts(), env.failure_counts());
}

/// Off (share 0), the lever changes nothing: the rollout equals the default config's draw for draw.
#[test]
fn failure_starts_off_leave_the_rollout_unchanged() {
    let h = Humanoid::default_description();
    let lib = Arc::new(handshake_library(&h));
    let rollout = |task: &TaskConfig| {
        let mut env = TrackingEnv::new(
            lib.clone(),
            &h,
            &SimConfig::default(),
            task,
            SamplingStrategy::Duration,
            2,
        );
        env.reset(9).unwrap();
        run(&mut env, 120).1
    };
    let default = rollout(&TaskConfig::default());
    assert_eq!(
        default,
        rollout(&TaskConfig {
            failure_start_lead_s: 1.0,
            ..TaskConfig::default()
        })
    );
    assert_ne!(
        default,
        rollout(&TaskConfig {
            failure_start_share: 1.0,
            ..TaskConfig::default()
        }),
        "on, starts move to the failures"
    );
}

/// A clip's evaluation does not depend on the clips evaluated before it (each gets a fresh world).
#[test]
fn a_clips_evaluation_is_the_same_alone_and_after_other_clips() {
    let h = Humanoid::default_description();
    let full = library(&h);
    let pick = |names: &[&str]| {
        let mut lib = MotionLibrary::new(&h);
        for n in names {
            let c = full.clips.iter().find(|c| c.name == *n).unwrap();
            lib.add(&c.name, c.clip.clone(), c.split, c.tags.clone());
        }
        lib
    };
    let mut zero =
        |obs: &[f32]| -> duet::Result<Vec<f32>> { Ok(vec![0.0; obs.len() / OBS_DIM * NUM_DOFS]) };
    let (sim, task) = (SimConfig::default(), TaskConfig::default());
    let alone = eval::evaluate(
        &pick(&["cmu_20_02_21_02_link_arms"]),
        &h,
        &sim,
        &task,
        &mut zero,
    )
    .unwrap();
    let after = eval::evaluate(
        &pick(&["cmu_22_12_23_12_stumble", "cmu_20_02_21_02_link_arms"]),
        &h,
        &sim,
        &task,
        &mut zero,
    )
    .unwrap();
    assert_eq!(alone.clips[0].frame_error_mm, after.clips[1].frame_error_mm);
}
