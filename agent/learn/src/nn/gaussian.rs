//! The diagonal Gaussian policy head of the controller: a linear layer to a mean and a
//! standard deviation per action dimension.
//!
//! Choice: the Gaussian is *not* tanh-squashed. Its mean is bounded by a tanh to the action
//! range `[-1, 1]` and its samples are clipped to that range when executed
//! ([`clip_actions`]); log-probabilities are of the unclipped samples. This keeps the
//! Gaussian's KL divergences in closed form, which MPO's decoupled mean and standard-deviation
//! constraints need (Acme's MPO does the same: a Gaussian head, actions clipped to the spec).

use burn::module::Module;
use burn::nn::{Linear, LinearConfig};
use burn::tensor::activation::{softplus, tanh};
use burn::tensor::{Device, Tensor, TensorData};
use rand::Rng;
use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};

/// The bound of every action dimension: executed actions lie in `[-ACTION_BOUND, ACTION_BOUND]`.
pub const ACTION_BOUND: f32 = 1.0;

/// The shape of a [`GaussianHead`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct GaussianHeadConfig {
    /// Input features (default 256).
    pub input: usize,
    /// Action dimensions (default 2: the walker's roll and steer actuators).
    pub actions: usize,
    /// Standard deviation for a zero pre-activation, i.e. about the initial one (default 0.7).
    pub init_std: f32,
    /// Floor added to every standard deviation (default 1e-4).
    pub min_std: f32,
    /// Bound the mean to `[-1, 1]` with a tanh (default `true`).
    pub tanh_mean: bool,
}

impl Default for GaussianHeadConfig {
    fn default() -> Self {
        Self {
            input: 256,
            actions: 2,
            init_std: 0.7,
            min_std: 1e-4,
            tanh_mean: true,
        }
    }
}

impl GaussianHeadConfig {
    /// Validates the config and builds the head on `device`.
    pub fn init(&self, device: &Device) -> Result<GaussianHead> {
        for (field, value) in [("gaussian.input", self.input), ("gaussian.actions", self.actions)] {
            if value == 0 {
                return Err(Error::Config {
                    field,
                    value: "0".into(),
                    reason: "must be positive",
                });
            }
        }
        for (field, value) in [
            ("gaussian.init_std", self.init_std),
            ("gaussian.min_std", self.min_std),
        ] {
            if !(value.is_finite() && value >= 0.0) || (field == "gaussian.init_std" && value == 0.0) {
                return Err(Error::Config {
                    field,
                    value: value.to_string(),
                    reason: "must be finite and positive",
                });
            }
        }
        Ok(GaussianHead {
            linear: LinearConfig::new(self.input, 2 * self.actions).init(device),
            actions: self.actions,
            std_scale: self.init_std / std::f32::consts::LN_2,
            min_std: self.min_std,
            tanh_mean: self.tanh_mean,
        })
    }
}

/// A diagonal Gaussian head built by [`GaussianHeadConfig::init`].
#[derive(Module, Debug)]
pub struct GaussianHead {
    linear: Linear,
    actions: usize,
    std_scale: f32,
    min_std: f32,
    tanh_mean: bool,
}

impl GaussianHead {
    /// The action distribution: `mean = tanh(z_mean)`, `std = softplus(z_std) * init_std / ln 2
    /// + min_std`.
    ///
    /// # Shapes
    /// - `x`: `[B, input]`
    /// - output: mean and std `[B, actions]`
    pub fn forward(&self, x: Tensor<2>) -> DiagGaussian {
        let z = self.linear.forward(x);
        let mean = z.clone().narrow(1, 0, self.actions);
        let mean = if self.tanh_mean { tanh(mean) } else { mean };
        let std = softplus(z.narrow(1, self.actions, self.actions), 1.0)
            .mul_scalar(self.std_scale)
            .add_scalar(self.min_std);
        DiagGaussian { mean, std }
    }
}

/// A batch of diagonal Gaussians.
#[derive(Debug, Clone)]
pub struct DiagGaussian {
    /// Means, `[B, A]`.
    pub mean: Tensor<2>,
    /// Standard deviations (positive), `[B, A]`.
    pub std: Tensor<2>,
}

impl DiagGaussian {
    /// Log-density of one action per distribution, summed over dimensions.
    ///
    /// # Shapes
    /// - `actions`: `[B, A]`; output: `[B]`
    pub fn log_prob(&self, actions: Tensor<2>) -> Tensor<1> {
        let [b, a] = actions.dims();
        self.log_prob_samples(actions.reshape([1, b, a])).reshape([b])
    }

    /// Log-density of `N` actions per distribution (the MPO E-step's samples).
    ///
    /// # Shapes
    /// - `actions`: `[N, B, A]`; output: `[N, B]`
    pub fn log_prob_samples(&self, actions: Tensor<3>) -> Tensor<2> {
        let [n, b, a] = actions.dims();
        let mean = self.mean.clone().unsqueeze_dim::<3>(0).expand([n, b, a]);
        let std = self.std.clone().unsqueeze_dim::<3>(0).expand([n, b, a]);
        let z = (actions - mean) / std.clone();
        let per_dim = (z.powf_scalar(2.0).mul_scalar(-0.5) - std.log())
            .sub_scalar(0.5 * (2.0 * std::f32::consts::PI).ln());
        per_dim.sum_dim(2).reshape([n, b])
    }

    /// `N` samples per distribution, `mean + std * eps` with `eps` drawn from `rng`
    /// (reparameterised: gradients flow to mean and std; detach them where they should not).
    ///
    /// # Shapes
    /// - output: `[N, B, A]`
    pub fn sample<R: Rng>(&self, n: usize, rng: &mut R) -> Tensor<3> {
        let [b, a] = self.mean.dims();
        let eps = Tensor::<3>::from_data(
            TensorData::new(standard_normal(n * b * a, rng), [n, b, a]),
            &self.mean.device(),
        );
        let mean = self.mean.clone().unsqueeze_dim::<3>(0).expand([n, b, a]);
        let std = self.std.clone().unsqueeze_dim::<3>(0).expand([n, b, a]);
        mean + std * eps
    }

    /// The same distributions cut from the autodiff graph (targets, E-step weights).
    pub fn detach(&self) -> DiagGaussian {
        DiagGaussian {
            mean: self.mean.clone().detach(),
            std: self.std.clone().detach(),
        }
    }

    /// The most likely action, the mean, `[B, A]`.
    pub fn mode(&self) -> Tensor<2> {
        self.mean.clone()
    }

    /// Entropy of each distribution, `[B]`.
    pub fn entropy(&self) -> Tensor<1> {
        let [b, _] = self.std.dims();
        let per_dim = self
            .std
            .clone()
            .log()
            .add_scalar(0.5 + 0.5 * (2.0 * std::f32::consts::PI).ln());
        per_dim.sum_dim(1).reshape([b])
    }

    /// `KL(self || other)` per dimension, `[B, A]`; MPO's decoupled constraints build their two
    /// KLs from it by mixing one distribution's mean with the other's std.
    pub fn kl_per_dim(&self, other: &DiagGaussian) -> Tensor<2> {
        let var_ratio = (self.std.clone() / other.std.clone()).powf_scalar(2.0);
        let mean_term = ((self.mean.clone() - other.mean.clone()) / other.std.clone()).powf_scalar(2.0);
        (var_ratio.clone() + mean_term - var_ratio.log())
            .sub_scalar(1.0)
            .mul_scalar(0.5)
    }
}

/// Actions clipped to `[-ACTION_BOUND, ACTION_BOUND]`, as executed.
pub fn clip_actions<const D: usize>(actions: Tensor<D>) -> Tensor<D> {
    actions.clamp(-ACTION_BOUND, ACTION_BOUND)
}

/// `n` standard normal floats from `rng` (Box-Muller in f64), deterministic for a seeded `rng`.
pub fn standard_normal<R: Rng>(n: usize, rng: &mut R) -> Vec<f32> {
    let mut out = Vec::with_capacity(n + 1);
    while out.len() < n {
        let u1: f64 = 1.0 - rng.random::<f64>(); // (0, 1]: ln stays finite
        let u2: f64 = rng.random::<f64>();
        let r = (-2.0 * u1.ln()).sqrt();
        let (sin, cos) = (std::f64::consts::TAU * u2).sin_cos();
        out.push((r * cos) as f32);
        out.push((r * sin) as f32);
    }
    out.truncate(n);
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::nn::params_without_grad;
    use burn::tensor::Distribution;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    fn fixed(device: &Device) -> DiagGaussian {
        DiagGaussian {
            mean: Tensor::from_data(TensorData::new(vec![0.5f32, -0.2], [1, 2]), device),
            std: Tensor::from_data(TensorData::new(vec![0.3f32, 1.5], [1, 2]), device),
        }
    }

    #[test]
    fn head_shapes_and_bounds() {
        let device = Device::flex();
        let config = GaussianHeadConfig {
            input: 4,
            actions: 3,
            ..Default::default()
        };
        let head = config.init(&device).unwrap();
        let d = head.forward(Tensor::<2>::random(
            [5, 4],
            Distribution::Normal(0.0, 3.0),
            &device,
        ));
        assert_eq!(d.mean.dims(), [5, 3]);
        assert_eq!(d.std.dims(), [5, 3]);
        let max_mean: f32 = d.mean.clone().abs().max().into_scalar();
        let min_std: f32 = d.std.clone().min().into_scalar();
        assert!(max_mean <= 1.0, "tanh mean out of [-1, 1]: {max_mean}");
        assert!(
            min_std >= config.min_std,
            "std {min_std} below the floor {}",
            config.min_std
        );
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        let samples = d.sample(7, &mut rng);
        assert_eq!(samples.dims(), [7, 5, 3]);
        assert_eq!(d.log_prob_samples(samples.clone()).dims(), [7, 5]);
        let clipped: f32 = clip_actions(samples).abs().max().into_scalar();
        assert!(clipped <= ACTION_BOUND, "clipped action {clipped} out of bounds");
        assert!(
            GaussianHeadConfig {
                init_std: 0.0,
                ..config.clone()
            }
            .init(&device)
            .is_err()
        );
    }

    #[test]
    fn log_prob_entropy_and_kl_match_the_formulas() {
        let device = Device::flex();
        let d = fixed(&device);
        let a = Tensor::<2>::from_data(TensorData::new(vec![0.2f32, 1.0], [1, 2]), &device);
        let half_ln_2pi = 0.5 * (2.0 * std::f32::consts::PI).ln();
        let by_hand = [(0.2f32, 0.5f32, 0.3f32), (1.0, -0.2, 1.5)]
            .iter()
            .map(|&(x, m, s)| -0.5 * ((x - m) / s).powi(2) - s.ln() - half_ln_2pi)
            .sum::<f32>();
        let lp: f32 = d.log_prob(a).into_scalar();
        assert!((lp - by_hand).abs() < 1e-5, "log_prob {lp}, by hand {by_hand}");
        let h: f32 = d.entropy().into_scalar();
        let h_hand = 0.3f32.ln() + 1.5f32.ln() + 2.0 * (0.5 + half_ln_2pi);
        assert!((h - h_hand).abs() < 1e-5, "entropy {h}, by hand {h_hand}");
        let self_kl: f32 = d.kl_per_dim(&d).abs().max().into_scalar();
        assert!(self_kl < 1e-6, "KL(p || p) = {self_kl}");
        // KL(N(0.5, 0.3) || N(0, 0.6)) = ln 2 + (0.09 + 0.25) / 0.72 - 0.5.
        let other = DiagGaussian {
            mean: d.mean.clone().mul_scalar(0.0),
            std: d.std.clone().mul_scalar(2.0),
        };
        let kl: Vec<f32> = d.kl_per_dim(&other).into_data().try_into_vec_as::<f32>().unwrap();
        let kl_hand = std::f32::consts::LN_2 + 0.34 / 0.72 - 0.5;
        assert!((kl[0] - kl_hand).abs() < 1e-5, "KL {}, by hand {kl_hand}", kl[0]);
    }

    #[test]
    fn seeded_samples_repeat_and_have_the_right_moments() {
        let device = Device::flex();
        let d = fixed(&device);
        let draw = |seed| d.sample(4000, &mut ChaCha8Rng::seed_from_u64(seed));
        let (a, b) = (draw(7), draw(7));
        let same: f32 = (a.clone() - b).abs().max().into_scalar();
        assert_eq!(same, 0.0, "same seed gave different samples");
        let mean: Vec<f32> = a
            .clone()
            .mean_dim(0)
            .into_data()
            .try_into_vec_as::<f32>()
            .unwrap();
        let var: Vec<f32> = (a - d.mean.clone().unsqueeze_dim::<3>(0))
            .powf_scalar(2.0)
            .mean_dim(0)
            .into_data()
            .try_into_vec_as::<f32>()
            .unwrap();
        // 4000 samples: the standard error of the mean is std / 63; allow 4 of them.
        for (i, (m, s)) in [(0.5f32, 0.3f32), (-0.2, 1.5)].into_iter().enumerate() {
            assert!(
                (mean[i] - m).abs() < 4.0 * s / 63.0,
                "dim {i}: sample mean {} vs {m}",
                mean[i]
            );
            assert!(
                (var[i].sqrt() - s).abs() < 0.05 * s,
                "dim {i}: sample std {} vs {s}",
                var[i].sqrt()
            );
        }
    }

    #[test]
    fn every_parameter_gets_a_gradient() {
        let device = Device::flex().autodiff();
        let head = GaussianHeadConfig {
            input: 4,
            actions: 2,
            ..Default::default()
        }
        .init(&device)
        .unwrap();
        let d = head.forward(Tensor::<2>::random(
            [3, 4],
            Distribution::Normal(0.0, 1.0),
            &device,
        ));
        let actions = Tensor::<2>::random([3, 2], Distribution::Normal(0.0, 1.0), &device);
        let grads = d.log_prob(actions).sum().backward();
        let missing = params_without_grad(&head, &grads);
        assert!(missing.is_empty(), "no gradient for {missing:?}");
    }
}
