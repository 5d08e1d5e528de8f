//! The outputs of an environment as numpy arrays, allocated once and written in place after
//! every reset and step. This is the one place where the Rust outputs are converted for
//! Python: [`Outputs::write`] copies a `sim::Batch` (images included) and the instruction
//! layer's `sim::instruction::InstructionBatch` into the arrays.
//!
//! Every array has a leading batch axis `B` (1 for a single environment). Names and shapes:
//!
//! | name | dtype | shape |
//! |---|---|---|
//! | `reward`, `env_reward` | f32 | `[B]` |
//! | `terminated` (solved or diverged), `truncated` (time limit), `solved`, `diverged`, `first` | bool | `[B]` |
//! | `proprio` | f32 | `[B, 9]` |
//! | `pose` (x, y, yaw) | f32 | `[B, 3]` |
//! | `walker_velocity` | f32 | `[B, 6]` |
//! | `abstract_state` | u8 | `[B, 10, 10, 4]` |
//! | `box_poses` | f32 | `[B, MAX_BOXES, 3]` |
//! | `num_boxes` | u8 | `[B]` |
//! | `episode_seed` | u64 | `[B]` |
//! | `egocentric`, `top_down` (if rendered) | u8 | `[B, H, W, 3]` |
//! | `instruction` (one-hot), `completed` (the completion signal), `instruction_discount` (the controller's), `instruction_timed_out` (instruction layer only) | f32, f32, f32, bool | `[B, 5]`, `[B, 1]`, `[B]`, `[B]` |
//!
//! With the instruction layer, `reward` is the controller's reward and `env_reward` the
//! environment's; without it both are the environment's.

use crate::errors;
use mujoban_levels::Action;
use mujoban_levels::difficulty::PADDED_SIZE;
use mujoban_levels::encoding::CHANNELS;
use mujoban_sim::instruction::InstructionBatch;
use mujoban_sim::{Batch, Env, MAX_BOXES, PROPRIO_LEN, StepType};
use numpy::{Element, PyArray, PyArrayDyn, PyArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyDict;

type Array<T> = Py<PyArrayDyn<T>>;

/// The output arrays of one environment or batch.
pub struct Outputs {
    reward: Array<f32>,
    env_reward: Array<f32>,
    terminated: Array<bool>,
    truncated: Array<bool>,
    solved: Array<bool>,
    diverged: Array<bool>,
    first: Array<bool>,
    proprio: Array<f32>,
    pose: Array<f32>,
    walker_velocity: Array<f32>,
    abstract_state: Array<u8>,
    box_poses: Array<f32>,
    num_boxes: Array<u8>,
    episode_seed: Array<u64>,
    egocentric: Option<Array<u8>>,
    top_down: Option<Array<u8>>,
    instruction: Option<InstructionArrays>,
}

/// The instruction layer's arrays.
struct InstructionArrays {
    one_hot: Array<f32>,
    completed: Array<f32>,
    discount: Array<f32>,
    timed_out: Array<bool>,
}

fn zeros<T: Element>(py: Python<'_>, shape: &[usize]) -> Array<T> {
    PyArray::<T, _>::zeros(py, shape, false).unbind()
}

/// Runs `f` on the array's data as a mutable slice. The arrays are ours and C-contiguous; the
/// one way Python can make this fail is marking one read-only (`flags.writeable = False`).
fn with<T: Element, R>(py: Python<'_>, a: &Array<T>, f: impl FnOnce(&mut [T]) -> R) -> PyResult<R> {
    let mut rw = a
        .bind(py)
        .try_readwrite()
        .map_err(|e| errors::error(format!("output array not writable: {e}")))?;
    let slice = rw
        .as_slice_mut()
        .map_err(|e| errors::error(format!("output array: {e}")))?;
    Ok(f(slice))
}

impl Outputs {
    /// Arrays for `b` slots; image sizes `(width, height)` of the views that are exposed.
    pub fn new(
        py: Python<'_>,
        b: usize,
        egocentric: Option<(u32, u32)>,
        top_down: Option<(u32, u32)>,
        instruction: bool,
    ) -> Outputs {
        let image = |(w, h): (u32, u32)| zeros::<u8>(py, &[b, h as usize, w as usize, 3]);
        Outputs {
            reward: zeros(py, &[b]),
            env_reward: zeros(py, &[b]),
            terminated: zeros(py, &[b]),
            truncated: zeros(py, &[b]),
            solved: zeros(py, &[b]),
            diverged: zeros(py, &[b]),
            first: zeros(py, &[b]),
            proprio: zeros(py, &[b, PROPRIO_LEN]),
            pose: zeros(py, &[b, 3]),
            walker_velocity: zeros(py, &[b, 6]),
            abstract_state: zeros(py, &[b, PADDED_SIZE, PADDED_SIZE, CHANNELS]),
            box_poses: zeros(py, &[b, MAX_BOXES, 3]),
            num_boxes: zeros(py, &[b]),
            episode_seed: zeros(py, &[b]),
            egocentric: egocentric.map(image),
            top_down: top_down.map(image),
            instruction: instruction.then(|| InstructionArrays {
                one_hot: zeros(py, &[b, Action::COUNT]),
                completed: zeros(py, &[b, 1]),
                discount: zeros(py, &[b]),
                timed_out: zeros(py, &[b]),
            }),
        }
    }

    /// Every array by name (the same objects after every step).
    pub fn dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        d.set_item("reward", &self.reward)?;
        d.set_item("env_reward", &self.env_reward)?;
        d.set_item("terminated", &self.terminated)?;
        d.set_item("truncated", &self.truncated)?;
        d.set_item("solved", &self.solved)?;
        d.set_item("diverged", &self.diverged)?;
        d.set_item("first", &self.first)?;
        d.set_item("proprio", &self.proprio)?;
        d.set_item("pose", &self.pose)?;
        d.set_item("walker_velocity", &self.walker_velocity)?;
        d.set_item("abstract_state", &self.abstract_state)?;
        d.set_item("box_poses", &self.box_poses)?;
        d.set_item("num_boxes", &self.num_boxes)?;
        d.set_item("episode_seed", &self.episode_seed)?;
        if let Some(a) = &self.egocentric {
            d.set_item("egocentric", a)?;
        }
        if let Some(a) = &self.top_down {
            d.set_item("top_down", a)?;
        }
        if let Some(a) = &self.instruction {
            d.set_item("instruction", &a.one_hot)?;
            d.set_item("completed", &a.completed)?;
            d.set_item("instruction_discount", &a.discount)?;
            d.set_item("instruction_timed_out", &a.timed_out)?;
        }
        Ok(d)
    }

    /// Writes a batch's outputs: the step results, observations and images of `batch`, the
    /// environments' episode seeds and, with the instruction layer, `instructions` (whose
    /// reward replaces the environment's in `reward`; `time_limit` tells a timeout from the
    /// other ends).
    pub fn write(
        &self,
        py: Python<'_>,
        batch: &Batch,
        envs: &[Env],
        instructions: Option<(&InstructionBatch, u32)>,
    ) -> PyResult<()> {
        let last = |i: usize| batch.is_last(i);
        fill(py, &self.reward, |i| batch.rewards[i])?;
        fill(py, &self.env_reward, |i| batch.rewards[i])?;
        fill(py, &self.terminated, |i| last(i) && batch.discounts[i] == 0.0)?;
        fill(py, &self.truncated, |i| last(i) && batch.truncated[i] != 0)?;
        fill(py, &self.solved, |i| batch.solved[i] != 0)?;
        fill(py, &self.diverged, |i| batch.diverged[i] != 0)?;
        fill(py, &self.first, |i| batch.step_type(i) == StepType::First)?;
        fill(py, &self.episode_seed, |i| envs[i].episode_seed().unwrap_or(0))?;
        copy(py, &self.proprio, &batch.proprio)?;
        copy(py, &self.pose, &batch.pose)?;
        copy(py, &self.walker_velocity, &batch.walker_velocity)?;
        copy(py, &self.abstract_state, &batch.abstract_state)?;
        copy(py, &self.box_poses, &batch.box_poses)?;
        copy(py, &self.num_boxes, &batch.num_boxes)?;
        if let Some(a) = &self.egocentric {
            copy(py, a, &batch.egocentric)?;
        }
        if let Some(a) = &self.top_down {
            copy(py, a, &batch.top_down)?;
        }
        let (Some(a), Some((o, time_limit))) = (&self.instruction, instructions) else {
            return Ok(());
        };
        fill(py, &self.reward, |i| o.reward[i])?;
        fill(py, &a.completed, |i| o.completion_signal[i])?;
        fill(py, &a.discount, |i| o.discount[i])?;
        fill(py, &a.timed_out, |i| {
            o.ended[i] != 0 && o.completion_signal[i] == 0.0 && o.steps[i] >= time_limit
        })?;
        self.write_instruction(py, o)
    }

    /// Writes the current instructions (one-hot, all zero where none is issued yet).
    pub fn write_instruction(&self, py: Python<'_>, o: &InstructionBatch) -> PyResult<()> {
        match &self.instruction {
            Some(a) => copy(py, &a.one_hot, &o.one_hot),
            None => Ok(()),
        }
    }
}

/// Copies `src` into `a`; an error (never a panic) if their sizes differ.
fn copy<T: Element + Copy>(py: Python<'_>, a: &Array<T>, src: &[T]) -> PyResult<()> {
    with(py, a, |d| {
        if d.len() != src.len() {
            return Err(errors::error(format!(
                "output array has {} elements, the batch field {}",
                d.len(),
                src.len()
            )));
        }
        d.copy_from_slice(src);
        Ok(())
    })?
}

/// Sets element `i` of a `[B]` array to `value(i)`.
fn fill<T: Element>(py: Python<'_>, a: &Array<T>, value: impl Fn(usize) -> T) -> PyResult<()> {
    with(py, a, |d| {
        for (i, x) in d.iter_mut().enumerate() {
            *x = value(i);
        }
    })
}
