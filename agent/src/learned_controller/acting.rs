//! How a controller model acts on its network's outputs, beside the network itself: the
//! optional `acting.toml` of a model folder ([`ActingConfig`]). Training never reads it; it is
//! the operating point chosen for the trained weights (on validation seeds, never on
//! evaluation seeds), so `net.toml` stays the network's shape alone.

use crate::error::{Error, Result};
pub use crate::models::ACTING_FILE;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// The completion predictor's threshold when a model folder does not set one: the probability
/// at which "complete" becomes the more likely reading.
pub const DEFAULT_COMPLETION_THRESHOLD: f32 = 0.5;

/// How the learned controller reads its network's outputs; every field has a default.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ActingConfig {
    /// The predictor declares an instruction complete when its probability exceeds this
    /// (default [`DEFAULT_COMPLETION_THRESHOLD`]). Higher trades recall for precision.
    pub completion_threshold: f32,
}

impl Default for ActingConfig {
    fn default() -> Self {
        ActingConfig {
            completion_threshold: DEFAULT_COMPLETION_THRESHOLD,
        }
    }
}

impl ActingConfig {
    /// The settings of the model folder `dir`: its `acting.toml`, or the defaults where the
    /// folder has none.
    pub fn load(dir: &Path) -> Result<ActingConfig> {
        let config: ActingConfig = crate::models::load_acting(dir)?;
        config
            .validate()
            .map_err(|reason| Error::Model(format!("{}: {reason}", dir.join(ACTING_FILE).display())))?;
        Ok(config)
    }

    /// Checks ranges: the threshold is a probability strictly between 0 and 1.
    pub(crate) fn validate(&self) -> std::result::Result<(), String> {
        let t = self.completion_threshold;
        if !(t > 0.0 && t < 1.0) {
            return Err(format!(
                "completion_threshold = {t}: must lie strictly between 0 and 1"
            ));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn folder(name: &str, text: Option<&str>) -> std::path::PathBuf {
        let dir = std::env::temp_dir().join(format!("mujoban-acting-{}-{name}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        if let Some(text) = text {
            std::fs::write(dir.join(ACTING_FILE), text).unwrap();
        }
        dir
    }

    #[test]
    fn a_folder_without_the_file_gets_the_default() {
        let dir = folder("absent", None);
        assert_eq!(ActingConfig::load(&dir).unwrap().completion_threshold, 0.5);
        std::fs::remove_dir_all(dir).unwrap();
    }

    #[test]
    fn the_file_sets_the_threshold() {
        let dir = folder("set", Some("completion_threshold = 0.8\n"));
        assert_eq!(ActingConfig::load(&dir).unwrap().completion_threshold, 0.8);
        std::fs::remove_dir_all(dir).unwrap();
    }

    #[test]
    fn bad_files_name_the_file_and_the_reason() {
        for (name, text, needle) in [
            (
                "range",
                "completion_threshold = 1.0\n",
                "strictly between 0 and 1",
            ),
            ("unknown", "threshold = 0.7\n", "unknown field"),
            ("syntax", "completion_threshold = \n", "acting.toml"),
        ] {
            let dir = folder(name, Some(text));
            let err = ActingConfig::load(&dir).unwrap_err().to_string();
            assert!(
                err.contains("acting.toml") && err.contains(needle),
                "{name}: {err}"
            );
            std::fs::remove_dir_all(dir).unwrap();
        }
    }
}
