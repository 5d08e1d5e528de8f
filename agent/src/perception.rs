//! Learned perception (AGENT.md section 4): the network ([`net`]: ResNet features, the
//! geometry-aware attention frame processor, a ConvLSTM belief over the 10x10 map, per-cell
//! heads), the rules that read its logits into a state ([`decode`]), its supervised run on frames generated on the fly ([`trainer`], settings in
//! [`config`], the run in [`task`]) and the deployable batch module [`Perception`] that
//! replaces the true abstract state in a modular agent (which may first [`look_around`] and
//! [`explore`]); [`accuracy`] measures it on
//! evaluation seeds.

pub mod accuracy;
pub mod config;
pub mod decode;
pub mod explore;
pub mod geometry;
pub mod look_around;
pub mod module;
pub mod net;
pub mod push_watch;
pub mod task;
pub mod trainer;

pub use accuracy::{AccuracyReport, ViewSplit, perception_accuracy};
pub use config::PerceptionTrainConfig;
pub use decode::Decode;
pub use explore::Explore;
pub use look_around::LookAround;
pub use module::{Perception, PerceptionActing};
pub use net::{PerceptionNet, PerceptionNetConfig};
pub use push_watch::PushWatch;
pub use task::{PerceptionReport, PerceptionRunConfig, train_perception};
pub use trainer::{AccuracyCounts, PerceptionCounters, PerceptionTrainer};
