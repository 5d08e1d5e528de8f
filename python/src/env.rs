//! `_core.Env`: one `sim::Env` (or `render::PixelEnv` when pixels are asked for), optionally
//! with the instruction layer, writing its outputs into [`Outputs`] arrays of batch size 1.

use crate::config::{env_config, pixel_config};
use crate::errors;
use crate::instruction::InstructionLayer;
use crate::observation::Outputs;
use mujoban_render::PixelEnv;
use mujoban_sim::{Observation, StepInfo};
use numpy::PyReadonlyArrayDyn;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::sync::{Mutex, PoisonError};

enum Inner {
    Physics(Box<mujoban_sim::Env>),
    Pixels(Box<PixelEnv>),
}

impl Inner {
    fn env(&self) -> &mujoban_sim::Env {
        match self {
            Inner::Physics(e) => e,
            Inner::Pixels(p) => p.env(),
        }
    }
}

/// A single environment; see `mujoban.MujobanEnv` for the Gymnasium wrapper.
#[pyclass(module = "mujoban._core")]
pub struct Env {
    /// In a mutex only to make the class `Sync` (a walker is `Send` but not `Sync`); every
    /// access goes through `&mut self` and `Mutex::get_mut`, which never locks.
    inner: Mutex<Inner>,
    instruction: Option<InstructionLayer>,
    outputs: Outputs,
    obs: Observation,
}

#[pymethods]
impl Env {
    /// `config_json`: a `sim::EnvConfig` as JSON; `egocentric` / `top_down`: image sizes
    /// `(width, height)` to render, or `None`; `instruction`: add the instruction layer.
    #[new]
    #[pyo3(signature = (config_json, egocentric=None, top_down=None, instruction=false))]
    fn new(
        py: Python<'_>,
        config_json: &str,
        egocentric: Option<(u32, u32)>,
        top_down: Option<(u32, u32)>,
        instruction: bool,
    ) -> PyResult<Env> {
        let config = env_config(config_json)?;
        let pixels = pixel_config(egocentric, top_down)?;
        let inner = py.detach(|| -> PyResult<Inner> {
            let env = mujoban_sim::Env::new(config).map_err(errors::sim)?;
            Ok(match &pixels {
                None => Inner::Physics(Box::new(env)),
                Some(p) => Inner::Pixels(Box::new(PixelEnv::new(env, p).map_err(errors::render)?)),
            })
        })?;
        let ego_size = pixels.as_ref().map(|p| (p.egocentric.width, p.egocentric.height));
        let top_size = pixels
            .as_ref()
            .and_then(|p| p.top_down.as_ref().map(|t| (t.width, t.height)));
        Ok(Env {
            inner: Mutex::new(inner),
            instruction: instruction.then(|| InstructionLayer::new(1)),
            outputs: Outputs::new(py, 1, ego_size, top_size, instruction),
            obs: Observation::empty(0),
        })
    }

    /// The output arrays (the same objects after every call), see `observation.rs`.
    fn outputs<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        self.outputs.dict(py)
    }

    /// Action components (2 for the rolling ball, 3 for the jumping ball).
    #[getter]
    fn action_dim(&mut self) -> usize {
        get(&mut self.inner).env().action_dim()
    }

    /// Starts the episode seeded `episode_seed` (a raw episode seed, see `episode_seed()`).
    fn reset(&mut self, py: Python<'_>, episode_seed: u64) -> PyResult<()> {
        let info = py.detach(|| -> PyResult<StepInfo> {
            match get(&mut self.inner) {
                Inner::Physics(e) => e.reset_info(episode_seed).map_err(errors::sim),
                Inner::Pixels(p) => p
                    .reset(episode_seed)
                    .map(|_| StepInfo::FIRST)
                    .map_err(errors::render),
            }
        })?;
        self.publish(py, &info)
    }

    /// One control step with `action` (float32, `[action_dim]`, clamped to [-1, 1]).
    fn step(&mut self, py: Python<'_>, action: PyReadonlyArrayDyn<'_, f32>) -> PyResult<()> {
        let action = action.as_slice().map_err(|e| errors::error(e.to_string()))?;
        let info = py.detach(|| -> PyResult<StepInfo> {
            match get(&mut self.inner) {
                Inner::Physics(e) => e.step_info(action).map_err(errors::sim),
                Inner::Pixels(p) => p.step(action).map(|t| info_of(&t)).map_err(errors::render),
            }
        })?;
        self.publish(py, &info)
    }

    /// Issues instruction `index` (0 N, 1 E, 2 S, 3 W, 4 stay) now (instruction layer only).
    fn issue(&mut self, py: Python<'_>, index: usize) -> PyResult<()> {
        let instruction = instruction_of(index)?;
        let layer = self
            .instruction
            .as_mut()
            .ok_or_else(|| errors::error("the environment has no instruction layer"))?;
        layer
            .issue(0, get(&mut self.inner).env(), instruction)
            .map_err(errors::error)?;
        self.outputs.write_instruction(py, Some(layer))
    }

    /// The current level in Sokoban text (padded to 10x10), or `None` before the first reset.
    fn level(&mut self) -> Option<String> {
        get(&mut self.inner).env().level().map(|l| l.to_string())
    }
}

impl Env {
    /// Updates the instruction layer and writes every output array after a reset or step.
    fn publish(&mut self, py: Python<'_>, info: &StepInfo) -> PyResult<()> {
        let inner: &Inner = get(&mut self.inner);
        let env = inner.env();
        env.observe(&mut self.obs);
        if let Some(layer) = &mut self.instruction {
            layer.update(0, env, info.step_type == mujoban_sim::StepType::First);
        }
        let (ego, top) = match inner {
            Inner::Physics(_) => (None, None),
            Inner::Pixels(p) => (Some(p.egocentric()), p.top_down()),
        };
        self.outputs.write_single(
            py,
            info,
            &self.obs,
            seed(env),
            ego,
            top,
            self.instruction.as_ref(),
        )
    }
}

fn seed(env: &mujoban_sim::Env) -> u64 {
    env.episode_seed().unwrap_or(0)
}

/// The step result of a `TimeStep` (what `PixelEnv::step` returns).
fn info_of(t: &mujoban_sim::TimeStep) -> StepInfo {
    StepInfo {
        step_type: t.step_type,
        reward: t.reward,
        discount: t.discount,
        solved: t.solved,
        truncated: t.truncated,
        diverged: t.diverged,
    }
}

/// The instruction with network index `index`, or an error naming the valid range.
pub fn instruction_of(index: usize) -> PyResult<mujoban_levels::Action> {
    mujoban_levels::Action::from_index(index).ok_or_else(|| {
        errors::error(format!(
            "instruction index {index} out of range: must be in 0..{} (N, E, S, W, stay)",
            mujoban_levels::Action::COUNT
        ))
    })
}

/// The inner environment, without locking (`&mut` proves exclusive access).
fn get(inner: &mut Mutex<Inner>) -> &mut Inner {
    inner.get_mut().unwrap_or_else(PoisonError::into_inner)
}
