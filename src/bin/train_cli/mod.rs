//! `duet-train train`, `duet-train eval` and `duet-train compare` (compare.rs).

pub mod compare;
pub mod distill;
pub mod learning_curves;
pub mod ship;

use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::Instant;

use anyhow::{bail, Context, Result};
use candle_core::Device;
use clap::Args;
use duet::collective::Collective;
use duet::curves::{self, CurvePoint};
use duet::humanoid::{Humanoid, NUM_DOFS};
use duet::motion::dataset::Split;
use duet::motion::library::MotionLibrary;
use duet::policy::Policy;
use duet::ppo::{Trainer, UpdateStats};
use duet::sim::SimConfig;
use duet::task::env::{TakenMetrics, TrackingEnv};
use duet::task::{eval, perturb, ObsLayout, TaskConfig, OBS_DIM};
use duet::policy::config::Arch;
use duet::train_config::{RunRecord, TrainConfig};
use indicatif::{ProgressBar, ProgressStyle};

#[derive(Args, Clone)]
pub struct TrainArgs {
    #[arg(long, default_value = "params/train.yaml")]
    config: PathBuf,
    /// Data-set manifest.
    #[arg(long, default_value = "data/manifest.yaml")]
    data: PathBuf,
    /// train | test | all.
    #[arg(long, default_value = "train")]
    split: String,
    /// Only these clips of the manifest (comma-separated names, from any split).
    #[arg(long)]
    clips: Option<String>,
    /// Run directory: checkpoints/, metrics.csv, curves.png, policy/.
    #[arg(long)]
    out: PathBuf,
    /// Continue from the newest loadable checkpoint in OUT/checkpoints.
    #[arg(long)]
    resume: bool,
    /// Override ppo.total_samples.
    #[arg(long)]
    samples: Option<u64>,
    /// Override network.arch (mlp | moe | pnn | progressive).
    #[arg(long)]
    arch: Option<Arch>,
    /// Override task.worlds.
    #[arg(long)]
    worlds: Option<usize>,
    /// Simulation settings (default: the measured defaults).
    #[arg(long)]
    sim: Option<PathBuf>,
    /// Where the networks run: cpu, cuda or cuda:N (`--features cuda`); the physics is on the CPU.
    #[arg(long, default_value = "cpu")]
    device: String,
}

#[derive(Args)]
pub struct EvalArgs {
    /// Policy directory (policy.safetensors, policy.yaml, run.yaml).
    #[arg(long, required_unless_present = "bag")]
    policy: Option<PathBuf>,
    /// Score a recorded bag of duet-node's topics instead (an MCAP file, or a rosbag2 directory with MCAP
    /// storage): per character MPJPE and success as evaluation counts them, contact impulses and falls.
    #[arg(long, conflicts_with_all = ["policy", "data", "split", "clips", "frames", "throw_masses", "experts"])]
    bag: Option<PathBuf>,
    /// With --bag: the node's namespace in the bag.
    #[arg(long, default_value = "/duet", requires = "bag")]
    namespace: String,
    /// With --bag: score only the steps whose status names this reference source (stream | demo | hold | limp).
    #[arg(long, requires = "bag")]
    source: Option<String>,
    /// With --bag: score only the steps tracking a reference frame stamped at or after this time, s (a
    /// stream's first frame: what a client did before its clip is left out).
    #[arg(long, requires = "bag")]
    from_stamp: Option<f64>,
    /// Data-set manifest (default: the one the policy was trained on).
    #[arg(long)]
    data: Option<PathBuf>,
    /// train | test | all (default: the policy's training split).
    #[arg(long)]
    split: Option<String>,
    /// Only these clips (comma-separated; default: the policy's training clips when evaluating its
    /// own manifest and split).
    #[arg(long)]
    clips: Option<String>,
    /// Also write the error of every frame (clip,frame,time_s,error_mm) to this CSV file.
    #[arg(long)]
    frames: Option<PathBuf>,
    /// Gaussian observation noise of this scale (default 0: clean tracking, whatever the policy was
    /// trained with).
    #[arg(long, default_value_t = 0.0)]
    obs_noise: f64,
    /// Throw objects of these masses at the characters, kg, comma-separated (e.g. 3,7,15): one per
    /// `--throw-interval` seconds on average, from a fixed seed per clip.
    #[arg(long)]
    throw_masses: Option<String>,
    #[arg(long, default_value_t = 1.0)]
    throw_interval: f64,
    /// Act with the first K experts (columns) of a progressive or PNN policy only.
    #[arg(long)]
    experts: Option<usize>,
}

impl EvalArgs {
    /// Clean evaluation of `policy` on its own data set and split.
    fn of(policy: &Path) -> EvalArgs {
        EvalArgs { policy: Some(policy.to_path_buf()), bag: None, namespace: "/duet".into(), source: None, from_stamp: None, data: None, split: None, clips: None, frames: None, obs_noise: 0.0, throw_masses: None, throw_interval: 1.0, experts: None }
    }
}

fn parse_split(s: &str) -> Result<Option<Split>> {
    match s {
        "train" => Ok(Some(Split::Train)),
        "test" => Ok(Some(Split::Test)),
        "all" => Ok(None),
        other => bail!("--split: expected train | test | all, got `{other}`"),
    }
}

/// The clips of `split`, or, when clips are named, those clips wherever they sit in the manifest (a
/// study's own held-out clips need not be the manifest's test split).
fn load_library(manifest: &Path, h: &Humanoid, split: &str, clips: Option<&[String]>) -> Result<MotionLibrary> {
    let split_filter = parse_split(split)?;
    let load = |s| MotionLibrary::from_manifest(manifest, h, s).with_context(|| format!("loading {}", manifest.display()));
    let mut lib = load(if clips.is_some() { None } else { split_filter })?;
    if let Some(names) = clips {
        for n in names {
            if !lib.clips.iter().any(|c| &c.name == n) {
                bail!("{}: no clip `{n}`", manifest.display());
            }
        }
        lib.clips.retain(|c| names.contains(&c.name));
    }
    if lib.clips.is_empty() {
        bail!("{}: split {split} has no clips", manifest.display());
    }
    Ok(lib)
}

fn split_names(s: &Option<String>) -> Option<Vec<String>> {
    s.as_ref().map(|s| s.split(',').map(|n| n.trim().to_string()).filter(|n| !n.is_empty()).collect())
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
    let text = std::fs::read_to_string(csv).with_context(|| format!("reading {}", csv.display()))?;
    let mut points = Vec::new();
    let mut activations = Vec::new();
    for line in text.lines().skip(1) {
        let f: Vec<&str> = line.split(',').collect();
        let num = |i: usize| f.get(i).and_then(|v| v.parse::<f64>().ok()).unwrap_or(f64::NAN);
        points.push(CurvePoint { samples: num(1), reward: num(2), mpjpe_mm: num(4), success: num(5) });
        if f.get(15) == Some(&"1") {
            activations.push(num(1));
        }
    }
    Ok((points, activations))
}

/// What a training call reports when it ends (finished or stopped by Ctrl-C).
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

/// A flag that Ctrl-C sets (installed once per process: `train` and `compare` share it).
pub fn ctrl_c_flag() -> Result<Arc<AtomicBool>> {
    let stop = Arc::new(AtomicBool::new(false));
    let flag = stop.clone();
    ctrlc::set_handler(move || flag.store(true, Ordering::SeqCst)).context("installing the Ctrl-C handler")?;
    Ok(stop)
}

pub fn train(args: TrainArgs) -> Result<()> {
    let stop = ctrl_c_flag()?;
    // Under `mpirun -n K` (the `mpi` feature) the K processes are the ranks of one run (docs/cluster.md).
    let comm = duet::collective::from_environment()?;
    let o = run_training(&args, &stop, comm.clone())?;
    if comm.rank() != 0 {
        return Ok(());
    }
    let mut summary = serde_json::json!({"samples": o.samples, "updates": o.updates, "wall_s": o.wall_s, "samples_per_s": o.samples_per_s, "policy": o.policy_dir, "stopped": o.stopped});
    if comm.size() > 1 {
        // Rank 0's collective traffic per update of this session (docs/cluster.md's scaling model).
        let (t, n) = (comm.traffic(), o.session_updates.max(1) as f64);
        summary["ranks"] = comm.size().into();
        summary["collective_per_update"] = serde_json::json!({"calls": t.calls as f64 / n, "bytes": t.bytes as f64 / n, "seconds": t.seconds / n});
    }
    println!("{summary}");
    Ok(())
}

#[derive(Args)]
pub struct ExportPolicyArgs {
    /// The training run directory (its `checkpoints/`, and `policy/run.yaml` for the run's settings).
    pub run: PathBuf,
    /// The policy directory to write (`policy.safetensors`, `policy.yaml`, `run.yaml`).
    pub out: PathBuf,
}

/// `duet-train export-policy RUN OUT`: the policy of RUN's newest readable checkpoint, with the run's
/// record, as a directory `eval`, `render` and the node read. Reads the run's files, writes none of them.
pub fn export_policy(args: ExportPolicyArgs) -> Result<()> {
    let (policy, updates, path) = Trainer::newest_policy(&args.run.join("checkpoints"), &Device::Cpu)?;
    policy.save_dir(&args.out)?;
    let record = args.run.join("policy/run.yaml");
    if record.exists() {
        std::fs::copy(&record, args.out.join("run.yaml")).with_context(|| format!("copying {}", record.display()))?;
    } else {
        eprintln!("{} is missing: the policy keeps the default task settings", record.display());
    }
    println!("{}", serde_json::json!({"policy": args.out, "checkpoint": path, "update": updates}));
    Ok(())
}

/// `duet-train train-each`: one independent run per clip of `--clips` into `OUT/<clip>` (a data set's
/// teachers, docs/learning.md), spread over the ranks of `mpirun -n K` (clip i on rank i mod K; one
/// process trains them all in turn). With `--resume`, runs that have checkpoints continue and the
/// others start.
pub fn train_each(args: TrainArgs) -> Result<()> {
    let stop = ctrl_c_flag()?;
    let comm = duet::collective::from_environment()?;
    let clips = split_names(&args.clips).context("train-each: --clips names the runs (one per clip)")?;
    for clip in clips.iter().skip(comm.rank()).step_by(comm.size()) {
        let out = args.out.join(clip);
        let has_checkpoints = duet::ppo::checkpoint::list(&out.join("checkpoints")).map(|c| !c.is_empty()).unwrap_or(false);
        let run = TrainArgs { clips: Some(clip.clone()), out, resume: args.resume && has_checkpoints, ..args.clone() };
        let o = run_training(&run, &stop, Arc::new(duet::collective::Single))?;
        println!(
            "{}",
            serde_json::json!({"rank": comm.rank(), "clip": clip, "samples": o.samples, "updates": o.updates, "wall_s": o.wall_s, "samples_per_s": o.samples_per_s, "policy": o.policy_dir, "stopped": o.stopped})
        );
        if o.stopped {
            break;
        }
    }
    Ok(())
}

/// Trains (or resumes) the run of `args` until its budget or until `stop` is set, as one rank of
/// `comm` (each rank steps `task.worlds` worlds; rank 0 alone writes the run directory's files).
pub fn run_training(args: &TrainArgs, stop: &Arc<AtomicBool>, comm: Arc<dyn Collective>) -> Result<TrainOutcome> {
    let writer = comm.rank() == 0;
    let mut cfg = TrainConfig::from_file(&args.config)?;
    if let Some(n) = args.samples {
        cfg.ppo.total_samples = n;
    }
    if let Some(a) = args.arch {
        cfg.network.arch = a;
    }
    if let Some(w) = args.worlds {
        cfg.task.worlds = w;
    }
    cfg.validate(&args.config.display().to_string())?;
    let sim = match &args.sim {
        Some(p) => SimConfig::from_file(p)?,
        None => SimConfig::default(),
    };
    let h = Humanoid::default_description();
    let clips = split_names(&args.clips);
    let lib = Arc::new(load_library(&args.data, &h, &args.split, clips.as_deref())?);
    eprintln!("data: {} clips from {} ({}), {:.1} s", lib.clips.len(), args.data.display(), args.split, lib.durations().iter().sum::<f64>());
    let mut env = TrackingEnv::new(lib.clone(), &h, &sim, &cfg.task, cfg.task.strategy(), cfg.task.worlds).with_collective(comm.clone());
    if cfg.network.arch == Arch::Pnn {
        env = env.with_pnn_schedule(cfg.pnn.columns)?;
        let total = cfg.ppo.total_samples;
        for (k, subset) in env.pnn_subsets().unwrap_or_default().iter().enumerate() {
            let names: Vec<String> = subset.iter().map(|w| format!("{} {:.1}-{:.1} s", lib.clips[w.clip].name, w.start, w.end)).collect();
            eprintln!("PNN column {k} (until sample {}): {}", cfg.pnn.stage_end(total, k), names.join(", "));
        }
        if cfg.pnn.composer {
            eprintln!("PNN composer over the {} columns: from sample {} on, the whole data", cfg.pnn.columns, cfg.pnn.stage_end(total, cfg.pnn.columns - 1));
        }
    }
    let metrics = env.metrics.clone();
    let device = duet::policy::device_named(&args.device)?;
    let ckpt_dir = args.out.join("checkpoints");
    std::fs::create_dir_all(&ckpt_dir).with_context(|| format!("creating {}", ckpt_dir.display()))?;
    let csv_path = args.out.join("metrics.csv");

    let mut trainer = if args.resume {
        let r = Trainer::resume(&ckpt_dir, &cfg.trainer(), &device, &mut env)?;
        for e in &r.refused {
            eprintln!("refused newer checkpoint: {e}");
        }
        if writer {
            eprintln!("resumed from {} at {} samples", r.path.display(), r.trainer.progress.samples);
        }
        r.trainer.with_collective(comm.clone())?
    } else {
        if duet::ppo::checkpoint::list(&ckpt_dir)?.first().is_some() {
            bail!("{} already holds checkpoints: pass --resume to continue, or choose another --out", ckpt_dir.display());
        }
        let spec = cfg.policy_spec(OBS_DIM, NUM_DOFS, &h.hash(), &ObsLayout::hash());
        let mut t = Trainer::new(cfg.trainer(), spec, &device)?.with_collective(comm.clone())?;
        t.reset_env(&mut env)?;
        if writer {
            std::fs::write(&csv_path, format!("{CSV_HEADER}\n")).with_context(|| format!("writing {}", csv_path.display()))?;
        }
        t
    };
    if comm.size() > 1 && writer {
        eprintln!("data-parallel: {} ranks x {} worlds", comm.size(), cfg.task.worlds);
    }
    if std::env::var("DUET_FAULT_DRIFT_RANK").ok().and_then(|v| v.parse::<usize>().ok()) == Some(comm.rank()) {
        // Failure injection (tests/mpi_equivalence.rs): this rank's weights move off the others'.
        if let Some((name, var)) = trainer.policy.trainable_groups()[0].first() {
            eprintln!("rank {}: DUET_FAULT_DRIFT_RANK moves {name} by 1e-3", comm.rank());
            var.set(&(var.as_tensor() + 1e-3)?)?;
        }
    }
    // Every file below is rank 0's; the other ranks train and stay silent.
    if !writer {
        trainer.run(&mut env, Some(&ckpt_dir), stop, &mut |_, _| {})?;
        return Ok(TrainOutcome { samples: trainer.progress.samples, updates: trainer.progress.updates, wall_s: 0.0, samples_per_s: 0.0, session_updates: 0, policy_dir: args.out.join("policy"), stopped: stop.load(Ordering::SeqCst) });
    }
    // Keep the metrics rows the checkpoint covers (a resumed run repeats the updates after it).
    truncate_csv(&csv_path, trainer.progress.updates)?;

    let bar = ProgressBar::new(cfg.ppo.total_samples);
    bar.set_style(ProgressStyle::with_template("{bar:30} {pos}/{len} samples  {msg}  ETA {eta}").expect("valid template"));
    bar.set_position(trainer.progress.samples);
    let mut csv = std::fs::OpenOptions::new().append(true).open(&csv_path).with_context(|| format!("opening {}", csv_path.display()))?;
    let started = Instant::now();
    let start_samples = trainer.progress.samples;
    let start_updates = trainer.progress.updates;
    let title = format!("{} on {} clip(s)", cfg.network.arch.name(), lib.clips.len());
    let curves_path = args.out.join("curves.png");
    let policy_dir = args.out.join("policy");
    let record = RunRecord { train: duet::train_config::RunSettings::of(&cfg), sim, manifest: args.data.display().to_string(), split: args.split.clone(), clips };
    let record_yaml = serde_yaml::to_string(&record)?;
    let save_policy = |policy: &Policy| -> Result<()> {
        policy.save_dir(&policy_dir)?;
        std::fs::write(policy_dir.join("run.yaml"), &record_yaml).context("writing run.yaml")
    };
    let every = cfg.checkpoint.every_updates;
    // The learning curve: clean evaluation on the training clips at every checkpoint (its own worlds and
    // seeds: the training run is unchanged by it). Rows past the checkpoint a run resumes from go.
    let curve_path = args.out.join("eval_curve.csv");
    let clean_task = TaskConfig { obs_noise: 0.0, throw_masses: Vec::new(), ..cfg.task.clone() };
    let curve_header = format!("update,samples,success,mpjpe_mm,{}", lib.clips.iter().map(|c| format!("{}_mm", c.name)).collect::<Vec<_>>().join(","));
    keep_curve_rows(&curve_path, &curve_header, trainer.progress.updates)?;
    let mut curve = std::fs::OpenOptions::new().append(true).open(&curve_path).with_context(|| format!("opening {}", curve_path.display()))?;
    let mut last_error: Option<anyhow::Error> = None;
    // The policy directory follows the checkpoints, so a running training can be evaluated and rendered.
    let mut on_update = |s: &UpdateStats, policy: &Policy| {
        if s.update % every == 0 {
            if let Err(e) = save_policy(policy) {
                last_error = Some(e);
            }
            let mut act = |obs: &[f32]| policy.act(obs);
            let row = eval::evaluate(&lib, &h, &record.sim, &clean_task, &mut act).map(|r| {
                let per_clip: Vec<String> = r.clips.iter().map(|c| format!("{:.2}", c.mpjpe_mm)).collect();
                format!("{},{},{:.4},{:.2},{}", s.update, s.samples, r.success, r.mpjpe_mm, per_clip.join(","))
            });
            match row {
                Ok(row) => {
                    if let Err(e) = writeln!(curve, "{row}") {
                        last_error = Some(e.into());
                    }
                }
                Err(e) => last_error = Some(e.into()),
            }
        }
        let m = metrics.lock().expect("metrics lock").take();
        let rate = (s.samples - start_samples) as f64 / started.elapsed().as_secs_f64();
        bar.set_position(s.samples);
        bar.set_message(format!("reward {:.3}  MPJPE {:.0} mm  success {:.2}  {:.0} samples/s  experts {}", s.mean_reward, m.mpjpe_mm, m.success, rate, s.experts_in_use));
        if let Err(e) = writeln!(csv, "{}", csv_row(s, &m)) {
            last_error = Some(e.into());
        }
        if s.update % 10 == 0 {
            if let Err(e) = plot_curves(&csv_path, &curves_path, &title) {
                last_error = Some(e);
            }
        }
    };
    trainer.run(&mut env, Some(&ckpt_dir), stop, &mut on_update)?;
    bar.finish();
    if let Some(e) = last_error {
        return Err(e.context("writing metrics or curves"));
    }
    plot_curves(&csv_path, &curves_path, &title)?;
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
        kept.extend(lines.filter(|l| l.split(',').next().and_then(|u| u.parse::<u64>().ok()).is_some_and(|u| u <= updates)).map(str::to_string));
    }
    std::fs::write(path, kept.join("\n") + "\n").with_context(|| format!("writing {}", path.display()))
}

fn truncate_csv(path: &Path, updates: u64) -> Result<()> {
    let Ok(text) = std::fs::read_to_string(path) else {
        return std::fs::write(path, format!("{CSV_HEADER}\n")).with_context(|| format!("writing {}", path.display()));
    };
    let kept: Vec<&str> = text.lines().take(1 + updates as usize).collect();
    std::fs::write(path, kept.join("\n") + "\n").with_context(|| format!("writing {}", path.display()))
}

fn plot_curves(csv: &Path, png: &Path, title: &str) -> Result<()> {
    let (points, activations) = read_curves(csv)?;
    if let Some(w) = curves::plot(png, title, &points, &activations)? {
        eprintln!("{w}");
    }
    Ok(())
}

pub fn eval(args: EvalArgs) -> Result<()> {
    if let Some(bag) = &args.bag {
        return eval_bag(bag, &args.namespace, args.source.as_deref(), args.from_stamp);
    }
    let (report, summary) = run_eval(&args)?;
    print!("{}", eval_table(&report, &summary));
    println!("{summary}");
    Ok(())
}

/// The per-clip table `eval` prints (markdown), ending with the line over all clips.
fn eval_table(report: &eval::EvalReport, summary: &serde_json::Value) -> String {
    let mut t = String::from("| clip | kind | frames | success | MPJPE mm |\n|---|---|---|---|---|\n");
    for c in &report.clips {
        t += &format!("| {} | {} | {} | {} | {:.1} |\n", c.name, if c.synthetic { "composed" } else { "real" }, c.frames, if c.success { "yes" } else { "no" }, c.mpjpe_mm);
    }
    t += &format!("| all ({}) | | {} | {:.0}% | {:.1} |\n", summary["split"].as_str().unwrap_or(""), report.frames, 100.0 * report.success, report.mpjpe_mm);
    t
}

/// `eval --bag`: a table per character and, last, one JSON line with `success` and `mpjpe_mm` as `eval`'s.
fn eval_bag(bag: &Path, namespace: &str, source: Option<&str>, from_stamp: Option<f64>) -> Result<()> {
    let r = duet::ros::bag::evaluate_bag(bag, namespace, source, from_stamp, &Humanoid::default_description())?;
    println!("| character | frames | success | MPJPE mm | node's MPJPE mm | worst frame mm | falls | partner impulse N s (sum / max) | object impulse N s (sum / max) |");
    println!("|---|---|---|---|---|---|---|---|---|");
    for c in &r.characters {
        println!("| {} | {} | {} | {:.1} | {:.1} | {:.1} | {} | {:.2} / {:.2} | {:.2} / {:.2} |", c.name, c.frames, if c.success { "yes" } else { "no" }, c.mpjpe_mm, c.status_mpjpe_mm, c.worst_frame_mm, c.falls, c.partner_impulse_ns, c.partner_impulse_max_ns, c.object_impulse_ns, c.object_impulse_max_ns);
    }
    println!("| both | {} | {:.0}% | {:.1} | | | {} | | |", r.frames, 100.0 * r.success, r.mpjpe_mm, r.characters.iter().map(|c| c.falls).sum::<usize>());
    eprintln!("{}: {} of {} states scored over {:.2} s; reference from the stream {}, from the markers' ghost {}; {} steps with a fall scored with the status's figures (the state shows the reset)", bag.display(), r.frames, r.states, r.span_s, r.reference_from_stream, r.reference_from_ghost, r.fall_frames);
    let summary = serde_json::json!({
        "bag": bag,
        "source": source,
        "from_stamp": from_stamp,
        "success": r.success,
        "mpjpe_mm": r.mpjpe_mm,
        "frames": r.frames,
        "states": r.states,
        "span_s": r.span_s,
        "falls": r.characters.iter().map(|c| c.falls).sum::<usize>(),
        "fall_frames": r.fall_frames,
        "status_mpjpe_mm": r.characters.iter().map(|c| c.status_mpjpe_mm).sum::<f64>() / r.characters.len() as f64,
        "reference": {"stream": r.reference_from_stream, "ghost": r.reference_from_ghost},
        "sources": r.sources,
        "characters": r.characters,
    });
    println!("{summary}");
    Ok(())
}

/// Evaluates as `args` says: the report and its JSON summary (the line `eval` prints last).
pub fn run_eval(args: &EvalArgs) -> Result<(eval::EvalReport, serde_json::Value)> {
    let h = Humanoid::default_description();
    let policy_dir = args.policy.as_deref().context("--policy: a policy directory is needed without --bag")?;
    let record = RunRecord::load(policy_dir)?;
    let mut policy = Policy::load_dir(policy_dir, &h.hash(), &ObsLayout::hash(), &Device::Cpu)?;
    if let Some(k) = args.experts {
        policy.limit_experts(k).with_context(|| policy_dir.display().to_string())?;
    }
    let (mut task, sim) = match &record {
        Some(r) => (r.train.task.clone(), r.sim.clone()),
        None => (TaskConfig::default(), SimConfig::default()),
    };
    task.obs_noise = args.obs_noise;
    task.throw_masses = match &args.throw_masses {
        Some(list) => list.split(',').map(|m| m.trim().parse::<f64>().with_context(|| format!("--throw-masses: `{m}` is not a mass in kg"))).collect::<Result<_>>()?,
        None => Vec::new(),
    };
    task.throw_interval_s = args.throw_interval;
    task.validate("eval flags").map_err(|e| anyhow::anyhow!("{e}"))?;
    let manifest = match (&args.data, &record) {
        (Some(d), _) => d.clone(),
        (None, Some(r)) => PathBuf::from(&r.manifest),
        (None, None) => bail!("{}: no run.yaml records the data set; pass --data", policy_dir.display()),
    };
    let split = args.split.clone().or_else(|| record.as_ref().map(|r| r.split.clone())).unwrap_or_else(|| "train".into());
    // The policy's own clip list applies when evaluating the data it was trained on.
    let same_data = record.as_ref().is_some_and(|r| Path::new(&r.manifest) == manifest && (r.split == split || split == "train"));
    let clips = split_names(&args.clips).or_else(|| if same_data { record.as_ref().and_then(|r| r.clips.clone()) } else { None });
    let lib = load_library(&manifest, &h, &split, clips.as_deref())?;
    let mut act = |obs: &[f32]| policy.act(obs);
    let report = eval::evaluate(&lib, &h, &sim, &task, &mut act)?;
    if let Some(path) = &args.frames {
        let mut csv = String::from("clip,frame,time_s,error_mm\n");
        for c in &report.clips {
            for (k, e) in c.frame_error_mm.iter().enumerate() {
                csv += &format!("{},{k},{:.4},{e:.2}\n", c.name, (k + 1) as f64 / sim.control_hz);
            }
        }
        std::fs::write(path, csv).with_context(|| format!("writing {}", path.display()))?;
    }
    // Summaries of a group of clips: real and composed apart, interactions and single clips apart.
    let part = |keep: &dyn Fn(&eval::ClipResult) -> bool| {
        let cs: Vec<&eval::ClipResult> = report.clips.iter().filter(|c| keep(c)).collect();
        let frames: usize = cs.iter().map(|c| c.frames).sum();
        if cs.is_empty() {
            return serde_json::Value::Null;
        }
        serde_json::json!({
            "clips": cs.len(),
            "frames": frames,
            "success": cs.iter().filter(|c| c.success).count() as f64 / cs.len() as f64,
            "mpjpe_mm": cs.iter().map(|c| c.mpjpe_mm * c.frames as f64).sum::<f64>() / frames.max(1) as f64,
        })
    };
    let mut summary = serde_json::json!({
        "success": report.success,
        "mpjpe_mm": report.mpjpe_mm,
        "clips": report.clips.len(),
        "frames": report.frames,
        "split": split,
        "real": part(&|c| !c.synthetic),
        "synthetic": part(&|c| c.synthetic),
        "pairs": part(&|c| c.pair),
        "singles": part(&|c| !c.pair),
        "per_clip": report.clips.iter().map(|c| serde_json::json!({"name": c.name, "frames": c.frames, "success": c.success, "mpjpe_mm": c.mpjpe_mm})).collect::<Vec<_>>(),
    });
    if perturb::perturbed(&task) {
        summary["obs_noise"] = serde_json::json!(task.obs_noise);
        summary["throw_masses"] = serde_json::json!(task.throw_masses);
    }
    if let Some(k) = args.experts {
        summary["experts"] = serde_json::json!(k);
    }
    Ok((report, summary))
}
