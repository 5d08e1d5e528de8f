//! The learning core of mujoban-rs: burn networks, MPO losses, replay and training runs.
//!
//! This crate knows burn and nothing of physics or rendering, so its tests build and run
//! without rapier or wgpu. `mujoban-agent` builds the learned modules (controller, planner,
//! perception) out of these parts and drives them in the batched environments.
//!
//! Where things live:
//! - [`backend`]: the run-time choice of burn device (CPU `flex` by default; `wgpu` / `cuda`
//!   behind cargo features).
//! - [`nn`]: networks, each a `Module` with a `Config`.
//! - [`mpo`]: MPO losses (continuous and discrete) as pure functions.
//! - [`replay`]: transition and sequence replay with a rate limiter.
//! - [`run`]: run folders, checkpoints, metrics and plots.
//! - [`env`]: the batched task trait the training loop drives ([`env::VecTask`]), with a point-mass task,
//!   abstract Sokoban and a fake env for tests.
//! - [`train`]: MPO learners (continuous and discrete), the actor and the deterministic
//!   single-threaded actor-learner loop with checkpoints and resume.
//! - [`planner`]: the learned planner's training (DAgger from the solver), model folder and
//!   greedy play.
//! - [`rng`]: the seeded generator whose position checkpoints save.

pub mod backend;
pub mod env;
pub mod error;
pub mod mpo;
pub mod nn;
pub mod planner;
pub mod replay;
pub mod rng;
pub mod run;
pub mod task;
pub mod train;

pub use error::{Error, Result};
