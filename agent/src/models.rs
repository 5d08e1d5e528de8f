//! Where the shipped weights live: `models/` at the repository root (one folder per module,
//! e.g. `models/planner/`), or the folder named by `MUJOBAN_MODELS`.

use std::path::PathBuf;

/// The environment variable that overrides the models folder.
pub const MODELS_VAR: &str = "MUJOBAN_MODELS";

/// The models folder: `$MUJOBAN_MODELS` if set, else the repository's `models/`.
pub fn models_dir() -> PathBuf {
    match std::env::var_os(MODELS_VAR) {
        Some(dir) => PathBuf::from(dir),
        None => PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../models")),
    }
}

/// The folder of one module's shipped weights (`planner`, `controller`, `perception`).
pub fn module_dir(module: &str) -> PathBuf {
    models_dir().join(module)
}
