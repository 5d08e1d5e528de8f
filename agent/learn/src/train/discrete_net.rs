//! The networks of the discrete MPO learner: MLPs on flat observations (the learning core's
//! proof on easy Sokoban) or the planner's DRC on abstract states (issue 12's MPO stages).
//! Either way the learner holds a policy and a critic of the same kind, reads logits from the
//! policy and one Q per action from the critic, and feeds both the replay's flat rows.

use crate::error::{Error, Result};
use crate::nn::{Drc, DrcConfig, Mlp, MlpConfig};
use burn::module::Module;
use burn::prelude::*;
use serde::{Deserialize, Serialize};

/// Which network a discrete learner trains.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case", deny_unknown_fields)]
pub enum DiscreteNetConfig {
    /// MLPs of `learner.hidden` widths on the flat observation.
    #[default]
    Mlp,
    /// A DRC on observations that are `H x W x C` abstract states written channel-last (as
    /// `SokobanBatch` writes them); the policy reads the DRC's logits, the critic its Q head.
    Drc(DrcConfig),
}

/// A DRC reading flat channel-last rows.
///
/// # Shapes
/// - input: `[B, H * W * C]`, row-major `[H, W, C]` per row
/// - reshaped: `[B, C, H, W]` into the DRC
#[derive(Module, Debug)]
pub struct FlatDrc {
    drc: Drc,
    height: usize,
    width: usize,
    channels: usize,
}

impl FlatDrc {
    fn forward(&self, obs: Tensor<2>) -> crate::nn::DrcOutput {
        let b = obs.dims()[0];
        let x = obs
            .reshape([b, self.height, self.width, self.channels])
            .permute([0, 3, 1, 2]);
        self.drc.forward(x)
    }
}

/// A policy or critic network of a discrete learner.
// A learner holds four of these; the size difference of the variants costs nothing.
#[allow(clippy::large_enum_variant)]
#[derive(Module, Debug)]
pub enum DiscreteNet {
    /// An MLP whose outputs are the logits (policy) or the Q-values (critic).
    Mlp(Mlp),
    /// A DRC: its policy head for logits, its Q head for Q-values.
    Drc(FlatDrc),
}

impl DiscreteNet {
    /// A network of `config` for observations of `obs_dim` values and `actions` outputs.
    pub(crate) fn init(
        config: &DiscreteNetConfig,
        hidden: &[usize],
        layer_norm: bool,
        obs_dim: usize,
        actions: usize,
        device: &Device,
    ) -> Result<DiscreteNet> {
        match config {
            DiscreteNetConfig::Mlp => Ok(DiscreteNet::Mlp(
                MlpConfig::new(obs_dim, hidden, Some(actions))
                    .with_layer_norm(layer_norm)
                    .init(device)?,
            )),
            DiscreteNetConfig::Drc(drc) => {
                let [height, width] = drc.grid;
                let channels = drc.input_channels;
                if height * width * channels != obs_dim || drc.actions != actions {
                    return Err(Error::Shape {
                        what: "DRC learner input",
                        expected: format!(
                            "{height} x {width} x {channels} = {} values and {} actions",
                            height * width * channels,
                            drc.actions
                        ),
                        actual: format!("{obs_dim} values and {actions} actions"),
                    });
                }
                Ok(DiscreteNet::Drc(FlatDrc {
                    drc: drc.init(device)?,
                    height,
                    width,
                    channels,
                }))
            }
        }
    }

    /// Policy logits, `[B, obs_dim] -> [B, actions]`.
    pub(crate) fn logits(&self, obs: Tensor<2>) -> Tensor<2> {
        match self {
            DiscreteNet::Mlp(m) => m.forward(obs),
            DiscreteNet::Drc(d) => d.forward(obs).logits,
        }
    }

    /// Q-values, `[B, obs_dim] -> [B, actions]`.
    pub(crate) fn q(&self, obs: Tensor<2>) -> Tensor<2> {
        match self {
            DiscreteNet::Mlp(m) => m.forward(obs),
            DiscreteNet::Drc(d) => d.forward(obs).q,
        }
    }

    /// The DRC inside, if this is one.
    pub(crate) fn drc(&self) -> Option<&Drc> {
        match self {
            DiscreteNet::Drc(d) => Some(&d.drc),
            DiscreteNet::Mlp(_) => None,
        }
    }

    /// The DRC inside, mutably, if this is one.
    pub(crate) fn drc_mut(&mut self) -> Option<&mut Drc> {
        match self {
            DiscreteNet::Drc(d) => Some(&mut d.drc),
            DiscreteNet::Mlp(_) => None,
        }
    }
}
