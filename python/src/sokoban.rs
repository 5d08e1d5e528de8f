//! `_core.SokobanEnv`: the abstract Sokoban environment of `levels` (grid moves, the physical
//! world's reward) on the same level pool as the physical environment, so episode seed `s`
//! plays the same 10x10 level in both.

use crate::errors;
use crate::instruction::instruction_of;
use mujoban_levels::rules::Outcome;
use mujoban_levels::{Level, LevelSource, SokobanEnvConfig};
use mujoban_sim::level_source::LevelPool;
use numpy::{PyArray, PyArrayDyn, PyArrayMethods};
use pyo3::prelude::*;
use std::sync::Arc;

/// The abstract environment; see `mujoban.SokobanEnv` for the Gymnasium wrapper.
#[pyclass(module = "mujoban._core")]
pub struct SokobanEnv {
    env: mujoban_levels::SokobanEnv,
    pool: LevelPool,
    observation: Py<PyArrayDyn<u8>>,
}

#[pymethods]
impl SokobanEnv {
    /// `level_json`: a `sim::LevelSource` as JSON (the `level` field of the env config);
    /// `max_steps`: steps before truncation, `None` for no limit.
    #[new]
    #[pyo3(signature = (level_json, max_steps=Some(120)))]
    fn new(py: Python<'_>, level_json: &str, max_steps: Option<u32>) -> PyResult<SokobanEnv> {
        let source: mujoban_sim::LevelSource = serde_json::from_str(level_json)
            .map_err(|e| errors::error(format!("invalid level source: {e}")))?;
        if max_steps == Some(0) {
            return Err(errors::error("max_steps = 0: must be at least 1 step or None"));
        }
        let pool = py.detach(|| LevelPool::new(&source)).map_err(errors::rust)?;
        let first = pool.pick(0).map_err(errors::rust)?;
        let config = SokobanEnvConfig {
            max_steps,
            ..SokobanEnvConfig::default()
        };
        let env = mujoban_levels::SokobanEnv::new(LevelSource::Fixed(Arc::new(first)), config)
            .map_err(errors::rust)?;
        let (h, w) = (env.grid().height(), env.grid().width());
        let observation = PyArray::<u8, _>::zeros(py, vec![h, w, 4], false).unbind();
        Ok(SokobanEnv {
            env,
            pool,
            observation,
        })
    }

    /// The observation array `[10, 10, 4]` (wall, target, player, box), rewritten in place.
    #[getter]
    fn observation<'py>(&self, py: Python<'py>) -> Bound<'py, PyArrayDyn<u8>> {
        self.observation.bind(py).clone()
    }

    /// Starts the episode seeded `episode_seed` (the physical env's level of that seed).
    fn reset(&mut self, py: Python<'_>, episode_seed: u64) -> PyResult<()> {
        let level: Level = py.detach(|| self.pool.pick(episode_seed)).map_err(errors::rust)?;
        self.env.reset_to(&level);
        self.write(py);
        Ok(())
    }

    /// Applies action `index` (0 N, 1 E, 2 S, 3 W, 4 stay); returns `(reward, solved,
    /// truncated, outcome)` with outcome one of "stayed", "moved", "pushed", "blocked".
    fn step(&mut self, py: Python<'_>, index: usize) -> PyResult<(f32, bool, bool, &'static str)> {
        let s = self.env.step(instruction_of(index)?);
        self.write(py);
        let outcome = match s.outcome {
            Outcome::Stayed => "stayed",
            Outcome::Moved => "moved",
            Outcome::Pushed { .. } => "pushed",
            Outcome::Blocked => "blocked",
        };
        Ok((s.reward, s.solved, s.truncated, outcome))
    }

    /// The current position in Sokoban text.
    fn level(&self) -> String {
        self.env.level().to_string()
    }

    /// Steps taken in this episode.
    #[getter]
    fn steps(&self) -> u32 {
        self.env.steps()
    }
}

impl SokobanEnv {
    fn write(&self, py: Python<'_>) {
        let mut rw = self.observation.bind(py).readwrite();
        self.env
            .write_observation(rw.as_slice_mut().expect("our array is contiguous"));
    }
}
