//! A distillation run directory (`duet-train distill`): one student from per-clip teachers by online
//! distillation (`crate::distill`, docs/learning.md). Writes `distill.csv` (one row per round),
//! `eval_curve.csv` (a clean evaluation on the training clips every `eval_every` rounds, as `train`
//! writes it), `policy/` (the newest student, with a run.yaml, so `eval`, `render --policy` and the node
//! read it) and `best_policy/` with `best.json` (the best evaluation's student).

use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use candle_core::Device;

use super::evaluate::load_library;
use super::Progress;
use crate::distill::{distill, DistillConfig, RoundStats, Teachers};
use crate::humanoid::{Humanoid, NUM_DOFS};
use crate::policy::config::Arch;
use crate::policy::Policy;
use crate::ppo::RolloutEnv;
use crate::sim::SimConfig;
use crate::task::env::TrackingEnv;
use crate::task::{eval, ObsLayout, TaskConfig, OBS_DIM};
use crate::train_config::{RunRecord, RunSettings, TrainConfig};
use crate::{Error, Result};

/// One distillation run: the flags of `duet-train distill`, as data.
#[derive(Clone, Debug)]
pub struct DistillRequest {
    /// `(clip, teacher policy directory)`; one policy may teach several clips.
    pub teachers: Vec<(String, PathBuf)>,
    /// The student's network and task settings (its `network`, `task` and `seed`; `ppo.horizon` and
    /// `ppo.max_grad_norm`).
    pub config: PathBuf,
    pub arch: Option<Arch>,
    pub worlds: Option<usize>,
    pub data: PathBuf,
    pub out: PathBuf,
    /// Student rollout samples (character-steps).
    pub samples: u64,
    pub learning_rate: f64,
    /// The learning rate at the end (linear decay from `learning_rate`).
    pub final_learning_rate: f64,
    pub minibatch: usize,
    pub steps_per_round: usize,
    pub buffer_samples: usize,
    pub teacher_steer_samples: u64,
    pub action_noise: f64,
    /// Polyak averaging of the student's weights (`DistillConfig::average_decay`; 0: off).
    pub average_decay: f64,
    /// Evaluate and save the student every this many rounds.
    pub eval_every: u64,
    /// Also keep the students of the best this many evaluations (by `better`) under `candidates/`, with
    /// their per-clip figures in `candidates.json`: the best by the mean need not be the one to ship
    /// (a clip that must beat a baseline). 1: `best_policy/` alone.
    pub keep_best: usize,
}

/// What a finished distillation reports.
#[derive(Clone, Debug)]
pub struct DistillOutcome {
    pub samples: u64,
    pub rows: usize,
    pub wall_s: f64,
    pub policy_dir: PathBuf,
}

/// The evaluation a `best_policy/` snapshot is chosen by: more training clips tracked to the end, then the
/// lower mean MPJPE (on the training clips: model selection, not a test figure).
fn better(success: f64, mpjpe_mm: f64, than: Option<(f64, f64)>) -> bool {
    than.is_none_or(|(s, m)| success > s || (success == s && mpjpe_mm < m))
}

/// One kept evaluation: its round, figures and directory.
struct Candidate {
    success: f64,
    mpjpe_mm: f64,
    summary: serde_json::Value,
    dir: PathBuf,
}

/// A teacher must act on our observation and mean its action as the student's task maps it.
fn check_teacher(
    dir: &Path,
    record: &Option<RunRecord>,
    task: &TaskConfig,
    sim: &SimConfig,
) -> Result<()> {
    let file = dir.join("run.yaml").display().to_string();
    let Some(r) = record else {
        return Err(Error::setup(
            file,
            "missing: the teacher's task settings are unknown",
        ));
    };
    let t = &r.train.task;
    for (field, same) in [
        (
            "task.residual_action",
            t.residual_action == task.residual_action,
        ),
        ("task.action_scale", t.action_scale == task.action_scale),
        ("task.partner_obs", t.partner_obs == task.partner_obs),
        ("sim.control_hz", r.sim.control_hz == sim.control_hz),
    ] {
        if !same {
            return Err(Error::Invalid {
                file,
                field: field.into(),
                msg: "differs from the student's: its actions would mean something else".into(),
            });
        }
    }
    Ok(())
}

/// Distils as `req` says into `req.out`.
pub fn run_distillation(
    req: &DistillRequest,
    progress: &mut dyn Progress,
) -> Result<DistillOutcome> {
    let mut cfg = TrainConfig::from_file(&req.config)?;
    if let Some(arch) = req.arch {
        cfg.network.arch = arch;
    }
    if let Some(w) = req.worlds {
        cfg.task.worlds = w;
    }
    cfg.validate(&req.config.display().to_string())?;
    let h = Humanoid::default_description();
    let sim = SimConfig::default();
    // Teachers: each directory loaded once.
    let mut dirs: Vec<PathBuf> = Vec::new();
    let mut clip_dir: Vec<(String, usize)> = Vec::new();
    for (clip, dir) in &req.teachers {
        let k = dirs.iter().position(|d| d == dir).unwrap_or_else(|| {
            dirs.push(dir.clone());
            dirs.len() - 1
        });
        clip_dir.push((clip.clone(), k));
    }
    let mut policies = Vec::new();
    for dir in &dirs {
        let p = Policy::load_dir(dir, &h.hash(), &ObsLayout::hash(), &Device::Cpu)?;
        check_teacher(dir, &RunRecord::load(dir)?, &cfg.task, &sim)?;
        policies.push(p);
    }
    let names: Vec<String> = clip_dir.iter().map(|(c, _)| c.clone()).collect();
    let lib = Arc::new(load_library(&req.data, &h, "all", Some(&names))?);
    let of_clip: Vec<usize> = lib
        .clips
        .iter()
        .map(|c| {
            clip_dir
                .iter()
                .find(|(n, _)| *n == c.name)
                .expect("every library clip was named")
                .1
        })
        .collect();
    let teachers = Teachers { policies, of_clip };
    progress.note(&format!(
        "distilling {} teacher(s) into a {} student on {} clip(s)",
        dirs.len(),
        cfg.network.arch.name(),
        lib.clips.len()
    ));

    let dcfg = DistillConfig {
        total_samples: req.samples,
        horizon: cfg.ppo.horizon,
        buffer_samples: req.buffer_samples,
        minibatch: req.minibatch,
        steps_per_round: req.steps_per_round,
        learning_rate: req.learning_rate,
        final_learning_rate: req.final_learning_rate,
        max_grad_norm: cfg.ppo.max_grad_norm,
        teacher_steer_samples: req.teacher_steer_samples,
        action_noise: req.action_noise,
        average_decay: req.average_decay,
        seed: cfg.seed,
    };
    let mut env = TrackingEnv::new(
        lib.clone(),
        &h,
        &sim,
        &cfg.task,
        cfg.task.strategy(),
        cfg.task.worlds,
    );
    env.reset(cfg.seed)?;
    let spec = cfg.policy_spec(OBS_DIM, NUM_DOFS, &h.hash(), &ObsLayout::hash());
    let mut student = Policy::new(spec, cfg.seed, &Device::Cpu)?;

    let out = &req.out;
    std::fs::create_dir_all(out).map_err(|e| Error::io(out, e))?;
    let record = RunRecord {
        train: RunSettings::of(&cfg),
        sim: sim.clone(),
        manifest: req.data.display().to_string(),
        split: "all".into(),
        clips: Some(lib.clips.iter().map(|c| c.name.clone()).collect()),
        init_policy: None,
    };
    let record_yaml = serde_yaml::to_string(&record)?;
    let policy_dir = out.join("policy");
    // The student's figures swing between evaluations (a clip tracked at one, lost at the next): the best
    // evaluation's student is kept beside the last one, with its round in best.json.
    let best_dir = out.join("best_policy");
    let mut best: Option<(f64, f64)> = None;
    let mut candidates: Vec<Candidate> = Vec::new();
    let candidates_dir = out.join("candidates");
    let rounds_path = out.join("distill.csv");
    let curve_path = out.join("eval_curve.csv");
    let mut rounds = std::fs::File::create(&rounds_path).map_err(|e| Error::io(&rounds_path, e))?;
    writeln!(
        rounds,
        "round,samples,loss,teacher_share,mean_track_reward,wall_s"
    )
    .map_err(|e| Error::io(&rounds_path, e))?;
    let mut curve = std::fs::File::create(&curve_path).map_err(|e| Error::io(&curve_path, e))?;
    writeln!(
        curve,
        "update,samples,success,mpjpe_mm,{}",
        lib.clips
            .iter()
            .map(|c| format!("{}_mm", c.name))
            .collect::<Vec<_>>()
            .join(",")
    )
    .map_err(|e| Error::io(&curve_path, e))?;
    let clean = TaskConfig {
        obs_noise: 0.0,
        throw_masses: Vec::new(),
        ..cfg.task.clone()
    };
    let save = |student: &Policy, dir: &Path| -> Result<()> {
        student.save_dir(dir)?;
        let path = dir.join("run.yaml");
        std::fs::write(&path, &record_yaml).map_err(|e| Error::io(&path, e))
    };
    let started = std::time::Instant::now();
    let mut on_round = |s: &RoundStats, student: &Policy| -> Result<()> {
        writeln!(
            rounds,
            "{},{},{:.6},{:.4},{:.5},{:.1}",
            s.round,
            s.samples,
            s.loss,
            s.teacher_share,
            s.mean_track_reward,
            started.elapsed().as_secs_f64()
        )
        .map_err(|e| Error::io(&rounds_path, e))?;
        if s.round % req.eval_every == 0 || s.samples >= req.samples {
            save(student, &policy_dir)?;
            let mut act = |obs: &[f32]| student.act(obs);
            let r = eval::evaluate(&lib, &h, &sim, &clean, &mut act)?;
            let per_clip: Vec<String> = r
                .clips
                .iter()
                .map(|c| format!("{:.2}", c.mpjpe_mm))
                .collect();
            writeln!(
                curve,
                "{},{},{:.4},{:.2},{}",
                s.round,
                s.samples,
                r.success,
                r.mpjpe_mm,
                per_clip.join(",")
            )
            .map_err(|e| Error::io(&curve_path, e))?;
            // Kept when there is room among the best `keep_best`, or when it beats the last one kept.
            let kept = req.keep_best > 1
                && (candidates.len() < req.keep_best
                    || candidates.last().is_some_and(|c| {
                        better(r.success, r.mpjpe_mm, Some((c.success, c.mpjpe_mm)))
                    }));
            if kept {
                let dir = candidates_dir.join(format!("round-{:05}", s.round));
                save(student, &dir)?;
                let per_clip: serde_json::Map<String, serde_json::Value> = r
                    .clips
                    .iter()
                    .map(|c| (c.name.clone(), serde_json::json!(c.mpjpe_mm)))
                    .collect();
                let summary = serde_json::json!({"round": s.round, "samples": s.samples, "success": r.success, "mpjpe_mm": r.mpjpe_mm, "per_clip_mm": per_clip, "policy": dir});
                let at = candidates
                    .iter()
                    .position(|c| better(r.success, r.mpjpe_mm, Some((c.success, c.mpjpe_mm))))
                    .unwrap_or(candidates.len());
                candidates.insert(
                    at,
                    Candidate {
                        success: r.success,
                        mpjpe_mm: r.mpjpe_mm,
                        summary,
                        dir,
                    },
                );
                if candidates.len() > req.keep_best {
                    let gone = candidates.pop().expect("more than one");
                    std::fs::remove_dir_all(&gone.dir).map_err(|e| Error::io(&gone.dir, e))?;
                }
                let path = out.join("candidates.json");
                let list: Vec<&serde_json::Value> = candidates.iter().map(|c| &c.summary).collect();
                std::fs::write(&path, serde_json::to_string_pretty(&list)?)
                    .map_err(|e| Error::io(&path, e))?;
            }
            if better(r.success, r.mpjpe_mm, best) {
                best = Some((r.success, r.mpjpe_mm));
                save(student, &best_dir)?;
                let json = serde_json::json!({"round": s.round, "samples": s.samples, "success": r.success, "mpjpe_mm": r.mpjpe_mm});
                let path = out.join("best.json");
                std::fs::write(&path, json.to_string()).map_err(|e| Error::io(&path, e))?;
            }
            progress.note(&format!("round {} samples {}: loss {:.5}, teacher share {:.2}, eval success {:.0} % MPJPE {:.1} mm", s.round, s.samples, s.loss, s.teacher_share, 100.0 * r.success, r.mpjpe_mm));
        }
        Ok(())
    };
    distill(&mut env, &mut student, &teachers, &dcfg, &mut on_round)?;
    Ok(DistillOutcome {
        samples: req.samples,
        rows: env.rows(),
        wall_s: started.elapsed().as_secs_f64(),
        policy_dir,
    })
}
