//! The run folder and its resolved config.

use super::atomic::write_atomic;
use crate::error::{Error, Result};
use serde::Serialize;
use serde::de::DeserializeOwned;
use std::path::{Path, PathBuf};

/// A run's folder (see the layout in [`crate::run`]).
#[derive(Clone, Debug)]
pub struct RunDir {
    root: PathBuf,
}

impl RunDir {
    /// Creates the folder for a new run; refuses one that already holds a config, so that a
    /// run is never silently overwritten (resume it with [`RunDir::open`] instead).
    pub fn create(root: impl Into<PathBuf>) -> Result<RunDir> {
        let root = root.into();
        let run = RunDir { root };
        if run.config_toml().exists() {
            return Err(Error::Io {
                path: run.config_toml(),
                source: std::io::Error::new(
                    std::io::ErrorKind::AlreadyExists,
                    "a run already lives here; resume it or pick another folder",
                ),
            });
        }
        for dir in [run.root.clone(), run.checkpoints()] {
            std::fs::create_dir_all(&dir).map_err(|source| Error::Io { path: dir, source })?;
        }
        Ok(run)
    }

    /// Opens an existing run (for resuming or plotting).
    pub fn open(root: impl Into<PathBuf>) -> Result<RunDir> {
        let run = RunDir { root: root.into() };
        if !run.config_toml().exists() {
            return Err(Error::Io {
                path: run.config_toml(),
                source: std::io::Error::new(std::io::ErrorKind::NotFound, "not a run folder (no config)"),
            });
        }
        Ok(run)
    }

    /// The folder itself.
    pub fn root(&self) -> &Path {
        &self.root
    }

    /// `config.toml`.
    pub fn config_toml(&self) -> PathBuf {
        self.root.join("config.toml")
    }

    /// `metrics.jsonl`.
    pub fn metrics(&self) -> PathBuf {
        self.root.join("metrics.jsonl")
    }

    /// `checkpoints/`.
    pub fn checkpoints(&self) -> PathBuf {
        self.root.join("checkpoints")
    }

    /// `plots/`.
    pub fn plots(&self) -> PathBuf {
        self.root.join("plots")
    }

    /// Writes the resolved config as `config.toml` and `config.json` (call before step 0).
    pub fn save_config<C: Serialize>(&self, config: &C) -> Result<()> {
        let toml = toml::to_string_pretty(config).map_err(|e| Error::Parse {
            path: self.config_toml(),
            reason: e.to_string(),
        })?;
        let json = serde_json::to_string_pretty(config).map_err(|e| Error::Parse {
            path: self.root.join("config.json"),
            reason: e.to_string(),
        })?;
        write_atomic(&self.config_toml(), toml.as_bytes())?;
        write_atomic(&self.root.join("config.json"), json.as_bytes())
    }

    /// Reads the config back from `config.toml`.
    pub fn load_config<C: DeserializeOwned>(&self) -> Result<C> {
        let path = self.config_toml();
        let text = std::fs::read_to_string(&path).map_err(|source| Error::Io {
            path: path.clone(),
            source,
        })?;
        toml::from_str(&text).map_err(|e| Error::Parse {
            path,
            reason: e.to_string(),
        })
    }
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    /// A fresh, empty scratch folder under the system temp folder, unique per test name and
    /// process.
    pub(crate) fn scratch(name: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!("mujoban-learn-{}-{name}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        dir
    }

    #[derive(Serialize, serde::Deserialize, PartialEq, Debug)]
    struct Cfg {
        lr: f64,
        hidden: Vec<usize>,
        name: String,
    }

    #[test]
    fn config_round_trips_and_runs_are_not_overwritten() {
        let root = scratch("folder").join("run");
        let run = RunDir::create(&root).unwrap();
        let cfg = Cfg {
            lr: 1e-4,
            hidden: vec![64, 64],
            name: "x".into(),
        };
        run.save_config(&cfg).unwrap();
        assert!(root.join("config.json").exists());
        assert_eq!(RunDir::open(&root).unwrap().load_config::<Cfg>().unwrap(), cfg);
        assert!(RunDir::create(&root).is_err(), "a second run in the same folder");
        assert!(RunDir::open(root.join("nope")).is_err());
    }
}
