//! Learning curves of several runs side by side (`duet-train curves`), from each run's `eval_curve.csv`
//! (a clean evaluation on its training clips at every checkpoint): MPJPE and success against samples as
//! two PNGs, and a Markdown table of both at chosen sample counts (docs/learning.md's lever table).

use std::path::{Path, PathBuf};

use super::run_csv::RunCsv;
use super::Progress;
use crate::curves::{plot_runs, RunCurve};
use crate::{Error, Result};

/// One evaluation row: samples, success, MPJPE mm.
struct Row {
    samples: f64,
    success: f64,
    mpjpe_mm: f64,
}

fn read_curve(dir: &Path) -> Result<Vec<Row>> {
    let table = RunCsv::read(&dir.join("eval_curve.csv"))?;
    let (s, ok, mm) = (
        table.column("samples")?,
        table.column("success")?,
        table.column("mpjpe_mm")?,
    );
    Ok(table
        .rows()
        .iter()
        .map(|r| Row {
            samples: r[s],
            success: r[ok],
            mpjpe_mm: r[mm],
        })
        .collect())
}

fn samples_name(n: f64) -> String {
    if n >= 1e6 {
        format!("{}M", n / 1e6)
    } else {
        format!("{}k", n / 1e3)
    }
}

/// What `learning_curves` wrote, and its table.
#[derive(Clone, Debug)]
pub struct LearningCurves {
    pub table: String,
    pub mpjpe_png: PathBuf,
    pub success_png: PathBuf,
}

/// The curves of `run_dirs` (`(name, run directory)`) into `OUT-mpjpe.png` and `OUT-success.png`, with
/// the table at the sample counts `at`.
pub fn learning_curves(
    run_dirs: &[(String, PathBuf)],
    at: &[f64],
    out: &Path,
    progress: &mut dyn Progress,
) -> Result<LearningCurves> {
    let mut runs = Vec::new();
    for (name, dir) in run_dirs {
        let rows = read_curve(dir)?;
        if rows.is_empty() {
            return Err(Error::Parse {
                file: dir.join("eval_curve.csv").display().to_string(),
                msg: "no evaluation yet".into(),
            });
        }
        runs.push((name.clone(), rows));
    }
    let curve = |get: fn(&Row) -> f64| -> Vec<RunCurve> {
        runs.iter()
            .map(|(name, rows)| RunCurve {
                name: name.clone(),
                points: rows.iter().map(|r| (r.samples, get(r))).collect(),
                activations: Vec::new(),
            })
            .collect()
    };
    let stem = out.to_string_lossy().to_string();
    let mpjpe_png = PathBuf::from(format!("{stem}-mpjpe.png"));
    let success_png = PathBuf::from(format!("{stem}-success.png"));
    for (png, title, y, get) in [
        (
            &mpjpe_png,
            "MPJPE on the training clips (clean evaluation at every checkpoint)",
            "MPJPE (mm)",
            (|r: &Row| r.mpjpe_mm) as fn(&Row) -> f64,
        ),
        (
            &success_png,
            "success on the training clips (clean evaluation at every checkpoint)",
            "success",
            |r: &Row| r.success,
        ),
    ] {
        if let Some(w) = plot_runs(png, title, y, &curve(get), 1)? {
            progress.note(&w);
        }
    }
    // The table: at each sample count, the evaluation nearest to it within 5 % (evaluations fall on
    // checkpoints, e.g. 204.8k for "200k"; the nearest, so that 5.12M is update 1250's and not a
    // later one's that is also within 5 %); and the best MPJPE.
    let mut table = String::from("| run |");
    for n in at {
        table += &format!(" {} samples: success / MPJPE mm |", samples_name(*n));
    }
    table += " last evaluation | best MPJPE mm (at samples) |\n|---|";
    table += &"---|".repeat(at.len() + 2);
    table += "\n";
    for (name, rows) in &runs {
        table += &format!("| {name} |");
        for n in at {
            let nearest = rows
                .iter()
                .filter(|r| (r.samples - *n).abs() <= *n * 0.05)
                .min_by(|x, y| (x.samples - *n).abs().total_cmp(&(y.samples - *n).abs()));
            match nearest {
                Some(r) => table += &format!(" {:.0} % / {:.1} |", 100.0 * r.success, r.mpjpe_mm),
                _ => table += " not reached |",
            }
        }
        let last = rows.last().expect("non-empty");
        let best = rows
            .iter()
            .min_by(|x, y| x.mpjpe_mm.total_cmp(&y.mpjpe_mm))
            .expect("non-empty");
        table += &format!(
            " {:.0} % / {:.1} at {} | {:.1} ({}) |\n",
            100.0 * last.success,
            last.mpjpe_mm,
            samples_name(last.samples),
            best.mpjpe_mm,
            samples_name(best.samples)
        );
    }
    Ok(LearningCurves {
        table,
        mpjpe_png,
        success_png,
    })
}
