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

/// Added to the variance before the square root, so constant dimensions map to 0, not NaN.
const VAR_EPS: f64 = 1e-5;

impl ObsNormalizer {
    pub fn new(dim: usize, clip: f64) -> ObsNormalizer {
        ObsNormalizer { mean: vec![0.0; dim], var: vec![1.0; dim], count: 0.0, clip }
    }

    pub fn dim(&self) -> usize {
        self.mean.len()
    }

    /// Merges a batch of `rows` observations (row-major, `rows x dim`) into the statistics.
    pub fn update(&mut self, obs: &[f32]) {
        let d = self.dim();
        let rows = obs.len() / d;
        if rows == 0 {
            return;
        }
        let n = rows as f64;
        let mut bmean = vec![0.0f64; d];
        for row in obs.chunks_exact(d) {
            for (m, &x) in bmean.iter_mut().zip(row) {
                *m += x as f64;
            }
        }
        bmean.iter_mut().for_each(|m| *m /= n);
        let mut bvar = vec![0.0f64; d];
        for row in obs.chunks_exact(d) {
            for ((v, &x), m) in bvar.iter_mut().zip(row).zip(&bmean) {
                let dx = x as f64 - m;
                *v += dx * dx;
            }
        }
        bvar.iter_mut().for_each(|v| *v /= n);
        if self.count == 0.0 {
            self.mean = bmean;
            self.var = bvar;
            self.count = n;
            return;
        }
        let total = self.count + n;
        for i in 0..d {
            let delta = bmean[i] - self.mean[i];
            let m2 = self.var[i] * self.count + bvar[i] * n + delta * delta * self.count * n / total;
            self.mean[i] += delta * n / total;
            self.var[i] = m2 / total;
        }
        self.count = total;
    }

    /// The affine map as tensors: (x - mean) * inv_std, both [1, dim] f32.
    pub fn tensors(&self, dev: &Device) -> candle_core::Result<(Tensor, Tensor)> {
        let mean: Vec<f32> = self.mean.iter().map(|&m| m as f32).collect();
        let inv_std: Vec<f32> = self.var.iter().map(|&v| (1.0 / (v + VAR_EPS).sqrt()) as f32).collect();
        Ok((Tensor::from_vec(mean, (1, self.dim()), dev)?, Tensor::from_vec(inv_std, (1, self.dim()), dev)?))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn merged_batches_equal_one_pass_statistics() {
        let data: Vec<f32> = (0..40).map(|i| ((i * 37 % 11) as f32) * 0.5 - 1.0).collect();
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
}
