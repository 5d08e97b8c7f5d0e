//! duet-train: offline work (bench, export, and later import, train, eval, render).

use anyhow::Result;
use clap::{Parser, Subcommand};

mod motion_cli;

#[derive(Parser)]
#[command(name = "duet-train", version, about = "duet offline tools: import, train, eval, render, bench")]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Import mocap (BVH, DeepMimic, AMASS/InterHuman .npz) as a clip; two inputs make a pair (a, b).
    Import(motion_cli::ImportArgs),
    /// Print a clip's frames, fps, duration, root heights, foot penetration, retargeting error (last line: JSON).
    Inspect(motion_cli::InspectArgs),
    /// Motion data set: `data rebuild` rebuilds data/ from ../shared/data.
    Data(motion_cli::DataArgs),
}

fn main() -> Result<()> {
    let cli = Cli::parse();
    match cli.command {
        Command::Import(args) => motion_cli::import(args),
        Command::Inspect(args) => motion_cli::inspect(args),
        Command::Data(args) => motion_cli::data(args),
    }
}
