//! `_core.solve`: the push-optimal solver (the oracle planner).

use crate::errors;
use mujoban_levels::solver::{Outcome, SolverConfig};
use mujoban_levels::{Action, Level, parse_level};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use std::time::Duration;

/// Solves the level in Sokoban text `level`. Returns a dict: `outcome` ("solved",
/// "unsolvable", "node_limit", "time_limit"), `actions` (action indices, N E S W = 0..3) and
/// `moves` (LURD) and `pushes` when solved, `expanded`, `generated`, `elapsed_s`.
#[pyfunction]
#[pyo3(signature = (level, max_nodes=None, time_limit_s=None))]
pub fn solve<'py>(
    py: Python<'py>,
    level: &str,
    max_nodes: Option<usize>,
    time_limit_s: Option<f64>,
) -> PyResult<Bound<'py, PyDict>> {
    let level: Level = parse_level(level, "level").map_err(errors::rust)?;
    let mut config = SolverConfig::default();
    if let Some(n) = max_nodes {
        config.max_nodes = n;
    }
    if let Some(t) = time_limit_s {
        config.time_limit =
            Duration::try_from_secs_f64(t).map_err(|e| errors::error(format!("time_limit_s = {t}: {e}")))?;
    }
    let report = py.detach(|| mujoban_levels::solve(&level, &config));
    let d = PyDict::new(py);
    let outcome = match &report.outcome {
        Outcome::Solved(_) => "solved",
        Outcome::Unsolvable => "unsolvable",
        Outcome::NodeLimit => "node_limit",
        Outcome::TimeLimit => "time_limit",
    };
    d.set_item("outcome", outcome)?;
    if let Some(s) = report.solution() {
        let actions: Vec<usize> = s
            .moves
            .iter()
            .map(|&m| Action::from_direction(m).index())
            .collect();
        d.set_item("actions", actions)?;
        d.set_item("moves", s.lurd())?;
        d.set_item("pushes", s.pushes)?;
    }
    d.set_item("expanded", report.expanded)?;
    d.set_item("generated", report.generated)?;
    d.set_item("elapsed_s", report.elapsed.as_secs_f64())?;
    Ok(d)
}
