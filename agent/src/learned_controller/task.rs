//! The controller's run configuration (a preset in `presets/controller-*.toml`, saved into
//! the run folder before step 0) and the whole training run: DAgger, then the model folder
//! and the curves.

use super::config::{ControllerDaggerConfig, ControllerMpoConfig};
use super::dagger::{ControllerCounters, ControllerDagger};
use super::net::ControllerNetConfig;
use crate::error::{Error, Result};
use crate::run_config::{parse_run_config, task_kind};
use mujoban_learn::run::{RunDir, StopFlag, plot};
use serde::{Deserialize, Serialize};
use std::path::PathBuf;

/// The `[task]` table of a controller run.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ControllerTask {
    /// Always `"controller"` (what tells a controller run from the learning core's tasks).
    pub kind: String,
    /// The network.
    #[serde(default)]
    pub net: ControllerNetConfig,
    /// The actors and the imitation learner.
    #[serde(default)]
    pub dagger: ControllerDaggerConfig,
    /// MPO fine-tuning with the asymmetric critic in place of imitation (default: none).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mpo: Option<ControllerMpoConfig>,
}

/// A whole controller run configuration.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ControllerRunConfig {
    /// The task.
    pub task: ControllerTask,
}

/// The `kind` of controller runs.
pub const KIND: &str = "controller";

impl ControllerRunConfig {
    /// Parses a TOML config (`source` names it in errors).
    pub fn from_toml(text: &str, source: impl Into<PathBuf>) -> Result<ControllerRunConfig> {
        let c: ControllerRunConfig = parse_run_config(text, &source.into(), KIND)?;
        c.task.net.validate()?;
        c.task.dagger.validate()?;
        if let Some(m) = &c.task.mpo {
            m.validate()?;
            if c.task.dagger.completion_head_only {
                return Err(Error::Config(
                    "dagger.completion_head_only trains the predictor by imitation: drop [task.mpo]".into(),
                ));
            }
        }
        Ok(c)
    }

    /// Whether `text` is a run config of this kind (its `task.kind` is [`KIND`]).
    pub fn is_controller(text: &str) -> bool {
        task_kind(text).as_deref() == Some(KIND)
    }
}

/// What a finished (or stopped) controller run reports.
#[derive(Clone, Debug)]
pub struct ControllerReport {
    /// The run's counters.
    pub counters: ControllerCounters,
    /// The model folder written (`model/` in the run folder).
    pub model: PathBuf,
    /// The curves.
    pub curves: PathBuf,
}

/// Trains (or, with `resume`, continues) the run in `run`.
pub fn train_controller(
    config: &ControllerRunConfig,
    run: RunDir,
    resume: bool,
    stop: &StopFlag,
) -> Result<ControllerReport> {
    let t = &config.task;
    if !resume {
        run.save_config(config)?;
    }
    let mut trainer = if resume {
        ControllerDagger::resume(t.dagger.clone(), t.net.clone(), t.mpo.clone(), run.clone())?
    } else {
        ControllerDagger::new(t.dagger.clone(), t.net.clone(), t.mpo.clone(), Some(run.clone()))?
    };
    let counters = trainer.run(u64::MAX, stop)?;
    let model = run.root().join("model");
    trainer.net().save(&model)?;
    let curves = plot(&run)?;
    Ok(ControllerReport {
        counters,
        model,
        curves,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_completion_head_alone_is_refused_with_mpo() {
        let mpo = include_str!("../../../presets/controller-cpu-mpo.toml");
        assert!(ControllerRunConfig::from_toml(mpo, "cpu-mpo").is_ok());
        let both = mpo.replace("[task.dagger]", "[task.dagger]\ncompletion_head_only = true");
        let err = ControllerRunConfig::from_toml(&both, "both")
            .unwrap_err()
            .to_string();
        assert!(
            err.contains("completion_head_only") && err.contains("task.mpo"),
            "{err}"
        );
    }
}
