//! duet-node: the ROS 2 node that simulates both characters tracking a reference (docs/design.md section 8).
//! With nothing publishing `/duet/reference` it tracks the embedded demo, so running it alone shows it
//! working. See docs/node.md.

use std::io::IsTerminal;
use std::path::PathBuf;
use std::sync::atomic::AtomicBool;
use std::sync::Arc;

use anyhow::{Context, Result};
use clap::Parser;
use duet::ros::node::{domain_id_from_env, localhost_only_from_env};
use duet::ros::{NodeParams, RunOptions};
use duet::sim::SimConfig;

/// mimalloc: page faults were ~18% of candle's CPU training time; it gained 15-25% (docs/learning.md).
/// Chosen by each binary, not the library, so that duet-fuzz can count allocations with its own.
#[cfg(feature = "mimalloc")]
#[global_allocator]
static GLOBAL: mimalloc::MiMalloc = mimalloc::MiMalloc;

#[derive(Parser)]
#[command(
    name = "duet-node",
    version,
    about = "ROS 2 node: two simulated humanoids tracking a reference"
)]
struct Cli {
    /// ROS 2 parameter file (`duet_node: ros__parameters: ...`).
    #[arg(long, default_value = "params/duet_node.yaml")]
    params_file: PathBuf,
    /// Write the node's own topics to this MCAP file (overrides the `record` parameter; empty: no override).
    #[arg(long)]
    record: Option<String>,
    /// Override the `realtime_factor` parameter (1 = wall clock, 0 = as fast as possible).
    #[arg(long)]
    realtime_factor: Option<f64>,
    /// Namespace of the node and its topics.
    #[arg(long, default_value = "/duet")]
    namespace: String,
    /// Simulation settings (rapier); default: the built-in measured choice.
    #[arg(long)]
    sim_config: Option<PathBuf>,
    /// URDF file to publish on /duet/robot_description (default: the built-in humanoid's, duet::export).
    #[arg(long)]
    urdf: Option<PathBuf>,
    /// Stop after this many simulated seconds and print the run's figures as JSON.
    #[arg(long)]
    duration: Option<f64>,
    /// Print a status line once a second even when stdout is not a terminal.
    #[arg(long)]
    status: bool,
    /// Run the node on SCHED_FIFO at this priority (1..=99; needs root or CAP_SYS_NICE); the control loop
    /// drops to normal scheduling while realtime_factor is 0.
    #[arg(long, value_parser = clap::value_parser!(i32).range(1..=99))]
    rt_priority: Option<i32>,
}

fn main() -> Result<()> {
    // The policy runs on two rows per step: let candle do it on the control thread. Handing a batch of 2
    // to a thread pool costs wake-ups, which are slow on idle VMs (docs/node.md) and only add latency.
    if std::env::var_os("RAYON_NUM_THREADS").is_none() {
        std::env::set_var("RAYON_NUM_THREADS", "1");
    }
    env_logger::Builder::from_env(
        env_logger::Env::default().default_filter_or("info,rustdds=error,ros2_client=error"),
    )
    .init();
    let cli = Cli::parse();
    // A file named on the command line must exist (from_file names it); the default one is looked up
    // from the working directory, and when it is not there the node says which settings it runs with.
    let mut params = if cli.params_file.exists()
        || cli.params_file != PathBuf::from("params/duet_node.yaml")
    {
        NodeParams::from_file(&cli.params_file)?
    } else {
        let cwd = std::env::current_dir()
            .map(|d| d.display().to_string())
            .unwrap_or_else(|_| "?".into());
        log::warn!(
            "{} not found in the working directory {cwd}: running with the built-in defaults (no policy: PD targets at the \
             reference pose; the embedded hand-shake demo); run from the repository root or pass --params-file",
            cli.params_file.display()
        );
        NodeParams::default()
    };
    // An empty --record / --urdf counts as not given (the launch file always passes both).
    if let Some(r) = cli.record.filter(|r| !r.is_empty()) {
        params.record = r;
    }
    if let Some(f) = cli.realtime_factor {
        params.realtime_factor = f;
    }
    params
        .validate()
        .map_err(|(field, msg)| anyhow::anyhow!("command line: {field}: {msg}"))?;
    let sim = match &cli.sim_config {
        Some(p) => SimConfig::from_file(p)?,
        None => SimConfig::default(),
    };
    let robot_description = match cli.urdf.as_ref().filter(|p| !p.as_os_str().is_empty()) {
        Some(p) => {
            Some(std::fs::read_to_string(p).with_context(|| format!("reading {}", p.display()))?)
        }
        None => Some(duet::export::urdf::urdf(
            &duet::humanoid::Humanoid::default_description(),
        )),
    };
    let opts = RunOptions {
        params,
        namespace: cli.namespace,
        domain_id: domain_id_from_env()?,
        localhost_only: localhost_only_from_env(),
        duration_s: cli.duration,
        robot_description,
        status_line: cli.status || std::io::stdout().is_terminal(),
        rt_priority: cli.rt_priority,
        sim,
    };
    let stop = Arc::new(AtomicBool::new(false));
    let summary = duet::ros::run(opts, stop)?;
    println!("{}", serde_json::to_string(&summary)?);
    Ok(())
}
