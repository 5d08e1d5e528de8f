//! `_core.parse_levels` / `_core.load_levels`: level files in Sokoban text format (Boxoban's
//! among them).

use crate::errors;
use mujoban_levels::{Collection, NamedLevel};
use pyo3::prelude::*;
use std::path::PathBuf;

/// Every level of `text` as `(name, line, level_text)`; `name` is the `;` comment before it.
#[pyfunction]
pub fn parse_levels(text: &str) -> PyResult<Vec<(Option<String>, usize, String)>> {
    let levels = mujoban_levels::parse_levels(text, "text").map_err(errors::rust)?;
    Ok(levels.into_iter().map(named).collect())
}

/// Every level of a file, or of every file of a directory (Boxoban layout, sorted by name),
/// in Sokoban text.
#[pyfunction]
pub fn load_levels(py: Python<'_>, path: PathBuf) -> PyResult<Vec<String>> {
    let c = py.detach(|| Collection::load(&path)).map_err(errors::rust)?;
    Ok(c.levels().iter().map(|l| l.to_string()).collect())
}

fn named(n: NamedLevel) -> (Option<String>, usize, String) {
    (n.name, n.line, n.level.to_string())
}
