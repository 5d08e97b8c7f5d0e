//! N two-character worlds stepped in parallel (rayon), one policy row per character: the tracking
//! task as a [`RolloutEnv`] for the PPO trainer.
//!
//! A pair clip gives each character its own reference. A single-character clip is tracked by both
//! characters, `b` 5 m to the side of `a` (twice the samples; no partner term, as they do not meet).
//! Episodes start at a random frame of a sampled clip (reference state initialisation), end early when
//! either character's mean body distance exceeds the threshold (that row terminated, the other
//! truncated and bootstrapped), end at the clip's end (value 0, or a bootstrapped time-out with
//! `bootstrap_clip_end`), and are truncated at the episode limit.

use std::sync::Arc;

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;

use super::step::{advance, observe_pair, targets_of, Goals};
use super::{training_terminated, TaskConfig, OBS_DIM};
use crate::collective::Collective;
use crate::humanoid::{Humanoid, NUM_DOFS};
use crate::motion::library::{ClipStats, MotionLibrary, SamplingStrategy};
use crate::ppo::{RolloutEnv, StepOutput};
use crate::sim::{Character, SimConfig, World};
use crate::Result;

/// What a checkpoint keeps of the environment: per clip (episodes, failures, sum of mean tracking
/// rewards), and the failures per clip and frame.
#[derive(serde::Serialize, serde::Deserialize)]
struct SavedEnv {
    counts: Vec<(f64, f64, f64)>,
    failures: Vec<Vec<f64>>,
}

struct Episode {
    world: World,
    rng: ChaCha8Rng,
    clip: usize,
    t: f64,
    steps: usize,
    /// Sum of both characters' tracking rewards and the step count, for the clip statistics.
    track_sum: f64,
    /// What the next step aims at (time `t + dt`), used by the observation, the action mapping and the
    /// reward: computed once per step.
    goals: Goals,
    /// Both rows' observations (`a`, then `b`).
    obs: Vec<f32>,
    /// The observation reached when the episode ended, before the restart overwrote `obs`.
    final_obs: Vec<f32>,
    result: [StepResult; 2],
    /// Set when the episode ended this step: (clip, mean tracking reward, failed, control steps, time in
    /// the clip when it ended, s).
    finished: Option<(usize, f64, bool, usize, f64)>,
    /// The clip the last step ran on (an ended episode has already restarted on another).
    scored_clip: usize,
}

#[derive(Clone, Copy, Default)]
struct StepResult {
    reward: f32,
    track: f32,
    /// Mean body distance to the reference, m (NaN if not finite).
    distance: f64,
    terminated: bool,
    truncated: bool,
    ended: bool,
}

/// Tracking figures since the last [`EnvMetrics::take`], shared with the training display.
#[derive(Clone, Debug, Default)]
pub struct EnvMetrics {
    /// Sum of per-step mean body distances (m) over scored rows, and their count.
    pub distance_sum: f64,
    pub distance_n: u64,
    /// Episodes ended, and how many by early termination.
    pub episodes: u64,
    pub failures: u64,
    /// Summed length of the ended episodes, s (the paper's "Episode" of its sampling-strategy table).
    pub episode_s_sum: f64,
}

impl EnvMetrics {
    /// The figures since the last take, then reset. NaN where nothing was measured.
    pub fn take(&mut self) -> TakenMetrics {
        let taken = TakenMetrics {
            mpjpe_mm: 1000.0 * self.distance_sum / self.distance_n as f64,
            success: 1.0 - self.failures as f64 / self.episodes as f64,
            episode_s: self.episode_s_sum / self.episodes as f64,
        };
        *self = EnvMetrics::default();
        taken
    }
}

/// What [`EnvMetrics::take`] reports.
#[derive(Clone, Copy, Debug)]
pub struct TakenMetrics {
    /// Mean body distance over scored rows, mm.
    pub mpjpe_mm: f64,
    /// Fraction of ended episodes not terminated early.
    pub success: f64,
    /// Mean length of the ended episodes, s.
    pub episode_s: f64,
}

/// The tracking task over `worlds` parallel two-character worlds.
pub struct TrackingEnv {
    /// Shared with the caller (progress display, metrics CSV).
    pub metrics: Arc<std::sync::Mutex<EnvMetrics>>,
    lib: Arc<MotionLibrary>,
    humanoid: Humanoid,
    sim: SimConfig,
    task: TaskConfig,
    /// Per clip: (episodes, failures, sum of episode mean tracking rewards), for the clip statistics.
    counts: Vec<(f64, f64, f64)>,
    starts: StartRule,
    episodes: Vec<Episode>,
    /// Data-parallel training: the other ranks' worlds, whose ended episodes every rank's motion-sampling
    /// statistics count too ([`TrackingEnv::with_collective`]).
    ranks: Option<Ranks>,
}

/// This environment's place among the ranks of a data-parallel run.
struct Ranks {
    comm: Arc<dyn Collective>,
    /// Global index of this rank's first world (its worlds' seeds are those of the single process).
    first_world: usize,
}

/// Figures per world exchanged after every step: ended (0/1), clip, mean tracking reward, failed (0/1),
/// control steps, time in the clip when it ended.
const ENDED_FIELDS: usize = 6;

impl TrackingEnv {
    pub fn new(
        lib: Arc<MotionLibrary>,
        humanoid: &Humanoid,
        sim: &SimConfig,
        task: &TaskConfig,
        strategy: SamplingStrategy,
        worlds: usize,
    ) -> TrackingEnv {
        let n = lib.clips.len();
        let failures = lib
            .clips
            .iter()
            .map(|c| vec![0.0; (c.clip.duration() * sim.control_hz).round() as usize + 1])
            .collect();
        let episodes = (0..worlds)
            .map(|_| Episode {
                goals: Goals::of_clip(&lib, 0, 0.0),
                world: World::new(humanoid, sim),
                rng: ChaCha8Rng::seed_from_u64(0),
                clip: 0,
                t: 0.0,
                steps: 0,
                track_sum: 0.0,
                obs: vec![0.0; 2 * OBS_DIM],
                final_obs: vec![0.0; 2 * OBS_DIM],
                result: [StepResult::default(); 2],
                finished: None,
                scored_clip: 0,
            })
            .collect();
        TrackingEnv {
            metrics: Arc::default(),
            lib,
            humanoid: humanoid.clone(),
            sim: sim.clone(),
            task: task.clone(),
            counts: vec![(0.0, 0.0, 0.0); n],
            starts: StartRule {
                strategy,
                stats: vec![ClipStats::default(); n],
                failures,
                failure_share: task.failure_start_share,
                failure_lead_s: task.failure_start_lead_s,
                control_hz: sim.control_hz,
                pnn: None,
            },
            episodes,
            ranks: None,
        }
    }

    /// One rank of a data-parallel run of `comm.size()` ranks with this many worlds each: its worlds
    /// take the seeds of worlds `rank * worlds ..` of one process with all of them, and after every step
    /// the episodes that ended on any rank enter the sampling statistics of every rank in world order,
    /// so all ranks start episodes as that one process would.
    pub fn with_collective(mut self, comm: Arc<dyn Collective>) -> TrackingEnv {
        let first_world = comm.rank() * self.episodes.len();
        self.ranks = (comm.size() > 1).then_some(Ranks { comm, first_world });
        self
    }

    /// The PNN baseline's manual schedule: the data cut into `columns` subsets; episodes start in the
    /// subset [`RolloutEnv::set_stage`] names (subset 0 until then; stage `columns` is the composer's, on
    /// the whole data).
    pub fn with_pnn_schedule(mut self, columns: usize) -> Result<TrackingEnv> {
        self.starts.pnn = Some((super::schedule::pnn_subsets(&self.lib, columns)?, 0));
        Ok(self)
    }

    /// The PNN subsets, when the schedule is on.
    pub fn pnn_subsets(&self) -> Option<&[Vec<super::schedule::Window>]> {
        self.starts.pnn.as_ref().map(|(s, _)| s.as_slice())
    }

    pub fn clip_stats(&self) -> &[ClipStats] {
        &self.starts.stats
    }

    /// The clip each row tracks now (two rows, `a` and `b`, per world), for labelling rows by clip.
    pub fn row_clips(&self) -> Vec<usize> {
        self.episodes
            .iter()
            .flat_map(|e| [e.clip, e.clip])
            .collect()
    }

    /// Failed episodes per clip and control frame (where each ended).
    pub fn failure_counts(&self) -> &[Vec<f64>] {
        &self.starts.failures
    }

    fn dt(&self) -> f64 {
        1.0 / self.sim.control_hz
    }
}

/// Where episodes start: a clip and time drawn by the motion-sampling strategy from the clip statistics
/// (with a failure share, a time just before a recorded failure instead), or from one PNN subset.
/// Kept apart from the episodes so that starting them borrows it while they are borrowed mutably.
struct StartRule {
    strategy: SamplingStrategy,
    stats: Vec<ClipStats>,
    /// Per clip and control frame: episodes that failed there (the failure-start lever).
    failures: Vec<Vec<f64>>,
    failure_share: f64,
    failure_lead_s: f64,
    control_hz: f64,
    /// The PNN baseline's data subsets (src/task/schedule.rs) and the one episodes start in now (one
    /// past the last: anywhere, as the sampling strategy says, for the composer).
    pnn: Option<(Vec<Vec<super::schedule::Window>>, usize)>,
}

impl StartRule {
    /// The clip and time the next episode starts at.
    fn draw(&self, lib: &MotionLibrary, rng: &mut ChaCha8Rng) -> Result<(usize, f64)> {
        if let Some((subsets, stage)) = &self.pnn {
            if *stage < subsets.len() {
                return Ok(super::schedule::sample_start(&subsets[*stage], rng));
            }
        }
        let (clip, t) = lib.sample(self.strategy, &self.stats, rng)?;
        if self.failure_share > 0.0 {
            let (pick, u): (f64, f64) = (rng.random(), rng.random());
            let at_failure = failure_start(
                &self.failures[clip],
                self.failure_lead_s,
                self.control_hz,
                u,
            );
            if let Some(tf) = at_failure.filter(|_| pick < self.failure_share) {
                return Ok((clip, tf));
            }
        }
        Ok((clip, t))
    }
}

/// A start time `lead_s` before a failure frame drawn in proportion to `failures` (counts per frame at
/// `fps`); `None` when the clip has no failure recorded. `u` is a uniform draw in [0, 1).
pub fn failure_start(failures: &[f64], lead_s: f64, fps: f64, u: f64) -> Option<f64> {
    let total: f64 = failures.iter().sum();
    if !(total > 0.0) {
        return None;
    }
    let mut left = u * total;
    for (f, n) in failures.iter().enumerate() {
        if left < *n {
            return Some((f as f64 / fps - lead_s).max(0.0));
        }
        left -= n;
    }
    let last = failures.iter().rposition(|n| *n > 0.0).expect("total > 0");
    Some((last as f64 / fps - lead_s).max(0.0))
}

fn start_episode(ep: &mut Episode, lib: &MotionLibrary, starts: &StartRule, dt: f64) -> Result<()> {
    let (clip, t) = starts.draw(lib, &mut ep.rng)?;
    // Leave at least one control step before the clip's end.
    let end = (lib.clips[clip].clip.duration() - dt).max(0.0);
    ep.clip = clip;
    ep.t = t.min(end);
    ep.steps = 0;
    ep.track_sum = 0.0;
    ep.world.clear_objects();
    for (c, r) in Character::ALL
        .iter()
        .zip(Goals::of_clip(lib, clip, ep.t).frames)
    {
        ep.world.set_pose(*c, &r.sim_pose());
    }
    Ok(())
}

fn write_obs(ep: &mut Episode, lib: &MotionLibrary, task: &TaskConfig, dt: f64) {
    ep.goals = Goals::of_clip(lib, ep.clip, ep.t + dt);
    observe_pair(&ep.world, &ep.goals, task, Some(&mut ep.rng), &mut ep.obs);
}

fn step_episode(
    ep: &mut Episode,
    actions: &[f32],
    lib: &MotionLibrary,
    task: &TaskConfig,
    dt: f64,
    starts: &StartRule,
) -> Result<()> {
    let targets = targets_of(actions, &ep.goals, task);
    let scores = advance(&mut ep.world, &ep.goals, &targets, task, Some(&mut ep.rng));
    ep.scored_clip = ep.clip;
    ep.t += dt;
    ep.steps += 1;
    let clip_end = lib.clips[ep.clip].clip.duration();
    let limit = ep.steps >= task.episode_steps;
    let clip_over = ep.t + dt > clip_end + 1e-9;
    let time_up = limit || clip_over;
    let nonfinite = ep.world.nonfinite();
    let mut failed = [false; 2];
    for c in Character::ALL {
        let (goal, score) = (ep.goals.of(c), scores[c.index()]);
        failed[c.index()] = nonfinite || training_terminated(ep.world.state(c), goal, task);
        let finite = |v: f64| if v.is_finite() { v as f32 } else { 0.0 };
        let r = score.reward;
        ep.result[c.index()] = StepResult {
            reward: finite(r.total),
            track: finite(r.track),
            distance: score.distance,
            terminated: false,
            truncated: false,
            ended: false,
        };
        ep.track_sum += r.track / 2.0;
    }
    let done = time_up || failed.iter().any(|f| *f);
    ep.finished = None;
    if done {
        let task_over = clip_over && !limit && !task.bootstrap_clip_end;
        for c in 0..2 {
            ep.result[c].terminated = failed[c];
            ep.result[c].ended = !failed[c] && task_over;
            ep.result[c].truncated = !failed[c] && !task_over;
        }
        ep.finished = Some((
            ep.clip,
            ep.track_sum / ep.steps as f64,
            failed.iter().any(|f| *f),
            ep.steps,
            ep.t,
        ));
    }
    // Observation of the state reached (the final one if the episode ended).
    write_obs(ep, lib, task, dt);
    if done {
        ep.final_obs.copy_from_slice(&ep.obs);
        start_episode(ep, lib, starts, dt)?;
        write_obs(ep, lib, task, dt);
    }
    Ok(())
}

impl RolloutEnv for TrackingEnv {
    fn obs_dim(&self) -> usize {
        OBS_DIM
    }

    /// The tracking reward is at most 1 (weights sum to 1) and the energy term is <= 0.
    fn max_reward(&self) -> Option<f32> {
        Some(1.0)
    }

    fn act_dim(&self) -> usize {
        NUM_DOFS
    }

    fn rows(&self) -> usize {
        2 * self.episodes.len()
    }

    fn reset(&mut self, seed: u64) -> Result<()> {
        let dt = self.dt();
        let first_world = self.ranks.as_ref().map_or(0, |r| r.first_world);
        for (i, ep) in self.episodes.iter_mut().enumerate() {
            let i = first_world + i;
            // A fresh world, not the old one posed anew: rapier keeps solver and contact caches across
            // `set_pose`, so a reset world would step differently from the new one a resumed run
            // builds, and a run resumed from a checkpoint would drift from the uninterrupted run.
            ep.world = World::new(&self.humanoid, &self.sim);
            ep.rng = ChaCha8Rng::seed_from_u64(
                seed.wrapping_mul(0x9E37_79B9_7F4A_7C15)
                    .wrapping_add(i as u64),
            );
            start_episode(ep, &self.lib, &self.starts, dt)?;
            write_obs(ep, &self.lib, &self.task, dt);
        }
        Ok(())
    }

    fn set_stage(&mut self, stage: usize) -> Result<()> {
        match &mut self.starts.pnn {
            // One past the last subset: the composer's stage, on the whole data.
            Some((subsets, current)) if stage <= subsets.len() => {
                *current = stage;
                Ok(())
            }
            Some((subsets, _)) => Err(crate::Error::setup(
                format!("PNN stage {stage}"),
                format!(
                    "the schedule has {} subsets (and the composer's stage {})",
                    subsets.len(),
                    subsets.len()
                ),
            )),
            None => Err(crate::Error::setup(
                "PNN stage",
                "set on an environment without a PNN schedule (TrackingEnv::with_pnn_schedule)",
            )),
        }
    }

    fn observe(&mut self, obs: &mut [f32]) -> Result<()> {
        for (i, ep) in self.episodes.iter().enumerate() {
            for c in 0..2 {
                let row = 2 * i + c;
                obs[row * OBS_DIM..(row + 1) * OBS_DIM]
                    .copy_from_slice(&ep.obs[c * OBS_DIM..(c + 1) * OBS_DIM]);
            }
        }
        Ok(())
    }

    fn step(&mut self, actions: &[f32], out: &mut StepOutput) -> Result<()> {
        let rows = self.rows();
        out.resize(rows, OBS_DIM);
        let dt = self.dt();
        let (lib, task, starts) = (&self.lib, &self.task, &self.starts);
        self.episodes
            .par_iter_mut()
            .zip(actions.par_chunks(2 * NUM_DOFS))
            .try_for_each(|(ep, a)| step_episode(ep, a, lib, task, dt, starts))?;
        // Distance sum and count of this step's scored rows, then ENDED_FIELDS per world.
        let mut figures = vec![0.0f64; 2 + ENDED_FIELDS * self.episodes.len()];
        for (i, ep) in self.episodes.iter().enumerate() {
            // A single-character clip scores `a` only (b tracks a shifted copy of the same motion).
            let scored = if self.lib.clips[ep.scored_clip].clip.is_pair() {
                2
            } else {
                1
            };
            for c in 0..2 {
                let row = 2 * i + c;
                let r = ep.result[c];
                if c < scored && r.distance.is_finite() {
                    figures[0] += r.distance;
                    figures[1] += 1.0;
                }
                out.reward[row] = r.reward;
                out.track_reward[row] = r.track;
                out.terminated[row] = r.terminated;
                out.truncated[row] = r.truncated;
                out.ended[row] = r.ended;
                if ep.finished.is_some() {
                    out.final_obs[row * OBS_DIM..(row + 1) * OBS_DIM]
                        .copy_from_slice(&ep.final_obs[c * OBS_DIM..(c + 1) * OBS_DIM]);
                }
            }
            if let Some((clip, mean_track, failed, steps, t_end)) = ep.finished {
                let at = 2 + ENDED_FIELDS * i;
                figures[at..at + ENDED_FIELDS].copy_from_slice(&[
                    1.0,
                    clip as f64,
                    mean_track,
                    failed as u8 as f64,
                    steps as f64,
                    t_end,
                ]);
            }
        }
        if let Some(r) = &self.ranks {
            figures = r.comm.gather_f64(&figures);
        }
        let mut metrics = self.metrics.lock().expect("metrics lock");
        for rank in figures.chunks_exact(2 + ENDED_FIELDS * self.episodes.len()) {
            metrics.distance_sum += rank[0];
            metrics.distance_n += rank[1] as u64;
            for e in rank[2..].chunks_exact(ENDED_FIELDS).filter(|e| e[0] > 0.0) {
                let (clip, mean_track, failed, steps, t_end) =
                    (e[1] as usize, e[2], e[3] > 0.0, e[4], e[5]);
                if failed {
                    let frames = &mut self.starts.failures[clip];
                    let f = ((t_end * self.sim.control_hz).round() as usize).min(frames.len() - 1);
                    frames[f] += 1.0;
                }
                metrics.episodes += 1;
                metrics.episode_s_sum += steps * dt;
                metrics.failures += failed as u64;
                let n = &mut self.counts[clip];
                n.0 += 1.0;
                n.1 += failed as u8 as f64;
                n.2 += mean_track;
                self.starts.stats[clip] = ClipStats {
                    success_rate: Some(1.0 - n.1 / n.0),
                    mean_reward: Some(n.2 / n.0),
                };
            }
        }
        Ok(())
    }

    fn save_state(&self) -> Vec<u8> {
        serde_json::to_vec(&SavedEnv {
            counts: self.counts.clone(),
            failures: self.starts.failures.clone(),
        })
        .expect("plain data")
    }

    fn load_state(&mut self, bytes: &[u8]) -> Result<()> {
        if bytes.is_empty() {
            return Ok(());
        }
        // Checkpoints before the failure counts hold the clip counts alone.
        let saved = serde_json::from_slice::<SavedEnv>(bytes)
            .or_else(|_| {
                serde_json::from_slice::<Vec<(f64, f64, f64)>>(bytes).map(|counts| SavedEnv {
                    failures: Vec::new(),
                    counts,
                })
            })
            .map_err(|e| crate::Error::resume("environment state", e.to_string()))?;
        let counts = saved.counts;
        if !saved.failures.is_empty() {
            if saved.failures.len() != self.starts.failures.len()
                || saved
                    .failures
                    .iter()
                    .zip(&self.starts.failures)
                    .any(|(a, b)| a.len() != b.len())
            {
                return Err(crate::Error::resume(
                    "environment state",
                    "its failure counts are for other clips",
                ));
            }
            self.starts.failures = saved.failures;
        }
        if counts.len() != self.counts.len() {
            return Err(crate::Error::resume(
                "environment state",
                format!("{} clips, the library {}", counts.len(), self.counts.len()),
            ));
        }
        for (i, n) in counts.iter().enumerate() {
            if n.0 > 0.0 {
                self.starts.stats[i] = ClipStats {
                    success_rate: Some(1.0 - n.1 / n.0),
                    mean_reward: Some(n.2 / n.0),
                };
            }
        }
        self.counts = counts;
        Ok(())
    }
}
