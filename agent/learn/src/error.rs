//! The error type of the `learn` crate.

/// What can go wrong building networks, replaying or running a training.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// A configuration value is out of range.
    #[error("invalid config: {field} = {value}: {reason}")]
    Config {
        /// The field's name.
        field: &'static str,
        /// The offending value, printed.
        value: String,
        /// What is wrong with it.
        reason: &'static str,
    },
    /// A tensor or array given to a network has the wrong size.
    #[error("{what}: expected {expected}, got {actual}")]
    Shape {
        /// Which input.
        what: &'static str,
        /// The size the network needs.
        expected: String,
        /// The size it got.
        actual: String,
    },
    /// The requested burn backend is not compiled in or finds no device.
    #[error("backend {backend} unavailable: {reason} (hint: {hint})")]
    Backend {
        /// The backend asked for.
        backend: &'static str,
        /// Why it cannot be used.
        reason: String,
        /// What to do instead.
        hint: &'static str,
    },
    /// A checkpoint (or a part of one) could not be read back.
    #[error("checkpoint {what}: {reason}")]
    Checkpoint {
        /// The part of the checkpoint.
        what: String,
        /// What is wrong with it.
        reason: String,
    },
    /// A burn record (network or optimiser state) could not be saved or loaded.
    #[error("{path}: {reason}")]
    Record {
        /// The file.
        path: std::path::PathBuf,
        /// burn's message.
        reason: String,
    },
    /// A serialised config or state did not parse.
    #[error("{path}: {reason}")]
    Parse {
        /// The file.
        path: std::path::PathBuf,
        /// The parser's message.
        reason: String,
    },
    /// The environment failed.
    #[error("environment: {0}")]
    Env(String),
    /// Reading or writing a run folder failed.
    #[error("{path}: {source}")]
    Io {
        /// The file or folder.
        path: std::path::PathBuf,
        /// The underlying error.
        source: std::io::Error,
    },
}

/// Shorthand for results of this crate.
pub type Result<T, E = Error> = std::result::Result<T, E>;
