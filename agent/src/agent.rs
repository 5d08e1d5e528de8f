//! The interface every agent offers the evaluation harness: one action per control step.

use mujoban_sim::TimeStep;
use mujoban_sim::instruction::Instruction;
use serde::{Deserialize, Serialize};

/// Counters an agent keeps over one episode.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct AgentStats {
    /// Instructions issued by the planner.
    pub issued: u32,
    /// Instructions whose goal was reached.
    pub completed: u32,
    /// Instructions cut by the instruction time limit (completion forced, as at evaluation).
    pub timed_out: u32,
    /// The planner met an abstract state it could not solve.
    pub unsolvable: bool,
}

/// An agent acting in the physical world.
pub trait Agent: Send {
    /// A short name for reports (e.g. `classical`).
    fn name(&self) -> &str;
    /// Starts an episode from its first time step.
    fn reset(&mut self, first: &TimeStep);
    /// Writes the action for the next control step.
    fn act(&mut self, ts: &TimeStep, action: &mut [f32]);
    /// The instruction being executed, for modular agents (shown in videos).
    fn instruction(&self) -> Option<Instruction> {
        None
    }
    /// Counters of the current episode.
    fn stats(&self) -> AgentStats;
}
