//! The batched environment behind `_core.VecEnv`: any `sim::BatchEnv` (`sim::VecEnv` for
//! physics, `render::PixelVecEnv` with pixels), optionally inside the instruction layer
//! `sim::instruction::InstructionEnv`. [`Batched`] erases which of the four it is, so the
//! binding has one code path; [`new`] is the one place that picks.

use crate::errors;
use mujoban_render::{PixelConfig, PixelVecEnv};
use mujoban_sim::instruction::{InstructionConfig, InstructionEnv, Instructions};
use mujoban_sim::{Batch, BatchEnv, Env, EnvConfig, VecEnv};
use pyo3::PyResult;

/// A batched environment with or without the instruction layer, errors as Python exceptions.
pub trait Batched: Send {
    /// Resets slot `i` with episode seed `seeds[i]` (`seeds.len()` must be `B`).
    fn reset_with_seeds(&mut self, seeds: &[u64]) -> PyResult<()>;
    /// Steps every slot (`actions` is `[B * action_dim]`), then the instruction layer.
    fn step(&mut self, actions: &[f32]) -> PyResult<()>;
    /// The outputs of the last call.
    fn batch(&self) -> &Batch;
    /// The slots' environments.
    fn envs(&self) -> &[Env];
    /// The instruction state (instruction layer only).
    fn instructions(&self) -> Option<&Instructions>;
    /// The latest batch and the instruction state, for issuing (instruction layer only).
    fn parts(&mut self) -> Option<(&Batch, &mut Instructions)>;
}

/// `B = num_envs` slots of `config`, rendered when `pixels` is given, with the instruction
/// layer when `instruction` is given. `observations = false` skips writing the observation
/// fields of the batch (physics benchmarks; refused with the instruction layer, which reads
/// them).
pub fn new(
    config: EnvConfig,
    num_envs: usize,
    pixels: Option<&PixelConfig>,
    instruction: Option<InstructionConfig>,
    observations: bool,
) -> PyResult<Box<dyn Batched>> {
    if instruction.is_some() && !observations {
        return Err(errors::error(
            "the instruction layer needs observations (observations=True)",
        ));
    }
    let mut vec = VecEnv::new(config, num_envs).map_err(errors::rust)?;
    vec.set_write_observations(observations);
    Ok(match (pixels, instruction) {
        (None, None) => Box::new(Plain(vec)),
        (None, Some(c)) => Box::new(InstructionEnv::new(vec, c)),
        (Some(p), None) => Box::new(Plain(PixelVecEnv::new(vec, p).map_err(errors::rust)?)),
        (Some(p), Some(c)) => Box::new(InstructionEnv::new(
            PixelVecEnv::new(vec, p).map_err(errors::rust)?,
            c,
        )),
    })
}

/// A batched environment without the instruction layer.
struct Plain<E>(E);

impl<E: BatchEnv + Send> Batched for Plain<E> {
    fn reset_with_seeds(&mut self, seeds: &[u64]) -> PyResult<()> {
        self.0.reset_with_seeds(seeds).map(drop).map_err(errors::rust)
    }

    fn step(&mut self, actions: &[f32]) -> PyResult<()> {
        self.0.step(actions).map(drop).map_err(errors::rust)
    }

    fn batch(&self) -> &Batch {
        self.0.batch()
    }

    fn envs(&self) -> &[Env] {
        self.0.envs()
    }

    fn instructions(&self) -> Option<&Instructions> {
        None
    }

    fn parts(&mut self) -> Option<(&Batch, &mut Instructions)> {
        None
    }
}

impl<E: BatchEnv + Send> Batched for InstructionEnv<E> {
    fn reset_with_seeds(&mut self, seeds: &[u64]) -> PyResult<()> {
        InstructionEnv::reset_with_seeds(self, seeds)
            .map(drop)
            .map_err(errors::rust)
    }

    fn step(&mut self, actions: &[f32]) -> PyResult<()> {
        InstructionEnv::step(self, actions)
            .map(drop)
            .map_err(errors::rust)
    }

    fn batch(&self) -> &Batch {
        InstructionEnv::batch(self)
    }

    fn envs(&self) -> &[Env] {
        InstructionEnv::envs(self)
    }

    fn instructions(&self) -> Option<&Instructions> {
        Some(InstructionEnv::instructions(self))
    }

    fn parts(&mut self) -> Option<(&Batch, &mut Instructions)> {
        Some(InstructionEnv::parts(self))
    }
}
