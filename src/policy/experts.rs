//! Columns of experts joined by lateral adapters: the progressive mixture of experts (docs/design.md section 6)
//! and, with a different combination and activation rule, the PNN baseline.
//!
//! Expert i is a 3-layer MLP. With h0_j, h1_j the hidden activations of expert j, expert i computes
//!
//! | step | value |
//! |---|---|
//! | layer 0 | h0_i = leaky(L0_i(x)) |
//! | layer 1 | h1_i = leaky(L1_i(h0_i + sum_{j<i} A0_{i,j}(h0_j))) |
//! | layer 2 | out_i = L2_i(h1_i + sum_{j<i} A1_{i,j}(h1_j)) |
//!
//! An adapter A1 "feeds the last layer": its output enters L2's input. So with L2 zeroed at activation
//! the new expert outputs exactly 0 whatever its adapters hold, and the action is unchanged.

use candle_core::{Tensor, Var, D};
use candle_nn::VarBuilder;

use super::layers::{leaky_relu, Grad, Linear, Mlp};

/// One expert (column) and the adapters that carry the earlier experts' activations into it.
#[derive(Clone, Debug)]
pub struct Expert {
    pub mlp: Mlp,
    /// `adapters[layer][j]`: from expert j's hidden layer `layer` into this expert's layer `layer + 1`.
    pub adapters: [Vec<Linear>; 2],
}

/// How the experts' outputs form the action mean.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Combine {
    /// Residual experts: the mean is the sum of experts 0..=k (progressive).
    Sum,
    /// PNN: the mean is the newest column's output; earlier columns feed it through the adapters.
    Last,
}

/// `slots` experts; experts 0..=active are in use, only `active` is trained.
#[derive(Clone, Debug)]
pub struct ExpertStack {
    pub experts: Vec<Expert>,
    pub combine: Combine,
    pub use_adapters: bool,
}

impl ExpertStack {
    pub fn new(
        slots: usize,
        in_dim: usize,
        hidden: [usize; 2],
        out_dim: usize,
        slope: f64,
        out_scale: f64,
        combine: Combine,
        use_adapters: bool,
        vb: VarBuilder,
    ) -> candle_core::Result<ExpertStack> {
        let mut experts = Vec::with_capacity(slots);
        for i in 0..slots {
            let vbi = vb.pp("experts").pp(i);
            let mlp = Mlp::new(in_dim, hidden, out_dim, slope, out_scale, vbi.clone())?;
            let mut adapters = [Vec::new(), Vec::new()];
            if use_adapters {
                for (layer, width) in hidden.iter().enumerate() {
                    for j in 0..i {
                        adapters[layer].push(Linear::new(
                            *width,
                            *width,
                            1.0,
                            vbi.pp("adapters").pp(layer).pp(j),
                        )?);
                    }
                }
            }
            experts.push(Expert { mlp, adapters });
        }
        Ok(ExpertStack {
            experts,
            combine,
            use_adapters,
        })
    }

    /// Outputs of experts 0..=last, `[N, out]` each; experts before `trained` are frozen, `trained`
    /// (and its adapters) tracks gradients. `trained > last` freezes all.
    pub fn outputs(
        &self,
        x: &Tensor,
        last: usize,
        trained: usize,
    ) -> candle_core::Result<Vec<Tensor>> {
        let mut h0s: Vec<Tensor> = Vec::with_capacity(last + 1);
        let mut h1s: Vec<Tensor> = Vec::with_capacity(last + 1);
        let mut outs = Vec::with_capacity(last + 1);
        for i in 0..=last {
            let e = &self.experts[i];
            let grad = if i == trained {
                Grad::Track
            } else {
                Grad::Frozen
            };
            let (slope, fused) = (e.mlp.slope, e.mlp.fused);
            let h0 = leaky_relu(&e.mlp.layers[0].forward(x, grad)?, slope, fused)?;
            let mut in1 = h0.clone();
            for (j, a) in e.adapters[0].iter().enumerate() {
                in1 = (in1 + a.forward(&h0s[j], grad)?)?;
            }
            let h1 = leaky_relu(&e.mlp.layers[1].forward(&in1, grad)?, slope, fused)?;
            let mut in2 = h1.clone();
            for (j, a) in e.adapters[1].iter().enumerate() {
                in2 = (in2 + a.forward(&h1s[j], grad)?)?;
            }
            outs.push(e.mlp.layers[2].forward(&in2, grad)?);
            h0s.push(h0);
            h1s.push(h1);
        }
        Ok(outs)
    }

    /// The action mean with experts 0..=active; under [`Combine::Sum`] the active expert's residual is
    /// added only on rows where `route` ([N, 1], 0 or 1) is 1.
    pub fn mean(
        &self,
        x: &Tensor,
        active: usize,
        route: &Tensor,
        trained: usize,
    ) -> candle_core::Result<Tensor> {
        let outs = self.outputs(x, active, trained)?;
        match self.combine {
            Combine::Last => Ok(outs[active].clone()),
            Combine::Sum => {
                let mut base = outs[0].zeros_like()?;
                for o in &outs[..active] {
                    base = (base + o)?;
                }
                if active == 0 {
                    // The first expert serves every row: there is nothing earlier to fall back on.
                    return base + &outs[0];
                }
                base + outs[active].broadcast_mul(route)?
            }
        }
    }

    /// Parameters trained while expert `k` is active: the expert and the adapters feeding it.
    pub fn trained_vars(&self, k: usize) -> Vec<Var> {
        let e = &self.experts[k];
        let mut v = e.mlp.vars();
        for layer in &e.adapters {
            v.extend(layer.iter().flat_map(Linear::vars));
        }
        v
    }

    /// Progressive activation of expert k (docs/design.md section 6): copy expert k-1 into all but the last
    /// layer, zero the last layer. The adapters into layer 1 are copied from k-1's for j < k-1 and
    /// zeroed for j = k-1, so expert k's hidden activations start equal to expert k-1's; the adapters
    /// into the last layer keep their random initial values.
    pub fn activate_progressive(&self, k: usize) -> candle_core::Result<()> {
        let (prev, new) = (&self.experts[k - 1], &self.experts[k]);
        new.mlp.layers[0].copy_from(&prev.mlp.layers[0])?;
        new.mlp.layers[1].copy_from(&prev.mlp.layers[1])?;
        new.mlp.layers[2].set_zero()?;
        if self.use_adapters {
            for j in 0..k - 1 {
                new.adapters[0][j].copy_from(&prev.adapters[0][j])?;
            }
            new.adapters[0][k - 1].set_zero()?;
        }
        Ok(())
    }

    /// The adapter-usage loss of expert k: u = sum_i ||A_i|| / (sum_i ||A_i|| + ||theta_k||),
    /// L = -ln(u + 1e-6), with ||.|| the Frobenius norm of the adapter weight matrices feeding expert k and
    /// of expert k's three weight matrices taken together (biases are not weights). None for expert 0.
    pub fn adapter_loss(&self, k: usize) -> candle_core::Result<Option<Tensor>> {
        let e = &self.experts[k];
        let adapters: Vec<&Linear> = e.adapters.iter().flatten().collect();
        if adapters.is_empty() {
            return Ok(None);
        }
        let mut adapter_sum = frobenius(adapters[0].weight.as_tensor())?;
        for a in &adapters[1..] {
            adapter_sum = (adapter_sum + frobenius(a.weight.as_tensor())?)?;
        }
        let mut expert_sq = e.mlp.layers[0].weight.as_tensor().sqr()?.sum_all()?;
        for l in &e.mlp.layers[1..] {
            expert_sq = (expert_sq + l.weight.as_tensor().sqr()?.sum_all()?)?;
        }
        let u = (&adapter_sum / (&adapter_sum + (expert_sq + 1e-12)?.sqrt()?)?)?;
        Ok(Some((u + 1e-6)?.log()?.neg()?))
    }
}

/// Frobenius norm, with 1e-12 under the root so that a zero matrix (the adapter zeroed at
/// activation) has a finite gradient.
fn frobenius(w: &Tensor) -> candle_core::Result<Tensor> {
    (w.sqr()?.sum_all()? + 1e-12)?.sqrt()
}

/// The gating network: an MLP with one output per expert slot, sigmoid -> predicted tracking reward.
#[derive(Clone, Debug)]
pub struct Gating {
    pub mlp: Mlp,
}

impl Gating {
    pub fn new(
        in_dim: usize,
        hidden: [usize; 2],
        slots: usize,
        slope: f64,
        vb: VarBuilder,
    ) -> candle_core::Result<Gating> {
        Ok(Gating {
            mlp: Mlp::new(in_dim, hidden, slots, slope, 1.0, vb)?,
        })
    }

    /// Predicted rewards r~ [N, slots] in (0, 1).
    pub fn predict(&self, x: &Tensor, grad: Grad) -> candle_core::Result<Tensor> {
        candle_nn::ops::sigmoid(&self.mlp.forward(x, grad)?)
    }

    /// L = sqrt(sum_k mean_{n routed through k} (r_n - r~_{n,k})^2): `chain` [N, slots] is one-hot on the
    /// expert chain each sample used, so r_k is the observed tracking reward of the samples expert k
    /// served. Experts with no sample this batch contribute nothing.
    pub fn loss(pred: &Tensor, reward: &Tensor, chain: &Tensor) -> candle_core::Result<Tensor> {
        Gating::squared_loss(pred, reward, chain, &chain.sum(0)?)?.sqrt()
    }

    /// The loss before its square root, with the samples per expert given: a data-parallel run sums
    /// each rank's share over the ranks' own samples with the counts of all of them.
    pub fn squared_loss(
        pred: &Tensor,
        reward: &Tensor,
        chain: &Tensor,
        counts: &Tensor,
    ) -> candle_core::Result<Tensor> {
        let err = pred
            .broadcast_sub(&reward.unsqueeze(1)?)?
            .sqr()?
            .mul(chain)?;
        let per_expert = (err.sum(0)? / counts.maximum(1.0)?)?;
        per_expert.sum_all()
    }
}

/// The routed fraction beta_k from the batch means of the predicted rewards of experts k and k-1.
pub fn routed_fraction(
    mean_new: f64,
    mean_prev: f64,
    rule: crate::policy::config::RatioRule,
) -> f64 {
    use crate::policy::config::RatioRule;
    let ratio = if mean_prev > 0.0 {
        mean_new / mean_prev
    } else {
        1.0
    };
    match rule {
        RatioRule::Min => ratio.min(1.0).max(0.0),
        // The printed max(1, ratio) is >= 1; as a fraction of samples it means all of them.
        RatioRule::PaperMax => 1.0,
    }
}

/// Routes round(beta * N) samples, those with the lowest reward predicted for the earlier experts
/// (where they are least confident), to the new expert. Returns a 0/1 mask per sample.
pub fn route_lowest(pred_prev: &[f32], beta: f64) -> Vec<f32> {
    let n = pred_prev.len();
    let take = ((beta * n as f64).round() as usize).min(n);
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by(|&a, &b| pred_prev[a].total_cmp(&pred_prev[b]).then(a.cmp(&b)));
    let mut mask = vec![0.0; n];
    for &i in &order[..take] {
        mask[i] = 1.0;
    }
    mask
}

/// True when the active expert's predicted reward stopped growing: the mean of the last `window`
/// entries exceeds the mean of the `window` before by less than `threshold`. Needs 2 windows of history.
pub fn stagnated(history: &[f64], window: usize, threshold: f64) -> bool {
    if window == 0 || history.len() < 2 * window {
        return false;
    }
    let n = history.len();
    let mean = |s: &[f64]| s.iter().sum::<f64>() / s.len() as f64;
    mean(&history[n - window..]) - mean(&history[n - 2 * window..n - window]) < threshold
}

/// The PNN baseline's composer (PHC's scheme): softmax weights over the frozen columns, the action mean
/// their weighted sum. Trained by PPO after the last column, on the whole data.
#[derive(Clone, Debug)]
pub struct Composer {
    pub mlp: Mlp,
}

impl Composer {
    pub fn new(
        in_dim: usize,
        hidden: [usize; 2],
        columns: usize,
        slope: f64,
        vb: VarBuilder,
    ) -> candle_core::Result<Composer> {
        Ok(Composer {
            mlp: Mlp::new(in_dim, hidden, columns, slope, 1.0, vb)?,
        })
    }

    /// Weights [N, columns], rows summing to 1.
    pub fn weights(&self, x: &Tensor, grad: Grad) -> candle_core::Result<Tensor> {
        candle_nn::ops::softmax(&self.mlp.forward(x, grad)?, D::Minus1)
    }

    /// The mean: sum_k w_k(x) * column_k(x) over every column of `stack`, the columns frozen.
    pub fn mean(&self, stack: &ExpertStack, x: &Tensor, grad: Grad) -> candle_core::Result<Tensor> {
        let outs = stack.outputs(x, stack.experts.len() - 1, usize::MAX)?;
        mix(&outs, &self.weights(x, grad)?)
    }
}

/// sum_k w[:, k] * outs[k]: the soft mixture of the MoE and of the PNN composer.
fn mix(outs: &[Tensor], w: &Tensor) -> candle_core::Result<Tensor> {
    let mut mean = outs[0].broadcast_mul(&w.narrow(1, 0, 1)?)?;
    for (k, o) in outs.iter().enumerate().skip(1) {
        mean = (mean + o.broadcast_mul(&w.narrow(1, k, 1)?)?)?;
    }
    Ok(mean)
}

/// Soft-gated mixture (the MoE baseline): mean = sum_e softmax(gate(x))_e * expert_e(x), all trained.
#[derive(Clone, Debug)]
pub struct SoftMoe {
    pub experts: Vec<Mlp>,
    pub gate: Mlp,
}

impl SoftMoe {
    pub fn new(
        n: usize,
        in_dim: usize,
        hidden: [usize; 2],
        gate_hidden: [usize; 2],
        out_dim: usize,
        slope: f64,
        out_scale: f64,
        vb: VarBuilder,
    ) -> candle_core::Result<SoftMoe> {
        let experts = (0..n)
            .map(|i| {
                Mlp::new(
                    in_dim,
                    hidden,
                    out_dim,
                    slope,
                    out_scale,
                    vb.pp("experts").pp(i),
                )
            })
            .collect::<candle_core::Result<_>>()?;
        let gate = Mlp::new(in_dim, gate_hidden, n, slope, 1.0, vb.pp("gate"))?;
        Ok(SoftMoe { experts, gate })
    }

    pub fn weights(&self, x: &Tensor, grad: Grad) -> candle_core::Result<Tensor> {
        candle_nn::ops::softmax(&self.gate.forward(x, grad)?, D::Minus1)
    }

    pub fn mean(&self, x: &Tensor, grad: Grad) -> candle_core::Result<Tensor> {
        let outs = self
            .experts
            .iter()
            .map(|e| e.forward(x, grad))
            .collect::<candle_core::Result<Vec<_>>>()?;
        mix(&outs, &self.weights(x, grad)?)
    }

    pub fn vars(&self) -> Vec<Var> {
        let mut v: Vec<Var> = self.experts.iter().flat_map(Mlp::vars).collect();
        v.extend(self.gate.vars());
        v
    }
}
