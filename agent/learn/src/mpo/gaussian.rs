//! The two halves of the Gaussian KL that decoupled MPO constrains separately (LEARNING.md
//! section 2), built from [`DiagGaussian::kl_per_dim`] by mixing one distribution's mean with
//! the other's standard deviation.

use crate::nn::DiagGaussian;
use burn::prelude::*;

/// `KL_mu = sum_d (mu'_d - mu_d)^2 / (2 sigma'_d^2)` per state: the KL from `target` to the
/// Gaussian with the online mean and the target's std. `[B]`.
pub(crate) fn kl_mean(target: &DiagGaussian, online: &DiagGaussian) -> Tensor<1> {
    let pi_mu = DiagGaussian {
        mean: online.mean.clone(),
        std: target.std.clone(),
    };
    target.kl_per_dim(&pi_mu).sum_dim(1).squeeze_dim::<1>(1)
}

/// `KL_sigma = sum_d [ln(sigma_d / sigma'_d) + sigma'_d^2 / (2 sigma_d^2) - 1/2]` per state:
/// the KL from `target` to the Gaussian with the target mean and the online std. `[B]`.
pub(crate) fn kl_std(target: &DiagGaussian, online: &DiagGaussian) -> Tensor<1> {
    let pi_sigma = DiagGaussian {
        mean: target.mean.clone(),
        std: online.std.clone(),
    };
    target.kl_per_dim(&pi_sigma).sum_dim(1).squeeze_dim::<1>(1)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn gaussian(mean: [[f32; 2]; 1], std: [[f32; 2]; 1]) -> DiagGaussian {
        let device = Device::flex();
        DiagGaussian {
            mean: Tensor::from_floats(mean, &device),
            std: Tensor::from_floats(std, &device),
        }
    }

    /// Hand values: dimension 0 moves the mean by 1 at target std 1 (KL_mu 1/2) and doubles
    /// the std (KL_sigma ln 2 + 1/8 - 1/2); dimension 1 halves the std at equal means
    /// (KL_sigma ln(1/2) + 2 - 1/2).
    #[test]
    fn kl_terms_by_hand() {
        let target = gaussian([[0.0, 1.0]], [[1.0, 2.0]]);
        let online = gaussian([[1.0, 1.0]], [[2.0, 1.0]]);
        let km = kl_mean(&target, &online).into_scalar::<f32>();
        let ks = kl_std(&target, &online).into_scalar::<f32>();
        let want_ks = (2f32.ln() + 0.125 - 0.5) + (0.5f32.ln() + 2.0 - 0.5);
        assert!((km - 0.5).abs() < 1e-6, "KL_mu {km}, want 0.5");
        assert!((ks - want_ks).abs() < 1e-6, "KL_sigma {ks}, want {want_ks}");
        assert_eq!(kl_mean(&target, &target).into_scalar::<f32>(), 0.0);
        assert_eq!(kl_std(&target, &target).into_scalar::<f32>(), 0.0);
    }
}
