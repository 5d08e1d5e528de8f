//! Agents for mujoban-rs and the evaluation harness of the paper.
//!
//! How the types connect: an [`Agent`] acts on a whole [`Batch`](mujoban_sim::Batch) of
//! slots per control step and declares the observations it [`Needs`] (pixels or not).
//! [`evaluate`] runs the paper's protocol on the batched environment (`sim`'s `VecEnv`, or
//! `render`'s `PixelVecEnv` when pixels are needed) under `sim`'s instruction layer
//! ([`InstructionEnv`](mujoban_sim::instruction::InstructionEnv), the one implementation of
//! instruction completion and timeout). A [`ModularAgent`] is one [`Planner`] (abstract state
//! -> instruction) and one [`Controller`] (goal -> torques) per slot; the classical agent
//! ([`classical_agent`]) combines the [`OraclePlanner`] (the solver of `levels`) with the
//! [`ScriptedController`]. The registry ([`AgentSpec`], [`build_agent`]) names agents the way
//! the paper's table composes them (perception / planner / controller).
//!
//! The learned modules are built from `mujoban-learn` (burn networks, MPO, replay) and plug
//! into the same traits; learned [`Perception`](perception::Perception) sits in front of a
//! modular agent's planner and replaces the true abstract state for every module.
//! [`planner_stage2`] trains the learned planner in abstract time through the learned
//! controller in the physical world (Algorithm 1). [`table`] evaluates every configuration of
//! the paper's table.

pub mod agent;
pub mod classical;
pub mod controller;
pub mod error;
pub mod eval;
pub mod learned_controller;
pub mod learned_planner;
pub mod models;
pub mod modular;
pub mod oracle;
pub mod perception;
pub mod planner;
pub mod planner_stage2;
pub mod random;
pub mod registry;
pub mod run_config;
pub mod scripted;
pub mod table;

pub use agent::{Agent, Needs};
pub use classical::classical_agent;
pub use controller::Controller;
pub use error::{Error, Result};
pub use eval::{EvalConfig, EvalReport, Failure, SeedSet, evaluate, run_episodes};
pub use learned_controller::LearnedController;
pub use learned_planner::{LearnedPlanner, PlannerActing};
pub use modular::ModularAgent;
pub use oracle::OraclePlanner;
pub use planner::Planner;
pub use random::RandomAgent;
pub use registry::{
    AgentOptions, AgentSpec, ControllerKind, PerceptionKind, PlannerKind, build_agent, build_agent_with,
};
pub use scripted::{ScriptedConfig, ScriptedController};
