//! The error type of the `levels` crate.

use std::path::PathBuf;

/// Everything that can go wrong reading, validating or generating levels.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// A character that is not one of the seven Sokoban symbols.
    #[error("{source_name}: unknown character {ch:?} at line {line}, column {column}")]
    UnknownChar {
        /// File name or other description of the input.
        source_name: String,
        /// 1-based line number in the input.
        line: usize,
        /// 1-based column (in characters).
        column: usize,
        /// The offending character.
        ch: char,
    },
    /// A structural problem with a level at a known place in the input.
    #[error("{source_name}: line {line}: {reason}")]
    Malformed {
        /// File name or other description of the input.
        source_name: String,
        /// 1-based line number where the level (or the problem) starts.
        line: usize,
        /// What is wrong.
        reason: String,
    },
    /// A level that parses but breaks a rule of Sokoban.
    #[error("invalid level: {0}")]
    Invalid(#[from] InvalidLevel),
    /// A level in a file that parses but breaks a rule of Sokoban.
    #[error("{source_name}: level starting at line {line}: {error}")]
    InvalidAt {
        /// File name or other description of the input.
        source_name: String,
        /// 1-based line number of the level's first row.
        line: usize,
        /// What is wrong with the level.
        error: InvalidLevel,
    },
    /// Reading a file or directory failed.
    #[error("cannot read {path}: {source}")]
    Io {
        /// The path that could not be read.
        path: PathBuf,
        /// The underlying error.
        source: std::io::Error,
    },
    /// A directory holds no level files, or a collection is empty.
    #[error("no levels found in {0}")]
    Empty(PathBuf),
    /// The Boxoban directory is not configured.
    #[error(
        "no Boxoban directory given: pass a path or set MUJOBAN_BOXOBAN_DIR to a split directory \
         such as boxoban-levels/unfiltered/train"
    )]
    NoBoxobanDir,
    /// Bad generator parameters.
    #[error("invalid generator parameters: {0}")]
    Generator(String),
    /// The generator did not produce a level within its attempts.
    #[error("generator gave up after {attempts} attempts (seed {seed})")]
    GeneratorGaveUp {
        /// Attempts made.
        attempts: usize,
        /// The seed that was used.
        seed: u64,
    },
}

/// Why a level is not a valid Sokoban level.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum InvalidLevel {
    /// The level has no player.
    #[error("the level has no player ('@' or '+')")]
    NoPlayer,
    /// The level has more than one player.
    #[error("the level has {0} players; exactly one is allowed")]
    ManyPlayers(usize),
    /// Boxes and targets differ in number.
    #[error("the level has {boxes} boxes but {targets} targets")]
    CountMismatch {
        /// Number of boxes (`$` and `*`).
        boxes: usize,
        /// Number of targets (`.`, `*` and `+`).
        targets: usize,
    },
    /// The level has no boxes at all.
    #[error("the level has no boxes")]
    NoBoxes,
    /// The player, a box or a target can be reached from outside the grid.
    #[error("the level is not enclosed by walls: row {row}, column {col} is reachable from outside")]
    NotEnclosed {
        /// 0-based row of a reachable cell holding the player, a box or a target.
        row: usize,
        /// 0-based column of that cell.
        col: usize,
    },
    /// The grid has more cells than [`crate::MAX_CELLS`] or a zero dimension.
    #[error("the grid is {width}x{height}; at most {max} cells and at least 3x3 are supported")]
    BadSize {
        /// Width in cells.
        width: usize,
        /// Height in cells.
        height: usize,
        /// The cell limit.
        max: usize,
    },
    /// A level cannot be padded to a smaller size.
    #[error("cannot pad a {width}x{height} level to {to_width}x{to_height}")]
    PadTooSmall {
        /// Width of the level.
        width: usize,
        /// Height of the level.
        height: usize,
        /// Requested width.
        to_width: usize,
        /// Requested height.
        to_height: usize,
    },
}

/// Shorthand for results of this crate.
pub type Result<T, E = Error> = std::result::Result<T, E>;
