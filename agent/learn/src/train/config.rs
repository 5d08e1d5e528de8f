//! Settings of the learners and of the training loop (AGENT.md section 8 for the defaults).

use crate::error::{Error, Result};
use crate::mpo::MpoConfig;
use crate::replay::RateLimiterConfig;
use serde::{Deserialize, Serialize};

/// Settings of an MPO learner (continuous or discrete).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct LearnerConfig {
    /// Hidden widths of the policy and critic MLPs (default `[256, 256]`).
    pub hidden: Vec<usize>,
    /// Layer normalisation in the MLPs (default true).
    pub layer_norm: bool,
    /// Adam learning rate of the policy (default 1e-4).
    pub policy_lr: f64,
    /// Adam learning rate of the critic (default 1e-4).
    pub critic_lr: f64,
    /// Adam learning rate of the duals (default 1e-2).
    pub dual_lr: f64,
    /// Global gradient-norm bound of policy and critic, each (default 40).
    pub grad_clip: f32,
    /// Learner steps between copies of the online networks into the targets (default 100).
    pub target_update_period: u64,
    /// Transitions per learner batch (default 256).
    pub batch_size: usize,
    /// Learner steps at the start during which only the critic learns: the policy and the
    /// duals stay as they are, so a policy that starts from cloned weights is not moved by a
    /// critic that has not yet learned its values (default 0).
    pub policy_delay: u64,
    /// Initial standard deviation of the Gaussian policy (default 0.7, action units).
    pub init_std: f32,
    /// Smallest standard deviation of the Gaussian policy (default 1e-4, action units).
    pub min_std: f32,
    /// The MPO hyperparameters.
    pub mpo: MpoConfig,
}

impl Default for LearnerConfig {
    fn default() -> Self {
        LearnerConfig {
            hidden: vec![256, 256],
            layer_norm: true,
            policy_lr: 1e-4,
            critic_lr: 1e-4,
            dual_lr: 1e-2,
            grad_clip: 40.0,
            target_update_period: 100,
            batch_size: 256,
            policy_delay: 0,
            init_std: 0.7,
            min_std: 1e-4,
            mpo: MpoConfig::default(),
        }
    }
}

fn bad(field: &'static str, value: impl ToString, reason: &'static str) -> Error {
    Error::Config {
        field,
        value: value.to_string(),
        reason,
    }
}

impl LearnerConfig {
    /// Whether the policy and the duals learn at learner step `step` (counted from 0): only
    /// once `policy_delay` steps of the critic alone have passed.
    pub fn policy_learns(&self, step: u64) -> bool {
        step >= self.policy_delay
    }

    /// Checks every field once.
    pub fn validate(&self) -> Result<()> {
        if self.hidden.is_empty() || self.hidden.contains(&0) {
            return Err(bad(
                "learner.hidden",
                format!("{:?}", self.hidden),
                "need >= 1 positive width",
            ));
        }
        for (field, v) in [
            ("learner.policy_lr", self.policy_lr),
            ("learner.critic_lr", self.critic_lr),
            ("learner.dual_lr", self.dual_lr),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return Err(bad(field, v, "must be finite and > 0"));
            }
        }
        if self.grad_clip.is_nan() || self.grad_clip <= 0.0 {
            return Err(bad("learner.grad_clip", self.grad_clip, "must be > 0"));
        }
        if self.target_update_period == 0 || self.batch_size == 0 {
            return Err(bad(
                "learner.target_update_period / batch_size",
                0,
                "must be >= 1",
            ));
        }
        if !(self.init_std > self.min_std && self.min_std > 0.0) {
            return Err(bad(
                "learner.init_std",
                self.init_std,
                "need init_std > min_std > 0",
            ));
        }
        self.mpo.validate()
    }
}

/// Settings of a training run.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct TrainConfig {
    /// Seed of every random choice: episode seeds, action noise, replay sampling, network
    /// initialisation (default 0).
    pub seed: u64,
    /// Budget in env steps, summed over the batch (default 1e6).
    pub env_steps: u64,
    /// Horizon of the n-step critic targets (default 5).
    pub n_step: usize,
    /// Discount gamma per step (default 0.99).
    pub discount: f32,
    /// Replay capacity in transitions (default 1e6).
    pub replay_capacity: usize,
    /// Insert/sample ratio control.
    pub limiter: RateLimiterConfig,
    /// Learner steps between parameter copies to the actor (default 1).
    pub actor_update_period: u64,
    /// Learner steps between metrics lines (default 100).
    pub log_every: u64,
    /// Minutes of wall time between checkpoints; 0 for only on demand (default 10).
    pub checkpoint_minutes: f64,
    /// Checkpoints kept on disk (default 2).
    pub keep_checkpoints: usize,
    /// Show a progress bar on the terminal (default false).
    pub progress: bool,
    /// Run the learner on its own thread while the main thread acts (default false: the
    /// deterministic single-threaded loop, whose runs and resumes are bit-exact).
    pub threaded: bool,
    /// The learner.
    pub learner: LearnerConfig,
}

impl Default for TrainConfig {
    fn default() -> Self {
        TrainConfig {
            seed: 0,
            env_steps: 1_000_000,
            n_step: 5,
            discount: 0.99,
            replay_capacity: 1_000_000,
            limiter: RateLimiterConfig::default(),
            actor_update_period: 1,
            log_every: 100,
            checkpoint_minutes: 10.0,
            keep_checkpoints: 2,
            progress: false,
            threaded: false,
            learner: LearnerConfig::default(),
        }
    }
}

impl TrainConfig {
    /// Checks every field once, given the env batch size `batch`: the limiter's error buffer
    /// must admit a whole env step of inserts, or the loop could stall.
    pub fn validate(&self, batch: usize) -> Result<()> {
        self.learner.validate()?;
        self.limiter.validate(self.learner.batch_size)?;
        if self.limiter.error_buffer < (batch * self.n_step.max(1)) as f64 * self.limiter.samples_per_insert {
            return Err(bad(
                "limiter.error_buffer",
                self.limiter.error_buffer,
                "must cover one env step's inserts (batch x n_step x samples_per_insert)",
            ));
        }
        if self.n_step == 0
            || self.replay_capacity == 0
            || self.actor_update_period == 0
            || self.log_every == 0
        {
            return Err(bad(
                "n_step / replay_capacity / actor_update_period / log_every",
                0,
                "must be >= 1",
            ));
        }
        if !(self.discount > 0.0 && self.discount <= 1.0) {
            return Err(bad("discount", self.discount, "must be in (0, 1]"));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_validate_and_round_trip_through_toml() {
        let c = TrainConfig::default();
        c.validate(8).unwrap();
        let text = toml::to_string(&c).unwrap();
        assert_eq!(toml::from_str::<TrainConfig>(&text).unwrap(), c);
        let partial: TrainConfig = toml::from_str("seed = 3\n[learner]\nbatch_size = 64\n").unwrap();
        assert_eq!(
            (partial.seed, partial.learner.batch_size, partial.n_step),
            (3, 64, 5)
        );
        assert!(
            toml::from_str::<TrainConfig>("sed = 3\n").is_err(),
            "unknown fields are refused"
        );
        let bad = TrainConfig {
            discount: 1.5,
            ..TrainConfig::default()
        };
        assert!(bad.validate(8).is_err());
    }
}
