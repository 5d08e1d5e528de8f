//! Running one instruction in abstract time.

use super::INSTRUCTION_TIME_LIMIT;
use super::goal::{ControllerReward, Goal, Instruction};
use crate::env::{Env, StepType, TimeStep};
use crate::error::Result;
use crate::observation::Observation;
use glam::Vec2;

/// Anything that turns an instruction into walker actions: scripted or learned.
pub trait Controller {
    /// Called once when an instruction is issued.
    fn begin(&mut self, goal: &Goal, obs: &Observation);
    /// Writes the action for the next control step into `action` (length: the env's
    /// action dimension).
    fn act(&mut self, goal: &Goal, obs: &Observation, action: &mut [f32]);
}

/// The outcome of one instruction.
#[derive(Clone, Debug, PartialEq)]
pub struct InstructionResult {
    /// The goal that was pursued.
    pub goal: Goal,
    /// Sum of the environment's rewards over the steps taken.
    pub env_reward: f32,
    /// Sum of the controller rewards over the steps taken.
    pub controller_reward: f32,
    /// Control steps taken.
    pub steps: u32,
    /// The goal was reached.
    pub completed: bool,
    /// The instruction time limit ran out first.
    pub timed_out: bool,
    /// The last time step seen (its `step_type` is `Last` if the episode ended).
    pub last: TimeStep,
}

impl InstructionResult {
    /// The environment episode ended during the instruction (solved, time limit, diverged).
    pub fn episode_ended(&self) -> bool {
        self.last.step_type == StepType::Last
    }
}

/// Executes `instruction` from the time step `current` until it completes, times out after
/// `limit` steps (use [`INSTRUCTION_TIME_LIMIT`]), or the episode ends.
pub fn execute(
    env: &mut Env,
    current: &TimeStep,
    controller: &mut dyn Controller,
    instruction: Instruction,
    limit: u32,
    reward: &ControllerReward,
) -> Result<InstructionResult> {
    let goal = Goal::new(instruction, &current.observation);
    controller.begin(&goal, &current.observation);
    let mut action = vec![0.0; env.action_dim()];
    let mut out = InstructionResult {
        goal,
        env_reward: 0.0,
        controller_reward: 0.0,
        steps: 0,
        completed: false,
        timed_out: false,
        last: current.clone(),
    };
    debug_assert!(limit <= INSTRUCTION_TIME_LIMIT * 100, "limit is in control steps");
    while out.steps < limit {
        controller.act(&goal, &out.last.observation, &mut action);
        let ts = env.step(&action)?;
        out.steps += 1;
        out.env_reward += ts.reward;
        out.completed = goal.is_complete(&ts.observation);
        out.timed_out = !out.completed && out.steps >= limit;
        let v = Vec2::new(
            ts.observation.walker_velocity[0],
            ts.observation.walker_velocity[1],
        );
        out.controller_reward += reward.reward(&goal, v, out.completed, out.timed_out);
        let ended = ts.step_type == StepType::Last;
        out.last = ts;
        if out.completed || ended {
            break;
        }
    }
    Ok(out)
}
