//! Data-parallel training over MPI (docs/cluster.md) against one process with all the worlds:
//! `mpirun -n 2 duet-train train --worlds W` and `duet-train train --worlds 2W` on the real hand-shake
//! pair. Built only with `--features mpi`; scripts/test.sh installs Open MPI and runs it.
#![cfg(feature = "mpi")]

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

const TRAIN: &str = env!("CARGO_BIN_EXE_duet-train");
const CLIP: &str = "cmu_18_01_19_01_handshake";

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("duet-mpi-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn repo() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// `duet-train train` on `ranks` processes (mpirun when more than one), one rayon thread each.
fn train(ranks: usize, worlds: usize, args: &[&str], env: &[(&str, &str)]) -> Output {
    let mut cmd = if ranks > 1 {
        let mut c = Command::new("mpirun");
        // Root in CI; two ranks may be more than the cores MPI counts.
        c.args(["--oversubscribe", "-n", &ranks.to_string(), TRAIN]);
        c.env("OMPI_ALLOW_RUN_AS_ROOT", "1")
            .env("OMPI_ALLOW_RUN_AS_ROOT_CONFIRM", "1");
        c
    } else {
        Command::new(TRAIN)
    };
    cmd.current_dir(repo())
        .env("RAYON_NUM_THREADS", "1")
        .args(["train", "--clips", CLIP, "--worlds", &worlds.to_string()])
        .args(args);
    for (k, v) in env {
        cmd.env(k, v);
    }
    cmd.output()
        .expect("running duet-train (is Open MPI installed? scripts/setup_mpi.sh)")
}

fn ok(out: Output, what: &str) -> Output {
    assert!(
        out.status.success(),
        "{what} failed:\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    out
}

/// metrics.csv as rows of fields, the timing columns (rollout_s, update_s) dropped.
fn metrics(dir: &Path) -> Vec<Vec<String>> {
    let text = std::fs::read_to_string(dir.join("metrics.csv")).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let timing: Vec<usize> = header
        .iter()
        .enumerate()
        .filter(|(_, h)| h.ends_with("_s") && **h != "episode_s")
        .map(|(i, _)| i)
        .collect();
    assert_eq!(timing.len(), 2, "rollout_s and update_s in {header:?}");
    lines
        .map(|l| {
            l.split(',')
                .enumerate()
                .filter(|(i, _)| !timing.contains(i))
                .map(|(_, v)| v.to_string())
                .collect()
        })
        .collect()
}

fn column(rows: &[Vec<String>], i: usize) -> Vec<f64> {
    rows.iter().map(|r| r[i].parse().unwrap()).collect()
}

/// The policy's tensors as f64 values by name (policy.safetensors, F32 and F64 tensors).
fn weights(dir: &Path) -> Vec<(String, Vec<f64>)> {
    let bytes = std::fs::read(dir.join("policy/policy.safetensors")).unwrap();
    let st = safetensors::SafeTensors::deserialize(&bytes).unwrap();
    let mut out: Vec<(String, Vec<f64>)> = st
        .tensors()
        .into_iter()
        .map(|(name, t)| {
            let v = match t.dtype() {
                safetensors::Dtype::F32 => t
                    .data()
                    .chunks_exact(4)
                    .map(|b| f32::from_le_bytes(b.try_into().unwrap()) as f64)
                    .collect(),
                safetensors::Dtype::F64 => t
                    .data()
                    .chunks_exact(8)
                    .map(|b| f64::from_le_bytes(b.try_into().unwrap()))
                    .collect(),
                other => panic!("{name}: {other:?}"),
            };
            (name, v)
        })
        .collect();
    out.sort_by(|a, b| a.0.cmp(&b.0));
    out
}

/// A copy of params/train.yaml that checkpoints after every update.
fn config_checkpointing_every_update(dir: &Path) -> PathBuf {
    let text = std::fs::read_to_string(repo().join("params/train.yaml")).unwrap();
    assert!(
        text.contains("every_updates: 25"),
        "params/train.yaml's checkpoint.every_updates moved"
    );
    let path = dir.join("train.yaml");
    std::fs::write(&path, text.replace("every_updates: 25", "every_updates: 1")).unwrap();
    path
}

/// One update (256 samples, 4 Adam steps on the whole batch) of a progressive policy, whose gating
/// network trains too: 2 ranks x 2 worlds against 1 process x 4 worlds. The rollout is the same bit for
/// bit (same weights, seeds and noise); the weights after the update differ only by the order of f32
/// sums (measured 4.1e-7 at most, weights up to 0.1 in size; a rank that used only its own half of
/// each minibatch, its gradients not summed, differs by 2.4e-3).
#[test]
fn first_update_equals_one_process_with_all_the_worlds() {
    let tmp = tmp("first");
    let (one, two) = (tmp.as_path().join("one"), tmp.as_path().join("two"));
    let args = |out: &Path| {
        vec![
            "--arch".to_string(),
            "progressive".into(),
            "--samples".into(),
            "256".into(),
            "--out".into(),
            out.display().to_string(),
        ]
    };
    let a1 = args(&one);
    let a2 = args(&two);
    ok(
        train(
            1,
            4,
            &a1.iter().map(String::as_str).collect::<Vec<_>>(),
            &[],
        ),
        "one process",
    );
    ok(
        train(
            2,
            2,
            &a2.iter().map(String::as_str).collect::<Vec<_>>(),
            &[],
        ),
        "two ranks",
    );

    let (m1, m2) = (metrics(&one), metrics(&two));
    assert_eq!(m1.len(), 1);
    // update, samples, rewards, MPJPE, success, episodes, terminations: the rollout itself.
    assert_eq!(
        m1[0][..8],
        m2[0][..8],
        "the first rollout must be identical"
    );

    let (w1, w2) = (weights(&one), weights(&two));
    assert_eq!(
        w1.iter().map(|w| &w.0).collect::<Vec<_>>(),
        w2.iter().map(|w| &w.0).collect::<Vec<_>>()
    );
    let mut worst = (0.0f64, String::new());
    for ((name, a), (_, b)) in w1.iter().zip(&w2) {
        for (x, y) in a.iter().zip(b) {
            let d = (x - y).abs() / (1.0 + x.abs());
            if d > worst.0 {
                worst = (d, name.clone());
            }
        }
    }
    assert!(
        worst.0 < 1e-5,
        "weights after one update differ by {:.3e} (in {})",
        worst.0,
        worst.1
    );
}

/// Twenty updates. The ranks' sums differ from the single process's in the last f32 bits, and the
/// contact-rich physics amplifies that into other trajectories within a few updates (measured: 4e-5
/// relative in update 2's mean reward, 1 % by update 4), so from then on each update's figures are
/// draws from the same distribution. Checked: update 2 within 1e-3; the 20 updates' means within 3 %
/// (measured 0.01-0.12 % for MLP and progressive).
#[test]
fn twenty_updates_follow_one_process() {
    let tmp = tmp("twenty");
    let (one, two) = (tmp.as_path().join("one"), tmp.as_path().join("two"));
    let o1 = one.display().to_string();
    let o2 = two.display().to_string();
    ok(
        train(
            1,
            4,
            &["--arch", "progressive", "--samples", "5120", "--out", &o1],
            &[],
        ),
        "one process",
    );
    ok(
        train(
            2,
            2,
            &["--arch", "progressive", "--samples", "5120", "--out", &o2],
            &[],
        ),
        "two ranks",
    );
    let (m1, m2) = (metrics(&one), metrics(&two));
    assert_eq!(m1.len(), 20);
    assert_eq!(column(&m1, 1), column(&m2, 1), "samples per update");
    for (i, name) in [(2, "mean_reward"), (3, "mean_track_reward")] {
        let (a, b) = (column(&m1, i), column(&m2, i));
        assert!(
            (a[1] - b[1]).abs() <= 1e-3 * a[1].abs(),
            "update 2's {name}: {} against {}",
            a[1],
            b[1]
        );
        let (ma, mb) = (a.iter().sum::<f64>() / 20.0, b.iter().sum::<f64>() / 20.0);
        assert!(
            (ma - mb).abs() <= 0.03 * ma.abs(),
            "mean {name} over 20 updates: {ma} against {mb}"
        );
    }
}

/// Stopped after 2 updates and resumed on 2 ranks, the run repeats the uninterrupted one exactly; a
/// resume on another number of ranks is refused with the count it needs.
#[test]
fn two_ranks_resume_exactly_and_refuse_another_count() {
    let tmp = tmp("resume");
    let cfg = config_checkpointing_every_update(tmp.as_path());
    let cfg = cfg.display().to_string();
    let (whole, split) = (tmp.as_path().join("whole"), tmp.as_path().join("split"));
    let (w, s) = (whole.display().to_string(), split.display().to_string());
    ok(
        train(
            2,
            2,
            &["--config", &cfg, "--samples", "1024", "--out", &w],
            &[],
        ),
        "uninterrupted",
    );
    ok(
        train(
            2,
            2,
            &["--config", &cfg, "--samples", "512", "--out", &s],
            &[],
        ),
        "first half",
    );
    let refused = train(
        1,
        4,
        &[
            "--config",
            &cfg,
            "--samples",
            "1024",
            "--out",
            &s,
            "--resume",
        ],
        &[],
    );
    assert!(
        !refused.status.success(),
        "a 2-rank run resumed on 1 process must be refused"
    );
    let why = String::from_utf8_lossy(&refused.stderr);
    assert!(
        why.contains("trained on 2 rank(s)"),
        "the refusal says how many ranks: {why}"
    );
    ok(
        train(
            2,
            2,
            &[
                "--config",
                &cfg,
                "--samples",
                "1024",
                "--out",
                &s,
                "--resume",
            ],
            &[],
        ),
        "resumed",
    );
    assert_eq!(metrics(&whole), metrics(&split));
    assert_eq!(weights(&whole), weights(&split));
}

/// A rank whose weights left rank 0's is caught at the next checkpoint, which is not written.
#[test]
fn a_rank_whose_weights_drift_is_caught() {
    let tmp = tmp("drift");
    let cfg = config_checkpointing_every_update(tmp.as_path());
    let out = tmp.as_path().join("run");
    let o = out.display().to_string();
    let run = train(
        2,
        2,
        &[
            "--config",
            &cfg.display().to_string(),
            "--samples",
            "512",
            "--out",
            &o,
        ],
        &[("DUET_FAULT_DRIFT_RANK", "1")],
    );
    assert!(!run.status.success(), "a drifted rank must stop the run");
    let why = String::from_utf8_lossy(&run.stderr);
    assert!(
        why.contains("the weights of rank(s) 1 differ from rank 0's"),
        "the error names the rank: {why}"
    );
    let ckpts = std::fs::read_dir(out.join("checkpoints"))
        .map(|d| d.count())
        .unwrap_or(0);
    assert_eq!(ckpts, 0, "no checkpoint of diverged ranks is written");
}

/// `train-each` on 2 ranks: three independent runs, the second on rank 1, each the same as the run
/// `train --clips` makes of its clip alone.
#[test]
fn train_each_hands_one_run_per_clip_to_the_ranks() {
    let tmp = tmp("each");
    let root = tmp.join("teachers");
    let clips = [
        "cmu_18_01_19_01_handshake",
        "cmu_20_11_21_11_high_five",
        "cmu_20_02_21_02_link_arms",
    ];
    let mut cmd = Command::new("mpirun");
    cmd.args([
        "--oversubscribe",
        "-n",
        "2",
        TRAIN,
        "train-each",
        "--worlds",
        "2",
        "--samples",
        "256",
        "--out",
    ])
    .arg(&root)
    .args(["--clips", &clips.join(",")])
    .current_dir(repo())
    .env("RAYON_NUM_THREADS", "1")
    .env("OMPI_ALLOW_RUN_AS_ROOT", "1")
    .env("OMPI_ALLOW_RUN_AS_ROOT_CONFIRM", "1");
    let out = ok(cmd.output().unwrap(), "train-each");
    let stdout = String::from_utf8_lossy(&out.stdout);
    for (i, clip) in clips.iter().enumerate() {
        assert!(
            stdout.contains(&format!("\"clip\":\"{clip}\""))
                && stdout.contains(&format!("\"rank\":{}", i % 2)),
            "{clip} reported: {stdout}"
        );
        assert_eq!(
            metrics(&root.join(clip)).len(),
            2,
            "{clip}: two updates of 128 samples"
        );
    }
    let alone = tmp.join("alone");
    let mut cmd = Command::new(TRAIN);
    cmd.args([
        "train",
        "--clips",
        clips[1],
        "--worlds",
        "2",
        "--samples",
        "256",
        "--out",
    ])
    .arg(&alone)
    .current_dir(repo())
    .env("RAYON_NUM_THREADS", "1");
    ok(cmd.output().unwrap(), "the high five alone");
    assert_eq!(metrics(&root.join(clips[1])), metrics(&alone));
    assert_eq!(weights(&root.join(clips[1])), weights(&alone));
}
