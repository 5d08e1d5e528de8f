//! The categorical head of discrete policies (the planner's five instructions, in the order of
//! `mujoban_levels::Action::ALL`): a linear layer to logits, and the distribution's
//! log-probabilities, seeded sampling and greedy choice.

use burn::module::Module;
use burn::nn::{Linear, LinearConfig};
use burn::tensor::activation::{log_softmax, softmax};
use burn::tensor::{Device, Int, Tensor, TensorData};
use mujoban_levels::Action;
use rand::Rng;
use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};

/// The shape of a [`CategoricalHead`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct CategoricalHeadConfig {
    /// Input features (default 256).
    pub input: usize,
    /// Number of choices (default 5, `Action::COUNT`).
    pub actions: usize,
}

impl Default for CategoricalHeadConfig {
    fn default() -> Self {
        Self {
            input: 256,
            actions: Action::COUNT,
        }
    }
}

impl CategoricalHeadConfig {
    /// Validates the config and builds the head on `device`.
    pub fn init(&self, device: &Device) -> Result<CategoricalHead> {
        for (field, value) in [
            ("categorical.input", self.input),
            ("categorical.actions", self.actions),
        ] {
            if value == 0 {
                return Err(Error::Config {
                    field,
                    value: "0".into(),
                    reason: "must be positive",
                });
            }
        }
        Ok(CategoricalHead {
            linear: LinearConfig::new(self.input, self.actions).init(device),
        })
    }
}

/// A linear layer to logits, built by [`CategoricalHeadConfig::init`].
#[derive(Module, Debug)]
pub struct CategoricalHead {
    linear: Linear,
}

impl CategoricalHead {
    /// The distribution over choices.
    ///
    /// # Shapes
    /// - `x`: `[B, input]`; output logits `[B, actions]`
    pub fn forward(&self, x: Tensor<2>) -> Categorical {
        Categorical {
            logits: self.linear.forward(x),
        }
    }
}

/// A batch of categorical distributions given by unnormalised logits.
#[derive(Debug, Clone)]
pub struct Categorical {
    /// Logits, `[B, N]`.
    pub logits: Tensor<2>,
}

impl Categorical {
    /// Log-probabilities (log-softmax of the logits), `[B, N]`.
    pub fn log_probs(&self) -> Tensor<2> {
        log_softmax(self.logits.clone(), 1)
    }

    /// Probabilities, `[B, N]`.
    pub fn probs(&self) -> Tensor<2> {
        softmax(self.logits.clone(), 1)
    }

    /// Log-probability of one chosen index per distribution, `[B]`.
    ///
    /// # Errors
    /// If `actions` does not hold one index below `N` per distribution.
    pub fn log_prob(&self, actions: &[usize]) -> Result<Tensor<1>> {
        let [b, n] = self.logits.dims();
        if actions.len() != b || actions.iter().any(|&a| a >= n) {
            return Err(Error::Shape {
                what: "categorical actions",
                expected: format!("{b} indices below {n}"),
                actual: format!("{actions:?}"),
            });
        }
        let idx: Vec<i64> = actions.iter().map(|&a| a as i64).collect();
        let idx = Tensor::<2, Int>::from_data(TensorData::new(idx, [b, 1]), &self.logits.device());
        Ok(self.log_probs().gather(1, idx).reshape([b]))
    }

    /// One index per distribution drawn from `rng` (inverse CDF on the host; deterministic for a
    /// seeded `rng`).
    pub fn sample<R: Rng>(&self, rng: &mut R) -> Vec<usize> {
        let [_, n] = self.logits.dims();
        let probs = host_values(self.probs());
        probs
            .chunks_exact(n)
            .map(|p| {
                let u: f32 = rng.random::<f32>() * p.iter().sum::<f32>();
                let mut acc = 0.0;
                p.iter()
                    .position(|&pi| {
                        acc += pi;
                        u < acc
                    })
                    .unwrap_or_else(|| p.iter().rposition(|&pi| pi > 0.0).unwrap_or(n - 1))
            })
            .collect()
    }

    /// The most likely index per distribution (the lowest on ties).
    pub fn greedy(&self) -> Vec<usize> {
        let [_, n] = self.logits.dims();
        host_values(self.logits.clone())
            .chunks_exact(n)
            .map(|l| (0..n).fold(0, |best, i| if l[i] > l[best] { i } else { best }))
            .collect()
    }

    /// The same distributions cut from the autodiff graph (targets, E-step weights).
    pub fn detach(&self) -> Categorical {
        Categorical {
            logits: self.logits.clone().detach(),
        }
    }

    /// Entropy of each distribution, `[B]`.
    pub fn entropy(&self) -> Tensor<1> {
        let [b, _] = self.logits.dims();
        (self.probs() * self.log_probs()).sum_dim(1).neg().reshape([b])
    }

    /// `KL(self || other)` of each pair, `[B]`.
    pub fn kl(&self, other: &Categorical) -> Tensor<1> {
        let [b, _] = self.logits.dims();
        (self.probs() * (self.log_probs() - other.log_probs()))
            .sum_dim(1)
            .reshape([b])
    }
}

fn host_values(t: Tensor<2>) -> Vec<f32> {
    t.into_data()
        .try_into_vec_as::<f32>()
        .expect("a float tensor converts to f32")
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::nn::params_without_grad;
    use burn::tensor::Distribution;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    fn fixed(device: &Device) -> Categorical {
        // Row 0: probabilities (0.1, 0.2, 0.3, 0.4, 0) up to the tiny last one; row 1: a tie.
        let p = [0.1f32, 0.2, 0.3, 0.4, 1e-12];
        let mut logits: Vec<f32> = p.iter().map(|x| x.ln()).collect();
        logits.extend([0.0, 2.0, 2.0, -1.0, 0.5]);
        Categorical {
            logits: Tensor::from_data(TensorData::new(logits, [2, 5]), device),
        }
    }

    #[test]
    fn head_has_one_logit_per_action() {
        let device = Device::flex();
        let head = CategoricalHeadConfig {
            input: 3,
            ..Default::default()
        }
        .init(&device)
        .unwrap();
        let d = head.forward(Tensor::<2>::ones([4, 3], &device));
        assert_eq!(d.logits.dims(), [4, Action::ALL.len()]);
        let sums: Vec<f32> = d.probs().sum_dim(1).into_data().try_into_vec_as::<f32>().unwrap();
        assert!(
            sums.iter().all(|s| (s - 1.0).abs() < 1e-5),
            "probabilities sum to {sums:?}"
        );
    }

    #[test]
    fn log_prob_greedy_entropy_and_kl() {
        let device = Device::flex();
        let d = fixed(&device);
        let lp: Vec<f32> = d
            .log_prob(&[2, 1])
            .unwrap()
            .into_data()
            .try_into_vec_as::<f32>()
            .unwrap();
        assert!(
            (lp[0] - 0.3f32.ln()).abs() < 1e-5,
            "log p(2) = {}, expected ln 0.3",
            lp[0]
        );
        assert!(d.log_prob(&[5, 0]).is_err());
        assert!(d.log_prob(&[0]).is_err());
        assert_eq!(d.greedy(), vec![3, 1]);
        let h: Vec<f32> = d.entropy().into_data().try_into_vec_as::<f32>().unwrap();
        let h_hand: f32 = [0.1f32, 0.2, 0.3, 0.4].iter().map(|p| -p * p.ln()).sum();
        assert!((h[0] - h_hand).abs() < 1e-5, "entropy {} vs {h_hand}", h[0]);
        let self_kl: f32 = d.kl(&d).abs().max().into_scalar();
        assert!(self_kl < 1e-6, "KL(p || p) = {self_kl}");
        let uniform = Categorical {
            logits: Tensor::zeros([2, 5], &device),
        };
        let kl: Vec<f32> = d.kl(&uniform).into_data().try_into_vec_as::<f32>().unwrap();
        let kl_hand = 5.0f32.ln() - h_hand;
        assert!(
            (kl[0] - kl_hand).abs() < 1e-5,
            "KL to uniform {} vs {kl_hand}",
            kl[0]
        );
    }

    #[test]
    fn seeded_samples_repeat_and_follow_the_probabilities() {
        let device = Device::flex();
        let n = 20_000;
        let logits: Vec<f32> = (0..n)
            .flat_map(|_| [0.1f32, 0.2, 0.3, 0.4, 1e-12].map(f32::ln))
            .collect();
        let d = Categorical {
            logits: Tensor::from_data(TensorData::new(logits, [n, 5]), &device),
        };
        let a = d.sample(&mut ChaCha8Rng::seed_from_u64(3));
        assert_eq!(
            a,
            d.sample(&mut ChaCha8Rng::seed_from_u64(3)),
            "same seed, different samples"
        );
        let mut counts = [0usize; 5];
        a.iter().for_each(|&i| counts[i] += 1);
        // Binomial standard error at p = 0.4, n = 20000 is 0.0035; allow 0.015.
        for (i, p) in [0.1f32, 0.2, 0.3, 0.4, 0.0].into_iter().enumerate() {
            let f = counts[i] as f32 / n as f32;
            assert!(
                (f - p).abs() < 0.015,
                "choice {i}: frequency {f} vs probability {p} ({counts:?})"
            );
        }
    }

    #[test]
    fn every_parameter_gets_a_gradient() {
        let device = Device::flex().autodiff();
        let head = CategoricalHeadConfig {
            input: 3,
            ..Default::default()
        }
        .init(&device)
        .unwrap();
        let d = head.forward(Tensor::<2>::random(
            [4, 3],
            Distribution::Normal(0.0, 1.0),
            &device,
        ));
        let grads = d.log_prob(&[0, 1, 2, 4]).unwrap().sum().backward();
        let missing = params_without_grad(&head, &grads);
        assert!(missing.is_empty(), "no gradient for {missing:?}");
    }
}
