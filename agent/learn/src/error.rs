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
