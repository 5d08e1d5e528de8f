//! `_core.VecEnv`: the one environment class of the bindings, a [`Batched`] environment of
//! `B` slots (`B = 1` for `mujoban.MujobanEnv`, any `B` for `mujoban.MujobanVectorEnv`),
//! stepping all slots with rayon while the GIL is released and writing its outputs into
//! [`Outputs`] arrays of batch size `B`.
//!
//! Auto-reset is the Rust one (dm_env / envpool, Gymnasium's `NEXT_STEP` mode): the step
//! after a slot's last step ignores that slot's action and returns the first step of its next
//! episode (`first` set, reward 0, neither terminated nor truncated).

use crate::batched::{self, Batched};
use crate::config::{env_config, pixel_config};
use crate::errors;
use crate::instruction::{self, Issuer};
use crate::observation::Outputs;
use mujoban_sim::instruction::InstructionConfig;
use mujoban_sim::slot_seed;
use numpy::PyReadonlyArrayDyn;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::sync::{Mutex, PoisonError};

/// A batch of environments; see `mujoban.MujobanEnv` / `mujoban.MujobanVectorEnv` for the
/// Gymnasium wrappers.
#[pyclass(module = "mujoban._core")]
pub struct VecEnv {
    /// In a mutex only to make the class `Sync` (a walker is `Send` but not `Sync`); every
    /// access goes through `&mut self` and `Mutex::get_mut`, which never locks.
    inner: Mutex<Box<dyn Batched>>,
    /// The random instructions (instruction layer only).
    issuer: Option<Issuer>,
    outputs: Outputs,
    num_envs: usize,
    action_dim: usize,
}

#[pymethods]
impl VecEnv {
    /// `num_envs` slots of the `sim::EnvConfig` in `config_json`; `egocentric` / `top_down`:
    /// image sizes `(width, height)` to render, or `None`; `instruction`: add the instruction
    /// layer; `observations=False` skips writing the observation buffers (physics benchmarks).
    #[new]
    #[pyo3(signature = (config_json, num_envs, egocentric=None, top_down=None, instruction=false, observations=true))]
    fn new(
        py: Python<'_>,
        config_json: &str,
        num_envs: usize,
        egocentric: Option<(u32, u32)>,
        top_down: Option<(u32, u32)>,
        instruction: bool,
        observations: bool,
    ) -> PyResult<VecEnv> {
        let config = env_config(config_json)?;
        let pixels = pixel_config(egocentric, top_down)?;
        let layer = instruction.then(InstructionConfig::default);
        let inner = py.detach(|| batched::new(config, num_envs, pixels.as_ref(), layer, observations))?;
        let action_dim = inner.envs()[0].action_dim();
        let ego_size = pixels.as_ref().map(|p| (p.egocentric.width, p.egocentric.height));
        let top_size = pixels
            .as_ref()
            .and_then(|p| p.top_down.as_ref().map(|t| (t.width, t.height)));
        Ok(VecEnv {
            inner: Mutex::new(inner),
            issuer: instruction.then(|| Issuer::new(num_envs)),
            outputs: Outputs::new(py, num_envs, ego_size, top_size, instruction),
            num_envs,
            action_dim,
        })
    }

    /// The output arrays (the same objects after every call), see `observation.rs`.
    fn outputs<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        self.outputs.dict(py)
    }

    /// Number of slots `B`.
    #[getter]
    fn num_envs(&self) -> usize {
        self.num_envs
    }

    /// Action components per slot (2 for the rolling ball, 3 for the jumping ball).
    #[getter]
    fn action_dim(&self) -> usize {
        self.action_dim
    }

    /// Resets every slot, slot `i` with episode seed `episode_seed(seed, i)`.
    fn reset(&mut self, py: Python<'_>, seed: u64) -> PyResult<()> {
        let seeds: Vec<u64> = (0..self.num_envs).map(|i| slot_seed(seed, i)).collect();
        self.reset_with_seeds(py, seeds)
    }

    /// Resets slot `i` with the raw episode seed `seeds[i]` (`B` seeds).
    fn reset_with_seeds(&mut self, py: Python<'_>, seeds: Vec<u64>) -> PyResult<()> {
        let inner = get(&mut self.inner);
        py.detach(|| inner.reset_with_seeds(&seeds))?;
        self.publish(py)
    }

    /// Steps every slot; `actions` is float32 `[B, action_dim]` (or flat), C-contiguous.
    fn step(&mut self, py: Python<'_>, actions: PyReadonlyArrayDyn<'_, f32>) -> PyResult<()> {
        let actions = actions.as_slice().map_err(|e| errors::error(e.to_string()))?;
        let inner = get(&mut self.inner);
        py.detach(|| inner.step(actions))?;
        self.publish(py)
    }

    /// Issues instruction `index` (0 N, 1 E, 2 S, 3 W, 4 stay) to slot `slot` now, ending
    /// the one it was executing.
    fn issue(&mut self, py: Python<'_>, slot: usize, index: usize) -> PyResult<()> {
        let inner = get(&mut self.inner);
        if inner.instructions().is_none() {
            return Err(errors::error("the environment has no instruction layer"));
        }
        instruction::check_slot(inner.envs(), slot)?;
        if let Some((batch, instructions)) = inner.parts() {
            instruction::issue(batch, instructions, slot, index)?;
            self.outputs.write_instruction(py, instructions.outputs())?;
        }
        Ok(())
    }

    /// Slot `slot`'s current level in Sokoban text (padded to 10x10), or `None` before reset.
    fn level(&mut self, slot: usize) -> Option<String> {
        let env = get(&mut self.inner).envs().get(slot)?;
        env.level().map(|l| l.to_string())
    }
}

impl VecEnv {
    /// Writes every output array after a reset or step, issuing instructions to the slots
    /// that wait for one.
    fn publish(&mut self, py: Python<'_>) -> PyResult<()> {
        let inner = get(&mut self.inner);
        let instructions = inner.instructions().map(|t| (t.outputs(), t.config().time_limit));
        self.outputs
            .write(py, inner.batch(), inner.envs(), instructions)?;
        let Some(issuer) = &mut self.issuer else {
            return Ok(());
        };
        issuer.restart_streams(inner.batch(), inner.envs());
        if let Some((batch, instructions)) = inner.parts() {
            issuer.issue_pending(batch, instructions);
            self.outputs.write_instruction(py, instructions.outputs())?;
        }
        Ok(())
    }
}

/// The inner environment, without locking (`&mut` proves exclusive access).
fn get(inner: &mut Mutex<Box<dyn Batched>>) -> &mut Box<dyn Batched> {
    inner.get_mut().unwrap_or_else(PoisonError::into_inner)
}
