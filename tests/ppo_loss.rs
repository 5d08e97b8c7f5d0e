//! The PPO loss decreases when the update is applied repeatedly to one fixed batch.

use candle_core::{Device, Tensor};
use duet::policy::config::Arch;
use duet::policy::{layers::Grad, Policy};
use duet::ppo::adam::{clip_factor, Adam};
use duet::ppo::{gaussian_log_prob, loss, LossWeights, Minibatch};
use duet::train_config::TrainConfig;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn fixed_batch(policy: &Policy, n: usize, rng: &mut ChaCha8Rng) -> Minibatch {
    let dev = Device::Cpu;
    let (o, a) = (policy.spec.obs_dim, policy.spec.act_dim);
    let obs = Tensor::from_vec(
        (0..n * o).map(|_| rng.random_range(-1.0f32..1.0)).collect(),
        (n, o),
        &dev,
    )
    .unwrap();
    let route = Tensor::ones((n, 1), candle_core::DType::F32, &dev).unwrap();
    let mean = policy.mean(&obs, &route, Grad::Frozen).unwrap();
    let actions = (&mean
        + Tensor::from_vec(
            (0..n * a).map(|_| rng.random_range(-0.3f32..0.3)).collect(),
            (n, a),
            &dev,
        )
        .unwrap())
    .unwrap();
    let old_logp = gaussian_log_prob(&actions, &mean, &policy.log_std(Grad::Frozen)).unwrap();
    let advantages = Tensor::from_vec(
        (0..n).map(|_| rng.random_range(-1.0f32..1.0)).collect(),
        n,
        &dev,
    )
    .unwrap();
    let returns = Tensor::from_vec(
        (0..n).map(|_| rng.random_range(0.0f32..3.0)).collect(),
        n,
        &dev,
    )
    .unwrap();
    Minibatch {
        obs,
        actions,
        old_logp,
        advantages,
        returns,
        route,
        old_values: None,
    }
}

#[test]
fn ppo_loss_decreases_on_a_fixed_batch() {
    for arch in [Arch::Mlp, Arch::Moe, Arch::Progressive] {
        let mut cfg = TrainConfig::default();
        cfg.network.arch = arch;
        cfg.network.hidden = [32, 32];
        cfg.network.critic_hidden = [32, 32];
        cfg.moe.gate_hidden = [16, 16];
        cfg.progressive.gating_hidden = [16, 16];
        let mut policy = Policy::new(cfg.policy_spec(8, 3, "h", "o"), 7, &Device::Cpu).unwrap();
        if arch == Arch::Progressive {
            assert!(
                policy.activate_next_expert().unwrap(),
                "train a residual expert with its adapter loss"
            );
        }
        let mut rng = ChaCha8Rng::seed_from_u64(11);
        let mb = fixed_batch(&policy, 256, &mut rng);
        let w = LossWeights {
            clip: 0.2,
            value_clip: 0.0,
            value: 1.0,
            entropy: 0.0,
            adapter: 0.03,
        };
        let mut adam = Adam::new(0.9, 0.999, 1e-8);
        let first = loss(&policy, &mb, w).unwrap();
        let first_total = first.total.to_scalar::<f32>().unwrap();
        let groups = policy.trainable_groups();
        for _ in 0..60 {
            let l = loss(&policy, &mb, w).unwrap();
            let grads = l.total.backward().unwrap();
            for g in &groups {
                let (_, factor) = clip_factor(g, &grads, 1.0).unwrap();
                adam.step(g, &grads, 3e-3, factor).unwrap();
            }
        }
        let last = loss(&policy, &mb, w).unwrap();
        let last_total = last.total.to_scalar::<f32>().unwrap();
        assert!(
            last_total < first_total - 0.1,
            "{arch:?}: total {first_total} -> {last_total}"
        );
        assert!(
            last.policy < first.policy - 0.01,
            "{arch:?}: surrogate {} -> {}",
            first.policy,
            last.policy
        );
        assert!(
            last.value < 0.5 * first.value,
            "{arch:?}: value {} -> {}",
            first.value,
            last.value
        );
    }
}

/// The clipped value loss: equal to the plain one while the critic has not moved from the rollout's
/// values; the larger error of the clipped prediction once it has moved further than the clip.
#[test]
fn value_loss_is_clipped_around_the_rollout_values() {
    let cfg = TrainConfig {
        network: duet::policy::config::NetworkConfig {
            hidden: [16, 16],
            critic_hidden: [16, 16],
            ..Default::default()
        },
        ..Default::default()
    };
    let policy = Policy::new(cfg.policy_spec(8, 3, "h", "o"), 3, &Device::Cpu).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    let mut mb = fixed_batch(&policy, 64, &mut rng);
    let w = LossWeights {
        clip: 0.2,
        value_clip: 1.0,
        value: 1.0,
        entropy: 0.0,
        adapter: 0.0,
    };
    let plain = loss(
        &policy,
        &mb,
        LossWeights {
            value_clip: 0.0,
            ..w
        },
    )
    .unwrap()
    .value;
    let v: Vec<f32> = policy
        .value(&mb.obs, Grad::Frozen)
        .unwrap()
        .to_vec1()
        .unwrap();
    let ret: Vec<f32> = mb.returns.to_vec1().unwrap();

    mb.old_values = Some(Tensor::from_slice(&v, v.len(), &Device::Cpu).unwrap());
    let same = loss(&policy, &mb, w).unwrap().value;
    assert!(
        (same - plain).abs() < 1e-6 * plain.max(1.0),
        "unmoved critic: {same} vs {plain}"
    );

    // Rollout values 3 above the current ones: the clipped prediction is old - 1 = v + 2.
    let old: Vec<f32> = v.iter().map(|x| x + 3.0).collect();
    mb.old_values = Some(Tensor::from_slice(&old, old.len(), &Device::Cpu).unwrap());
    let clipped = loss(&policy, &mb, w).unwrap().value;
    let expected = v
        .iter()
        .zip(&ret)
        .map(|(v, r)| ((v - r).powi(2)).max((v + 2.0 - r).powi(2)) as f64)
        .sum::<f64>()
        / v.len() as f64;
    assert!(
        (clipped - expected).abs() < 1e-4 * expected.max(1.0),
        "{clipped} vs {expected}"
    );
    assert!(clipped >= plain - 1e-9);
}
