//! A policy directory evaluated on a data set (`duet-train eval`, `compare`, `ship`): the clean or
//! perturbed evaluation of `task::eval` on the clips its run.yaml records, or others, with the JSON
//! summary `eval` prints last.

use std::path::{Path, PathBuf};

use candle_core::Device;

use crate::humanoid::Humanoid;
use crate::motion::dataset::Split;
use crate::motion::library::MotionLibrary;
use crate::policy::Policy;
use crate::sim::SimConfig;
use crate::task::{eval, perturb, ObsLayout, TaskConfig};
use crate::train_config::RunRecord;
use crate::{Error, Result};

/// `train | test | all` as the manifest's split filter (`all`: none).
pub fn parse_split(s: &str) -> Result<Option<Split>> {
    match s {
        "train" => Ok(Some(Split::Train)),
        "test" => Ok(Some(Split::Test)),
        "all" => Ok(None),
        other => Err(Error::usage(
            "--split",
            format!("expected train | test | all, got `{other}`"),
        )),
    }
}

/// The clips of `split`, or, when clips are named, those clips wherever they sit in the manifest (a
/// study's own held-out clips need not be the manifest's test split).
pub fn load_library(
    manifest: &Path,
    h: &Humanoid,
    split: &str,
    clips: Option<&[String]>,
) -> Result<MotionLibrary> {
    let split_filter = parse_split(split)?;
    let mut lib = MotionLibrary::from_manifest(
        manifest,
        h,
        if clips.is_some() { None } else { split_filter },
    )?;
    if let Some(names) = clips {
        if let Some(n) = names
            .iter()
            .find(|n| !lib.clips.iter().any(|c| &c.name == *n))
        {
            return Err(Error::motion(
                manifest.display().to_string(),
                format!("no clip `{n}`"),
            ));
        }
        lib.clips.retain(|c| names.contains(&c.name));
    }
    if lib.clips.is_empty() {
        return Err(Error::motion(
            manifest.display().to_string(),
            format!("split {split} has no clips"),
        ));
    }
    Ok(lib)
}

/// One evaluation of a policy directory.
#[derive(Clone, Debug)]
pub struct EvalRequest {
    pub policy: PathBuf,
    /// Data-set manifest (default: the one the policy was trained on).
    pub data: Option<PathBuf>,
    /// train | test | all (default: the policy's training split).
    pub split: Option<String>,
    /// Only these clips (default: the policy's training clips when evaluating its own manifest and split).
    pub clips: Option<Vec<String>>,
    /// Also write the error of every frame (clip,frame,time_s,error_mm) to this CSV file.
    pub frames: Option<PathBuf>,
    /// Gaussian observation noise of this scale (0: clean, whatever the policy was trained with).
    pub obs_noise: f64,
    /// Objects of these masses (kg) thrown at the characters, one per `throw_interval_s` on average.
    pub throw_masses: Vec<f64>,
    pub throw_interval_s: f64,
    /// Act with the first K experts (columns) of a progressive or PNN policy only.
    pub experts: Option<usize>,
}

impl EvalRequest {
    /// Clean evaluation of `policy` on its own data set and split.
    pub fn of(policy: &Path) -> EvalRequest {
        EvalRequest {
            policy: policy.to_path_buf(),
            data: None,
            split: None,
            clips: None,
            frames: None,
            obs_noise: 0.0,
            throw_masses: Vec::new(),
            throw_interval_s: 1.0,
            experts: None,
        }
    }
}

/// Evaluates as `req` says: the report and its JSON summary (the line `eval` prints last).
pub fn evaluate_policy(req: &EvalRequest) -> Result<(eval::EvalReport, serde_json::Value)> {
    let h = Humanoid::default_description();
    let policy_dir = req.policy.as_path();
    let record = RunRecord::load(policy_dir)?;
    let mut policy = Policy::load_dir(policy_dir, &h.hash(), &ObsLayout::hash(), &Device::Cpu)?;
    if let Some(k) = req.experts {
        policy.limit_experts(k)?;
    }
    let (mut task, sim) = match &record {
        Some(r) => (r.train.task.clone(), r.sim.clone()),
        None => (TaskConfig::default(), SimConfig::default()),
    };
    task.obs_noise = req.obs_noise;
    task.throw_masses = req.throw_masses.clone();
    task.throw_interval_s = req.throw_interval_s;
    task.validate("eval flags")?;
    let manifest = match (&req.data, &record) {
        (Some(d), _) => d.clone(),
        (None, Some(r)) => PathBuf::from(&r.manifest),
        (None, None) => {
            return Err(Error::usage(
                "--data",
                format!("{}: no run.yaml records the data set", policy_dir.display()),
            ))
        }
    };
    let split = req
        .split
        .clone()
        .or_else(|| record.as_ref().map(|r| r.split.clone()))
        .unwrap_or_else(|| "train".into());
    // The policy's own clip list applies when evaluating the data it was trained on.
    let same_data = record.as_ref().is_some_and(|r| {
        Path::new(&r.manifest) == manifest && (r.split == split || split == "train")
    });
    let clips = req.clips.clone().or_else(|| {
        if same_data {
            record.as_ref().and_then(|r| r.clips.clone())
        } else {
            None
        }
    });
    let lib = load_library(&manifest, &h, &split, clips.as_deref())?;
    let mut act = |obs: &[f32]| policy.act(obs);
    let report = eval::evaluate(&lib, &h, &sim, &task, &mut act)?;
    if let Some(path) = &req.frames {
        let mut csv = String::from("clip,frame,time_s,error_mm\n");
        for c in &report.clips {
            for (k, e) in c.frame_error_mm.iter().enumerate() {
                csv += &format!(
                    "{},{k},{:.4},{e:.2}\n",
                    c.name,
                    (k + 1) as f64 / sim.control_hz
                );
            }
        }
        std::fs::write(path, csv).map_err(|e| Error::io(path, e))?;
    }
    // Summaries of a group of clips: real and composed apart, interactions and single clips apart.
    let part = |keep: &dyn Fn(&eval::ClipResult) -> bool| {
        let cs: Vec<&eval::ClipResult> = report.clips.iter().filter(|c| keep(c)).collect();
        let frames: usize = cs.iter().map(|c| c.frames).sum();
        if cs.is_empty() {
            return serde_json::Value::Null;
        }
        serde_json::json!({
            "clips": cs.len(),
            "frames": frames,
            "success": cs.iter().filter(|c| c.success).count() as f64 / cs.len() as f64,
            "mpjpe_mm": cs.iter().map(|c| c.mpjpe_mm * c.frames as f64).sum::<f64>() / frames.max(1) as f64,
        })
    };
    let mut summary = serde_json::json!({
        "success": report.success,
        "mpjpe_mm": report.mpjpe_mm,
        "clips": report.clips.len(),
        "frames": report.frames,
        "split": split,
        "real": part(&|c| !c.synthetic),
        "synthetic": part(&|c| c.synthetic),
        "pairs": part(&|c| c.pair),
        "singles": part(&|c| !c.pair),
        "per_clip": report.clips.iter().map(|c| {
            let mut j = serde_json::json!({"name": c.name, "frames": c.frames, "success": c.success, "mpjpe_mm": c.mpjpe_mm});
            if let Some(s) = c.sway_ns {
                j["sway_ns"] = serde_json::json!(s);
            }
            j
        }).collect::<Vec<_>>(),
        "still": still_summary(&report),
    });
    if perturb::perturbed(&task) {
        summary["obs_noise"] = serde_json::json!(task.obs_noise);
        summary["throw_masses"] = serde_json::json!(task.throw_masses);
    }
    if let Some(k) = req.experts {
        summary["experts"] = serde_json::json!(k);
    }
    Ok((report, summary))
}

/// The still clips' sway (`eval::ClipResult::sway_ns`): how many, the largest and the mean of their
/// figures; null when the data has no still clip.
fn still_summary(report: &eval::EvalReport) -> serde_json::Value {
    let sways: Vec<f64> = report.clips.iter().filter_map(|c| c.sway_ns).collect();
    if sways.is_empty() {
        return serde_json::Value::Null;
    }
    serde_json::json!({
        "clips": sways.len(),
        "sway_ns_max": sways.iter().cloned().fold(f64::NEG_INFINITY, f64::max),
        "sway_ns_mean": sways.iter().sum::<f64>() / sways.len() as f64,
    })
}

/// The per-clip table `eval` prints (markdown), ending with the line over all clips. The sway column
/// (N s, still clips only) appears when the data has a still clip.
pub fn table(report: &eval::EvalReport, summary: &serde_json::Value) -> String {
    let sway = report.clips.iter().any(|c| c.sway_ns.is_some());
    let mut t = String::from("| clip | kind | frames | success | MPJPE mm |");
    t += if sway {
        " sway N s |\n|---|---|---|---|---|---|\n"
    } else {
        "\n|---|---|---|---|---|\n"
    };
    for c in &report.clips {
        t += &format!(
            "| {} | {} | {} | {} | {:.1} |",
            c.name,
            if c.synthetic { "composed" } else { "real" },
            c.frames,
            if c.success { "yes" } else { "no" },
            c.mpjpe_mm
        );
        if sway {
            t += &c.sway_ns.map_or(" |".into(), |s| format!(" {s:.2} |"));
        }
        t += "\n";
    }
    t += &format!(
        "| all ({}) | | {} | {:.0}% | {:.1} |",
        summary["split"].as_str().unwrap_or(""),
        report.frames,
        100.0 * report.success,
        report.mpjpe_mm
    );
    if sway {
        t += &format!(
            " max {:.2} |",
            summary["still"]["sway_ns_max"].as_f64().unwrap_or(f64::NAN)
        );
    }
    t += "\n";
    t
}
