//! The planner trained with discrete MPO in the abstract game: from scratch (the paper's
//! recipe, issue 12's `paper` preset) or as the fine-tuning that ends the `cpu` recipe, from
//! the weights DAgger cloned from the solver. The learner is the learning core's
//! [`DiscreteLearner`](crate::train::DiscreteLearner) with DRC policy and critic; this file
//! holds the environment's settings.

use crate::env::SokobanBatch;
use crate::error::{Error, Result};
use mujoban_levels::{Difficulty, LevelSource, RewardConfig};
use serde::{Deserialize, Serialize};
use std::path::PathBuf;

/// The abstract env of the planner's MPO stage; every field has a default.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PlannerMpoConfig {
    /// Difficulty of the generated training levels (default Hard, the paper's distribution).
    pub difficulty: Difficulty,
    /// Step limit of an episode, planner steps (default 120, as Boxoban).
    pub max_steps: u32,
    /// Levels played at once (default 64).
    pub batch: usize,
    /// Subtracted from every planner step's reward (default 0.01, AGENT.md section 3); the
    /// rest is the env's: +1 a box onto a target, -1 off, +10 solved.
    pub step_penalty: f32,
    /// A planner model folder (`net.toml` + `weights.bpk`, e.g. the DAgger stage's `model/`)
    /// to start policy and critic from; its network must equal `[task.net]`. None starts from
    /// scratch (default).
    pub init: Option<PathBuf>,
}

impl Default for PlannerMpoConfig {
    fn default() -> Self {
        PlannerMpoConfig {
            difficulty: Difficulty::Hard,
            max_steps: 120,
            batch: 64,
            step_penalty: 0.01,
            init: None,
        }
    }
}

impl PlannerMpoConfig {
    /// The reward of a planner step.
    pub fn reward(&self) -> RewardConfig {
        RewardConfig {
            per_step: -self.step_penalty,
            ..RewardConfig::default()
        }
    }

    /// The batch of training envs (levels from training seeds, drawn by the trainer).
    pub fn env(&self) -> Result<SokobanBatch> {
        if !(self.step_penalty.is_finite() && self.step_penalty >= 0.0) {
            return Err(Error::Config {
                field: "mpo_env.step_penalty",
                value: self.step_penalty.to_string(),
                reason: "must be finite and >= 0",
            });
        }
        SokobanBatch::new(
            LevelSource::Generated(self.difficulty),
            self.reward(),
            self.max_steps,
            self.batch,
        )
    }
}
