//! The learned controller's network (AGENT.md section 2): the egocentric image through a
//! ResNet, concatenated with the vector inputs, an LSTM, then two heads on the LSTM's output
//! and the vector inputs: the mean of the two walker actions (tanh, in `[-1, 1]`) and the
//! logit of the completion predictor. The completion predictor shares the controller's torso
//! in the `cpu` preset (one forward pass per step instead of two; the paper trains a separate
//! ResNet-LSTM).
//!
//! [`ControllerModel`] is the burn module (training); [`ControllerNet`] the deployable one
//! (inference device, model folder `net.toml` + `weights.bpk`, per-slot recurrent state).

use super::inputs::{FEATURES, IMAGE_BYTES, IMAGE_SIZE};
use crate::error::{Error, Result};
use burn::module::Module;
use burn::prelude::*;
use burn::tensor::activation::tanh;
use mujoban_learn::nn::input::{images, matrix};
use mujoban_learn::nn::{CoreState, Mlp, MlpConfig, ResNetConfig, ResNetLstm, ResNetLstmConfig};
use serde::{Deserialize, Serialize};
use std::path::Path;

/// Walker actions the controller emits (roll, steer).
pub const ACTIONS: usize = 2;

/// The shape of the controller network.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ControllerNetConfig {
    /// The image encoder (default: 32x32 input, 16-32-32 channels, one residual block per
    /// section, FC 128).
    pub encoder: ResNetConfig,
    /// LSTM hidden features (default 128).
    pub lstm_hidden: usize,
    /// Hidden layers of each head (default `[128]`).
    pub head_hidden: Vec<usize>,
}

impl Default for ControllerNetConfig {
    fn default() -> Self {
        ControllerNetConfig {
            encoder: ResNetConfig {
                image_size: [IMAGE_SIZE, IMAGE_SIZE],
                blocks: 1,
                fc: Some(128),
                ..ResNetConfig::default()
            },
            lstm_hidden: 128,
            head_hidden: vec![128],
        }
    }
}

impl ControllerNetConfig {
    /// Checks that the encoder reads the controller's images.
    pub fn validate(&self) -> Result<()> {
        let e = &self.encoder;
        if e.image_size != [IMAGE_SIZE, IMAGE_SIZE] || e.in_channels != 3 {
            return Err(Error::Config(format!(
                "net.encoder: the controller reads {IMAGE_SIZE}x{IMAGE_SIZE} RGB images, not {:?} x {}",
                e.image_size, e.in_channels
            )));
        }
        if self.lstm_hidden == 0 {
            return Err(Error::Config("net.lstm_hidden must be positive".into()));
        }
        Ok(())
    }

    /// Builds the network on `device`.
    pub fn init(&self, device: &Device) -> Result<ControllerModel> {
        self.validate()?;
        let torso = ResNetLstmConfig {
            encoder: self.encoder.clone(),
            extra_inputs: FEATURES,
            lstm_hidden: self.lstm_hidden,
        }
        .init(device)?;
        let head_in = self.lstm_hidden + FEATURES;
        let policy = MlpConfig::new(head_in, &self.head_hidden, Some(ACTIONS)).init(device)?;
        let completion = MlpConfig::new(head_in, &self.head_hidden, Some(1)).init(device)?;
        Ok(ControllerModel {
            torso,
            policy,
            completion,
        })
    }
}

/// What the network outputs for each step.
#[derive(Debug, Clone)]
pub struct ControllerOutput<const D: usize> {
    /// Action means in `[-1, 1]`: `[..., 2]`.
    pub mean: Tensor<D>,
    /// Completion logits: `[..., 1]`.
    pub completion: Tensor<D>,
}

/// Which part of the network a learner step's losses reach.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Trained {
    /// Every part: both losses reach the torso.
    Whole,
    /// The policy head reads a detached copy of the torso's output: the action loss trains
    /// the policy head only, the completion loss still trains the torso (MPO's
    /// `policy_head_only`).
    PolicyHead,
    /// The torso and the policy head run without gradients: the completion loss trains the
    /// completion head only, and the action loss trains nothing (DAgger's
    /// `completion_head_only`).
    CompletionHead,
}

/// The controller network, built by [`ControllerNetConfig::init`].
#[derive(Module, Debug)]
pub struct ControllerModel {
    torso: ResNetLstm,
    policy: Mlp,
    completion: Mlp,
}

impl ControllerModel {
    /// The two heads on the torso's output `core` and the vector inputs; the policy head
    /// reads `policy_core`, which is `core` itself or a detached copy of it.
    fn heads<const D: usize>(
        &self,
        policy_core: Tensor<D>,
        core: Tensor<D>,
        features: Tensor<D>,
    ) -> ControllerOutput<D> {
        let policy_in = Tensor::cat(vec![policy_core, features.clone()], D - 1);
        ControllerOutput {
            mean: tanh(self.policy.forward(policy_in)),
            completion: self.completion.forward(Tensor::cat(vec![core, features], D - 1)),
        }
    }

    /// Unrolls over sequences (learning); the state is zeroed before steps where `starts` is
    /// 1 (an instruction starts there).
    ///
    /// # Shapes
    /// - `images`: `[B, T, 3, 32, 32]`; `features`: `[B, T, FEATURES]`; `starts`: `[B, T]`
    /// - output: `[B, T, 2]` and `[B, T, 1]`
    pub fn forward(
        &self,
        images: Tensor<5>,
        features: Tensor<3>,
        state: Option<CoreState>,
        starts: Tensor<2>,
    ) -> ControllerOutput<3> {
        self.forward_with(Trained::Whole, images, features, state, starts)
    }

    /// [`ControllerModel::forward`] with the gradients of the losses confined to `trained`
    /// (the outputs are the same for every choice). Same shapes.
    pub fn forward_with(
        &self,
        trained: Trained,
        images: Tensor<5>,
        features: Tensor<3>,
        state: Option<CoreState>,
        starts: Tensor<2>,
    ) -> ControllerOutput<3> {
        if trained == Trained::CompletionHead {
            // No graph through the torso or the policy head at all (a branch that is never
            // back-propagated would keep its autodiff nodes alive): only the completion
            // head's parameters require gradients here.
            let frozen = ControllerModel {
                torso: self.torso.clone().no_grad(),
                policy: self.policy.clone().no_grad(),
                completion: self.completion.clone(),
            };
            return frozen.forward_with(Trained::Whole, images, features, state, starts);
        }
        let (core, _) = self
            .torso
            .forward(images, Some(features.clone()), state, Some(starts));
        let policy_core = match trained {
            Trained::PolicyHead => core.clone().detach(),
            _ => core.clone(),
        };
        self.heads(policy_core, core, features)
    }

    /// One step for a batch of slots (acting).
    ///
    /// # Shapes
    /// - `images`: `[B, 3, 32, 32]`; `features`: `[B, FEATURES]`
    /// - output: `[B, 2]`, `[B, 1]` and the next state
    pub fn step(
        &self,
        images: Tensor<4>,
        features: Tensor<2>,
        state: CoreState,
    ) -> (ControllerOutput<2>, CoreState) {
        let (core, next) = self.torso.step(images, Some(features.clone()), Some(state));
        (self.heads(core.clone(), core, features), next)
    }
}

/// Builds the network of `config` on `device` with its weights drawn from `seed`.
pub(crate) fn init_model(
    config: &ControllerNetConfig,
    device: &Device,
    seed: u64,
) -> Result<ControllerModel> {
    config.validate()?;
    let mut built = None;
    let model = mujoban_learn::train::seeded_init(
        device,
        seed,
        || match config.init(device) {
            Ok(m) => Ok(m),
            Err(e) => {
                let text = e.to_string();
                built = Some(e);
                Err(mujoban_learn::Error::Env(text))
            }
        },
        |m, touch| m.visit(touch),
    );
    match (model, built) {
        (Ok(m), _) => Ok(m),
        (Err(_), Some(e)) => Err(e),
        (Err(e), None) => Err(e.into()),
    }
}

/// The recurrent state of one slot: hidden then cell, `2 * lstm_hidden` values.
pub type SlotState = Vec<f32>;

/// The state tensors of `states` (each `2 * hidden` long).
pub fn state_tensor(states: &[&[f32]], hidden: usize, device: &Device) -> Result<CoreState> {
    let b = states.len();
    let (mut h, mut c) = (Vec::with_capacity(b * hidden), Vec::with_capacity(b * hidden));
    for s in states {
        h.extend_from_slice(&s[..hidden]);
        c.extend_from_slice(&s[hidden..2 * hidden]);
    }
    Ok(CoreState::new(
        matrix(&c, b, hidden, device)?,
        matrix(&h, b, hidden, device)?,
    ))
}

/// The per-slot states in `state` (`[B, hidden]` each), hidden then cell.
pub fn slot_states(state: CoreState) -> Vec<SlotState> {
    let [b, hidden] = state.hidden.dims();
    let h = state.hidden.into_data().try_to_vec::<f32>().expect("float state");
    let c = state.cell.into_data().try_to_vec::<f32>().expect("float state");
    (0..b)
        .map(|i| {
            let mut s = h[i * hidden..(i + 1) * hidden].to_vec();
            s.extend_from_slice(&c[i * hidden..(i + 1) * hidden]);
            s
        })
        .collect()
}

/// One step's outputs for one slot.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StepOutput {
    /// The action means.
    pub mean: [f32; ACTIONS],
    /// The completion probability.
    pub completion: f32,
}

/// A controller network on a plain (inference) device.
#[derive(Clone, Debug)]
pub struct ControllerNet {
    config: ControllerNetConfig,
    model: ControllerModel,
    device: Device,
}

impl ControllerNet {
    /// Wraps `model` (built from `config`), moving it off autodiff for acting.
    pub fn new(config: ControllerNetConfig, model: &ControllerModel) -> ControllerNet {
        ControllerNet {
            config,
            model: model.valid(),
            device: Device::flex(),
        }
    }

    /// A freshly initialised (untrained) network of shape `config`, its weights drawn from
    /// `seed` exactly as a training run with that seed starts.
    pub fn init(config: ControllerNetConfig, seed: u64) -> Result<ControllerNet> {
        let device = Device::flex().autodiff();
        let model = init_model(&config, &device, seed)?;
        Ok(ControllerNet::new(config, &model))
    }

    /// The network's shape.
    pub fn config(&self) -> &ControllerNetConfig {
        &self.config
    }

    /// The zero state of a slot (an instruction's start).
    pub fn initial_state(&self) -> SlotState {
        vec![0.0; 2 * self.config.lstm_hidden]
    }

    /// One step for `states.len()` slots: `images` `[B, 32, 32, 3]` bytes, `features`
    /// `[B, FEATURES]`; each slot's state is advanced in place.
    pub fn step(
        &self,
        images_u8: &[u8],
        features: &[f32],
        states: &mut [&mut SlotState],
    ) -> Result<Vec<StepOutput>> {
        let b = states.len();
        if images_u8.len() != b * IMAGE_BYTES || features.len() != b * FEATURES {
            return Err(Error::Config(format!(
                "controller step: {b} slots need {} image bytes and {} features, got {} and {}",
                b * IMAGE_BYTES,
                b * FEATURES,
                images_u8.len(),
                features.len()
            )));
        }
        let hidden = self.config.lstm_hidden;
        let refs: Vec<&[f32]> = states.iter().map(|s| s.as_slice()).collect();
        let state = state_tensor(&refs, hidden, &self.device)?;
        let x = images(images_u8, b, IMAGE_SIZE, IMAGE_SIZE, &self.device)?;
        let f = matrix(features, b, FEATURES, &self.device)?;
        let (out, next) = self.model.step(x, f, state);
        let mean = out.mean.into_data().try_to_vec::<f32>().expect("float mean");
        let logit = out
            .completion
            .into_data()
            .try_to_vec::<f32>()
            .expect("float logit");
        for (s, n) in states.iter_mut().zip(slot_states(next)) {
            **s = n;
        }
        Ok((0..b)
            .map(|i| StepOutput {
                mean: [mean[2 * i], mean[2 * i + 1]],
                completion: 1.0 / (1.0 + (-logit[i]).exp()),
            })
            .collect())
    }

    /// Loads a model folder written by [`ControllerNet::save`].
    pub fn load(dir: &Path) -> Result<ControllerNet> {
        let config: ControllerNetConfig = mujoban_learn::run::load_config(dir)?;
        let device = Device::flex();
        let model = mujoban_learn::run::load_weights(dir, config.init(&device)?)?;
        Ok(ControllerNet {
            config,
            model,
            device,
        })
    }

    /// Writes `net.toml` and `weights.bpk` into `dir` (created if missing), each atomically.
    pub fn save(&self, dir: &Path) -> Result<()> {
        Ok(mujoban_learn::run::save_model(dir, &self.config, &self.model)?)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use burn::optim::GradientsParams;

    /// Every head-only forward gives the plain forward's outputs. With the policy head alone
    /// a loss on the mean reaches that head but not the torso, while a loss on the completion
    /// logit still reaches the torso (and the plain forward's mean does too); with the
    /// completion head alone the completion loss reaches that head and not the torso.
    #[test]
    fn head_only_forwards_keep_that_heads_gradients_out_of_the_torso() {
        let device = Device::flex().autodiff();
        let model = init_model(&ControllerNetConfig::default(), &device, 3).unwrap();
        let (b, t) = (2, 3);
        let images = Tensor::<5>::ones([b, t, 3, IMAGE_SIZE, IMAGE_SIZE], &device).mul_scalar(0.3);
        let features = Tensor::<3>::ones([b, t, FEATURES], &device).mul_scalar(0.1);
        let starts = Tensor::<2>::zeros([b, t], &device);
        let run = |trained: Trained| {
            let (i, f, s) = (images.clone(), features.clone(), starts.clone());
            model.forward_with(trained, i, f, None, s)
        };
        let values = |x: Tensor<3>| x.into_data().try_to_vec::<f32>().unwrap();
        for trained in [Trained::PolicyHead, Trained::CompletionHead] {
            let (plain, split) = (run(Trained::Whole), run(trained));
            assert_eq!(values(plain.mean), values(split.mean), "{trained:?}");
            assert_eq!(values(plain.completion), values(split.completion), "{trained:?}");
        }
        // A fresh forward per backward: burn's tape is consumed by each.
        let torso = |loss: Tensor<1>| GradientsParams::from_grads(loss.backward(), &model.torso).len();
        let head = |loss: Tensor<1>| GradientsParams::from_grads(loss.backward(), &model.policy).len();
        assert_eq!(
            torso(run(Trained::PolicyHead).mean.sum()),
            0,
            "the mean's loss stays in the head"
        );
        assert!(
            head(run(Trained::PolicyHead).mean.sum()) > 0,
            "the policy head learns"
        );
        assert!(
            torso(run(Trained::PolicyHead).completion.sum()) > 0,
            "the completion loss trains the torso"
        );
        assert!(
            torso(run(Trained::Whole).mean.sum()) > 0,
            "the plain forward trains the torso"
        );
        let completion_head =
            |loss: Tensor<1>| GradientsParams::from_grads(loss.backward(), &model.completion).len();
        assert_eq!(
            torso(run(Trained::CompletionHead).completion.sum()),
            0,
            "the completion loss stays in its head"
        );
        assert!(
            completion_head(run(Trained::CompletionHead).completion.sum()) > 0,
            "the completion head learns"
        );
    }
}
