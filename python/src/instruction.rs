//! The instruction option of the environments: the instruction layer itself is
//! `sim::instruction` (goals, completion, the controller's reward, timeouts; run after every
//! step by `sim::instruction::InstructionEnv`); this file only decides *which* instruction a
//! waiting slot gets, standing in for the planner: one drawn uniformly from a stream seeded by
//! the slot's episode seed (as reproducible as the episode), unless Python issues its own
//! ([`issue`]).
//!
//! An instruction that times out ends (controller discount 0, -5 reward) and the slot gets a
//! new one; the environment's episode goes on (AGENT.md: the controller's episodes are
//! instructions, the world's are levels).

use crate::errors;
use mujoban_levels::Action;
use mujoban_sim::instruction::{Instruction, Instructions};
use mujoban_sim::{Batch, Env, next_episode_seed};
use pyo3::PyResult;

/// Mixed into the episode seed so the instruction stream is independent of the level's.
const INSTRUCTION_STREAM: u64 = 0x696e_7374_7275_0001;

/// Per-slot random instruction streams.
pub struct Issuer {
    streams: Vec<u64>,
}

impl Issuer {
    /// Streams for `slots` slots (seeded at each slot's episode start).
    pub fn new(slots: usize) -> Issuer {
        Issuer {
            streams: vec![0; slots],
        }
    }

    /// Restarts the stream of every slot whose episode starts in `batch` from its episode
    /// seed (call after each reset and step, before [`Issuer::issue_pending`]).
    pub fn restart_streams(&mut self, batch: &Batch, envs: &[Env]) {
        for (i, (stream, env)) in self.streams.iter_mut().zip(envs).enumerate() {
            if batch.is_first(i) {
                *stream = env.episode_seed().unwrap_or(0) ^ INSTRUCTION_STREAM;
            }
        }
    }

    /// Issues a drawn instruction to every slot that waits for one, except on an episode's
    /// last step (the next step starts a new episode).
    pub fn issue_pending(&mut self, batch: &Batch, instructions: &mut Instructions) {
        for (i, stream) in self.streams.iter_mut().enumerate() {
            if instructions.is_pending(i) && !batch.is_last(i) {
                *stream = next_episode_seed(*stream);
                let drawn = Action::ALL[(*stream % Action::COUNT as u64) as usize];
                instructions.issue(i, drawn, &batch.slot(i));
            }
        }
    }
}

/// Issues instruction `index` to slot `slot` now, from its current state in `batch` (ending
/// the running one); an error for a bad index. The caller checks the slot (see
/// [`check_slot`]).
pub fn issue(batch: &Batch, instructions: &mut Instructions, slot: usize, index: usize) -> PyResult<()> {
    let instruction = instruction_of(index)?;
    instructions.issue(slot, instruction, &batch.slot(slot));
    Ok(())
}

/// An error unless `slot` is a slot of `envs` that has been reset.
pub fn check_slot(envs: &[Env], slot: usize) -> PyResult<()> {
    let env = envs
        .get(slot)
        .ok_or_else(|| errors::error(format!("slot {slot} out of range: the batch has {}", envs.len())))?;
    if env.level().is_none() {
        return Err(errors::error("issue called before reset"));
    }
    Ok(())
}

/// The instruction with network index `index`, or an error naming the valid range.
pub fn instruction_of(index: usize) -> PyResult<Instruction> {
    Action::from_index(index).ok_or_else(|| {
        errors::error(format!(
            "instruction index {index} out of range: must be in 0..{} (N, E, S, W, stay)",
            Action::COUNT
        ))
    })
}
