//! The progressive mixture of experts, each part tested for the property that defines it
//! (docs/design.md section 6). Expected numbers are computed by hand in the comments.

use candle_core::{DType, Device, Tensor};
use duet::policy::config::{Arch, RatioRule};
use duet::policy::experts::{route_lowest, routed_fraction, stagnated, Gating};
use duet::policy::{layers::Grad, Policy};
use duet::ppo::{gaussian_log_prob, loss, LossWeights, Minibatch};
use duet::train_config::TrainConfig;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

const OBS: usize = 10;
const ACT: usize = 4;

fn policy(arch: Arch, seed: u64) -> Policy {
    let mut cfg = TrainConfig::default();
    cfg.network.arch = arch;
    cfg.network.hidden = [16, 12];
    cfg.network.critic_hidden = [8, 8];
    cfg.progressive.gating_hidden = [8, 8];
    cfg.moe.gate_hidden = [8, 8];
    Policy::new(
        cfg.policy_spec(OBS, ACT, "humanoid-h", "layout-h"),
        seed,
        &Device::Cpu,
    )
    .unwrap()
}

fn random(shape: (usize, usize), rng: &mut ChaCha8Rng) -> Tensor {
    Tensor::from_vec(
        (0..shape.0 * shape.1)
            .map(|_| rng.random_range(-2.0f32..2.0))
            .collect(),
        shape,
        &Device::Cpu,
    )
    .unwrap()
}

fn values(t: &Tensor) -> Vec<f32> {
    t.flatten_all().unwrap().to_vec1().unwrap()
}

/// Gives every parameter of expert `k` (and its adapters) random values, as training would.
fn perturb_expert(p: &Policy, k: usize, rng: &mut ChaCha8Rng) {
    for (name, t) in p.named_tensors().unwrap() {
        if name.starts_with(&format!("actor.experts.{k}.")) {
            let v = p.var(&name).unwrap();
            let dims = t.dims().to_vec();
            let n: usize = dims.iter().product();
            let r = Tensor::from_vec(
                (0..n).map(|_| rng.random_range(-0.5f32..0.5)).collect(),
                dims,
                &Device::Cpu,
            )
            .unwrap();
            v.set(&r).unwrap();
        }
    }
}

#[test]
fn activation_leaves_the_action_unchanged_for_every_input() {
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let mut p = policy(Arch::Progressive, 3);
    p.update_normalizer(&values(&random((50, OBS), &mut rng)))
        .unwrap();
    let x = p.normalize(&random((200, OBS), &mut rng)).unwrap();
    let all = Tensor::ones((200, 1), DType::F32, &Device::Cpu).unwrap();
    for k in 1..4 {
        // Expert k-1 has been trained: its last layer and adapters are no longer zero.
        perturb_expert(&p, k - 1, &mut rng);
        let before = values(&p.mean(&x, &all, Grad::Frozen).unwrap());
        assert!(before.iter().any(|v| v.abs() > 1e-3));
        assert!(p.activate_next_expert().unwrap());
        assert_eq!(p.active(), k);
        // Whether or not a row is routed to the new expert, its action is what it was.
        let mask: Vec<f32> = (0..200).map(|_| rng.random_range(0..2) as f32).collect();
        for route in [
            all.clone(),
            all.zeros_like().unwrap(),
            Tensor::from_vec(mask, (200, 1), &Device::Cpu).unwrap(),
        ] {
            assert_eq!(
                values(&p.mean(&x, &route, Grad::Frozen).unwrap()),
                before,
                "expert {k}"
            );
        }
        // The new expert's log sigma starts at its predecessor's: the Gaussian is unchanged too.
        assert_eq!(
            values(&p.var(&format!("actor.log_std.{k}")).unwrap()),
            values(&p.var(&format!("actor.log_std.{}", k - 1)).unwrap())
        );
    }
    assert!(!p.activate_next_expert().unwrap(), "at most max_experts");
}

/// The gradients of the full PPO loss on one random minibatch of `obs` with `route`: actions near the
/// policy's mean, old log-probabilities a little lower, random advantages.
fn loss_gradients(
    p: &Policy,
    obs: Tensor,
    route: Tensor,
    rng: &mut ChaCha8Rng,
) -> candle_core::backprop::GradStore {
    let n = obs.dim(0).unwrap();
    let mean = p.mean(&obs, &route, Grad::Frozen).unwrap();
    let actions = (&mean + random((n, ACT), rng)).unwrap();
    let old_logp =
        (gaussian_log_prob(&actions, &mean, &p.log_std(Grad::Frozen)).unwrap() - 0.1).unwrap();
    let mb = Minibatch {
        obs,
        actions,
        old_logp,
        advantages: Tensor::from_vec(
            (0..n).map(|_| rng.random_range(-1.0f32..1.0)).collect(),
            n,
            &Device::Cpu,
        )
        .unwrap(),
        returns: Tensor::zeros(n, DType::F32, &Device::Cpu).unwrap(),
        route,
        old_values: None,
    };
    let l = loss(
        p,
        &mb,
        LossWeights {
            clip: 0.2,
            value_clip: 0.0,
            value: 1.0,
            entropy: 0.01,
            adapter: 0.03,
        },
    )
    .unwrap();
    l.total.backward().unwrap()
}

#[test]
fn frozen_experts_and_their_log_sigmas_get_zero_gradient() {
    let mut rng = ChaCha8Rng::seed_from_u64(2);
    let mut p = policy(Arch::Progressive, 4);
    perturb_expert(&p, 0, &mut rng);
    p.activate_next_expert().unwrap();
    perturb_expert(&p, 1, &mut rng);
    p.activate_next_expert().unwrap();
    let n = 64;
    let obs = random((n, OBS), &mut rng);
    let route = Tensor::from_vec(
        (0..n).map(|i| (i % 2) as f32).collect(),
        (n, 1),
        &Device::Cpu,
    )
    .unwrap();
    let grads = loss_gradients(&p, obs, route, &mut rng);
    let mut frozen = 0;
    let mut trained_nonzero = 0;
    for (name, _) in p.named_tensors().unwrap() {
        let Some(var) = p.var(&name) else { continue };
        let g = grads
            .get(var.as_tensor())
            .map(|g| values(g).iter().map(|x| x.abs()).sum::<f32>())
            .unwrap_or(0.0);
        let is_frozen = [
            "actor.experts.0.",
            "actor.experts.1.",
            "actor.log_std.0",
            "actor.log_std.1",
        ]
        .iter()
        .any(|p| name.starts_with(p));
        if is_frozen {
            frozen += 1;
            assert_eq!(g, 0.0, "frozen parameter {name} got gradient {g}");
        }
        if (name.starts_with("actor.experts.2.") || name == "actor.log_std.2") && g > 0.0 {
            trained_nonzero += 1;
        }
    }
    assert!(frozen >= 2 * 6 + 2, "checked {frozen} frozen tensors");
    // The active expert's last layer, its adapters into the last layer and its log sigma do learn.
    for name in [
        "actor.experts.2.l2.weight",
        "actor.experts.2.adapters.1.0.weight",
        "actor.log_std.2",
    ] {
        let g = grads
            .get(p.var(name).unwrap().as_tensor())
            .map(|g| values(g).iter().map(|x| x.abs()).sum::<f32>())
            .unwrap_or(0.0);
        assert!(g > 0.0, "{name} must get a gradient");
    }
    assert!(trained_nonzero >= 3);
    // The trained set handed to the optimiser holds none of the frozen parameters.
    for (name, _) in &p.trainable_groups()[0] {
        assert!(
            name.starts_with("actor.experts.2.") || name == "actor.log_std.2",
            "{name} is trained"
        );
    }
}

#[test]
fn routed_fraction_follows_the_ratio_formula() {
    // Predicted rewards of the earlier experts per sample, and of the new one.
    let prev = [0.9f32, 0.2, 0.5, 0.7, 0.1, 0.8, 0.3, 0.6, 0.4, 1.0]; // mean 0.55
    let new_mean = 0.33; // beta = min(1, 0.33 / 0.55) = 0.6 -> 6 of 10 samples
    let beta = routed_fraction(new_mean, 0.55, RatioRule::Min);
    assert!((beta - 0.6).abs() < 1e-12);
    let mask = route_lowest(&prev, beta);
    // The six lowest predictions: 0.1, 0.2, 0.3, 0.4, 0.5, 0.6 at indices 4, 1, 6, 8, 2, 7.
    assert_eq!(mask, vec![0.0, 1.0, 1.0, 0.0, 1.0, 0.0, 1.0, 1.0, 1.0, 0.0]);
    assert_eq!(
        routed_fraction(0.7, 0.55, RatioRule::Min),
        1.0,
        "capped at 1"
    );
    assert_eq!(
        routed_fraction(0.33, 0.55, RatioRule::PaperMax),
        1.0,
        "the printed max(1, .) routes all"
    );

    // Through the policy: a gating network with zero last-layer weights predicts sigmoid(bias) everywhere.
    let mut p = policy(Arch::Progressive, 5);
    p.activate_next_expert().unwrap();
    let gw = p.var("gating.l2.weight").unwrap();
    gw.set(&gw.zeros_like().unwrap()).unwrap();
    p.var("gating.l2.bias")
        .unwrap()
        .set(&Tensor::new(&[0.5f32, -0.5, 0.0, 0.0], &Device::Cpu).unwrap())
        .unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(6);
    let route = p.route(&random((100, OBS), &mut rng)).unwrap();
    // beta = sigmoid(-0.5) / sigmoid(0.5) = 0.37754 / 0.62246 = 0.60653 -> round(60.65) = 61 samples.
    assert!((route.beta - 0.606530).abs() < 1e-5, "{}", route.beta);
    assert_eq!(route.mask.iter().filter(|&&m| m == 1.0).count(), 61);
    assert!((route.predicted_active.unwrap() - 0.377541).abs() < 1e-5);
}

#[test]
fn gating_loss_matches_hand_computed_value() {
    let dev = Device::Cpu;
    let pred = Tensor::new(&[[0.5f32, 0.2], [0.9, 0.4], [0.3, 0.7]], &dev).unwrap();
    let reward = Tensor::new(&[1.0f32, 0.5, 0.1], &dev).unwrap();
    let chain = Tensor::new(&[[1.0f32, 0.0], [0.0, 1.0], [1.0, 0.0]], &dev).unwrap();
    // Expert 0 served samples 0 and 2: ((1 - 0.5)^2 + (0.1 - 0.3)^2) / 2 = 0.145.
    // Expert 1 served sample 1: (0.5 - 0.4)^2 = 0.01. L = sqrt(0.155) = 0.3937004.
    let l = Gating::loss(&pred, &reward, &chain)
        .unwrap()
        .to_scalar::<f32>()
        .unwrap();
    assert!((l - 0.393_700_4).abs() < 1e-6, "{l}");
}

#[test]
fn adapter_loss_matches_hand_computed_value() {
    let mut cfg = TrainConfig::default();
    cfg.network.arch = Arch::Progressive;
    cfg.network.hidden = [2, 2];
    cfg.network.critic_hidden = [2, 2];
    cfg.progressive.gating_hidden = [2, 2];
    let mut p = Policy::new(cfg.policy_spec(2, 1, "h", "o"), 1, &Device::Cpu).unwrap();
    assert!(
        p.adapter_loss().unwrap().is_none(),
        "expert 0 has no adapters"
    );
    p.activate_next_expert().unwrap();
    let set = |name: &str, v: &[f32], shape: (usize, usize)| {
        p.var(name)
            .unwrap()
            .set(&Tensor::from_slice(v, shape, &Device::Cpu).unwrap())
            .unwrap();
    };
    set(
        "actor.experts.1.adapters.0.0.weight",
        &[1.0, 0.0, 0.0, 1.0],
        (2, 2),
    ); // ||A|| = sqrt(2)
    set(
        "actor.experts.1.adapters.1.0.weight",
        &[3.0, 4.0, 0.0, 0.0],
        (2, 2),
    ); // ||A|| = 5
    set("actor.experts.1.l0.weight", &[1.0, 1.0, 1.0, 1.0], (2, 2)); // squared norm 4
    set("actor.experts.1.l1.weight", &[2.0, 0.0, 0.0, 0.0], (2, 2)); // squared norm 4
    set("actor.experts.1.l2.weight", &[0.0, 0.0], (2, 1)); // ||theta_1|| = sqrt(8)
                                                           // u = (sqrt 2 + 5) / (sqrt 2 + 5 + sqrt 8) = 0.6939806, L = -ln(u + 1e-6) = 0.3653098.
    let l = p
        .adapter_loss()
        .unwrap()
        .unwrap()
        .to_scalar::<f32>()
        .unwrap();
    assert!((l - 0.365_309_8).abs() < 1e-6, "{l}");
}

#[test]
fn activation_fires_on_stagnating_rewards_and_not_on_rising_ones() {
    let (window, threshold) = (10, 0.005);
    let rising: Vec<f64> = (0..60).map(|i| 0.2 + 0.01 * i as f64).collect();
    for n in 0..=rising.len() {
        assert!(
            !stagnated(&rising[..n], window, threshold),
            "rising, {n} updates"
        );
    }
    // Rises for 30 updates, then a plateau with +-0.002 noise.
    let plateau: Vec<f64> = (0..60)
        .map(|i| 0.2 + 0.01 * (i.min(30) as f64) + if i % 2 == 0 { 0.002 } else { -0.002 })
        .collect();
    assert!(
        !stagnated(&plateau[..30], window, threshold),
        "still rising"
    );
    assert!(
        stagnated(&plateau[..50], window, threshold),
        "two windows of plateau"
    );
    assert!(
        !stagnated(&plateau[..15], window, threshold),
        "needs two full windows of history"
    );
}

#[test]
fn saved_and_loaded_policies_act_identically() {
    let dir = std::env::temp_dir().join(format!("duet-policy-{}", std::process::id()));
    let mut rng = ChaCha8Rng::seed_from_u64(9);
    for (arch, experts) in [
        (Arch::Progressive, 3),
        (Arch::Pnn, 2),
        (Arch::Moe, 1),
        (Arch::Mlp, 1),
    ] {
        let mut p = policy(arch, 10);
        for k in 0..experts {
            perturb_expert(&p, k, &mut rng);
            if k + 1 < experts {
                assert!(p.activate_next_expert().unwrap());
            }
        }
        p.update_normalizer(&values(&random((40, OBS), &mut rng)))
            .unwrap();
        let obs = values(&random((33, OBS), &mut rng));
        let before = p.act(&obs).unwrap();
        p.save_dir(&dir).unwrap();
        let q = Policy::load_dir(&dir, "humanoid-h", "layout-h", &Device::Cpu).unwrap();
        assert_eq!(q.spec.experts_in_use, experts, "{arch:?}");
        assert_eq!(q.spec, p.spec);
        assert_eq!(q.normalizer, p.normalizer);
        assert_eq!(
            q.act(&obs).unwrap(),
            before,
            "{arch:?}: actions after reload"
        );
        // A freshly initialised policy acts differently, so the comparison above means something.
        assert_ne!(policy(arch, 11).act(&obs).unwrap(), before);
    }
    let e = Policy::load_dir(&dir, "other-humanoid", "layout-h", &Device::Cpu)
        .err()
        .unwrap()
        .to_string();
    assert!(
        e.contains("humanoid") && e.contains("policy.yaml") && e.contains("other-humanoid"),
        "{e}"
    );
    let e = Policy::load_dir(&dir, "humanoid-h", "other-layout", &Device::Cpu)
        .err()
        .unwrap()
        .to_string();
    assert!(
        e.contains("observation layout") && e.contains("obs_layout_hash"),
        "{e}"
    );
    // A cut-off weights file is refused naming it.
    let w = dir.join("policy.safetensors");
    let len = std::fs::metadata(&w).unwrap().len();
    std::fs::OpenOptions::new()
        .write(true)
        .open(&w)
        .unwrap()
        .set_len(len - 10)
        .unwrap();
    let e = Policy::load_dir(&dir, "humanoid-h", "layout-h", &Device::Cpu)
        .err()
        .unwrap()
        .to_string();
    assert!(e.contains("policy.safetensors"), "{e}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn soft_moe_trains_all_experts_and_its_gate_jointly() {
    let mut rng = ChaCha8Rng::seed_from_u64(12);
    let p = policy(Arch::Moe, 13);
    let x = random((20, OBS), &mut rng);
    let route = Tensor::ones((20, 1), DType::F32, &Device::Cpu).unwrap();
    // Every expert and the gate are trained jointly: all in the optimiser's set.
    let names: Vec<String> = p.trainable_groups()[0]
        .iter()
        .map(|(n, _)| n.clone())
        .collect();
    for i in 0..4 {
        assert!(names
            .iter()
            .any(|n| n.starts_with(&format!("actor.experts.{i}."))));
    }
    assert!(names.iter().any(|n| n.starts_with("actor.gate.")));
    assert_eq!(
        values(&p.mean(&x, &route, Grad::Frozen).unwrap()).len(),
        20 * ACT
    );
}

#[test]
fn a_policy_limited_to_its_first_experts_acts_as_it_did_before_the_next_activation() {
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    let mut p = policy(Arch::Progressive, 4);
    p.update_normalizer(&values(&random((50, OBS), &mut rng)))
        .unwrap();
    let obs = values(&random((64, OBS), &mut rng));
    perturb_expert(&p, 0, &mut rng);
    let one_expert = p.act(&obs).unwrap();
    assert!(p.activate_next_expert().unwrap());
    // Expert 1 trains after its activation: the full policy now acts differently.
    perturb_expert(&p, 1, &mut rng);
    let two_experts = p.act(&obs).unwrap();
    assert!(one_expert
        .iter()
        .zip(&two_experts)
        .any(|(a, b)| (a - b).abs() > 1e-3));
    p.limit_experts(1).unwrap();
    assert_eq!(p.act(&obs).unwrap(), one_expert);
    let err = p.limit_experts(2).unwrap_err().to_string();
    assert!(err.contains("1 expert(s) in use"), "{err}");
    let err = policy(Arch::Mlp, 1)
        .limit_experts(1)
        .unwrap_err()
        .to_string();
    assert!(err.contains("mlp policy has no experts"), "{err}");
}

/// A PNN policy with the composer on, every column trained (random weights) and the composer acting.
fn composed_pnn(seed: u64, rng: &mut ChaCha8Rng) -> Policy {
    let mut cfg = TrainConfig::default();
    cfg.network.arch = Arch::Pnn;
    cfg.network.hidden = [16, 12];
    cfg.network.critic_hidden = [8, 8];
    cfg.pnn.composer = true;
    cfg.pnn.composer_hidden = [8, 8];
    let mut p = Policy::new(
        cfg.policy_spec(OBS, ACT, "humanoid-h", "layout-h"),
        seed,
        &Device::Cpu,
    )
    .unwrap();
    for k in 0..4 {
        perturb_expert(&p, k, rng);
        if k < 3 {
            assert!(
                !p.start_composer().unwrap(),
                "no composer before every column is trained"
            );
            assert!(p.activate_next_expert().unwrap());
        }
    }
    // The composer's weights start away from uniform, as after training.
    for (name, t) in p.named_tensors().unwrap() {
        if name.starts_with("actor.composer.") {
            let dims = t.dims().to_vec();
            let n: usize = dims.iter().product();
            p.var(&name)
                .unwrap()
                .set(
                    &Tensor::from_vec(
                        (0..n).map(|_| rng.random_range(-1.0f32..1.0)).collect(),
                        dims,
                        &Device::Cpu,
                    )
                    .unwrap(),
                )
                .unwrap();
        }
    }
    assert!(p.start_composer().unwrap());
    assert!(!p.start_composer().unwrap(), "started once");
    p
}

#[test]
fn pnn_composer_acts_with_the_weighted_sum_of_its_frozen_columns() {
    let mut rng = ChaCha8Rng::seed_from_u64(21);
    let mut p = composed_pnn(22, &mut rng);
    p.update_normalizer(&values(&random((50, OBS), &mut rng)))
        .unwrap();
    let obs = values(&random((40, OBS), &mut rng));
    let x = p
        .normalize(&Tensor::from_slice(&obs, (40, OBS), &Device::Cpu).unwrap())
        .unwrap();
    let w: Vec<Vec<f32>> = p.composer_weights(&x).unwrap().unwrap().to_vec2().unwrap();
    let (composed, routing) = p.act_with_routing(&obs).unwrap();
    // The composer's log sigma starts at the last column's.
    assert_eq!(
        values(&p.var("actor.log_std.4").unwrap()),
        values(&p.var("actor.log_std.3").unwrap())
    );
    // Column k's own output: the policy limited to columns 0..=k (the newest acts alone).
    let mut columns = vec![Vec::new(); 4];
    for k in (0..4).rev() {
        p.limit_experts(k + 1).unwrap();
        columns[k] = p.act(&obs).unwrap();
    }
    for row in 0..40 {
        assert!((w[row].iter().sum::<f32>() - 1.0).abs() < 1e-5);
        let heaviest = (0..4)
            .max_by(|&a, &b| w[row][a].total_cmp(&w[row][b]))
            .unwrap();
        assert_eq!(routing[row].expert, heaviest, "row {row}: reported expert");
        for a in 0..ACT {
            let expected: f32 = (0..4).map(|k| w[row][k] * columns[k][row * ACT + a]).sum();
            assert!(
                (composed[row * ACT + a] - expected).abs() < 1e-5,
                "row {row} action {a}: {} vs {expected}",
                composed[row * ACT + a]
            );
        }
    }
    // The columns differ, so the weighting matters.
    assert!(columns[0]
        .iter()
        .zip(&columns[3])
        .any(|(a, b)| (a - b).abs() > 1e-3));
}

#[test]
fn pnn_composer_alone_learns_while_it_acts_and_survives_a_reload() {
    let mut rng = ChaCha8Rng::seed_from_u64(23);
    let p = composed_pnn(24, &mut rng);
    let n = 48;
    let obs = random((n, OBS), &mut rng);
    let route = Tensor::ones((n, 1), DType::F32, &Device::Cpu).unwrap();
    let grads = loss_gradients(&p, obs.clone(), route, &mut rng);
    let grad_of = |name: &str| {
        grads
            .get(p.var(name).unwrap().as_tensor())
            .map(|g| values(g).iter().map(|x| x.abs()).sum::<f32>())
            .unwrap_or(0.0)
    };
    let mut checked = 0;
    for (name, _) in p.named_tensors().unwrap() {
        if name.starts_with("actor.experts.")
            || (name.starts_with("actor.log_std.") && name != "actor.log_std.4")
        {
            assert_eq!(grad_of(&name), 0.0, "frozen column parameter {name}");
            checked += 1;
        }
    }
    assert!(checked >= 4 * 6 + 4, "checked {checked}");
    for name in [
        "actor.composer.l0.weight",
        "actor.composer.l2.weight",
        "actor.log_std.4",
    ] {
        assert!(grad_of(name) > 0.0, "{name} must get a gradient");
    }
    for (name, _) in &p.trainable_groups()[0] {
        assert!(
            name.starts_with("actor.composer.") || name == "actor.log_std.4",
            "{name} is trained"
        );
    }
    // Saved and loaded, the composer still acts.
    let dir = std::env::temp_dir().join(format!("duet-composer-{}", std::process::id()));
    let x = values(&obs);
    p.save_dir(&dir).unwrap();
    let q = Policy::load_dir(&dir, "humanoid-h", "layout-h", &Device::Cpu).unwrap();
    assert!(q.spec.composing);
    assert_eq!(q.act(&x).unwrap(), p.act(&x).unwrap());
    let _ = std::fs::remove_dir_all(&dir);
}
