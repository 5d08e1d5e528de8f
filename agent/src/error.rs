//! The error type of the `agent` crate.

/// What can go wrong running agents.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// The environment refused a configuration or an action.
    #[error(transparent)]
    Sim(#[from] mujoban_sim::Error),
    /// Bad evaluation settings.
    #[error("invalid evaluation config: {0}")]
    Config(String),
}

/// Shorthand for results of this crate.
pub type Result<T, E = Error> = std::result::Result<T, E>;
