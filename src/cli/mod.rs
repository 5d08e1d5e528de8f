//! One module per subcommand.

pub mod demo;
pub mod levels;
pub mod render;
pub mod rollout;
