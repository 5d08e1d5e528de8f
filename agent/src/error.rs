//! The error type of the `agent` crate.

/// What can go wrong building and running agents.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// The environment refused a configuration or an action.
    #[error(transparent)]
    Sim(#[from] mujoban_sim::Error),
    /// The renderer failed (no adapter, device lost).
    #[error(transparent)]
    Render(#[from] mujoban_render::Error),
    /// The learning core failed (networks, checkpoints, run folders).
    #[error(transparent)]
    Learn(#[from] mujoban_learn::Error),
    /// Bad evaluation settings.
    #[error("invalid evaluation config: {0}")]
    Config(String),
    /// A module name that does not exist.
    #[error("unknown {what} '{name}' (expected one of: {options})")]
    UnknownModule {
        /// Which module (perception, planner, controller).
        what: &'static str,
        /// The name given.
        name: String,
        /// The names that exist.
        options: String,
    },
    /// An episode observer failed (e.g. writing a video).
    #[error("episode observer: {0}")]
    Observer(Box<dyn std::error::Error + Send + Sync>),
    /// A model folder could not be read (missing files, wrong shapes).
    #[error("model: {0}")]
    Model(String),
    /// A learned module has no trained weights yet.
    #[error("the learned {module} is not trained yet: train it with `{command}`")]
    NotTrained {
        /// Which module.
        module: &'static str,
        /// The command that trains it.
        command: &'static str,
    },
}

/// Shorthand for results of this crate.
pub type Result<T, E = Error> = std::result::Result<T, E>;
