//! A training run directory (`duet-train train`): PPO from a config and a data set into
//! `OUT/checkpoints/`, `metrics.csv` (one row per update), `eval_curve.csv` (a clean evaluation on the
//! training clips at every checkpoint), `curves.png` and `policy/` (the newest policy with its run.yaml,
//! so a running training can be evaluated and rendered). A stopped run resumes from its newest
//! checkpoint and repeats nothing (docs/learning.md).

use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::Instant;

use candle_core::Device;

use super::evaluate::load_library;
use super::run_csv::RunCsv;
use super::{Progress, UpdateFigures};
use crate::collective::Collective;
use crate::curves::{self, CurvePoint};
use crate::humanoid::{Humanoid, NUM_DOFS};
use crate::policy::config::Arch;
use crate::policy::Policy;
use crate::ppo::{Trainer, UpdateStats};
use crate::sim::SimConfig;
use crate::task::env::{TakenMetrics, TrackingEnv};
use crate::task::{eval, ObsLayout, TaskConfig, OBS_DIM};
use crate::train_config::{RunRecord, RunSettings, TrainConfig};
use crate::{Error, Result};

/// `--init-policy`: the trainer's networks take a trained policy's weights, sigmas and observation
/// normaliser, for PPO after distillation (docs/learning.md; a distilled student's critic and gating
/// network are untrained: `ppo.critic_warmup_updates`). A progressive policy's experts stay frozen and
/// the next expert trains on top of them, started by copy-and-zero so the action is at first the
/// policy's own: the paper's residual expert. An MLP or MoE fine-tunes all its weights. A PNN is
/// refused: its columns follow a data schedule from the run's first sample. The networks' shapes must
/// be the config's (else the differing setting is named). Returns what it did, for the run's log.
pub fn start_from_policy(trainer: &mut Trainer, dir: &Path, humanoid_hash: &str) -> Result<String> {
    let yaml = dir.join("policy.yaml").display().to_string();
    let init = Policy::load_dir(dir, humanoid_hash, &ObsLayout::hash(), &Device::Cpu)?;
    if let Some((field, theirs, ours)) = init.spec.network_difference(&trainer.policy.spec) {
        return Err(Error::Invalid { file: yaml, field, msg: format!("the policy has {theirs}, the training config {ours}: --init-policy needs the same networks") });
    }
    let arch = init.spec.arch();
    if arch == Arch::Pnn {
        return Err(Error::Invalid { file: yaml, field: "network.arch".into(), msg: "a PNN cannot be continued by --init-policy: its columns follow a data schedule from the first sample".into() });
    }
    trainer.policy.spec.experts_in_use = init.spec.experts_in_use;
    let weights = dir.join("policy.safetensors");
    let mut tensors: std::collections::HashMap<String, candle_core::Tensor> =
        init.named_tensors()?.into_iter().collect();
    trainer.policy.load_tensors(&mut tensors, &weights)?;
    if arch != Arch::Progressive {
        return Ok(format!("fine-tuning every weight of {}", dir.display()));
    }
    let frozen = init.spec.experts_in_use;
    if !trainer.policy.activate_next_expert()? {
        return Err(Error::Invalid {
            file: yaml,
            field: "experts_in_use".into(),
            msg: format!("all {frozen} expert slots are in use: no expert left to train on top"),
        });
    }
    Ok(format!(
        "{frozen} expert(s) of {} frozen; training expert {} on top",
        dir.display(),
        frozen + 1
    ))
}

/// One training run: the flags of `duet-train train`, as data.
#[derive(Clone, Debug)]
pub struct TrainRequest {
    pub config: PathBuf,
    /// Data-set manifest.
    pub data: PathBuf,
    /// train | test | all.
    pub split: String,
    /// Only these clips of the manifest (from any split).
    pub clips: Option<Vec<String>>,
    /// The run directory.
    pub out: PathBuf,
    /// Continue from the newest loadable checkpoint in `out/checkpoints`.
    pub resume: bool,
    /// Start a fresh run from this trained policy directory instead of fresh weights
    /// ([`start_from_policy`]); a resumed run continues from its checkpoint and ignores it.
    pub init_policy: Option<PathBuf>,
    /// Overrides of the config's `ppo.total_samples`, `network.arch` and `task.worlds`.
    pub samples: Option<u64>,
    pub arch: Option<Arch>,
    pub worlds: Option<usize>,
    /// Simulation settings (default: the measured defaults).
    pub sim: Option<PathBuf>,
    /// Where the networks run: cpu, cuda or cuda:N.
    pub device: String,
}

/// What a training call reports when it ends (finished or stopped).
#[derive(Clone, Debug)]
pub struct TrainOutcome {
    pub samples: u64,
    pub updates: u64,
    pub wall_s: f64,
    pub samples_per_s: f64,
    /// Updates this call made (a resumed run's earlier ones not counted).
    pub session_updates: u64,
    pub policy_dir: PathBuf,
    pub stopped: bool,
}

const CSV_HEADER: &str = "update,samples,mean_reward,mean_track_reward,mpjpe_mm,success,episodes_ended,terminated,policy_loss,value_loss,approx_kl,clip_fraction,beta,predicted_active,experts_in_use,activated,rollout_s,update_s,learning_rate,action_std,bootstrap_max,episode_s";

fn csv_row(s: &UpdateStats, m: &TakenMetrics) -> String {
    format!(
        "{},{},{:.6},{:.6},{:.2},{:.4},{},{},{:.6},{:.6},{:.6},{:.4},{:.4},{:.4},{},{},{:.3},{:.3},{:.3e},{:.4},{:.3},{:.3}",
        s.update, s.samples, s.mean_reward, s.mean_track_reward, m.mpjpe_mm, m.success, s.episodes_ended, s.terminated, s.policy_loss, s.value_loss, s.approx_kl, s.clip_fraction, s.beta, s.predicted_active, s.experts_in_use, s.activated as u8, s.rollout_s, s.update_s, s.learning_rate, s.action_std, s.bootstrap_max, m.episode_s
    )
}

/// Curve points and expert activations read back from metrics.csv (so a resumed run plots its whole history).
fn read_curves(csv: &Path) -> Result<(Vec<CurvePoint>, Vec<f64>)> {
    let table = RunCsv::read(csv)?;
    let (samples, reward, mpjpe, success, activated) = (
        table.column("samples")?,
        table.column("mean_reward")?,
        table.column("mpjpe_mm")?,
        table.column("success")?,
        table.column("activated")?,
    );
    let points = table
        .rows()
        .iter()
        .map(|r| CurvePoint {
            samples: r[samples],
            reward: r[reward],
            mpjpe_mm: r[mpjpe],
            success: r[success],
        })
        .collect();
    let activations = table
        .rows()
        .iter()
        .filter(|r| r[activated] == 1.0)
        .map(|r| r[samples])
        .collect();
    Ok((points, activations))
}

fn plot_curves(csv: &Path, png: &Path, title: &str, progress: &mut dyn Progress) -> Result<()> {
    let (points, activations) = read_curves(csv)?;
    if let Some(w) = curves::plot(png, title, &points, &activations)? {
        progress.note(&w);
    }
    Ok(())
}

/// Trains (or resumes) the run of `req` until its budget or until `stop` is set, as one rank of
/// `comm` (each rank steps `task.worlds` worlds; rank 0 alone writes the run directory's files).
pub fn train(
    req: &TrainRequest,
    stop: &Arc<AtomicBool>,
    comm: Arc<dyn Collective>,
    progress: &mut dyn Progress,
) -> Result<TrainOutcome> {
    let writer = comm.rank() == 0;
    let mut cfg = TrainConfig::from_file(&req.config)?;
    if let Some(n) = req.samples {
        cfg.ppo.total_samples = n;
    }
    if let Some(a) = req.arch {
        cfg.network.arch = a;
    }
    if let Some(w) = req.worlds {
        cfg.task.worlds = w;
    }
    cfg.validate(&req.config.display().to_string())?;
    let sim = match &req.sim {
        Some(p) => SimConfig::from_file(p)?,
        None => SimConfig::default(),
    };
    let h = Humanoid::default_description();
    let lib = Arc::new(load_library(
        &req.data,
        &h,
        &req.split,
        req.clips.as_deref(),
    )?);
    progress.note(&format!(
        "data: {} clips from {} ({}), {:.1} s",
        lib.clips.len(),
        req.data.display(),
        req.split,
        lib.durations().iter().sum::<f64>()
    ));
    let mut env = TrackingEnv::new(
        lib.clone(),
        &h,
        &sim,
        &cfg.task,
        cfg.task.strategy(),
        cfg.task.worlds,
    )
    .with_collective(comm.clone());
    if cfg.network.arch == Arch::Pnn {
        env = env.with_pnn_schedule(cfg.pnn.columns)?;
        let total = cfg.ppo.total_samples;
        for (k, subset) in env.pnn_subsets().unwrap_or_default().iter().enumerate() {
            let names: Vec<String> = subset
                .iter()
                .map(|w| format!("{} {:.1}-{:.1} s", lib.clips[w.clip].name, w.start, w.end))
                .collect();
            progress.note(&format!(
                "PNN column {k} (until sample {}): {}",
                cfg.pnn.stage_end(total, k),
                names.join(", ")
            ));
        }
        if cfg.pnn.composer {
            progress.note(&format!(
                "PNN composer over the {} columns: from sample {} on, the whole data",
                cfg.pnn.columns,
                cfg.pnn.stage_end(total, cfg.pnn.columns - 1)
            ));
        }
    }
    let metrics = env.metrics.clone();
    let device = crate::policy::device_named(&req.device)?;
    let ckpt_dir = req.out.join("checkpoints");
    std::fs::create_dir_all(&ckpt_dir).map_err(|e| Error::io(&ckpt_dir, e))?;
    let csv_path = req.out.join("metrics.csv");

    let mut trainer = if req.resume {
        let r = Trainer::resume(&ckpt_dir, &cfg.trainer(), &device, &mut env)?;
        for e in &r.refused {
            progress.note(&format!("refused newer checkpoint: {e}"));
        }
        if writer {
            progress.note(&format!(
                "resumed from {} at {} samples",
                r.path.display(),
                r.trainer.progress.samples
            ));
        }
        r.trainer.with_collective(comm.clone())?
    } else {
        if crate::ppo::checkpoint::list(&ckpt_dir)?.first().is_some() {
            return Err(Error::resume(
                ckpt_dir.display().to_string(),
                "already holds checkpoints: pass --resume to continue, or choose another --out",
            ));
        }
        let spec = cfg.policy_spec(OBS_DIM, NUM_DOFS, &h.hash(), &ObsLayout::hash());
        let mut t = Trainer::new(cfg.trainer(), spec, &device)?.with_collective(comm.clone())?;
        if let Some(dir) = &req.init_policy {
            let said = start_from_policy(&mut t, dir, &h.hash())?;
            if writer {
                progress.note(&said);
            }
        }
        t.reset_env(&mut env)?;
        if writer {
            std::fs::write(&csv_path, format!("{CSV_HEADER}\n"))
                .map_err(|e| Error::io(&csv_path, e))?;
        }
        t
    };
    if comm.size() > 1 && writer {
        progress.note(&format!(
            "data-parallel: {} ranks x {} worlds",
            comm.size(),
            cfg.task.worlds
        ));
    }
    if std::env::var("DUET_FAULT_DRIFT_RANK")
        .ok()
        .and_then(|v| v.parse::<usize>().ok())
        == Some(comm.rank())
    {
        // Failure injection (tests/mpi_equivalence.rs): this rank's weights move off the others'.
        if let Some((name, var)) = trainer.policy.trainable_groups()[0].first() {
            progress.note(&format!(
                "rank {}: DUET_FAULT_DRIFT_RANK moves {name} by 1e-3",
                comm.rank()
            ));
            var.set(&(var.as_tensor() + 1e-3)?)?;
        }
    }
    // Every file below is rank 0's; the other ranks train and stay silent.
    if !writer {
        trainer.run(&mut env, Some(&ckpt_dir), stop, &mut |_, _| {})?;
        return Ok(TrainOutcome {
            samples: trainer.progress.samples,
            updates: trainer.progress.updates,
            wall_s: 0.0,
            samples_per_s: 0.0,
            session_updates: 0,
            policy_dir: req.out.join("policy"),
            stopped: stop.load(Ordering::SeqCst),
        });
    }
    // Keep the metrics rows the checkpoint covers (a resumed run repeats the updates after it).
    truncate_csv(&csv_path, trainer.progress.updates)?;

    progress.start(cfg.ppo.total_samples, trainer.progress.samples);
    let mut csv = std::fs::OpenOptions::new()
        .append(true)
        .open(&csv_path)
        .map_err(|e| Error::io(&csv_path, e))?;
    let started = Instant::now();
    let start_samples = trainer.progress.samples;
    let start_updates = trainer.progress.updates;
    let title = format!("{} on {} clip(s)", cfg.network.arch.name(), lib.clips.len());
    let curves_path = req.out.join("curves.png");
    let policy_dir = req.out.join("policy");
    let record = RunRecord {
        train: RunSettings::of(&cfg),
        sim,
        manifest: req.data.display().to_string(),
        split: req.split.clone(),
        clips: req.clips.clone(),
        init_policy: req.init_policy.as_ref().map(|p| p.display().to_string()),
    };
    let record_yaml = serde_yaml::to_string(&record)?;
    let save_policy = |policy: &Policy| -> Result<()> {
        policy.save_dir(&policy_dir)?;
        let path = policy_dir.join("run.yaml");
        std::fs::write(&path, &record_yaml).map_err(|e| Error::io(&path, e))
    };
    let every = cfg.checkpoint.every_updates;
    // The learning curve: clean evaluation on the training clips at every checkpoint (its own worlds and
    // seeds: the training run is unchanged by it). Rows past the checkpoint a run resumes from go.
    let curve_path = req.out.join("eval_curve.csv");
    let clean_task = TaskConfig {
        obs_noise: 0.0,
        throw_masses: Vec::new(),
        ..cfg.task.clone()
    };
    let curve_header = format!(
        "update,samples,success,mpjpe_mm,{}",
        lib.clips
            .iter()
            .map(|c| format!("{}_mm", c.name))
            .collect::<Vec<_>>()
            .join(",")
    );
    keep_curve_rows(&curve_path, &curve_header, trainer.progress.updates)?;
    let mut curve = std::fs::OpenOptions::new()
        .append(true)
        .open(&curve_path)
        .map_err(|e| Error::io(&curve_path, e))?;
    // The trainer's callback cannot fail: the first error is kept and returned once the run stops.
    let mut last_error: Option<Error> = None;
    // The policy directory follows the checkpoints, so a running training can be evaluated and rendered.
    let mut on_update = |s: &UpdateStats, policy: &Policy| {
        if s.update % every == 0 {
            if let Err(e) = save_policy(policy) {
                last_error = Some(e);
            }
            let mut act = |obs: &[f32]| policy.act(obs);
            let row = eval::evaluate(&lib, &h, &record.sim, &clean_task, &mut act).map(|r| {
                let per_clip: Vec<String> = r
                    .clips
                    .iter()
                    .map(|c| format!("{:.2}", c.mpjpe_mm))
                    .collect();
                format!(
                    "{},{},{:.4},{:.2},{}",
                    s.update,
                    s.samples,
                    r.success,
                    r.mpjpe_mm,
                    per_clip.join(",")
                )
            });
            match row {
                Ok(row) => {
                    if let Err(e) = writeln!(curve, "{row}") {
                        last_error = Some(Error::io(&curve_path, e));
                    }
                }
                Err(e) => last_error = Some(e),
            }
        }
        let m = metrics.lock().expect("metrics lock").take();
        let samples_per_s = (s.samples - start_samples) as f64 / started.elapsed().as_secs_f64();
        progress.update(&UpdateFigures {
            samples: s.samples,
            mean_reward: s.mean_reward,
            mpjpe_mm: m.mpjpe_mm,
            success: m.success,
            samples_per_s,
            experts_in_use: s.experts_in_use,
        });
        if let Err(e) = writeln!(csv, "{}", csv_row(s, &m)) {
            last_error = Some(Error::io(&csv_path, e));
        }
        if s.update % 10 == 0 {
            if let Err(e) = plot_curves(&csv_path, &curves_path, &title, &mut *progress) {
                last_error = Some(e);
            }
        }
    };
    trainer.run(&mut env, Some(&ckpt_dir), stop, &mut on_update)?;
    progress.finish();
    if let Some(e) = last_error {
        return Err(e);
    }
    plot_curves(&csv_path, &curves_path, &title, progress)?;
    save_policy(&trainer.policy)?;
    let wall_s = started.elapsed().as_secs_f64();
    Ok(TrainOutcome {
        samples: trainer.progress.samples,
        updates: trainer.progress.updates,
        wall_s,
        samples_per_s: (trainer.progress.samples - start_samples) as f64 / wall_s,
        session_updates: trainer.progress.updates - start_updates,
        policy_dir,
        stopped: stop.load(Ordering::SeqCst),
    })
}

/// The eval curve's rows up to update `updates` (a fresh file with `header` if there is none, or if
/// its header is another run's).
fn keep_curve_rows(path: &Path, header: &str, updates: u64) -> Result<()> {
    let text = std::fs::read_to_string(path).unwrap_or_default();
    let mut lines = text.lines();
    let mut kept = vec![header.to_string()];
    if lines.next() == Some(header) {
        kept.extend(
            lines
                .filter(|l| {
                    l.split(',')
                        .next()
                        .and_then(|u| u.parse::<u64>().ok())
                        .is_some_and(|u| u <= updates)
                })
                .map(str::to_string),
        );
    }
    std::fs::write(path, kept.join("\n") + "\n").map_err(|e| Error::io(path, e))
}

/// metrics.csv's header and the rows of the first `updates` updates (all of it, if none is there yet).
fn truncate_csv(path: &Path, updates: u64) -> Result<()> {
    let Ok(text) = std::fs::read_to_string(path) else {
        return std::fs::write(path, format!("{CSV_HEADER}\n")).map_err(|e| Error::io(path, e));
    };
    let kept: Vec<&str> = text.lines().take(1 + updates as usize).collect();
    std::fs::write(path, kept.join("\n") + "\n").map_err(|e| Error::io(path, e))
}

/// What `export_policy` wrote.
#[derive(Clone, Debug)]
pub struct ExportedPolicy {
    pub checkpoint: PathBuf,
    pub update: u64,
    /// Whether the run's `policy/run.yaml` was there to copy (without it the policy keeps the default
    /// task settings).
    pub record_copied: bool,
}

/// The policy of `run`'s newest readable checkpoint, with the run's record, as a directory `eval`,
/// `render` and the node read. Reads the run's files, writes none of them.
pub fn export_policy(run: &Path, out: &Path) -> Result<ExportedPolicy> {
    let (policy, update, checkpoint) =
        Trainer::newest_policy(&run.join("checkpoints"), &Device::Cpu)?;
    policy.save_dir(out)?;
    let record = run.join("policy/run.yaml");
    let record_copied = record.exists();
    let dest = out.join("run.yaml");
    // Exported into the run's own policy/, run.yaml is already there: a copy onto itself would empty it.
    let same_file = matches!((std::fs::canonicalize(&record), std::fs::canonicalize(&dest)), (Ok(a), Ok(b)) if a == b);
    if record_copied && !same_file {
        std::fs::copy(&record, &dest).map_err(|e| Error::io(&record, e))?;
    }
    Ok(ExportedPolicy {
        checkpoint,
        update,
        record_copied,
    })
}
