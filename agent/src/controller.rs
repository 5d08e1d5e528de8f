//! Controllers: an instruction's goal and the observation in, walker torques out.

use mujoban_sim::ObsView;
use mujoban_sim::instruction::Goal;

/// Anything that turns an instruction into walker actions for one slot: scripted or learned.
pub trait Controller: Send {
    /// Called when the slot's episode starts: forget everything from earlier episodes, so
    /// that an episode's actions depend only on the episode (not on what the slot ran
    /// before, which depends on the batch size).
    fn reset(&mut self) {}
    /// Called once when an instruction is issued.
    fn begin(&mut self, goal: &Goal, obs: &ObsView);
    /// Writes the action for the next control step into `action` (length: the env's action
    /// dimension).
    fn act(&mut self, goal: &Goal, obs: &ObsView, action: &mut [f32]);
    /// A learned completion predictor's verdict on the running instruction at `obs`, asked
    /// once per step before [`Controller::act`] (not on an instruction's first step); `None`
    /// for controllers without one (the privileged test ends their instructions).
    fn predict_completion(&mut self, _goal: &Goal, _obs: &ObsView) -> Option<bool> {
        None
    }
}
