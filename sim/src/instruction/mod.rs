//! The instruction layer of the modular agent (AGENT.md section 2): the five instructions
//! (the abstract actions of `levels`), the privileged completion test ([`Goal`]), the
//! controller's reward, the per-slot state machine that ends instructions ([`Instructions`])
//! and the environment layer that runs it after every step of any batched environment
//! ([`InstructionEnv`]).
//!
//! An instruction is fixed into a [`Goal`] when it is issued, from the abstract state at that
//! moment: the walker must reach the centre of the neighbouring cell (within [`D_TOL`]); if
//! that cell holds a box which can move, the box must also reach the centre of the cell beyond;
//! if the move is impossible under the Sokoban rules (a wall, or a box against a wall or
//! another box) the instruction is infeasible and is completed by staying on the current cell.
//! One exception keeps the abstraction whole: a box that cannot move a cell but stopped short
//! of its cell centre (by more than [`D_TOL`], on the walker's side) is *seated* by the move,
//! pushed to its own cell centre while the walker returns to its cell. A box rounds into a
//! cell before it is seated there, so without this a stalled push into a wall-backed target
//! cell shows a solved abstract state with an unlit pad, and nothing could light it.

mod goal;
mod layer;
mod tracker;

pub use goal::{ControllerReward, Goal, Instruction, Push};
pub use layer::InstructionEnv;
pub use tracker::{
    AbstractTransition, CompletionSource, InstructionBatch, InstructionConfig, InstructionEnd,
    InstructionStats, Instructions,
};

/// Completion tolerance: distance to a cell centre, metres (AGENT.md: d_tol = 0.1 m).
pub const D_TOL: f32 = 0.1;

/// Control steps an instruction may take before it times out (AGENT.md: T_instr = 120).
pub const INSTRUCTION_TIME_LIMIT: u32 = 120;
