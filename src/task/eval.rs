//! Evaluation exactly as docs/design.md section 5 defines it: every clip from its first frame to its end, no
//! resets. Success: the mean body position error stays below 0.5 m at every frame. MPJPE: mean global
//! body position error over all frames, bodies and characters, mm. A single-character clip counts only
//! character `a` (`b` tracks a shifted copy and is not scored). The task's perturbations (thrown
//! objects, observation noise) apply as in training, drawn from a fixed seed per clip so that a score
//! repeats; callers evaluating clean tracking pass a task without them.

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use serde::Serialize;

use super::step::{track_step, Goals};
use super::{TaskConfig, OBS_DIM};
use crate::humanoid::{Humanoid, NUM_BODIES};
use crate::motion::library::MotionLibrary;
use crate::sim::{Character, SimConfig, World};
use crate::Result;

/// Seed of the perturbations drawn in evaluation (xor the clip's index).
const EVAL_SEED: u64 = 0x5EED_E7A1;

/// Success threshold on the mean body distance, m.
pub const SUCCESS_DISTANCE: f64 = 0.5;

/// Time a still clip's characters get to settle onto their feet before their sway counts, s (they
/// start on the reference pose, which the feet's contact first has to take up).
pub const SWAY_SETTLE_S: f64 = 1.0;

#[derive(Clone, Debug, Serialize)]
pub struct ClipResult {
    pub name: String,
    pub frames: usize,
    pub success: bool,
    pub mpjpe_mm: f64,
    /// Whether this clip is a composed (synthetic) interaction, kept apart in reports.
    pub synthetic: bool,
    /// Whether this clip has two characters (an interaction) rather than one, kept apart in reports.
    pub pair: bool,
    /// Still clips only (`Clip::is_still`): the largest change of a scored character's horizontal
    /// linear momentum over one control step after `SWAY_SETTLE_S`, N s. A character standing on a held
    /// pose should not move by itself: this is the offline form of the "a moved" figure of the node's
    /// throw test (tests/python/test_node_interfaces.py), where a student that swayed 0.7-4.8 N s
    /// failed and the default moves 0.01 (docs/learning.md).
    pub sway_ns: Option<f64>,
    /// Mean body distance per frame (mean over the scored characters), mm: where tracking drifts.
    #[serde(skip)]
    pub frame_error_mm: Vec<f64>,
}

#[derive(Clone, Debug, Serialize)]
pub struct EvalReport {
    pub clips: Vec<ClipResult>,
    /// Fraction of clips tracked to the end.
    pub success: f64,
    /// Frame-weighted MPJPE over all scored frames, mm.
    pub mpjpe_mm: f64,
    pub frames: usize,
}

/// Run every clip of `lib` with `act` (raw observations of 2 rows -> 2 x 69 actions).
pub fn evaluate(
    lib: &MotionLibrary,
    humanoid: &Humanoid,
    sim: &SimConfig,
    task: &TaskConfig,
    act: &mut dyn FnMut(&[f32]) -> Result<Vec<f32>>,
) -> Result<EvalReport> {
    let dt = 1.0 / sim.control_hz;
    let mut world;
    let mut obs = vec![0.0f32; 2 * OBS_DIM];
    let mut clips = Vec::new();
    for (ci, entry) in lib.clips.iter().enumerate() {
        let pair = entry.clip.is_pair();
        let scored = if pair { 2 } else { 1 };
        let mut rng = ChaCha8Rng::seed_from_u64(EVAL_SEED ^ ci as u64);
        // A fresh world per clip: rapier keeps solver and contact caches across `set_pose`, so a reused
        // world made a clip's figures depend on the clips evaluated before it (link arms: 60.9 mm after
        // five other pairs, 62.3 mm after two).
        world = World::new(humanoid, sim);
        for (c, r) in Character::ALL
            .iter()
            .zip(Goals::of_clip(lib, ci, 0.0).frames)
        {
            world.set_pose(*c, &r.sim_pose());
        }
        let steps = ((entry.clip.duration() / dt) + 1e-9).floor() as usize;
        let (mut err_sum, mut n, mut success) = (0.0, 0usize, true);
        let mut frame_error_mm = Vec::with_capacity(steps);
        let still = entry.clip.is_still();
        let mut sway_ns: Option<f64> = None;
        let mut momentum = Character::ALL.map(|c| world.state(c).linear_momentum(humanoid));
        for k in 0..steps {
            let t = k as f64 * dt;
            let goals = Goals::of_clip(lib, ci, t + dt);
            let scores = track_step(&mut world, &goals, task, act, Some(&mut rng), &mut obs)?;
            let mut frame_sum = 0.0;
            for c in &Character::ALL[..scored] {
                let d = scores[c.index()].distance;
                if world.nonfinite() || !(d < SUCCESS_DISTANCE) {
                    success = false;
                }
                err_sum += if d.is_finite() {
                    d * NUM_BODIES as f64
                } else {
                    f64::NAN
                };
                n += NUM_BODIES;
                frame_sum += d;
            }
            frame_error_mm.push(1000.0 * frame_sum / scored as f64);
            if still {
                for c in &Character::ALL[..scored] {
                    let p = world.state(*c).linear_momentum(humanoid);
                    let step = (p - momentum[c.index()]).xy().norm();
                    momentum[c.index()] = p;
                    if t + dt > SWAY_SETTLE_S {
                        sway_ns = Some(sway_ns.map_or(step, |s: f64| s.max(step)));
                    }
                }
            }
        }
        let synthetic = entry.clip.meta.synthetic;
        clips.push(ClipResult {
            name: entry.name.clone(),
            frames: steps,
            success,
            mpjpe_mm: 1000.0 * err_sum / n.max(1) as f64,
            synthetic,
            pair,
            sway_ns,
            frame_error_mm,
        });
    }
    let frames: usize = clips.iter().map(|c| c.frames).sum();
    let success = clips.iter().filter(|c| c.success).count() as f64 / clips.len().max(1) as f64;
    let mpjpe_mm = clips
        .iter()
        .map(|c| c.mpjpe_mm * c.frames as f64)
        .sum::<f64>()
        / frames.max(1) as f64;
    Ok(EvalReport {
        clips,
        success,
        mpjpe_mm,
        frames,
    })
}
