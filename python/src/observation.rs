//! The outputs of an environment as numpy arrays, allocated once and written in place after
//! every reset and step. This is the one place where the Rust observation and step types are
//! converted for Python: [`Outputs::write_batch`] reads a `sim::VecBuffers` (plus pixels and
//! the instruction layer), [`Outputs::write_single`] a `sim::Observation` and `StepInfo`.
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
//! | `instruction` (one-hot), `completed`, `instruction_timed_out` (instruction layer only) | f32, f32, bool | `[B, 5]`, `[B, 1]`, `[B]` |
//!
//! With the instruction layer, `reward` is the controller's reward and `env_reward` the
//! environment's; without it both are the environment's.

use crate::errors;
use crate::instruction::InstructionLayer;
use mujoban_sim::{Env, MAX_BOXES, Observation, PROPRIO_LEN, StepInfo, StepType, VecBuffers};
use numpy::{Element, PyArray, PyArrayDyn, PyArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// Side of the abstract state.
const GRID: usize = 10;
/// Channels of the abstract state.
const CHANNELS: usize = 4;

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
    instruction: Option<(Array<f32>, Array<f32>, Array<bool>)>,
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
            abstract_state: zeros(py, &[b, GRID, GRID, CHANNELS]),
            box_poses: zeros(py, &[b, MAX_BOXES, 3]),
            num_boxes: zeros(py, &[b]),
            episode_seed: zeros(py, &[b]),
            egocentric: egocentric.map(image),
            top_down: top_down.map(image),
            instruction: instruction.then(|| {
                let n = mujoban_levels::Action::COUNT;
                (zeros(py, &[b, n]), zeros(py, &[b, 1]), zeros(py, &[b]))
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
        if let Some((one_hot, completed, timed_out)) = &self.instruction {
            d.set_item("instruction", one_hot)?;
            d.set_item("completed", completed)?;
            d.set_item("instruction_timed_out", timed_out)?;
        }
        Ok(d)
    }

    /// Writes a batch's outputs: the step results and observations of `buffers`, the
    /// environments' episode seeds, pixels `[B, H, W, 3]` and the instruction layer's state.
    pub fn write_batch(
        &self,
        py: Python<'_>,
        buffers: &VecBuffers,
        envs: &[Env],
        egocentric: Option<&[u8]>,
        top_down: Option<&[u8]>,
        instruction: Option<&InstructionLayer>,
    ) -> PyResult<()> {
        self.write_infos(py, buffers.rewards.len(), |i| StepInfo {
            step_type: step_type(buffers.step_types[i]),
            reward: buffers.rewards[i],
            discount: buffers.discounts[i],
            solved: buffers.solved[i] != 0,
            truncated: buffers.truncated[i] != 0,
            diverged: buffers.diverged[i] != 0,
        })?;
        with(py, &self.proprio, |d| d.copy_from_slice(&buffers.proprio))?;
        with(py, &self.pose, |d| d.copy_from_slice(&buffers.pose))?;
        with(py, &self.walker_velocity, |d| {
            d.copy_from_slice(&buffers.walker_velocity)
        })?;
        with(py, &self.abstract_state, |d| {
            d.copy_from_slice(&buffers.abstract_state)
        })?;
        with(py, &self.box_poses, |d| d.copy_from_slice(&buffers.box_poses))?;
        with(py, &self.num_boxes, |d| d.copy_from_slice(&buffers.num_boxes))?;
        with(py, &self.episode_seed, |d| {
            for (s, env) in d.iter_mut().zip(envs) {
                *s = env.episode_seed().unwrap_or(0);
            }
        })?;
        self.write_pixels(py, egocentric, top_down)?;
        self.write_instruction(py, instruction)
    }

    /// Writes a single environment's outputs into slot 0.
    #[allow(clippy::too_many_arguments)]
    pub fn write_single(
        &self,
        py: Python<'_>,
        info: &StepInfo,
        obs: &Observation,
        episode_seed: u64,
        egocentric: Option<&[u8]>,
        top_down: Option<&[u8]>,
        instruction: Option<&InstructionLayer>,
    ) -> PyResult<()> {
        self.write_infos(py, 1, |_| *info)?;
        with(py, &self.proprio, |d| d.copy_from_slice(&obs.proprio))?;
        with(py, &self.pose, |d| d.copy_from_slice(&obs.pose))?;
        with(py, &self.walker_velocity, |d| {
            d.copy_from_slice(&obs.walker_velocity)
        })?;
        with(py, &self.abstract_state, |d| {
            d.copy_from_slice(&obs.abstract_state)
        })?;
        with(py, &self.box_poses, |d| {
            d.fill(0.0);
            for (dst, p) in d.chunks_mut(3).zip(&obs.box_poses) {
                dst.copy_from_slice(p);
            }
        })?;
        with(py, &self.num_boxes, |d| {
            d[0] = obs.box_poses.len().min(u8::MAX as usize) as u8
        })?;
        with(py, &self.episode_seed, |d| d[0] = episode_seed)?;
        self.write_pixels(py, egocentric, top_down)?;
        self.write_instruction(py, instruction)
    }

    /// Writes the step results of slots `0..n`, one array borrow per field.
    fn write_infos(&self, py: Python<'_>, n: usize, info: impl Fn(usize) -> StepInfo) -> PyResult<()> {
        let last = |i: usize| info(i).step_type == StepType::Last;
        fill(py, &self.reward, n, |i| info(i).reward)?;
        fill(py, &self.env_reward, n, |i| info(i).reward)?;
        fill(py, &self.terminated, n, |i| last(i) && info(i).discount == 0.0)?;
        fill(py, &self.truncated, n, |i| last(i) && info(i).truncated)?;
        fill(py, &self.solved, n, |i| info(i).solved)?;
        fill(py, &self.diverged, n, |i| info(i).diverged)?;
        fill(py, &self.first, n, |i| info(i).step_type == StepType::First)
    }

    fn write_pixels(
        &self,
        py: Python<'_>,
        egocentric: Option<&[u8]>,
        top_down: Option<&[u8]>,
    ) -> PyResult<()> {
        if let (Some(a), Some(src)) = (&self.egocentric, egocentric) {
            with(py, a, |d| d.copy_from_slice(src))?;
        }
        if let (Some(a), Some(src)) = (&self.top_down, top_down) {
            with(py, a, |d| d.copy_from_slice(src))?;
        }
        Ok(())
    }

    /// Writes the instruction layer's arrays (and its reward into `reward`).
    pub fn write_instruction(&self, py: Python<'_>, layer: Option<&InstructionLayer>) -> PyResult<()> {
        let (Some((one_hot, completed, timed_out)), Some(layer)) = (&self.instruction, layer) else {
            return Ok(());
        };
        let n = mujoban_levels::Action::COUNT;
        with(py, one_hot, |d| {
            d.fill(0.0);
            for (row, slot) in d.chunks_mut(n).zip(layer.slots()) {
                row[slot.instruction().index()] = 1.0;
            }
        })?;
        with(py, completed, |d| {
            for (x, slot) in d.iter_mut().zip(layer.slots()) {
                *x = slot.completed() as u8 as f32;
            }
        })?;
        with(py, timed_out, |d| {
            for (x, slot) in d.iter_mut().zip(layer.slots()) {
                *x = slot.timed_out();
            }
        })?;
        with(py, &self.reward, |d| {
            for (x, slot) in d.iter_mut().zip(layer.slots()) {
                *x = slot.reward();
            }
        })
    }
}

/// Sets element `i` of a `[B]` array to `value(i)` for `i < n`.
fn fill<T: Element>(py: Python<'_>, a: &Array<T>, n: usize, value: impl Fn(usize) -> T) -> PyResult<()> {
    with(py, a, |d| {
        for (i, x) in d.iter_mut().take(n).enumerate() {
            *x = value(i);
        }
    })
}

fn step_type(code: u8) -> StepType {
    match code {
        0 => StepType::First,
        1 => StepType::Mid,
        _ => StepType::Last,
    }
}
