//! Generalised advantage estimation (Schulman et al. 2016) over a time-major rollout.

/// Advantages and returns for a rollout of `steps` x `rows` samples stored time-major
/// (`index = t * rows + row`).
///
/// * `rewards[t, r]`: reward after the action at t. For a row whose episode was cut by the time limit
///   the caller has already added gamma * V(final observation), so a time-out is not a failure.
/// * `values[t, r]`: V(s_t) under the policy that collected the rollout.
/// * `dones[t, r]`: the episode ended after step t (terminated or truncated); nothing flows back across it.
/// * `last_values[r]`: V of the observation after the last step (bootstraps unfinished episodes).
///
/// delta_t = r_t + gamma V_{t+1} (1 - done_t) - V_t, A_t = delta_t + gamma lambda (1 - done_t) A_{t+1},
/// returns = A + V.
pub fn gae(
    rewards: &[f32],
    values: &[f32],
    dones: &[bool],
    last_values: &[f32],
    gamma: f64,
    lambda: f64,
) -> (Vec<f32>, Vec<f32>) {
    let rows = last_values.len();
    let steps = rewards.len() / rows.max(1);
    assert_eq!(rewards.len(), steps * rows, "rewards must be steps x rows");
    assert_eq!(values.len(), rewards.len());
    assert_eq!(dones.len(), rewards.len());
    let mut adv = vec![0.0f32; rewards.len()];
    for r in 0..rows {
        let mut next_adv = 0.0f64;
        let mut next_value = last_values[r] as f64;
        for t in (0..steps).rev() {
            let i = t * rows + r;
            let keep = if dones[i] { 0.0 } else { 1.0 };
            let delta = rewards[i] as f64 + gamma * next_value * keep - values[i] as f64;
            next_adv = delta + gamma * lambda * keep * next_adv;
            adv[i] = next_adv as f32;
            next_value = values[i] as f64;
        }
    }
    let returns = adv.iter().zip(values).map(|(a, v)| a + v).collect();
    (adv, returns)
}
