//! The comparison's planning as a library (`duet::experiment::compare`), without training: which runs a
//! plan's studies need and in what order, a bad plan refused by field, and a finished run whose
//! configuration no longer matches the plan refused by name.

use std::path::PathBuf;

use duet::experiment::compare::{check_run_config, runs_of, Plan, Study};
use duet::train_config::TrainConfig;
use duet::Error;

fn tmp(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("duet-compare-plan-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Writes `text` as a plan file in a fresh folder and reads it back with its base configuration.
fn plan_from(name: &str, text: &str) -> (PathBuf, Plan, TrainConfig) {
    let path = tmp(name).join("plan.yaml");
    std::fs::write(&path, text).unwrap();
    let plan = Plan::from_file(&path).unwrap();
    let base = TrainConfig::from_file(&plan.config).unwrap();
    (path, plan, base)
}

fn plan_text(samples: u64, studies: &str) -> String {
    format!("config: params/train.yaml\ndata: data/manifest.yaml\nsamples: {samples}\nstudies: [{studies}]\nrobustness:\n  retrain: true\n  throw_masses: [3]\n  obs_noise: [0.3]\n  train_obs_noise: 0.3\n")
}

#[test]
fn the_studies_ask_for_each_run_once_the_method_first() {
    let (_, plan, base) = plan_from("runs", &plan_text(4096, "tracking, ablation, robustness"));
    let runs = runs_of(&plan, &base, &plan.studies);
    let names: Vec<&str> = runs.iter().map(|r| r.name.as_str()).collect();
    assert_eq!(
        names,
        [
            "progressive",
            "mlp",
            "pnn",
            "moe",
            "progressive-no-pss",
            "progressive-no-adapters",
            "progressive-no-adapter-loss",
            "progressive-throws",
            "progressive-noise",
            "mlp-throws",
            "mlp-noise",
            "pnn-throws",
            "pnn-noise",
            "moe-throws",
            "moe-noise",
        ]
    );
    assert!(
        runs.iter().all(|r| r.cfg.ppo.total_samples == 4096),
        "every run has the plan's budget"
    );
    let throws = runs.iter().find(|r| r.name == "mlp-throws").unwrap();
    assert_eq!(throws.cfg.task.throw_masses, vec![3.0]);
    assert!(
        !runs
            .iter()
            .find(|r| r.name == "progressive-no-adapters")
            .unwrap()
            .cfg
            .progressive
            .adapters
    );
    // One study named alone gives only its runs.
    assert_eq!(
        runs_of(&plan, &base, &[Study::Experts])
            .iter()
            .map(|r| r.name.clone())
            .collect::<Vec<_>>(),
        ["progressive"]
    );
}

#[test]
fn a_bad_plan_is_refused_by_field_and_a_changed_run_by_name() {
    let dir = tmp("bad");
    let path = dir.join("plan.yaml");
    std::fs::write(&path, plan_text(0, "tracking")).unwrap();
    match Plan::from_file(&path) {
        Err(Error::Invalid { file, field, .. }) => assert_eq!(
            (file, field),
            (path.display().to_string(), "samples".to_string())
        ),
        other => panic!("expected an Invalid error naming `samples`, got {other:?}"),
    }
    let err = "tracking, tables".parse::<Study>().unwrap_err().to_string();
    assert!(
        err.contains("--studies") && err.contains("tracking, tables"),
        "{err}"
    );

    std::fs::write(&path, plan_text(4096, "tracking")).unwrap();
    let plan = Plan::from_file(&path).unwrap();
    let base = TrainConfig::from_file(&plan.config).unwrap();
    let run = runs_of(&plan, &base, &plan.studies).remove(0);
    let run_dir = dir.join("runs").join(&run.name);
    std::fs::create_dir_all(&run_dir).unwrap();
    check_run_config(&run_dir, &run).expect("a run not started yet is accepted");
    std::fs::write(
        run_dir.join("config.yaml"),
        serde_yaml::to_string(&run.cfg).unwrap(),
    )
    .unwrap();
    check_run_config(&run_dir, &run).expect("the same configuration is accepted");
    let mut changed = run.clone();
    changed.cfg.ppo.total_samples = 8192;
    let err = check_run_config(&run_dir, &changed).unwrap_err();
    assert!(
        matches!(err, Error::Resume { .. }) && err.to_string().contains("run `progressive`"),
        "{err}"
    );
}

#[test]
fn seeds_give_each_run_once_per_seed_the_first_seed_first() {
    let (path, plan, base) = plan_from(
        "seeds",
        &plan_text(4096, "tracking").replace("studies:", "seeds: [7, 8]\nstudies:"),
    );
    let runs = runs_of(&plan, &base, &plan.studies);
    let names: Vec<&str> = runs.iter().map(|r| r.name.as_str()).collect();
    assert_eq!(
        names,
        [
            "progressive-seed7",
            "mlp-seed7",
            "pnn-seed7",
            "moe-seed7",
            "progressive-seed8",
            "mlp-seed8",
            "pnn-seed8",
            "moe-seed8"
        ]
    );
    assert_eq!(
        runs.iter().map(|r| r.cfg.seed).collect::<Vec<_>>(),
        [7, 7, 7, 7, 8, 8, 8, 8]
    );
    std::fs::write(
        &path,
        plan_text(4096, "tracking").replace("studies:", "seeds: [7, 7]\nstudies:"),
    )
    .unwrap();
    match Plan::from_file(&path) {
        Err(Error::Invalid { field, .. }) => assert_eq!(field, "seeds"),
        other => panic!("expected an Invalid error naming `seeds`, got {other:?}"),
    }
}
