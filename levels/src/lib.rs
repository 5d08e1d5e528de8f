//! Sokoban for mujoban-rs: the grid and its rules, level files, the Boxoban collection, the
//! level generator of the paper, and an optimal solver (the oracle planner).
//!
//! How the types connect: a [`Level`] is a static [`Grid`] (walls, targets) plus a starting
//! [`State`] (player, boxes), validated once when parsed ([`parse_levels`]), loaded
//! ([`Collection`]) or generated ([`generate`]). [`rules::apply`] moves a [`State`] on its
//! [`Grid`]; [`SokobanEnv`] wraps that as a fast abstract environment with the reward of the
//! physical world; [`solve`] finds a push-optimal solution.
//!
//! Definitions every other crate shares live here, once: the abstract action space
//! ([`Action`], index order N, E, S, W, stay: the planner's instructions and every network
//! head) and the abstract-state encoding ([`encoding`]: the 10x10x4 array, its channel order
//! [`Channel`], one encoder and one decoder).
//!
//! This crate knows nothing of physics, pixels or tensors.

pub mod bits;
pub mod collection;
pub mod deadlock;
pub mod difficulty;
pub mod direction;
pub mod distance;
pub mod encoding;
pub mod env;
pub mod error;
pub mod generator;
pub mod grid;
mod hash;
pub mod level;
pub mod rules;
pub mod solver;
pub mod text;

pub use bits::{Bits, MAX_CELLS};
pub use collection::{BOXOBAN_DIR_VAR, Collection};
pub use difficulty::Difficulty;
pub use direction::{Action, Direction};
pub use encoding::{ABSTRACT_LEN, AbstractView, CHANNELS, Channel};
pub use env::{LevelSource, SokobanEnv, SokobanEnvConfig};
pub use error::{Error, InvalidLevel, Result};
pub use generator::{GeneratorConfig, generate, generate_with};
pub use grid::{Grid, State};
pub use level::Level;
pub use rules::{Outcome, RewardConfig};
pub use solver::{Solution, SolverConfig, solve};
pub use text::{NamedLevel, parse_level, parse_levels};
