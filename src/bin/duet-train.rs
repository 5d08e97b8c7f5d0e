//! duet-train: offline work (bench, export; import, train, eval and render as they land).

use std::path::PathBuf;

use anyhow::{Context, Result};
use clap::{Args, Parser, Subcommand, ValueEnum};
use duet::humanoid::Humanoid;
use duet::sim::SimConfig;

mod motion_cli;
mod train_cli;

/// mimalloc: page faults were ~18% of candle's CPU training time; it gained 15-25% (docs/learning.md).
/// Chosen by each binary, not the library, so that duet-fuzz can count allocations with its own.
#[cfg(feature = "mimalloc")]
#[global_allocator]
static GLOBAL: mimalloc::MiMalloc = mimalloc::MiMalloc;

#[derive(Parser)]
#[command(
    name = "duet-train",
    version,
    about = "duet offline tools: import, train, eval, render, bench"
)]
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
    /// Train a policy with PPO on the tracking task (progress bar, metrics.csv, curves.png, checkpoints).
    Train(train_cli::TrainArgs),
    /// One independent training run per clip of --clips into OUT/<clip>, spread over the ranks of
    /// `mpirun -n K` (the `mpi` feature; else all in turn): a data set's teachers in parallel.
    TrainEach(train_cli::TrainArgs),
    /// Success rate and MPJPE of a policy on a data set (table; last line: JSON).
    Eval(train_cli::EvalArgs),
    /// The paper's experiments at one equal budget from a plan (params/compare.yaml): runs, evaluations,
    /// results.md with the paper's numbers beside ours. Resumable; see docs/compare.md.
    Compare(train_cli::compare::CompareArgs),
    /// One student from per-clip teachers by online distillation (DAgger); see docs/learning.md.
    Distill(train_cli::distill::DistillArgs),
    /// The newest checkpoint of a training run (running or stopped) as a policy directory, the run untouched.
    ExportPolicy(train_cli::ExportPolicyArgs),
    /// Ship a trained run as policies/NAME: the policy, its curves and metrics, its evaluations and eval.md.
    Ship(train_cli::ship::ShipArgs),
    /// Learning curves of several runs side by side from their eval_curve.csv (two PNGs and a table).
    Curves(train_cli::learning_curves::CurvesArgs),
    /// Render a clip or scene headless: FILE.gif (animation), FILE.png (one frame, or --filmstrip N),
    /// DIR/ (one PNG per frame). See docs/render.md.
    Render(RenderArgs),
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
    Update(UpdateBenchArgs),
    /// Control steps/s of one two-character world: physics alone, and the full task on 1 and 2 threads.
    Env(EnvArgs),
    /// Rendering time of a 300-frame two-character clip against its 10 s duration (docs/render.md).
    Render(RenderBenchArgs),
    /// End-to-end training throughput of a config (rollouts and PPO updates, all cores).
    Train(TrainBenchArgs),
}

/// `bench update`'s options (the library's `bench::update::BenchArgs`).
#[derive(Args)]
struct UpdateBenchArgs {
    /// Hidden widths of actor and critic, e.g. 256,256.
    #[arg(long, value_delimiter = ',', default_values_t = [256usize, 256])]
    hidden: Vec<usize>,
    #[arg(long, default_value_t = 4096)]
    minibatch: usize,
    #[arg(long, default_value_t = 5)]
    epochs: usize,
    /// Environment rows per rollout step (samples per update = rows x horizon 32).
    #[arg(long, default_value_t = 512)]
    rows: usize,
    /// Observation width; default: the tracking task's (`task::OBS_DIM`).
    #[arg(long, default_value_t = duet::task::OBS_DIM)]
    obs_dim: usize,
    /// Timed updates (after one warm-up update).
    #[arg(long, default_value_t = 3)]
    updates: usize,
    #[arg(long, default_value = "mlp")]
    arch: duet::policy::config::Arch,
    /// candle_nn's LeakyReLU instead of the fused one.
    #[arg(long)]
    stock_activation: bool,
    /// Where the networks run: cpu, cuda or cuda:N (`--features cuda`; the fused LeakyReLU is CPU-only,
    /// so a GPU runs candle's).
    #[arg(long, default_value = "cpu")]
    device: String,
}

impl From<UpdateBenchArgs> for duet::bench::update::BenchArgs {
    fn from(a: UpdateBenchArgs) -> Self {
        duet::bench::update::BenchArgs {
            hidden: a.hidden,
            minibatch: a.minibatch,
            epochs: a.epochs,
            rows: a.rows,
            obs_dim: a.obs_dim,
            updates: a.updates,
            arch: a.arch,
            stock_activation: a.stock_activation,
            device: a.device,
        }
    }
}

#[derive(Args)]
struct TrainBenchArgs {
    #[command(flatten)]
    model: ModelArgs,
    /// Training configuration.
    #[arg(long, default_value = "params/train.yaml")]
    config: PathBuf,
    /// Data-set manifest; the bench trains on its train split.
    #[arg(long, default_value = "data/manifest.yaml")]
    data: PathBuf,
    /// Timed updates (after one warm-up update).
    #[arg(long, default_value_t = 20)]
    updates: usize,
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
    /// Interleaved rounds of the three configurations; medians are reported.
    #[arg(long, default_value_t = 5)]
    repeat: usize,
}

#[derive(Args)]
struct RenderBenchArgs {
    #[command(flatten)]
    model: ModelArgs,
    /// Clip length, s (at the 30 Hz control rate).
    #[arg(long, default_value_t = 10.0)]
    seconds: f64,
    /// side, front or follow.
    #[arg(long, default_value = "side")]
    camera: String,
    /// Where the GIFs go.
    #[arg(long, default_value = "target/bench-render")]
    work_dir: PathBuf,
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

#[derive(Args)]
#[command(group(clap::ArgGroup::new("source").required(true).args(["motion", "scene"])))]
struct RenderArgs {
    #[command(flatten)]
    model: ModelArgs,
    /// Motion clip (safetensors) to show.
    #[arg(long)]
    motion: Option<PathBuf>,
    /// A built-in scene instead of a clip: stand, push, fall, swing (physics only) or reaching (a
    /// synthetic reference; add --pd to track it in the simulation).
    #[arg(long)]
    scene: Option<String>,
    /// Length of the stand, push and reaching scenes, s.
    #[arg(long, default_value_t = 10.0)]
    seconds: f64,
    /// Trained policy directory: the simulation tracks the clip, the clip is the ghost.
    #[arg(long)]
    policy: Option<PathBuf>,
    /// No policy, but simulate: PD servos on the clip's angles track it, the clip is the ghost.
    #[arg(long)]
    pd: bool,
    /// FILE.gif, FILE.png or DIR/.
    #[arg(long)]
    out: PathBuf,
    /// side, front or follow.
    #[arg(long, default_value = "side")]
    camera: String,
    /// A PNG of N frames side by side, spread over the clip.
    #[arg(long)]
    filmstrip: Option<usize>,
    /// Time of the frame a single PNG shows, s.
    #[arg(long, default_value_t = 0.0)]
    at: f64,
    /// Throw a ball: TIME,MASS,SPEED,CHARACTER,BODY (s, kg, m/s, a|b, body name), e.g. 1.5,3,6,a,Chest.
    /// Repeatable; needs the simulation (a physics scene, --pd or --policy).
    #[arg(long = "throw")]
    throws: Vec<String>,
    /// Image size per frame, pixels.
    #[arg(long, default_value_t = duet::render::RenderOptions::default().width)]
    width: usize,
    #[arg(long, default_value_t = duet::render::RenderOptions::default().height)]
    height: usize,
    /// Anti-aliasing: samples per pixel along each axis (1..=4).
    #[arg(long, default_value_t = duet::render::RenderOptions::default().supersample)]
    supersample: usize,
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
        Command::Bench {
            which: BenchCommand::Physics(args),
        } => {
            let (h, cfg) = args.model.load()?;
            let mut bench = duet::bench::physics::PhysicsBench {
                repeat: args.repeat,
                seconds: args.seconds,
                mujoco_timestep: args.mujoco_timestep,
                mujoco_armature: args.mujoco_armature,
                ..Default::default()
            };
            if let Some(dir) = args.work_dir {
                bench.work_dir = dir;
            }
            let summary = duet::bench::physics::run(&h, &cfg, &bench)?;
            println!("{summary}");
        }
        Command::Bench {
            which: BenchCommand::Env(args),
        } => {
            let (h, cfg) = args.model.load()?;
            let lib = duet::motion::library::MotionLibrary::from_manifest(&args.data, &h, None)?;
            let bench = duet::bench::env::EnvBench {
                worlds: args.worlds,
                steps: args.steps,
                repeat: args.repeat,
            };
            let summary = duet::bench::env::run(std::sync::Arc::new(lib), &h, &cfg, &bench)?;
            println!("{summary}");
        }
        Command::Bench {
            which: BenchCommand::Train(args),
        } => {
            let (h, sim) = args.model.load()?;
            let cfg = duet::train_config::TrainConfig::from_file(&args.config)?;
            let lib = duet::motion::library::MotionLibrary::from_manifest(
                &args.data,
                &h,
                Some(duet::motion::dataset::Split::Train),
            )?;
            let summary =
                duet::bench::train::run(std::sync::Arc::new(lib), &h, &sim, &cfg, args.updates)?;
            println!("{summary}");
        }
        Command::Bench {
            which: BenchCommand::Update(args),
        } => {
            let r = duet::bench::update::bench_update(&args.into())?;
            println!("{}", serde_json::to_string(&r)?);
        }
        Command::Bench {
            which: BenchCommand::Render(args),
        } => {
            let (h, cfg) = args.model.load()?;
            let camera: duet::render::CameraKind = args.camera.parse()?;
            let opts = duet::render::RenderOptions::default();
            let rows =
                duet::bench::render::run(&h, &cfg, args.seconds, camera, opts, &args.work_dir)?;
            println!(
                "render benchmark: {}x{} px, {}x supersampling, camera {}, GIF output",
                opts.width,
                opts.height,
                opts.supersample,
                camera.name()
            );
            println!(
                "{:<18} {:>6} {:>8} {:>8} {:>10} {:>8} {:>9} {:>10} {:>7} {:>10}",
                "workload",
                "frames",
                "figures",
                "clip s",
                "produce s",
                "draw s",
                "encode s",
                "x realtime",
                "cpu s",
                "x per cpu"
            );
            let opt = |v: Option<f64>, p: usize| v.map_or("-".to_string(), |v| format!("{v:.p$}"));
            for r in &rows {
                println!(
                    "{:<18} {:>6} {:>8} {:>8.2} {:>10.2} {:>8.2} {:>9.2} {:>10.1} {:>7} {:>10}",
                    r.workload,
                    r.frames,
                    r.figures_per_frame,
                    r.clip_s,
                    r.produce_s,
                    r.draw_s,
                    r.encode_s,
                    r.realtime_factor,
                    opt(r.cpu_s, 2),
                    opt(r.cpu_realtime_factor, 1)
                );
            }
            println!("{}", serde_json::json!({ "bench": "render", "rows": rows }));
        }
        Command::Export(args) => {
            let (h, cfg) = args.model.load()?;
            let text = match args.format {
                ExportFormat::Urdf => duet::export::urdf::urdf(&h),
                ExportFormat::Mjcf => {
                    let opts = duet::export::mjcf::MjcfOptions {
                        friction: cfg.friction,
                        gravity: cfg.gravity,
                        ..Default::default()
                    };
                    if args.pair {
                        let z = h.rest_positions()[0].z;
                        let rot = |yaw: f64| {
                            nalgebra::UnitQuaternion::from_axis_angle(
                                &nalgebra::Vector3::z_axis(),
                                yaw,
                            )
                        };
                        let roots = [
                            (nalgebra::Vector3::new(-0.5, 0.0, z), rot(0.0)),
                            (
                                nalgebra::Vector3::new(0.5, 0.0, z),
                                rot(std::f64::consts::PI),
                            ),
                        ];
                        duet::export::mjcf::pair(&h, &opts, roots, false)
                    } else {
                        duet::export::mjcf::single(&h, &opts)
                    }
                }
            };
            std::fs::write(&args.out, text)
                .with_context(|| format!("writing {}", args.out.display()))?;
            eprintln!("wrote {}", args.out.display());
        }
        Command::Train(args) => train_cli::train(args)?,
        Command::TrainEach(args) => train_cli::train_each(args)?,
        Command::Eval(args) => train_cli::eval(args)?,
        Command::Compare(args) => train_cli::compare::compare(args)?,
        Command::Distill(args) => train_cli::distill::run(args)?,
        Command::ExportPolicy(args) => train_cli::export_policy(args)?,
        Command::Ship(args) => train_cli::ship::ship(args)?,
        Command::Curves(args) => train_cli::learning_curves::curves(args)?,
        Command::Render(args) => {
            let (h, cfg) = args.model.load()?;
            let source = match (args.motion, args.scene) {
                (Some(clip), _) => duet::render::command::Source::Motion(clip),
                (None, Some(name)) => duet::render::command::Source::Scene {
                    name,
                    seconds: args.seconds,
                },
                (None, None) => unreachable!("clap requires --motion or --scene"),
            };
            let throws = args
                .throws
                .iter()
                .map(|t| t.parse())
                .collect::<duet::Result<Vec<duet::render::rollout::Throw>>>()?;
            let cmd = duet::render::command::RenderCommand {
                throws,
                source,
                policy: args.policy,
                pd: args.pd,
                out: args.out,
                camera: args.camera,
                filmstrip: args.filmstrip,
                at: args.at,
                options: duet::render::RenderOptions {
                    width: args.width,
                    height: args.height,
                    supersample: args.supersample,
                },
            };
            let report = cmd.run(&h, &cfg).context("render")?;
            let r = &report.render;
            let total = r.render_s + r.encode_s;
            print!(
                "rendered {} of {} frames in {:.2} s (draw {:.2} s + encode {:.2} s; {:.1} ms/frame); frames produced in {:.2} s",
                r.frames_rendered,
                r.frames_in_clip,
                total,
                r.render_s,
                r.encode_s,
                1000.0 * total / r.frames_rendered.max(1) as f64,
                report.produce_s
            );
            if r.frames_rendered == r.frames_in_clip {
                print!(
                    "; the clip lasts {:.2} s: {:.1}x real time",
                    r.clip_s,
                    r.clip_s / total.max(1e-9)
                );
            }
            println!();
            match r.files.as_slice() {
                [one] => println!("wrote {}", one.display()),
                files => println!(
                    "wrote {} files under {}",
                    files.len(),
                    files
                        .first()
                        .and_then(|f| f.parent())
                        .map_or(String::new(), |p| p.display().to_string())
                ),
            }
        }
        Command::Import(args) => motion_cli::import(args)?,
        Command::Inspect(args) => motion_cli::inspect(args)?,
        Command::Data(args) => motion_cli::data(args)?,
    }
    Ok(())
}
