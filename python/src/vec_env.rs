//! `_core.VecEnv`: a `sim::VecEnv` (or `render::PixelVecEnv` when pixels are asked for),
//! optionally with the instruction layer, stepping all slots with rayon while the GIL is
//! released and writing its outputs into [`Outputs`] arrays of batch size `B`.
//!
//! Auto-reset is the Rust one (dm_env / envpool, Gymnasium's `NEXT_STEP` mode): the step
//! after a slot's last step ignores that slot's action and returns the first step of its next
//! episode (`first` set, reward 0, neither terminated nor truncated).

use crate::config::{env_config, pixel_config};
use crate::env::instruction_of;
use crate::errors;
use crate::instruction::InstructionLayer;
use crate::observation::Outputs;
use mujoban_render::PixelVecEnv;
use mujoban_sim::StepType;
use numpy::PyReadonlyArrayDyn;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::sync::{Mutex, PoisonError};

enum Inner {
    Physics(Box<mujoban_sim::VecEnv>),
    Pixels(Box<PixelVecEnv>),
}

impl Inner {
    fn vec(&self) -> &mujoban_sim::VecEnv {
        match self {
            Inner::Physics(v) => v,
            Inner::Pixels(p) => p.vec_env(),
        }
    }
}

/// A batch of environments; see `mujoban.MujobanVectorEnv` for the Gymnasium wrapper.
#[pyclass(module = "mujoban._core")]
pub struct VecEnv {
    /// In a mutex only to make the class `Sync` (a walker is `Send` but not `Sync`); every
    /// access goes through `&mut self` and `Mutex::get_mut`, which never locks.
    inner: Mutex<Inner>,
    instruction: Option<InstructionLayer>,
    outputs: Outputs,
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
        if instruction && !observations {
            return Err(errors::error(
                "the instruction layer needs observations (observations=True)",
            ));
        }
        let inner = py.detach(|| -> PyResult<Inner> {
            let mut vec = mujoban_sim::VecEnv::new(config, num_envs).map_err(errors::sim)?;
            vec.set_write_observations(observations);
            Ok(match &pixels {
                None => Inner::Physics(Box::new(vec)),
                Some(p) => Inner::Pixels(Box::new(PixelVecEnv::new(vec, p).map_err(errors::render)?)),
            })
        })?;
        let ego_size = pixels.as_ref().map(|p| (p.egocentric.width, p.egocentric.height));
        let top_size = pixels
            .as_ref()
            .and_then(|p| p.top_down.as_ref().map(|t| (t.width, t.height)));
        Ok(VecEnv {
            inner: Mutex::new(inner),
            instruction: instruction.then(|| InstructionLayer::new(num_envs)),
            outputs: Outputs::new(py, num_envs, ego_size, top_size, instruction),
        })
    }

    /// The output arrays (the same objects after every call), see `observation.rs`.
    fn outputs<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        self.outputs.dict(py)
    }

    /// Number of slots `B`.
    #[getter]
    fn num_envs(&mut self) -> usize {
        get(&mut self.inner).vec().len()
    }

    /// Action components per slot.
    #[getter]
    fn action_dim(&mut self) -> usize {
        get(&mut self.inner).vec().action_dim()
    }

    /// Resets every slot, slot `i` with episode seed `episode_seed(seed, i)`.
    fn reset(&mut self, py: Python<'_>, seed: u64) -> PyResult<()> {
        py.detach(|| -> PyResult<()> {
            match get(&mut self.inner) {
                Inner::Physics(v) => v.reset(seed).map(drop).map_err(errors::sim),
                Inner::Pixels(p) => p.reset(seed).map(drop).map_err(errors::render),
            }
        })?;
        self.publish(py)
    }

    /// Steps every slot; `actions` is float32 `[B, action_dim]` (or flat), C-contiguous.
    fn step(&mut self, py: Python<'_>, actions: PyReadonlyArrayDyn<'_, f32>) -> PyResult<()> {
        let actions = actions.as_slice().map_err(|e| errors::error(e.to_string()))?;
        py.detach(|| -> PyResult<()> {
            match get(&mut self.inner) {
                Inner::Physics(v) => v.step(actions).map(drop).map_err(errors::sim),
                Inner::Pixels(p) => p.step(actions).map(drop).map_err(errors::render),
            }
        })?;
        self.publish(py)
    }

    /// Issues instruction `index` (0 N, 1 E, 2 S, 3 W, 4 stay) to slot `slot` now.
    fn issue(&mut self, py: Python<'_>, slot: usize, index: usize) -> PyResult<()> {
        let instruction = instruction_of(index)?;
        let envs = get(&mut self.inner).vec().envs();
        let env = envs.get(slot).ok_or_else(|| {
            errors::error(format!("slot {slot} out of range: the batch has {}", envs.len()))
        })?;
        let layer = self
            .instruction
            .as_mut()
            .ok_or_else(|| errors::error("the environment has no instruction layer"))?;
        layer.issue(slot, env, instruction).map_err(errors::error)?;
        self.outputs.write_instruction(py, Some(layer))
    }

    /// Slot `slot`'s current level in Sokoban text (padded to 10x10), or `None` before reset.
    fn level(&mut self, slot: usize) -> Option<String> {
        let env = get(&mut self.inner).vec().envs().get(slot)?;
        env.level().map(|l| l.to_string())
    }
}

impl VecEnv {
    /// Updates the instruction layer and writes every output array after a reset or step.
    fn publish(&mut self, py: Python<'_>) -> PyResult<()> {
        let inner: &Inner = get(&mut self.inner);
        let vec = inner.vec();
        let buffers = vec.buffers();
        if let Some(layer) = &mut self.instruction {
            for (i, env) in vec.envs().iter().enumerate() {
                layer.update(i, env, buffers.step_types[i] == StepType::First as u8);
            }
        }
        let (ego, top) = match inner {
            Inner::Physics(_) => (None, None),
            Inner::Pixels(p) => (Some(p.egocentric()), p.top_down()),
        };
        self.outputs
            .write_batch(py, buffers, vec.envs(), ego, top, self.instruction.as_ref())
    }
}

/// The inner environment, without locking (`&mut` proves exclusive access).
fn get(inner: &mut Mutex<Inner>) -> &mut Inner {
    inner.get_mut().unwrap_or_else(PoisonError::into_inner)
}
