//! The learner's side of the controller's trainer: one learner step on sampled windows
//! (imitation of the teacher's labels, or MPO with the asymmetric critic, plus the weighted
//! completion loss) and the metrics line it writes every `log_every` steps.

use super::{ControllerDagger, Window};
use crate::error::Result;
use crate::learned_controller::config::ImitationLoss;
use crate::learned_controller::dataset::Windows;
use crate::learned_controller::inputs::{FEATURES, IMAGE_SIZE};
use crate::learned_controller::mpo::MpoBatch;
use crate::learned_controller::net::{ACTIONS, Trained, state_tensor};
use burn::optim::GradientsParams;
use burn::prelude::*;
use burn::tensor::activation::relu;
use mujoban_learn::nn::input::{images, matrix};
use mujoban_learn::run::{Metric, MetricsLine};

impl ControllerDagger {
    /// The scored-step mask `[N, T]`: steps from `burn_in` on, and every step at or after an
    /// instruction start inside the window (its state is exact).
    fn mask(&self, starts: &[f32], n: usize) -> Vec<f32> {
        let t = self.config.window;
        let mut mask = vec![0.0f32; n * t];
        for w in 0..n {
            let mut exact = false;
            for j in 0..t {
                exact |= starts[w * t + j] > 0.0;
                if exact || j >= self.config.burn_in {
                    mask[w * t + j] = 1.0;
                }
            }
        }
        mask
    }

    /// One learner step on `batch_windows` windows sampled from the dataset.
    pub(super) fn learn(&mut self) -> Result<()> {
        let (n, t) = (self.config.batch_windows, self.config.window);
        let mut w = Windows::default();
        self.dataset.sample(&mut self.rng, n, t, &mut w);
        let d = &self.device;
        let x =
            images(&w.images, n * t, IMAGE_SIZE, IMAGE_SIZE, d)?.reshape([n, t, 3, IMAGE_SIZE, IMAGE_SIZE]);
        let f = matrix(&w.features, n * t, FEATURES, d)?.reshape([n, t, FEATURES]);
        let hidden = self.net_config.lstm_hidden;
        let refs: Vec<&[f32]> = w.states.chunks(2 * hidden).collect();
        let state = state_tensor(&refs, hidden, d)?;
        let starts = matrix(&w.starts, n, t, d)?;
        let mask = self.mask(&w.starts, n);
        let act_mask: Vec<f32> = mask.iter().zip(&w.act).map(|(m, a)| m * a).collect();
        let scored_actions = act_mask.iter().sum::<f32>().max(1.0);
        let comp_mask: Vec<f32> = mask.iter().zip(&w.weights).map(|(m, w)| m * w).collect();
        let scored_completion = comp_mask.iter().sum::<f32>().max(1.0);
        let mpo_inputs = self
            .mpo
            .as_ref()
            .map(|_| (x.clone(), f.clone(), state.clone(), starts.clone()));
        let trained = if self.config.completion_head_only {
            Trained::CompletionHead
        } else if self.mpo.as_ref().is_some_and(|m| m.config().policy_head_only) {
            Trained::PolicyHead
        } else {
            Trained::Whole
        };
        let out = self.model.forward_with(trained, x, f, Some(state), starts);
        let target = matrix(&w.actions, n * t, ACTIONS, d)?.reshape([n, t, ACTIONS]);
        let act_mask_t = matrix(&act_mask, n, t, d)?;
        let mean = out.mean.clone();
        let error = out.mean - target;
        let error = match self.config.imitation_loss {
            ImitationLoss::Mse => error.powf_scalar(2.0),
            ImitationLoss::L1 => error.abs(),
        };
        let se = error.sum_dim(2).squeeze_dim::<2>(2);
        let loss_action = (se * act_mask_t).sum().div_scalar(scored_actions);
        let logit = out.completion.squeeze_dim::<2>(2);
        let y = matrix(&w.labels, n, t, d)?;
        // Binary cross-entropy with logits, stably: max(x, 0) - x y + log(1 + exp(-|x|)).
        let bce = relu(logit.clone()) - logit.clone() * y + logit.abs().neg().exp().add_scalar(1.0).log();
        let loss_completion = (bce * matrix(&comp_mask, n, t, d)?)
            .sum()
            .div_scalar(scored_completion);
        let completion = loss_completion.clone().mul_scalar(self.config.completion_weight);
        match (&mut self.mpo, mpo_inputs) {
            (Some(mpo), Some((images, features, state, starts))) => {
                // MPO replaces imitation: the teacher's distance is measured, and weighed in
                // only with a positive `imitation_weight`.
                let step = mpo.loss(
                    MpoBatch {
                        windows: &w,
                        shape: (n, t),
                        images,
                        features,
                        state,
                        starts,
                        online_mean: mean,
                        scored: &mask,
                    },
                    &mut self.rng,
                )?;
                // The optional teacher anchor (`mpo.imitation_weight`), only once the
                // network learns: in the critic's warm-up it is not stepped at all.
                let anchor = mpo.config().imitation_weight;
                let total = if anchor > 0.0 && mpo.policy_learns() {
                    step.total + loss_action.clone().mul_scalar(anchor)
                } else {
                    step.total
                };
                let mut grads = (total + completion).backward();
                let mut g_model = GradientsParams::from_module(&mut grads, &self.model);
                let norm = mpo.clip_network(&mut g_model, &self.model);
                let norm_critic = mpo.apply(&mut grads);
                if mpo.policy_learns() {
                    self.model = self.opt.step(self.config.lr, self.model.clone(), g_model);
                }
                mpo.end_step(&self.model);
                let learned = &mut self.window.learned;
                let figures = step.metrics.into_iter().chain([
                    (Metric::GradNormPolicy, norm as f64),
                    (Metric::GradNormCritic, norm_critic as f64),
                ]);
                for (m, v) in figures {
                    let e = learned.entry(m.name().to_string()).or_default();
                    e.0 += v;
                    e.1 += 1;
                }
            }
            _ if self.config.completion_head_only => {
                // The action loss is measured, not stepped: only the completion head learns.
                let grads = GradientsParams::from_grads(completion.backward(), &self.model);
                self.model = self.opt.step(self.config.lr, self.model.clone(), grads);
            }
            _ => {
                let loss = loss_action.clone() + completion;
                let grads = GradientsParams::from_grads(loss.backward(), &self.model);
                self.model = self.opt.step(self.config.lr, self.model.clone(), grads);
            }
        }
        let scalar = |t: Tensor<1>| t.into_data().try_to_vec::<f32>().expect("float loss")[0] as f64;
        self.window.loss_action += scalar(loss_action);
        self.window.loss_completion += scalar(loss_completion);
        self.window.learner += 1;
        self.counters.learner_steps += 1;
        if self.counters.learner_steps.is_multiple_of(self.config.log_every) {
            self.log()?;
        }
        Ok(())
    }

    fn log(&mut self) -> Result<()> {
        let wall = self.wall();
        let w = &mut self.window;
        let mut line = MetricsLine::since(
            &mut w.mark,
            self.counters.env_steps,
            self.counters.learner_steps,
            wall,
        );
        let v = &mut line.values;
        if w.student_issued > 0 {
            v.insert(
                Metric::InstructionCompletion,
                w.student_completed as f64 / w.student_issued as f64,
            );
        }
        if w.student_completed > 0 {
            v.insert(
                Metric::InstructionSteps,
                w.student_steps / w.student_completed as f64,
            );
        }
        if w.tp + w.fp > 0 {
            v.insert(Metric::CompletionPrecision, w.tp as f64 / (w.tp + w.fp) as f64);
        }
        if w.tp + w.fn_ > 0 {
            v.insert(Metric::CompletionRecall, w.tp as f64 / (w.tp + w.fn_) as f64);
        }
        if w.learner > 0 {
            v.insert(Metric::LossImitation, w.loss_action / w.learner as f64);
            v.insert(Metric::LossCompletion, w.loss_completion / w.learner as f64);
        }
        v.insert(
            Metric::TeacherShare,
            self.config.teacher_share(self.counters.env_steps),
        );
        for (name, (sum, count)) in &w.learned {
            if let (Some(m), true) = (Metric::from_name(name), *count > 0) {
                v.insert(m, sum / *count as f64);
            }
        }
        *w = Window {
            mark: w.mark,
            ..Window::default()
        };
        self.log.write(&line)?;
        Ok(())
    }
}
