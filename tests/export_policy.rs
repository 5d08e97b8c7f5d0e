//! `duet-train export-policy`: a run's newest checkpoint as a policy directory, without touching the run.

use std::path::{Path, PathBuf};
use std::process::Command;

const TRAIN: &str = env!("CARGO_BIN_EXE_duet-train");

fn repo() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("duet-export-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Two updates with a checkpoint after each: the exported policy is the one the run itself wrote at its
/// last checkpoint (same weights, same run.yaml), `eval` reads it, and the run's files are unchanged.
#[test]
fn the_newest_checkpoint_exports_as_the_policy_the_run_wrote() {
    let dir = tmp("run");
    let cfg = std::fs::read_to_string(repo().join("params/train.yaml"))
        .unwrap()
        .replace("every_updates: 25", "every_updates: 1");
    std::fs::write(dir.join("train.yaml"), cfg).unwrap();
    let run = dir.join("run");
    let out = Command::new(TRAIN)
        .current_dir(repo())
        .args(["train", "--config"])
        .arg(dir.join("train.yaml"))
        .args([
            "--clips",
            "cmu_18_01_19_01_handshake",
            "--worlds",
            "2",
            "--samples",
            "256",
            "--out",
        ])
        .arg(&run)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let listing = |d: &PathBuf| {
        let mut v: Vec<(String, Vec<u8>)> = std::fs::read_dir(d.join("checkpoints"))
            .unwrap()
            .map(|e| {
                let p = e.unwrap().path();
                (p.display().to_string(), std::fs::read(&p).unwrap())
            })
            .collect();
        v.sort();
        v
    };
    let before = listing(&run);

    let exported = dir.join("exported");
    let out = Command::new(TRAIN)
        .current_dir(repo())
        .arg("export-policy")
        .arg(&run)
        .arg(&exported)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let line: serde_json::Value = serde_json::from_slice(out.stdout.trim_ascii()).unwrap();
    assert_eq!(line["update"], 2, "{line}");
    for f in ["policy.safetensors", "run.yaml"] {
        assert_eq!(
            std::fs::read(exported.join(f)).unwrap(),
            std::fs::read(run.join("policy").join(f)).unwrap(),
            "{f}"
        );
    }
    assert_eq!(listing(&run), before, "the run's checkpoints are untouched");

    let eval = Command::new(TRAIN)
        .current_dir(repo())
        .args(["eval", "--policy"])
        .arg(&exported)
        .output()
        .unwrap();
    assert!(
        eval.status.success(),
        "{}",
        String::from_utf8_lossy(&eval.stderr)
    );

    // Exported into the run's own policy/, its run.yaml stays as it was (a copy onto itself emptied it).
    let record = std::fs::read(run.join("policy/run.yaml")).unwrap();
    let out = Command::new(TRAIN)
        .current_dir(repo())
        .arg("export-policy")
        .arg(&run)
        .arg(run.join("policy"))
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert_eq!(
        std::fs::read(run.join("policy/run.yaml")).unwrap(),
        record,
        "run.yaml kept"
    );
    assert!(!record.is_empty());

    // A run without checkpoints is an error naming the folder.
    let empty = dir.join("empty");
    std::fs::create_dir_all(empty.join("checkpoints")).unwrap();
    let out = Command::new(TRAIN)
        .current_dir(repo())
        .arg("export-policy")
        .arg(&empty)
        .arg(dir.join("x"))
        .output()
        .unwrap();
    assert!(!out.status.success());
    assert!(
        String::from_utf8_lossy(&out.stderr).contains("no readable checkpoint"),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
}

/// `duet-train ship RUN NAME`: the policy directory, metrics and curves copied, `eval.json` the JSON line
/// `eval` prints for it (with the held-out evaluation beside it), and eval.md naming the command.
#[test]
fn ship_writes_the_policy_its_evaluations_and_eval_md() {
    let dir = tmp("ship");
    let run = dir.join("run");
    let out = Command::new(TRAIN)
        .current_dir(repo())
        .args([
            "train",
            "--clips",
            "cmu_18_01_19_01_handshake",
            "--worlds",
            "2",
            "--samples",
            "256",
            "--out",
        ])
        .arg(&run)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let into = dir.join("policies");
    let out = Command::new(TRAIN)
        .current_dir(repo())
        .arg("ship")
        .arg(&run)
        .args([
            "tiny",
            "--command",
            "duet-train train --samples 256",
            "--test-split",
            "test",
            "--test-clips",
            "cmu_18_02_19_02_handshake",
            "--into",
        ])
        .arg(&into)
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let dest = into.join("tiny");
    for f in [
        "policy.safetensors",
        "policy.yaml",
        "run.yaml",
        "metrics.csv",
        "curves.png",
        "eval.txt",
        "eval_test.txt",
        "eval_frames.csv",
        "eval.md",
    ] {
        assert!(dest.join(f).is_file(), "{f} shipped");
    }
    let shipped: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dest.join("eval.json")).unwrap()).unwrap();
    let eval = Command::new(TRAIN)
        .current_dir(repo())
        .args(["eval", "--policy"])
        .arg(&dest)
        .output()
        .unwrap();
    let line = String::from_utf8_lossy(&eval.stdout)
        .lines()
        .last()
        .unwrap()
        .to_string();
    assert_eq!(
        shipped["train"],
        serde_json::from_str::<serde_json::Value>(&line).unwrap()
    );
    assert_eq!(
        shipped["test"]["per_clip"][0]["name"],
        "cmu_18_02_19_02_handshake"
    );
    let md = std::fs::read_to_string(dest.join("eval.md")).unwrap();
    assert!(
        md.contains("duet-train train --samples 256")
            && md.contains("256 samples (character-steps) in 2 PPO updates"),
        "{md}"
    );
}

/// A policy directory states each setting once: policy.yaml the networks (the architecture as
/// `network.arch` alone), run.yaml the run (no network sections). Files written before that, which
/// repeat them, still load, and a policy.yaml whose two architectures disagree is refused.
#[test]
fn a_policy_directory_states_each_setting_once_and_old_directories_still_load() {
    use duet::humanoid::{Humanoid, NUM_DOFS};
    use duet::policy::Policy;
    use duet::task::{ObsLayout, OBS_DIM};
    use duet::train_config::{RunRecord, RunSettings, TrainConfig};
    let h = Humanoid::default_description();
    let dir = std::env::temp_dir().join(format!("duet-once-{}", std::process::id()));
    let cfg = TrainConfig::default();
    Policy::new(
        cfg.policy_spec(OBS_DIM, NUM_DOFS, &h.hash(), &ObsLayout::hash()),
        1,
        &candle_core::Device::Cpu,
    )
    .unwrap()
    .save_dir(&dir)
    .unwrap();
    let record = RunRecord {
        train: RunSettings::of(&cfg),
        sim: duet::sim::SimConfig::default(),
        manifest: "data/manifest.yaml".into(),
        split: "train".into(),
        clips: None,
        init_policy: None,
    };
    std::fs::write(
        dir.join("run.yaml"),
        serde_yaml::to_string(&record).unwrap(),
    )
    .unwrap();
    let spec = std::fs::read_to_string(dir.join("policy.yaml")).unwrap();
    let run = std::fs::read_to_string(dir.join("run.yaml")).unwrap();
    assert_eq!(spec.matches("arch:").count(), 1, "{spec}");
    assert!(!spec.contains("dataset:"), "{spec}");
    for section in ["network:", "moe:", "pnn:", "progressive:"] {
        assert!(
            spec.contains(section) && !run.contains(section),
            "{section} stated once: in policy.yaml"
        );
    }
    assert!(run.contains("ppo:") && run.contains("task:") && !spec.contains("ppo:"));
    duet::train_config::load_agent(&dir, &h).unwrap();

    // The format before: both files repeat the network; the architecture twice in policy.yaml.
    let old_dir = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("experiments/teachers/cmu_18_04_19_04_pull/policy");
    let old_spec = std::fs::read_to_string(old_dir.join("policy.yaml")).unwrap();
    assert!(
        old_spec.starts_with("arch: mlp\n")
            && std::fs::read_to_string(old_dir.join("run.yaml"))
                .unwrap()
                .contains("  network:")
    );
    duet::train_config::load_agent(&old_dir, &h).unwrap();
    std::fs::write(dir.join("policy.yaml"), format!("arch: moe\n{spec}")).unwrap();
    let e = duet::train_config::load_agent(&dir, &h)
        .err()
        .expect("two architectures")
        .to_string();
    assert!(
        e.contains("policy.yaml") && e.contains("differs from network.arch"),
        "{e}"
    );
    std::fs::remove_dir_all(&dir).ok();
}
