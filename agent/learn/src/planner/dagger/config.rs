//! The DAgger stage's settings ([`DaggerConfig`]) and their checks.

use crate::error::{Error, Result};
use crate::planner::Greedy;
use mujoban_levels::Difficulty;
use serde::{Deserialize, Serialize};

/// Settings of the DAgger stage; every field has a default.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct DaggerConfig {
    /// Seed of the network's initialisation, the training levels and every random choice
    /// (default 1).
    pub seed: u64,
    /// Difficulty of the generated training levels (default Hard, the paper's distribution).
    pub difficulty: Difficulty,
    /// Levels played at once (default 64).
    pub envs: usize,
    /// Step limit of an episode, planner steps (default 120, as Boxoban).
    pub max_steps: u32,
    /// Env steps of the stage (default 2,000,000).
    pub env_steps: u64,
    /// Push states the teacher may expand per question (default 200,000; a node budget, so
    /// labels never depend on the machine's speed).
    pub teacher_nodes: usize,
    /// Env steps over which beta, the teacher's share of executed actions, falls linearly from
    /// [`teacher_start`](Self::teacher_start) to 0 (default 200,000).
    pub teacher_decay_steps: u64,
    /// Beta at the stage's first env step (default 1: the teacher acts throughout at first).
    /// A stage that continues a trained network may start lower.
    pub teacher_start: f64,
    /// How the student's executed move is read from its outputs (default
    /// [`Greedy::Any`], the raw argmax). The rule the agents act by (the planner's
    /// `acting.toml`; `Checked` for the shipped one) has the student visit the positions the
    /// deployed planner meets; `Fresh`, `Safe` and `Checked` remember each episode's
    /// positions (saved with checkpoints).
    pub student: Greedy,
    /// Share of the student's steps replaced by a random move (default 0.05).
    pub explore: f64,
    /// Labels kept (the oldest are overwritten; default 1,000,000).
    pub dataset_capacity: usize,
    /// Labels collected before the first learner step (default 5,000).
    pub min_dataset: usize,
    /// Learner samples per inserted label (default 4).
    pub samples_per_insert: f64,
    /// Learner batch size (default 128).
    pub batch_size: usize,
    /// Show the learner every sample through one of the grid's eight symmetries, drawn at
    /// random (`planner::symmetry`; default false). Needs a square grid.
    pub augment: bool,
    /// Adam learning rate (default 5e-4), at the stage's first env step.
    pub lr: f64,
    /// The learning rate at the end of the budget, reached linearly in env steps from
    /// [`lr`](Self::lr) (default none: constant).
    pub lr_final: Option<f64>,
    /// Learner steps between greedy evaluations (raw argmax, [`Greedy::Any`](crate::planner::Greedy::Any)) on held-out
    /// levels (default 2,000).
    pub eval_every: u64,
    /// Held-out levels of each evaluation (evaluation seeds, bit 63 set; default 200).
    pub eval_levels: usize,
    /// Learner steps between metrics lines (default 100).
    pub log_every: u64,
    /// Minutes between checkpoints (default 5).
    pub checkpoint_minutes: f64,
    /// Checkpoints kept (default 2).
    pub keep_checkpoints: usize,
    /// Show a progress bar (default true).
    pub progress: bool,
    /// Weight of the dead head's loss beside the imitation loss (default 1; only with
    /// `drc.dead_head`).
    pub dead_weight: f64,
    /// A model folder (`net.toml` + `weights.bpk`) to start from instead of a fresh network
    /// (default none). Its shape must be `[task.net]`'s, except that a network without a dead
    /// head gets a new one when `[task.net]` asks for it, and a narrower one is widened to
    /// `[task.net]`'s encoder, hidden and FC widths (function-preserving, `Drc::widened`).
    pub init: Option<std::path::PathBuf>,
}

impl Default for DaggerConfig {
    fn default() -> Self {
        DaggerConfig {
            seed: 1,
            difficulty: Difficulty::Hard,
            envs: 64,
            max_steps: 120,
            env_steps: 2_000_000,
            teacher_nodes: 200_000,
            teacher_decay_steps: 200_000,
            teacher_start: 1.0,
            student: Greedy::Any,
            explore: 0.05,
            dataset_capacity: 1_000_000,
            min_dataset: 5_000,
            samples_per_insert: 4.0,
            batch_size: 128,
            augment: false,
            lr: 5e-4,
            lr_final: None,
            eval_every: 2_000,
            eval_levels: 200,
            log_every: 100,
            checkpoint_minutes: 5.0,
            keep_checkpoints: 2,
            progress: true,
            dead_weight: 1.0,
            init: None,
        }
    }
}

impl DaggerConfig {
    /// Checks ranges.
    pub fn validate(&self) -> Result<()> {
        let positive = [
            ("dagger.envs", self.envs as u64),
            ("dagger.max_steps", self.max_steps as u64),
            ("dagger.teacher_nodes", self.teacher_nodes as u64),
            ("dagger.dataset_capacity", self.dataset_capacity as u64),
            ("dagger.batch_size", self.batch_size as u64),
            ("dagger.eval_every", self.eval_every),
            ("dagger.log_every", self.log_every),
            ("dagger.keep_checkpoints", self.keep_checkpoints as u64),
        ];
        for (field, v) in positive {
            if v == 0 {
                return Err(Error::Config {
                    field,
                    value: "0".into(),
                    reason: "must be positive",
                });
            }
        }
        let non_negative = [
            ("dagger.dead_weight", Some(self.dead_weight)),
            ("dagger.lr_final", self.lr_final),
        ];
        for (field, v) in non_negative {
            if let Some(v) = v
                && !(v.is_finite() && v >= 0.0)
            {
                return Err(Error::Config {
                    field,
                    value: v.to_string(),
                    reason: "must be finite and >= 0",
                });
            }
        }
        let unit = [
            ("dagger.explore", self.explore),
            ("dagger.teacher_start", self.teacher_start),
        ];
        for (field, v) in unit {
            if !(0.0..=1.0).contains(&v) {
                return Err(Error::Config {
                    field,
                    value: v.to_string(),
                    reason: "must be in [0, 1]",
                });
            }
        }
        let pos = [
            ("dagger.samples_per_insert", self.samples_per_insert),
            ("dagger.lr", self.lr),
            ("dagger.checkpoint_minutes", self.checkpoint_minutes),
        ];
        for (field, v) in pos {
            if !(v > 0.0 && v.is_finite()) {
                return Err(Error::Config {
                    field,
                    value: v.to_string(),
                    reason: "must be positive and finite",
                });
            }
        }
        Ok(())
    }

    /// The learning rate after `env_steps`.
    pub fn learning_rate(&self, env_steps: u64) -> f64 {
        match self.lr_final {
            None => self.lr,
            Some(end) => {
                let f = (env_steps as f64 / self.env_steps.max(1) as f64).min(1.0);
                self.lr + (end - self.lr) * f
            }
        }
    }

    /// Beta after `env_steps`.
    pub fn teacher_share(&self, env_steps: u64) -> f64 {
        if self.teacher_decay_steps == 0 {
            return 0.0;
        }
        self.teacher_start * (1.0 - env_steps as f64 / self.teacher_decay_steps as f64).max(0.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn schedules_run_from_their_start_to_their_end_and_bad_values_are_named() {
        let c = DaggerConfig {
            env_steps: 1_000,
            lr: 2e-4,
            lr_final: Some(0.0),
            teacher_start: 0.5,
            teacher_decay_steps: 2_000,
            ..DaggerConfig::default()
        };
        assert!(c.validate().is_ok());
        assert_eq!(c.learning_rate(0), 2e-4);
        assert!((c.learning_rate(500) - 1e-4).abs() < 1e-12);
        assert_eq!(c.learning_rate(1_000), 0.0);
        assert_eq!(
            c.learning_rate(5_000),
            0.0,
            "no rate below the end past the budget"
        );
        assert_eq!(c.teacher_share(0), 0.5);
        assert_eq!(c.teacher_share(1_000), 0.25);
        assert_eq!(
            DaggerConfig::default().learning_rate(123),
            DaggerConfig::default().lr
        );
        for (bad, field) in [
            (
                DaggerConfig {
                    lr_final: Some(-1e-4),
                    ..c.clone()
                },
                "dagger.lr_final",
            ),
            (
                DaggerConfig {
                    teacher_start: 1.5,
                    ..c.clone()
                },
                "dagger.teacher_start",
            ),
        ] {
            match bad.validate() {
                Err(Error::Config { field: f, .. }) => assert_eq!(f, field),
                other => panic!("{field}: {other:?}"),
            }
        }
    }
}
