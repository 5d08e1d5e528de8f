//! Settings of the controller's training run: the actors and the imitation learner (the
//! `[task.dagger]` table of a controller preset) with the teacher schedule, and the optional
//! MPO learner that replaces imitation (`[task.mpo]`).

use crate::error::{Error, Result};
use crate::scripted::ScriptedConfig;
use mujoban_learn::mpo::MpoConfig;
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
    /// The imitation loss on the actions (default `mse`).
    pub imitation_loss: ImitationLoss,
    /// The scripted teacher's gains and limits (default [`ScriptedConfig::default`], the
    /// classical agent's controller).
    pub teacher: ScriptedConfig,
    /// Train the completion head alone (default false): the torso and the policy head keep
    /// `init`'s weights, the completion loss reaches only its head and the action loss is
    /// measured but not stepped. It recalibrates the predictor of an already trained policy:
    /// the student acts with that fixed policy, so the labels come from its own states.
    /// Needs `init`; not with MPO.
    pub completion_head_only: bool,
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
            imitation_loss: ImitationLoss::Mse,
            teacher: ScriptedConfig::default(),
            completion_head_only: false,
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
        if self.completion_head_only && self.init.is_none() {
            return bad(
                "completion_head_only",
                "needs `init`: a trained network whose predictor to recalibrate",
            );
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

/// The loss between the student's mean action and the teacher's label.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum ImitationLoss {
    /// Squared error: where the labels of like-looking states disagree, the fit is their
    /// mean.
    #[default]
    Mse,
    /// Absolute error: the fit is their median per action dimension, one of the commands
    /// when most labels agree, rather than their average.
    L1,
}

/// Settings of MPO fine-tuning with the asymmetric critic (the `[task.mpo]` table). With it
/// the learner trains the policy head by MPO on the executed actions and the controller's
/// rewards instead of imitating the teacher; the actors, windows, learning rate of the
/// network and the completion loss stay those of `[task.dagger]`.
///
/// The policy is a Gaussian around the network's mean with the fixed standard deviation
/// `dagger.explore_std` (the actors' noise): the network has no std head, so MPO here moves
/// the mean only, under its mean-KL bound.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ControllerMpoConfig {
    /// The E-step and KL bounds (AGENT.md section 8; `epsilon_std` and `init_alpha_std` are
    /// unused with the fixed std).
    pub mpo: MpoConfig,
    /// Discount per control step (default 0.99).
    pub discount: f32,
    /// Steps of the bootstrapped return, at most (default 5; shorter at a window's end).
    pub n_step: usize,
    /// Hidden layers of the critic MLP (default `[256, 256]`).
    pub critic_hidden: Vec<usize>,
    /// Adam learning rate of the critic (default 3e-4).
    pub critic_lr: f64,
    /// Adam learning rate of the duals (default 1e-2).
    pub dual_lr: f64,
    /// Global gradient-norm bound of the network and of the critic (default 40).
    pub grad_clip: f32,
    /// Learner steps between copies of the online networks into the targets (default 100).
    pub target_update_period: u64,
    /// Learner steps in which only the critic and the temperature learn, before the network
    /// does (default 500): a critic fitted from scratch is no guide at first. The network
    /// (its completion head included) is not stepped at all then, so that its optimiser's
    /// moment estimates start on the policy's gradients, not on the completion loss's much
    /// smaller ones (which, measured, let the first policy steps move the mean by 0.16 in
    /// 50 learner steps, a KL of 1.28 nats against a bound of 0.005).
    pub critic_warmup: u64,
    /// Weight of the teacher-imitation loss (`dagger.imitation_loss`) added to the MPO
    /// policy loss once the network learns (default 0: pure MPO, the teacher's distance only
    /// logged). Above 0 the policy is anchored to the scripted teacher's labels, as in
    /// demonstration-augmented policy gradients, and the recipe is teacher-guided.
    pub imitation_weight: f32,
    /// Whether the policy losses (MPO's, and the anchor's) reach the policy head only, not the
    /// shared ResNet-LSTM torso (default false). The torso then learns from the completion
    /// loss alone, so fine-tuning the policy cannot move the completion predictor's inputs.
    pub policy_head_only: bool,
    /// Whether the critic's state input also holds the target network's mean action at the
    /// row (default false). The idea: the executed action is the mean plus noise, and the
    /// mean summarises what the network sees (images and memory, which the privileged inputs
    /// lack), so a critic without it might learn from the action how good the situation is
    /// rather than what the action changes. Measured, it made MPO more harmful, not less
    /// (`models/controller/mpo-trial/README.md`, 2026-12-25); kept for those runs' configs.
    pub critic_reads_mean: bool,
    /// Whether the temperature stays at `mpo.init_temperature` (default false: its dual keeps
    /// the E-step's KL at `mpo.epsilon`). Held fixed, the E-step's weights tilt only as far
    /// as the critic's Q differences between the sampled actions reach, in units of the
    /// temperature; adapted, the dual shrinks the temperature until they tilt by `epsilon`
    /// however small the differences, so the policy moves the same distance along whatever
    /// the critic's ranking is, noise included.
    pub fixed_temperature: bool,
}

impl Default for ControllerMpoConfig {
    fn default() -> Self {
        ControllerMpoConfig {
            mpo: MpoConfig::default(),
            discount: 0.99,
            n_step: 5,
            critic_hidden: vec![256, 256],
            critic_lr: 3e-4,
            dual_lr: 1e-2,
            grad_clip: 40.0,
            target_update_period: 100,
            critic_warmup: 500,
            imitation_weight: 0.0,
            policy_head_only: false,
            critic_reads_mean: false,
            fixed_temperature: false,
        }
    }
}

impl ControllerMpoConfig {
    /// Checks ranges.
    pub fn validate(&self) -> Result<()> {
        self.mpo.validate()?;
        let bad = |field: &str, why: &str| Err(Error::Config(format!("mpo.{field} {why}")));
        if !(self.discount > 0.0 && self.discount <= 1.0) {
            return bad("discount", "must be in (0, 1]");
        }
        if self.n_step == 0 || self.target_update_period == 0 {
            return bad("n_step / target_update_period", "must be positive");
        }
        if self.critic_hidden.is_empty() || self.critic_hidden.contains(&0) {
            return bad("critic_hidden", "must list positive layer widths");
        }
        let rates = [self.critic_lr, self.dual_lr];
        if !rates.iter().all(|r| r.is_finite() && *r > 0.0) {
            return bad("critic_lr / dual_lr", "must be positive");
        }
        if self.grad_clip.is_nan() || self.grad_clip <= 0.0 {
            return bad("grad_clip", "must be positive");
        }
        if !(self.imitation_weight.is_finite() && self.imitation_weight >= 0.0) {
            return bad("imitation_weight", "must be finite and not negative");
        }
        Ok(())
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

    #[test]
    fn the_completion_head_alone_needs_a_network_to_start_from() {
        let alone = ControllerDaggerConfig {
            completion_head_only: true,
            ..ControllerDaggerConfig::default()
        };
        let err = alone.validate().unwrap_err().to_string();
        assert!(
            err.contains("completion_head_only") && err.contains("init"),
            "{err}"
        );
        let with_init = ControllerDaggerConfig {
            init: Some("runs/x/model".into()),
            ..alone
        };
        assert!(with_init.validate().is_ok());
    }

    #[test]
    fn the_imitation_loss_is_named_in_lowercase() {
        let c: ControllerDaggerConfig = toml::from_str("imitation_loss = \"l1\"").unwrap();
        assert_eq!(c.imitation_loss, ImitationLoss::L1);
        let c: ControllerDaggerConfig = toml::from_str("").unwrap();
        assert_eq!(c.imitation_loss, ImitationLoss::Mse);
        assert!(toml::from_str::<ControllerDaggerConfig>("imitation_loss = \"huber\"").is_err());
    }

    #[test]
    fn mpo_settings_are_checked() {
        assert!(ControllerMpoConfig::default().validate().is_ok());
        for bad in [
            ControllerMpoConfig {
                discount: 1.5,
                ..ControllerMpoConfig::default()
            },
            ControllerMpoConfig {
                n_step: 0,
                ..ControllerMpoConfig::default()
            },
            ControllerMpoConfig {
                critic_hidden: vec![],
                ..ControllerMpoConfig::default()
            },
            ControllerMpoConfig {
                grad_clip: f32::NAN,
                ..ControllerMpoConfig::default()
            },
            ControllerMpoConfig {
                imitation_weight: -1.0,
                ..ControllerMpoConfig::default()
            },
        ] {
            assert!(bad.validate().is_err(), "{bad:?}");
        }
    }
}
