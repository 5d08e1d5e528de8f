//! Settings of perception's supervised run (the `[task.train]` table of a perception preset).

use crate::error::{Error, Result};
use mujoban_levels::Difficulty;
use serde::{Deserialize, Serialize};
use std::path::PathBuf;

/// Settings of perception's training run; every field has a default.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PerceptionTrainConfig {
    /// Seed of the network's initialisation, the training episodes and every random choice
    /// (default 1).
    pub seed: u64,
    /// Worlds played at once, the learner's batch (default 8).
    pub envs: usize,
    /// The generated levels' difficulties: world `i` plays `difficulties[i % len]` (default
    /// `["Hard"]`, difficulty 5 only).
    pub difficulties: Vec<Difficulty>,
    /// Env steps of the run, summed over slots (default 1,000,000).
    pub env_steps: u64,
    /// Frames per slot in one learner step: truncated back-propagation through time, the
    /// belief carried (detached) from one chunk to the next (default 16).
    pub chunk: usize,
    /// Adam learning rate (default 1e-3).
    pub lr: f64,
    /// Share of instructions from the oracle solver; the rest are uniform over the five, so
    /// the walker also meets the states a learned agent's mistakes lead to (default 0.7).
    pub solver_share: f64,
    /// Standard deviation of Gaussian noise on the scripted controller's actions (default 0.2).
    pub action_noise: f32,
    /// Weight of a positive cell in the target and box cross-entropies (default 4; walls, 72%
    /// of a hard level's cells, weigh 1). The loss shifts those layers' logits by ln(weight),
    /// so the network's own logits stay calibrated (threshold 0 = probability one half).
    pub positive_weight: f32,
    /// Weight of a cell in view in those cross-entropies, against 1 for a cell out of view
    /// (default 4).
    pub view_weight: f32,
    /// Frames this many env steps or more into an episode count for the accuracy metrics
    /// (default 100, the issue's protocol).
    pub accuracy_after: u32,
    /// Learner steps between metrics lines (default 10).
    pub log_every: u64,
    /// Env steps between checkpoints, each starting fresh episodes (default 40,960: 80
    /// learner steps of the default batch).
    pub segment_steps: u64,
    /// Checkpoints kept (default 2).
    pub keep_checkpoints: usize,
    /// Show a progress bar (default true).
    pub progress: bool,
    /// A model folder (`net.toml` + `weights.bpk`, e.g. an earlier run's `model/`) whose
    /// weights start the run instead of a fresh initialisation; its `net.toml` must equal the
    /// run's `[task.net]` (default none). The optimiser and the counters start fresh: this
    /// continues training a network, not a run (that is `--resume`).
    pub init: Option<PathBuf>,
    /// Whether a cell that the walls of the network's own previous estimate (read by the
    /// independent rule) hide from the camera is given as out of view, as an agent whose
    /// perception `acting.toml` sets `occlusion` reads it (default false).
    pub occlusion: bool,
}

impl Default for PerceptionTrainConfig {
    fn default() -> Self {
        PerceptionTrainConfig {
            seed: 1,
            envs: 8,
            difficulties: vec![Difficulty::Hard],
            env_steps: 1_000_000,
            chunk: 16,
            lr: 1e-3,
            solver_share: 0.7,
            action_noise: 0.2,
            positive_weight: 4.0,
            view_weight: 4.0,
            accuracy_after: 100,
            log_every: 10,
            segment_steps: 40_960,
            keep_checkpoints: 2,
            progress: true,
            init: None,
            occlusion: false,
        }
    }
}

impl PerceptionTrainConfig {
    /// Checks the settings.
    pub fn validate(&self) -> Result<()> {
        let bad = |what: &str| Err(Error::Config(format!("perception train: {what}")));
        if self.envs == 0 || self.chunk == 0 {
            return bad("envs and chunk must be positive");
        }
        if self.difficulties.is_empty() {
            return bad("difficulties must name at least one difficulty");
        }
        if !(0.0..=1.0).contains(&self.solver_share) {
            return bad("solver_share must be in [0, 1]");
        }
        if !(self.action_noise >= 0.0 && self.action_noise.is_finite()) {
            return bad("action_noise must be finite and non-negative");
        }
        if !(self.positive_weight > 0.0 && self.view_weight > 0.0) {
            return bad("positive_weight and view_weight must be positive");
        }
        if !(self.lr > 0.0 && self.lr.is_finite()) {
            return bad("lr must be positive");
        }
        if self.segment_steps == 0 || self.log_every == 0 || self.keep_checkpoints == 0 {
            return bad("segment_steps, log_every and keep_checkpoints must be positive");
        }
        Ok(())
    }

    /// Env steps (summed over slots) of one learner step when the belief reads a frame every
    /// `frame_skip` control steps.
    pub fn env_steps_per_learner_step(&self, frame_skip: u32) -> u64 {
        self.envs as u64 * frame_skip as u64 * self.chunk as u64
    }

    /// The difficulty world `slot` plays.
    pub fn difficulty(&self, slot: usize) -> Difficulty {
        self.difficulties[slot % self.difficulties.len()]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_validate_and_bad_values_are_named() {
        let c = PerceptionTrainConfig::default();
        c.validate().unwrap();
        assert_eq!(c.env_steps_per_learner_step(4), 8 * 4 * 16);
        assert_eq!(
            (c.difficulty(0), c.difficulty(7)),
            (Difficulty::Hard, Difficulty::Hard)
        );
        let err = PerceptionTrainConfig {
            solver_share: 1.5,
            ..c.clone()
        }
        .validate()
        .unwrap_err();
        assert!(err.to_string().contains("solver_share"), "{err}");
        let err = PerceptionTrainConfig {
            difficulties: Vec::new(),
            ..c
        }
        .validate()
        .unwrap_err();
        assert!(err.to_string().contains("difficulties"), "{err}");
    }

    #[test]
    fn worlds_cycle_through_the_difficulties() {
        let c: PerceptionTrainConfig =
            toml::from_str(r#"difficulties = ["Easy", "Medium", "Hard", "Hard"]"#).unwrap();
        let got: Vec<Difficulty> = (0..8).map(|i| c.difficulty(i)).collect();
        use Difficulty::{Easy, Hard, Medium};
        assert_eq!(got, [Easy, Medium, Hard, Hard, Easy, Medium, Hard, Hard]);
    }
}
