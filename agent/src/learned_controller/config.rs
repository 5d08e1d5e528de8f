//! Settings of the controller's DAgger run (the `[task.dagger]` table of a controller preset)
//! and its teacher schedule.

use crate::error::{Error, Result};
use mujoban_sim::TimeLimit;
use serde::{Deserialize, Serialize};
use std::path::PathBuf;

/// Settings of the controller's DAgger run; every field has a default.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ControllerDaggerConfig {
    /// Seed of the network's initialisation, the training episodes and every random choice
    /// (default 1).
    pub seed: u64,
    /// Worlds played at once (default 16).
    pub envs: usize,
    /// Env steps of the run, summed over slots (default 300,000).
    pub env_steps: u64,
    /// Env steps over which beta, the share of instructions the teacher executes, falls
    /// linearly from 1 to 0 (default 100,000).
    pub teacher_decay_steps: u64,
    /// Lowest beta: after the decay the teacher still executes this share of instructions
    /// (default 0, plain DAgger).
    pub teacher_floor: f64,
    /// Length limit of the training episodes, control steps (default
    /// [`TimeLimit::TRAIN`], 900 = 45 s). Longer episodes let the solver's plans reach the
    /// crowded late positions of hard levels, which evaluation's 4,800 steps meet. A segment
    /// boundary (`segment_steps / envs` steps per slot) also ends every episode.
    pub time_limit: TimeLimit,
    /// Share of instructions taken from the oracle solver; the rest are uniform over the five
    /// (default 0.6).
    pub solver_share: f64,
    /// Standard deviation of the noise on the student's actions (default 0.1).
    pub explore_std: f32,
    /// Most extra complete steps before a training instruction ends without the predictor
    /// (default 6).
    pub hold_max: u32,
    /// Rows kept in the dataset, over all slots (default 120,000).
    pub dataset_capacity: usize,
    /// Rows collected before the first learner step (default 4,000).
    pub min_dataset: usize,
    /// Steps per training window (default 16).
    pub window: usize,
    /// Leading steps of a window that only warm the state up (default 4).
    pub burn_in: usize,
    /// Windows per learner step (default 16).
    pub batch_windows: usize,
    /// Scored learner rows per inserted row (default 3).
    pub samples_per_insert: f64,
    /// Adam learning rate (default 5e-4).
    pub lr: f64,
    /// Weight of the completion loss against the action loss (default 0.5).
    pub completion_weight: f32,
    /// Learner steps between metrics lines (default 25).
    pub log_every: u64,
    /// Env steps between checkpoints, each starting fresh episodes (default 20,000).
    pub segment_steps: u64,
    /// Checkpoints kept (default 1: each holds the whole dataset).
    pub keep_checkpoints: usize,
    /// Show a progress bar (default true).
    pub progress: bool,
    /// A model folder (`net.toml` + `weights.bpk`, e.g. an earlier run's `model/`) whose
    /// weights start the run instead of a fresh initialisation; its `net.toml` must equal the
    /// run's `[task.net]` (default none). The optimiser, the dataset and the counters start
    /// fresh: this continues training a network, not a run (that is `--resume`).
    pub init: Option<PathBuf>,
}

impl Default for ControllerDaggerConfig {
    fn default() -> Self {
        ControllerDaggerConfig {
            seed: 1,
            envs: 16,
            env_steps: 300_000,
            teacher_decay_steps: 100_000,
            teacher_floor: 0.0,
            time_limit: TimeLimit::TRAIN,
            solver_share: 0.6,
            explore_std: 0.1,
            hold_max: 6,
            dataset_capacity: 120_000,
            min_dataset: 4_000,
            window: 16,
            burn_in: 4,
            batch_windows: 16,
            samples_per_insert: 3.0,
            lr: 5e-4,
            completion_weight: 0.5,
            log_every: 25,
            segment_steps: 20_000,
            keep_checkpoints: 1,
            progress: true,
            init: None,
        }
    }
}

impl ControllerDaggerConfig {
    /// Checks ranges.
    pub fn validate(&self) -> Result<()> {
        let bad = |field: &str, why: &str| Err(Error::Config(format!("dagger.{field} {why}")));
        for (field, v) in [
            ("envs", self.envs as u64),
            ("window", self.window as u64),
            ("batch_windows", self.batch_windows as u64),
            ("dataset_capacity", self.dataset_capacity as u64),
            ("log_every", self.log_every),
            ("segment_steps", self.segment_steps),
            ("keep_checkpoints", self.keep_checkpoints as u64),
        ] {
            if v == 0 {
                return bad(field, "must be positive");
            }
        }
        if self.burn_in >= self.window {
            return bad("burn_in", "must be smaller than window");
        }
        if !(0.0..=1.0).contains(&self.teacher_floor) {
            return bad("teacher_floor", "must be in [0, 1]");
        }
        if !(0.0..=1.0).contains(&self.solver_share) {
            return bad("solver_share", "must be in [0, 1]");
        }
        // (Written so that NaN fails too.)
        let positive = self.lr > 0.0 && self.lr.is_finite() && self.samples_per_insert > 0.0;
        if !positive {
            return bad("lr / samples_per_insert", "must be positive");
        }
        if self.dataset_capacity / self.envs < 4 * self.window {
            return bad("dataset_capacity", "must hold at least 4 windows per env");
        }
        Ok(())
    }

    /// Beta after `env_steps`.
    pub fn teacher_share(&self, env_steps: u64) -> f64 {
        let decayed = if self.teacher_decay_steps == 0 {
            0.0
        } else {
            1.0 - env_steps as f64 / self.teacher_decay_steps as f64
        };
        decayed.max(self.teacher_floor)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn beta_falls_linearly_to_its_floor() {
        let c = ControllerDaggerConfig {
            teacher_decay_steps: 100,
            teacher_floor: 0.25,
            ..ControllerDaggerConfig::default()
        };
        let betas: Vec<f64> = [0, 50, 90, 1_000].map(|s| c.teacher_share(s)).to_vec();
        assert_eq!(betas, vec![1.0, 0.5, 0.25, 0.25]);
        let plain = ControllerDaggerConfig {
            teacher_decay_steps: 100,
            ..ControllerDaggerConfig::default()
        };
        assert_eq!(plain.teacher_share(200), 0.0);
        let bad = ControllerDaggerConfig {
            teacher_floor: 1.5,
            ..ControllerDaggerConfig::default()
        };
        assert!(bad.validate().is_err());
    }
}
