//! `duet-train compare`: the paper's experiments (section 4) at one equal sample budget, from a plan file
//! (`params/compare.yaml`), into a directory holding every run, every evaluation and the results page
//! (`duet::experiment::compare`).

use std::path::PathBuf;
use std::sync::atomic::AtomicBool;
use std::sync::Arc;

use anyhow::Result;
use clap::Args;
use duet::experiment::compare::{compare as run_compare, CompareRequest, Study};

use super::{ctrl_c_flag, Bar};

#[derive(Args)]
pub struct CompareArgs {
    /// The plan: data, budget, studies.
    #[arg(long, default_value = "params/compare.yaml")]
    plan: PathBuf,
    /// Directory of the comparison (runs/, evals/, results.md, results.json, rewards.png).
    #[arg(long)]
    out: PathBuf,
    /// Only these studies (comma-separated: tracking, experts, robustness, ablation, sampling).
    #[arg(long)]
    studies: Option<String>,
    /// Rebuild the tables from the runs and evaluations already there; train and evaluate nothing.
    #[arg(long)]
    tables_only: bool,
    /// Only the runs of these of the plan's seeds (comma-separated), e.g. one process per seed.
    #[arg(long, value_delimiter = ',')]
    seeds: Option<Vec<u64>>,
}

pub fn compare(args: CompareArgs) -> Result<()> {
    let studies = match &args.studies {
        Some(list) => Some(
            list.split(',')
                .map(|s| s.trim().parse::<Study>())
                .collect::<duet::Result<Vec<_>>>()?,
        ),
        None => None,
    };
    let stop = if args.tables_only {
        Arc::new(AtomicBool::new(false))
    } else {
        ctrl_c_flag()?
    };
    let req = CompareRequest {
        plan: args.plan,
        out: args.out,
        studies,
        tables_only: args.tables_only,
        seeds: args.seeds,
    };
    let page = run_compare(&req, &stop, &mut Bar::default())?;
    println!("{}", page.display());
    Ok(())
}
