//! `train --init-policy` (`duet::experiment::train::start_from_policy`): PPO after distillation. The
//! shipped progressive student, loaded into a fresh trainer, acts exactly as it does (its expert frozen,
//! the next one started by copy-and-zero); critic-only warm-up updates leave every actor weight as it
//! was and move the critic; a config whose networks differ from the policy's is refused by setting.

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;
use std::sync::Arc;

use candle_core::Device;
use duet::collective::Single;
use duet::experiment::train::{start_from_policy, train, TrainRequest};
use duet::experiment::Notes;
use duet::humanoid::{Humanoid, NUM_DOFS};
use duet::policy::Policy;
use duet::ppo::Trainer;
use duet::task::{ObsLayout, OBS_DIM};
use duet::train_config::TrainConfig;
use duet::Error;

fn repo() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn student() -> PathBuf {
    repo().join("policies/progressive")
}

/// params/train.yaml for a progressive run, with `edit` applied to its text, written to a temp file.
fn config(name: &str, edit: impl Fn(String) -> String) -> PathBuf {
    let text = std::fs::read_to_string(repo().join("params/train.yaml")).unwrap();
    let arch = "  arch: mlp ";
    assert!(text.contains(arch));
    let path = std::env::temp_dir().join(format!(
        "duet_init_policy_{name}_{}.yaml",
        std::process::id()
    ));
    std::fs::write(&path, edit(text.replace(arch, "  arch: progressive "))).unwrap();
    path
}

fn fresh_trainer(config: &Path) -> Trainer {
    let cfg = TrainConfig::from_file(config).unwrap();
    let spec = cfg.policy_spec(
        OBS_DIM,
        NUM_DOFS,
        &Humanoid::default_description().hash(),
        &ObsLayout::hash(),
    );
    Trainer::new(cfg.trainer(), spec, &Device::Cpu).unwrap()
}

fn tensors(policy: &Policy) -> HashMap<String, Vec<f32>> {
    policy
        .named_tensors()
        .unwrap()
        .into_iter()
        .filter(|(name, _)| !name.starts_with("obs_norm"))
        .map(|(name, t)| (name, t.flatten_all().unwrap().to_vec1::<f32>().unwrap()))
        .collect()
}

#[test]
fn a_run_from_the_student_acts_as_the_student_and_trains_a_new_expert() {
    let init = Policy::load_dir(
        &student(),
        &Humanoid::default_description().hash(),
        &ObsLayout::hash(),
        &Device::Cpu,
    )
    .unwrap();
    assert_eq!(
        init.spec.experts_in_use, 1,
        "the shipped student has one expert"
    );
    let mut trainer = fresh_trainer(&config("acts", |t| t));
    let said = start_from_policy(
        &mut trainer,
        &student(),
        &Humanoid::default_description().hash(),
    )
    .unwrap();
    assert!(said.contains("training expert 2"), "{said}");
    assert_eq!(trainer.policy.spec.experts_in_use, 2);
    let trained: Vec<String> = trainer.policy.trainable_groups()[0]
        .iter()
        .map(|(n, _)| n.clone())
        .collect();
    assert!(
        trained.iter().all(|n| !n.starts_with("actor.experts.0.")),
        "the student's expert must stay frozen: {trained:?}"
    );
    assert!(
        trained.iter().any(|n| n.starts_with("actor.experts.1.")),
        "{trained:?}"
    );

    // Observations around the student's own normaliser statistics, 16 rows of a fixed pseudo-random draw.
    let mut state = 12345u64;
    let mut uniform = || {
        state = state
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((state >> 40) as f64 / (1u64 << 24) as f64) * 2.0 - 1.0
    };
    let rows = 16;
    let obs: Vec<f32> = (0..rows * OBS_DIM)
        .map(|i| {
            let d = i % OBS_DIM;
            (init.normalizer.mean[d] + init.normalizer.var[d].sqrt() * 1.5 * uniform()) as f32
        })
        .collect();
    let (theirs, ours) = (init.act(&obs).unwrap(), trainer.policy.act(&obs).unwrap());
    assert_eq!(theirs.len(), rows * NUM_DOFS);
    let worst = theirs
        .iter()
        .zip(&ours)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0f32, f32::max);
    assert!(
        worst < 1e-6,
        "the new expert must start as copy-and-zero: actions differ by {worst}"
    );
    assert!(
        theirs.iter().any(|a| a.abs() > 1e-3),
        "the student's actions are not all zero"
    );
}

#[test]
fn critic_warm_up_moves_the_critic_and_no_actor_weight() {
    let cfg = config("warmup", |t| {
        t.replace("critic_warmup_updates: 0 ", "critic_warmup_updates: 5 ")
    });
    let mut before = fresh_trainer(&cfg);
    start_from_policy(
        &mut before,
        &student(),
        &Humanoid::default_description().hash(),
    )
    .unwrap();
    let before = tensors(&before.policy);

    let out = std::env::temp_dir().join(format!("duet_init_policy_run_{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&out);
    let req = TrainRequest {
        config: cfg,
        data: repo().join("data/manifest.yaml"),
        split: "train".into(),
        clips: Some(vec!["cmu_18_01_19_01_handshake".into()]),
        out: out.clone(),
        resume: false,
        init_policy: Some(student()),
        // 2 worlds x 2 characters x 32 steps: 128 samples per update, 3 updates, all within the warm-up.
        samples: Some(384),
        arch: None,
        worlds: Some(2),
        sim: None,
        device: "cpu".into(),
    };
    let o = train(
        &req,
        &Arc::new(AtomicBool::new(false)),
        Arc::new(Single),
        &mut Notes,
    )
    .unwrap();
    assert_eq!(o.updates, 3);
    let after = Policy::load_dir(
        &out.join("policy"),
        &Humanoid::default_description().hash(),
        &ObsLayout::hash(),
        &Device::Cpu,
    )
    .unwrap();
    assert_eq!(after.spec.experts_in_use, 2);
    let after = tensors(&after);
    let (mut actor, mut critic_moved) = (0, false);
    for (name, values) in &before {
        if name.starts_with("actor.") {
            assert!(
                &after[name] == values,
                "{name} moved during the critic warm-up"
            );
            actor += 1;
        } else if name.starts_with("critic.") {
            critic_moved |= &after[name] != values;
        }
    }
    assert!(
        actor > 0 && critic_moved,
        "{actor} actor tensors compared; critic moved: {critic_moved}"
    );
    let record = std::fs::read_to_string(out.join("policy/run.yaml")).unwrap();
    assert!(
        record.contains("init_policy:") && record.contains("policies/progressive"),
        "run.yaml names where the run started"
    );
    std::fs::remove_dir_all(&out).ok();
}

#[test]
fn a_config_with_other_networks_is_refused_by_setting() {
    let cfg = config("narrow", |t| {
        t.replacen("hidden: [256, 256]", "hidden: [128, 128]", 1)
    });
    let mut trainer = fresh_trainer(&cfg);
    let err = start_from_policy(
        &mut trainer,
        &student(),
        &Humanoid::default_description().hash(),
    )
    .unwrap_err();
    match &err {
        Error::Invalid { file, field, msg } => {
            assert!(file.ends_with("policies/progressive/policy.yaml"), "{file}");
            assert_eq!(field, "network.hidden");
            assert!(
                msg.contains("[256, 256]") && msg.contains("[128, 128]"),
                "{msg}"
            );
        }
        other => panic!("expected Error::Invalid, got {other}"),
    }
}
