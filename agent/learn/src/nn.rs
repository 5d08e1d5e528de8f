//! Networks of the learned modules, each a burn `Module` built from a serde config by
//! `init(&device)` (which validates the config into [`Error::Config`](crate::Error::Config)).
//! Every `forward` documents its `# Shapes`; images are `[B, C, H, W]` floats made by
//! [`input`].
//!
//! - [`Mlp`]: `Linear -> [LayerNorm] -> ReLU` stacks (critics, policies, heads).
//! - [`ResNet`]: the IMPALA encoder of 64x64 RGB frames; [`LstmCore`] and [`ResNetLstm`] the
//!   controller's and completion predictor's recurrent torso.
//! - [`ConvLstmCell`] and [`Drc`]: the DRC(D, N) planner with policy and Q heads over
//!   `mujoban_levels::Action::ALL`.
//! - [`CellAttention`]: perception's geometry-aware attention frame processor.
//! - [`GaussianHead`] / [`DiagGaussian`] and [`CategoricalHead`] / [`Categorical`]: policy heads
//!   and their distributions (log-probabilities, seeded sampling, KLs).
//! - [`params_without_grad`]: which parameters a backward pass did not reach (used by tests).

mod attention;
mod categorical;
mod conv_lstm;
mod drc;
mod gaussian;
mod grad_check;
pub mod input;
mod lstm_core;
mod mlp;
mod resnet;
mod resnet_lstm;

pub use attention::{CellAttention, CellAttentionConfig, pixel_axis, relative_cell_coords};
pub use categorical::{Categorical, CategoricalHead, CategoricalHeadConfig};
pub use conv_lstm::{ConvLstmCell, ConvLstmConfig, ConvLstmState};
pub use drc::{Drc, DrcConfig, DrcOutput, DrcState};
pub use gaussian::{
    ACTION_BOUND, DiagGaussian, GaussianHead, GaussianHeadConfig, clip_actions, standard_normal,
};
pub use grad_check::{params_without_grad, params_without_grad_in_trials};
pub use lstm_core::{CoreState, LstmCore, LstmCoreConfig};
pub use mlp::{Mlp, MlpConfig};
pub use resnet::{ResNet, ResNetConfig};
pub use resnet_lstm::{ResNetLstm, ResNetLstmConfig};
