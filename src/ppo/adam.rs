//! Adam (Kingma and Ba 2015) with its state keyed by parameter name, so it can be checkpointed and so
//! a parameter keeps its moments when the set of trained parameters changes (a new expert).
//! Gradient-norm clipping is done here too: both need the gradients of exactly the trained set.

use std::collections::{BTreeMap, HashMap};

use candle_core::{backprop::GradStore, Tensor, TensorId, Var};

use crate::Result;

/// Where a step reads each parameter's gradient: candle's store from `backward`, or the gradients
/// summed over the ranks of a data-parallel run ([`SummedGrads`]).
pub trait Gradients {
    fn grad(&self, param: &Tensor) -> Option<&Tensor>;
}

impl Gradients for GradStore {
    fn grad(&self, param: &Tensor) -> Option<&Tensor> {
        self.get(param)
    }
}

/// Gradients by parameter, built from a flat buffer that was summed across ranks.
#[derive(Default)]
pub struct SummedGrads(pub HashMap<TensorId, Tensor>);

impl Gradients for SummedGrads {
    fn grad(&self, param: &Tensor) -> Option<&Tensor> {
        self.0.get(&param.id())
    }
}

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
        Adam {
            beta1,
            beta2,
            eps,
            state: BTreeMap::new(),
        }
    }

    /// One step on `params` with step size `lr`, gradients multiplied by `scale` first (the clip factor).
    /// Parameters without a gradient in `grads` are left alone.
    pub fn step<G: Gradients + ?Sized>(
        &mut self,
        params: &[(String, Var)],
        grads: &G,
        lr: f64,
        scale: f64,
    ) -> Result<()> {
        for (name, var) in params {
            let Some(g) = grads.grad(var.as_tensor()) else {
                continue;
            };
            // Detached: candle's gradients can carry their graph, and a moment built from them would then
            // chain every earlier step's tensors (this leaked ~13 MB per step at [256, 256]).
            let g = (g * scale)?.detach();
            let st = match self.state.get_mut(name) {
                Some(st) => st,
                None => {
                    let z = var.as_tensor().zeros_like()?;
                    self.state.entry(name.clone()).or_insert(Moments {
                        m: z.clone(),
                        v: z,
                        steps: 0,
                    })
                }
            };
            st.steps += 1;
            st.m = ((&st.m * self.beta1)? + (&g * (1.0 - self.beta1))?)?.detach();
            st.v = ((&st.v * self.beta2)? + (g.sqr()? * (1.0 - self.beta2))?)?.detach();
            let c1 = 1.0 - self.beta1.powi(st.steps as i32);
            let c2 = 1.0 - self.beta2.powi(st.steps as i32);
            let update = ((&st.m / c1)? / ((&st.v / c2)?.sqrt()? + self.eps)?)?;
            var.set(&(var.as_tensor() - (update * lr)?)?)?;
        }
        Ok(())
    }
}

/// The global L2 norm of the gradients of `params` and the factor min(1, max_norm / norm) that clips it.
pub fn clip_factor<G: Gradients + ?Sized>(
    params: &[(String, Var)],
    grads: &G,
    max_norm: f64,
) -> Result<(f64, f64)> {
    let mut sq = 0.0f64;
    for (_, var) in params {
        if let Some(g) = grads.grad(var.as_tensor()) {
            sq += g
                .sqr()?
                .sum_all()?
                .to_dtype(candle_core::DType::F64)?
                .to_scalar::<f64>()?;
        }
    }
    let norm = sq.sqrt();
    let factor = if norm > max_norm {
        max_norm / (norm + 1e-12)
    } else {
        1.0
    };
    Ok((norm, factor))
}

#[cfg(test)]
mod tests {
    use super::*;
    use candle_core::Device;

    /// A moment that kept its autograd graph would chain every earlier step: memory grew ~13 MB a step.
    #[test]
    fn moments_keep_no_graph_across_steps() {
        let w =
            Var::from_tensor(&Tensor::new(&[1.0f32, -2.0, 3.0], &Device::Cpu).unwrap()).unwrap();
        let params = vec![("w".to_string(), w.clone())];
        let mut adam = Adam::new(0.9, 0.999, 1e-8);
        for _ in 0..3 {
            let grads = w
                .as_tensor()
                .sqr()
                .unwrap()
                .sum_all()
                .unwrap()
                .backward()
                .unwrap();
            adam.step(&params, &grads, 1e-2, 1.0).unwrap();
        }
        let st = &adam.state["w"];
        assert_eq!(st.steps, 3);
        assert!(
            !st.m.track_op() && !st.v.track_op(),
            "Adam moments must be detached"
        );
        let w_now: Vec<f32> = w.as_tensor().to_vec1().unwrap();
        assert!(
            w_now
                .iter()
                .zip([1.0f32, -2.0, 3.0])
                .all(|(a, b)| a.abs() < b.abs()),
            "steps move towards 0: {w_now:?}"
        );
    }
}
