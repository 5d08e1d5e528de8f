//! The controller's `cpu` recipe: behaviour cloning from the scripted controller with DAgger,
//! in the physical world with pixels (a teacher-guided start, not the paper's MPO from
//! scratch).
//!
//! `envs` hard levels play at once under the instruction layer. Each slot gets instructions
//! from the oracle solver (with probability `solver_share`, so that the walker meets the
//! states of real solutions, pushes included) or uniformly at random (infeasible moves and
//! stays included). The scripted controller labels every step with its action; an
//! instruction is executed by the teacher with probability beta (falling linearly to 0 over
//! `teacher_decay_steps`), else by the student's mean action plus Gaussian noise.
//!
//! Instructions end by the completion predictor's say on steps where the privileged test
//! holds, or after `hold` further complete steps (drawn per instruction in `0..=hold_max`),
//! so the predictor sees positives beyond the first and learns when to speak, and the
//! controller learns to hold its cell; a predictor that says "complete" too early does not
//! end a training instruction. The completion loss weights each step by
//! `1 + steps the predictor has missed` (AGENT.md section 2).
//!
//! The learner fits windows of `window` steps from the aggregated dataset: mean-squared error
//! to the teacher's action plus the weighted cross-entropy of the completion head, the first
//! `burn_in` steps of a window (from the stored, possibly stale, state) unscored unless an
//! instruction starts before them.
//!
//! With a `[task.mpo]` table the learner is MPO with the asymmetric critic instead
//! ([`super::mpo`]): the rows then also carry the executed action, the critic's privileged
//! inputs and the controller's reward, and the action loss is MPO's; the teacher still labels
//! every step, and the distance of the policy's mean to its labels is logged, not trained.
//!
//! The learner step and its metrics are in `dagger/learn.rs`.
//!
//! Acting and learning alternate by counters only. Every `segment_steps` env steps the run
//! checkpoints (network, optimiser, dataset, generator, counters) and starts fresh episodes
//! in every slot; a run resumed from such a checkpoint continues exactly as the uninterrupted
//! one (physics worlds are not saved: the segment boundary is where none is running).

use super::acting::DEFAULT_COMPLETION_THRESHOLD;
use super::config::{ControllerDaggerConfig, ControllerMpoConfig};
use super::dataset::{Dataset, Outcome, Row};
use super::inputs::{FEATURES, IMAGE_BYTES, downsample, write_features};
use super::mpo::ControllerMpo;
use super::net::{ACTIONS, ControllerModel, ControllerNet, ControllerNetConfig, SlotState, init_model};
use super::privileged::{CRITIC_FEATURES, write_critic_features};
use crate::controller::Controller;
use crate::error::{Error, Result};
use crate::oracle::OraclePlanner;
use crate::planner::Planner;
use crate::scripted::ScriptedController;
use burn::optim::{AdamConfig, ModuleOptimizer};
use burn::prelude::*;
use mujoban_learn::env::train_seed;
use mujoban_learn::nn::standard_normal;
use mujoban_learn::rng::{RngState, SeededRng};
use mujoban_learn::run::{CheckpointWriter, LineMark, RunDir, RunLog, StopFlag};
use mujoban_levels::Action;
use mujoban_render::{PixelConfig, PixelVecEnv};
use mujoban_sim::instruction::{CompletionSource, Instruction, InstructionConfig, InstructionEnv};
use mujoban_sim::{BatchEnv, EnvConfig, VecEnv};
use rand::Rng;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

mod learn;

/// Counters of a run.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct ControllerCounters {
    /// Env steps, summed over slots.
    pub env_steps: u64,
    /// Learner (gradient) steps.
    pub learner_steps: u64,
    /// Episodes started (the seed index of the next one).
    pub episodes: u64,
    /// Instructions issued.
    pub instructions: u64,
    /// Wall time over all sessions, seconds.
    pub wall_s: f64,
}

#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
struct Window {
    student_issued: u64,
    student_completed: u64,
    student_steps: f64,
    tp: u64,
    fp: u64,
    fn_: u64,
    loss_action: f64,
    loss_completion: f64,
    learner: u64,
    /// Sums and counts of the MPO learner's figures, by metric name.
    #[serde(default)]
    learned: BTreeMap<String, (f64, u64)>,
    #[serde(flatten)]
    mark: LineMark,
}

#[derive(Serialize, Deserialize)]
struct Saved {
    counters: ControllerCounters,
    window: Window,
    rng: RngState,
}

/// Values per dataset row of the critic's inputs: 0 without an MPO learner.
fn critic_len(mpo: &Option<ControllerMpo>) -> usize {
    if mpo.is_some() { CRITIC_FEATURES } else { 0 }
}

fn count_prediction(w: &mut Window, said: bool, label: bool) {
    match (said, label) {
        (true, true) => w.tp += 1,
        (true, false) => w.fp += 1,
        (false, true) => w.fn_ += 1,
        (false, false) => {}
    }
}

/// One actor slot's modules and instruction state.
struct Slot {
    teacher: ScriptedController,
    planner: OraclePlanner,
    state: SlotState,
    teacher_drives: bool,
    hold: u32,
    missed: u32,
    steps: u32,
}

/// The controller's DAgger trainer.
pub struct ControllerDagger {
    config: ControllerDaggerConfig,
    net_config: ControllerNetConfig,
    device: Device,
    model: ControllerModel,
    opt: ModuleOptimizer,
    dataset: Dataset,
    rng: SeededRng,
    env: InstructionEnv<PixelVecEnv>,
    slots: Vec<Slot>,
    counters: ControllerCounters,
    window: Window,
    log: RunLog,
    mpo: Option<ControllerMpo>,
    /// Per slot: a row with an action was pushed this step (its outcome follows the step).
    acted: Vec<bool>,
}

impl ControllerDagger {
    /// A new run (in `run`, if given: it must hold no checkpoint yet); with `mpo` the learner
    /// is MPO with the asymmetric critic instead of imitation.
    pub fn new(
        config: ControllerDaggerConfig,
        net_config: ControllerNetConfig,
        mpo: Option<ControllerMpoConfig>,
        run: Option<RunDir>,
    ) -> Result<ControllerDagger> {
        config.validate()?;
        net_config.validate()?;
        let log = RunLog::start(run, config.env_steps, config.progress)?;
        let device = Device::flex().autodiff();
        let mut model = init_model(&net_config, &device, config.seed)?;
        if let Some(dir) = &config.init {
            mujoban_learn::run::ensure_shape(dir, &net_config, "dagger.init")?;
            model = mujoban_learn::run::load_weights(dir, model)?;
        }
        let mpo = match mpo {
            Some(m) => Some(ControllerMpo::new(
                m,
                config.explore_std,
                &model,
                config.seed,
                &device,
            )?),
            None => None,
        };
        let critic_len = critic_len(&mpo);
        let env_config = EnvConfig {
            time_limit: config.time_limit,
            ..EnvConfig::default()
        };
        let vec = VecEnv::new(env_config, config.envs)?;
        let pixels = PixelVecEnv::new(vec, &PixelConfig::default())?;
        if pixels.batch().egocentric_bytes() != 4 * IMAGE_BYTES {
            return Err(Error::Config(
                "the controller reads 64x64 egocentric renders".into(),
            ));
        }
        let env = InstructionEnv::new(
            pixels,
            InstructionConfig {
                completion: CompletionSource::External,
                ..InstructionConfig::default()
            },
        );
        let slots = (0..config.envs)
            .map(|_| Slot {
                teacher: ScriptedController::new(config.teacher),
                planner: OraclePlanner::default(),
                state: vec![0.0; 2 * net_config.lstm_hidden],
                teacher_drives: true,
                hold: 0,
                missed: 0,
                steps: 0,
            })
            .collect();
        let mut t = ControllerDagger {
            dataset: Dataset::new(
                config.envs,
                config.dataset_capacity,
                2 * net_config.lstm_hidden,
                critic_len,
            ),
            acted: vec![false; config.envs],
            mpo,
            rng: SeededRng::new(config.seed ^ 0xc0_471e),
            env,
            slots,
            counters: ControllerCounters::default(),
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
        config: ControllerDaggerConfig,
        net_config: ControllerNetConfig,
        mpo: Option<ControllerMpoConfig>,
        run: RunDir,
    ) -> Result<ControllerDagger> {
        let r = RunLog::latest_checkpoint(&run)?;
        let mut t = ControllerDagger::new(config, net_config, mpo, None)?;
        t.model = r.module("controller", t.model.clone())?;
        t.opt = r.optimizer("controller_opt", AdamConfig::new().init())?;
        if let Some(m) = &mut t.mpo {
            m.load(&r)?;
        }
        let path = r.path("dataset.bin");
        let file =
            std::fs::File::open(&path).map_err(|e| Error::Model(format!("{}: {e}", path.display())))?;
        t.dataset = Dataset::load(&mut std::io::BufReader::new(file))
            .map_err(|e| Error::Model(format!("{}: {e}", path.display())))?;
        let saved: Saved = r.json("controller")?;
        t.counters = saved.counters;
        t.window = saved.window;
        t.rng = SeededRng::from_state(saved.rng);
        t.log.resume(run, &r, t.counters.wall_s, t.counters.env_steps)?;
        t.new_segment()?;
        Ok(t)
    }

    /// The counters so far.
    pub fn counters(&self) -> ControllerCounters {
        ControllerCounters {
            wall_s: self.wall(),
            ..self.counters
        }
    }

    /// The current network, for acting.
    pub fn net(&self) -> ControllerNet {
        ControllerNet::new(self.net_config.clone(), &self.model)
    }

    /// The dataset so far.
    pub fn dataset(&self) -> &Dataset {
        &self.dataset
    }

    fn wall(&self) -> f64 {
        self.log.wall()
    }

    fn next_seed(&mut self) -> u64 {
        let s = train_seed(self.config.seed, self.counters.episodes);
        self.counters.episodes += 1;
        s
    }

    /// Fresh episodes in every slot.
    fn new_segment(&mut self) -> Result<()> {
        self.dataset.cut_all();
        let seeds: Vec<u64> = (0..self.slots.len()).map(|_| self.next_seed()).collect();
        self.env.reset_with_seeds(&seeds)?;
        for s in &mut self.slots {
            s.planner.reset();
        }
        Ok(())
    }

    /// Runs until `until` env steps (at most the budget) or until `stop` is raised; with a
    /// run folder it checkpoints at every segment boundary, when stopped and at the end.
    pub fn run(&mut self, until: u64, stop: &StopFlag) -> Result<ControllerCounters> {
        let until = until.min(self.config.env_steps);
        while self.counters.env_steps < until {
            if stop.is_raised() {
                break;
            }
            let segment = self.counters.env_steps / self.config.segment_steps;
            self.turn()?;
            if self.counters.env_steps / self.config.segment_steps > segment {
                if self.log.run().is_some() {
                    self.checkpoint()?;
                }
                self.new_segment()?;
            }
        }
        if self.log.run().is_some() && !self.counters.env_steps.is_multiple_of(self.config.segment_steps) {
            self.checkpoint()?;
        }
        self.log.finish();
        Ok(self.counters())
    }

    fn turn(&mut self) -> Result<()> {
        let c = &self.config;
        let scored = (c.window - c.burn_in) as u64 * c.batch_windows as u64;
        let may_learn = self.dataset.len() >= c.min_dataset.max(1)
            && self.dataset.windows(c.window) > 0
            && ((self.counters.learner_steps + 1) * scored) as f64
                <= c.samples_per_insert * self.dataset.inserted() as f64;
        if may_learn { self.learn() } else { self.act() }
    }

    /// Picks a training instruction for slot `i`.
    fn instruction(&mut self, i: usize) -> Instruction {
        let from_solver = self.rng.random::<f64>() < self.config.solver_share;
        let obs = self.env.batch().slot(i);
        let planned = self.slots[i].planner.plan(&obs);
        if from_solver && !self.slots[i].planner.stuck() {
            planned
        } else {
            Action::ALL[self.rng.below(Action::COUNT)]
        }
    }

    fn act(&mut self) -> Result<()> {
        let b = self.slots.len();
        let net = self.net();
        let beta = self.config.teacher_share(self.counters.env_steps);
        let mut small = vec![0u8; b * IMAGE_BYTES];
        {
            let batch = self.env.batch();
            let ego = batch.egocentric_bytes();
            for i in 0..b {
                downsample(
                    &batch.egocentric[i * ego..(i + 1) * ego],
                    &mut small[i * IMAGE_BYTES..(i + 1) * IMAGE_BYTES],
                );
            }
        }
        let mut actions = vec![0.0f32; b * ACTIONS];
        // Phase A: slots continuing an instruction: the completion predictor's say and,
        // unless the instruction ends, this step's action.
        let continuing: Vec<usize> = (0..b)
            .filter(|&i| {
                let batch = self.env.batch();
                !batch.is_first(i) && !batch.is_last(i) && self.env.instructions().goal(i).is_some()
            })
            .collect();
        let mut completed_now = vec![false; b];
        if !continuing.is_empty() {
            let mut features = vec![0.0f32; continuing.len() * FEATURES];
            let c = self.critic_len();
            let mut critic = vec![0.0f32; continuing.len() * c];
            let mut imgs = Vec::with_capacity(continuing.len() * IMAGE_BYTES);
            let before: Vec<SlotState> = continuing.iter().map(|&i| self.slots[i].state.clone()).collect();
            for (k, &i) in continuing.iter().enumerate() {
                let goal = *self.env.instructions().goal(i).expect("filtered");
                let obs = self.env.batch().slot(i);
                let f = &mut features[k * FEATURES..(k + 1) * FEATURES];
                write_features(&goal, &obs, false, self.slots[i].steps, f);
                self.write_critic(&goal, &obs, f, &mut critic, k);
                imgs.extend_from_slice(&small[i * IMAGE_BYTES..(i + 1) * IMAGE_BYTES]);
            }
            let mut states: Vec<SlotState> = before.clone();
            let mut refs: Vec<&mut SlotState> = states.iter_mut().collect();
            let out = net.step(&imgs, &features, &mut refs)?;
            for (k, &i) in continuing.iter().enumerate() {
                let label = self.env.instructions().outputs().completed_label[i] != 0;
                let said = out[k].completion > DEFAULT_COMPLETION_THRESHOLD;
                count_prediction(&mut self.window, said, label);
                let s = &mut self.slots[i];
                let weight = 1.0 + s.missed as f32;
                if label && !said {
                    s.missed += 1;
                }
                let ends = label && (said || s.hold == 0);
                if label && !ends {
                    s.hold -= 1;
                }
                let mut row = Row {
                    image: &imgs[k * IMAGE_BYTES..(k + 1) * IMAGE_BYTES],
                    features: &features[k * FEATURES..(k + 1) * FEATURES],
                    state: &before[k],
                    action: [0.0; ACTIONS],
                    act: !ends,
                    label,
                    weight,
                    start: false,
                    executed: [0.0; ACTIONS],
                    critic: &critic[k * c..(k + 1) * c],
                };
                if ends {
                    if !s.teacher_drives {
                        self.window.student_completed += 1;
                        self.window.student_steps += s.steps as f64;
                    }
                    self.dataset.push(i, &row);
                    let (batch, instructions) = self.env.parts();
                    instructions.report_completion(i, true, &batch.slot(i));
                    completed_now[i] = true;
                    continue;
                }
                self.drive(i, &mut row, &states[k], out[k].mean, &mut actions);
            }
        }
        // Phase B: slots waiting for an instruction get one.
        let pending: Vec<usize> = (0..b)
            .filter(|&i| !self.env.batch().is_last(i) && self.env.instructions().is_pending(i))
            .collect();
        if !pending.is_empty() {
            let mut features = vec![0.0f32; pending.len() * FEATURES];
            let mut critic = vec![0.0f32; pending.len() * self.critic_len()];
            let mut imgs = Vec::with_capacity(pending.len() * IMAGE_BYTES);
            for (k, &i) in pending.iter().enumerate() {
                if self.env.batch().is_first(i) {
                    self.slots[i].planner.reset();
                }
                let instruction = self.instruction(i);
                let (batch, instructions) = self.env.parts();
                let obs = batch.slot(i);
                instructions.issue(i, instruction, &obs);
                let goal = *instructions.goal(i).expect("just issued");
                let hold = self.rng.random_range(0..=self.config.hold_max);
                let teacher_drives = self.rng.random::<f64>() < beta;
                let s = &mut self.slots[i];
                s.teacher.begin(&goal, &obs);
                s.state.fill(0.0);
                s.hold = hold;
                s.missed = 0;
                s.steps = 0;
                s.teacher_drives = teacher_drives;
                if !teacher_drives {
                    self.window.student_issued += 1;
                }
                self.counters.instructions += 1;
                let f = &mut features[k * FEATURES..(k + 1) * FEATURES];
                write_features(&goal, &obs, completed_now[i], 0, f);
                let obs = self.env.batch().slot(i);
                self.write_critic(&goal, &obs, f, &mut critic, k);
                imgs.extend_from_slice(&small[i * IMAGE_BYTES..(i + 1) * IMAGE_BYTES]);
            }
            let mut states: Vec<SlotState> = pending.iter().map(|&i| self.slots[i].state.clone()).collect();
            let zero = states[0].clone();
            let mut refs: Vec<&mut SlotState> = states.iter_mut().collect();
            let out = net.step(&imgs, &features, &mut refs)?;
            for (k, &i) in pending.iter().enumerate() {
                let goal = *self.env.instructions().goal(i).expect("issued");
                let obs = self.env.batch().slot(i);
                let label = goal.is_complete(&obs);
                let c = self.critic_len();
                let mut row = Row {
                    image: &imgs[k * IMAGE_BYTES..(k + 1) * IMAGE_BYTES],
                    features: &features[k * FEATURES..(k + 1) * FEATURES],
                    state: &zero,
                    action: [0.0; ACTIONS],
                    act: true,
                    label,
                    weight: 1.0,
                    start: true,
                    executed: [0.0; ACTIONS],
                    critic: &critic[k * c..(k + 1) * c],
                };
                count_prediction(
                    &mut self.window,
                    out[k].completion > DEFAULT_COMPLETION_THRESHOLD,
                    label,
                );
                self.drive(i, &mut row, &states[k], out[k].mean, &mut actions);
            }
        }
        // Slots whose episode just ended reset on this step: name their next episode's seed.
        for i in 0..b {
            if self.env.batch().is_last(i) {
                let seed = self.next_seed();
                self.env.env_mut().set_next_seed(i, seed);
            }
        }
        self.env.step(&actions)?;
        self.record_outcomes();
        self.counters.env_steps += b as u64;
        self.log.progress(self.counters.env_steps, || {
            format!(
                "{} rows, {} learner steps",
                self.dataset.inserted(),
                self.counters.learner_steps
            )
        });
        Ok(())
    }

    /// One acting step of slot `i` under its running instruction: the teacher labels `row`,
    /// the slot takes the network's next `state`, the executed action goes into `actions`
    /// (the teacher's, or the student's `mean` plus noise) and the row into the dataset.
    fn drive(
        &mut self,
        i: usize,
        row: &mut Row,
        state: &SlotState,
        mean: [f32; ACTIONS],
        actions: &mut [f32],
    ) {
        let goal = *self.env.instructions().goal(i).expect("a running instruction");
        let obs = self.env.batch().slot(i);
        let s = &mut self.slots[i];
        s.teacher.act(&goal, &obs, &mut row.action);
        s.state = state.clone();
        s.steps += 1;
        let executed = if s.teacher_drives { None } else { Some(mean) };
        let out = &mut actions[i * ACTIONS..(i + 1) * ACTIONS];
        self.executed(executed, &row.action, out);
        row.executed.copy_from_slice(out);
        self.dataset.push(i, row);
        self.acted[i] = true;
    }

    /// Values per row of the critic's inputs (0 without an MPO learner).
    fn critic_len(&self) -> usize {
        critic_len(&self.mpo)
    }

    /// Writes the critic's inputs of the `k`-th row of a phase into `critic` (nothing without
    /// an MPO learner).
    fn write_critic(
        &self,
        goal: &mujoban_sim::instruction::Goal,
        obs: &mujoban_sim::ObsView,
        features: &[f32],
        critic: &mut [f32],
        k: usize,
    ) {
        let c = self.critic_len();
        if c > 0 {
            write_critic_features(goal, obs, features, &mut critic[k * c..(k + 1) * c]);
        }
    }

    /// After the env step: the outcome of every row that took an action on it. The
    /// controller's episode ends where the privileged test first holds (the instruction's
    /// reward includes the +4), where the instruction timed out, or where the level was
    /// solved; an episode cut by its time limit leaves the row without a next one.
    fn record_outcomes(&mut self) {
        for i in 0..self.acted.len() {
            if !std::mem::take(&mut self.acted[i]) {
                continue;
            }
            let out = self.env.instructions().outputs();
            let label = out.completed_label[i] != 0;
            let ended = out.ended[i] != 0;
            let terminal = label || (ended && out.discount[i] == 0.0);
            self.dataset.set_outcome(
                i,
                Outcome {
                    reward: out.reward[i],
                    terminal,
                    cut: ended && !terminal,
                },
            );
        }
    }

    /// Writes the executed action: the teacher's (`student` is `None`) or the student's mean
    /// plus exploration noise.
    fn executed(&mut self, student: Option<[f32; ACTIONS]>, teacher: &[f32; ACTIONS], out: &mut [f32]) {
        match student {
            None => out.copy_from_slice(teacher),
            Some(mean) => {
                let noise = standard_normal(ACTIONS, &mut self.rng);
                for j in 0..ACTIONS {
                    out[j] = (mean[j] + self.config.explore_std * noise[j]).clamp(-1.0, 1.0);
                }
            }
        }
    }

    /// Writes a checkpoint now and the current network to the run's `model/` folder.
    pub fn checkpoint(&mut self) -> Result<()> {
        let Some(run) = self.log.run() else {
            return Err(Error::Config(
                "controller dagger: no run folder to checkpoint into".into(),
            ));
        };
        let c = CheckpointWriter::begin(run, self.counters.learner_steps)?;
        c.module("controller", &self.model)?;
        c.optimizer("controller_opt", &self.opt)?;
        if let Some(m) = &self.mpo {
            m.save(&c)?;
        }
        let mut bytes = Vec::new();
        self.dataset
            .save(&mut bytes)
            .map_err(|e| Error::Model(format!("dataset: {e}")))?;
        c.bytes("dataset.bin", &bytes)?;
        let saved = Saved {
            counters: self.counters(),
            window: self.window.clone(),
            rng: self.rng.state(),
        };
        c.json("controller", &saved)?;
        c.commit(self.config.keep_checkpoints)?;
        self.net().save(&run.root().join("model"))?;
        Ok(())
    }
}
