//! Building blocks of every network: a seeded parameter store, a linear layer that can be frozen,
//! the fused LeakyReLU and the 3-layer MLP.
//!
//! Parameters are created through a [`VarBuilder`] (candle style, `fn new(cfg, vb)`), but drawn from
//! our own seeded ChaCha stream instead of candle's unseeded CPU generator, so that two runs with the
//! same seed build bit-identical networks (needed for resumable, reproducible training).

use std::sync::Mutex;

use candle_core::{
    backend::BackendStorage, CpuStorage, CustomOp1, CustomOp2, DType, Device, Layout, Shape,
    Tensor, Var,
};
use candle_nn::{var_builder::SimpleBackend, Init, VarBuilder, VarMap};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::StandardNormal;

/// A [`VarMap`] whose new variables are initialised from a seeded generator, in creation order.
struct SeededVarMap {
    varmap: VarMap,
    rng: Mutex<ChaCha8Rng>,
}

impl SimpleBackend for SeededVarMap {
    fn get(
        &self,
        s: Shape,
        name: &str,
        h: Init,
        dtype: DType,
        dev: &Device,
    ) -> candle_core::Result<Tensor> {
        let mut data = self.varmap.data().lock().expect("var map lock");
        if let Some(var) = data.get(name) {
            if var.shape() != &s {
                candle_core::bail!(
                    "parameter `{name}`: shape {:?}, expected {s:?}",
                    var.shape()
                );
            }
            return Ok(var.as_tensor().clone());
        }
        let n = s.elem_count();
        let mut rng = self.rng.lock().expect("rng lock");
        let values: Vec<f32> = match h {
            Init::Const(c) => vec![c as f32; n],
            Init::Randn { mean, stdev } => (0..n)
                .map(|_| (mean + stdev * rng.sample::<f64, _>(StandardNormal)) as f32)
                .collect(),
            Init::Uniform { lo, up } if up > lo => {
                (0..n).map(|_| rng.random_range(lo..up) as f32).collect()
            }
            Init::Uniform { lo, .. } => vec![lo as f32; n],
            Init::Kaiming { .. } => {
                candle_core::bail!("parameter `{name}`: use Uniform, not Kaiming, here")
            }
        };
        let var = Var::from_tensor(&Tensor::from_vec(values, s, dev)?.to_dtype(dtype)?)?;
        data.insert(name.to_string(), var.clone());
        Ok(var.into_inner())
    }

    fn get_unchecked(
        &self,
        name: &str,
        _dtype: DType,
        _dev: &Device,
    ) -> candle_core::Result<Tensor> {
        let data = self.varmap.data().lock().expect("var map lock");
        match data.get(name) {
            Some(var) => Ok(var.as_tensor().clone()),
            None => candle_core::bail!("no parameter named `{name}`"),
        }
    }

    fn contains_tensor(&self, name: &str) -> bool {
        self.varmap
            .data()
            .lock()
            .expect("var map lock")
            .contains_key(name)
    }
}

/// A builder whose new parameters land in `varmap`, drawn from a ChaCha stream seeded with `seed`.
pub fn seeded_builder(varmap: &VarMap, seed: u64, dev: &Device) -> VarBuilder<'static> {
    let backend = SeededVarMap {
        varmap: varmap.clone(),
        rng: Mutex::new(ChaCha8Rng::seed_from_u64(seed)),
    };
    VarBuilder::from_backend(Box::new(backend), DType::F32, dev.clone())
}

/// The variable behind a tensor a [`VarBuilder`] handed out (they share storage).
pub fn var_of(t: Tensor) -> candle_core::Result<Var> {
    debug_assert!(t.is_variable());
    Var::from_tensor(&t)
}

/// Whether a forward pass builds the graph for the gradients of a module's parameters.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Grad {
    /// Parameters take part in backprop.
    Track,
    /// Parameters are used as constants (frozen experts, rollouts): no gradient reaches them.
    Frozen,
}

/// Fully connected layer y = x W + b. W is stored [in, out] so the forward GEMM reads it contiguously
/// (docs/learning.md: a transposed view made batch-2 inference slower than stock with the AVX-512 kernel).
#[derive(Clone, Debug)]
pub struct Linear {
    pub weight: Var,
    pub bias: Var,
}

impl Linear {
    /// Uniform(-s, s) weights with s = `scale / sqrt(in_dim)` (PyTorch's default for scale 1), zero bias.
    /// `scale` 0 gives an all-zero layer.
    pub fn new(
        in_dim: usize,
        out_dim: usize,
        scale: f64,
        vb: VarBuilder,
    ) -> candle_core::Result<Linear> {
        let bound = scale / (in_dim as f64).sqrt();
        let weight = vb.get_with_hints(
            (in_dim, out_dim),
            "weight",
            Init::Uniform {
                lo: -bound,
                up: bound,
            },
        )?;
        let bias = vb.get_with_hints(out_dim, "bias", Init::Const(0.0))?;
        Ok(Linear {
            weight: var_of(weight)?,
            bias: var_of(bias)?,
        })
    }

    pub fn forward(&self, x: &Tensor, grad: Grad) -> candle_core::Result<Tensor> {
        let (w, b) = match grad {
            Grad::Track => (
                self.weight.as_tensor().clone(),
                self.bias.as_tensor().clone(),
            ),
            Grad::Frozen => (
                self.weight.as_detached_tensor(),
                self.bias.as_detached_tensor(),
            ),
        };
        x.matmul(&w)?.broadcast_add(&b)
    }

    pub fn vars(&self) -> Vec<Var> {
        vec![self.weight.clone(), self.bias.clone()]
    }

    /// Copies another layer's values into this one (same shapes).
    pub fn copy_from(&self, other: &Linear) -> candle_core::Result<()> {
        self.weight.set(&other.weight.as_tensor().copy()?)?;
        self.bias.set(&other.bias.as_tensor().copy()?)
    }

    pub fn set_zero(&self) -> candle_core::Result<()> {
        self.weight.set(&self.weight.zeros_like()?)?;
        self.bias.set(&self.bias.zeros_like()?)
    }
}

/// LeakyReLU as one pass over the data, forward and backward. candle_nn's version is ~12 element-wise
/// ops in backward; this halves the backward time of the whole network (docs/learning.md). Off CPU (CUDA)
/// or with `fused` false it falls back to candle_nn's.
pub fn leaky_relu(x: &Tensor, slope: f64, fused: bool) -> candle_core::Result<Tensor> {
    if fused && x.device().is_cpu() && x.dtype() == DType::F32 {
        x.contiguous()?.apply_op1(FusedLeakyRelu(slope as f32))
    } else {
        candle_nn::ops::leaky_relu(x, slope)
    }
}

struct FusedLeakyRelu(f32);

fn f32_slice<'a>(s: &'a CpuStorage, l: &Layout, op: &str) -> candle_core::Result<&'a [f32]> {
    let (start, end) = l
        .contiguous_offsets()
        .ok_or_else(|| candle_core::Error::Msg(format!("{op}: input not contiguous")))?;
    match s {
        CpuStorage::F32(v) => Ok(&v[start..end]),
        other => candle_core::bail!("{op}: f32 only, got {:?}", other.dtype()),
    }
}

impl CustomOp1 for FusedLeakyRelu {
    fn name(&self) -> &'static str {
        "fused-leaky-relu"
    }

    fn cpu_fwd(&self, s: &CpuStorage, l: &Layout) -> candle_core::Result<(CpuStorage, Shape)> {
        let slope = self.0;
        let out: Vec<f32> = f32_slice(s, l, self.name())?
            .iter()
            .map(|&x| if x > 0.0 { x } else { x * slope })
            .collect();
        Ok((CpuStorage::F32(out), l.shape().clone()))
    }

    fn bwd(
        &self,
        arg: &Tensor,
        _res: &Tensor,
        grad_res: &Tensor,
    ) -> candle_core::Result<Option<Tensor>> {
        Ok(Some(grad_res.contiguous()?.apply_op2_no_bwd(
            &arg.contiguous()?,
            &FusedLeakyReluGrad(self.0),
        )?))
    }
}

/// d/dx LeakyReLU times the incoming gradient, in one pass: (grad, x) -> grad * (x > 0 ? 1 : slope).
struct FusedLeakyReluGrad(f32);

impl CustomOp2 for FusedLeakyReluGrad {
    fn name(&self) -> &'static str {
        "fused-leaky-relu-grad"
    }

    fn cpu_fwd(
        &self,
        s1: &CpuStorage,
        l1: &Layout,
        s2: &CpuStorage,
        l2: &Layout,
    ) -> candle_core::Result<(CpuStorage, Shape)> {
        let slope = self.0;
        let grad = f32_slice(s1, l1, self.name())?;
        let x = f32_slice(s2, l2, self.name())?;
        let out: Vec<f32> = grad
            .iter()
            .zip(x)
            .map(|(&g, &x)| if x > 0.0 { g } else { g * slope })
            .collect();
        Ok((CpuStorage::F32(out), l1.shape().clone()))
    }
}

/// The paper's network unit: a 3-layer MLP (two LeakyReLU hidden layers, linear output).
#[derive(Clone, Debug)]
pub struct Mlp {
    pub layers: [Linear; 3],
    pub slope: f64,
    pub fused: bool,
}

impl Mlp {
    /// `out_scale` sets the output layer's initial scale (small for an actor's mean so the first
    /// actions stay near the reference; 1 for a critic).
    pub fn new(
        in_dim: usize,
        hidden: [usize; 2],
        out_dim: usize,
        slope: f64,
        out_scale: f64,
        vb: VarBuilder,
    ) -> candle_core::Result<Mlp> {
        let l0 = Linear::new(in_dim, hidden[0], 1.0, vb.pp("l0"))?;
        let l1 = Linear::new(hidden[0], hidden[1], 1.0, vb.pp("l1"))?;
        let l2 = Linear::new(hidden[1], out_dim, out_scale, vb.pp("l2"))?;
        Ok(Mlp {
            layers: [l0, l1, l2],
            slope,
            fused: true,
        })
    }

    pub fn forward(&self, x: &Tensor, grad: Grad) -> candle_core::Result<Tensor> {
        let h = leaky_relu(&self.layers[0].forward(x, grad)?, self.slope, self.fused)?;
        let h = leaky_relu(&self.layers[1].forward(&h, grad)?, self.slope, self.fused)?;
        self.layers[2].forward(&h, grad)
    }

    pub fn vars(&self) -> Vec<Var> {
        self.layers.iter().flat_map(Linear::vars).collect()
    }
}

/// Checks a slice of tensors is all finite; used on parameters after an update.
pub fn all_finite(t: &Tensor) -> candle_core::Result<bool> {
    let s = t
        .abs()?
        .sum_all()?
        .to_dtype(DType::F64)?
        .to_scalar::<f64>()?;
    Ok(s.is_finite())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fused_leaky_relu_matches_candle_forward_and_backward() {
        let dev = Device::Cpu;
        let x = Var::from_tensor(
            &Tensor::new(
                &[
                    [-2.0f32, -0.5, -1e-3, 0.5, 3.0],
                    [1.0, -1.0, 2.0, -3.0, 0.25],
                ],
                &dev,
            )
            .unwrap(),
        )
        .unwrap();
        let w = Tensor::new(
            &[[1.0f32, 2.0, 3.0, 4.0, 5.0], [-1.0, 0.5, 2.0, 1.5, -2.0]],
            &dev,
        )
        .unwrap();
        let mut results = vec![];
        for fused in [true, false] {
            let y = leaky_relu(x.as_tensor(), 0.1, fused).unwrap();
            let loss = (y * &w).unwrap().sum_all().unwrap();
            let g = loss.backward().unwrap();
            results.push((
                y_values(&leaky_relu(x.as_tensor(), 0.1, fused).unwrap()),
                y_values(g.get(x.as_tensor()).unwrap()),
            ));
        }
        assert_eq!(results[0].0, results[1].0);
        assert_eq!(results[0].1, results[1].1);
        assert_eq!(results[0].0[0], -0.2);
        assert_eq!(results[0].1[0], 0.1);
        // At exactly 0 candle_nn averages the two slopes; the fused op takes the negative slope, as PyTorch.
        let z = Var::from_tensor(&Tensor::new(&[0.0f32], &dev).unwrap()).unwrap();
        let g = leaky_relu(z.as_tensor(), 0.1, true)
            .unwrap()
            .sum_all()
            .unwrap()
            .backward()
            .unwrap();
        assert_eq!(y_values(g.get(z.as_tensor()).unwrap()), vec![0.1]);
    }

    fn y_values(t: &Tensor) -> Vec<f32> {
        t.flatten_all().unwrap().to_vec1().unwrap()
    }

    #[test]
    fn same_seed_builds_identical_parameters() {
        let dev = Device::Cpu;
        let build = |seed| {
            let vm = VarMap::new();
            let mlp = Mlp::new(7, [5, 4], 3, 0.01, 1.0, seeded_builder(&vm, seed, &dev)).unwrap();
            y_values(mlp.layers[1].weight.as_tensor())
        };
        assert_eq!(build(3), build(3));
        assert_ne!(build(3), build(4));
    }
}
