//! Stage 1 of the planner's `cpu` recipe: behaviour cloning from the solver with DAgger, in
//! the abstract game on generated levels (a teacher-guided start, not the paper's MPO from
//! scratch).
//!
//! Actors play `envs` levels at once. On every visited position the [`Teacher`] gives its
//! label; the position and label go into the aggregated [`Dataset`], and the action executed is
//! the teacher's with probability beta (decaying linearly from `teacher_start` to 0 over
//! `teacher_decay_steps` env steps), otherwise the student's move as its `student` rule reads
//! it (the raw argmax, or e.g. the `safe` rule, which remembers the episode's
//! positions), or with probability `explore` a random move. An episode ends when the level is
//! solved, at `max_steps`, or when the teacher finds the position unsolvable (a deadlock). The
//! learner minimises the cross-entropy of the DRC's policy against the labels on uniform
//! samples of the dataset, `samples_per_insert` samples per inserted label. A network with a
//! dead head (`drc.dead_head`) also learns, per move, whether the move leads to a dead
//! position, from the same questions' answers (`dead_weight` x a binary cross-entropy over the
//! moves whose fate the teacher knows). A run may start from a trained model folder (`init`),
//! e.g. to give the shipped planner a dead head or to widen it.
//!
//! The loop is single-threaded and decides between acting and learning from counters only,
//! so a run is a function of its seed; a checkpoint holds the network, the optimiser, the
//! dataset, the generator, the envs and the counters, so a resumed run continues bit for bit.

mod config;
mod dead;
mod slot;

use super::dead_counts::DeadCounts;
pub use config::DaggerConfig;
use dead::dead_loss;
use slot::Slot;

use super::dataset::Dataset;
use super::net::{Greedy, PlannerNet, choose};
use super::play::play_greedy;
use super::symmetry::Symmetry;
use super::teacher::{Label, Teacher};
use super::visits::Visits;
use crate::env::{eval_seed, train_seed};
use crate::error::{Error, Result};
use crate::nn::input::abstract_states;
use crate::nn::{Drc, DrcConfig};
use crate::rng::{RngState, SeededRng};
use crate::run::{
    CheckpointSchedule, CheckpointWriter, LineMark, Metric, MetricsLine, RunDir, RunLog, StopFlag,
    TrainingLoop, drive,
};
use crate::train::nets::seeded_init;
use burn::module::Module;
use burn::optim::{AdamConfig, GradientsParams, ModuleOptimizer};
use burn::prelude::*;
use burn::tensor::activation::log_softmax;
use mujoban_levels::encoding::CHANNELS;
use mujoban_levels::solver::Solver;
use mujoban_levels::{Action, Difficulty, Level, SokobanEnv, SokobanEnvConfig};
use rand::Rng;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

/// Counters of a DAgger run.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct DaggerCounters {
    /// Env (planner) steps taken.
    pub env_steps: u64,
    /// Learner (gradient) steps taken.
    pub learner_steps: u64,
    /// Episodes started (the seed index of the next one).
    pub episodes: u64,
    /// Teacher questions asked (labels and deadlock checks).
    pub labels: u64,
    /// Wall time of the run, seconds, over all sessions.
    pub wall_s: f64,
}

#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
struct Window {
    episodes: u64,
    solved: u64,
    deadlocked: u64,
    lengths: f64,
    loss: f64,
    agreement: f64,
    learner: u64,
    #[serde(default)]
    loss_dead: f64,
    #[serde(default)]
    dead: DeadCounts,
    #[serde(flatten)]
    mark: LineMark,
}

#[derive(Serialize, Deserialize)]
struct Saved {
    counters: DaggerCounters,
    window: Window,
    rng: RngState,
    slots: Vec<Slot>,
}

/// The result of a greedy evaluation.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct GreedyEval {
    /// Levels played.
    pub levels: usize,
    /// Share solved.
    pub solved: f64,
    /// Mean steps of the solved ones.
    pub mean_steps_solved: f64,
    /// Mean steps of all attempts.
    pub mean_steps: f64,
    /// Mean undiscounted return (`RewardConfig::default()`).
    pub mean_return: f64,
}

/// Greedy evaluation of `net` on `levels` held-out generated levels of `difficulty`
/// (evaluation seeds `eval_seed(0..levels)`).
pub fn evaluate_greedy(
    net: &PlannerNet,
    difficulty: Difficulty,
    levels: usize,
    max_steps: u32,
    greedy: Greedy,
) -> Result<GreedyEval> {
    let set: Vec<Level> = (0..levels as u64)
        .map(|i| mujoban_levels::generate(difficulty, eval_seed(i)))
        .collect::<std::result::Result<_, _>>()
        .map_err(|e| Error::Env(e.to_string()))?;
    let results = play_greedy(net, &set, max_steps, 256, greedy)?;
    let solved: Vec<_> = results.iter().filter(|r| r.solved).collect();
    Ok(GreedyEval {
        levels,
        solved: solved.len() as f64 / levels.max(1) as f64,
        mean_steps_solved: solved.iter().map(|r| r.steps as f64).sum::<f64>() / solved.len().max(1) as f64
            + 0.0,
        mean_steps: results.iter().map(|r| r.steps as f64).sum::<f64>() / levels.max(1) as f64,
        mean_return: results.iter().map(|r| r.reward as f64).sum::<f64>() / levels.max(1) as f64,
    })
}

/// The DAgger trainer: network, optimiser, dataset, actors and the run folder.
pub struct DaggerTrainer {
    config: DaggerConfig,
    net_config: DrcConfig,
    device: Device,
    model: Drc,
    opt: ModuleOptimizer,
    teacher: Teacher,
    dataset: Dataset,
    rng: SeededRng,
    envs: Vec<SokobanEnv>,
    solvers: Vec<Solver>,
    /// Per slot, the positions of its episode so far with their entry counts (kept only for
    /// a student rule that remembers them).
    visits: Vec<Visits>,
    counters: DaggerCounters,
    window: Window,
    log: RunLog,
    schedule: CheckpointSchedule,
}

impl DaggerTrainer {
    /// A new run (in `run`, if given: it must hold no checkpoint yet).
    pub fn new(config: DaggerConfig, net_config: DrcConfig, run: Option<RunDir>) -> Result<DaggerTrainer> {
        config.validate()?;
        net_config.validate()?;
        if net_config.input_channels != CHANNELS || net_config.actions != Action::COUNT {
            return Err(Error::Config {
                field: "net",
                value: format!(
                    "{} channels, {} actions",
                    net_config.input_channels, net_config.actions
                ),
                reason: "the planner reads the 4-channel abstract state and emits the 5 actions",
            });
        }
        if config.augment && net_config.grid[0] != net_config.grid[1] {
            return Err(Error::Config {
                field: "dagger.augment",
                value: format!("grid {:?}", net_config.grid),
                reason: "the grid's symmetries need a square grid",
            });
        }
        let log = RunLog::start(run, config.env_steps, config.progress)?;
        let device = Device::flex().autodiff();
        let model = seeded_init(
            &device,
            config.seed,
            || match &config.init {
                None => net_config.init(&device),
                Some(dir) => start_from(dir, &net_config, &device),
            },
            |m, touch| m.visit(touch),
        )?;
        let [h, w] = net_config.grid;
        let placeholder = SokobanEnv::new(
            mujoban_levels::LevelSource::Fixed(std::sync::Arc::new(
                mujoban_levels::generate(Difficulty::Easy, 0)
                    .and_then(|l| Ok(l.padded(w, h)?))
                    .map_err(|e| Error::Env(e.to_string()))?,
            )),
            SokobanEnvConfig {
                max_steps: None,
                ..SokobanEnvConfig::default()
            },
        )
        .map_err(|e| Error::Env(e.to_string()))?;
        let mut t = DaggerTrainer {
            dataset: Dataset::new(h * w * CHANNELS, config.dataset_capacity)?,
            teacher: Teacher::new(config.teacher_nodes),
            rng: SeededRng::new(config.seed ^ 0x00da_66e5),
            solvers: Vec::new(),
            visits: vec![Visits::new(); config.envs],
            envs: vec![placeholder; config.envs],
            counters: DaggerCounters::default(),
            window: Window::default(),
            log,
            schedule: CheckpointSchedule::every_minutes(config.checkpoint_minutes),
            opt: AdamConfig::new().init(),
            model,
            device,
            net_config,
            config,
        };
        for slot in 0..t.envs.len() {
            t.reset_slot(slot)?;
        }
        t.solvers = t.envs.iter().map(|e| Solver::new(e.grid())).collect();
        Ok(t)
    }

    /// Continues the run saved in `run` from its latest checkpoint.
    pub fn resume(config: DaggerConfig, net_config: DrcConfig, run: RunDir) -> Result<DaggerTrainer> {
        let r = RunLog::latest_checkpoint(&run)?;
        let mut t = DaggerTrainer::new(config, net_config, None)?;
        t.model = r.module("planner", t.model.clone())?;
        t.opt = r.optimizer("planner_opt", AdamConfig::new().init())?;
        let path = r.path("dataset.bin");
        let file = std::fs::File::open(&path).map_err(|source| Error::Io { path, source })?;
        t.dataset = Dataset::load(&mut std::io::BufReader::new(file))?;
        let saved: Saved = r.json("dagger")?;
        if saved.slots.len() != t.envs.len() {
            return Err(Error::Checkpoint {
                what: "dagger envs".into(),
                reason: format!("{} saved, {} configured", saved.slots.len(), t.envs.len()),
            });
        }
        for (i, s) in saved.slots.iter().enumerate() {
            let level: Level = s.level.parse().map_err(|e| Error::Checkpoint {
                what: format!("dagger env {i}"),
                reason: format!("{e}"),
            })?;
            t.start(i, &level, s.steps);
            if t.remembers() {
                t.visits[i] = s.visits();
            }
        }
        t.counters = saved.counters;
        t.window = saved.window;
        t.rng = SeededRng::from_state(saved.rng);
        t.log.resume(run, &r, t.counters.wall_s, t.counters.env_steps)?;
        Ok(t)
    }

    /// The counters so far.
    pub fn counters(&self) -> DaggerCounters {
        DaggerCounters {
            wall_s: self.wall(),
            ..self.counters
        }
    }

    /// The current network, for acting.
    pub fn net(&self) -> PlannerNet {
        PlannerNet::new(self.net_config.clone(), &self.model)
    }

    fn wall(&self) -> f64 {
        self.log.wall()
    }

    /// Whether the student's rule reads the episode's positions.
    fn remembers(&self) -> bool {
        self.config.student.remembers()
    }

    /// Puts `level` in `slot` at `steps` steps taken, with its position the first seen.
    fn start(&mut self, slot: usize, level: &Level, steps: u32) {
        let env = &mut self.envs[slot];
        env.reset_to(level);
        for _ in 0..steps {
            // `SokobanEnv` counts its own steps; stays restore the count and move nothing.
            env.step(Action::Stay);
        }
        self.visits[slot].clear();
        if self.remembers() {
            self.visits[slot].enter(*self.envs[slot].state());
        }
        if self.solvers.len() == self.envs.len() {
            self.solvers[slot] = Solver::new(self.envs[slot].grid());
        }
    }

    fn reset_slot(&mut self, slot: usize) -> Result<()> {
        let [h, w] = self.net_config.grid;
        let seed = train_seed(self.config.seed, self.counters.episodes);
        self.counters.episodes += 1;
        let level = mujoban_levels::generate(self.config.difficulty, seed)
            .and_then(|l| Ok(l.padded(w, h)?))
            .map_err(|e| Error::Env(e.to_string()))?;
        self.start(slot, &level, 0);
        Ok(())
    }

    /// Runs until `until` env steps (at most the budget) or until `stop` is raised (then
    /// checkpoints).
    pub fn run(&mut self, until: u64, stop: &StopFlag) -> Result<DaggerCounters> {
        drive(self, until.min(self.config.env_steps), stop)?;
        self.log.finish();
        Ok(self.counters())
    }

    /// A learner step while the dataset is big enough and the learner is behind
    /// `samples_per_insert`, else an actor step.
    fn turn(&mut self) -> Result<()> {
        let may_learn = self.dataset.len() >= self.config.min_dataset.max(1)
            && ((self.counters.learner_steps + 1) * self.config.batch_size as u64) as f64
                <= self.config.samples_per_insert * self.dataset.inserted() as f64;
        if may_learn { self.learn() } else { self.act() }
    }

    fn act(&mut self) -> Result<()> {
        let b = self.envs.len();
        let [h, w] = self.net_config.grid;
        let cells = h * w * CHANNELS;
        let mut obs = vec![0u8; b * cells];
        for (env, row) in self.envs.iter().zip(obs.chunks_mut(cells)) {
            env.write_observation(row);
        }
        let teacher = &self.teacher;
        let labels: Vec<Label> = self
            .envs
            .par_iter()
            .zip(&self.solvers)
            .map(|(env, solver)| teacher.label(solver, env.state()))
            .collect();
        self.counters.labels += b as u64;
        let student = self.student(&obs)?;
        let beta = self.config.teacher_share(self.counters.env_steps);
        for slot in 0..b {
            let label = labels[slot];
            if label == Label::Unsolvable {
                self.window.episodes += 1;
                self.window.deadlocked += 1;
                self.window.lengths += self.envs[slot].steps() as f64;
                self.reset_slot(slot)?;
                continue;
            }
            let u: f64 = self.rng.random();
            let action = match label {
                Label::Actions(p, _) if u < beta => {
                    let mut x: f32 = self.rng.random();
                    let mut pick = label.best().expect("a label with actions");
                    for (a, &pa) in Action::ALL.iter().zip(&p) {
                        if pa > 0.0 && x < pa {
                            pick = *a;
                            break;
                        }
                        x -= pa;
                    }
                    pick
                }
                _ if u < beta + (1.0 - beta) * self.config.explore => Action::ALL[self.rng.below(4)],
                _ => student[slot],
            };
            if let Label::Actions(p, deadlocks) = label {
                self.dataset
                    .push(&obs[slot * cells..(slot + 1) * cells], p, deadlocks)?;
            }
            let step = self.envs[slot].step(action);
            if self.remembers() {
                self.visits[slot].enter(*self.envs[slot].state());
            }
            self.counters.env_steps += 1;
            if step.solved || self.envs[slot].steps() >= self.config.max_steps {
                self.window.episodes += 1;
                self.window.solved += step.solved as u64;
                self.window.lengths += self.envs[slot].steps() as f64;
                self.reset_slot(slot)?;
            }
        }
        self.log.progress(self.counters.env_steps, || {
            format!(
                "{} labels, {} learner steps",
                self.dataset.inserted(),
                self.counters.learner_steps
            )
        });
        Ok(())
    }

    /// The student's move in each slot, read by the `student` rule from its outputs on `obs`.
    fn student(&self, obs: &[u8]) -> Result<Vec<Action>> {
        let b = self.envs.len();
        if self.config.student == Greedy::Any {
            return self.net().greedy(obs, b);
        }
        let (logits, dead) = self.net().heads(obs, b)?;
        let n = Action::COUNT;
        Ok((0..b)
            .map(|i| {
                let dead = dead.as_ref().map(|d| &d[i * n..(i + 1) * n]);
                let env = &self.envs[i];
                choose(
                    &logits[i * n..(i + 1) * n],
                    dead,
                    env.grid(),
                    env.state(),
                    self.config.student,
                    &self.visits[i],
                )
            })
            .collect())
    }

    fn learn(&mut self) -> Result<()> {
        let n = self.config.batch_size;
        let [h, w] = self.net_config.grid;
        let (mut states, mut targets, mut deadlocks) = (
            Vec::with_capacity(n * h * w * CHANNELS),
            Vec::with_capacity(n * 5),
            Vec::with_capacity(n),
        );
        self.dataset
            .sample(&mut self.rng, n, &mut states, &mut targets, &mut deadlocks);
        if self.config.augment {
            let cells = h * w * CHANNELS;
            let mut image = vec![0u8; cells];
            for ((state, target), dead) in states
                .chunks_mut(cells)
                .zip(targets.chunks_mut(Action::COUNT))
                .zip(deadlocks.iter_mut())
            {
                let s = Symmetry::nth(self.rng.below(Symmetry::ALL.len()));
                s.state(h, state, &mut image);
                state.copy_from_slice(&image);
                target.copy_from_slice(&s.distribution(target));
                *dead = s.deadlocks(*dead);
            }
        }
        let x = abstract_states(&states, n, h, w, &self.device)?;
        let t = Tensor::<2>::from_data(TensorData::new(targets.clone(), [n, Action::COUNT]), &self.device);
        let out = self.model.forward(x);
        let logits = out.logits;
        let logp = log_softmax(logits.clone(), 1);
        let imitation = (t * logp).sum_dim(1).mean().neg();
        let mut loss = imitation.clone();
        let mut dead_logits = None;
        if let Some(dead) = out.dead {
            let bce = dead_loss(dead.clone(), &deadlocks, &self.device);
            let value: f32 = bce.clone().into_scalar();
            self.window.loss_dead += value as f64;
            loss = loss + bce * self.config.dead_weight;
            dead_logits = Some(dead);
        }
        let grads = loss.backward();
        let grads = GradientsParams::from_grads(grads, &self.model);
        let lr = self.config.learning_rate(self.counters.env_steps);
        self.model = self.opt.step(lr, self.model.clone(), grads);
        let loss = imitation.into_data().try_to_vec::<f32>().expect("float loss")[0] as f64;
        let logits = logits.into_data().try_to_vec::<f32>().expect("float logits");
        if let Some(dead) = dead_logits {
            let dead = dead.into_data().try_to_vec::<f32>().expect("float logits");
            self.window.dead.add(&dead, &deadlocks);
        }
        let agree = logits
            .chunks(Action::COUNT)
            .zip(targets.chunks(Action::COUNT))
            .filter(|(l, t)| t[super::net::argmax(l).index()] > 0.0)
            .count();
        self.window.loss += loss;
        self.window.agreement += agree as f64 / n as f64;
        self.window.learner += 1;
        self.counters.learner_steps += 1;
        if self.counters.learner_steps.is_multiple_of(self.config.eval_every) {
            self.eval_and_log()?;
        } else if self.counters.learner_steps.is_multiple_of(self.config.log_every) {
            self.log(None)?;
        }
        Ok(())
    }

    /// Evaluates the greedy policy on the held-out levels and writes a metrics line with it.
    pub fn eval_and_log(&mut self) -> Result<GreedyEval> {
        // The raw policy (argmax of all five logits), what the learner is shaping.
        let e = evaluate_greedy(
            &self.net(),
            self.config.difficulty,
            self.config.eval_levels,
            self.config.max_steps,
            Greedy::Any,
        )?;
        self.log(Some(e))?;
        Ok(e)
    }

    fn log(&mut self, eval: Option<GreedyEval>) -> Result<()> {
        let wall = self.wall();
        let w = &mut self.window;
        let mut line = MetricsLine::since(
            &mut w.mark,
            self.counters.env_steps,
            self.counters.learner_steps,
            wall,
        );
        let v = &mut line.values;
        if w.episodes > 0 {
            let e = w.episodes as f64;
            v.insert(Metric::Success, w.solved as f64 / e);
            v.insert(Metric::Deadlock, w.deadlocked as f64 / e);
            v.insert(Metric::EpisodeLength, w.lengths / e);
        }
        if w.learner > 0 {
            v.insert(Metric::LossImitation, w.loss / w.learner as f64);
            v.insert(Metric::TeacherAgreement, w.agreement / w.learner as f64);
            if self.net_config.dead_head {
                v.insert(Metric::LossDead, w.loss_dead / w.learner as f64);
                if let Some(r) = w.dead.recall() {
                    v.insert(Metric::DeadRecall, r);
                }
                if let Some(p) = w.dead.precision() {
                    v.insert(Metric::DeadPrecision, p);
                }
            }
        }
        if let Some(e) = eval {
            v.insert(Metric::EvalSuccess, e.solved);
            v.insert(Metric::EvalReturn, e.mean_return);
        }
        v.insert(
            Metric::TeacherShare,
            self.config.teacher_share(self.counters.env_steps),
        );
        *w = Window {
            mark: w.mark,
            ..Window::default()
        };
        self.log.write(&line)?;
        Ok(())
    }

    /// Writes a checkpoint now (needs a run folder).
    pub fn checkpoint(&mut self) -> Result<()> {
        let Some(run) = self.log.run() else {
            return Err(Error::Checkpoint {
                what: "dagger".into(),
                reason: "no run folder".into(),
            });
        };
        let c = CheckpointWriter::begin(run, self.counters.learner_steps)?;
        c.module("planner", &self.model)?;
        c.optimizer("planner_opt", &self.opt)?;
        let mut bytes = Vec::new();
        self.dataset.save(&mut bytes).map_err(|source| Error::Io {
            path: c.path("dataset.bin"),
            source,
        })?;
        c.bytes("dataset.bin", &bytes)?;
        let saved = Saved {
            counters: self.counters(),
            window: self.window.clone(),
            rng: self.rng.state(),
            slots: self
                .envs
                .iter()
                .zip(&self.visits)
                .map(|(e, visits)| Slot::new(e.level().to_string(), e.steps(), visits))
                .collect(),
        };
        c.json("dagger", &saved)?;
        c.commit(self.config.keep_checkpoints)?;
        Ok(())
    }
}

/// The network of the model folder `dir`, which must have `shape`'s shape up to the dead head
/// and the widths: given a fresh dead head if `shape` has one and the folder's network does
/// not, and widened to `shape`'s widths (function-preserving, `Drc::widened`) where those are
/// larger.
fn start_from(dir: &std::path::Path, shape: &DrcConfig, device: &Device) -> Result<Drc> {
    let saved: DrcConfig = crate::run::load_config(dir)?;
    if saved.dead_head && !shape.dead_head {
        return Err(Error::Config {
            field: "dagger.init",
            value: dir.display().to_string(),
            reason: "holds a network with a dead head and [task.net] has none (a dead head may only be added)",
        });
    }
    let drc = crate::run::load_weights(dir, saved.init(device)?)?;
    // `with_dead_head` keeps a head the network already has.
    let drc = if shape.dead_head {
        drc.with_dead_head(device)
    } else {
        drc
    };
    let saved = DrcConfig {
        dead_head: shape.dead_head,
        ..saved
    };
    if saved == *shape {
        return Ok(drc);
    }
    drc.widened(&saved, shape, device).map_err(|_| Error::Config {
        field: "dagger.init",
        value: dir.display().to_string(),
        reason: "holds a network of another shape than [task.net] (a dead head may be added and widths may grow, nothing else)",
    })
}

impl TrainingLoop for DaggerTrainer {
    fn env_steps(&self) -> u64 {
        self.counters.env_steps
    }

    fn has_run(&self) -> bool {
        self.log.run().is_some()
    }

    fn schedule(&mut self) -> &mut CheckpointSchedule {
        &mut self.schedule
    }

    fn save_checkpoint(&mut self) -> Result<()> {
        self.checkpoint()
    }

    fn turn(&mut self) -> Result<()> {
        DaggerTrainer::turn(self)
    }
}
