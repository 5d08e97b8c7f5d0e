//! `duet-train export-policy`: a run's newest checkpoint as a policy directory, without touching the run.

use std::path::PathBuf;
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
    let cfg = std::fs::read_to_string(repo().join("params/train.yaml")).unwrap().replace("every_updates: 25", "every_updates: 1");
    std::fs::write(dir.join("train.yaml"), cfg).unwrap();
    let run = dir.join("run");
    let out = Command::new(TRAIN)
        .current_dir(repo())
        .args(["train", "--config"])
        .arg(dir.join("train.yaml"))
        .args(["--clips", "cmu_18_01_19_01_handshake", "--worlds", "2", "--samples", "256", "--out"])
        .arg(&run)
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let listing = |d: &PathBuf| {
        let mut v: Vec<(String, Vec<u8>)> = std::fs::read_dir(d.join("checkpoints")).unwrap().map(|e| {
            let p = e.unwrap().path();
            (p.display().to_string(), std::fs::read(&p).unwrap())
        }).collect();
        v.sort();
        v
    };
    let before = listing(&run);

    let exported = dir.join("exported");
    let out = Command::new(TRAIN).current_dir(repo()).arg("export-policy").arg(&run).arg(&exported).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let line: serde_json::Value = serde_json::from_slice(out.stdout.trim_ascii()).unwrap();
    assert_eq!(line["update"], 2, "{line}");
    for f in ["policy.safetensors", "run.yaml"] {
        assert_eq!(std::fs::read(exported.join(f)).unwrap(), std::fs::read(run.join("policy").join(f)).unwrap(), "{f}");
    }
    assert_eq!(listing(&run), before, "the run's checkpoints are untouched");

    let eval = Command::new(TRAIN).current_dir(repo()).args(["eval", "--policy"]).arg(&exported).output().unwrap();
    assert!(eval.status.success(), "{}", String::from_utf8_lossy(&eval.stderr));

    // A run without checkpoints is an error naming the folder.
    let empty = dir.join("empty");
    std::fs::create_dir_all(empty.join("checkpoints")).unwrap();
    let out = Command::new(TRAIN).current_dir(repo()).arg("export-policy").arg(&empty).arg(dir.join("x")).output().unwrap();
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("no readable checkpoint"), "{}", String::from_utf8_lossy(&out.stderr));
}

/// `duet-train ship RUN NAME`: the policy directory, metrics and curves copied, `eval.json` the JSON line
/// `eval` prints for it (with the held-out evaluation beside it), and eval.md naming the command.
#[test]
fn ship_writes_the_policy_its_evaluations_and_eval_md() {
    let dir = tmp("ship");
    let run = dir.join("run");
    let out = Command::new(TRAIN)
        .current_dir(repo())
        .args(["train", "--clips", "cmu_18_01_19_01_handshake", "--worlds", "2", "--samples", "256", "--out"])
        .arg(&run)
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let into = dir.join("policies");
    let out = Command::new(TRAIN)
        .current_dir(repo())
        .arg("ship")
        .arg(&run)
        .args(["tiny", "--command", "duet-train train --samples 256", "--test-split", "test", "--test-clips", "cmu_18_02_19_02_handshake", "--into"])
        .arg(&into)
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let dest = into.join("tiny");
    for f in ["policy.safetensors", "policy.yaml", "run.yaml", "metrics.csv", "curves.png", "eval.txt", "eval_test.txt", "eval_frames.csv", "eval.md"] {
        assert!(dest.join(f).is_file(), "{f} shipped");
    }
    let shipped: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(dest.join("eval.json")).unwrap()).unwrap();
    let eval = Command::new(TRAIN).current_dir(repo()).args(["eval", "--policy"]).arg(&dest).output().unwrap();
    let line = String::from_utf8_lossy(&eval.stdout).lines().last().unwrap().to_string();
    assert_eq!(shipped["train"], serde_json::from_str::<serde_json::Value>(&line).unwrap());
    assert_eq!(shipped["test"]["per_clip"][0]["name"], "cmu_18_02_19_02_handshake");
    let md = std::fs::read_to_string(dest.join("eval.md")).unwrap();
    assert!(md.contains("duet-train train --samples 256") && md.contains("256 samples (character-steps) in 2 PPO updates"), "{md}");
}
