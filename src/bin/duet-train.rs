//! duet-train: offline work (bench, export, and later import, train, eval, render).

use anyhow::Result;
use clap::{Parser, Subcommand};

#[derive(Parser)]
#[command(name = "duet-train", version, about = "duet offline tools: import, train, eval, render, bench")]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// PPO update throughput of a network on this machine (one JSON line; docs/learning.md).
    BenchUpdate(duet::ppo::bench::BenchArgs),
}

fn main() -> Result<()> {
    let cli = Cli::parse();
    match cli.command {
        Command::BenchUpdate(args) => {
            let r = duet::ppo::bench_update(&args)?;
            println!("{}", serde_json::to_string(&r)?);
        }
    }
    Ok(())
}
