//! `_core.generate`: the paper's level generator.

use crate::errors;
use mujoban_levels::Difficulty;
use pyo3::prelude::*;

/// A level of `difficulty` (1..=5) generated from `seed`, padded to 10x10, in Sokoban text.
#[pyfunction]
pub fn generate(py: Python<'_>, difficulty: u8, seed: u64) -> PyResult<String> {
    let d = Difficulty::from_number(difficulty).map_err(errors::rust)?;
    py.detach(|| mujoban_levels::generate(d, seed))
        .map(|l| l.to_string())
        .map_err(errors::rust)
}
