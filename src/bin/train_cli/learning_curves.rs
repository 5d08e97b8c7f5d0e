//! `duet-train curves`: learning curves of several runs side by side, from each run's `eval_curve.csv`
//! (a clean evaluation on its training clips at every checkpoint): MPJPE and success against samples as
//! two PNGs, and a Markdown table of both at chosen sample counts (docs/learning.md's lever table).

use std::path::{Path, PathBuf};

use anyhow::{Context, Result};
use clap::Args;
use duet::experiment::learning_curves::learning_curves;

use super::Bar;

#[derive(Args)]
pub struct CurvesArgs {
    /// Output prefix: PREFIX-mpjpe.png and PREFIX-success.png.
    #[arg(long)]
    out: PathBuf,
    /// Sample counts for the table, comma-separated (e.g. 1e6,2e6,5e6).
    #[arg(long, default_value = "1e6,2e6,5e6")]
    at: String,
    /// Runs: `NAME=DIR` or `DIR` (named after its folder); each DIR holds an eval_curve.csv.
    #[arg(required = true)]
    runs: Vec<String>,
}

pub fn curves(a: CurvesArgs) -> Result<()> {
    let at: Vec<f64> =
        a.at.split(',')
            .map(|x| {
                x.trim()
                    .parse::<f64>()
                    .with_context(|| format!("--at: `{x}` is not a sample count"))
            })
            .collect::<Result<_>>()?;
    let runs: Vec<(String, PathBuf)> = a
        .runs
        .iter()
        .map(|spec| match spec.split_once('=') {
            Some((n, d)) => (n.to_string(), PathBuf::from(d)),
            None => (
                Path::new(spec)
                    .file_name()
                    .map_or(spec.clone(), |f| f.to_string_lossy().to_string()),
                PathBuf::from(spec),
            ),
        })
        .collect();
    let c = learning_curves(&runs, &at, &a.out, &mut Bar::default())?;
    print!("{}", c.table);
    println!(
        "wrote {} and {}",
        c.mpjpe_png.display(),
        c.success_png.display()
    );
    Ok(())
}
