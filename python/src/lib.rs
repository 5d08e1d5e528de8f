//! The native module `mujoban._core`: thin PyO3 bindings of the `levels`, `sim` and `render`
//! crates. One file per exposed concept; the Gymnasium classes live in the pure-Python part of
//! the package (`python/mujoban`), which is the public surface.
//!
//! Conventions every binding follows:
//! - Rust errors become [`errors::Error`] (`mujoban.Error`, a `ValueError`) carrying the Rust
//!   error's message; nothing panics on user input.
//! - Stepping and resetting release the GIL (`Python::detach`); rayon runs inside.
//! - Outputs are written in place into numpy arrays allocated once per environment
//!   ([`observation::Outputs`]), so a step allocates nothing on the Python side.

mod batched;
mod config;
mod errors;
mod generator;
mod instruction;
mod level_files;
mod observation;
mod sokoban;
mod solver;
mod vec_env;

use pyo3::prelude::*;

/// `mujoban._core`.
#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("Error", py.get_type::<errors::Error>())?;
    m.add_class::<vec_env::VecEnv>()?;
    m.add_class::<sokoban::SokobanEnv>()?;
    m.add_function(wrap_pyfunction!(config::default_env_config, m)?)?;
    m.add_function(wrap_pyfunction!(config::difficulty_name, m)?)?;
    m.add_function(wrap_pyfunction!(config::episode_seed, m)?)?;
    m.add_function(wrap_pyfunction!(config::next_episode_seed, m)?)?;
    m.add_function(wrap_pyfunction!(generator::generate, m)?)?;
    m.add_function(wrap_pyfunction!(solver::solve, m)?)?;
    m.add_function(wrap_pyfunction!(level_files::parse_levels, m)?)?;
    m.add_function(wrap_pyfunction!(level_files::load_levels, m)?)?;
    m.add("TRAIN_TIME_LIMIT", mujoban_sim::TimeLimit::TRAIN.steps())?;
    m.add("EVAL_TIME_LIMIT", mujoban_sim::TimeLimit::EVAL.steps())?;
    m.add("CONTROL_DT", mujoban_sim::CONTROL_DT)?;
    m.add("MAX_BOXES", mujoban_sim::MAX_BOXES)?;
    m.add("PROPRIO_LEN", mujoban_sim::PROPRIO_LEN)?;
    m.add("NUM_INSTRUCTIONS", mujoban_levels::Action::COUNT)?;
    m.add(
        "INSTRUCTION_TIME_LIMIT",
        mujoban_sim::instruction::INSTRUCTION_TIME_LIMIT,
    )?;
    m.add(
        "ACTION_NAMES",
        mujoban_levels::Action::ALL.map(|a| a.name()).to_vec(),
    )?;
    Ok(())
}
