//! MPO losses (Abdolmaleki et al. 2018, with the decoupled Gaussian KL of "Relative Entropy
//! Regularized Policy Iteration"), as pure functions of tensors. LEARNING.md sections 1-4 give
//! the equations these implement term by term.
//!
//! # Shape legend
//! - `B`: states in the batch;
//! - `N`: actions sampled per state (continuous E-step);
//! - `D`: action dimensions (continuous);
//! - `A`: discrete actions (5 for the abstract Sokoban action space);
//! - `T`: time steps of a sequence.
//!
//! How the parts connect: the learner evaluates its networks, hands the outputs to
//! [`continuous_loss`] or [`discrete_loss`] together with the dual variables ([`Duals`]), and
//! backpropagates the sum of the returned loss and its critic loss (targets from
//! [`nstep_target`] or [`retrace_targets`]); [`clip_global_norm`] then bounds the gradient
//! before the optimiser step.

mod clip;
mod continuous;
mod discrete;
mod duals;
mod gaussian;
mod targets;

pub use clip::clip_global_norm;
pub use continuous::{ContinuousInputs, continuous_loss};
pub use discrete::{DiscreteInputs, discrete_loss};
pub use duals::{Duals, inverse_softplus};
pub use targets::{RetraceInputs, nstep_target, retrace_targets};

use crate::error::{Error, Result};
use burn::prelude::*;
use serde::{Deserialize, Serialize};

/// Smallest value a dual variable can take: `softplus(raw) + MIN_DUAL` (LEARNING.md section 2).
pub const MIN_DUAL: f32 = 1e-8;

/// Hyperparameters of the MPO policy improvement (AGENT.md section 8; Acme's defaults).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct MpoConfig {
    /// KL bound of the E-step, the temperature's constraint (default 0.1, nats).
    pub epsilon: f32,
    /// Bound of the mean KL; the categorical KL for discrete policies (default 0.0025, nats).
    pub epsilon_mean: f32,
    /// Bound of the standard-deviation KL, continuous only (default 1e-6, nats).
    pub epsilon_std: f32,
    /// Actions sampled per state in the continuous E-step (default 20).
    pub action_samples: usize,
    /// Initial temperature eta (default 10, in units of Q).
    pub init_temperature: f32,
    /// Initial Lagrange multiplier of the mean (or categorical) KL (default 10).
    pub init_alpha_mean: f32,
    /// Initial Lagrange multiplier of the standard-deviation KL (default 1000).
    pub init_alpha_std: f32,
}

impl Default for MpoConfig {
    fn default() -> Self {
        MpoConfig {
            epsilon: 0.1,
            epsilon_mean: 0.0025,
            epsilon_std: 1e-6,
            action_samples: 20,
            init_temperature: 10.0,
            init_alpha_mean: 10.0,
            init_alpha_std: 1000.0,
        }
    }
}

impl MpoConfig {
    /// Checks every field once; the losses assume a validated config.
    pub fn validate(&self) -> Result<()> {
        let positive = [
            ("mpo.epsilon", self.epsilon),
            ("mpo.epsilon_mean", self.epsilon_mean),
            ("mpo.epsilon_std", self.epsilon_std),
            ("mpo.init_temperature", self.init_temperature),
            ("mpo.init_alpha_mean", self.init_alpha_mean),
            ("mpo.init_alpha_std", self.init_alpha_std),
        ];
        for (field, value) in positive {
            if !(value.is_finite() && value > 0.0) {
                return Err(Error::Config {
                    field,
                    value: value.to_string(),
                    reason: "must be finite and > 0",
                });
            }
        }
        if self.action_samples == 0 {
            return Err(Error::Config {
                field: "mpo.action_samples",
                value: "0".into(),
                reason: "must be >= 1",
            });
        }
        Ok(())
    }
}

/// The MPO loss of one batch and the figures worth logging.
#[derive(Clone, Debug)]
pub struct MpoLoss {
    /// `L_eta + L_pi + L_alpha`, shape `[1]`: backpropagate this (plus the critic loss).
    pub total: Tensor<1>,
    /// Scalars read back from the batch, for the metrics.
    pub stats: MpoStats,
}

/// Scalar figures of one MPO loss evaluation (the metric names of [`crate::run::Metric`]).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct MpoStats {
    /// The temperature dual loss `L_eta`.
    pub loss_temperature: f32,
    /// The policy loss `L_pi` (weighted log-likelihood plus the KL penalties).
    pub loss_policy: f32,
    /// The multipliers' loss `L_alpha`.
    pub loss_alpha: f32,
    /// The temperature eta.
    pub temperature: f32,
    /// The mean (or categorical) KL multiplier.
    pub alpha_mean: f32,
    /// The standard-deviation KL multiplier (0 for discrete policies).
    pub alpha_std: f32,
    /// The mean (or categorical) KL, averaged over states.
    pub kl_mean: f32,
    /// The standard-deviation KL, averaged over states (0 for discrete policies).
    pub kl_std: f32,
    /// KL of the E-step weights from uniform (continuous) or from `pi'` (discrete), mean over
    /// states: how far the non-parametric policy moved; it should stay near `epsilon`.
    pub kl_q: f32,
}

impl MpoStats {
    /// The figures every MPO loss has, as metrics (the standard-deviation multiplier and KL,
    /// continuous only, are left to the caller).
    pub fn metrics(&self) -> Vec<(crate::run::Metric, f64)> {
        use crate::run::Metric;
        vec![
            (Metric::LossPolicy, self.loss_policy as f64),
            (Metric::LossTemperature, self.loss_temperature as f64),
            (Metric::LossAlpha, self.loss_alpha as f64),
            (Metric::Temperature, self.temperature as f64),
            (Metric::AlphaMean, self.alpha_mean as f64),
            (Metric::KlMean, self.kl_mean as f64),
            (Metric::KlQ, self.kl_q as f64),
        ]
    }
}

/// `logsumexp` along `dim`, keeping the dimension; stable for large inputs.
pub(crate) fn logsumexp<const D: usize>(x: Tensor<D>, dim: usize) -> Tensor<D> {
    let max = x.clone().max_dim(dim).detach();
    (x - max.clone()).exp().sum_dim(dim).log() + max
}

/// The single value of a one-element tensor.
pub(crate) fn scalar<const D: usize>(x: Tensor<D>) -> f32 {
    x.into_scalar::<f32>()
}
