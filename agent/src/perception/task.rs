//! Perception's run configuration (a preset in `presets/perception-*.toml`, saved into the
//! run folder before step 0) and the whole training run: the supervised run, then the model
//! folder and the curves.

use super::config::PerceptionTrainConfig;
use super::net::PerceptionNetConfig;
use super::trainer::{PerceptionCounters, PerceptionTrainer};
use crate::error::Result;
use crate::run_config::{parse_run_config, task_kind};
use mujoban_learn::run::{RunDir, StopFlag, plot};
use serde::{Deserialize, Serialize};
use std::path::PathBuf;

/// The `[task]` table of a perception run.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PerceptionTask {
    /// Always `"perception"`.
    pub kind: String,
    /// The network.
    #[serde(default)]
    pub net: PerceptionNetConfig,
    /// The training run.
    #[serde(default)]
    pub train: PerceptionTrainConfig,
}

/// A whole perception run configuration.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PerceptionRunConfig {
    /// The task.
    pub task: PerceptionTask,
}

/// The `kind` of perception runs.
pub const KIND: &str = "perception";

impl PerceptionRunConfig {
    /// Parses a TOML config (`source` names it in errors).
    pub fn from_toml(text: &str, source: impl Into<PathBuf>) -> Result<PerceptionRunConfig> {
        let c: PerceptionRunConfig = parse_run_config(text, &source.into(), KIND)?;
        c.task.net.validate()?;
        c.task.train.validate()?;
        Ok(c)
    }

    /// Whether `text` is a run config of this kind (its `task.kind` is [`KIND`]).
    pub fn is_perception(text: &str) -> bool {
        task_kind(text).as_deref() == Some(KIND)
    }
}

/// What a finished (or stopped) perception run reports.
#[derive(Clone, Debug)]
pub struct PerceptionReport {
    /// The run's counters.
    pub counters: PerceptionCounters,
    /// The model folder written (`model/` in the run folder).
    pub model: PathBuf,
    /// The curves.
    pub curves: PathBuf,
}

/// Trains (or, with `resume`, continues) the run in `run`.
pub fn train_perception(
    config: &PerceptionRunConfig,
    run: RunDir,
    resume: bool,
    stop: &StopFlag,
) -> Result<PerceptionReport> {
    let t = &config.task;
    if !resume {
        run.save_config(config)?;
    }
    let mut trainer = if resume {
        PerceptionTrainer::resume(t.train.clone(), t.net.clone(), run.clone())?
    } else {
        PerceptionTrainer::new(t.train.clone(), t.net.clone(), Some(run.clone()))?
    };
    let counters = trainer.run(u64::MAX, stop)?;
    let model = run.root().join("model");
    trainer.net().save(&model)?;
    let curves = plot(&run)?;
    Ok(PerceptionReport {
        counters,
        model,
        curves,
    })
}
