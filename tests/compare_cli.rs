//! `duet-train compare` end to end on a tiny budget: every architecture is trained and evaluated, the
//! tables hold our figures beside the paper's, a second invocation trains nothing again, an evaluation
//! whose weights are gone is refused by name, and a plan that no longer matches a finished run is too.

use std::path::{Path, PathBuf};
use std::process::Command;

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("duet-compare-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// A training config of 4 worlds x 16 steps (128 samples per update) and 2 PNN columns, else the defaults.
fn tiny_config(dir: &Path) -> PathBuf {
    let text = std::fs::read_to_string("params/train.yaml").unwrap();
    let text = text
        .lines()
        .map(|l| match l.trim_start().split(':').next() {
            Some("worlds") => "  worlds: 4".to_string(),
            Some("horizon") => "  horizon: 16".to_string(),
            Some("minibatch_size") => "  minibatch_size: 64".to_string(),
            // The hand-shake alone is three 1 s windows (src/task/schedule.rs): two PNN columns.
            Some("columns") => "  columns: 2".to_string(),
            _ => l.to_string(),
        })
        .collect::<Vec<_>>()
        .join("\n");
    let path = dir.join("train.yaml");
    std::fs::write(&path, text).unwrap();
    path
}

fn plan(dir: &Path, samples: u64) -> PathBuf {
    let path = dir.join("plan.yaml");
    std::fs::write(
        &path,
        format!(
            "config: {}\ndata: data/manifest.yaml\ntrain_clips: [cmu_18_01_19_01_handshake]\ntest_clips: [composed_kick_vs_wave]\n\
             samples: {samples}\nstudies: [tracking, experts, robustness]\n\
             robustness:\n  retrain: false\n  throw_masses: [15]\n  obs_noise: [0.3]\n  train_obs_noise: 0.3\n",
            tiny_config(dir).display()
        ),
    )
    .unwrap();
    path
}

fn compare(plan: &Path, out: &Path) -> (bool, String) {
    let o = Command::new(env!("CARGO_BIN_EXE_duet-train"))
        .args(["compare", "--plan"])
        .arg(plan)
        .arg("--out")
        .arg(out)
        .output()
        .unwrap();
    (
        o.status.success(),
        String::from_utf8_lossy(&o.stderr).into_owned(),
    )
}

fn eval(out: &Path, key: &str) -> serde_json::Value {
    let path = out.join("evals").join(format!("{key}.json"));
    serde_json::from_str(
        &std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display())),
    )
    .unwrap()
}

#[test]
fn a_comparison_trains_every_architecture_once_and_tabulates_it() {
    let dir = tmp("all");
    let out = dir.join("cmp");
    let (ok, err) = compare(&plan(&dir, 256), &out);
    assert!(ok, "{err}");
    for arch in ["mlp", "moe", "pnn", "progressive"] {
        let done: serde_json::Value = serde_json::from_str(
            &std::fs::read_to_string(out.join("runs").join(arch).join("done.json")).unwrap(),
        )
        .unwrap();
        assert_eq!(done["samples"], 256, "{arch}: the stated budget");
        for key in [
            format!("{arch}--train"),
            format!("{arch}--test"),
            format!("{arch}--train--throw15kg"),
            format!("{arch}--train--noise0.3"),
        ] {
            let e = eval(&out, &key);
            let (s, m) = (
                e["success"].as_f64().unwrap(),
                e["mpjpe_mm"].as_f64().unwrap(),
            );
            assert!(
                (0.0..=1.0).contains(&s) && m.is_finite() && m > 0.0,
                "{key}: {e}"
            );
        }
        assert_eq!(eval(&out, &format!("{arch}--test"))["split"], "test");
        // The perturbed evaluations are the perturbed ones.
        assert_eq!(
            eval(&out, &format!("{arch}--train--throw15kg"))["throw_masses"],
            serde_json::json!([15.0])
        );
        assert_eq!(
            eval(&out, &format!("{arch}--train--noise0.3"))["obs_noise"],
            0.3
        );
        assert_ne!(
            eval(&out, &format!("{arch}--train--throw15kg"))["mpjpe_mm"],
            eval(&out, &format!("{arch}--train"))["mpjpe_mm"]
        );
    }
    assert_eq!(eval(&out, "progressive--test--experts1")["experts"], 1);
    let page = std::fs::read_to_string(out.join("results.md")).unwrap();
    // Table 1: our four rows with the evaluated figures and the paper's beside them.
    for (label, arch, paper) in [
        ("MLP", "mlp", "53.3%"),
        ("MoE", "moe", "76.2%"),
        ("PNN", "pnn", "82.3%"),
        ("Ours (progressive)", "progressive", "91.8%"),
    ] {
        let row = page
            .lines()
            .find(|l| l.starts_with(&format!("| {label} | ")))
            .unwrap_or_else(|| panic!("no row {label}:\n{page}"));
        let mpjpe = eval(&out, &format!("{arch}--train"))["mpjpe_mm"]
            .as_f64()
            .unwrap();
        assert!(
            row.contains(&format!("| {mpjpe:.1} |")) && row.contains(paper),
            "{row}"
        );
    }
    assert!(
        page.contains("## Expert contribution") && page.contains("| Expert 1 |"),
        "{page}"
    );
    assert!(
        page.contains("## Robustness") && page.contains("15 kg success / MPJPE"),
        "{page}"
    );
    assert!(out.join("rewards.png").exists());

    // Again: everything is there, nothing is retrained.
    let metrics = out.join("runs/mlp/metrics.csv");
    let before = std::fs::metadata(&metrics).unwrap().modified().unwrap();
    let (ok, err) = compare(&dir.join("plan.yaml"), &out);
    assert!(ok, "{err}");
    assert!(!err.contains("compare: run"), "{err}");
    assert_eq!(
        std::fs::metadata(&metrics).unwrap().modified().unwrap(),
        before
    );

    // One study alone trains nothing new here, and the page keeps the other studies' tables.
    let o = Command::new(env!("CARGO_BIN_EXE_duet-train"))
        .args(["compare", "--studies", "tracking", "--plan"])
        .arg(dir.join("plan.yaml"))
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let page = std::fs::read_to_string(out.join("results.md")).unwrap();
    assert!(
        page.contains("## Robustness") && page.contains("| Expert 1 |"),
        "{page}"
    );

    // On another machine (weights not committed): the cached evaluations still make the tables; an
    // evaluation that was never cached cannot be made up, and the run is named.
    std::fs::remove_dir_all(out.join("runs/mlp/policy")).unwrap();
    let (ok, err) = compare(&dir.join("plan.yaml"), &out);
    assert!(ok, "{err}");
    std::fs::remove_file(out.join("evals/mlp--test.json")).unwrap();
    let (ok, err) = compare(&dir.join("plan.yaml"), &out);
    assert!(!ok);
    assert!(
        err.contains("run `mlp` is finished but its weights are not here")
            && err.contains("mlp--test"),
        "{err}"
    );

    // Another budget no longer matches the finished runs: refused, naming the run.
    let (ok, err) = compare(&plan(&dir, 512), &out);
    assert!(!ok);
    assert!(
        err.contains("run `progressive` was trained with another configuration"),
        "{err}"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_mixed_data_set_is_tabulated_by_kind_of_clip() {
    let dir = tmp("mixed");
    let out = dir.join("cmp");
    let plan = dir.join("plan.yaml");
    std::fs::write(
        &plan,
        format!(
            "config: {}\ndata: data/manifest.yaml\ntrain_clips: [cmu_18_01_19_01_handshake, deepmimic_walk]\n\
             test_clips: [composed_kick_vs_wave, deepmimic_run]\nsamples: 256\nstudies: [tracking]\n",
            tiny_config(&dir).display()
        ),
    )
    .unwrap();
    let (ok, err) = compare(&plan, &out);
    assert!(ok, "{err}");
    let page = std::fs::read_to_string(out.join("results.md")).unwrap();
    assert!(
        page.contains(
            "| | train interactions | train single clips | test interactions | test single clips |"
        ),
        "{page}"
    );
    for (label, arch) in [
        ("MLP", "mlp"),
        ("MoE", "moe"),
        ("PNN", "pnn"),
        ("Ours (progressive)", "progressive"),
    ] {
        let mut cells = Vec::new();
        for split in ["train", "test"] {
            let e = eval(&out, &format!("{arch}--{split}"));
            let clips = e["per_clip"].as_array().unwrap();
            assert_eq!(clips.len(), 2, "{e}");
            // Each kind's summary is its one clip, and the frame-weighted pair of them is the total.
            let (pairs, singles) = (&e["pairs"], &e["singles"]);
            assert_eq!(pairs["clips"], 1);
            assert_eq!(singles["clips"], 1);
            let frames = |g: &serde_json::Value| g["frames"].as_f64().unwrap();
            let total = (pairs["mpjpe_mm"].as_f64().unwrap() * frames(pairs)
                + singles["mpjpe_mm"].as_f64().unwrap() * frames(singles))
                / (frames(pairs) + frames(singles));
            assert!(
                (total - e["mpjpe_mm"].as_f64().unwrap()).abs() < 1e-6,
                "{e}"
            );
            for g in [pairs, singles] {
                cells.push(
                    format!("{:.1}%", 100.0 * g["success"].as_f64().unwrap())
                        + &format!(" / {:.1}", g["mpjpe_mm"].as_f64().unwrap()),
                );
            }
        }
        let want = format!("| {label} | {} |", cells.join(" | "));
        assert!(page.lines().any(|l| l == want), "no row `{want}`:\n{page}");
    }
    std::fs::remove_dir_all(&dir).unwrap();
}

/// Two seeds per cell, run as one process per seed (`--seeds`): each seed's run trains with its seed
/// under `NAME-seedN`, the seeds differ, and the page gives the mean with each seed's figure.
#[test]
fn a_plan_with_two_seeds_trains_each_run_per_seed_and_tabulates_the_mean() {
    let dir = tmp("seeds");
    let out = dir.join("cmp");
    let plan = dir.join("plan.yaml");
    std::fs::write(
        &plan,
        format!(
            "config: {}\ndata: data/manifest.yaml\ntrain_clips: [cmu_18_01_19_01_handshake]\ntest_clips: [cmu_18_02_19_02_handshake]\n\
             samples: 256\nseeds: [3, 4]\nstudies: [tracking]\n",
            tiny_config(&dir).display()
        ),
    )
    .unwrap();
    let seeds = |list: &str| {
        let o = Command::new(env!("CARGO_BIN_EXE_duet-train"))
            .args(["compare", "--seeds", list, "--plan"])
            .arg(&plan)
            .arg("--out")
            .arg(&out)
            .output()
            .unwrap();
        (
            o.status.success(),
            String::from_utf8_lossy(&o.stderr).into_owned(),
        )
    };
    let (ok, err) = seeds("5");
    assert!(
        !ok && err.contains("--seeds") && err.contains("seed 5 is not one of the plan's seeds"),
        "{err}"
    );
    let (ok, err) = seeds("3");
    assert!(ok, "{err}");
    assert!(
        out.join("runs/mlp-seed3/done.json").exists() && !out.join("runs/mlp-seed4").exists(),
        "only seed 3 trained"
    );
    let page = std::fs::read_to_string(out.join("results.md")).unwrap();
    assert!(
        page.contains("Not finished yet:") && page.contains("`mlp-seed4`"),
        "{page}"
    );
    let (ok, err) = seeds("4");
    assert!(ok, "{err}");
    for arch in ["mlp", "moe", "pnn", "progressive"] {
        let config = |s: u64| {
            std::fs::read_to_string(out.join(format!("runs/{arch}-seed{s}/config.yaml"))).unwrap()
        };
        assert!(
            config(3).contains("seed: 3") && config(4).contains("seed: 4"),
            "{arch}"
        );
    }
    let curve = |s: u64| {
        std::fs::read_to_string(out.join(format!("runs/mlp-seed{s}/metrics.csv"))).unwrap()
    };
    assert_ne!(curve(3), curve(4), "two seeds, two runs");
    let page = std::fs::read_to_string(out.join("results.md")).unwrap();
    assert!(!page.contains("Not finished yet:"), "{page}");
    let (a, b) = (
        eval(&out, "mlp-seed3--train")["mpjpe_mm"].as_f64().unwrap(),
        eval(&out, "mlp-seed4--train")["mpjpe_mm"].as_f64().unwrap(),
    );
    let row = page
        .lines()
        .find(|l| l.starts_with("| MLP | "))
        .unwrap_or_else(|| panic!("no MLP row:\n{page}"));
    assert!(
        row.contains(&format!("| {:.1} ({a:.1}, {b:.1}) |", (a + b) / 2.0)),
        "the mean and each seed's: {row}"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}
