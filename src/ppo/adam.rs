//! Adam (Kingma and Ba 2015) with its state keyed by parameter name, so it can be checkpointed and so
//! a parameter keeps its moments when the set of trained parameters changes (a new expert).
//! Gradient-norm clipping is done here too: both need the gradients of exactly the trained set.

use std::collections::BTreeMap;

use candle_core::{backprop::GradStore, Tensor, Var};

use crate::Result;

/// Per-parameter moments and step count.
#[derive(Clone, Debug)]
pub struct Moments {
    pub m: Tensor,
    pub v: Tensor,
    pub steps: u64,
}

#[derive(Clone, Debug)]
pub struct Adam {
    pub beta1: f64,
    pub beta2: f64,
    pub eps: f64,
    pub state: BTreeMap<String, Moments>,
}

impl Adam {
    pub fn new(beta1: f64, beta2: f64, eps: f64) -> Adam {
        Adam { beta1, beta2, eps, state: BTreeMap::new() }
    }

    /// One step on `params` with step size `lr`, gradients multiplied by `scale` first (the clip factor).
    /// Parameters without a gradient in `grads` are left alone.
    pub fn step(&mut self, params: &[(String, Var)], grads: &GradStore, lr: f64, scale: f64) -> Result<()> {
        for (name, var) in params {
            let Some(g) = grads.get(var.as_tensor()) else { continue };
            let g = (g * scale)?;
            let st = match self.state.get_mut(name) {
                Some(st) => st,
                None => {
                    let z = var.as_tensor().zeros_like()?;
                    self.state.entry(name.clone()).or_insert(Moments { m: z.clone(), v: z, steps: 0 })
                }
            };
            st.steps += 1;
            st.m = ((&st.m * self.beta1)? + (&g * (1.0 - self.beta1))?)?;
            st.v = ((&st.v * self.beta2)? + (g.sqr()? * (1.0 - self.beta2))?)?;
            let c1 = 1.0 - self.beta1.powi(st.steps as i32);
            let c2 = 1.0 - self.beta2.powi(st.steps as i32);
            let update = ((&st.m / c1)? / ((&st.v / c2)?.sqrt()? + self.eps)?)?;
            var.set(&(var.as_tensor() - (update * lr)?)?)?;
        }
        Ok(())
    }
}

/// The global L2 norm of the gradients of `params` and the factor min(1, max_norm / norm) that clips it.
pub fn clip_factor(params: &[(String, Var)], grads: &GradStore, max_norm: f64) -> Result<(f64, f64)> {
    let mut sq = 0.0f64;
    for (_, var) in params {
        if let Some(g) = grads.get(var.as_tensor()) {
            sq += g.sqr()?.sum_all()?.to_dtype(candle_core::DType::F64)?.to_scalar::<f64>()?;
        }
    }
    let norm = sq.sqrt();
    let factor = if norm > max_norm { max_norm / (norm + 1e-12) } else { 1.0 };
    Ok((norm, factor))
}
