//! The error type of the `sim` crate.

use std::path::PathBuf;

/// Everything that can go wrong configuring, building or stepping an environment.
///
/// Physical divergence is not an error: it ends the episode with
/// [`TimeStep::diverged`](crate::TimeStep::diverged) set.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// A configuration field outside its valid range.
    #[error("invalid config: {field} = {value}: {reason}")]
    InvalidConfig {
        /// Name of the offending field.
        field: &'static str,
        /// Its value, printed.
        value: String,
        /// What the valid range is.
        reason: &'static str,
    },
    /// An action of the wrong length.
    #[error("action has {got} components, the walker takes {expected}")]
    ActionLength {
        /// Components the walker expects.
        expected: usize,
        /// Components given.
        got: usize,
    },
    /// An action component that is NaN or infinite.
    #[error("action component {index} is not finite ({value})")]
    ActionNotFinite {
        /// Index of the offending component.
        index: usize,
        /// Its value.
        value: f32,
    },
    /// A batched call with buffers or actions of the wrong size.
    #[error("batch buffer {name} has {got} elements, expected {expected}")]
    BatchShape {
        /// Name of the offending buffer.
        name: &'static str,
        /// Elements expected.
        expected: usize,
        /// Elements given.
        got: usize,
    },
    /// `step` called before the first `reset`.
    #[error("step called before reset")]
    NotReset,
    /// A level that is larger than the 10x10 arena or otherwise unusable.
    #[error("level {name}: {reason}")]
    BadLevel {
        /// Where the level came from.
        name: String,
        /// What is wrong.
        reason: String,
    },
    /// Reading or parsing levels failed.
    #[error("levels from {path}: {source}")]
    Levels {
        /// The file or directory.
        path: PathBuf,
        /// The underlying error.
        #[source]
        source: mujoban_levels::Error,
    },
    /// A level error without a path (generation, padding).
    #[error(transparent)]
    Level(#[from] mujoban_levels::Error),
    /// I/O on a level file.
    #[error("reading {path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The underlying error.
        #[source]
        source: std::io::Error,
    },
    /// A reference trace that cannot be read or replayed.
    #[error("trace {name}: {reason}")]
    Trace {
        /// The trace (or the file, when it does not parse).
        name: String,
        /// What is wrong.
        reason: String,
    },
}

/// Shorthand for results of this crate.
pub type Result<T, E = Error> = std::result::Result<T, E>;
