//! The learned controller and its completion predictor (AGENT.md section 2): the network
//! ([`net`]), its inputs ([`inputs`]), the `cpu` recipe's DAgger run from the scripted
//! controller ([`dagger`], with its [`dataset`]), its MPO fine-tuning with the asymmetric
//! critic ([`mpo`], on the [`privileged`] inputs) and the deployable [`LearnedController`],
//! which reads its model folder's [`acting`] settings, chosen on validation seeds by
//! [`calibrate`].

pub mod acting;
pub mod calibrate;
pub mod config;
pub mod controller;
pub mod dagger;
pub mod dataset;
pub mod inputs;
mod mpo;
pub mod net;
pub mod privileged;
pub mod task;

pub use acting::{ACTING_FILE, ActingConfig};
pub use calibrate::{Calibration, CalibrationConfig, calibrate};
pub use config::{ControllerDaggerConfig, ControllerMpoConfig};
pub use controller::{LearnedController, RETRY_NOISE};
pub use dagger::{ControllerCounters, ControllerDagger};
pub use net::{ControllerNet, ControllerNetConfig};
pub use task::{ControllerReport, ControllerRunConfig, train_controller};
