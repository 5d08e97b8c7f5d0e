//! Online distillation on the real hand-shake pair: a student MLP learns from the shipped hand-shake
//! policy (`policies/mlp-handshake`, 57.1 mm after 5.6M PPO samples) in a few thousand samples, and a
//! teacher whose actions mean something else is refused by name.

use std::path::{Path, PathBuf};
use std::process::Command;

fn repo(p: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(p)
}

fn distill(args: &[&str]) -> (bool, String, String) {
    let o = Command::new(env!("CARGO_BIN_EXE_duet-train"))
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .arg("distill")
        .args(args)
        .output()
        .unwrap();
    (
        o.status.success(),
        String::from_utf8_lossy(&o.stdout).into(),
        String::from_utf8_lossy(&o.stderr).into(),
    )
}

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("duet_distill_{}_{name}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

#[test]
fn a_student_learns_the_handshake_from_its_teacher_in_thousands_of_samples() {
    let out = tmp("handshake");
    let (ok, _, stderr) = distill(&[
        "--teacher",
        "cmu_18_01_19_01_handshake=policies/mlp-handshake",
        "--out",
        out.to_str().unwrap(),
        "--samples",
        "8192",
        "--worlds",
        "4",
        "--eval-every",
        "8",
        "--keep-best",
        "2",
    ]);
    assert!(ok, "{stderr}");
    let rounds = std::fs::read_to_string(out.join("distill.csv")).unwrap();
    let loss: Vec<f64> = rounds
        .lines()
        .skip(1)
        .map(|l| l.split(',').nth(2).unwrap().parse().unwrap())
        .collect();
    assert_eq!(loss.len(), 32, "8192 samples of 8 rows x 32 steps");
    assert!(
        loss[31] < 0.05 * loss[0],
        "the imitation loss falls: {} -> {}",
        loss[0],
        loss[31]
    );
    // The student, evaluated as `duet-train eval` does: tracked to the end, near its teacher's 57.1 mm.
    let curve = std::fs::read_to_string(out.join("eval_curve.csv")).unwrap();
    let last: Vec<&str> = curve.lines().last().unwrap().split(',').collect();
    let (success, mpjpe): (f64, f64) = (last[2].parse().unwrap(), last[3].parse().unwrap());
    assert_eq!(
        success, 1.0,
        "the student tracks the hand-shake to its end: {curve}"
    );
    assert!(
        mpjpe < 90.0,
        "student MPJPE {mpjpe} mm (teacher 57.1): {curve}"
    );
    // Its policy directory is a policy like any other: eval reads it and agrees.
    let o = Command::new(env!("CARGO_BIN_EXE_duet-train"))
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .args(["eval", "--policy", out.join("policy").to_str().unwrap()])
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let json: serde_json::Value =
        serde_json::from_str(String::from_utf8_lossy(&o.stdout).lines().last().unwrap()).unwrap();
    assert!(
        (json["mpjpe_mm"].as_f64().unwrap() - mpjpe).abs() < 0.01,
        "{json} vs {mpjpe}"
    );
    // best_policy/ holds the student of the best evaluation on the curve (best.json names it), and is the
    // policy eval scores so.
    let rows: Vec<(f64, f64, u64)> = curve
        .lines()
        .skip(1)
        .map(|l| {
            let f: Vec<&str> = l.split(',').collect();
            (
                f[2].parse().unwrap(),
                f[3].parse().unwrap(),
                f[0].parse().unwrap(),
            )
        })
        .collect();
    let top = rows
        .iter()
        .copied()
        .reduce(|b, r| {
            if r.0 > b.0 || (r.0 == b.0 && r.1 < b.1) {
                r
            } else {
                b
            }
        })
        .unwrap();
    let best: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("best.json")).unwrap()).unwrap();
    assert_eq!(
        best["round"].as_u64(),
        Some(top.2),
        "{best} against the curve {curve}"
    );
    let o = Command::new(env!("CARGO_BIN_EXE_duet-train"))
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .args([
            "eval",
            "--policy",
            out.join("best_policy").to_str().unwrap(),
        ])
        .output()
        .unwrap();
    let json: serde_json::Value =
        serde_json::from_str(String::from_utf8_lossy(&o.stdout).lines().last().unwrap()).unwrap();
    assert!(
        (json["mpjpe_mm"].as_f64().unwrap() - top.1).abs() < 0.01,
        "{json} vs the best row's {}",
        top.1
    );
    // --keep-best 2: the students of the two best evaluations, best first, and no others.
    let mut ranked = rows.clone();
    ranked.sort_by(|a, b| b.0.total_cmp(&a.0).then(a.1.total_cmp(&b.1)));
    let kept: Vec<serde_json::Value> =
        serde_json::from_str(&std::fs::read_to_string(out.join("candidates.json")).unwrap())
            .unwrap();
    assert_eq!(
        kept.iter()
            .map(|c| c["round"].as_u64().unwrap())
            .collect::<Vec<_>>(),
        [ranked[0].2, ranked[1].2],
        "{kept:?} against {curve}"
    );
    let mut dirs: Vec<String> = std::fs::read_dir(out.join("candidates"))
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    dirs.sort();
    let mut want = vec![
        format!("round-{:05}", ranked[0].2),
        format!("round-{:05}", ranked[1].2),
    ];
    want.sort();
    assert_eq!(dirs, want);
    assert_eq!(
        kept[0]["per_clip_mm"]["cmu_18_01_19_01_handshake"]
            .as_f64()
            .map(|v| (v - top.1).abs() < 0.01),
        Some(true),
        "{kept:?}"
    );
    std::fs::remove_dir_all(&out).ok();
}

#[test]
fn a_teacher_with_other_task_settings_or_a_bad_spec_is_refused_by_name() {
    let dir = tmp("bad");
    // The hand-shake teacher copied with absolute actions in its run.yaml.
    let teacher = dir.join("teacher");
    std::fs::create_dir_all(&teacher).unwrap();
    for f in ["policy.safetensors", "policy.yaml"] {
        std::fs::copy(repo("policies/mlp-handshake").join(f), teacher.join(f)).unwrap();
    }
    let run = std::fs::read_to_string(repo("policies/mlp-handshake/run.yaml")).unwrap();
    assert!(run.contains("residual_action: true"));
    std::fs::write(
        teacher.join("run.yaml"),
        run.replace("residual_action: true", "residual_action: false"),
    )
    .unwrap();
    let spec = format!("cmu_18_01_19_01_handshake={}", teacher.display());
    let (ok, _, stderr) = distill(&[
        "--teacher",
        &spec,
        "--out",
        dir.join("out").to_str().unwrap(),
        "--samples",
        "256",
        "--worlds",
        "4",
    ]);
    assert!(
        !ok && stderr.contains("task.residual_action") && stderr.contains("teacher"),
        "{stderr}"
    );
    let (ok, _, stderr) = distill(&[
        "--teacher",
        "policies/mlp-handshake",
        "--out",
        dir.join("out2").to_str().unwrap(),
    ]);
    assert!(!ok && stderr.contains("CLIP=POLICY_DIR"), "{stderr}");
    let (ok, _, stderr) = distill(&[
        "--teacher",
        "no_such_clip=policies/mlp-handshake",
        "--out",
        dir.join("out3").to_str().unwrap(),
    ]);
    assert!(!ok && stderr.contains("no_such_clip"), "{stderr}");
    std::fs::remove_dir_all(&dir).ok();
}

/// `--average-decay`: the training is the same run (losses and teacher shares to the last digit), what is
/// evaluated and saved is the average of the weights, which scores otherwise, and the saved policy is
/// the one evaluated.
#[test]
fn averaging_the_weights_changes_what_is_evaluated_and_not_the_training() {
    let run = |name: &str, decay: &str| {
        let out = tmp(name);
        let (ok, _, stderr) = distill(&[
            "--teacher",
            "cmu_18_01_19_01_handshake=policies/mlp-handshake",
            "--out",
            out.to_str().unwrap(),
            "--samples",
            "4096",
            "--worlds",
            "4",
            "--eval-every",
            "8",
            "--average-decay",
            decay,
        ]);
        assert!(ok, "{stderr}");
        let read = |f: &str| std::fs::read_to_string(out.join(f)).unwrap();
        // round, samples, loss, teacher share, track reward (wall_s differs)
        let training: Vec<String> = read("distill.csv")
            .lines()
            .map(|l| l.rsplit_once(',').unwrap().0.to_string())
            .collect();
        (out.clone(), training, read("eval_curve.csv"))
    };
    let (plain_dir, plain, plain_curve) = run("plain", "0");
    let (avg_dir, averaged, avg_curve) = run("averaged", "0.8");
    assert_eq!(plain.len(), 17, "header and 16 rounds");
    assert_eq!(plain, averaged, "the training does not see the average");
    assert_ne!(plain_curve, avg_curve, "the evaluated students differ");
    let weights = |d: &Path| std::fs::read(d.join("policy/policy.safetensors")).unwrap();
    assert_ne!(weights(&plain_dir), weights(&avg_dir));
    let o = Command::new(env!("CARGO_BIN_EXE_duet-train"))
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .args(["eval", "--policy", avg_dir.join("policy").to_str().unwrap()])
        .output()
        .unwrap();
    let json: serde_json::Value =
        serde_json::from_str(String::from_utf8_lossy(&o.stdout).lines().last().unwrap()).unwrap();
    let last: f64 = avg_curve
        .lines()
        .last()
        .unwrap()
        .split(',')
        .nth(3)
        .unwrap()
        .parse()
        .unwrap();
    assert!(
        (json["mpjpe_mm"].as_f64().unwrap() - last).abs() < 0.01,
        "the saved policy is the evaluated average: {json} vs {last}"
    );
    // Out of range: refused by name.
    let (ok, _, stderr) = distill(&[
        "--teacher",
        "cmu_18_01_19_01_handshake=policies/mlp-handshake",
        "--out",
        tmp("bad_decay").to_str().unwrap(),
        "--average-decay",
        "1",
    ]);
    assert!(!ok && stderr.contains("average_decay"), "{stderr}");
    for d in [plain_dir, avg_dir] {
        std::fs::remove_dir_all(d).ok();
    }
}
