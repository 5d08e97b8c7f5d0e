//! GAE against a sequence computed by hand (the arithmetic is in the comments).

use duet::ppo::gae;

#[test]
fn gae_matches_hand_computed_two_row_sequence() {
    // gamma 0.9, lambda 0.8, 3 steps x 2 rows, time-major (t * 2 + row).
    // Row 0: r = [1, 0, 2], V = [0.5, 0.4, 0.3], episode ends after t = 1, V(last) = 0.6.
    //   t2: delta = 2 + 0.9 * 0.6 - 0.3 = 2.24, A = 2.24
    //   t1: done, delta = 0 - 0.4 = -0.4, A = -0.4 (nothing flows back from t2)
    //   t0: delta = 1 + 0.9 * 0.4 - 0.5 = 0.86, A = 0.86 + 0.72 * -0.4 = 0.572
    // Row 1: r = 0, V = 0, never done, V(last) = 1.
    //   t2: A = 0.9; t1: A = 0.72 * 0.9 = 0.648; t0: A = 0.72 * 0.648 = 0.46656
    let rewards = [1.0, 0.0, 0.0, 0.0, 2.0, 0.0];
    let values = [0.5, 0.0, 0.4, 0.0, 0.3, 0.0];
    let dones = [false, false, true, false, false, false];
    let (adv, ret) = gae(&rewards, &values, &dones, &[0.6, 1.0], 0.9, 0.8);
    let want_adv = [0.572, 0.46656, -0.4, 0.648, 2.24, 0.9];
    let want_ret = [1.072, 0.46656, 0.0, 0.648, 2.54, 0.9];
    for i in 0..6 {
        assert!(
            (adv[i] - want_adv[i]).abs() < 1e-6,
            "advantage {i}: {} vs {}",
            adv[i],
            want_adv[i]
        );
        assert!(
            (ret[i] - want_ret[i]).abs() < 1e-6,
            "return {i}: {} vs {}",
            ret[i],
            want_ret[i]
        );
    }
}

#[test]
fn gae_with_lambda_one_is_the_discounted_return_minus_value() {
    // lambda = 1: A_t = sum_k gamma^k r_{t+k} + gamma^T V_last - V_t.
    let rewards = [1.0, 2.0, 3.0];
    let values = [0.25, 0.5, 0.75];
    let (adv, _) = gae(&rewards, &values, &[false; 3], &[4.0], 0.5, 1.0);
    // t0: 1 + 0.5 * 2 + 0.25 * 3 + 0.125 * 4 - 0.25 = 3.0
    assert!((adv[0] - 3.0).abs() < 1e-6, "{}", adv[0]);
}
