//! Where the shipped weights live: `models/` at the repository root (one folder per module,
//! e.g. `models/planner/`), or the folder named by `MUJOBAN_MODELS`.

use crate::error::{Error, Result};
use serde::de::DeserializeOwned;
use std::path::{Path, PathBuf};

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

/// The optional file of a model folder that says how the module reads its network's outputs
/// (an operating point chosen for the trained weights, beside `net.toml`, which is the
/// network's shape alone; training never reads it).
pub const ACTING_FILE: &str = "acting.toml";

/// The [`ACTING_FILE`] of the model folder `dir` parsed as `T`, or `T::default()` where the
/// folder has none; errors name the file.
pub(crate) fn load_acting<T: DeserializeOwned + Default>(dir: &Path) -> Result<T> {
    let path = dir.join(ACTING_FILE);
    let text = match std::fs::read_to_string(&path) {
        Ok(text) => text,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(T::default()),
        Err(e) => return Err(Error::Model(format!("{}: {e}", path.display()))),
    };
    toml::from_str(&text).map_err(|e| Error::Model(format!("{}: {e}", path.display())))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_shipped_acting_files_parse() {
        // Without `MUJOBAN_MODELS` this is the repository's `models/`; each module's file is
        // read as the agents read it (unknown keys are errors), and each exists.
        let dir = PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/../models"));
        for module in ["perception", "planner", "controller"] {
            assert!(
                dir.join(module).join(ACTING_FILE).is_file(),
                "{module} has no {ACTING_FILE}"
            );
        }
        let perception = crate::perception::PerceptionActing::load(&dir.join("perception")).unwrap();
        assert!(perception.remember_pushes && perception.explore.when_dead > 0);
        crate::PlannerActing::load(&dir.join("planner")).unwrap();
        crate::learned_controller::acting::ActingConfig::load(&dir.join("controller")).unwrap();
    }
}
