//! The ResNet-LSTM torso of the controller policy and the completion predictor (AGENT.md 2):
//! each frame through the [`ResNet`], concatenated with the step's vector inputs (instruction
//! one-hot, proprioception, previous completion signal), then the [`LstmCore`]. Heads (an
//! [`Mlp`](super::Mlp), a [`GaussianHead`](super::GaussianHead), ...) go on its output.

use burn::module::Module;
use burn::tensor::{Device, Tensor};
use serde::{Deserialize, Serialize};

use super::lstm_core::{CoreState, LstmCore, LstmCoreConfig};
use super::resnet::{ResNet, ResNetConfig};
use crate::error::Result;

/// The shape of a [`ResNetLstm`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ResNetLstmConfig {
    /// The image encoder (default: the paper's, [`ResNetConfig::default`]).
    pub encoder: ResNetConfig,
    /// Vector inputs per step concatenated to the image features (default 0).
    pub extra_inputs: usize,
    /// LSTM hidden features (default 256).
    pub lstm_hidden: usize,
}

impl Default for ResNetLstmConfig {
    fn default() -> Self {
        Self {
            encoder: ResNetConfig::default(),
            extra_inputs: 0,
            lstm_hidden: 256,
        }
    }
}

impl ResNetLstmConfig {
    /// Validates the config and builds the network on `device`.
    pub fn init(&self, device: &Device) -> Result<ResNetLstm> {
        let encoder = self.encoder.init(device)?;
        let core = LstmCoreConfig {
            input: self.encoder.output_size() + self.extra_inputs,
            hidden: self.lstm_hidden,
        }
        .init(device)?;
        Ok(ResNetLstm {
            encoder,
            core,
            extra_inputs: self.extra_inputs,
        })
    }
}

/// ResNet per frame, then an LSTM over time; built by [`ResNetLstmConfig::init`].
#[derive(Module, Debug)]
pub struct ResNetLstm {
    encoder: ResNet,
    core: LstmCore,
    extra_inputs: usize,
}

impl ResNetLstm {
    /// The image encoder, to share it (perception reuses the completion predictor's).
    pub fn encoder(&self) -> &ResNet {
        &self.encoder
    }

    /// Output features per step (the LSTM's hidden size).
    pub fn output_size(&self) -> usize {
        self.core.hidden_size()
    }

    /// The zero state of `batch` sequences.
    pub fn initial_state(&self, batch: usize, device: &Device) -> CoreState {
        self.core.initial_state(batch, device)
    }

    /// Unrolls over sequences (learning); `starts` as in [`LstmCore::forward`].
    ///
    /// # Shapes
    /// - `images`: `[B, T, C, H, W]` floats
    /// - `extra`: `[B, T, extra_inputs]` (`None` when `extra_inputs` is 0)
    /// - `starts`: `[B, T]`, 1 where an episode starts
    /// - output: `[B, T, lstm_hidden]` and the final state
    ///
    /// # Panics
    /// If `extra` is missing while `extra_inputs > 0`, or sizes differ from the config.
    pub fn forward(
        &self,
        images: Tensor<5>,
        extra: Option<Tensor<3>>,
        state: Option<CoreState>,
        starts: Option<Tensor<2>>,
    ) -> (Tensor<3>, CoreState) {
        let [b, t, c, h, w] = images.dims();
        let features = self.encoder.forward(images.reshape([b * t, c, h, w]));
        let features = features.reshape([b as i32, t as i32, -1]);
        let x = self.with_extra(features, extra);
        self.core.forward(x, state, starts)
    }

    /// One step for a batch of actors (acting).
    ///
    /// # Shapes
    /// - `images`: `[B, C, H, W]`; `extra`: `[B, extra_inputs]`
    /// - output: `[B, lstm_hidden]` and the next state
    pub fn step(
        &self,
        images: Tensor<4>,
        extra: Option<Tensor<2>>,
        state: Option<CoreState>,
    ) -> (Tensor<2>, CoreState) {
        let features = self.encoder.forward(images);
        let x = self.with_extra(features, extra);
        self.core.step(x, state)
    }

    fn with_extra<const D: usize>(&self, features: Tensor<D>, extra: Option<Tensor<D>>) -> Tensor<D> {
        match extra {
            Some(extra) => Tensor::cat(vec![features, extra], D - 1),
            None => {
                assert_eq!(
                    self.extra_inputs, 0,
                    "ResNetLstm: {} extra inputs configured, none given",
                    self.extra_inputs
                );
                features
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::nn::params_without_grad_in_trials;
    use burn::tensor::Distribution;

    fn tiny() -> ResNetLstmConfig {
        ResNetLstmConfig {
            encoder: ResNetConfig {
                image_size: [8, 8],
                channels: vec![4, 4],
                blocks: 1,
                fc: Some(6),
                ..Default::default()
            },
            extra_inputs: 2,
            lstm_hidden: 5,
        }
    }

    #[test]
    fn sequence_and_step_shapes() {
        let device = Device::flex();
        let net = tiny().init(&device).unwrap();
        let images = Tensor::<5>::random([2, 3, 3, 8, 8], Distribution::Uniform(0.0, 1.0), &device);
        let extra = Tensor::<3>::ones([2, 3, 2], &device);
        let (out, state) = net.forward(images.clone(), Some(extra.clone()), None, None);
        assert_eq!(out.dims(), [2, 3, 5]);
        assert_eq!(state.cell.dims(), [2, 5]);
        let first = images.narrow(1, 0, 1).reshape([2, 3, 8, 8]);
        let (one, _) = net.step(first, Some(extra.narrow(1, 0, 1).reshape([2, 2])), None);
        let diff: f32 = (one - out.narrow(1, 0, 1).reshape([2, 5]))
            .abs()
            .max()
            .into_scalar();
        assert!(diff < 1e-5, "step differs from the unroll's first step by {diff}");
    }

    #[test]
    fn every_parameter_gets_a_gradient() {
        let device = Device::flex().autodiff();
        let missing = params_without_grad_in_trials(3, || {
            let net = tiny().init(&device).unwrap();
            let images = Tensor::<5>::random([2, 2, 3, 8, 8], Distribution::Uniform(0.0, 1.0), &device);
            let extra = Tensor::<3>::random([2, 2, 2], Distribution::Normal(0.0, 1.0), &device);
            let (out, _) = net.forward(images, Some(extra), None, None);
            let grads = out.sum().backward();
            (net, grads)
        });
        assert!(missing.is_empty(), "no gradient for {missing:?}");
    }
}
