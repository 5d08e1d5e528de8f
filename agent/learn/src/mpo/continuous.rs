//! Continuous MPO with a diagonal Gaussian policy and decoupled mean / std KL constraints
//! (LEARNING.md section 2).

use super::gaussian::{kl_mean, kl_std};
use super::{Duals, MpoConfig, MpoLoss, MpoStats, logsumexp, scalar};
use crate::nn::DiagGaussian;
use burn::prelude::*;
use burn::tensor::activation::softmax;

/// What the continuous loss needs from the networks.
///
/// # Shapes
/// - `q`: `[N, B]`, `Q'(s_i, a_ij)` from the target critic;
/// - `actions`: `[N, B, D]`, `a_ij ~ pi'(.|s_i)` (the layout of [`DiagGaussian::sample`]);
/// - `online`, `target`: Gaussians over `[B, D]` (the target one is detached here).
#[derive(Clone, Debug)]
pub struct ContinuousInputs {
    /// Target critic values of the sampled actions.
    pub q: Tensor<2>,
    /// The sampled actions.
    pub actions: Tensor<3>,
    /// The online policy `pi_theta` (carries the gradient).
    pub online: DiagGaussian,
    /// The target policy `pi'` that sampled the actions.
    pub target: DiagGaussian,
}

/// The continuous MPO loss `L_eta + L_pi + L_alpha` with gradients flowing to the online policy
/// (through `L_pi`) and to the duals (through `L_eta` and `L_alpha`); the E-step weights are
/// returned detached as `[N, B]` next to the loss.
pub fn continuous_loss(inputs: ContinuousInputs, duals: &Duals, config: &MpoConfig) -> (MpoLoss, Tensor<2>) {
    let ContinuousInputs {
        q,
        actions,
        online,
        target,
    } = inputs;
    let q = q.detach();
    let actions = actions.detach();
    let target = DiagGaussian {
        mean: target.mean.detach(),
        std: target.std.detach(),
    };
    let [n, _] = q.dims();

    // E-step: q_ij = softmax_j(Q_ij / eta), with the temperature held fixed.
    let eta = duals.eta(); // [1]
    let eta_2d = eta.clone().unsqueeze_dim::<2>(0); // [1, 1]
    let weights = softmax(q.clone() / eta_2d.clone().detach(), 0).detach(); // [N, B]

    // Temperature dual: eta * eps + eta * mean_i [logsumexp_j(Q_ij / eta) - ln N].
    let lse = logsumexp(q / eta_2d, 0).mean().sub_scalar((n as f32).ln()); // [1]
    let loss_temperature = eta.clone().mul_scalar(config.epsilon) + eta.clone() * lse;

    // M-step with the decoupled policies pi_mu = N(mu, sigma') and pi_sigma = N(mu', sigma).
    let pi_mu = DiagGaussian {
        mean: online.mean.clone(),
        std: target.std.clone(),
    };
    let pi_sigma = DiagGaussian {
        mean: target.mean.clone(),
        std: online.std.clone(),
    };
    let log_prob = pi_mu.log_prob_samples(actions.clone()) + pi_sigma.log_prob_samples(actions); // [N, B]
    let loss_mle = (weights.clone() * log_prob).sum_dim(0).mean().neg(); // [1]
    let kl_mu = kl_mean(&target, &online).mean(); // [1]
    let kl_sigma = kl_std(&target, &online).mean();
    let alpha_mu = duals.alpha_mean();
    let alpha_sigma = duals.alpha_std();
    let loss_policy = loss_mle
        + alpha_mu.clone().detach() * kl_mu.clone()
        + alpha_sigma.clone().detach() * kl_sigma.clone();

    // Lagrange multipliers: alpha grows while its KL exceeds the bound.
    let loss_alpha = alpha_mu.clone() * (kl_mu.clone().detach().neg().add_scalar(config.epsilon_mean))
        + alpha_sigma.clone() * (kl_sigma.clone().detach().neg().add_scalar(config.epsilon_std));

    // KL(q || uniform) = sum_j q_j ln(N q_j), a diagnostic of the E-step's step size.
    let kl_q = (weights.clone() * weights.clone().mul_scalar(n as f32).clamp_min(1e-30).log())
        .sum_dim(0)
        .mean();

    let stats = MpoStats {
        loss_temperature: scalar(loss_temperature.clone()),
        loss_policy: scalar(loss_policy.clone()),
        loss_alpha: scalar(loss_alpha.clone()),
        temperature: scalar(eta),
        alpha_mean: scalar(alpha_mu),
        alpha_std: scalar(alpha_sigma),
        kl_mean: scalar(kl_mu),
        kl_std: scalar(kl_sigma),
        kl_q: scalar(kl_q),
    };
    let total = loss_temperature + loss_policy + loss_alpha;
    (MpoLoss { total, stats }, weights)
}

#[cfg(test)]
mod tests {
    use super::*;
    use burn::tensor::activation::sigmoid;

    fn device() -> Device {
        Device::flex().autodiff()
    }

    fn duals(eta: f32, alpha: f32) -> Duals {
        let config = MpoConfig {
            init_temperature: eta,
            init_alpha_mean: alpha,
            init_alpha_std: alpha,
            ..MpoConfig::default()
        };
        Duals::new(&config, &device())
    }

    /// One state, one action dimension, two sampled actions a = (-1, 2) with Q = (0, 1).
    fn inputs(
        q: [f32; 2],
        online: (f32, f32),
        target: (f32, f32),
    ) -> (ContinuousInputs, Tensor<2>, Tensor<2>) {
        let dev = device();
        let mean = Tensor::<2>::from_floats([[online.0]], &dev).require_grad();
        let std = Tensor::<2>::from_floats([[online.1]], &dev).require_grad();
        let inputs = ContinuousInputs {
            q: Tensor::from_floats([[q[0]], [q[1]]], &dev),
            actions: Tensor::from_floats([[[-1.0]], [[2.0]]], &dev),
            online: DiagGaussian {
                mean: mean.clone(),
                std: std.clone(),
            },
            target: DiagGaussian {
                mean: Tensor::from_floats([[target.0]], &dev),
                std: Tensor::from_floats([[target.1]], &dev),
            },
        };
        (inputs, mean, std)
    }

    fn grad(t: &Tensor<2>, grads: &burn::tensor::Gradients) -> f32 {
        t.grad(grads).expect("gradient").into_scalar::<f32>()
    }

    /// dL_eta/d eta = epsilon - KL(q || uniform); with Q = (0, 1) and eta = 1 the weights are
    /// (1 - s, s), s = e / (1 + e), and L_eta = 0.1 + ln(1 + e) - ln 2.
    #[test]
    fn temperature_loss_value_and_gradient() {
        let config = MpoConfig::default();
        let d = duals(1.0, 1.0);
        let (inputs, _, _) = inputs([0.0, 1.0], (0.0, 1.0), (0.0, 1.0));
        let (loss, weights) = continuous_loss(inputs, &d, &config);
        let s = std::f32::consts::E / (1.0 + std::f32::consts::E);
        let w = weights.into_data().try_to_vec::<f32>().unwrap();
        assert!(
            (w[0] - (1.0 - s)).abs() < 1e-6 && (w[1] - s).abs() < 1e-6,
            "weights {w:?}"
        );
        let want = 0.1 + (1.0 + std::f32::consts::E).ln() - 2f32.ln();
        let got = loss.stats.loss_temperature;
        assert!((got - want).abs() < 1e-5, "L_eta {got}, want {want}");

        let grads = loss.total.backward();
        let raw = d.temperature.val();
        let g_raw = raw.grad(&grads).unwrap().into_scalar::<f32>();
        let g_eta = g_raw / sigmoid(raw).into_scalar::<f32>();
        let kl = (1.0 - s) * (2.0 * (1.0 - s)).ln() + s * (2.0 * s).ln();
        let want_g = 0.1 - kl;
        assert!(
            want_g < 0.0,
            "KL(q||u) = {kl} exceeds epsilon here, so eta must grow"
        );
        assert!((g_eta - want_g).abs() < 1e-5, "dL/deta {g_eta}, want {want_g}");
        assert!(
            (loss.stats.kl_q - kl).abs() < 1e-5,
            "kl_q {}, want {kl}",
            loss.stats.kl_q
        );
    }

    /// With Q constant over actions, dL_eta/d eta = epsilon > 0: the temperature shrinks.
    #[test]
    fn constant_q_shrinks_the_temperature() {
        let config = MpoConfig::default();
        let d = duals(3.0, 1.0);
        let (inputs, _, _) = inputs([2.5, 2.5], (0.0, 1.0), (0.0, 1.0));
        let (loss, _) = continuous_loss(inputs, &d, &config);
        let grads = loss.total.backward();
        let raw = d.temperature.val();
        let g_eta = raw.grad(&grads).unwrap().into_scalar::<f32>() / sigmoid(raw).into_scalar::<f32>();
        assert!(
            (g_eta - config.epsilon).abs() < 1e-5,
            "dL/deta {g_eta}, want epsilon 0.1"
        );
    }

    /// eta -> 0 puts all weight on the best action; eta -> infinity makes the weights uniform.
    #[test]
    fn weight_limits() {
        let config = MpoConfig::default();
        let (i, _, _) = inputs([0.0, 1.0], (0.0, 1.0), (0.0, 1.0));
        let (_, cold) = continuous_loss(i, &duals(1e-3, 1.0), &config);
        let (i, _, _) = inputs([0.0, 1.0], (0.0, 1.0), (0.0, 1.0));
        let (_, hot) = continuous_loss(i, &duals(1e6, 1.0), &config);
        let cold = cold.into_data().try_to_vec::<f32>().unwrap();
        let hot = hot.into_data().try_to_vec::<f32>().unwrap();
        assert!(cold[0] < 1e-6 && cold[1] > 1.0 - 1e-6, "cold weights {cold:?}");
        assert!(
            (hot[0] - 0.5).abs() < 1e-5 && (hot[1] - 0.5).abs() < 1e-5,
            "hot weights {hot:?}"
        );
    }

    /// Online = target: both KLs vanish and the policy gradient is the weighted-MLE gradient,
    /// dL/dmu = -sum_j q_j (a_j - mu) / sigma'^2 and dL/dsigma = -sum_j q_j (a_j^2 - 1) at
    /// mu = 0, sigma = 1.
    #[test]
    fn coinciding_policies_give_the_weighted_mle_gradient() {
        let config = MpoConfig::default();
        let (i, mean, std) = inputs([0.0, 1.0], (0.0, 1.0), (0.0, 1.0));
        let (loss, _) = continuous_loss(i, &duals(1.0, 5.0), &config);
        assert_eq!(loss.stats.kl_mean, 0.0);
        assert_eq!(loss.stats.kl_std, 0.0);
        let grads = loss.total.backward();
        let s = std::f32::consts::E / (1.0 + std::f32::consts::E);
        // a = (-1, 2): sum_j q_j a_j = 2s - (1 - s); sum_j q_j (a_j^2 - 1) = 3s.
        let want_mu = -(2.0 * s - (1.0 - s));
        let want_sigma = -3.0 * s;
        let (g_mu, g_sigma) = (grad(&mean, &grads), grad(&std, &grads));
        assert!((g_mu - want_mu).abs() < 1e-5, "dL/dmu {g_mu}, want {want_mu}");
        assert!(
            (g_sigma - want_sigma).abs() < 1e-5,
            "dL/dsigma {g_sigma}, want {want_sigma}"
        );
    }

    /// The online mean sits 1 away from the target's at unit std: KL_mu = 0.5 > epsilon_mean,
    /// so dL_alpha/d alpha_mu = epsilon_mean - 0.5 < 0 (alpha_mu grows); the std KL is 0 <
    /// epsilon_std, so alpha_std shrinks.
    #[test]
    fn multipliers_grow_while_a_kl_exceeds_its_bound() {
        let config = MpoConfig::default();
        let d = duals(1.0, 2.0);
        let (i, _, _) = inputs([0.0, 1.0], (1.0, 1.0), (0.0, 1.0));
        let (loss, _) = continuous_loss(i, &d, &config);
        assert!(
            (loss.stats.kl_mean - 0.5).abs() < 1e-6,
            "KL_mu {}",
            loss.stats.kl_mean
        );
        let grads = loss.total.backward();
        let per = |raw: Tensor<1>| {
            raw.clone().grad(&grads).unwrap().into_scalar::<f32>() / sigmoid(raw).into_scalar::<f32>()
        };
        let g_mu = per(d.alpha_mean.val());
        let g_sigma = per(d.alpha_std.val());
        let want = config.epsilon_mean - 0.5;
        assert!((g_mu - want).abs() < 1e-5, "dL/dalpha_mu {g_mu}, want {want}");
        assert!(
            (g_sigma - config.epsilon_std).abs() < 1e-7,
            "dL/dalpha_sigma {g_sigma}, want {}",
            config.epsilon_std
        );
    }
}
