//! One module per subcommand.

pub mod demo;
pub mod episode;
pub mod eval;
pub mod fidelity;
pub mod levels;
pub mod render;
pub mod rollout;
pub mod video;
