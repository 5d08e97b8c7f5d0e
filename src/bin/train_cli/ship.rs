//! `duet-train ship RUN NAME --command "..."`: a trained run as `policies/NAME` (`duet::experiment::ship`).

use std::path::PathBuf;

use anyhow::Result;
use clap::Args;
use duet::experiment::ship::{ship as run_ship, ShipRequest};

use super::split_names;

#[derive(Args)]
pub struct ShipArgs {
    /// The training run directory (its policy/, metrics.csv and curves.png).
    pub run: PathBuf,
    /// The shipped policy's name: it goes to INTO/NAME.
    pub name: String,
    /// The command that trained the run, quoted in eval.md.
    #[arg(long)]
    pub command: String,
    /// Also evaluate on this split (e.g. test) ...
    #[arg(long)]
    pub test_split: Option<String>,
    /// ... restricted to these clips (comma-separated).
    #[arg(long, requires = "test_split")]
    pub test_clips: Option<String>,
    #[arg(long, default_value = "policies")]
    pub into: PathBuf,
}

pub fn ship(args: ShipArgs) -> Result<()> {
    let req = ShipRequest {
        run: args.run,
        name: args.name,
        command: args.command,
        test_split: args.test_split,
        test_clips: split_names(&args.test_clips),
        into: args.into,
    };
    println!("{}", run_ship(&req)?);
    Ok(())
}
