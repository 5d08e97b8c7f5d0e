//! Data-parallel PPO (docs/cluster.md): K ranks, each stepping its own worlds, make together the update
//! one process with all their worlds would make. Every rank holds the same weights, optimiser and
//! random stream; the rollout's samples stay where they were collected. A minibatch is the one the
//! single process would draw (the same shuffle of the global sample indices), each rank computing its
//! share of the loss over its own samples ([`Reduce::Shard`](super::Reduce)) and the gradients summed
//! over the ranks in one flat buffer. Sums in another order differ from the single process's in the
//! last bits of f32, nothing else.

use candle_core::backprop::GradStore;
use candle_core::{Tensor, Var};

use super::adam::SummedGrads;
use crate::collective::Collective;
use crate::Result;

/// Where one rank's samples sit among all ranks': sample `t * rows * size + rank * rows + row` of the
/// single process is this rank's local sample `t * rows + row` (time-major rollouts, rank-major rows).
#[derive(Clone, Copy, Debug)]
pub struct Layout {
    /// Rows (characters) each rank steps.
    pub rows: usize,
    pub rank: usize,
    pub size: usize,
}

impl Layout {
    pub fn of(comm: &dyn Collective, rows: usize) -> Layout {
        Layout {
            rows,
            rank: comm.rank(),
            size: comm.size(),
        }
    }

    /// This rank's local indices of a minibatch of global sample indices, in the minibatch's order.
    pub fn local_indices(&self, global: &[u32]) -> Vec<u32> {
        let total_rows = self.rows * self.size;
        global
            .iter()
            .filter_map(|&i| {
                let (t, row) = (i as usize / total_rows, i as usize % total_rows);
                (row / self.rows == self.rank).then(|| (t * self.rows + row % self.rows) as u32)
            })
            .collect()
    }
}

/// Mean and (population) standard deviation of a minibatch's advantages spread over the ranks, in two
/// passes as the single process computes them. `local` is this rank's share (`None`: no sample here),
/// `n` the whole minibatch's size.
pub fn advantage_moments(
    local: Option<&Tensor>,
    n: usize,
    comm: &dyn Collective,
) -> Result<(f64, f64)> {
    let mut sum = [match local {
        Some(a) => a
            .sum_all()?
            .to_dtype(candle_core::DType::F64)?
            .to_scalar::<f64>()?,
        None => 0.0,
    }];
    comm.sum_f64(&mut sum);
    let mean = sum[0] / n as f64;
    let mut sq = [match local {
        Some(a) => a
            .to_dtype(candle_core::DType::F64)?
            .affine(1.0, -mean)?
            .sqr()?
            .sum_all()?
            .to_scalar::<f64>()?,
        None => 0.0,
    }];
    comm.sum_f64(&mut sq);
    Ok((mean, (sq[0] / n as f64).sqrt()))
}

/// The gradients of `params` summed over the ranks, together with `extra` (figures to sum alongside
/// them, e.g. the loss terms), in one all-reduce. `local` is `None` on a rank without a sample in this
/// minibatch (it adds zeros). A parameter no rank has a gradient for stays without one, as with one
/// process.
pub fn sum_gradients(
    params: &[(String, Var)],
    local: Option<&GradStore>,
    extra: &mut [f64],
    comm: &dyn Collective,
) -> Result<SummedGrads> {
    let sizes: Vec<usize> = params
        .iter()
        .map(|(_, v)| v.as_tensor().elem_count())
        .collect();
    let total: usize = sizes.iter().sum();
    // [gradients.., one presence count per parameter.., extra..], all f32 but `extra` (f64 apart).
    let mut flat = vec![0.0f32; total + params.len()];
    let mut at = 0;
    for (k, ((_, var), &len)) in params.iter().zip(&sizes).enumerate() {
        if let Some(g) = local.and_then(|s| s.get(var.as_tensor())) {
            let values: Vec<f32> = g.flatten_all()?.to_vec1()?;
            flat[at..at + len].copy_from_slice(&values);
            flat[total + k] = 1.0;
        }
        at += len;
    }
    comm.sum_f32(&mut flat);
    comm.sum_f64(extra);
    let mut summed = SummedGrads::default();
    let mut at = 0;
    for (k, ((_, var), &len)) in params.iter().zip(&sizes).enumerate() {
        if flat[total + k] > 0.0 {
            let t = var.as_tensor();
            let g = Tensor::from_slice(&flat[at..at + len], t.shape(), t.device())?;
            summed.0.insert(t.id(), g);
        }
        at += len;
    }
    Ok(summed)
}

/// A 64-bit FNV-1a hash of the weights, to check at every checkpoint that all ranks still hold the
/// same policy (a rank that drifted would otherwise go on training something else unnoticed).
pub fn weights_hash(tensors: &[(String, Tensor)]) -> Result<u64> {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for (name, t) in tensors {
        let bytes = name.as_bytes().iter().copied();
        let values: Vec<f32> = t
            .flatten_all()?
            .to_dtype(candle_core::DType::F32)?
            .to_vec1()?;
        for b in bytes.chain(values.iter().flat_map(|v| v.to_le_bytes())) {
            h ^= b as u64;
            h = h.wrapping_mul(0x0100_0000_01b3);
        }
    }
    Ok(h)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Two ranks of two rows, two steps: the single process's samples 0..8 are rank 0's rows at
    /// 0, 1, 4, 5 and rank 1's at 2, 3, 6, 7, each stored time-major in its own rollout.
    #[test]
    fn local_indices_find_each_rank_its_samples() {
        let minibatch = [7, 0, 5, 2, 4];
        assert_eq!(
            Layout {
                rows: 2,
                rank: 0,
                size: 2
            }
            .local_indices(&minibatch),
            vec![0, 3, 2]
        );
        assert_eq!(
            Layout {
                rows: 2,
                rank: 1,
                size: 2
            }
            .local_indices(&minibatch),
            vec![3, 0]
        );
        // One rank: the identity.
        assert_eq!(
            Layout {
                rows: 4,
                rank: 0,
                size: 1
            }
            .local_indices(&minibatch),
            minibatch.to_vec()
        );
    }
}
