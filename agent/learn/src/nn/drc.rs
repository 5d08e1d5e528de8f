//! DRC(D, N), the repeated ConvLSTM planner of Guez et al. 2019 (LEARNING.md 5): a conv
//! encoder of the 10x10x4 abstract state, D ConvLSTM layers ticked N times per step with the
//! encoding skipped into every layer, a top-down skip from the last layer to the first,
//! pool-and-inject, and trainable initial states; policy logits and Q-values over the five
//! instructions of `mujoban_levels::Action::ALL` (N, E, S, W, stay).
//!
//! The paper's planner is the feed-forward variant ([`Drc::forward`]): every call starts from
//! the trainable initial state. [`Drc::step`] carries the state instead (the original DRC).

use burn::module::{Module, Param};
use burn::nn::conv::{Conv2d, Conv2dConfig};
use burn::nn::{Initializer, Linear, LinearConfig, PaddingConfig2d};
use burn::tensor::activation::relu;
use burn::tensor::{Device, Tensor};
use mujoban_levels::{Action, Channel};
use serde::{Deserialize, Serialize};

use super::conv_lstm::{ConvLstmCell, ConvLstmConfig, ConvLstmState};
use crate::error::{Error, Result};

mod widen;

/// The shape of a [`Drc`]. The default is DRC(3, 3) with the paper's widths.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct DrcConfig {
    /// Input planes (default 4: wall, target, player, box; `levels::env::CHANNELS`).
    pub input_channels: usize,
    /// Grid height and width, cells (default `[10, 10]`, the padded level size).
    pub grid: [usize; 2],
    /// Channels of the encoder's 3x3 ReLU'd convolutions, in order (default `[32, 32]`).
    pub encoder: Vec<usize>,
    /// Hidden channels of every ConvLSTM layer (default 32).
    pub hidden: usize,
    /// D, the number of stacked ConvLSTM layers (default 3).
    pub depth: usize,
    /// N, the ticks of the stack per step (default 3).
    pub ticks: usize,
    /// Width of the ReLU'd FC layer before the heads (default 256).
    pub fc: usize,
    /// Outputs of the policy and Q heads (default 5, `Action::COUNT`).
    pub actions: usize,
    /// Also feed the FC layer the last layer's hidden state at the player's cell and at its
    /// four neighbours (N, E, S, W), read through the input's player plane (default false, the
    /// paper's DRC). The flattened map gives the FC layer every cell at a fixed place, so it
    /// must learn each player position apart; this readout gives it the player's surroundings
    /// at one place whatever the position.
    pub player_readout: bool,
    /// A third head beside policy and Q: per action, the logit of "this move leads to a
    /// position with no solution" (a deadlock), learned from the solver's answers (default
    /// false, the paper's DRC).
    pub dead_head: bool,
}

impl Default for DrcConfig {
    fn default() -> Self {
        Self {
            input_channels: mujoban_levels::encoding::CHANNELS,
            grid: [mujoban_levels::difficulty::PADDED_SIZE; 2],
            encoder: vec![32, 32],
            hidden: 32,
            depth: 3,
            ticks: 3,
            fc: 256,
            actions: Action::COUNT,
            player_readout: false,
            dead_head: false,
        }
    }
}

impl DrcConfig {
    /// DRC(`depth`, `ticks`) with the default widths.
    pub fn new(depth: usize, ticks: usize) -> Self {
        Self {
            depth,
            ticks,
            ..Self::default()
        }
    }

    /// Checks that every size is positive.
    pub fn validate(&self) -> Result<()> {
        let sizes = [
            ("drc.input_channels", self.input_channels),
            ("drc.grid", self.grid[0].min(self.grid[1])),
            ("drc.hidden", self.hidden),
            ("drc.depth", self.depth),
            ("drc.ticks", self.ticks),
            ("drc.fc", self.fc),
            ("drc.actions", self.actions),
        ];
        for (field, value) in sizes {
            if value == 0 {
                return Err(Error::Config {
                    field,
                    value: "0".into(),
                    reason: "must be positive",
                });
            }
        }
        if self.encoder.is_empty() || self.encoder.contains(&0) {
            return Err(Error::Config {
                field: "drc.encoder",
                value: format!("{:?}", self.encoder),
                reason: "needs at least one convolution, all widths positive",
            });
        }
        Ok(())
    }

    /// Validates the config and builds the network on `device`.
    pub fn init(&self, device: &Device) -> Result<Drc> {
        self.validate()?;
        let mut encoder = Vec::with_capacity(self.encoder.len());
        let mut cin = self.input_channels;
        for &c in &self.encoder {
            encoder.push(
                Conv2dConfig::new([cin, c], [3, 3])
                    .with_padding(PaddingConfig2d::Explicit(1, 1, 1, 1))
                    .init(device),
            );
            cin = c;
        }
        let (c, [h, w]) = (self.hidden, self.grid);
        let cell = ConvLstmConfig {
            input: cin + 2 * c,
            hidden: c,
            ..ConvLstmConfig::default()
        };
        let zeros = || Initializer::Zeros.init([c, h, w], device);
        Ok(Drc {
            encoder,
            cells: (0..self.depth)
                .map(|_| cell.init(device))
                .collect::<Result<_>>()?,
            inject: (0..self.depth)
                .map(|_| LinearConfig::new(2 * c, c).init(device))
                .collect(),
            initial_cell: (0..self.depth).map(|_| zeros()).collect(),
            initial_hidden: (0..self.depth).map(|_| zeros()).collect(),
            fc: LinearConfig::new(c * h * w, self.fc).init(device),
            readout: self.player_readout.then(|| {
                LinearConfig::new(READOUT_CELLS * c, self.fc)
                    .with_bias(false)
                    .init(device)
            }),
            policy: LinearConfig::new(self.fc, self.actions).init(device),
            q: LinearConfig::new(self.fc, self.actions).init(device),
            dead: self
                .dead_head
                .then(|| LinearConfig::new(self.fc, self.actions).init(device)),
            ticks: self.ticks,
        })
    }
}

/// Cells of the player readout: the player's own and its four neighbours.
const READOUT_CELLS: usize = 5;

/// The state of the D layers, carried between steps by [`Drc::step`].
#[derive(Debug, Clone)]
pub struct DrcState {
    /// One ConvLSTM state per layer, first to last.
    pub layers: Vec<ConvLstmState>,
}

/// What a DRC step outputs.
#[derive(Debug, Clone)]
pub struct DrcOutput {
    /// Policy logits over `Action::ALL`, `[B, actions]`.
    pub logits: Tensor<2>,
    /// Q-value of each action, `[B, actions]`.
    pub q: Tensor<2>,
    /// Deadlock logits of each action, `[B, actions]` (with `dead_head` only).
    pub dead: Option<Tensor<2>>,
}

/// The DRC(D, N) network built by [`DrcConfig::init`].
#[derive(Module, Debug)]
pub struct Drc {
    encoder: Vec<Conv2d>,
    cells: Vec<ConvLstmCell>,
    inject: Vec<Linear>,
    initial_cell: Vec<Param<Tensor<3>>>,
    initial_hidden: Vec<Param<Tensor<3>>>,
    fc: Linear,
    readout: Option<Linear>,
    policy: Linear,
    q: Linear,
    dead: Option<Linear>,
    ticks: usize,
}

impl Drc {
    /// This network with a freshly initialised dead head if it has none (the rest
    /// unchanged): a trained DRC without one gets one to learn.
    pub fn with_dead_head(mut self, device: &Device) -> Drc {
        if self.dead.is_none() {
            let [fc, actions] = self.policy.weight.dims();
            self.dead = Some(LinearConfig::new(fc, actions).init(device));
        }
        self
    }

    /// The trainable initial state, repeated for `batch` inputs.
    pub fn initial_state(&self, batch: usize) -> DrcState {
        let expand = |p: &Param<Tensor<3>>| {
            let p = p.val();
            let [c, h, w] = p.dims();
            p.unsqueeze_dim::<4>(0).expand([batch, c, h, w])
        };
        let layers = self
            .initial_cell
            .iter()
            .zip(&self.initial_hidden)
            .map(|(cell, hidden)| ConvLstmState {
                cell: expand(cell),
                hidden: expand(hidden),
            })
            .collect();
        DrcState { layers }
    }

    /// The feed-forward planner: one step from the trainable initial state.
    ///
    /// # Shapes
    /// - `states`: `[B, input_channels, H, W]` (see [`crate::nn::input::abstract_states`])
    /// - output: logits and Q `[B, actions]`
    pub fn forward(&self, states: Tensor<4>) -> DrcOutput {
        let batch = states.dims()[0];
        self.step(states, self.initial_state(batch)).0
    }

    /// One step of N ticks from `state`, returning the outputs and the next state.
    ///
    /// # Shapes
    /// - `states`: `[B, input_channels, H, W]`; `state`: `[B, hidden, H, W]` per layer
    /// - output: logits and Q `[B, actions]`, and the next state
    pub fn step(&self, states: Tensor<4>, state: DrcState) -> (DrcOutput, DrcState) {
        let player = self.readout.as_ref().map(|_| {
            let [b, _, h, w] = states.dims();
            states.clone().slice([
                0..b,
                Channel::Player.index()..Channel::Player.index() + 1,
                0..h,
                0..w,
            ])
        });
        let mut e = states;
        for conv in &self.encoder {
            e = relu(conv.forward(e));
        }
        let [b, _, h, w] = e.dims();
        let mut layers = state.layers;
        for _ in 0..self.ticks {
            // Top-down skip: the first layer sees the last layer's hidden state of the previous tick.
            let mut below = layers[layers.len() - 1].hidden.clone();
            for (d, cell) in self.cells.iter().enumerate() {
                let own = layers[d].clone();
                let c = cell.hidden_size();
                let mean = own.hidden.clone().mean_dims(&[2, 3]).reshape([b, c]);
                let max = own.hidden.clone().max_dims(&[2, 3]).reshape([b, c]);
                let inject = self.inject[d].forward(Tensor::cat(vec![mean, max], 1));
                let inject = inject.reshape([b, c, 1, 1]).expand([b, c, h, w]);
                let next = cell.forward(Tensor::cat(vec![e.clone(), below, inject], 1), own);
                below = next.hidden.clone();
                layers[d] = next;
            }
        }
        let top = layers[layers.len() - 1].hidden.clone();
        let mut x = self.fc.forward(top.clone().flatten(1, 3));
        if let (Some(readout), Some(player)) = (&self.readout, player) {
            x = x + readout.forward(player_surroundings(top, player));
        }
        let x = relu(x);
        let output = DrcOutput {
            logits: self.policy.forward(x.clone()),
            q: self.q.forward(x.clone()),
            dead: self.dead.as_ref().map(|head| head.forward(x)),
        };
        (output, DrcState { layers })
    }
}

/// The features of `map` at the player's cell and at its N, E, S and W neighbours (zeros past
/// the edge), concatenated in that order.
///
/// # Shapes
/// - `map`: `[B, C, H, W]`; `player`: `[B, 1, H, W]`, one 1 per sample
/// - output: `[B, 5 * C]`
fn player_surroundings(map: Tensor<4>, player: Tensor<4>) -> Tensor<2> {
    let [b, c, h, w] = map.dims();
    // The player plane moved by (dr, dc), with zeros shifted in, marks the neighbour in that
    // direction; a zero-padded copy gives every shift as a window.
    let padded = Tensor::<4>::zeros([b, 1, h + 2, w + 2], &map.device())
        .slice_assign([0..b, 0..1, 1..h + 1, 1..w + 1], player);
    // The window at (1 - dr, 1 - dc) for the player itself, then N (-1, 0), E (0, 1),
    // S (1, 0) and W (0, -1).
    let windows: [(usize, usize); READOUT_CELLS] = [(1, 1), (2, 1), (1, 0), (0, 1), (1, 2)];
    let reads = windows
        .iter()
        .map(|&(r, q)| {
            let marker = padded
                .clone()
                .slice([0..b, 0..1, r..r + h, q..q + w])
                .expand([b, c, h, w]);
            (map.clone() * marker).sum_dims(&[2, 3]).reshape([b, c])
        })
        .collect();
    Tensor::cat(reads, 1)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::nn::params_without_grad_in_trials;
    use burn::tensor::Distribution;

    fn tiny(depth: usize, ticks: usize) -> DrcConfig {
        DrcConfig {
            grid: [5, 4],
            encoder: vec![4, 4],
            hidden: 3,
            fc: 8,
            ..DrcConfig::new(depth, ticks)
        }
    }

    fn random_states(batch: usize, device: &Device) -> Tensor<4> {
        Tensor::<4>::random([batch, 4, 5, 4], Distribution::Bernoulli(0.3), device)
    }

    #[test]
    fn heads_have_one_output_per_action() {
        let device = Device::flex();
        for (d, n) in [(1, 1), (3, 3), (2, 1)] {
            let drc = tiny(d, n).init(&device).unwrap();
            let out = drc.forward(random_states(2, &device));
            assert_eq!(out.logits.dims(), [2, Action::ALL.len()], "DRC({d}, {n})");
            assert_eq!(out.q.dims(), [2, Action::ALL.len()], "DRC({d}, {n})");
            let (_, state) = drc.step(random_states(2, &device), drc.initial_state(2));
            assert_eq!(state.layers.len(), d);
            assert_eq!(state.layers[0].hidden.dims(), [2, 3, 5, 4]);
        }
    }

    #[test]
    fn feed_forward_calls_do_not_depend_on_earlier_calls() {
        let device = Device::flex();
        let drc = tiny(2, 2).init(&device).unwrap();
        let x = random_states(3, &device);
        let first = drc.forward(x.clone()).logits;
        let _ = drc.forward(random_states(3, &device));
        let again = drc.forward(x.clone()).logits;
        let diff: f32 = (first.clone() - again).abs().max().into_scalar();
        assert_eq!(diff, 0.0, "feed-forward DRC changed between identical calls");
        // Carrying the state from a previous step does change the output.
        let (_, state) = drc.step(x.clone(), drc.initial_state(3));
        let carried = drc.step(x, state).0.logits;
        let moved: f32 = (first - carried).abs().max().into_scalar();
        assert!(moved > 0.0, "a carried state left the output unchanged");
    }

    #[test]
    fn every_parameter_gets_a_gradient() {
        // Two ticks at least: the initial states start at zero, so at the first tick the
        // pool-and-inject weights see zeros; from the second on they see hidden states.
        for (d, n) in [(1, 2), (3, 2)] {
            let device = Device::flex().autodiff();
            let missing = params_without_grad_in_trials(3, || {
                let drc = tiny(d, n).init(&device).unwrap();
                let out = drc.forward(random_states(2, &device));
                let grads = (out.logits.sum() + out.q.powf_scalar(2.0).sum()).backward();
                (drc, grads)
            });
            assert!(missing.is_empty(), "DRC({d}, {n}): no gradient for {missing:?}");
        }
    }

    #[test]
    fn the_readout_reads_the_players_cell_and_its_neighbours() {
        let device = Device::flex();
        // One channel whose value at (r, c) is 10 r + c, on a 3x4 map; the player at (0, 2).
        let map: Vec<f32> = (0..3)
            .flat_map(|r| (0..4).map(move |c| (10 * r + c) as f32))
            .collect();
        let map = Tensor::<1>::from_floats(map.as_slice(), &device).reshape([1, 1, 3, 4]);
        let mut player = [0.0f32; 12];
        player[2] = 1.0;
        let player = Tensor::<1>::from_floats(player.as_slice(), &device).reshape([1, 1, 3, 4]);
        let read: Vec<f32> = player_surroundings(map, player).into_data().try_to_vec().unwrap();
        // Itself 2; north is past the edge (0); east 3; south 12; west 1.
        assert_eq!(read, vec![2.0, 0.0, 3.0, 12.0, 1.0]);
    }

    #[test]
    fn the_readout_gets_gradients_and_adds_weights() {
        let device = Device::flex().autodiff();
        let config = DrcConfig {
            player_readout: true,
            ..tiny(1, 2)
        };
        let missing = params_without_grad_in_trials(3, || {
            let drc = config.init(&device).unwrap();
            let out = drc.forward(random_states(2, &device));
            let grads = (out.logits.sum() + out.q.powf_scalar(2.0).sum()).backward();
            (drc, grads)
        });
        assert!(missing.is_empty(), "no gradient for {missing:?}");
        let plain = DrcConfig::new(1, 2).init(&Device::flex()).unwrap();
        let with = DrcConfig {
            player_readout: true,
            ..DrcConfig::new(1, 2)
        }
        .init(&Device::flex())
        .unwrap();
        assert!(with.num_params() > plain.num_params(), "the readout adds weights");
    }

    #[test]
    fn the_dead_head_has_one_logit_per_action_and_gets_gradients() {
        let device = Device::flex().autodiff();
        let config = DrcConfig {
            dead_head: true,
            ..tiny(1, 2)
        };
        let missing = params_without_grad_in_trials(3, || {
            let drc = config.init(&device).unwrap();
            let out = drc.forward(random_states(2, &device));
            let dead = out.dead.expect("a dead head");
            assert_eq!(dead.dims(), [2, Action::ALL.len()]);
            let grads = (out.logits.sum() + out.q.powf_scalar(2.0).sum() + dead.sum()).backward();
            (drc, grads)
        });
        assert!(missing.is_empty(), "no gradient for {missing:?}");
        // Attaching one to a network without it keeps every other output.
        let plain = tiny(1, 2).init(&Device::flex()).unwrap();
        assert!(plain.forward(random_states(1, &Device::flex())).dead.is_none());
        let x = random_states(2, &Device::flex());
        let before = plain.forward(x.clone()).logits;
        let with = plain.with_dead_head(&Device::flex());
        let out = with.forward(x);
        let diff: f32 = (before - out.logits).abs().max().into_scalar();
        assert_eq!(diff, 0.0, "the policy moved");
        assert!(out.dead.is_some());
    }

    #[test]
    fn invalid_configs_are_errors() {
        let device = Device::flex();
        assert!(DrcConfig::new(0, 1).init(&device).is_err());
        assert!(DrcConfig::new(1, 0).init(&device).is_err());
        assert!(
            DrcConfig {
                encoder: vec![],
                ..DrcConfig::default()
            }
            .init(&device)
            .is_err()
        );
    }
}
