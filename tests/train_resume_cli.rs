//! A training run survives a change of machine: `duet-train train` stopped at a checkpoint, its run
//! directory moved elsewhere (as a commit carries it to another machine) and resumed there with
//! `--resume` writes the same `metrics.csv` and `eval_curve.csv` rows (timings aside) and the same
//! weights as the run that was never interrupted. The real tracking task on a real pair.

use std::path::{Path, PathBuf};
use std::process::Command;

fn repo(p: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(p)
}

fn train(config: &Path, out: &Path, samples: u64, resume: bool) {
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_duet-train"));
    cmd.current_dir(env!("CARGO_MANIFEST_DIR"))
        .args(["train", "--config"])
        .arg(config)
        .args([
            "--clips",
            "cmu_18_01_19_01_handshake",
            "--worlds",
            "2",
            "--samples",
        ]);
    cmd.arg(samples.to_string()).arg("--out").arg(out);
    if resume {
        cmd.arg("--resume");
    }
    let o = cmd.output().unwrap();
    assert!(
        o.status.success(),
        "train failed: {}",
        String::from_utf8_lossy(&o.stderr)
    );
}

/// metrics.csv without its timing columns (rollout_s, update_s).
fn metrics_without_timings(dir: &Path) -> Vec<String> {
    let text = std::fs::read_to_string(dir.join("metrics.csv")).unwrap();
    let header: Vec<&str> = text.lines().next().unwrap().split(',').collect();
    let timing: Vec<usize> = ["rollout_s", "update_s"]
        .iter()
        .map(|n| header.iter().position(|h| h == n).unwrap())
        .collect();
    text.lines()
        .map(|l| {
            l.split(',')
                .enumerate()
                .filter(|(i, _)| !timing.contains(i))
                .map(|(_, v)| v)
                .collect::<Vec<_>>()
                .join(",")
        })
        .collect()
}

#[test]
fn a_run_stopped_moved_and_resumed_equals_the_uninterrupted_run() {
    let root = std::env::temp_dir().join(format!("duet_resume_cli_{}", std::process::id()));
    std::fs::create_dir_all(&root).unwrap();
    // params/train.yaml with a checkpoint every 2 updates; 2 worlds x 2 characters x 32 steps = 128
    // samples per update, so 512 samples stop at the checkpoint after update 4 and 1024 end at 8.
    let text = std::fs::read_to_string(repo("params/train.yaml")).unwrap();
    assert!(text.contains("every_updates: 25"));
    let config = root.join("train.yaml");
    std::fs::write(
        &config,
        text.replace("every_updates: 25", "every_updates: 2"),
    )
    .unwrap();

    let whole = root.join("whole");
    train(&config, &whole, 1024, false);

    let here = root.join("machine-1/run");
    std::fs::create_dir_all(here.parent().unwrap()).unwrap();
    train(&config, &here, 512, false);
    assert_eq!(metrics_without_timings(&here).len(), 1 + 4);
    let there = root.join("machine-2/elsewhere/run");
    std::fs::create_dir_all(there.parent().unwrap()).unwrap();
    std::fs::rename(&here, &there).unwrap();
    train(&config, &there, 1024, true);

    let (a, b) = (
        metrics_without_timings(&whole),
        metrics_without_timings(&there),
    );
    assert_eq!(a.len(), 1 + 8);
    assert_eq!(
        a, b,
        "metrics.csv of the moved and resumed run differs from the uninterrupted one"
    );
    let curve = |d: &Path| std::fs::read_to_string(d.join("eval_curve.csv")).unwrap();
    assert_eq!(
        curve(&whole).lines().count(),
        1 + 4,
        "an evaluation at every checkpoint"
    );
    assert_eq!(curve(&whole), curve(&there));
    let weights = |d: &Path| std::fs::read(d.join("policy/policy.safetensors")).unwrap();
    assert!(
        weights(&whole) == weights(&there),
        "the final weights differ"
    );
    std::fs::remove_dir_all(&root).ok();
}
