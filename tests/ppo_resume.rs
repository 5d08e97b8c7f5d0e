//! Checkpoints: an interrupted run resumed from its checkpoint ends with the same parameters as an
//! uninterrupted one, and a cut-off checkpoint is refused with an error while the previous one is used.
//!
//! The environment is the point-mass tracking task of `common/` (a real task, small enough that PPO
//! runs in milliseconds per update; see its doc comment for why not the humanoid).

use std::path::Path;
use std::sync::atomic::AtomicBool;

use candle_core::Device;
use duet::policy::config::Arch;
use duet::policy::PolicySpec;
use duet::ppo::Trainer;
use duet::train_config::TrainConfig;

mod common;
use common::PointMass;

const ROWS: usize = 4;

fn config(arch: Arch, updates: u64) -> TrainConfig {
    let mut cfg = TrainConfig::default();
    cfg.seed = 5;
    cfg.network.arch = arch;
    cfg.network.hidden = [16, 16];
    cfg.network.critic_hidden = [16, 16];
    cfg.progressive.gating_hidden = [8, 8];
    cfg.progressive.max_experts = 3;
    // Small windows so that the run activates experts (and the resume must carry that too).
    cfg.progressive.stagnation_window = 1;
    cfg.progressive.stagnation_threshold = 1.0;
    cfg.pnn.columns = 2;
    // The composer stage starts within the run (after 160 of 192 samples), so the resume crosses it.
    cfg.pnn.composer = true;
    cfg.pnn.composer_hidden = [8, 8];
    cfg.ppo.horizon = 8;
    cfg.ppo.minibatch_size = 16;
    cfg.ppo.epochs = 2;
    cfg.ppo.learning_rate = 1e-3;
    cfg.ppo.total_samples = (ROWS * 8) as u64 * updates;
    cfg.checkpoint.every_updates = 2;
    cfg.checkpoint.keep = 2;
    cfg
}

fn spec(cfg: &TrainConfig) -> PolicySpec {
    cfg.policy_spec(6, 2, "point-mass", "point-mass-v1")
}

/// Trains from scratch for `updates` updates, checkpointing into `dir`.
fn fresh_run(arch: Arch, updates: u64, dir: &Path) -> (Trainer, PointMass) {
    let cfg = config(arch, updates);
    let mut trainer = Trainer::new(cfg.trainer(), spec(&cfg), &Device::Cpu).unwrap();
    let mut env = PointMass::new(ROWS);
    trainer.reset_env(&mut env).unwrap();
    trainer
        .run(&mut env, Some(dir), &AtomicBool::new(false), &mut |_, _| {})
        .unwrap();
    (trainer, env)
}

/// The same run killed right after update `die_after` (a panic out of the progress callback, as
/// abrupt as a killed process: no final checkpoint).
fn killed_run(arch: Arch, updates: u64, die_after: u64, dir: &Path) {
    let cfg = config(arch, updates);
    let mut trainer = Trainer::new(cfg.trainer(), spec(&cfg), &Device::Cpu).unwrap();
    let mut env = PointMass::new(ROWS);
    trainer.reset_env(&mut env).unwrap();
    let died = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| {
        trainer
            .run(&mut env, Some(dir), &AtomicBool::new(false), &mut |s, _| {
                if s.update == die_after {
                    panic!("simulated kill after update {die_after}");
                }
            })
            .unwrap();
    }));
    assert!(died.is_err());
}

fn params(t: &Trainer) -> Vec<(String, Vec<f64>)> {
    t.policy
        .named_tensors()
        .unwrap()
        .into_iter()
        .map(|(k, v)| {
            (
                k,
                v.to_dtype(candle_core::DType::F64)
                    .unwrap()
                    .flatten_all()
                    .unwrap()
                    .to_vec1()
                    .unwrap(),
            )
        })
        .collect()
}

#[test]
fn resumed_run_ends_with_the_parameters_of_the_uninterrupted_run() {
    for arch in [Arch::Mlp, Arch::Progressive, Arch::Pnn] {
        let tmp = std::env::temp_dir().join(format!(
            "duet-resume-{}-{}",
            arch.name(),
            std::process::id()
        ));
        let (full_dir, cut_dir) = (tmp.join("full"), tmp.join("cut"));
        let _ = std::fs::remove_dir_all(&tmp);

        let (full, full_env) = fresh_run(arch, 6, &full_dir);

        // The interrupted run dies after update 3: its last checkpoint is from update 2.
        killed_run(arch, 6, 3, &cut_dir);
        let cfg = config(arch, 6);
        let mut env = PointMass::new(ROWS);
        let resumed = Trainer::resume(&cut_dir, &cfg.trainer(), &Device::Cpu, &mut env).unwrap();
        assert!(resumed.refused.is_empty());
        assert!(
            resumed.path.ends_with("ckpt-00000002.safetensors"),
            "{}",
            resumed.path.display()
        );
        let mut trainer = resumed.trainer;
        assert_eq!(trainer.progress.updates, 2);
        trainer
            .run(
                &mut env,
                Some(&cut_dir),
                &AtomicBool::new(false),
                &mut |_, _| {},
            )
            .unwrap();

        assert_eq!(trainer.progress, full.progress, "{arch:?}");
        assert_eq!(
            env.episodes, full_env.episodes,
            "{arch:?}: environment state carried over"
        );
        let (a, b) = (params(&full), params(&trainer));
        assert_eq!(a.len(), b.len());
        for ((na, va), (nb, vb)) in a.iter().zip(&b) {
            assert_eq!(na, nb);
            assert!(va == vb, "{arch:?}: parameter {na} differs after resume");
        }
        // The comparison is not vacuous: training moved the parameters away from their initial values.
        let init = Trainer::new(cfg.trainer(), spec(&cfg), &Device::Cpu).unwrap();
        assert!(params(&init) != a, "{arch:?}: training changed nothing");
        if arch != Arch::Mlp {
            assert!(
                full.policy.spec.experts_in_use > 1,
                "{arch:?}: the run activated experts"
            );
        }
        if arch == Arch::Pnn {
            assert!(
                full.policy.spec.composing && trainer.policy.spec.composing,
                "the PNN run reached its composer stage"
            );
            assert_eq!(full.progress.stage, 2);
        }
        let _ = std::fs::remove_dir_all(&tmp);
    }
}

#[test]
fn truncated_checkpoint_is_refused_and_the_previous_one_is_used() {
    let dir = std::env::temp_dir().join(format!("duet-truncated-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    fresh_run(Arch::Progressive, 6, &dir);
    let newest = dir.join("ckpt-00000006.safetensors");
    let previous = dir.join("ckpt-00000004.safetensors");
    assert!(newest.exists() && previous.exists());
    let len = std::fs::metadata(&newest).unwrap().len();
    std::fs::OpenOptions::new()
        .write(true)
        .open(&newest)
        .unwrap()
        .set_len(len / 2)
        .unwrap();

    let err = Trainer::load_checkpoint(
        &newest,
        &config(Arch::Progressive, 6).trainer(),
        &Device::Cpu,
    )
    .err()
    .expect("cut-off file refused");
    assert!(
        err.to_string().contains("ckpt-00000006.safetensors"),
        "{err}"
    );

    let mut env = PointMass::new(ROWS);
    let resumed = Trainer::resume(
        &dir,
        &config(Arch::Progressive, 8).trainer(),
        &Device::Cpu,
        &mut env,
    )
    .unwrap();
    assert_eq!(resumed.path, previous);
    assert_eq!(resumed.trainer.progress.updates, 4);
    assert_eq!(resumed.refused.len(), 1);
    assert!(
        resumed.refused[0]
            .to_string()
            .contains("ckpt-00000006.safetensors"),
        "{}",
        resumed.refused[0]
    );

    // With every checkpoint damaged, resuming fails and names them.
    std::fs::OpenOptions::new()
        .write(true)
        .open(&previous)
        .unwrap()
        .set_len(100)
        .unwrap();
    let err = Trainer::resume(
        &dir,
        &config(Arch::Progressive, 8).trainer(),
        &Device::Cpu,
        &mut PointMass::new(ROWS),
    )
    .err()
    .expect("nothing usable");
    assert!(
        err.to_string().contains("ckpt-00000004.safetensors")
            && err.to_string().contains("ckpt-00000006.safetensors"),
        "{err}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn checkpoint_with_a_different_network_is_refused_naming_the_section() {
    let dir = std::env::temp_dir().join(format!("duet-mismatch-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    fresh_run(Arch::Mlp, 2, &dir);
    let mut cfg = config(Arch::Mlp, 4);
    cfg.network.hidden = [32, 16];
    let err = Trainer::resume(
        &dir,
        &cfg.trainer(),
        &Device::Cpu,
        &mut PointMass::new(ROWS),
    )
    .err()
    .expect("refused");
    assert!(err.to_string().contains("network"), "{err}");
    let _ = std::fs::remove_dir_all(&dir);
}
