//! Running mean and variance of the observations, applied inside the policy so that the trainer and
//! the node feed raw observations and the statistics travel with the weights.

use candle_core::{Device, Tensor};

/// Per-dimension running statistics (Chan et al.'s parallel merge), kept in f64 on the host.
#[derive(Clone, Debug, PartialEq)]
pub struct ObsNormalizer {
    pub mean: Vec<f64>,
    pub var: Vec<f64>,
    pub count: f64,
    /// Normalised values are clipped to +-clip.
    pub clip: f64,
}

/// Count, mean and (population) variance of one batch of observations: what ranks of a
/// data-parallel run exchange so that every rank's normaliser is the one a single process would have.
#[derive(Clone, Debug, PartialEq)]
pub struct BatchMoments {
    pub count: f64,
    pub mean: Vec<f64>,
    pub var: Vec<f64>,
}

impl BatchMoments {
    /// The moments of `obs` (row-major, `rows x dim`), in two passes.
    pub fn of(obs: &[f32], d: usize) -> BatchMoments {
        let rows = obs.len() / d;
        let n = rows as f64;
        let mut mean = vec![0.0f64; d];
        let mut var = vec![0.0f64; d];
        if rows == 0 {
            return BatchMoments {
                count: 0.0,
                mean,
                var,
            };
        }
        for row in obs.chunks_exact(d) {
            for (m, &x) in mean.iter_mut().zip(row) {
                *m += x as f64;
            }
        }
        mean.iter_mut().for_each(|m| *m /= n);
        for row in obs.chunks_exact(d) {
            for ((v, &x), m) in var.iter_mut().zip(row).zip(&mean) {
                let dx = x as f64 - m;
                *v += dx * dx;
            }
        }
        var.iter_mut().for_each(|v| *v /= n);
        BatchMoments {
            count: n,
            mean,
            var,
        }
    }

    /// Flat `[count, mean.., var..]`, the form ranks exchange.
    pub fn to_flat(&self) -> Vec<f64> {
        let mut v = Vec::with_capacity(1 + 2 * self.mean.len());
        v.push(self.count);
        v.extend_from_slice(&self.mean);
        v.extend_from_slice(&self.var);
        v
    }

    /// The moments of the union of batches given flat and concatenated (rank order), by the same
    /// pairwise update the normaliser uses.
    pub fn combine_flat(flat: &[f64], d: usize) -> BatchMoments {
        let mut acc = ObsNormalizer::new(d, 0.0);
        for part in flat.chunks_exact(1 + 2 * d) {
            acc.merge(&BatchMoments {
                count: part[0],
                mean: part[1..1 + d].to_vec(),
                var: part[1 + d..].to_vec(),
            });
        }
        BatchMoments {
            count: acc.count,
            mean: acc.mean,
            var: acc.var,
        }
    }
}

/// Added to the variance before the square root, so constant dimensions map to 0, not NaN.
const VAR_EPS: f64 = 1e-5;

impl ObsNormalizer {
    pub fn new(dim: usize, clip: f64) -> ObsNormalizer {
        ObsNormalizer {
            mean: vec![0.0; dim],
            var: vec![1.0; dim],
            count: 0.0,
            clip,
        }
    }

    pub fn dim(&self) -> usize {
        self.mean.len()
    }

    /// Merges a batch of `rows` observations (row-major, `rows x dim`) into the statistics.
    pub fn update(&mut self, obs: &[f32]) {
        let batch = BatchMoments::of(obs, self.dim());
        self.merge(&batch);
    }

    /// Merges a batch's moments into the statistics (Chan et al.'s pairwise update).
    pub fn merge(&mut self, batch: &BatchMoments) {
        let d = self.dim();
        let n = batch.count;
        if n == 0.0 {
            return;
        }
        if self.count == 0.0 {
            self.mean = batch.mean.clone();
            self.var = batch.var.clone();
            self.count = n;
            return;
        }
        let total = self.count + n;
        for i in 0..d {
            let delta = batch.mean[i] - self.mean[i];
            let m2 = self.var[i] * self.count
                + batch.var[i] * n
                + delta * delta * self.count * n / total;
            self.mean[i] += delta * n / total;
            self.var[i] = m2 / total;
        }
        self.count = total;
    }

    /// The affine map as tensors: (x - mean) * inv_std, both [1, dim] f32.
    pub fn tensors(&self, dev: &Device) -> candle_core::Result<(Tensor, Tensor)> {
        let mean: Vec<f32> = self.mean.iter().map(|&m| m as f32).collect();
        let inv_std: Vec<f32> = self
            .var
            .iter()
            .map(|&v| (1.0 / (v + VAR_EPS).sqrt()) as f32)
            .collect();
        Ok((
            Tensor::from_vec(mean, (1, self.dim()), dev)?,
            Tensor::from_vec(inv_std, (1, self.dim()), dev)?,
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn merged_batches_equal_one_pass_statistics() {
        let data: Vec<f32> = (0..40)
            .map(|i| ((i * 37 % 11) as f32) * 0.5 - 1.0)
            .collect();
        let mut one = ObsNormalizer::new(2, 5.0);
        one.update(&data);
        let mut parts = ObsNormalizer::new(2, 5.0);
        parts.update(&data[..14]);
        parts.update(&data[14..30]);
        parts.update(&data[30..]);
        for i in 0..2 {
            assert!((one.mean[i] - parts.mean[i]).abs() < 1e-12);
            assert!((one.var[i] - parts.var[i]).abs() < 1e-12);
        }
        // Dimension 0 by hand: the even entries.
        let xs: Vec<f64> = data.iter().step_by(2).map(|&x| x as f64).collect();
        let m = xs.iter().sum::<f64>() / xs.len() as f64;
        let v = xs.iter().map(|x| (x - m) * (x - m)).sum::<f64>() / xs.len() as f64;
        assert!((one.mean[0] - m).abs() < 1e-12 && (one.var[0] - v).abs() < 1e-12);
        assert_eq!(one.count, 20.0);
    }

    /// What ranks do: each batch's moments, exchanged flat and combined, then merged once.
    #[test]
    fn combined_rank_moments_equal_the_whole_batch() {
        let data: Vec<f32> = (0..60)
            .map(|i| ((i * 53 % 17) as f32) * 0.25 - 2.0)
            .collect();
        let mut whole = ObsNormalizer::new(3, 5.0);
        whole.update(&data[..12]);
        whole.update(&data[12..]);
        let mut ranks = ObsNormalizer::new(3, 5.0);
        ranks.update(&data[..12]);
        let flat: Vec<f64> = [&data[12..36], &data[36..]]
            .iter()
            .flat_map(|p| BatchMoments::of(p, 3).to_flat())
            .collect();
        ranks.merge(&BatchMoments::combine_flat(&flat, 3));
        for i in 0..3 {
            assert!((whole.mean[i] - ranks.mean[i]).abs() < 1e-12, "mean {i}");
            assert!((whole.var[i] - ranks.var[i]).abs() < 1e-12, "var {i}");
        }
        assert_eq!(ranks.count, 20.0);
    }
}
