//! A trained run shipped as `policies/NAME` (docs/design.md, Files): the policy directory, its curves and
//! metrics, `eval` on the data its run.yaml records (`eval.txt`, `eval.json` = the JSON line,
//! `eval_frames.csv`), optionally a held-out evaluation, and `eval.md` with the tables, the budget and
//! the command that trained it.

use std::path::{Path, PathBuf};

use super::evaluate::{evaluate_policy, table, EvalRequest};
use super::run_csv::RunCsv;
use crate::{Error, Result};

/// What to ship and where.
#[derive(Clone, Debug)]
pub struct ShipRequest {
    /// The training run directory (its policy/, metrics.csv and curves.png).
    pub run: PathBuf,
    /// The shipped policy's name: it goes to `into/name`.
    pub name: String,
    /// The command that trained the run, quoted in eval.md.
    pub command: String,
    /// Also evaluate on this split (e.g. test), restricted to these clips.
    pub test_split: Option<String>,
    pub test_clips: Option<Vec<String>>,
    pub into: PathBuf,
}

/// Samples, updates and timing of a run's metrics.csv.
struct Budget {
    samples: u64,
    updates: u64,
    /// Rollout + update seconds of every update, sorted.
    per_update_s: Vec<f64>,
}

fn budget(metrics: &Path) -> Result<Budget> {
    let table = RunCsv::read(metrics)?;
    let (u, s, r, p) = (
        table.column("update")?,
        table.column("samples")?,
        table.column("rollout_s")?,
        table.column("update_s")?,
    );
    let last = table.rows().last().ok_or_else(|| Error::Parse {
        file: metrics.display().to_string(),
        msg: "no update".into(),
    })?;
    let mut per_update_s: Vec<f64> = table.rows().iter().map(|row| row[r] + row[p]).collect();
    per_update_s.sort_by(f64::total_cmp);
    Ok(Budget {
        samples: last[s] as u64,
        updates: last[u] as u64,
        per_update_s,
    })
}

fn write(path: &Path, text: String) -> Result<()> {
    std::fs::write(path, text).map_err(|e| Error::io(path, e))
}

/// Ships `req.run` as `req.into/req.name`; returns the JSON written to eval.json (the evaluation's
/// summary, or `{train, test}` with a held-out split).
pub fn ship(req: &ShipRequest) -> Result<serde_json::Value> {
    let dest = req.into.join(&req.name);
    std::fs::create_dir_all(&dest).map_err(|e| Error::io(&dest, e))?;
    for (from, file) in [
        ("policy", "policy.safetensors"),
        ("policy", "policy.yaml"),
        ("policy", "run.yaml"),
        ("", "curves.png"),
        ("", "metrics.csv"),
    ] {
        let src = req.run.join(from).join(file);
        std::fs::copy(&src, dest.join(file)).map_err(|e| Error::io(&src, e))?;
    }
    let mut own = EvalRequest::of(&dest);
    own.frames = Some(dest.join("eval_frames.csv"));
    let (report, summary) = evaluate_policy(&own)?;
    let own_table = table(&report, &summary);
    write(&dest.join("eval.txt"), format!("{own_table}{summary}\n"))?;
    let mut test_section = String::new();
    let json = match &req.test_split {
        Some(split) => {
            let mut held = EvalRequest::of(&dest);
            held.split = Some(split.clone());
            held.clips = req.test_clips.clone();
            let (test_report, test_summary) = evaluate_policy(&held)?;
            let test_table = table(&test_report, &test_summary);
            write(
                &dest.join("eval_test.txt"),
                format!("{test_table}{test_summary}\n"),
            )?;
            let clips = req
                .test_clips
                .as_ref()
                .map(|c| format!(" --clips {}", c.join(",")))
                .unwrap_or_default();
            test_section = format!(
                "\n## Held-out clips\n\n`duet-train eval --policy {} --split {split}{clips}`:\n\n{test_table}\nSuccess {:.0}%, MPJPE {:.1} mm over {} frames.\n",
                dest.display(),
                100.0 * test_report.success,
                test_report.mpjpe_mm,
                test_report.frames
            );
            serde_json::json!({"train": summary, "test": test_summary})
        }
        None => summary,
    };
    write(&dest.join("eval.json"), format!("{json}\n"))?;

    let b = budget(&dest.join("metrics.csv"))?;
    let compute_s: f64 = b.per_update_s.iter().sum();
    let median_s = b.per_update_s[b.per_update_s.len() / 2];
    let name = &req.name;
    let md = format!(
        "# {name}: evaluation\n\n`duet-train eval --policy {dest}` (data, split and clips from `run.yaml`):\n\n{own_table}\n\
         Success {success:.0}%, MPJPE {mpjpe:.1} mm over {frames} frames (docs/design.md section 5: every clip from its first frame to\n\
         its end, no resets). Per-frame errors: `eval_frames.csv`.\n{test_section}\n## Budget\n\
         {samples} samples (character-steps) in {updates} PPO updates; rollout + update time {minutes:.1} min on the machine\n\
         that trained it ({rate:.0} samples/s; from `metrics.csv`, columns rollout_s and update_s), including any time it was\n\
         shared; at the median update's pace ({median_s:.2} s per {per_update}-sample update) the same budget takes {median_min:.1} min.\n\n\
         ## How it was trained\n```\n{command}\n```\nConfiguration: `run.yaml` (the full training, task and simulation settings). Curves: `curves.png`.\n\n\
         ![training curves](curves.png)\n",
        dest = dest.display(),
        success = 100.0 * report.success,
        mpjpe = report.mpjpe_mm,
        frames = report.frames,
        samples = b.samples,
        updates = b.updates,
        minutes = compute_s / 60.0,
        rate = b.samples as f64 / compute_s,
        per_update = b.samples / b.updates.max(1),
        median_min = median_s * b.updates as f64 / 60.0,
        command = req.command,
    );
    write(&dest.join("eval.md"), md)?;
    Ok(json)
}
