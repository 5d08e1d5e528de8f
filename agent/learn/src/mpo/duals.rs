//! The dual variables of MPO: the temperature and the KL multipliers, kept positive by a
//! softplus of unconstrained parameters (LEARNING.md section 2), so plain Adam can train them.

use super::{MIN_DUAL, MpoConfig};
use burn::module::Param;
use burn::prelude::*;
use burn::tensor::activation::softplus;

/// The learnable duals. Each field is the unconstrained `raw` value of shape `[1]`; the dual
/// itself is `softplus(raw) + MIN_DUAL`. Discrete MPO uses `alpha_mean` as its one categorical
/// KL multiplier and leaves `alpha_std` untouched (it receives no gradient).
#[derive(Module, Debug)]
pub struct Duals {
    /// Raw temperature eta.
    pub temperature: Param<Tensor<1>>,
    /// Raw multiplier of the mean (or categorical) KL.
    pub alpha_mean: Param<Tensor<1>>,
    /// Raw multiplier of the standard-deviation KL.
    pub alpha_std: Param<Tensor<1>>,
}

/// `x` with `softplus(x) = y`, for `y > 0`: `ln(exp(y) - 1)`, computed stably.
pub fn inverse_softplus(y: f32) -> f32 {
    let y = y as f64;
    (if y > 20.0 {
        y + (-(-y).exp()).ln_1p()
    } else {
        y.exp_m1().ln()
    }) as f32
}

impl Duals {
    /// Duals at the config's initial values, on `device`.
    pub fn new(config: &MpoConfig, device: &Device) -> Duals {
        let param = |value: f32| {
            let raw = inverse_softplus((value - MIN_DUAL).max(MIN_DUAL));
            Param::from_tensor(Tensor::from_floats([raw], device))
        };
        Duals {
            temperature: param(config.init_temperature),
            alpha_mean: param(config.init_alpha_mean),
            alpha_std: param(config.init_alpha_std),
        }
    }

    /// The temperature eta, shape `[1]`.
    pub fn eta(&self) -> Tensor<1> {
        positive(self.temperature.val())
    }

    /// The mean (or categorical) KL multiplier, shape `[1]`.
    pub fn alpha_mean(&self) -> Tensor<1> {
        positive(self.alpha_mean.val())
    }

    /// The standard-deviation KL multiplier, shape `[1]`.
    pub fn alpha_std(&self) -> Tensor<1> {
        positive(self.alpha_std.val())
    }
}

fn positive(raw: Tensor<1>) -> Tensor<1> {
    softplus(raw, 1.0).add_scalar(MIN_DUAL)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn inverse_softplus_round_trips() {
        for y in [1e-6f32, 0.01, 1.0, 10.0, 1000.0] {
            let x = inverse_softplus(y) as f64;
            let back = (1.0 + x.exp()).ln() as f32;
            let back = if x > 30.0 { x as f32 } else { back };
            assert!(
                (back - y).abs() <= 1e-5 * y.max(1.0),
                "softplus({x}) = {back}, want {y}"
            );
        }
    }

    #[test]
    fn duals_start_at_config_values() {
        let device = Device::flex();
        let config = MpoConfig {
            init_temperature: 2.0,
            init_alpha_mean: 0.5,
            init_alpha_std: 1000.0,
            ..MpoConfig::default()
        };
        let duals = Duals::new(&config, &device);
        for (got, want) in [
            (duals.eta(), 2.0f32),
            (duals.alpha_mean(), 0.5),
            (duals.alpha_std(), 1000.0),
        ] {
            let got = got.into_scalar::<f32>();
            assert!((got - want).abs() <= 1e-5 * want, "dual {got}, want {want}");
        }
    }
}
