//! MPO fine-tuning of the controller with the asymmetric critic (issue 11's `cpu` recipe,
//! second half; AGENT.md sections 2 and 8, LEARNING.md sections 1-2).
//!
//! The critic is an MLP on privileged inputs ([`super::privileged`]) and the action; it is
//! trained on the executed actions of the replayed windows with n-step returns of the
//! controller's rewards, bootstrapped by `mean_j Q'(s, a_j)`, `a_j ~ pi'(.|s)`. The policy is
//! the network's mean with the fixed std `explore_std`; the E-step samples `pi'` (the target
//! network's mean) and scores the samples with the target critic; the M-step fits the online
//! mean under the mean-KL bound. Rows scored: those where an action was taken and the
//! instruction was not yet complete (the holding steps after a completion earn nothing more,
//! so they carry no signal for the policy). With `critic_reads_mean` the critic's state input
//! also holds the target network's mean at the row, for the critic's training, its bootstrap
//! and the E-step alike.
//!
//! The learner owns the critic, both targets, the duals and their optimisers; the network and
//! its optimiser stay with the trainer, which adds this module's loss to its completion loss.

use super::config::ControllerMpoConfig;
use super::dataset::{Outcome, Windows};
use super::net::{ACTIONS, ControllerModel};
use super::privileged::CRITIC_FEATURES;
use crate::error::Result;
use burn::module::Module;
use burn::optim::{AdamConfig, GradientsParams, ModuleOptimizer};
use burn::prelude::*;
use burn::tensor::Int;
use mujoban_learn::mpo::{ContinuousInputs, Duals, clip_global_norm, continuous_loss};
use mujoban_learn::nn::input::matrix;
use mujoban_learn::nn::{ACTION_BOUND, CoreState, DiagGaussian};
use mujoban_learn::rng::SeededRng;
use mujoban_learn::run::{CheckpointReader, CheckpointWriter, Metric};
use mujoban_learn::train::{Critic, seeded_init};

/// What one MPO loss evaluation needs from the trainer: the sampled windows, their network
/// inputs and the online network's means.
pub(crate) struct MpoBatch<'a> {
    /// The windows, `[N, T]` rows.
    pub windows: &'a Windows,
    /// `N`, `T`.
    pub shape: (usize, usize),
    /// The network inputs, as the online forward pass read them.
    pub images: Tensor<5>,
    pub features: Tensor<3>,
    pub state: CoreState,
    pub starts: Tensor<2>,
    /// The online means, `[N, T, 2]` (carry the gradient).
    pub online_mean: Tensor<3>,
    /// `[N * T]`: rows past the burn-in (or after an instruction start) whose action counts.
    pub scored: &'a [f32],
}

/// The loss of one batch and its figures.
pub(crate) struct MpoStep {
    /// Critic loss plus, after the warm-up, the MPO policy and dual losses: `[1]`.
    pub total: Tensor<1>,
    /// Figures for the metrics.
    pub metrics: Vec<(Metric, f64)>,
}

/// The MPO learner's own modules.
pub(crate) struct ControllerMpo {
    config: ControllerMpoConfig,
    std: f32,
    critic: Critic,
    target_critic: Critic,
    target_model: ControllerModel,
    duals: Duals,
    critic_opt: ModuleOptimizer,
    dual_opt: ModuleOptimizer,
    steps: u64,
}

/// The n-step targets of the critic rows of `N` windows of `T` rows, and the mask of the rows
/// that have one: rows where an action was taken before the instruction completed and whose
/// step was not cut. The return runs over at most `n_step` rewards, stopping at a terminal
/// step, and bootstraps with `v` (`E_{a~pi'} Q'`) at the first row it does not sum past: the
/// `n_step`-th next row, the window's last row, or a row whose own step was cut.
pub(crate) fn nstep_targets(
    w: &Windows,
    (n, t): (usize, usize),
    v: &[f32],
    n_step: usize,
    discount: f32,
) -> (Vec<f32>, Vec<f32>) {
    let mut y = vec![0.0f32; n * t];
    let mut mask = vec![0.0f32; n * t];
    let acting = |i: usize| w.act[i] > 0.0 && w.labels[i] == 0.0;
    for win in 0..n {
        for j in 0..t {
            let i = win * t + j;
            if !acting(i) || w.outcomes[i].cut {
                continue;
            }
            let (mut ret, mut scale, mut k) = (0.0f32, 1.0f32, j);
            let ok = loop {
                let Outcome { reward, terminal, .. } = w.outcomes[win * t + k];
                ret += scale * reward;
                if terminal {
                    break true;
                }
                scale *= discount;
                k += 1;
                if k >= t {
                    break false;
                }
                let ik = win * t + k;
                if w.starts[ik] > 0.0 || !acting(ik) {
                    // Only a terminal or cut step may end an instruction: not a target.
                    break false;
                }
                if k - j == n_step || k == t - 1 || w.outcomes[ik].cut {
                    ret += scale * v[ik];
                    break true;
                }
            };
            if ok {
                y[i] = ret;
                mask[i] = 1.0;
            }
        }
    }
    (y, mask)
}

/// The mean over states of the cosine between the E-step's improvement, `sum_j w_j a_j - mu'`
/// (`weights` `[M, K]` over the `M` samples `actions` `[M, K, 2]` of each of `K` states), and
/// the teacher's correction `labels - mu'` (`target_mean`, `labels`: `[K, 2]`). States where
/// either vector is zero count as 0.
fn teacher_cosine(weights: Tensor<2>, actions: Tensor<3>, target_mean: Tensor<2>, labels: Tensor<2>) -> f64 {
    let [m, k] = weights.dims();
    let improved: Tensor<2> = (weights.reshape([m, k, 1]) * actions)
        .sum_dim(0)
        .reshape([k, ACTIONS]);
    let floats = |t: Tensor<2>| t.into_data().try_to_vec::<f32>().expect("float values");
    let step = floats(improved - target_mean.clone());
    let fix = floats(labels - target_mean);
    let total: f64 = step
        .chunks(ACTIONS)
        .zip(fix.chunks(ACTIONS))
        .map(|(a, b)| {
            let dot: f32 = a.iter().zip(b).map(|(x, y)| x * y).sum();
            let norm = |v: &[f32]| v.iter().map(|x| x * x).sum::<f32>().sqrt();
            let denom = norm(a) * norm(b);
            if denom > 0.0 { (dot / denom) as f64 } else { 0.0 }
        })
        .sum();
    total / k.max(1) as f64
}

impl ControllerMpo {
    /// A learner whose targets start as copies of `model` and a fresh critic drawn from
    /// `seed`; `std` is the policy's fixed standard deviation.
    pub fn new(
        config: ControllerMpoConfig,
        std: f32,
        model: &ControllerModel,
        seed: u64,
        device: &Device,
    ) -> Result<ControllerMpo> {
        config.validate()?;
        let state_len = CRITIC_FEATURES + if config.critic_reads_mean { ACTIONS } else { 0 };
        let critic = seeded_init(
            device,
            seed ^ 0x00c4_171c,
            || Critic::new(state_len, ACTIONS, &config.critic_hidden, true, device),
            |c, touch| c.visit(touch),
        )?;
        Ok(ControllerMpo {
            target_critic: critic.clone().no_grad(),
            target_model: model.clone().no_grad(),
            duals: Duals::new(&config.mpo, device),
            critic,
            critic_opt: AdamConfig::new().init(),
            dual_opt: AdamConfig::new().init(),
            steps: 0,
            std,
            config,
        })
    }

    /// The settings this learner was built with.
    pub fn config(&self) -> &ControllerMpoConfig {
        &self.config
    }

    /// Whether the policy learns on this step (the critic's warm-up is over).
    pub fn policy_learns(&self) -> bool {
        self.steps >= self.config.critic_warmup
    }

    fn gaussian(&self, mean: Tensor<2>) -> DiagGaussian {
        let std = Tensor::<2>::ones(mean.dims(), &mean.device()).mul_scalar(self.std);
        DiagGaussian { mean, std }
    }

    /// The critic and MPO losses of one batch.
    pub fn loss(&self, b: MpoBatch, rng: &mut SeededRng) -> Result<MpoStep> {
        let (n, t) = b.shape;
        let rows = n * t;
        let w = b.windows;
        let dev = b.online_mean.device();
        let m = self.config.mpo.action_samples;
        let bounds = (-ACTION_BOUND, ACTION_BOUND);
        let target_mean = self
            .target_model
            .forward(b.images, b.features, Some(b.state), b.starts)
            .mean
            .reshape([rows, ACTIONS])
            .detach();
        let critic_in = matrix(&w.critic, rows, CRITIC_FEATURES, &dev)?;
        let critic_in = if self.config.critic_reads_mean {
            Tensor::cat(vec![critic_in, target_mean.clone()], 1)
        } else {
            critic_in
        };

        // Critic: n-step targets bootstrapped by mean_j Q'(s, a_j), a_j ~ pi'(.|s).
        let samples = self.gaussian(target_mean.clone()).sample(m, rng);
        let v = self
            .target_critic
            .q_of_samples(critic_in.clone(), samples, bounds)
            .mean_dim(0)
            .into_data()
            .try_to_vec::<f32>()
            .expect("float values");
        let (y, mask) = nstep_targets(w, b.shape, &v, self.config.n_step, self.config.discount);
        let count = mask.iter().sum::<f32>().max(1.0);
        let executed = matrix(&w.executed, rows, ACTIONS, &dev)?;
        let q = self.critic.forward(critic_in.clone(), executed);
        let y = Tensor::<1>::from_data(TensorData::new(y, [rows]), &dev);
        let mask_t = Tensor::<1>::from_data(TensorData::new(mask, [rows]), &dev);
        let loss_critic = ((q.clone() - y).square() * mask_t.clone())
            .sum()
            .div_scalar(count);
        let q_mean = (q * mask_t).sum().div_scalar(count).into_scalar::<f32>();
        let mut metrics = vec![
            (
                Metric::LossCritic,
                loss_critic.clone().into_scalar::<f32>() as f64,
            ),
            (Metric::QMean, q_mean as f64),
        ];

        // Policy: E-step over samples of pi' scored by Q', M-step on the online mean.
        let policy_rows: Vec<i64> = (0..rows)
            .filter(|&i| b.scored[i] > 0.0 && w.act[i] > 0.0 && w.labels[i] == 0.0)
            .map(|i| i as i64)
            .collect();
        let mut total = loss_critic;
        if !policy_rows.is_empty() {
            let k = policy_rows.len();
            let idx = Tensor::<1, Int>::from_data(TensorData::new(policy_rows, [k]), &dev);
            let target = self.gaussian(target_mean.select(0, idx.clone()));
            // In the warm-up the E-step runs (the temperature adapts to the critic's scale)
            // but no gradient reaches the network.
            let online_mean = b.online_mean.reshape([rows, ACTIONS]).select(0, idx.clone());
            let online_mean = if self.policy_learns() {
                online_mean
            } else {
                online_mean.detach()
            };
            let online = self.gaussian(online_mean);
            let actions = target.sample(m, rng);
            let q =
                self.target_critic
                    .q_of_samples(critic_in.select(0, idx.clone()), actions.clone(), bounds);
            let target_mean = target.mean.clone();
            let (mpo, weights) = continuous_loss(
                ContinuousInputs {
                    q,
                    actions: actions.clone(),
                    online,
                    target,
                },
                &self.duals,
                &self.config.mpo,
            );
            total = total + mpo.total;
            metrics.extend(mpo.stats.metrics());
            let labels = matrix(&w.actions, rows, ACTIONS, &dev)?.select(0, idx);
            let cosine = teacher_cosine(weights, actions, target_mean, labels);
            metrics.push((Metric::TeacherCosine, cosine));
        }
        Ok(MpoStep { total, metrics })
    }

    /// Clips the network's gradients (the trainer's to apply) to the global-norm bound;
    /// returns their norm before clipping.
    pub fn clip_network(&self, grads: &mut GradientsParams, model: &ControllerModel) -> f32 {
        clip_global_norm(grads, model, self.config.grad_clip)
    }

    /// Steps the critic and the duals with their share of `grads` (in the warm-up the
    /// temperature only: the KL multipliers would shrink while the policy stands still);
    /// returns the critic's gradient norm before clipping.
    pub fn apply(&mut self, grads: &mut burn::tensor::Gradients) -> f32 {
        let mut g_critic = GradientsParams::from_module(grads, &self.critic);
        let mut g_duals = GradientsParams::from_module(grads, &self.duals);
        let norm = clip_global_norm(&mut g_critic, &self.critic, self.config.grad_clip);
        self.critic = self
            .critic_opt
            .step(self.config.critic_lr, self.critic.clone(), g_critic);
        if !self.policy_learns() {
            let _ = g_duals.remove::<1>(self.duals.alpha_mean.id);
            let _ = g_duals.remove::<1>(self.duals.alpha_std.id);
        }
        if self.config.fixed_temperature {
            let _ = g_duals.remove::<1>(self.duals.temperature.id);
        }
        self.duals = self
            .dual_opt
            .step(self.config.dual_lr, self.duals.clone(), g_duals);
        norm
    }

    /// Ends a learner step: counts it and, every `target_update_period` steps, copies the
    /// online critic and `model` (the network after its update) into the targets.
    pub fn end_step(&mut self, model: &ControllerModel) {
        self.steps += 1;
        if self.steps.is_multiple_of(self.config.target_update_period) {
            self.target_critic = self.critic.clone().no_grad();
            self.target_model = model.clone().no_grad();
        }
    }

    /// Writes the learner's modules, optimisers and step count into a checkpoint.
    pub fn save(&self, w: &CheckpointWriter) -> Result<()> {
        w.module("mpo_critic", &self.critic)?;
        w.module("mpo_target_critic", &self.target_critic)?;
        w.module("mpo_target_controller", &self.target_model)?;
        w.module("mpo_duals", &self.duals)?;
        w.optimizer("mpo_critic_opt", &self.critic_opt)?;
        w.optimizer("mpo_dual_opt", &self.dual_opt)?;
        w.json("mpo", &self.steps)?;
        Ok(())
    }

    /// Reads what [`ControllerMpo::save`] wrote.
    pub fn load(&mut self, r: &CheckpointReader) -> Result<()> {
        self.critic = r.module("mpo_critic", self.critic.clone())?;
        self.target_critic = r
            .module("mpo_target_critic", self.target_critic.clone())?
            .no_grad();
        self.target_model = r
            .module("mpo_target_controller", self.target_model.clone())?
            .no_grad();
        self.duals = r.module("mpo_duals", self.duals.clone())?;
        self.critic_opt = r.optimizer("mpo_critic_opt", AdamConfig::new().init())?;
        self.dual_opt = r.optimizer("mpo_dual_opt", AdamConfig::new().init())?;
        self.steps = r.json("mpo")?;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// One window of 6 rows, all acting: rewards 1, 2, 3, 4, 5, 6; row 2 terminal; row 4's
    /// step cut. V' = 10 + row index.
    fn windows() -> Windows {
        let t = 6;
        let mut w = Windows {
            act: vec![1.0; t],
            labels: vec![0.0; t],
            starts: vec![0.0; t],
            ..Windows::default()
        };
        w.starts[3] = 1.0;
        for j in 0..t {
            w.outcomes.push(Outcome {
                reward: (j + 1) as f32,
                terminal: j == 2,
                cut: j == 4,
            });
        }
        w
    }

    #[test]
    fn nstep_targets_stop_at_terminals_cuts_and_the_window_end() {
        let w = windows();
        let v: Vec<f32> = (0..6).map(|j| 10.0 + j as f32).collect();
        let g = 0.5f32;
        let (y, mask) = nstep_targets(&w, (1, 6), &v, 2, g);
        // Row 0: 1 + g 2 + g^2 V'(2) (two rewards, then bootstrap at the n-th next row).
        // Row 1: 2 + g 3, terminal at row 2. Row 2: 3, terminal.
        // Row 3: 4 + g V'(4) (row 4's own step is cut, its state still bootstraps).
        // Row 4: cut, no target. Row 5: the window's last row, not terminal: no target.
        let want = [
            1.0 + g * 2.0 + g * g * 12.0,
            2.0 + g * 3.0,
            3.0,
            4.0 + g * 14.0,
            0.0,
            0.0,
        ];
        assert_eq!(mask, vec![1.0, 1.0, 1.0, 1.0, 0.0, 0.0]);
        for (got, want) in y.iter().zip(want) {
            assert!((got - want).abs() < 1e-6, "targets {y:?}");
        }
    }

    #[test]
    fn teacher_cosine_is_the_mean_cosine_of_the_improvement_and_the_correction() {
        let dev = Device::flex();
        // Two states, two samples each; state 0 puts all weight on sample 1, state 1 half
        // on each (no improvement: counts 0). Target means (0, 0) and (1, 1).
        let weights = Tensor::<2>::from_floats([[0.0, 0.5], [1.0, 0.5]], &dev);
        let actions = Tensor::<3>::from_floats([[[9.0, 9.0], [0.5, 1.0]], [[0.2, 0.0], [1.5, 1.0]]], &dev);
        let mean = Tensor::<2>::from_floats([[0.0, 0.0], [1.0, 1.0]], &dev);
        let along = Tensor::<2>::from_floats([[0.4, 0.0], [2.0, 1.0]], &dev);
        let against = Tensor::<2>::from_floats([[-1.0, 0.0], [2.0, 1.0]], &dev);
        let with = teacher_cosine(weights.clone(), actions.clone(), mean.clone(), along);
        let opposed = teacher_cosine(weights, actions, mean, against);
        assert!((with - 0.5).abs() < 1e-6, "{with}");
        assert!((opposed + 0.5).abs() < 1e-6, "{opposed}");
    }

    #[test]
    fn rows_after_completion_and_inconsistent_ends_have_no_target() {
        let mut w = windows();
        w.outcomes[2].terminal = false;
        w.labels[1] = 1.0;
        let v = vec![0.0; 6];
        let (_, mask) = nstep_targets(&w, (1, 6), &v, 3, 0.9);
        // Row 0 sums into row 1, which holds a completed instruction: no target. Row 1 holds
        // one itself. Row 2 runs into row 3's start without a terminal step: none either.
        assert_eq!(mask[..3], [0.0, 0.0, 0.0]);
        assert_eq!(mask[3], 1.0);
    }
}
