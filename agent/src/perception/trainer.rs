//! Perception's supervised run: frames with their true abstract states, generated on the fly.
//!
//! Worlds of generated levels (hard unless `difficulties` says otherwise) run under the instruction layer, driven by the scripted controller
//! (plus Gaussian noise on its actions) on instructions from the oracle solver or uniform over
//! the five. Every `frame_skip` control steps (a setting of the network) each slot contributes one frame (64x64 egocentric
//! RGB, pose, true abstract state). After `chunk` frames per slot the learner unrolls the
//! belief over them from the state carried from the previous chunk (detached: truncated
//! back-propagation through time), zeroing it where an episode started, and takes one Adam
//! step on the per-cell losses of AGENT.md section 4.
//!
//! Why on the fly rather than stored: one frame is 12 KB and the scripted agent renders them
//! faster than the learner consumes them, and a carried belief needs consecutive frames, which
//! a stored dataset would have to keep with per-row belief states (640 floats x 10 x 10).
//!
//! Accuracy metrics are measured on each chunk before the network learns from it (frames it
//! has not seen), on frames at least `accuracy_after` env steps into their episode.
//!
//! Checkpoints (network, optimiser, generator, counters) are written at segment boundaries,
//! where every slot starts a fresh episode and the belief is zero, so a resumed run equals the
//! uninterrupted one.

use super::config::PerceptionTrainConfig;
use super::decode::Decode;
use super::geometry::{IN_VIEW, hidden_by_walls, walls_of};
use super::net::{
    CELLS, IMAGE_BYTES, IMAGE_SIZE, PerceptionModel, PerceptionNet, PerceptionNetConfig, PerceptionState,
    init_model,
};
use crate::controller::Controller;
use crate::error::{Error, Result};
use crate::oracle::OraclePlanner;
use crate::planner::Planner;
use crate::scripted::ScriptedController;
use burn::optim::{AdamConfig, GradientsParams, ModuleOptimizer};
use burn::prelude::*;
use burn::tensor::activation::{log_softmax, relu};
use mujoban_learn::env::train_seed;
use mujoban_learn::nn::input::images;
use mujoban_learn::nn::standard_normal;
use mujoban_learn::rng::{RngState, SeededRng};
use mujoban_learn::run::{CheckpointWriter, LineMark, Metric, MetricsLine, RunDir, RunLog, StopFlag};
use mujoban_levels::{Action, CHANNELS, Channel};
use mujoban_render::{PixelConfig, PixelVecEnv};
use mujoban_sim::instruction::{CompletionSource, InstructionConfig, InstructionEnv};
use mujoban_sim::{BatchEnv, EnvConfig, LevelSource, VecEnv};
use rand::Rng;
use serde::{Deserialize, Serialize};

/// Walker actions of the scripted controller (roll, steer).
const ACTIONS: usize = 2;

/// What a perception run has done.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct PerceptionCounters {
    /// Env steps, summed over slots.
    pub env_steps: u64,
    /// Learner (gradient) steps.
    pub learner_steps: u64,
    /// Frames learned from, summed over slots.
    pub frames: u64,
    /// Episodes started (the seed index of the next one).
    pub episodes: u64,
    /// Wall time over all sessions, seconds.
    pub wall_s: f64,
}

/// Accuracy counts over scored frames (see the module doc).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct AccuracyCounts {
    /// Frames scored.
    pub frames: u64,
    /// Cells right per layer, in `Channel` order (wall, target, player, box).
    pub cells_right: [u64; CHANNELS],
    /// Frames with the walker's cell right.
    pub agent_right: u64,
    /// Frames with the whole abstract state right.
    pub exact: u64,
    /// Cells wrong per layer because the estimate misses what is there (truth 1, estimate
    /// 0); the other wrong cells are false alarms.
    #[serde(default)]
    pub cells_missed: [u64; CHANNELS],
}

impl AccuracyCounts {
    /// Adds one frame: `estimate` and `truth` are `[CELLS, CHANNELS]` abstract states.
    pub fn add(&mut self, estimate: &[u8], truth: &[u8]) {
        self.frames += 1;
        for ch in 0..CHANNELS {
            let at = |c: usize| (estimate[c * CHANNELS + ch], truth[c * CHANNELS + ch]);
            self.cells_right[ch] += (0..CELLS).filter(|&c| at(c).0 == at(c).1).count() as u64;
            self.cells_missed[ch] += (0..CELLS).filter(|&c| at(c) == (0, 1)).count() as u64;
        }
        let p = Channel::Player.index();
        self.agent_right += (0..CELLS).all(|c| estimate[c * CHANNELS + p] == truth[c * CHANNELS + p]) as u64;
        self.exact += (estimate == truth) as u64;
    }

    /// Share of cells right in layer `ch` over the scored frames (`None` before any).
    pub fn cell_accuracy(&self, ch: Channel) -> Option<f64> {
        (self.frames > 0).then(|| self.cells_right[ch.index()] as f64 / (self.frames * CELLS as u64) as f64)
    }

    /// Share of cells of layer `ch` read as empty where the layer has something (of all
    /// the layer's cells over the scored frames; the rest of the wrong ones are false
    /// alarms).
    pub fn missed_share(&self, ch: Channel) -> Option<f64> {
        (self.frames > 0).then(|| self.cells_missed[ch.index()] as f64 / (self.frames * CELLS as u64) as f64)
    }

    /// Share of scored frames with the walker's cell right.
    pub fn agent_accuracy(&self) -> Option<f64> {
        (self.frames > 0).then(|| self.agent_right as f64 / self.frames as f64)
    }

    /// Share of scored frames exactly right.
    pub fn exact_rate(&self) -> Option<f64> {
        (self.frames > 0).then(|| self.exact as f64 / self.frames as f64)
    }
}

#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
struct Window {
    loss: f64,
    learner: u64,
    accuracy: AccuracyCounts,
    #[serde(flatten)]
    mark: LineMark,
}

#[derive(Serialize, Deserialize)]
struct Saved {
    counters: PerceptionCounters,
    window: Window,
    rng: RngState,
}

/// One actor slot's modules and episode state.
struct Slot {
    planner: OraclePlanner,
    controller: ScriptedController,
    /// Control steps into the current episode.
    steps: u32,
    /// An episode started since the slot's last frame.
    fresh: bool,
}

/// The frames of one chunk, time-major (`[T][B]`).
#[derive(Default)]
struct Chunk {
    images: Vec<u8>,
    poses: Vec<[f32; 3]>,
    labels: Vec<u8>,
    starts: Vec<f32>,
    scored: Vec<bool>,
}

/// Perception's trainer.
pub struct PerceptionTrainer {
    config: PerceptionTrainConfig,
    net_config: PerceptionNetConfig,
    device: Device,
    model: PerceptionModel,
    opt: ModuleOptimizer,
    rng: SeededRng,
    env: InstructionEnv<PixelVecEnv>,
    slots: Vec<Slot>,
    belief: Option<PerceptionState>,
    /// Per slot, the walls of the network's last estimate (for `config.occlusion`).
    walls: Vec<[bool; CELLS]>,
    counters: PerceptionCounters,
    window: Window,
    log: RunLog,
}

impl PerceptionTrainer {
    /// A new run (in `run`, if given: it must hold no checkpoint yet).
    pub fn new(
        config: PerceptionTrainConfig,
        net_config: PerceptionNetConfig,
        run: Option<RunDir>,
    ) -> Result<PerceptionTrainer> {
        config.validate()?;
        net_config.validate()?;
        let log = RunLog::start(run, config.env_steps, config.progress)?;
        let device = Device::flex().autodiff();
        let mut model = init_model(&net_config, &device, config.seed)?;
        if let Some(dir) = &config.init {
            mujoban_learn::run::ensure_shape(dir, &net_config, "train.init")?;
            model = mujoban_learn::run::load_weights(dir, model)?;
        }
        let configs = (0..config.envs)
            .map(|i| EnvConfig {
                level: LevelSource::Generated {
                    difficulty: config.difficulty(i),
                },
                ..EnvConfig::default()
            })
            .collect();
        let vec = VecEnv::from_configs(configs)?;
        let pixels = PixelVecEnv::new(vec, &PixelConfig::default())?;
        if pixels.batch().egocentric_bytes() != IMAGE_BYTES {
            return Err(Error::Config(format!(
                "perception reads {IMAGE_SIZE}x{IMAGE_SIZE} egocentric renders"
            )));
        }
        let env = InstructionEnv::new(
            pixels,
            InstructionConfig {
                completion: CompletionSource::Privileged,
                ..InstructionConfig::default()
            },
        );
        let slots = (0..config.envs)
            .map(|_| Slot {
                planner: OraclePlanner::default(),
                controller: ScriptedController::default(),
                steps: 0,
                fresh: true,
            })
            .collect();
        let mut t = PerceptionTrainer {
            rng: SeededRng::new(config.seed ^ 0x9e_4ce7),
            env,
            walls: vec![[false; CELLS]; config.envs],
            slots,
            belief: None,
            counters: PerceptionCounters::default(),
            window: Window::default(),
            log,
            opt: AdamConfig::new().init(),
            model,
            device,
            net_config,
            config,
        };
        t.new_segment()?;
        Ok(t)
    }

    /// Continues the run saved in `run` from its latest checkpoint.
    pub fn resume(
        config: PerceptionTrainConfig,
        net_config: PerceptionNetConfig,
        run: RunDir,
    ) -> Result<PerceptionTrainer> {
        let r = RunLog::latest_checkpoint(&run)?;
        let mut t = PerceptionTrainer::new(config, net_config, None)?;
        t.model = r.module("perception", t.model.clone())?;
        t.opt = r.optimizer("perception_opt", AdamConfig::new().init())?;
        let saved: Saved = r.json("perception")?;
        t.counters = saved.counters;
        t.window = saved.window;
        t.rng = SeededRng::from_state(saved.rng);
        t.log.resume(run, &r, t.counters.wall_s, t.counters.env_steps)?;
        t.new_segment()?;
        Ok(t)
    }

    /// The counters so far.
    pub fn counters(&self) -> PerceptionCounters {
        PerceptionCounters {
            wall_s: self.wall(),
            ..self.counters
        }
    }

    /// The current network, for acting.
    pub fn net(&self) -> PerceptionNet {
        PerceptionNet::new(self.net_config.clone(), &self.model)
    }

    fn wall(&self) -> f64 {
        self.log.wall()
    }

    fn next_seed(&mut self) -> u64 {
        let s = train_seed(self.config.seed, self.counters.episodes);
        self.counters.episodes += 1;
        s
    }

    /// Fresh episodes in every slot and a zero belief.
    fn new_segment(&mut self) -> Result<()> {
        let seeds: Vec<u64> = (0..self.slots.len()).map(|_| self.next_seed()).collect();
        self.env.reset_with_seeds(&seeds)?;
        for s in &mut self.slots {
            s.planner.reset();
            s.steps = 0;
            s.fresh = true;
        }
        self.belief = None;
        Ok(())
    }

    /// Runs until `until` env steps (at most the budget) or until `stop` is raised; with a
    /// run folder it checkpoints at every segment boundary, when stopped and at the end.
    pub fn run(&mut self, until: u64, stop: &StopFlag) -> Result<PerceptionCounters> {
        let until = until.min(self.config.env_steps);
        // Whether the last checkpoint is the segment boundary just crossed (taken before that
        // segment's fresh episodes, so a resumed run starts them exactly as this one did).
        let mut at_boundary = false;
        while self.counters.env_steps < until {
            if stop.is_raised() {
                break;
            }
            let segment = self.counters.env_steps / self.config.segment_steps;
            let chunk = self.collect()?;
            self.learn(&chunk)?;
            at_boundary = self.counters.env_steps / self.config.segment_steps > segment;
            if at_boundary {
                if self.log.run().is_some() {
                    self.checkpoint()?;
                }
                self.new_segment()?;
            }
        }
        if self.log.run().is_some() && self.counters.learner_steps > 0 && !at_boundary {
            self.checkpoint()?;
        }
        self.log.finish();
        Ok(self.counters())
    }

    /// Plays `chunk * frame_skip` control steps, recording a frame per slot every
    /// `frame_skip` of them.
    fn collect(&mut self) -> Result<Chunk> {
        let b = self.slots.len();
        let t = self.config.chunk;
        let mut chunk = Chunk {
            images: Vec::with_capacity(t * b * IMAGE_BYTES),
            poses: Vec::with_capacity(t * b),
            labels: Vec::with_capacity(t * b * CELLS * CHANNELS),
            starts: Vec::with_capacity(t * b),
            scored: Vec::with_capacity(t * b),
        };
        for _ in 0..t {
            {
                let batch = self.env.batch();
                let ego = batch.egocentric_bytes();
                for (i, s) in self.slots.iter_mut().enumerate() {
                    let obs = batch.slot(i);
                    chunk
                        .images
                        .extend_from_slice(&batch.egocentric[i * ego..(i + 1) * ego]);
                    chunk.poses.push(*obs.pose);
                    chunk.labels.extend_from_slice(obs.abstract_state);
                    chunk.starts.push(s.fresh as u8 as f32);
                    chunk.scored.push(s.steps >= self.config.accuracy_after);
                    s.fresh = false;
                }
            }
            for _ in 0..self.net_config.frame_skip {
                self.act()?;
            }
        }
        Ok(chunk)
    }

    /// One control step of every slot.
    fn act(&mut self) -> Result<()> {
        let b = self.slots.len();
        let mut actions = vec![0.0f32; b * ACTIONS];
        for i in 0..b {
            let (first, last) = {
                let batch = self.env.batch();
                (batch.is_first(i), batch.is_last(i))
            };
            if first {
                self.slots[i].planner.reset();
                self.slots[i].steps = 0;
                self.slots[i].fresh = true;
            }
            if last {
                let seed = self.next_seed();
                self.env.env_mut().set_next_seed(i, seed);
                continue;
            }
            if self.env.instructions().is_pending(i) {
                let from_solver = self.rng.random::<f64>() < self.config.solver_share;
                let obs = self.env.batch().slot(i);
                let planned = self.slots[i].planner.plan(&obs);
                let instruction = if from_solver && !self.slots[i].planner.stuck() {
                    planned
                } else {
                    Action::ALL[self.rng.below(Action::COUNT)]
                };
                let (batch, instructions) = self.env.parts();
                let obs = batch.slot(i);
                instructions.issue(i, instruction, &obs);
                let goal = *instructions.goal(i).expect("just issued");
                self.slots[i].controller.begin(&goal, &obs);
            }
            let goal = *self.env.instructions().goal(i).expect("a running instruction");
            let obs = self.env.batch().slot(i);
            let out = &mut actions[i * ACTIONS..(i + 1) * ACTIONS];
            self.slots[i].controller.act(&goal, &obs, out);
            let noise = standard_normal(ACTIONS, &mut self.rng);
            for (a, n) in out.iter_mut().zip(noise) {
                *a = (*a + self.config.action_noise * n).clamp(-1.0, 1.0);
            }
            self.slots[i].steps += 1;
        }
        self.env.step(&actions)?;
        self.counters.env_steps += b as u64;
        self.log.progress(self.counters.env_steps, || {
            format!(
                "{} frames, {} learner steps",
                self.counters.frames, self.counters.learner_steps
            )
        });
        Ok(())
    }

    /// One learner step on `chunk`.
    fn learn(&mut self, chunk: &Chunk) -> Result<()> {
        let b = self.slots.len();
        let t = self.config.chunk;
        let d = &self.device;
        let mut state = self
            .belief
            .take()
            .unwrap_or_else(|| self.net_config.zero_state(b, d));
        // Layers scored by independent binary cross-entropies (wall, target, box); the player
        // layer is one classifier over all cells.
        let mut bce_weight = vec![1.0f32; CHANNELS];
        bce_weight[Channel::Player.index()] = 0.0;
        let bce_weight = Tensor::<3>::from_data(TensorData::new(bce_weight, [1, CHANNELS, 1]), d);
        // Positives weigh `positive_weight` in the rare layers (targets, boxes), 1 for walls.
        let mut positive = vec![self.config.positive_weight; CHANNELS];
        positive[Channel::Wall.index()] = 1.0;
        // The loss reads the logits shifted by ln(weight) in those layers (logit adjustment):
        // a weighted cross-entropy is least where sigmoid(logit) = w p / (w p + 1 - p), so
        // the unshifted logit is the calibrated one, ln(p / (1 - p)), and the estimate's
        // threshold at 0 is the most-likely decision the accuracy targets ask for.
        let shift: Vec<f32> = positive.iter().map(|w| w.ln()).collect();
        let shift = Tensor::<3>::from_data(TensorData::new(shift, [1, CHANNELS, 1]), d);
        let positive = Tensor::<3>::from_data(TensorData::new(positive, [1, CHANNELS, 1]), d);
        let p = Channel::Player.index();
        let mut loss: Option<Tensor<1>> = None;
        let mut estimates = vec![0u8; b * CELLS * CHANNELS];
        for k in 0..t {
            let rows = k * b..(k + 1) * b;
            let keep: Vec<f32> = chunk.starts[rows.clone()].iter().map(|s| 1.0 - s).collect();
            let keep = Tensor::<4>::from_data(TensorData::new(keep, [b, 1, 1, 1]), d);
            state = state.scale(keep);
            let frames = &chunk.images[k * b * IMAGE_BYTES..(k + 1) * b * IMAGE_BYTES];
            let x = images(frames, b, IMAGE_SIZE, IMAGE_SIZE, d)?;
            let poses = &chunk.poses[rows.clone()];
            let hidden: Option<Vec<[bool; CELLS]>> = self.config.occlusion.then(|| {
                (0..b)
                    .map(|i| {
                        if chunk.starts[k * b + i] > 0.0 {
                            self.walls[i] = [false; CELLS];
                        }
                        hidden_by_walls(poses[i], &self.walls[i])
                    })
                    .collect()
            });
            let geometry = self.net_config.geometry(poses, frames, hidden.as_deref(), d);
            let n = mujoban_sim::config::ARENA_SIZE;
            let in_view = geometry
                .features
                .clone()
                .slice([0..b, IN_VIEW..IN_VIEW + 1, 0..n, 0..n])
                .reshape([b, 1, CELLS]);
            let (logits, next) = self.model.step(x, geometry, state);
            state = next;
            let labels = &chunk.labels[k * b * CELLS * CHANNELS..(k + 1) * b * CELLS * CHANNELS];
            // Targets channel-first, [B, CHANNELS, CELLS].
            let mut y = vec![0.0f32; b * CHANNELS * CELLS];
            for i in 0..b {
                for c in 0..CELLS {
                    for ch in 0..CHANNELS {
                        y[(i * CHANNELS + ch) * CELLS + c] = labels[(i * CELLS + c) * CHANNELS + ch] as f32;
                    }
                }
            }
            let y = Tensor::<3>::from_data(TensorData::new(y, [b, CHANNELS, CELLS]), d);
            let l = logits.reshape([b, CHANNELS, CELLS]);
            // Weighted binary cross-entropy, stably: target and box positives weigh `positive_weight`
            // (targets and boxes are 4% of cells), cells in view `view_weight` (unseen cells
            // can only come from the belief's memory, and early on not even from that).
            let z = l.clone() + shift.clone();
            let log1p = z.clone().abs().neg().exp().add_scalar(1.0).log();
            let miss = relu(z.clone().neg()) + log1p.clone(); // -log sigmoid(z)
            let false_alarm = relu(z) + log1p; // -log(1 - sigmoid(z))
            let c = &self.config;
            let bce = miss * y.clone() * positive.clone() + false_alarm * y.clone().neg().add_scalar(1.0);
            let cell_weight = in_view.mul_scalar(c.view_weight - 1.0).add_scalar(1.0);
            let bce = (bce * bce_weight.clone() * cell_weight)
                .sum()
                .div_scalar((b * CELLS) as f32);
            let player = l.clone().slice([0..b, p..p + 1, 0..CELLS]).reshape([b, CELLS]);
            let onehot = y.slice([0..b, p..p + 1, 0..CELLS]).reshape([b, CELLS]);
            let ce = (log_softmax(player, 1) * onehot).sum().neg().div_scalar(b as f32);
            let step_loss = bce + ce;
            loss = Some(match loss {
                Some(total) => total + step_loss,
                None => step_loss,
            });
            // Accuracy on scored frames, before learning from them.
            let values = l.into_data().try_to_vec::<f32>().expect("float logits");
            Decode::Independent.apply(&values, &mut estimates);
            for (walls, est) in self.walls.iter_mut().zip(estimates.chunks(CELLS * CHANNELS)) {
                *walls = walls_of(est);
            }
            for i in 0..b {
                if chunk.scored[k * b + i] {
                    let per = CELLS * CHANNELS;
                    self.window.accuracy.add(
                        &estimates[i * per..(i + 1) * per],
                        &labels[i * per..(i + 1) * per],
                    );
                }
            }
        }
        let loss = loss.expect("chunk is positive").div_scalar(t as f32);
        let grads = GradientsParams::from_grads(loss.backward(), &self.model);
        self.model = self.opt.step(self.config.lr, self.model.clone(), grads);
        self.belief = Some(state.detach());
        self.window.loss += loss.into_data().try_to_vec::<f32>().expect("float loss")[0] as f64;
        self.window.learner += 1;
        self.counters.learner_steps += 1;
        self.counters.frames += (b * t) as u64;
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
        if w.learner > 0 {
            v.insert(Metric::LossPerception, w.loss / w.learner as f64);
        }
        let a = &w.accuracy;
        for (metric, ch) in [
            (Metric::WallAccuracy, Channel::Wall),
            (Metric::TargetAccuracy, Channel::Target),
            (Metric::BoxAccuracy, Channel::Box),
        ] {
            if let Some(x) = a.cell_accuracy(ch) {
                v.insert(metric, x);
            }
        }
        if let Some(x) = a.agent_accuracy() {
            v.insert(Metric::AgentAccuracy, x);
        }
        if let Some(x) = a.exact_rate() {
            v.insert(Metric::ExactState, x);
        }
        *w = Window {
            mark: w.mark,
            ..Window::default()
        };
        self.log.write(&line)?;
        Ok(())
    }

    /// Writes a checkpoint now and the current network to the run's `model/` folder.
    pub fn checkpoint(&mut self) -> Result<()> {
        let Some(run) = self.log.run() else {
            return Err(Error::Config(
                "perception: no run folder to checkpoint into".into(),
            ));
        };
        let c = CheckpointWriter::begin(run, self.counters.learner_steps)?;
        c.module("perception", &self.model)?;
        c.optimizer("perception_opt", &self.opt)?;
        let saved = Saved {
            counters: self.counters(),
            window: self.window.clone(),
            rng: self.rng.state(),
        };
        c.json("perception", &saved)?;
        c.commit(self.config.keep_checkpoints)?;
        self.net().save(&run.root().join("model"))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn accuracy_counts_cells_the_walker_and_exact_states() {
        let mut truth = vec![0u8; CELLS * CHANNELS];
        truth[Channel::Player.index()] = 1;
        truth[5 * CHANNELS + Channel::Wall.index()] = 1;
        let mut a = AccuracyCounts::default();
        a.add(&truth, &truth);
        let mut off = truth.clone();
        off[5 * CHANNELS + Channel::Wall.index()] = 0;
        off[7 * CHANNELS + Channel::Box.index()] = 1;
        a.add(&off, &truth);
        assert_eq!(a.frames, 2);
        assert_eq!(a.exact_rate(), Some(0.5));
        assert_eq!(a.agent_accuracy(), Some(1.0));
        assert_eq!(a.cell_accuracy(Channel::Wall), Some(199.0 / 200.0));
        assert_eq!(a.cell_accuracy(Channel::Box), Some(199.0 / 200.0));
        assert_eq!(a.cell_accuracy(Channel::Target), Some(1.0));
        assert_eq!(AccuracyCounts::default().exact_rate(), None);
    }
}
