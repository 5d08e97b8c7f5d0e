//! The trainer learns: on the point-mass tracking task (tests/common) the mean reward and the episode
//! survival rise well above those of the untrained policy within a short budget, for the MLP and the
//! progressive mixture (which activates a second expert on the way and keeps improving).

use std::sync::atomic::AtomicBool;

use candle_core::Device;
use duet::policy::config::Arch;
use duet::ppo::{Trainer, UpdateStats};
use duet::train_config::TrainConfig;

mod common;
use common::PointMass;

fn train(arch: Arch) -> Vec<UpdateStats> {
    let rows = 32;
    let mut cfg = TrainConfig::default();
    cfg.network.arch = arch;
    cfg.network.hidden = [64, 64];
    cfg.network.critic_hidden = [64, 64];
    cfg.progressive.gating_hidden = [32, 32];
    cfg.progressive.stagnation_window = 5;
    cfg.network.init_log_std = -0.5;
    cfg.network.actor_out_scale = 0.01;
    cfg.ppo.horizon = 32;
    cfg.ppo.minibatch_size = 256;
    cfg.ppo.epochs = 5;
    cfg.ppo.learning_rate = 1e-3;
    cfg.ppo.desired_kl = 0.0; // a fixed step size: the budget below was sized for it
    cfg.ppo.total_samples = (rows * 32 * 60) as u64;
    let mut trainer = Trainer::new(
        cfg.trainer(),
        cfg.policy_spec(6, 2, "pm", "pm"),
        &Device::Cpu,
    )
    .unwrap();
    let mut env = PointMass::new(rows);
    trainer.reset_env(&mut env).unwrap();
    let mut log = Vec::new();
    trainer
        .run(&mut env, None, &AtomicBool::new(false), &mut |s, _| {
            log.push(s.clone())
        })
        .unwrap();
    log
}

fn mean(xs: impl Iterator<Item = f64>) -> f64 {
    let v: Vec<f64> = xs.collect();
    v.iter().sum::<f64>() / v.len() as f64
}

#[test]
fn ppo_improves_tracking_on_the_point_mass_task() {
    for arch in [Arch::Mlp, Arch::Progressive] {
        let log = train(arch);
        let first = mean(log[..5].iter().map(|s| s.mean_reward));
        let last = mean(log[log.len() - 5..].iter().map(|s| s.mean_reward));
        let fails_first: usize = log[..5].iter().map(|s| s.terminated).sum();
        let fails_last: usize = log[log.len() - 5..].iter().map(|s| s.terminated).sum();
        eprintln!("{arch:?}: reward {first:.3} -> {last:.3}, failures {fails_first} -> {fails_last}, experts {}", log.last().unwrap().experts_in_use);
        assert!(last > first + 0.15, "{arch:?}: reward {first} -> {last}");
        assert!(
            fails_last * 2 < fails_first.max(1),
            "{arch:?}: failures {fails_first} -> {fails_last}"
        );
        assert!(log.iter().all(|s| s.skipped_minibatches == 0));
        if arch == Arch::Progressive {
            assert!(
                log.iter().any(|s| s.activated),
                "the stagnating reward activated an expert and training went on"
            );
        }
    }
}

/// The KL-adaptive step size (the default) brings an overshooting step size down to the KL target.
#[test]
fn adaptive_step_size_follows_the_kl_target() {
    let rows = 32;
    let mut cfg = TrainConfig::default();
    cfg.network.hidden = [64, 64];
    cfg.network.critic_hidden = [64, 64];
    cfg.network.init_log_std = -2.3; // narrow: a step moves the KL a lot
    cfg.ppo.minibatch_size = 256;
    cfg.ppo.learning_rate = 1e-2; // far too large: the schedule must bring it down
    cfg.ppo.total_samples = (rows * 32 * 40) as u64;
    assert!(cfg.ppo.desired_kl > 0.0, "adaptive is the default");
    cfg.ppo.desired_kl = 0.002;
    let mut trainer = Trainer::new(
        cfg.trainer(),
        cfg.policy_spec(6, 2, "pm", "pm"),
        &Device::Cpu,
    )
    .unwrap();
    let mut env = PointMass::new(rows);
    trainer.reset_env(&mut env).unwrap();
    let mut log: Vec<UpdateStats> = Vec::new();
    trainer
        .run(&mut env, None, &AtomicBool::new(false), &mut |s, _| {
            log.push(s.clone())
        })
        .unwrap();
    let first = &log[0];
    assert!(
        first.approx_kl > 2.0 * cfg.ppo.desired_kl,
        "step 1e-2 overshoots the KL target: {}",
        first.approx_kl
    );
    assert!(
        (first.learning_rate - 1e-2 / 1.5).abs() < 1e-12,
        "cut by 1.5 after the first update: {}",
        first.learning_rate
    );
    let late_kl = mean(log[log.len() - 10..].iter().map(|s| s.approx_kl));
    assert!(
        late_kl < 4.0 * cfg.ppo.desired_kl,
        "KL brought near the target: {late_kl}"
    );
    assert!(log.iter().all(|s| (1e-6..=1e-2).contains(&s.learning_rate)));
    eprintln!(
        "KL {:.4} -> {late_kl:.4}, step size {:.2e} -> {:.2e}",
        first.approx_kl,
        first.learning_rate,
        log.last().unwrap().learning_rate
    );
}
