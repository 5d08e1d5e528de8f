//! The continuous MPO learner (LEARNING.md sections 1-2): Gaussian policy, state-action
//! critic with n-step targets bootstrapped by `mean_j Q'(s', a_j)`, `a_j ~ pi'(.|s')`, target
//! networks, decoupled KL constraints, global gradient-norm clipping. Sampled actions are
//! clipped to the env's bounds before the critic sees them (and before the env does); the
//! policy's log-likelihood is of the unclipped samples.

use super::nets::{Critic, GaussianPolicy, seeded_init, tensor1, tensor2, values};
use super::{Learner, LearnerConfig, Policy};
use crate::error::Result;
use crate::mpo::{ContinuousInputs, Duals, clip_global_norm, continuous_loss, nstep_target};
use crate::nn::standard_normal;
use crate::replay::TransitionBatch;
use crate::rng::{RngState, SeededRng};
use crate::run::{CheckpointReader, CheckpointWriter, Metric};
use burn::module::Module;
use burn::optim::{AdamConfig, GradientsParams, ModuleOptimizer};
use burn::prelude::*;

/// Continuous MPO: online and target networks, duals, optimisers, a sampling generator.
#[derive(Clone)]
pub struct ContinuousLearner {
    config: LearnerConfig,
    device: Device,
    obs_dim: usize,
    action_dim: usize,
    low: f32,
    high: f32,
    policy: GaussianPolicy,
    critic: Critic,
    target_policy: GaussianPolicy,
    target_critic: Critic,
    duals: Duals,
    policy_opt: ModuleOptimizer,
    critic_opt: ModuleOptimizer,
    dual_opt: ModuleOptimizer,
    rng: SeededRng,
    steps: u64,
}

impl ContinuousLearner {
    /// A learner for observations of `obs_dim` values and actions of `action_dim` values in
    /// `[low, high]`, on `device` (an autodiff device), seeded with `seed`.
    pub fn new(
        config: LearnerConfig,
        obs_dim: usize,
        action_dim: usize,
        (low, high): (f32, f32),
        seed: u64,
        device: &Device,
    ) -> Result<Self> {
        config.validate()?;
        let device = if device.is_autodiff() {
            device.clone()
        } else {
            device.clone().autodiff()
        };
        let (policy, critic) = seeded_init(
            &device,
            seed,
            || {
                let policy = GaussianPolicy::new(
                    obs_dim,
                    action_dim,
                    &config.hidden,
                    config.layer_norm,
                    config.init_std,
                    config.min_std,
                    &device,
                )?;
                let critic = Critic::new(obs_dim, action_dim, &config.hidden, config.layer_norm, &device)?;
                Ok((policy, critic))
            },
            |(p, c), touch| {
                p.visit(touch);
                c.visit(touch);
            },
        )?;
        let duals = Duals::new(&config.mpo, &device);
        Ok(ContinuousLearner {
            target_policy: policy.clone().no_grad(),
            target_critic: critic.clone().no_grad(),
            policy,
            critic,
            duals,
            policy_opt: AdamConfig::new().init(),
            critic_opt: AdamConfig::new().init(),
            dual_opt: AdamConfig::new().init(),
            rng: SeededRng::new(seed ^ 0x1ea2_0e55),
            steps: 0,
            config,
            device,
            obs_dim,
            action_dim,
            low,
            high,
        })
    }

    fn q_of_samples(&self, critic: &Critic, obs: Tensor<2>, actions: Tensor<3>) -> Tensor<2> {
        critic.q_of_samples(obs, actions, (self.low, self.high))
    }
}

impl Learner for ContinuousLearner {
    type Policy = GaussianSnapshot;

    fn step(&mut self, batch: &TransitionBatch) -> Result<Vec<(Metric, f64)>> {
        let dev = self.device.clone();
        let (b, o, d, n) = (
            batch.reward.len(),
            self.obs_dim,
            self.action_dim,
            self.config.mpo.action_samples,
        );
        let obs = tensor2(&batch.obs, b, o, &dev);
        let next_obs = tensor2(&batch.next_obs, b, o, &dev);
        let action = tensor2(&batch.action, b, d, &dev);

        // Critic: y = R + discount * mean_j Q'(s', a_j), a_j ~ pi'(.|s').
        let next_a = self
            .target_policy
            .forward(next_obs.clone())
            .sample(n, &mut self.rng);
        let bootstrap = self
            .q_of_samples(&self.target_critic, next_obs, next_a)
            .mean_dim(0)
            .squeeze_dim::<1>(0);
        let y = nstep_target(
            tensor1(&batch.reward, &dev),
            tensor1(&batch.discount, &dev),
            bootstrap,
        );
        let q = self.critic.forward(obs.clone(), action);
        let loss_critic = (q.clone() - y).square().mean();

        // Policy: E-step on N samples of pi'(.|s) scored by Q', M-step on the online policy.
        let target_pi = self.target_policy.forward(obs.clone());
        let a = target_pi.sample(n, &mut self.rng);
        let q_a = self.q_of_samples(&self.target_critic, obs.clone(), a.clone());
        let online = self.policy.forward(obs);
        let (mpo, _) = continuous_loss(
            ContinuousInputs {
                q: q_a,
                actions: a,
                online,
                target: target_pi,
            },
            &self.duals,
            &self.config.mpo,
        );

        let mut grads = (loss_critic.clone() + mpo.total).backward();
        let mut g_critic = GradientsParams::from_module(&mut grads, &self.critic);
        let mut g_policy = GradientsParams::from_module(&mut grads, &self.policy);
        let g_duals = GradientsParams::from_module(&mut grads, &self.duals);
        let norm_critic = clip_global_norm(&mut g_critic, &self.critic, self.config.grad_clip);
        let norm_policy = clip_global_norm(&mut g_policy, &self.policy, self.config.grad_clip);
        self.critic = self
            .critic_opt
            .step(self.config.critic_lr, self.critic.clone(), g_critic);
        if self.config.policy_learns(self.steps) {
            self.policy = self
                .policy_opt
                .step(self.config.policy_lr, self.policy.clone(), g_policy);
            self.duals = self
                .dual_opt
                .step(self.config.dual_lr, self.duals.clone(), g_duals);
        }
        self.steps += 1;
        if self.steps.is_multiple_of(self.config.target_update_period) {
            self.target_policy = self.policy.clone().no_grad();
            self.target_critic = self.critic.clone().no_grad();
        }
        let s = mpo.stats;
        let q_mean = values(q.mean())[0];
        let mut metrics = s.metrics();
        metrics.extend([
            (Metric::LossCritic, values(loss_critic)[0] as f64),
            (Metric::AlphaStd, s.alpha_std as f64),
            (Metric::KlStd, s.kl_std as f64),
            (Metric::QMean, q_mean as f64),
            (Metric::GradNormCritic, norm_critic as f64),
            (Metric::GradNormPolicy, norm_policy as f64),
        ]);
        Ok(metrics)
    }

    fn snapshot(&self) -> GaussianSnapshot {
        GaussianSnapshot {
            net: self.policy.valid(),
            device: self.device.clone().without_autodiff(),
            obs_dim: self.obs_dim,
            action_dim: self.action_dim,
            low: self.low,
            high: self.high,
        }
    }

    fn steps(&self) -> u64 {
        self.steps
    }

    fn batch_size(&self) -> usize {
        self.config.batch_size
    }

    fn save(&self, w: &CheckpointWriter) -> Result<()> {
        w.module("policy", &self.policy)?;
        w.module("critic", &self.critic)?;
        w.module("target_policy", &self.target_policy)?;
        w.module("target_critic", &self.target_critic)?;
        w.module("duals", &self.duals)?;
        w.optimizer("policy_opt", &self.policy_opt)?;
        w.optimizer("critic_opt", &self.critic_opt)?;
        w.optimizer("dual_opt", &self.dual_opt)?;
        w.json("learner", &(self.steps, self.rng.state()))
    }

    fn load(&mut self, r: &CheckpointReader) -> Result<()> {
        self.policy = r.module("policy", self.policy.clone())?;
        self.critic = r.module("critic", self.critic.clone())?;
        self.target_policy = r.module("target_policy", self.target_policy.clone())?.no_grad();
        self.target_critic = r.module("target_critic", self.target_critic.clone())?.no_grad();
        self.duals = r.module("duals", self.duals.clone())?;
        self.policy_opt = r.optimizer("policy_opt", AdamConfig::new().init())?;
        self.critic_opt = r.optimizer("critic_opt", AdamConfig::new().init())?;
        self.dual_opt = r.optimizer("dual_opt", AdamConfig::new().init())?;
        let (steps, rng): (u64, RngState) = r.json("learner")?;
        self.steps = steps;
        self.rng = SeededRng::from_state(rng);
        Ok(())
    }
}

/// The actors' copy of a Gaussian policy (plain device).
#[derive(Clone, Debug)]
pub struct GaussianSnapshot {
    net: GaussianPolicy,
    device: Device,
    obs_dim: usize,
    action_dim: usize,
    low: f32,
    high: f32,
}

impl Policy for GaussianSnapshot {
    fn act(&self, obs: &[f32], batch: usize, explore: bool, rng: &mut SeededRng, actions: &mut [f32]) {
        let pi = self.net.forward(tensor2(obs, batch, self.obs_dim, &self.device));
        let mean = values(pi.mean);
        let std = values(pi.std);
        let noise = if explore {
            standard_normal(batch * self.action_dim, rng)
        } else {
            vec![0.0; batch * self.action_dim]
        };
        for k in 0..batch * self.action_dim {
            actions[k] = (mean[k] + std[k] * noise[k]).clamp(self.low, self.high);
        }
    }

    fn save(&self, w: &CheckpointWriter, name: &str) -> Result<()> {
        w.module(name, &self.net)
    }

    fn load(self, r: &CheckpointReader, name: &str) -> Result<Self> {
        Ok(GaussianSnapshot {
            net: r.module(name, self.net.clone())?,
            ..self
        })
    }
}
