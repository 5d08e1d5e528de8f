//! The instruction layer as an environment layer: any [`BatchEnv`] plus the per-slot
//! [`Instructions`] state machine, advanced after every step.

use super::tracker::{InstructionBatch, InstructionConfig, Instructions};
use crate::batch::Batch;
use crate::batch_env::BatchEnv;
use crate::env::Env;

/// A batched environment whose slots execute the planner's instructions.
///
/// Each step: the caller issues instructions to pending slots ([`InstructionEnv::parts`]
/// gives the batch and the [`Instructions`] together), writes torques, and calls
/// [`InstructionEnv::step`], which steps the environment and then the instruction state
/// (completion labels, controller rewards, timeouts, abstract transitions).
pub struct InstructionEnv<E> {
    env: E,
    instructions: Instructions,
}

impl<E: BatchEnv> InstructionEnv<E> {
    /// Wraps `env`.
    pub fn new(env: E, config: InstructionConfig) -> InstructionEnv<E> {
        let n = env.num_slots();
        InstructionEnv {
            env,
            instructions: Instructions::new(config, n),
        }
    }

    /// Resets every slot (see [`BatchEnv::reset`]); every slot is then pending.
    pub fn reset(&mut self, seed: u64) -> Result<&Batch, E::Error> {
        self.env.reset(seed)?;
        self.instructions.reset_all();
        Ok(self.env.batch())
    }

    /// Resets slot `i` with `seeds[i]`; every slot is then pending.
    pub fn reset_with_seeds(&mut self, seeds: &[u64]) -> Result<&Batch, E::Error> {
        self.env.reset_with_seeds(seeds)?;
        self.instructions.reset_all();
        Ok(self.env.batch())
    }

    /// Steps the environment with `actions` (`[B * action_dim]`), then the instructions.
    pub fn step(&mut self, actions: &[f32]) -> Result<(&Batch, &InstructionBatch), E::Error> {
        self.env.step(actions)?;
        self.instructions.after_step(self.env.batch());
        Ok((self.env.batch(), self.instructions.outputs()))
    }

    /// The latest batch and the instruction state, for issuing instructions.
    pub fn parts(&mut self) -> (&Batch, &mut Instructions) {
        (self.env.batch(), &mut self.instructions)
    }

    /// The latest batch.
    pub fn batch(&self) -> &Batch {
        self.env.batch()
    }

    /// The instruction state.
    pub fn instructions(&self) -> &Instructions {
        &self.instructions
    }

    /// The instruction state, mutably (to drain transitions).
    pub fn instructions_mut(&mut self) -> &mut Instructions {
        &mut self.instructions
    }

    /// The wrapped environment.
    pub fn env(&self) -> &E {
        &self.env
    }

    /// The wrapped environment, mutably (e.g. to set the next seeds).
    pub fn env_mut(&mut self) -> &mut E {
        &mut self.env
    }

    /// The slots' environments.
    pub fn envs(&self) -> &[Env] {
        self.env.envs()
    }
}
