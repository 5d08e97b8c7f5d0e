//! duet-train: offline work (bench, export; import, train, eval and render as they land).

use std::path::PathBuf;

use anyhow::{Context, Result};
use clap::{Args, Parser, Subcommand, ValueEnum};
use duet::humanoid::Humanoid;
use duet::sim::SimConfig;

mod motion_cli;

#[derive(Parser)]
#[command(name = "duet-train", version, about = "duet offline tools: import, train, eval, render, bench")]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Benchmarks; each prints a table and, as its last line, one JSON object.
    Bench {
        #[command(subcommand)]
        which: BenchCommand,
    },
    /// Write the humanoid as MJCF (MuJoCo) or URDF (RViz).
    Export(ExportArgs),
    /// Import mocap (BVH, DeepMimic, AMASS/InterHuman .npz) as a clip; two inputs make a pair (a, b).
    Import(motion_cli::ImportArgs),
    /// Print a clip's frames, fps, duration, root heights, foot penetration, retargeting error (last line: JSON).
    Inspect(motion_cli::InspectArgs),
    /// Motion data set: `data rebuild` rebuilds data/ from ../shared/data.
    Data(motion_cli::DataArgs),
}

#[derive(Subcommand)]
enum BenchCommand {
    /// Rapier world vs MuJoCo on the exported MJCF: speed, PD tracking, joint gaps, swing and fall.
    Physics(PhysicsArgs),
    /// PPO update throughput of a network on this machine (one JSON line; docs/learning.md).
    Update(duet::ppo::bench::BenchArgs),
    /// Control steps/s of one two-character world: physics alone, and the full task on 1 and 2 threads.
    Env(EnvArgs),
}

#[derive(Args)]
struct EnvArgs {
    #[command(flatten)]
    model: ModelArgs,
    /// Data-set manifest; the bench tracks its first clip (physics alone) and samples all (task).
    #[arg(long, default_value = "data/manifest.yaml")]
    data: PathBuf,
    /// Worlds stepped together.
    #[arg(long, default_value_t = 16)]
    worlds: usize,
    /// Control steps per world per configuration.
    #[arg(long, default_value_t = 150)]
    steps: usize,
}

/// The body and simulation settings every command shares.
#[derive(Args)]
struct ModelArgs {
    /// Humanoid description (default: the shipped params/humanoid.yaml).
    #[arg(long)]
    humanoid: Option<PathBuf>,
    /// Simulation settings (default: the measured defaults, as in params/sim.yaml).
    #[arg(long)]
    sim: Option<PathBuf>,
}

impl ModelArgs {
    fn load(&self) -> Result<(Humanoid, SimConfig)> {
        let h = match &self.humanoid {
            Some(p) => Humanoid::from_file(p)?,
            None => Humanoid::default_description(),
        };
        let cfg = match &self.sim {
            Some(p) => SimConfig::from_file(p)?,
            None => SimConfig::default(),
        };
        Ok((h, cfg))
    }
}

#[derive(Args)]
struct PhysicsArgs {
    #[command(flatten)]
    model: ModelArgs,
    /// Timing repetitions per engine (median used).
    #[arg(long, default_value_t = 3)]
    repeat: usize,
    /// Seconds of the stand and push scenes, and 1 s holds of the pinned scene.
    #[arg(long, default_value_t = 10.0)]
    seconds: f64,
    /// MuJoCo timestep, s (1/240: the cheapest rate at which MuJoCo is stable on this body).
    #[arg(long, default_value_t = 1.0 / 240.0)]
    mujoco_timestep: f64,
    /// MuJoCo hinge armature, kg m^2.
    #[arg(long, default_value_t = 0.02)]
    mujoco_armature: f64,
    /// Where the models, plans and trajectories go.
    #[arg(long)]
    work_dir: Option<PathBuf>,
}

#[derive(Clone, Copy, ValueEnum)]
enum ExportFormat {
    Mjcf,
    Urdf,
}

#[derive(Args)]
struct ExportArgs {
    #[command(flatten)]
    model: ModelArgs,
    #[arg(value_enum)]
    format: ExportFormat,
    /// MJCF only: both characters `a` and `b`, facing each other 1 m apart.
    #[arg(long)]
    pair: bool,
    #[arg(long)]
    out: PathBuf,
}

fn main() -> Result<()> {
    let cli = Cli::parse();
    match cli.command {
        Command::Bench { which: BenchCommand::Physics(args) } => {
            let (h, cfg) = args.model.load()?;
            let mut bench = duet::bench::physics::PhysicsBench { repeat: args.repeat, seconds: args.seconds, mujoco_timestep: args.mujoco_timestep, mujoco_armature: args.mujoco_armature, ..Default::default() };
            if let Some(dir) = args.work_dir {
                bench.work_dir = dir;
            }
            let summary = duet::bench::physics::run(&h, &cfg, &bench)?;
            println!("{summary}");
        }
        Command::Bench { which: BenchCommand::Env(args) } => {
            let (h, cfg) = args.model.load()?;
            let lib = duet::motion::library::MotionLibrary::from_manifest(&args.data, &h, None)?;
            let bench = duet::bench::env::EnvBench { worlds: args.worlds, steps: args.steps };
            let summary = duet::bench::env::run(std::sync::Arc::new(lib), &h, &cfg, &bench)?;
            println!("{summary}");
        }
        Command::Bench { which: BenchCommand::Update(args) } => {
            let r = duet::ppo::bench_update(&args)?;
            println!("{}", serde_json::to_string(&r)?);
        }
        Command::Export(args) => {
            let (h, cfg) = args.model.load()?;
            let text = match args.format {
                ExportFormat::Urdf => duet::export::urdf::urdf(&h),
                ExportFormat::Mjcf => {
                    let opts = duet::export::mjcf::MjcfOptions { friction: cfg.friction, gravity: cfg.gravity, ..Default::default() };
                    if args.pair {
                        let z = h.rest_positions()[0].z;
                        let rot = |yaw: f64| nalgebra::UnitQuaternion::from_axis_angle(&nalgebra::Vector3::z_axis(), yaw);
                        let roots = [(nalgebra::Vector3::new(-0.5, 0.0, z), rot(0.0)), (nalgebra::Vector3::new(0.5, 0.0, z), rot(std::f64::consts::PI))];
                        duet::export::mjcf::pair(&h, &opts, roots, false)
                    } else {
                        duet::export::mjcf::single(&h, &opts)
                    }
                }
            };
            std::fs::write(&args.out, text).with_context(|| format!("writing {}", args.out.display()))?;
            eprintln!("wrote {}", args.out.display());
        }
        Command::Import(args) => motion_cli::import(args)?,
        Command::Inspect(args) => motion_cli::inspect(args)?,
        Command::Data(args) => motion_cli::data(args)?,
    }
    Ok(())
}
