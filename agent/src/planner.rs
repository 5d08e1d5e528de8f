//! Planners: abstract state in, instruction out.

use mujoban_sim::ObsView;
use mujoban_sim::instruction::Instruction;

/// Chooses the next instruction for one slot from its abstract state (true or estimated).
pub trait Planner: Send {
    /// Forgets the previous episode.
    fn reset(&mut self);
    /// The next instruction.
    fn plan(&mut self, obs: &ObsView) -> Instruction;
    /// Whether the last planned state was found unsolvable (the planner then says stay).
    fn stuck(&self) -> bool {
        false
    }
    /// The last instruction planned timed out in the physical world. A planner may avoid
    /// that move from that position later in the episode (default: ignored).
    fn failed(&mut self) {}
}
