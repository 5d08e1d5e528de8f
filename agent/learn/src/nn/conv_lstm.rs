//! A convolutional LSTM cell (Shi et al. 2015): the LSTM's matrix products replaced by
//! convolutions, so the state is a feature map. The DRC planner stacks it; perception's belief
//! is one.

use burn::module::Module;
use burn::nn::PaddingConfig2d;
use burn::nn::conv::{Conv2d, Conv2dConfig};
use burn::tensor::activation::{sigmoid, tanh};
use burn::tensor::{Device, Tensor};
use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};

/// The state of a [`ConvLstmCell`]: cell and hidden maps, each `[B, hidden, H, W]`.
#[derive(Debug, Clone)]
pub struct ConvLstmState {
    /// The cell map.
    pub cell: Tensor<4>,
    /// The hidden map (the cell's output).
    pub hidden: Tensor<4>,
}

impl ConvLstmState {
    /// The zero state.
    pub fn zeros(batch: usize, channels: usize, size: [usize; 2], device: &Device) -> Self {
        let zeros = Tensor::zeros([batch, channels, size[0], size[1]], device);
        Self {
            cell: zeros.clone(),
            hidden: zeros,
        }
    }
}

/// The shape of a [`ConvLstmCell`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ConvLstmConfig {
    /// Input channels (default 32).
    pub input: usize,
    /// Hidden (state and output) channels (default 32).
    pub hidden: usize,
    /// Square kernel size, odd; "same" padding keeps the map size (default 3).
    pub kernel: usize,
    /// Added to the forget gate's pre-activation so a fresh cell starts by remembering
    /// (default 1.0).
    pub forget_bias: f32,
}

impl Default for ConvLstmConfig {
    fn default() -> Self {
        Self {
            input: 32,
            hidden: 32,
            kernel: 3,
            forget_bias: 1.0,
        }
    }
}

impl ConvLstmConfig {
    /// Validates the config and builds the cell on `device`.
    pub fn init(&self, device: &Device) -> Result<ConvLstmCell> {
        for (field, value) in [("conv_lstm.input", self.input), ("conv_lstm.hidden", self.hidden)] {
            if value == 0 {
                return Err(Error::Config {
                    field,
                    value: "0".into(),
                    reason: "must be positive",
                });
            }
        }
        if self.kernel.is_multiple_of(2) {
            return Err(Error::Config {
                field: "conv_lstm.kernel",
                value: self.kernel.to_string(),
                reason: "must be odd (same padding)",
            });
        }
        let p = self.kernel / 2;
        // One convolution over [input, hidden] gives all four gates: one kernel call per tick.
        let gates = Conv2dConfig::new(
            [self.input + self.hidden, 4 * self.hidden],
            [self.kernel, self.kernel],
        )
        .with_padding(PaddingConfig2d::Explicit(p, p, p, p))
        .init(device);
        Ok(ConvLstmCell {
            gates,
            hidden: self.hidden,
            forget_bias: self.forget_bias,
        })
    }
}

/// A convolutional LSTM cell built by [`ConvLstmConfig::init`].
#[derive(Module, Debug)]
pub struct ConvLstmCell {
    /// All four gates' convolution over `[input, hidden]`, the gate blocks `i, f, o, g` in order.
    pub(crate) gates: Conv2d,
    hidden: usize,
    forget_bias: f32,
}

impl ConvLstmCell {
    /// Hidden channels.
    pub fn hidden_size(&self) -> usize {
        self.hidden
    }

    /// One step: gates `i, f, o, g` from `conv([x, h])`; `c' = sig(f + forget_bias) c +
    /// sig(i) tanh(g)`; `h' = sig(o) tanh(c')`.
    ///
    /// # Shapes
    /// - `x`: `[B, input, H, W]`
    /// - `state`: `[B, hidden, H, W]` each
    /// - output: the next state, same shapes
    pub fn forward(&self, x: Tensor<4>, state: ConvLstmState) -> ConvLstmState {
        let z = self.gates.forward(Tensor::cat(vec![x, state.hidden], 1));
        let mut gates = z.chunk(4, 1).into_iter();
        let (Some(i), Some(f), Some(o), Some(g)) = (gates.next(), gates.next(), gates.next(), gates.next())
        else {
            unreachable!("the gate convolution has 4 * hidden channels");
        };
        let cell = sigmoid(f.add_scalar(self.forget_bias)) * state.cell + sigmoid(i) * tanh(g);
        let hidden = sigmoid(o) * tanh(cell.clone());
        ConvLstmState { cell, hidden }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::nn::params_without_grad;
    use burn::tensor::Distribution;

    #[test]
    fn state_keeps_the_map_size() {
        let device = Device::flex();
        let cell = ConvLstmConfig {
            input: 3,
            hidden: 4,
            ..Default::default()
        }
        .init(&device)
        .unwrap();
        let x = Tensor::<4>::random([2, 3, 5, 6], Distribution::Normal(0.0, 1.0), &device);
        let state = cell.forward(x, ConvLstmState::zeros(2, 4, [5, 6], &device));
        assert_eq!(state.cell.dims(), [2, 4, 5, 6]);
        assert_eq!(state.hidden.dims(), [2, 4, 5, 6]);
        let bound: f32 = state.hidden.abs().max().into_scalar();
        assert!(bound < 1.0, "|h| = sig * tanh must stay below 1, got {bound}");
        assert!(
            ConvLstmConfig {
                kernel: 2,
                ..Default::default()
            }
            .init(&device)
            .is_err()
        );
    }

    #[test]
    fn every_parameter_gets_a_gradient() {
        let device = Device::flex().autodiff();
        let cell = ConvLstmConfig {
            input: 2,
            hidden: 3,
            ..Default::default()
        }
        .init(&device)
        .unwrap();
        let mut state = ConvLstmState::zeros(2, 3, [4, 4], &device);
        // Two steps, so the hidden-to-gate weights matter too.
        for _ in 0..2 {
            let x = Tensor::<4>::random([2, 2, 4, 4], Distribution::Normal(0.0, 1.0), &device);
            state = cell.forward(x, state);
        }
        let grads = state.hidden.sum().backward();
        let missing = params_without_grad(&cell, &grads);
        assert!(missing.is_empty(), "no gradient for {missing:?}");
    }
}
