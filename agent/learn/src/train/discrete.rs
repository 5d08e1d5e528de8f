//! The discrete MPO learner (LEARNING.md sections 1 and 3): categorical policy and a critic
//! with one Q per action, both MLPs or both DRCs ([`DiscreteNetConfig`]); n-step targets bootstrapped exactly with
//! `E_{a~pi'} Q'(s', a)`; exact E-step; categorical KL constraint; target networks; global
//! gradient-norm clipping.

use super::discrete_net::{DiscreteNet, DiscreteNetConfig};
use super::nets::{seeded_init, tensor1, tensor2, values};
use super::{Learner, LearnerConfig, Policy};
use crate::error::{Error, Result};
use crate::mpo::{DiscreteInputs, Duals, clip_global_norm, discrete_loss, nstep_target};
use crate::nn::{Categorical, Drc};
use crate::replay::TransitionBatch;
use crate::rng::SeededRng;
use crate::run::{CheckpointReader, CheckpointWriter, Metric};
use burn::module::Module;
use burn::optim::{AdamConfig, GradientsParams, ModuleOptimizer};
use burn::prelude::*;
use burn::tensor::activation::softmax;
use std::path::Path;

/// Discrete MPO: online and target policy (logits) and critic (Q per action), duals,
/// optimisers.
#[derive(Clone)]
pub struct DiscreteLearner {
    config: LearnerConfig,
    device: Device,
    obs_dim: usize,
    actions: usize,
    policy: DiscreteNet,
    critic: DiscreteNet,
    target_policy: DiscreteNet,
    target_critic: DiscreteNet,
    duals: Duals,
    policy_opt: ModuleOptimizer,
    critic_opt: ModuleOptimizer,
    dual_opt: ModuleOptimizer,
    steps: u64,
}

impl DiscreteLearner {
    /// A learner for observations of `obs_dim` values and `actions` discrete actions, on
    /// `device`, its networks (MLPs of `config.hidden`) initialised from `seed`.
    pub fn new(
        config: LearnerConfig,
        obs_dim: usize,
        actions: usize,
        seed: u64,
        device: &Device,
    ) -> Result<Self> {
        Self::with_net(config, &DiscreteNetConfig::Mlp, obs_dim, actions, seed, device)
    }

    /// As [`DiscreteLearner::new`], with policy and critic of the kind `net`.
    pub fn with_net(
        config: LearnerConfig,
        net: &DiscreteNetConfig,
        obs_dim: usize,
        actions: usize,
        seed: u64,
        device: &Device,
    ) -> Result<Self> {
        config.validate()?;
        if actions < 2 {
            return Err(Error::Config {
                field: "actions",
                value: actions.to_string(),
                reason: "discrete MPO needs at least 2 actions",
            });
        }
        let device = if device.is_autodiff() {
            device.clone()
        } else {
            device.clone().autodiff()
        };
        let make = || DiscreteNet::init(net, &config.hidden, config.layer_norm, obs_dim, actions, &device);
        let (policy, critic) = seeded_init(
            &device,
            seed,
            || Ok((make()?, make()?)),
            |(p, c), touch| {
                p.visit(touch);
                c.visit(touch);
            },
        )?;
        Ok(DiscreteLearner {
            target_policy: policy.clone().no_grad(),
            target_critic: critic.clone().no_grad(),
            policy,
            critic,
            duals: Duals::new(&config.mpo, &device),
            policy_opt: AdamConfig::new().init(),
            critic_opt: AdamConfig::new().init(),
            dual_opt: AdamConfig::new().init(),
            steps: 0,
            config,
            device,
            obs_dim,
            actions,
        })
    }

    /// Starts policy and critic (and their targets) from the DRC weights of the model folder
    /// `dir` (`weights.bpk`), e.g. a planner cloned from the solver: the policy keeps its
    /// behaviour, the critic its features (its Q head is the folder's, untrained by cloning).
    /// Only for a DRC learner of the folder's shape, before training.
    pub fn start_from(&mut self, dir: &Path) -> Result<()> {
        let Some(drc) = self.policy.drc() else {
            return Err(Error::Config {
                field: "learner net",
                value: "mlp".into(),
                reason: "only a DRC learner starts from a planner's weights",
            });
        };
        let drc = crate::run::load_weights(dir, drc.clone())?;
        for net in [&mut self.policy, &mut self.critic] {
            *net.drc_mut().expect("policy and critic are of one kind") = drc.clone();
        }
        self.target_policy = self.policy.clone().no_grad();
        self.target_critic = self.critic.clone().no_grad();
        Ok(())
    }
}

impl Learner for DiscreteLearner {
    type Policy = CategoricalSnapshot;

    fn step(&mut self, batch: &TransitionBatch) -> Result<Vec<(Metric, f64)>> {
        let dev = self.device.clone();
        let (b, o) = (batch.reward.len(), self.obs_dim);
        let obs = tensor2(&batch.obs, b, o, &dev);
        let next_obs = tensor2(&batch.next_obs, b, o, &dev);
        if let Some(a) = batch
            .action
            .iter()
            .find(|&&a| !(a >= 0.0 && (a as usize) < self.actions))
        {
            return Err(Error::Env(format!(
                "replayed action {a} is not an index below {}",
                self.actions
            )));
        }
        let index: Vec<i64> = batch.action.iter().map(|&a| a as i64).collect();
        let index = Tensor::<2, Int>::from_data(TensorData::new(index, [b, 1]), &dev);

        // Critic: y = R + discount * sum_a pi'(a|s') Q'(s', a).
        let next_pi = softmax(self.target_policy.logits(next_obs.clone()), 1);
        let bootstrap = (next_pi * self.target_critic.q(next_obs))
            .sum_dim(1)
            .squeeze_dim::<1>(1);
        let y = nstep_target(
            tensor1(&batch.reward, &dev),
            tensor1(&batch.discount, &dev),
            bootstrap,
        );
        let q = self.critic.q(obs.clone()).gather(1, index).squeeze_dim::<1>(1);
        let loss_critic = (q.clone() - y).square().mean();

        let (mpo, _) = discrete_loss(
            DiscreteInputs {
                q: self.target_critic.q(obs.clone()),
                target_logits: self.target_policy.logits(obs.clone()),
                online_logits: self.policy.logits(obs),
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
        let mut metrics = s.metrics();
        metrics.extend([
            (Metric::LossCritic, values(loss_critic)[0] as f64),
            (Metric::QMean, values(q.mean())[0] as f64),
            (Metric::GradNormCritic, norm_critic as f64),
            (Metric::GradNormPolicy, norm_policy as f64),
        ]);
        Ok(metrics)
    }

    fn snapshot(&self) -> CategoricalSnapshot {
        CategoricalSnapshot {
            net: self.policy.valid(),
            device: self.device.clone().without_autodiff(),
            obs_dim: self.obs_dim,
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
        w.json("learner", &self.steps)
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
        self.steps = r.json("learner")?;
        Ok(())
    }
}

/// The actors' copy of a categorical policy (plain device).
#[derive(Clone, Debug)]
pub struct CategoricalSnapshot {
    net: DiscreteNet,
    device: Device,
    obs_dim: usize,
}

impl CategoricalSnapshot {
    /// The policy's DRC, if the learner trains one (to save as a planner model).
    pub fn drc(&self) -> Option<&Drc> {
        self.net.drc()
    }
}

impl Policy for CategoricalSnapshot {
    fn act(&self, obs: &[f32], batch: usize, explore: bool, rng: &mut SeededRng, actions: &mut [f32]) {
        let pi = Categorical {
            logits: self.net.logits(tensor2(obs, batch, self.obs_dim, &self.device)),
        };
        let chosen = if explore { pi.sample(rng) } else { pi.greedy() };
        for (slot, a) in actions.iter_mut().zip(chosen) {
            *slot = a as f32;
        }
    }

    fn save(&self, w: &CheckpointWriter, name: &str) -> Result<()> {
        w.module(name, &self.net)
    }

    fn load(self, r: &CheckpointReader, name: &str) -> Result<Self> {
        Ok(CategoricalSnapshot {
            net: r.module(name, self.net.clone())?,
            ..self
        })
    }
}
