//! The instruction layer of the modular agent (AGENT.md section 2): the five instructions, the
//! privileged completion test, the controller's reward, and the abstract-time wrapper that
//! runs one instruction through any [`Controller`] (what the planner trains on).
//!
//! An instruction is fixed into a [`Goal`] when it is issued, from the abstract state at that
//! moment: the walker must reach the centre of the neighbouring cell (within [`D_TOL`]); if
//! that cell holds a box which can move, the box must also reach the centre of the cell beyond;
//! if the move is impossible under the Sokoban rules (a wall, or a box against a wall or
//! another box) the instruction is infeasible and is completed by staying on the current cell.

mod execute;
mod goal;

pub use execute::{Controller, InstructionResult, execute};
pub use goal::{ControllerReward, Goal, Instruction, Push};

/// Completion tolerance: distance to a cell centre, metres (AGENT.md: d_tol = 0.1 m).
pub const D_TOL: f32 = 0.1;

/// Control steps an instruction may take before it times out (AGENT.md: T_instr = 120).
pub const INSTRUCTION_TIME_LIMIT: u32 = 120;
