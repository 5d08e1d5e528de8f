//! The oracle planner: a push-optimal Sokoban solver.
//!
//! A* over push states (box set + the player's reachable region, normalised to its smallest
//! cell), with the minimum-cost box-target matching of push distances as an admissible and
//! consistent lower bound, dead squares and freeze deadlocks pruned, and a transposition table.
//! The answer is the full player move sequence; its push count is optimal.

mod matching;
mod search;

pub use matching::Matcher;
pub use search::{Solver, solve};

use crate::direction::Direction;
use serde::{Deserialize, Serialize};
use std::time::Duration;

/// Search limits.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SolverConfig {
    /// Most push states expanded before giving up (default 5,000,000).
    pub max_nodes: usize,
    /// Wall-clock limit (default 5 s).
    pub time_limit: Duration,
}

impl Default for SolverConfig {
    fn default() -> Self {
        SolverConfig {
            max_nodes: 5_000_000,
            time_limit: Duration::from_secs(5),
        }
    }
}

/// A solution: the player's moves, pushes included.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Solution {
    /// Every player move from the start, in order.
    pub moves: Vec<Direction>,
    /// How many of the moves push a box (minimal over all solutions).
    pub pushes: usize,
}

impl Solution {
    /// The moves in LURD notation, upper case for pushes not distinguished (all lower case).
    pub fn lurd(&self) -> String {
        self.moves.iter().map(|d| d.lurd()).collect()
    }
}

/// How a search ended.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Outcome {
    /// A push-optimal solution.
    Solved(Solution),
    /// The search space was exhausted: no solution exists.
    Unsolvable,
    /// The node limit was reached first.
    NodeLimit,
    /// The time limit was reached first.
    TimeLimit,
}

/// The outcome with search statistics.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Report {
    /// How the search ended.
    pub outcome: Outcome,
    /// Push states expanded.
    pub expanded: usize,
    /// Push states generated (stored in the transposition table).
    pub generated: usize,
    /// Wall-clock time spent.
    pub elapsed: Duration,
}

impl Report {
    /// The solution, if one was found.
    pub fn solution(&self) -> Option<&Solution> {
        match &self.outcome {
            Outcome::Solved(s) => Some(s),
            _ => None,
        }
    }
}
