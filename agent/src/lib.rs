//! Agents for mujoban-rs and the evaluation harness of the paper.
//!
//! How the types connect: an [`Agent`] acts once per control step. A [`ModularAgent`] is a
//! [`Planner`] (abstract state -> instruction) plus a `sim` instruction
//! [`Controller`](mujoban_sim::instruction::Controller) (instruction -> torques). The classical
//! agent ([`classical_agent`]) combines the [`OraclePlanner`] (the solver of `levels`) with the
//! [`ScriptedController`]; learned modules will plug into the same traits. [`evaluate`] runs
//! the paper's protocol over many episodes on all cores.
//!
//! The neural modules (burn; MPO training) come with their issues; this crate will be the only
//! one that knows burn.

pub mod abstract_state;
pub mod agent;
pub mod classical;
pub mod error;
pub mod eval;
pub mod modular;
pub mod oracle;
pub mod planner;
pub mod scripted;

pub use agent::{Agent, AgentStats};
pub use classical::classical_agent;
pub use error::{Error, Result};
pub use eval::{EvalConfig, EvalReport, Failure, evaluate};
pub use modular::ModularAgent;
pub use oracle::OraclePlanner;
pub use planner::Planner;
pub use scripted::{ScriptedConfig, ScriptedController};
