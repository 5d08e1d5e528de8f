//! Discrete MPO with a categorical policy: the E-step is exact over all actions
//! (LEARNING.md section 3).

use super::{Duals, MpoConfig, MpoLoss, MpoStats, logsumexp, scalar};
use burn::prelude::*;
use burn::tensor::activation::{log_softmax, softmax};

/// What the discrete loss needs from the networks.
///
/// # Shapes
/// - `q`: `[B, A]`, `Q'(s_i, a)` from the target critic for every action;
/// - `target_logits`: `[B, A]`, logits of the target policy `pi'`;
/// - `online_logits`: `[B, A]`, logits of the online policy `pi_theta`.
#[derive(Clone, Debug)]
pub struct DiscreteInputs {
    /// Target critic values of every action.
    pub q: Tensor<2>,
    /// Logits of the target policy.
    pub target_logits: Tensor<2>,
    /// Logits of the online policy (carries the gradient).
    pub online_logits: Tensor<2>,
}

/// The discrete MPO loss `L_eta + L_pi + L_alpha`; the exact E-step weights
/// `q(a|s) = pi'(a|s) exp(Q'(s,a)/eta) / Z(s)` are returned detached as `[B, A]`.
/// `duals.alpha_mean` is the categorical KL's multiplier, bounded by `config.epsilon_mean`.
pub fn discrete_loss(inputs: DiscreteInputs, duals: &Duals, config: &MpoConfig) -> (MpoLoss, Tensor<2>) {
    let q = inputs.q.detach();
    let log_prior = log_softmax(inputs.target_logits.detach(), 1); // ln pi'(a|s), [B, A]
    let eta = duals.eta();
    let eta_2d = eta.clone().unsqueeze_dim::<2>(0);
    let weights = softmax(log_prior.clone() + q.clone() / eta_2d.clone().detach(), 1).detach();

    // L_eta = eta * eps + eta * mean_i ln sum_a pi'(a|s_i) exp(Q'(s_i, a) / eta).
    let lse = logsumexp(log_prior.clone() + q / eta_2d, 1).mean();
    let loss_temperature = eta.clone().mul_scalar(config.epsilon) + eta.clone() * lse;

    let log_pi = log_softmax(inputs.online_logits, 1);
    let loss_mle = (weights.clone() * log_pi.clone()).sum_dim(1).mean().neg();
    // KL(pi' || pi_theta) = sum_a pi' (ln pi' - ln pi_theta), mean over states.
    let kl = (log_prior.clone().exp() * (log_prior.clone() - log_pi))
        .sum_dim(1)
        .mean();
    let alpha = duals.alpha_mean();
    let loss_policy = loss_mle + alpha.clone().detach() * kl.clone();
    let loss_alpha = alpha.clone() * kl.clone().detach().neg().add_scalar(config.epsilon_mean);

    let kl_q = (weights.clone() * (weights.clone().clamp_min(1e-30).log() - log_prior))
        .sum_dim(1)
        .mean();
    let stats = MpoStats {
        loss_temperature: scalar(loss_temperature.clone()),
        loss_policy: scalar(loss_policy.clone()),
        loss_alpha: scalar(loss_alpha.clone()),
        temperature: scalar(eta),
        alpha_mean: scalar(alpha),
        alpha_std: 0.0,
        kl_mean: scalar(kl),
        kl_std: 0.0,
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
            ..MpoConfig::default()
        };
        Duals::new(&config, &device())
    }

    /// pi' = (1/2, 1/4, 1/4) as logits ln pi'; Q as given; the online logits as given.
    fn inputs(q: [f32; 3], online: [f32; 3]) -> (DiscreteInputs, Tensor<2>) {
        let dev = device();
        let online = Tensor::<2>::from_floats([online], &dev).require_grad();
        let inputs = DiscreteInputs {
            q: Tensor::from_floats([q], &dev),
            target_logits: Tensor::from_floats([[0.5f32.ln(), 0.25f32.ln(), 0.25f32.ln()]], &dev),
            online_logits: online.clone(),
        };
        (inputs, online)
    }

    fn dual_grad(raw: Tensor<1>, grads: &burn::tensor::Gradients) -> f32 {
        raw.clone().grad(grads).unwrap().into_scalar::<f32>() / sigmoid(raw).into_scalar::<f32>()
    }

    fn vec(t: Tensor<2>) -> Vec<f32> {
        t.into_data().try_to_vec::<f32>().unwrap()
    }

    /// Q = (1, 0, 0), eta = 1: Z = e/2 + 1/2, q = (e/2, 1/4, 1/4) / Z, L_eta = 0.1 + ln Z and
    /// dL_eta/d eta = epsilon - KL(q || pi').
    #[test]
    fn temperature_loss_value_and_gradient() {
        let config = MpoConfig::default();
        let d = duals(1.0, 1.0);
        let (i, _) = inputs([1.0, 0.0, 0.0], [0.0, 0.0, 0.0]);
        let (loss, weights) = discrete_loss(i, &d, &config);
        let e = std::f32::consts::E;
        let z = e / 2.0 + 0.5;
        let want_w = [e / 2.0 / z, 0.25 / z, 0.25 / z];
        for (got, want) in vec(weights).iter().zip(want_w) {
            assert!((got - want).abs() < 1e-6, "weight {got}, want {want}");
        }
        let want = 0.1 + z.ln();
        assert!(
            (loss.stats.loss_temperature - want).abs() < 1e-5,
            "L_eta {}, want {want}",
            loss.stats.loss_temperature
        );
        let prior = [0.5f32, 0.25, 0.25];
        let kl: f32 = want_w.iter().zip(prior).map(|(w, p)| w * (w / p).ln()).sum();
        let grads = loss.total.backward();
        let g = dual_grad(d.temperature.val(), &grads);
        assert!((g - (0.1 - kl)).abs() < 1e-5, "dL/deta {g}, want {}", 0.1 - kl);
        assert!(
            (loss.stats.kl_q - kl).abs() < 1e-5,
            "kl_q {}, want {kl}",
            loss.stats.kl_q
        );
    }

    #[test]
    fn constant_q_shrinks_the_temperature() {
        let config = MpoConfig::default();
        let d = duals(2.0, 1.0);
        let (i, _) = inputs([4.0, 4.0, 4.0], [0.0, 0.0, 0.0]);
        let (loss, _) = discrete_loss(i, &d, &config);
        let grads = loss.total.backward();
        let g = dual_grad(d.temperature.val(), &grads);
        assert!((g - config.epsilon).abs() < 1e-5, "dL/deta {g}, want epsilon 0.1");
    }

    /// eta -> 0: q is the argmax of Q; eta -> infinity: q is the prior pi'.
    #[test]
    fn weight_limits() {
        let config = MpoConfig::default();
        let (i, _) = inputs([0.0, 2.0, 1.0], [0.0, 0.0, 0.0]);
        let cold = vec(discrete_loss(i, &duals(1e-3, 1.0), &config).1);
        let (i, _) = inputs([0.0, 2.0, 1.0], [0.0, 0.0, 0.0]);
        let hot = vec(discrete_loss(i, &duals(1e6, 1.0), &config).1);
        assert!(cold[1] > 1.0 - 1e-6, "cold weights {cold:?}");
        for (got, want) in hot.iter().zip([0.5, 0.25, 0.25]) {
            assert!((got - want).abs() < 1e-5, "hot weights {hot:?}");
        }
    }

    /// Online = target: KL = 0 and the logits' gradient is the weighted-MLE one, pi - q.
    #[test]
    fn coinciding_policies_give_the_weighted_mle_gradient() {
        let config = MpoConfig::default();
        let (i, online) = inputs([1.0, 0.0, 0.0], [0.5f32.ln(), 0.25f32.ln(), 0.25f32.ln()]);
        let (loss, weights) = discrete_loss(i, &duals(1.0, 3.0), &config);
        assert!(loss.stats.kl_mean.abs() < 1e-7, "KL {}", loss.stats.kl_mean);
        let w = vec(weights);
        let grads = loss.total.backward();
        let g = vec(online.grad(&grads).unwrap());
        for (k, (got, p)) in g.iter().zip([0.5f32, 0.25, 0.25]).enumerate() {
            let want = p - w[k];
            assert!((got - want).abs() < 1e-5, "dL/dlogit[{k}] {got}, want {want}");
        }
    }

    /// pi_theta uniform against pi' = (1/2, 1/4, 1/4): KL = 1/2 ln(3/2) + 1/2 ln(3/4) > eps, so
    /// dL_alpha/d alpha = eps - KL < 0 (alpha grows).
    #[test]
    fn multiplier_grows_while_the_kl_exceeds_its_bound() {
        let config = MpoConfig::default();
        let d = duals(1.0, 2.0);
        let (i, _) = inputs([1.0, 0.0, 0.0], [0.0, 0.0, 0.0]);
        let (loss, _) = discrete_loss(i, &d, &config);
        let want_kl = 0.5 * 1.5f32.ln() + 0.5 * 0.75f32.ln();
        assert!(
            (loss.stats.kl_mean - want_kl).abs() < 1e-6,
            "KL {}, want {want_kl}",
            loss.stats.kl_mean
        );
        let grads = loss.total.backward();
        let g = dual_grad(d.alpha_mean.val(), &grads);
        let want = config.epsilon_mean - want_kl;
        assert!(
            want < 0.0 && (g - want).abs() < 1e-5,
            "dL/dalpha {g}, want {want}"
        );
    }
}
