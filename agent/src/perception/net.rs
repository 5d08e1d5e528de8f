//! Perception's network (AGENT.md section 4): the egocentric image through a ResNet to a
//! feature map; the geometry-aware attention frame processor turns it into one feature vector
//! per abstract cell, from each cell's centre relative to the walker's pose; a ConvLSTM over
//! the 10x10 map is the belief; a per-cell classifier gives the logits of the four layers.
//!
//! The attention logits start from where the camera projects each cell (a prior the CNN
//! corrects), and the pose-only cell features of [`geometry`](super::geometry) go to the belief and the
//! classifier (two 1x1 convolutions with a ReLU between) beside the attended ones, so the
//! belief can tell cells in view from cells out of it, and the agent layer can find the
//! walker's own cell.
//!
//! [`PerceptionModel`] is the burn module (training); [`PerceptionNet`] the deployable one
//! (inference device, model folder `net.toml` + `weights.bpk`, per-slot belief state).

use super::decode::Decode;
use super::geometry::{CELL_FEATURES, CellGeometry, IN_VIEW, TENT, cell_geometry};
use crate::error::{Error, Result};
use burn::module::Module;
use burn::nn::conv::{Conv2d, Conv2dConfig};
use burn::nn::pool::AvgPool2dConfig;
use burn::prelude::*;
use burn::tensor::activation::{relu, sigmoid};
use mujoban_learn::nn::input::images;
use mujoban_learn::nn::{
    CellAttention, CellAttentionConfig, ConvLstmCell, ConvLstmConfig, ConvLstmState, ResNet, ResNetConfig,
};
use mujoban_levels::{CHANNELS, Channel};
use mujoban_sim::config::ARENA_SIZE;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// Side of the egocentric image perception reads, pixels (the render as it comes).
pub const IMAGE_SIZE: usize = 64;
/// Bytes of one input image.
pub const IMAGE_BYTES: usize = IMAGE_SIZE * IMAGE_SIZE * 3;
/// Abstract cells estimated (the padded 10x10 arena, row-major).
pub const CELLS: usize = ARENA_SIZE * ARENA_SIZE;
/// Cell centres in the walker's frame are divided by this, metres (about half the arena).
pub const RELATIVE_SCALE: f32 = 5.0;

/// The shape of the perception network.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PerceptionNetConfig {
    /// Output channels of the image encoder's sections (default `[16, 32]`); its feature map
    /// is attended, so it has no fully connected layer.
    pub channels: Vec<usize>,
    /// Residual blocks per encoder section (default 1).
    pub blocks: usize,
    /// Stride of the encoder's first convolution (default 2: 64x64 in, an 8x8 feature map
    /// out with two sections).
    pub first_stride: usize,
    /// Hidden channels of the attention CNN (default `[32]`).
    pub attention_hidden: Vec<usize>,
    /// Kernel of the attention CNN (default 1: a per-pixel MLP of the cell's and the pixel's
    /// coordinates, which is what the projection of a cell into the image depends on).
    pub attention_kernel: usize,
    /// Channels of the ConvLSTM belief (default 32).
    pub belief: usize,
    /// Kernel of the belief's convolutions (default 3).
    pub kernel: usize,
    /// Hidden channels of the per-cell classifier (two 1x1 convolutions; default 32).
    pub head_hidden: usize,
    /// The belief reads a frame every this many control steps (default 4: 5 frames per
    /// simulated second), in training and in the deployed module alike.
    pub frame_skip: u32,
    /// Hidden channels of the evidence map's per-cell MLP (default 32; 0: no evidence map).
    /// The evidence map is a running, gated average of per-frame logits for the cells in view
    /// (see [`PerceptionModel::step`]), added to the classifier's output.
    pub evidence_hidden: usize,
    /// The walker layer's logits start from this times the walker tent (default 20; 0:
    /// none). The tent is 1 on the cell centre nearest the pose and falls to 0 at the
    /// neighbouring centres, so the largest is the cell the pose rounds to; the classifier
    /// learns the rest (a walker standing on a box keeps its last cell). Adam at 1e-3 would
    /// take thousands of steps to grow a weight this large.
    pub walker_prior: f32,
}

impl Default for PerceptionNetConfig {
    fn default() -> Self {
        PerceptionNetConfig {
            channels: vec![16, 32],
            blocks: 1,
            first_stride: 2,
            attention_hidden: vec![32],
            attention_kernel: 1,
            belief: 32,
            kernel: 3,
            head_hidden: 32,
            frame_skip: 4,
            evidence_hidden: 32,
            walker_prior: 20.0,
        }
    }
}

impl PerceptionNetConfig {
    /// The image encoder.
    pub fn encoder(&self) -> ResNetConfig {
        ResNetConfig {
            image_size: [IMAGE_SIZE, IMAGE_SIZE],
            in_channels: 3,
            channels: self.channels.clone(),
            blocks: self.blocks,
            first_stride: self.first_stride,
            fc: None,
        }
    }

    /// Checks the sizes.
    pub fn validate(&self) -> Result<()> {
        self.encoder()
            .validate()
            .map_err(|e| Error::Config(format!("net: {e}")))?;
        if self.belief == 0 || self.head_hidden == 0 || self.kernel.is_multiple_of(2) || self.frame_skip == 0
        {
            return Err(Error::Config(format!(
                "net: belief {}, head_hidden {} and frame_skip {} must be positive and kernel {} odd",
                self.belief, self.head_hidden, self.frame_skip, self.kernel
            )));
        }
        Ok(())
    }

    /// Builds the network on `device`.
    pub fn init(&self, device: &Device) -> Result<PerceptionModel> {
        self.validate()?;
        let learn = |e: mujoban_learn::Error| Error::Config(e.to_string());
        let encoder = self.encoder().init(device).map_err(learn)?;
        let attention = CellAttentionConfig {
            grid: [ARENA_SIZE, ARENA_SIZE],
            hidden: self.attention_hidden.clone(),
            kernel: self.attention_kernel,
        }
        .init(device)
        .map_err(learn)?;
        let belief = ConvLstmConfig {
            input: self.encoder().feature_channels() + 3 + CELL_FEATURES,
            hidden: self.belief,
            kernel: self.kernel,
            ..ConvLstmConfig::default()
        }
        .init(device)
        .map_err(learn)?;
        let seen = self.encoder().feature_channels() + 3 + CELL_FEATURES;
        let evidence = (self.evidence_hidden > 0).then(|| Evidence {
            hidden: Conv2dConfig::new([seen, self.evidence_hidden], [1, 1]).init(device),
            out: Conv2dConfig::new([self.evidence_hidden, 2 * CHANNELS], [1, 1]).init(device),
        });
        let head_in = self.belief + seen + self.memory_channels();
        let hidden = Conv2dConfig::new([head_in, self.head_hidden], [1, 1]).init(device);
        let head = Conv2dConfig::new([self.head_hidden, CHANNELS], [1, 1]).init(device);
        Ok(PerceptionModel {
            encoder,
            attention,
            belief,
            evidence,
            hidden,
            head,
            walker_prior: self.walker_prior,
        })
    }

    /// Channels of the evidence map's state (logits and confidence per layer; 0 without it).
    fn memory_channels(&self) -> usize {
        if self.evidence_hidden > 0 { 2 * CHANNELS } else { 0 }
    }

    /// Floats in one slot's belief state (the ConvLSTM's cell then hidden maps, then the
    /// evidence map's logits and confidence).
    pub fn state_len(&self) -> usize {
        (2 * self.belief + self.memory_channels()) * CELLS
    }

    /// The zero belief of `b` slots (an episode's start).
    pub fn zero_state(&self, b: usize, device: &Device) -> PerceptionState {
        let n = ARENA_SIZE;
        PerceptionState {
            lstm: ConvLstmState::zeros(b, self.belief, [n, n], device),
            memory: (self.memory_channels() > 0)
                .then(|| Tensor::zeros([b, self.memory_channels(), n, n], device)),
        }
    }
}

/// The per-cell MLP that reads what a frame shows of each cell (two 1x1 convolutions): per
/// layer, a logit and a gate logit.
#[derive(Module, Debug)]
pub struct Evidence {
    hidden: Conv2d,
    out: Conv2d,
}

/// Perception's recurrent state for a batch: the ConvLSTM belief and, when the network has
/// one, the evidence map (`[B, 2 CHANNELS, 10, 10]`: per layer the running logit, then the
/// confidence, the share of gate mass it has collected).
#[derive(Clone, Debug)]
pub struct PerceptionState {
    /// The ConvLSTM's state.
    pub lstm: ConvLstmState,
    /// The evidence map.
    pub memory: Option<Tensor<4>>,
}

impl PerceptionState {
    /// The state cut from the autodiff graph (truncated back-propagation through time).
    pub fn detach(self) -> PerceptionState {
        PerceptionState {
            lstm: ConvLstmState {
                cell: self.lstm.cell.detach(),
                hidden: self.lstm.hidden.detach(),
            },
            memory: self.memory.map(|m| m.detach()),
        }
    }

    /// The state with each slot multiplied by `keep` (`[B, 1, 1, 1]`: 0 forgets a slot).
    pub fn scale(self, keep: Tensor<4>) -> PerceptionState {
        PerceptionState {
            lstm: ConvLstmState {
                cell: self.lstm.cell * keep.clone(),
                hidden: self.lstm.hidden * keep.clone(),
            },
            memory: self.memory.map(|m| m * keep),
        }
    }
}

/// The perception network, built by [`PerceptionNetConfig::init`].
#[derive(Module, Debug)]
pub struct PerceptionModel {
    encoder: ResNet,
    attention: CellAttention,
    belief: ConvLstmCell,
    evidence: Option<Evidence>,
    hidden: Conv2d,
    head: Conv2d,
    walker_prior: f32,
}

impl PerceptionModel {
    /// One step of the belief for a batch of frames.
    ///
    /// With an evidence map, a per-cell MLP reads what this frame shows of each cell and gives
    /// per layer a logit `e` and a gate `g = sigmoid(.) * in_view`; the map's logit moves to
    /// `m + g (e - m)` and its confidence to `c + g (1 - c)` (an occupancy grid in log-odds,
    /// with learned trust per view). Cells out of view keep what they had, so memory needs no
    /// learning; the classifier reads the map beside the ConvLSTM and adds its own output to
    /// the map's logits. The walker layer's logits get [`PerceptionNetConfig::walker_prior`]
    /// times the walker tent.
    ///
    /// # Shapes
    /// - `images`: `[B, 3, 64, 64]`; `geometry`: of the frames' poses (see [`geometry`](super::geometry))
    /// - output: logits `[B, CHANNELS, 10, 10]` (channels in `levels`' `Channel` order) and the
    ///   next state
    pub fn step(
        &self,
        images: Tensor<4>,
        geometry: CellGeometry,
        state: PerceptionState,
    ) -> (Tensor<4>, PerceptionState) {
        // The ResNet's map, and beside it the image's mean colour over each map position's
        // patch: walls, floor, pads and boxes differ in colour, which a fresh network's
        // features do not yet tell apart.
        let features = self.encoder.features(images.clone());
        let [b, _, fh, fw] = features.dims();
        let colour = AvgPool2dConfig::new([IMAGE_SIZE / fh, IMAGE_SIZE / fw])
            .with_strides([IMAGE_SIZE / fh, IMAGE_SIZE / fw])
            .init()
            .forward(images);
        let features = Tensor::cat(vec![features, colour], 1);
        let (per_cell, _) =
            self.attention
                .forward_with_prior(features, geometry.relative, Some(geometry.prior));
        let n = ARENA_SIZE;
        let in_view = geometry
            .features
            .clone()
            .slice([0..b, IN_VIEW..IN_VIEW + 1, 0..n, 0..n]);
        let tent = geometry
            .features
            .clone()
            .slice([0..b, TENT..TENT + 1, 0..n, 0..n]);
        let seen = Tensor::cat(vec![per_cell, geometry.features], 1);
        let lstm = self.belief.forward(seen.clone(), state.lstm);
        let memory = match (&self.evidence, state.memory) {
            (Some(ev), Some(m)) => {
                let out = ev.out.forward(relu(ev.hidden.forward(seen.clone())));
                let c = CHANNELS;
                let e = out.clone().slice([0..b, 0..c, 0..n, 0..n]);
                let gate = sigmoid(out.slice([0..b, c..2 * c, 0..n, 0..n])) * in_view;
                let logit = m.clone().slice([0..b, 0..c, 0..n, 0..n]);
                let conf = m.slice([0..b, c..2 * c, 0..n, 0..n]);
                let logit = logit.clone() + gate.clone() * (e - logit);
                let conf = conf.clone() + gate * conf.neg().add_scalar(1.0);
                Some(Tensor::cat(vec![logit, conf], 1))
            }
            _ => None,
        };
        // The classifier reads the belief, the evidence map and, as a skip past both, this
        // frame's attended features: a cell in view is classified from what is seen now, the
        // belief and the map carry the rest.
        let mut head_in = vec![lstm.hidden.clone(), seen];
        head_in.extend(memory.clone());
        let mut logits = self
            .head
            .forward(relu(self.hidden.forward(Tensor::cat(head_in, 1))));
        if let Some(m) = &memory {
            logits = logits + m.clone().slice([0..b, 0..CHANNELS, 0..n, 0..n]);
        }
        if self.walker_prior != 0.0 {
            let mut gain = [0.0f32; CHANNELS];
            gain[Channel::Player.index()] = self.walker_prior;
            let gain = Tensor::<4>::from_data(
                TensorData::new(gain.to_vec(), [1, CHANNELS, 1, 1]),
                &logits.device(),
            );
            logits = logits + tent * gain;
        }
        (logits, PerceptionState { lstm, memory })
    }
}

impl PerceptionNetConfig {
    /// The per-cell inputs of frames `images` (`[B, 64, 64, 3]` bytes) seen from `poses`
    /// for this network's feature map, the cells `hidden` marks (one mask per pose) given
    /// as out of view.
    pub fn geometry(
        &self,
        poses: &[[f32; 3]],
        images: &[u8],
        hidden: Option<&[[bool; CELLS]]>,
        device: &Device,
    ) -> CellGeometry {
        cell_geometry(poses, images, hidden, self.encoder().feature_size(), device)
    }
}

/// Builds the network of `config` on `device` with its weights drawn from `seed`.
pub(crate) fn init_model(
    config: &PerceptionNetConfig,
    device: &Device,
    seed: u64,
) -> Result<PerceptionModel> {
    config.validate()?;
    mujoban_learn::train::seeded_init(
        device,
        seed,
        || {
            config
                .init(device)
                .map_err(|e| mujoban_learn::Error::Env(e.to_string()))
        },
        |m, touch| m.visit(touch),
    )
    .map_err(Error::from)
}

/// The belief state tensors of `states` (each [`PerceptionNetConfig::state_len`] long).
pub(crate) fn state_tensor(
    states: &[&[f32]],
    config: &PerceptionNetConfig,
    device: &Device,
) -> PerceptionState {
    let b = states.len();
    let half = config.belief * CELLS;
    let mem = config.memory_channels() * CELLS;
    let (mut c, mut h, mut m) = (
        Vec::with_capacity(b * half),
        Vec::with_capacity(b * half),
        Vec::with_capacity(b * mem),
    );
    for s in states {
        c.extend_from_slice(&s[..half]);
        h.extend_from_slice(&s[half..2 * half]);
        m.extend_from_slice(&s[2 * half..2 * half + mem]);
    }
    let shape = [b, config.belief, ARENA_SIZE, ARENA_SIZE];
    PerceptionState {
        lstm: ConvLstmState {
            cell: Tensor::from_data(TensorData::new(c, shape), device),
            hidden: Tensor::from_data(TensorData::new(h, shape), device),
        },
        memory: (mem > 0).then(|| {
            Tensor::from_data(
                TensorData::new(m, [b, config.memory_channels(), ARENA_SIZE, ARENA_SIZE]),
                device,
            )
        }),
    }
}

/// The evidence-map logit [`PerceptionNet::write_box`] writes (probability 0.9975): a box
/// the agent itself moved is as certain as a plain view, and no more.
pub const WRITTEN_LOGIT: f32 = 6.0;

/// The per-slot states in `state`: the ConvLSTM's cell, its hidden map, then the evidence map.
pub(crate) fn slot_states(state: PerceptionState) -> Vec<Vec<f32>> {
    let [b, ..] = state.lstm.cell.dims();
    let floats = |t: Tensor<4>| t.into_data().try_to_vec::<f32>().expect("float state");
    let c = floats(state.lstm.cell);
    let h = floats(state.lstm.hidden);
    let m = state.memory.map(floats).unwrap_or_default();
    let half = c.len() / b.max(1);
    let mem = m.len() / b.max(1);
    (0..b)
        .map(|i| {
            let mut s = c[i * half..(i + 1) * half].to_vec();
            s.extend_from_slice(&h[i * half..(i + 1) * half]);
            s.extend_from_slice(&m[i * mem..(i + 1) * mem]);
            s
        })
        .collect()
}

/// A perception network on a plain (inference) device.
#[derive(Clone, Debug)]
pub struct PerceptionNet {
    config: PerceptionNetConfig,
    model: PerceptionModel,
    device: Device,
}

impl PerceptionNet {
    /// Wraps `model` (built from `config`), moving it off autodiff.
    pub fn new(config: PerceptionNetConfig, model: &PerceptionModel) -> PerceptionNet {
        PerceptionNet {
            config,
            model: model.valid(),
            device: Device::flex(),
        }
    }

    /// A freshly initialised (untrained) network of shape `config`, its weights drawn from
    /// `seed` exactly as a training run with that seed starts.
    pub fn init(config: PerceptionNetConfig, seed: u64) -> Result<PerceptionNet> {
        let device = Device::flex().autodiff();
        let model = init_model(&config, &device, seed)?;
        Ok(PerceptionNet::new(config, &model))
    }

    /// The network's shape.
    pub fn config(&self) -> &PerceptionNetConfig {
        &self.config
    }

    /// The zero belief (an episode's start).
    pub fn initial_state(&self) -> Vec<f32> {
        vec![0.0; self.config.state_len()]
    }

    /// One step for `states.len()` slots: `images_u8` `[B, 64, 64, 3]` bytes and `poses`,
    /// with `hidden` (one mask per slot) the cells read as out of view; each slot's state is
    /// advanced in place and its estimate, read from the logits by `decode`, written to
    /// `estimates` (`[B, 10, 10, CHANNELS]` bytes).
    #[allow(clippy::too_many_arguments)]
    pub fn step(
        &self,
        images_u8: &[u8],
        poses: &[[f32; 3]],
        hidden: Option<&[[bool; CELLS]]>,
        states: &mut [&mut Vec<f32>],
        decode: Decode,
        estimates: &mut [u8],
    ) -> Result<()> {
        let b = states.len();
        if images_u8.len() != b * IMAGE_BYTES
            || poses.len() != b
            || estimates.len() != b * CELLS * CHANNELS
            || hidden.is_some_and(|h| h.len() != b)
        {
            return Err(Error::Config(format!(
                "perception step: {b} slots need {} image bytes, {b} poses, {} estimate bytes and, if any, {b} hidden-cell masks; got {}, {}, {} and {}",
                b * IMAGE_BYTES,
                b * CELLS * CHANNELS,
                images_u8.len(),
                poses.len(),
                estimates.len(),
                hidden.map_or(0, |h| h.len())
            )));
        }
        let refs: Vec<&[f32]> = states.iter().map(|s| s.as_slice()).collect();
        let state = state_tensor(&refs, &self.config, &self.device);
        let x = images(images_u8, b, IMAGE_SIZE, IMAGE_SIZE, &self.device)?;
        let geometry = self.config.geometry(poses, images_u8, hidden, &self.device);
        let (logits, next) = self.model.step(x, geometry, state);
        let l = logits.into_data().try_to_vec::<f32>().expect("float logits");
        decode.apply(&l, estimates);
        for (s, n) in states.iter_mut().zip(slot_states(next)) {
            **s = n;
        }
        Ok(())
    }

    /// Writes into one slot's belief `state` that `cell` (row-major over the 10x10 map) now
    /// holds a box (`present`) or none: the evidence map's box logit there becomes
    /// +-[`WRITTEN_LOGIT`] with full confidence, as if a frame had shown it plainly; later
    /// frames that show the cell move it as they move any cell. Returns false, and changes
    /// nothing, for a network without an evidence map.
    pub fn write_box(&self, state: &mut [f32], cell: usize, present: bool) -> bool {
        let c = &self.config;
        if c.memory_channels() == 0 || cell >= CELLS || state.len() != c.state_len() {
            return false;
        }
        let memory = 2 * c.belief * CELLS;
        let layer = Channel::Box.index();
        state[memory + layer * CELLS + cell] = if present { WRITTEN_LOGIT } else { -WRITTEN_LOGIT };
        state[memory + (CHANNELS + layer) * CELLS + cell] = 1.0;
        true
    }

    /// Loads a model folder written by [`PerceptionNet::save`].
    pub fn load(dir: &Path) -> Result<PerceptionNet> {
        let config: PerceptionNetConfig = mujoban_learn::run::load_config(dir)?;
        let device = Device::flex();
        let model = mujoban_learn::run::load_weights(dir, config.init(&device)?)?;
        Ok(PerceptionNet {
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
pub(crate) mod tests {
    use super::*;

    #[test]
    fn every_parameter_gets_a_gradient_through_two_belief_steps() {
        use burn::tensor::Distribution;
        use mujoban_learn::nn::params_without_grad_in_trials;
        let config = PerceptionNetConfig {
            channels: vec![4, 8],
            attention_hidden: vec![4],
            belief: 4,
            head_hidden: 4,
            ..PerceptionNetConfig::default()
        };
        let missing = params_without_grad_in_trials(5, || {
            let device = Device::flex().autodiff();
            let model = config.init(&device).unwrap();
            let poses = [[0.2, -0.4, 0.3], [1.0, 1.0, 2.5]];
            let mut state = config.zero_state(2, &device);
            let mut loss = None;
            for _ in 0..2 {
                let images =
                    Tensor::<4>::random([2, 3, IMAGE_SIZE, IMAGE_SIZE], Distribution::Default, &device);
                let bytes: Vec<u8> = (0..2 * IMAGE_BYTES).map(|i| (i * 31 % 256) as u8).collect();
                let (logits, next) =
                    model.step(images, config.geometry(&poses, &bytes, None, &device), state);
                state = next;
                let l = logits.powf_scalar(2.0).sum();
                loss = Some(match loss {
                    Some(t) => t + l,
                    None => l,
                });
            }
            let grads = loss.unwrap().backward();
            (model, grads)
        });
        assert!(missing.is_empty(), "no gradient for {missing:?}");
    }

    /// A tiny network with an evidence map, for tests.
    pub(crate) fn tiny_with_evidence() -> PerceptionNetConfig {
        PerceptionNetConfig {
            channels: vec![4, 8],
            attention_hidden: vec![4],
            belief: 4,
            head_hidden: 4,
            evidence_hidden: 4,
            ..PerceptionNetConfig::default()
        }
    }

    #[test]
    fn the_evidence_map_keeps_cells_out_of_view_and_moves_cells_in_view() {
        let config = tiny_with_evidence();
        let device = Device::flex();
        let model = init_model(&config, &device, 3).unwrap();
        let n = ARENA_SIZE;
        // A remembered map: logit 2 and confidence 0.5 everywhere.
        let mut state = config.zero_state(1, &device);
        let memory: Vec<f32> = (0..2 * CHANNELS * CELLS)
            .map(|i| if i < CHANNELS * CELLS { 2.0 } else { 0.5 })
            .collect();
        state.memory = Some(Tensor::from_data(
            TensorData::new(memory, [1, 2 * CHANNELS, n, n]),
            &device,
        ));
        let c = mujoban_sim::world::cell_centre(5, 5, n, n);
        let bytes: Vec<u8> = (0..IMAGE_BYTES).map(|i| (i * 31 % 256) as u8).collect();
        let geometry = config.geometry(&[[c.x, c.y, 0.0]], &bytes, None, &device);
        let in_view = geometry.features.clone().into_data().try_to_vec::<f32>().unwrap()
            [IN_VIEW * CELLS..(IN_VIEW + 1) * CELLS]
            .to_vec();
        let image = images(&bytes, 1, IMAGE_SIZE, IMAGE_SIZE, &device).unwrap();
        let (_, next) = model.step(image, geometry, state);
        let m = next.memory.unwrap().into_data().try_to_vec::<f32>().unwrap();
        let (mut kept, mut moved) = (0, 0);
        for cell in 0..CELLS {
            for ch in 0..CHANNELS {
                let logit = m[ch * CELLS + cell];
                let conf = m[(CHANNELS + ch) * CELLS + cell];
                if in_view[cell] == 0.0 {
                    assert_eq!((logit, conf), (2.0, 0.5), "cell {cell} layer {ch} is out of view");
                    kept += 1;
                } else {
                    assert!(
                        conf > 0.5 && conf < 1.0,
                        "cell {cell} layer {ch}: confidence {conf}"
                    );
                    assert_ne!(logit, 2.0);
                    moved += 1;
                }
            }
        }
        assert!(kept > 0 && moved > 0, "{kept} kept, {moved} moved");
    }
}
