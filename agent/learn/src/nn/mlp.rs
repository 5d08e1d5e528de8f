//! A multi-layer perceptron: `Linear -> [LayerNorm] -> ReLU` per hidden layer, then an optional
//! linear output layer. Used for MPO critics and policies on low-dimensional inputs and as the
//! heads on top of the pixel networks.

use burn::module::Module;
use burn::nn::{LayerNorm, LayerNormConfig, Linear, LinearConfig};
use burn::tensor::activation::relu;
use burn::tensor::{Device, Tensor};
use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};

/// The shape of an [`Mlp`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct MlpConfig {
    /// Input features (default 16).
    pub input: usize,
    /// Widths of the hidden layers, first to last (default `[256, 256]`).
    pub hidden: Vec<usize>,
    /// Features of the final linear layer; `None` ends the MLP with the last hidden layer's
    /// ReLU, for a torso (default `None`).
    pub output: Option<usize>,
    /// Layer normalisation between each hidden linear layer and its ReLU (default `true`).
    pub layer_norm: bool,
}

impl Default for MlpConfig {
    fn default() -> Self {
        Self {
            input: 16,
            hidden: vec![256, 256],
            output: None,
            layer_norm: true,
        }
    }
}

impl MlpConfig {
    /// An MLP from `input` features through `hidden` to a linear `output` layer, with
    /// layer normalisation.
    pub fn new(input: usize, hidden: &[usize], output: Option<usize>) -> Self {
        Self {
            input,
            hidden: hidden.to_vec(),
            output,
            layer_norm: true,
        }
    }

    /// The same MLP with or without layer normalisation.
    pub fn with_layer_norm(mut self, layer_norm: bool) -> Self {
        self.layer_norm = layer_norm;
        self
    }

    /// Features of the MLP's output: `output`, else the last hidden width.
    pub fn output_size(&self) -> usize {
        self.output.or(self.hidden.last().copied()).unwrap_or(self.input)
    }

    /// Checks that every width is positive and that there is at least one layer.
    pub fn validate(&self) -> Result<()> {
        if self.input == 0 {
            return Err(config_error("mlp.input", 0, "must be positive"));
        }
        if let Some(i) = self.hidden.iter().position(|&h| h == 0) {
            return Err(config_error(
                "mlp.hidden",
                i,
                "index of a zero width; widths must be positive",
            ));
        }
        match self.output {
            Some(0) => Err(config_error("mlp.output", 0, "must be positive")),
            None if self.hidden.is_empty() => Err(Error::Config {
                field: "mlp.hidden",
                value: "[]".into(),
                reason: "an MLP without hidden layers needs an output layer",
            }),
            _ => Ok(()),
        }
    }

    /// Validates the config and builds the MLP on `device`.
    pub fn init(&self, device: &Device) -> Result<Mlp> {
        self.validate()?;
        let mut layers = Vec::with_capacity(self.hidden.len());
        let mut norms = Vec::new();
        let mut width = self.input;
        for &h in &self.hidden {
            layers.push(LinearConfig::new(width, h).init(device));
            if self.layer_norm {
                norms.push(LayerNormConfig::new(h).init(device));
            }
            width = h;
        }
        let output = self.output.map(|o| LinearConfig::new(width, o).init(device));
        Ok(Mlp {
            layers,
            norms,
            output,
        })
    }
}

/// A multi-layer perceptron built by [`MlpConfig::init`].
#[derive(Module, Debug)]
pub struct Mlp {
    /// The hidden linear layers.
    layers: Vec<Linear>,
    /// One layer norm per hidden layer, or none.
    norms: Vec<LayerNorm>,
    /// The final linear layer, if any.
    output: Option<Linear>,
}

impl Mlp {
    /// Applies the MLP to the last axis of `x`.
    ///
    /// # Shapes
    /// - `x`: `[..., input]`
    /// - output: `[..., output]` (or `[..., hidden.last()]` without an output layer)
    pub fn forward<const D: usize>(&self, x: Tensor<D>) -> Tensor<D> {
        let mut x = x;
        for (i, layer) in self.layers.iter().enumerate() {
            x = layer.forward(x);
            if let Some(norm) = self.norms.get(i) {
                x = norm.forward(x);
            }
            x = relu(x);
        }
        match &self.output {
            Some(output) => output.forward(x),
            None => x,
        }
    }
}

fn config_error(field: &'static str, value: usize, reason: &'static str) -> Error {
    Error::Config {
        field,
        value: value.to_string(),
        reason,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::nn::params_without_grad_in_trials;

    #[test]
    fn output_shape_follows_the_config() {
        let device = Device::flex();
        let mlp = MlpConfig::new(3, &[8, 4], Some(2)).init(&device).unwrap();
        let y = mlp.forward(Tensor::<3>::ones([5, 7, 3], &device));
        assert_eq!(y.dims(), [5, 7, 2]);
        let torso = MlpConfig::new(3, &[8, 4], None)
            .with_layer_norm(false)
            .init(&device)
            .unwrap();
        assert_eq!(torso.forward(Tensor::<2>::ones([5, 3], &device)).dims(), [5, 4]);
    }

    #[test]
    fn every_parameter_gets_a_gradient() {
        for layer_norm in [true, false] {
            let device = Device::flex().autodiff();
            let config = MlpConfig::new(3, &[8, 6], Some(2)).with_layer_norm(layer_norm);
            let missing = params_without_grad_in_trials(3, || {
                let mlp = config.init(&device).unwrap();
                let x = Tensor::<2>::random([4, 3], burn::tensor::Distribution::Normal(0.0, 1.0), &device);
                let grads = mlp.forward(x).powf_scalar(2.0).sum().backward();
                (mlp, grads)
            });
            assert!(
                missing.is_empty(),
                "layer_norm {layer_norm}: no gradient for {missing:?}"
            );
        }
    }

    #[test]
    fn invalid_widths_are_config_errors() {
        let device = Device::flex();
        assert!(MlpConfig::new(0, &[4], None).init(&device).is_err());
        assert!(MlpConfig::new(3, &[4, 0], None).init(&device).is_err());
        assert!(MlpConfig::new(3, &[], None).init(&device).is_err());
        assert!(MlpConfig::new(3, &[4], Some(0)).init(&device).is_err());
        assert!(MlpConfig::new(3, &[], Some(2)).init(&device).is_ok());
    }
}
