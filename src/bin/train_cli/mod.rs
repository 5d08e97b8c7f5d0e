//! The flags of `duet-train train`, `train-each`, `eval`, `export-policy`, `compare`, `distill`, `ship` and
//! `curves`, parsed into the requests of `duet::experiment`, and what those return, printed.

pub mod compare;
pub mod distill;
pub mod learning_curves;
pub mod ship;

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

use anyhow::{Context, Result};
use clap::Args;
use duet::experiment::evaluate::{evaluate_policy, table, EvalRequest};
use duet::experiment::train::{export_policy as export, train as run_training, TrainRequest};
use duet::experiment::{Progress, UpdateFigures};
use duet::humanoid::Humanoid;
use duet::policy::config::Arch;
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
    /// Start from this trained policy (e.g. a distilled student) instead of fresh weights: a progressive
    /// policy's experts stay frozen and a new expert trains on top; an MLP or MoE fine-tunes all weights.
    #[arg(long)]
    init_policy: Option<PathBuf>,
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

#[derive(Args, Clone)]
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

impl From<&TrainArgs> for TrainRequest {
    fn from(a: &TrainArgs) -> TrainRequest {
        TrainRequest {
            config: a.config.clone(),
            data: a.data.clone(),
            split: a.split.clone(),
            clips: split_names(&a.clips),
            out: a.out.clone(),
            resume: a.resume,
            init_policy: a.init_policy.clone(),
            samples: a.samples,
            arch: a.arch,
            worlds: a.worlds,
            sim: a.sim.clone(),
            device: a.device.clone(),
        }
    }
}

impl EvalArgs {
    fn request(&self) -> Result<EvalRequest> {
        let policy = self
            .policy
            .clone()
            .context("--policy: a policy directory is needed without --bag")?;
        let throw_masses = match &self.throw_masses {
            Some(list) => list
                .split(',')
                .map(|m| {
                    m.trim()
                        .parse::<f64>()
                        .with_context(|| format!("--throw-masses: `{m}` is not a mass in kg"))
                })
                .collect::<Result<_>>()?,
            None => Vec::new(),
        };
        Ok(EvalRequest {
            policy,
            data: self.data.clone(),
            split: self.split.clone(),
            clips: split_names(&self.clips),
            frames: self.frames.clone(),
            obs_noise: self.obs_noise,
            throw_masses,
            throw_interval_s: self.throw_interval,
            experts: self.experts,
        })
    }
}

/// A comma-separated list of clip names.
pub fn split_names(s: &Option<String>) -> Option<Vec<String>> {
    s.as_ref().map(|s| {
        s.split(',')
            .map(|n| n.trim().to_string())
            .filter(|n| !n.is_empty())
            .collect()
    })
}

/// A flag that Ctrl-C sets (installed once per process: `train` and `compare` share it).
pub fn ctrl_c_flag() -> Result<Arc<AtomicBool>> {
    let stop = Arc::new(AtomicBool::new(false));
    let flag = stop.clone();
    ctrlc::set_handler(move || flag.store(true, Ordering::SeqCst))
        .context("installing the Ctrl-C handler")?;
    Ok(stop)
}

/// Notes to stderr and, while a run trains, a progress bar of its samples.
#[derive(Default)]
pub struct Bar(Option<ProgressBar>);

impl Progress for Bar {
    fn note(&mut self, line: &str) {
        match &self.0 {
            Some(bar) => bar.println(line),
            None => eprintln!("{line}"),
        }
    }

    fn start(&mut self, total_samples: u64, samples: u64) {
        let bar = ProgressBar::new(total_samples);
        bar.set_style(
            ProgressStyle::with_template("{bar:30} {pos}/{len} samples  {msg}  ETA {eta}")
                .expect("valid template"),
        );
        bar.set_position(samples);
        self.0 = Some(bar);
    }

    fn update(&mut self, f: &UpdateFigures) {
        if let Some(bar) = &self.0 {
            bar.set_position(f.samples);
            bar.set_message(format!(
                "reward {:.3}  MPJPE {:.0} mm  success {:.2}  {:.0} samples/s  experts {}",
                f.mean_reward, f.mpjpe_mm, f.success, f.samples_per_s, f.experts_in_use
            ));
        }
    }

    fn finish(&mut self) {
        if let Some(bar) = self.0.take() {
            bar.finish();
        }
    }
}

pub fn train(args: TrainArgs) -> Result<()> {
    let stop = ctrl_c_flag()?;
    // Under `mpirun -n K` (the `mpi` feature) the K processes are the ranks of one run (docs/cluster.md).
    let comm = duet::collective::from_environment()?;
    let o = run_training(
        &TrainRequest::from(&args),
        &stop,
        comm.clone(),
        &mut Bar::default(),
    )?;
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
    let e = export(&args.run, &args.out)?;
    if !e.record_copied {
        eprintln!(
            "{} is missing: the policy keeps the default task settings",
            args.run.join("policy/run.yaml").display()
        );
    }
    println!(
        "{}",
        serde_json::json!({"policy": args.out, "checkpoint": e.checkpoint, "update": e.update})
    );
    Ok(())
}

/// `duet-train train-each`: one independent run per clip of `--clips` into `OUT/<clip>` (a data set's
/// teachers, docs/learning.md), spread over the ranks of `mpirun -n K` (clip i on rank i mod K; one
/// process trains them all in turn). With `--resume`, runs that have checkpoints continue and the
/// others start.
pub fn train_each(args: TrainArgs) -> Result<()> {
    let stop = ctrl_c_flag()?;
    let comm = duet::collective::from_environment()?;
    let clips =
        split_names(&args.clips).context("train-each: --clips names the runs (one per clip)")?;
    for clip in clips.iter().skip(comm.rank()).step_by(comm.size()) {
        let out = args.out.join(clip);
        let has_checkpoints = duet::ppo::checkpoint::list(&out.join("checkpoints"))
            .map(|c| !c.is_empty())
            .unwrap_or(false);
        let run = TrainArgs {
            clips: Some(clip.clone()),
            out,
            resume: args.resume && has_checkpoints,
            ..args.clone()
        };
        let o = run_training(
            &TrainRequest::from(&run),
            &stop,
            Arc::new(duet::collective::Single),
            &mut Bar::default(),
        )?;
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

pub fn eval(args: EvalArgs) -> Result<()> {
    if let Some(bag) = &args.bag {
        return eval_bag(
            bag,
            &args.namespace,
            args.source.as_deref(),
            args.from_stamp,
        );
    }
    let (report, summary) = evaluate_policy(&args.request()?)?;
    print!("{}", table(&report, &summary));
    println!("{summary}");
    Ok(())
}

/// `eval --bag`: a table per character and, last, one JSON line with `success` and `mpjpe_mm` as `eval`'s.
fn eval_bag(
    bag: &Path,
    namespace: &str,
    source: Option<&str>,
    from_stamp: Option<f64>,
) -> Result<()> {
    let r = duet::ros::bag::evaluate_bag(
        bag,
        namespace,
        source,
        from_stamp,
        &Humanoid::default_description(),
    )?;
    println!("| character | frames | success | MPJPE mm | node's MPJPE mm | worst frame mm | falls | partner impulse N s (sum / max) | object impulse N s (sum / max) |");
    println!("|---|---|---|---|---|---|---|---|---|");
    for c in &r.characters {
        println!(
            "| {} | {} | {} | {:.1} | {:.1} | {:.1} | {} | {:.2} / {:.2} | {:.2} / {:.2} |",
            c.name,
            c.frames,
            if c.success { "yes" } else { "no" },
            c.mpjpe_mm,
            c.status_mpjpe_mm,
            c.worst_frame_mm,
            c.falls,
            c.partner_impulse_ns,
            c.partner_impulse_max_ns,
            c.object_impulse_ns,
            c.object_impulse_max_ns
        );
    }
    println!(
        "| both | {} | {:.0}% | {:.1} | | | {} | | |",
        r.frames,
        100.0 * r.success,
        r.mpjpe_mm,
        r.characters.iter().map(|c| c.falls).sum::<usize>()
    );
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
