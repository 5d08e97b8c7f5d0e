//! The training config refuses unknown keys and out-of-range values, naming the field and the file.

use duet::policy::config::{Arch, RatioRule};
use duet::train_config::TrainConfig;

fn err(yaml: &str) -> String {
    TrainConfig::from_yaml_str(yaml, "cfg.yaml")
        .expect_err("must be refused")
        .to_string()
}

#[test]
fn unknown_key_is_refused_by_name() {
    let e = err("ppo:\n  gamm: 0.9\n");
    assert!(e.contains("cfg.yaml") && e.contains("gamm"), "{e}");
    let e = err("progresive:\n  max_experts: 4\n");
    assert!(e.contains("progresive"), "{e}");
}

#[test]
fn out_of_range_values_are_refused_by_field() {
    for (yaml, field) in [
        ("ppo:\n  clip: 1.5\n", "ppo.clip"),
        ("ppo:\n  learning_rate: .nan\n", "ppo.learning_rate"),
        ("ppo:\n  minibatch_size: 0\n", "ppo.minibatch_size"),
        ("ppo:\n  gamma: -0.1\n", "ppo.gamma"),
        ("network:\n  hidden: [0, 256]\n", "network.hidden[0]"),
        (
            "progressive:\n  adapter_loss_weight: -1\n",
            "progressive.adapter_loss_weight",
        ),
        ("checkpoint:\n  keep: 1\n", "checkpoint.keep"),
    ] {
        let e = err(yaml);
        assert!(e.contains(field) && e.contains("cfg.yaml"), "{yaml}: {e}");
    }
}

#[test]
fn bad_enum_value_is_refused_naming_the_value_and_choices() {
    let e = err("network:\n  arch: transformer\n");
    assert!(
        e.contains("transformer") && e.contains("progressive") && e.contains("network"),
        "{e}"
    );
}

#[test]
fn partial_file_keeps_defaults_and_reads_choices() {
    let cfg = TrainConfig::from_yaml_str(
        "network:\n  arch: progressive\nprogressive:\n  ratio_rule: paper_max\n",
        "cfg.yaml",
    )
    .unwrap();
    assert_eq!(cfg.network.arch, Arch::Progressive);
    assert_eq!(cfg.progressive.ratio_rule, RatioRule::PaperMax);
    assert_eq!(cfg.ppo, TrainConfig::default().ppo);
    assert_eq!(cfg.expert_slots(), 4);
}

/// Leaf paths (`task.worlds`) where two YAML trees differ.
fn differing_settings(
    a: &serde_yaml::Value,
    b: &serde_yaml::Value,
    at: &str,
    out: &mut Vec<String>,
) {
    match (a, b) {
        (serde_yaml::Value::Mapping(ma), serde_yaml::Value::Mapping(mb)) => {
            for (k, va) in ma {
                let key = k.as_str().unwrap_or_default();
                let path = if at.is_empty() {
                    key.to_string()
                } else {
                    format!("{at}.{key}")
                };
                differing_settings(
                    va,
                    mb.get(k).unwrap_or(&serde_yaml::Value::Null),
                    &path,
                    out,
                );
            }
        }
        _ if a != b => out.push(at.to_string()),
        _ => {}
    }
}

/// Each lever of docs/learning.md is params/train.yaml with the settings its file names changed and
/// nothing else, so its curve is compared with the baseline's on that lever alone.
#[test]
fn each_shipped_lever_changes_only_its_settings_of_the_baseline() {
    let as_tree = |path: &str| {
        let cfg = TrainConfig::from_file(std::path::Path::new(path)).unwrap();
        serde_yaml::to_value(&cfg).unwrap()
    };
    let baseline = as_tree("params/train.yaml");
    let levers: &[(&str, &[&str])] = &[
        ("params/levers/termination-any-body.yaml", &[]),
        (
            "params/levers/failure-starts.yaml",
            &["task.failure_start_share"],
        ),
        ("params/levers/update-16k.yaml", &["task.worlds"]),
        ("params/levers/epochs-6.yaml", &["ppo.epochs"]),
        // The stagnation lever won (2026-12-18): its file is now params/train.yaml's configuration.
        ("params/levers/stagnation-200.yaml", &[]),
        // The baseline as it was before both winners, so that the runs that trained from it still match.
        (
            "params/train-mean-termination.yaml",
            &[
                "progressive.stagnation_window",
                "task.termination_any_body_m",
            ],
        ),
    ];
    for (path, expected) in levers {
        let mut found = Vec::new();
        differing_settings(&baseline, &as_tree(path), "", &mut found);
        assert_eq!(&found, expected, "{path}");
    }
}
