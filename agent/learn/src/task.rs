//! Ready-made training tasks, each a whole run configuration (the task's environment plus a
//! [`TrainConfig`]) that `mujoban train` reads from a preset or a TOML file, saves into the
//! run folder before step 0, and resumes from there.
//!
//! The tasks are the learning core's proofs (issue 10): continuous MPO on the 2-D point mass
//! and discrete MPO on the abstract Sokoban env; and the learned planner's two stages in the
//! abstract game (issue 12): DAgger from the solver, and discrete MPO with DRC networks. The
//! learned controller and perception train in `mujoban-agent`.

use crate::env::{ActionSpace, PointMass, PointMassConfig, SokobanBatch, VecTask};
use crate::error::{Error, Result};
use crate::nn::DrcConfig;
use crate::planner::{
    DaggerConfig, DaggerCounters, DaggerTrainer, Greedy, GreedyEval, PlannerMpoConfig, PlannerNet,
    evaluate_greedy,
};
use crate::run::{RunDir, StopFlag, plot};
use crate::train::{
    ContinuousLearner, Counters, DiscreteLearner, DiscreteNetConfig, EvalResult, Learner, TrainConfig,
    Trainer, evaluate,
};
use burn::prelude::Device;
use mujoban_levels::{Difficulty, LevelSource, RewardConfig};
use serde::{Deserialize, Serialize};
use std::path::PathBuf;

/// The environment of a task.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case", deny_unknown_fields)]
pub enum Task {
    /// Continuous MPO on the 2-D point mass reaching a goal.
    PointMass {
        /// The env (batch, episode length, goal radius, ...).
        #[serde(default)]
        env: PointMassConfig,
    },
    /// Discrete MPO on `SokobanEnv` (generated levels of one difficulty, 10x10x4 input).
    Sokoban {
        /// Difficulty of the generated levels (default 1, easy).
        #[serde(default = "easy")]
        difficulty: Difficulty,
        /// Step limit of an episode (default 40).
        #[serde(default = "forty")]
        max_steps: u32,
        /// Slots stepped together (default 16).
        #[serde(default = "sixteen")]
        batch: usize,
    },
    /// The learned planner, stage 1 of the `cpu` recipe: a DRC cloned from the solver with
    /// DAgger on generated levels (teacher-guided; not the paper's MPO from scratch). The
    /// greedy planner is evaluated on `eval_episodes` held-out levels at the end and saved as
    /// a model folder (`model/` in the run folder). The `[train]` (MPO) section does not apply.
    Planner {
        /// The network (default DRC(3, 3) with the paper's widths).
        #[serde(default)]
        net: DrcConfig,
        /// The DAgger stage.
        #[serde(default)]
        dagger: DaggerConfig,
    },
    /// The learned planner trained with discrete MPO in the abstract game (`[train]` is the
    /// run): DRC policy and critic, from scratch (the paper's recipe) or from a cloned
    /// planner's weights (`env.init`, the end of the `cpu` recipe). The greedy planner is
    /// evaluated on `eval_episodes` held-out levels before and after and saved as a model
    /// folder (`model/` in the run folder).
    PlannerMpo {
        /// The network of policy and critic (default DRC(3, 3) with the paper's widths).
        #[serde(default)]
        net: DrcConfig,
        /// The abstract env and the starting weights.
        #[serde(default)]
        env: PlannerMpoConfig,
    },
}

fn easy() -> Difficulty {
    Difficulty::Easy
}
fn forty() -> u32 {
    40
}
fn sixteen() -> usize {
    16
}

/// A whole run: the task and the training settings.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TaskConfig {
    /// What to train on.
    pub task: Task,
    /// How to train (every field has a documented default).
    #[serde(default)]
    pub train: TrainConfig,
    /// Held-out evaluation episodes at the end (evaluation seeds, bit 63 set; default 256).
    #[serde(default = "episodes")]
    pub eval_episodes: u64,
}

fn episodes() -> u64 {
    256
}

/// What a finished (or stopped) run reports.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TaskReport {
    /// Counters at the end.
    pub counters: Counters,
    /// The greedy policy on held-out episodes before training (the initial networks).
    pub before: EvalResult,
    /// The same after training.
    pub after: EvalResult,
    /// The learning curves.
    pub curves: PathBuf,
}

impl TaskConfig {
    /// The run's budget in env steps (the DAgger stage's for the planner, `train.env_steps`
    /// otherwise).
    pub fn env_steps(&self) -> u64 {
        match &self.task {
            Task::Planner { dagger, .. } => dagger.env_steps,
            _ => self.train.env_steps,
        }
    }

    /// Sets the budget [`TaskConfig::env_steps`] reads. Only where the loop stops depends on
    /// it, so a run resumed with a larger budget continues exactly as if it had had that
    /// budget from the start.
    pub fn set_env_steps(&mut self, env_steps: u64) {
        match &mut self.task {
            Task::Planner { dagger, .. } => dagger.env_steps = env_steps,
            _ => self.train.env_steps = env_steps,
        }
    }

    /// Parses a run configuration from TOML, with the offending field named on error.
    pub fn from_toml(text: &str, source: impl Into<PathBuf>) -> Result<TaskConfig> {
        toml::from_str(text).map_err(|e| Error::Parse {
            path: source.into(),
            reason: e.to_string(),
        })
    }
}

/// Runs the task of `config` in `run` (a new run, or with `resume` the continuation of the
/// run saved there, whose own config is used) until its budget or `stop`, then evaluates the
/// greedy policy on held-out seeds and plots the curves.
pub fn train_task(config: &TaskConfig, run: RunDir, resume: bool, stop: &StopFlag) -> Result<TaskReport> {
    let config = if resume {
        run.load_config::<TaskConfig>()?
    } else {
        run.save_config(config)?;
        config.clone()
    };
    let dev = Device::flex();
    match &config.task {
        Task::Planner { net, dagger } => train_planner(&config, net, dagger, run, resume, stop),
        Task::PlannerMpo { net, env } => train_planner_mpo(&config, net, env, run, resume, stop),
        Task::PointMass { env } => {
            let make = || PointMass::new(*env);
            let spec = make()?.spec();
            let ActionSpace::Continuous { dim, low, high } = spec.action else {
                unreachable!("the point mass is continuous")
            };
            let learner = || {
                ContinuousLearner::new(
                    config.train.learner.clone(),
                    spec.obs_dim,
                    dim,
                    (low, high),
                    config.train.seed,
                    &dev,
                )
            };
            finish(&config, run, resume, stop, make, learner)
        }
        Task::Sokoban {
            difficulty,
            max_steps,
            batch,
        } => {
            let make = || {
                SokobanBatch::new(
                    LevelSource::Generated(*difficulty),
                    RewardConfig::default(),
                    *max_steps,
                    *batch,
                )
            };
            let spec = make()?.spec();
            let ActionSpace::Discrete(n) = spec.action else {
                unreachable!("Sokoban is discrete")
            };
            let learner = || {
                DiscreteLearner::new(
                    config.train.learner.clone(),
                    spec.obs_dim,
                    n,
                    config.train.seed,
                    &dev,
                )
            };
            finish(&config, run, resume, stop, make, learner)
        }
    }
}

/// The folder inside a planner run where the final network is saved.
pub const MODEL_DIR: &str = "model";

fn train_planner(
    config: &TaskConfig,
    net: &DrcConfig,
    dagger: &DaggerConfig,
    run: RunDir,
    resume: bool,
    stop: &StopFlag,
) -> Result<TaskReport> {
    if config.train != TrainConfig::default() {
        return Err(Error::Config {
            field: "train",
            value: "a [train] section".into(),
            reason: "the planner task trains with [task.dagger]; MPO is the planner-mpo task (presets planner-cpu-mpo, planner-paper)",
        });
    }
    // The network the run starts from, for the "before" figure (also on resume): the
    // `dagger.init` folder's, or the untrained network of this seed.
    let untrained = match &dagger.init {
        Some(dir) => PlannerNet::load(dir)?,
        None => PlannerNet::init(net.clone(), dagger.seed)?,
    };
    let mut trainer = if resume {
        DaggerTrainer::resume(dagger.clone(), net.clone(), run.clone())?
    } else {
        DaggerTrainer::new(dagger.clone(), net.clone(), Some(run.clone()))?
    };
    let before = greedy_result(
        &untrained,
        dagger.difficulty,
        config.eval_episodes,
        dagger.max_steps,
    )?;
    let counters: DaggerCounters = trainer.run(u64::MAX, stop)?;
    if !stop.is_raised() {
        trainer.eval_and_log()?;
        trainer.checkpoint()?;
    }
    let model = trainer.net();
    model.save(&run.root().join(MODEL_DIR))?;
    let after = greedy_result(&model, dagger.difficulty, config.eval_episodes, dagger.max_steps)?;
    Ok(TaskReport {
        counters: Counters {
            env_steps: counters.env_steps,
            learner_steps: counters.learner_steps,
            episodes: counters.episodes,
            wall_s: counters.wall_s,
        },
        before,
        after,
        curves: plot(&run)?,
    })
}

/// A planner task's before / after figure: the raw greedy planner ([`Greedy::Any`], what the
/// learner shapes) on `levels` held-out levels of `difficulty`.
fn greedy_result(
    planner: &PlannerNet,
    difficulty: Difficulty,
    levels: u64,
    max_steps: u32,
) -> Result<EvalResult> {
    let e: GreedyEval = evaluate_greedy(planner, difficulty, levels as usize, max_steps, Greedy::Any)?;
    Ok(EvalResult {
        episodes: e.levels as u64,
        mean_return: e.mean_return,
        success_rate: e.solved,
        mean_length: e.mean_steps,
    })
}

fn train_planner_mpo(
    config: &TaskConfig,
    net: &DrcConfig,
    env: &PlannerMpoConfig,
    run: RunDir,
    resume: bool,
    stop: &StopFlag,
) -> Result<TaskReport> {
    if let Some(dir) = &env.init {
        crate::run::ensure_shape(dir, net, "env.init")?;
    }
    let spec = env.env()?.spec();
    let ActionSpace::Discrete(actions) = spec.action else {
        unreachable!("Sokoban is discrete")
    };
    let dev = Device::flex();
    let make_learner = || {
        let mut learner = DiscreteLearner::with_net(
            config.train.learner.clone(),
            &DiscreteNetConfig::Drc(net.clone()),
            spec.obs_dim,
            actions,
            config.train.seed,
            &dev,
        )?;
        if let Some(dir) = &env.init {
            learner.start_from(dir)?;
        }
        Ok(learner)
    };
    let before = PlannerNet::from_policy(net.clone(), &make_learner()?.snapshot());
    let mut trainer = Trainer::start(
        config.train.clone(),
        env.env()?,
        make_learner()?,
        run.clone(),
        resume,
    )?;
    let counters = trainer.run_to_end(stop)?;
    let model = PlannerNet::from_policy(net.clone(), trainer.policy());
    model.save(&run.root().join(MODEL_DIR))?;
    let eval =
        |planner: &PlannerNet| greedy_result(planner, env.difficulty, config.eval_episodes, env.max_steps);
    Ok(TaskReport {
        counters,
        before: eval(&before)?,
        after: eval(&model)?,
        curves: plot(&run)?,
    })
}

fn finish<E: VecTask, L: Learner>(
    config: &TaskConfig,
    run: RunDir,
    resume: bool,
    stop: &StopFlag,
    make_env: impl Fn() -> Result<E>,
    make_learner: impl Fn() -> Result<L>,
) -> Result<TaskReport> {
    let untrained = make_learner()?.snapshot();
    let mut trainer = Trainer::start(
        config.train.clone(),
        make_env()?,
        make_learner()?,
        run.clone(),
        resume,
    )?;
    let counters = trainer.run_to_end(stop)?;
    let mut eval_env = make_env()?;
    let before = evaluate(&mut eval_env, &untrained, config.eval_episodes, 0)?;
    let after = evaluate(&mut eval_env, trainer.policy(), config.eval_episodes, 0)?;
    let curves = plot(&run)?;
    Ok(TaskReport {
        counters,
        before,
        after,
        curves,
    })
}
