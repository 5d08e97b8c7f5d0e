//! `duet-train distill`: one student policy from per-clip teachers by online distillation
//! (`duet::distill`, docs/learning.md). Writes OUT/distill.csv (one row per round), OUT/eval_curve.csv
//! (clean evaluation on the training clips every `--eval-every` rounds, as `train` writes it) and
//! OUT/policy/ (the student, with a run.yaml, so `eval`, `render --policy` and the node read it).

use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use anyhow::{bail, Context, Result};
use candle_core::Device;
use clap::Args;
use duet::distill::{distill, DistillConfig, Teachers};
use duet::humanoid::{Humanoid, NUM_DOFS};
use duet::policy::Policy;
use duet::ppo::RolloutEnv;
use duet::sim::SimConfig;
use duet::task::env::TrackingEnv;
use duet::task::{eval, ObsLayout, TaskConfig, OBS_DIM};
use duet::policy::config::Arch;
use duet::train_config::{RunRecord, TrainConfig};

use super::{load_library, split_names};

#[derive(Args)]
pub struct DistillArgs {
    /// A teacher: `CLIP=POLICY_DIR` (repeat for each training clip; one policy may teach several).
    #[arg(long = "teacher", required = true)]
    teachers: Vec<String>,
    /// The student's network and task settings (its `network`, `task` and `seed`).
    #[arg(long, default_value = "params/train.yaml")]
    config: PathBuf,
    /// Override network.arch of the student.
    #[arg(long)]
    arch: Option<Arch>,
    #[arg(long, default_value = "data/manifest.yaml")]
    data: PathBuf,
    /// Run directory.
    #[arg(long)]
    out: PathBuf,
    /// Student rollout samples (character-steps).
    #[arg(long, default_value_t = DistillConfig::default().total_samples)]
    samples: u64,
    /// Worlds stepped together (two rows each).
    #[arg(long)]
    worlds: Option<usize>,
    #[arg(long, default_value_t = DistillConfig::default().learning_rate)]
    lr: f64,
    #[arg(long, default_value_t = DistillConfig::default().minibatch)]
    minibatch: usize,
    #[arg(long, default_value_t = DistillConfig::default().steps_per_round)]
    steps_per_round: usize,
    #[arg(long, default_value_t = DistillConfig::default().buffer_samples)]
    buffer: usize,
    /// Samples over which the rows executing the teacher's action fall from all to none.
    #[arg(long, default_value_t = DistillConfig::default().teacher_steer_samples)]
    teacher_steer: u64,
    #[arg(long, default_value_t = DistillConfig::default().action_noise)]
    action_noise: f64,
    /// Evaluate (eval_curve.csv) and save the student every this many rounds.
    #[arg(long, default_value_t = 25)]
    eval_every: u64,
}

/// The evaluation a `best_policy/` snapshot is chosen by: more training clips tracked to the end, then the
/// lower mean MPJPE (on the training clips: model selection, not a test figure).
fn better(success: f64, mpjpe_mm: f64, than: Option<(f64, f64)>) -> bool {
    than.is_none_or(|(s, m)| success > s || (success == s && mpjpe_mm < m))
}

/// A teacher must act on our observation and mean its action as the student's task maps it.
fn check_teacher(dir: &Path, record: &Option<RunRecord>, task: &TaskConfig, sim: &SimConfig) -> Result<()> {
    let Some(r) = record else { bail!("{}: no run.yaml: the teacher's task settings are unknown", dir.display()) };
    let t = &r.train.task;
    for (field, same) in [
        ("task.residual_action", t.residual_action == task.residual_action),
        ("task.action_scale", t.action_scale == task.action_scale),
        ("task.partner_obs", t.partner_obs == task.partner_obs),
        ("sim.control_hz", r.sim.control_hz == sim.control_hz),
    ] {
        if !same {
            bail!("{}: run.yaml field `{field}` differs from the student's: its actions would mean something else", dir.display());
        }
    }
    Ok(())
}

pub fn run(a: DistillArgs) -> Result<()> {
    let mut cfg = TrainConfig::from_file(&a.config)?;
    if let Some(arch) = a.arch {
        cfg.network.arch = arch;
    }
    if let Some(w) = a.worlds {
        cfg.task.worlds = w;
    }
    cfg.validate(&a.config.display().to_string())?;
    let h = Humanoid::default_description();
    let sim = SimConfig::default();
    // Teachers: CLIP=DIR, each directory loaded once.
    let mut dirs: Vec<PathBuf> = Vec::new();
    let mut clip_dir: Vec<(String, usize)> = Vec::new();
    for spec in &a.teachers {
        let Some((clip, dir)) = spec.split_once('=') else { bail!("--teacher `{spec}`: expected CLIP=POLICY_DIR") };
        let dir = PathBuf::from(dir);
        let k = dirs.iter().position(|d| *d == dir).unwrap_or_else(|| {
            dirs.push(dir.clone());
            dirs.len() - 1
        });
        clip_dir.push((clip.to_string(), k));
    }
    let mut policies = Vec::new();
    for dir in &dirs {
        let p = Policy::load_dir(dir, &h.hash(), &ObsLayout::hash(), &Device::Cpu).with_context(|| format!("loading teacher {}", dir.display()))?;
        check_teacher(dir, &RunRecord::load(dir)?, &cfg.task, &sim)?;
        policies.push(p);
    }
    let names: Vec<String> = clip_dir.iter().map(|(c, _)| c.clone()).collect();
    let lib = Arc::new(load_library(&a.data, &h, "all", split_names(&Some(names.join(","))).as_deref())?);
    let of_clip: Vec<usize> = lib.clips.iter().map(|c| clip_dir.iter().find(|(n, _)| *n == c.name).expect("every library clip was named").1).collect();
    let teachers = Teachers { policies, of_clip };
    eprintln!("distilling {} teacher(s) into a {} student on {} clip(s)", dirs.len(), cfg.network.arch.name(), lib.clips.len());

    let dcfg = DistillConfig {
        total_samples: a.samples,
        horizon: cfg.ppo.horizon,
        buffer_samples: a.buffer,
        minibatch: a.minibatch,
        steps_per_round: a.steps_per_round,
        learning_rate: a.lr,
        max_grad_norm: cfg.ppo.max_grad_norm,
        teacher_steer_samples: a.teacher_steer,
        action_noise: a.action_noise,
        seed: cfg.seed,
    };
    let mut env = TrackingEnv::new(lib.clone(), &h, &sim, &cfg.task, cfg.task.strategy(), cfg.task.worlds);
    env.reset(cfg.seed)?;
    let spec = cfg.policy_spec(OBS_DIM, NUM_DOFS, &h.hash(), &ObsLayout::hash());
    let mut student = Policy::new(spec, cfg.seed, &Device::Cpu)?;

    std::fs::create_dir_all(&a.out).with_context(|| format!("creating {}", a.out.display()))?;
    let record = RunRecord { train: duet::train_config::RunSettings::of(&cfg), sim: sim.clone(), manifest: a.data.display().to_string(), split: "all".into(), clips: Some(lib.clips.iter().map(|c| c.name.clone()).collect()) };
    let record_yaml = serde_yaml::to_string(&record)?;
    let policy_dir = a.out.join("policy");
    // The student's figures swing between evaluations (a clip tracked at one, lost at the next): the best
    // evaluation's student is kept beside the last one, with its round in best.json.
    let best_dir = a.out.join("best_policy");
    let mut best: Option<(f64, f64)> = None;
    let mut rounds = std::fs::File::create(a.out.join("distill.csv")).context("creating distill.csv")?;
    writeln!(rounds, "round,samples,loss,teacher_share,mean_track_reward,wall_s")?;
    let mut curve = std::fs::File::create(a.out.join("eval_curve.csv")).context("creating eval_curve.csv")?;
    writeln!(curve, "update,samples,success,mpjpe_mm,{}", lib.clips.iter().map(|c| format!("{}_mm", c.name)).collect::<Vec<_>>().join(","))?;
    let clean = TaskConfig { obs_noise: 0.0, throw_masses: Vec::new(), ..cfg.task.clone() };
    let started = std::time::Instant::now();
    let mut on_round = |s: &duet::distill::RoundStats, student: &Policy| -> duet::Result<()> {
        let io = |e: std::io::Error| duet::Error::io(&a.out, e);
        writeln!(rounds, "{},{},{:.6},{:.4},{:.5},{:.1}", s.round, s.samples, s.loss, s.teacher_share, s.mean_track_reward, started.elapsed().as_secs_f64()).map_err(io)?;
        if s.round % a.eval_every == 0 || s.samples >= a.samples {
            student.save_dir(&policy_dir)?;
            std::fs::write(policy_dir.join("run.yaml"), &record_yaml).map_err(io)?;
            let mut act = |obs: &[f32]| student.act(obs);
            let r = eval::evaluate(&lib, &h, &sim, &clean, &mut act)?;
            let per_clip: Vec<String> = r.clips.iter().map(|c| format!("{:.2}", c.mpjpe_mm)).collect();
            writeln!(curve, "{},{},{:.4},{:.2},{}", s.round, s.samples, r.success, r.mpjpe_mm, per_clip.join(",")).map_err(io)?;
            if better(r.success, r.mpjpe_mm, best) {
                best = Some((r.success, r.mpjpe_mm));
                student.save_dir(&best_dir)?;
                std::fs::write(best_dir.join("run.yaml"), &record_yaml).map_err(io)?;
                let json = serde_json::json!({"round": s.round, "samples": s.samples, "success": r.success, "mpjpe_mm": r.mpjpe_mm});
                std::fs::write(a.out.join("best.json"), json.to_string()).map_err(io)?;
            }
            eprintln!("round {} samples {}: loss {:.5}, teacher share {:.2}, eval success {:.0} % MPJPE {:.1} mm", s.round, s.samples, s.loss, s.teacher_share, 100.0 * r.success, r.mpjpe_mm);
        }
        Ok(())
    };
    distill(&mut env, &mut student, &teachers, &dcfg, &mut on_round)?;
    println!("{}", serde_json::json!({"samples": a.samples, "rows": env.rows(), "wall_s": started.elapsed().as_secs_f64(), "policy": policy_dir.display().to_string()}));
    Ok(())
}
