//! Stage 2 of the learned planner (Algorithm 1 of the paper, issue 12): discrete MPO in
//! abstract time through the trained controller in the physical world. The learner is the
//! learning core's [`DiscreteLearner`] with DRC policy and critic, driven by the learning
//! core's [`Trainer`] over the [`PhysicalPlannerEnv`] (true abstract states in, one
//! instruction per env step, executed by the learned controller and ended by its completion
//! predictor). It starts from stage 1: a planner MPO run's latest checkpoint (policy, critic,
//! their targets, duals and optimisers), or a planner model folder (policy and critic from
//! its weights, as `planner-cpu-mpo` starts).

pub mod env;

pub use env::PhysicalPlannerEnv;

use crate::error::{Error, Result};
use crate::learned_controller::LearnedController;
use crate::models::module_dir;
use crate::run_config::{parse_run_config, task_kind};
use burn::prelude::Device;
use mujoban_learn::nn::DrcConfig;
use mujoban_learn::planner::{Greedy, GreedyEval, PlannerMpoConfig, PlannerNet, evaluate_greedy};
use mujoban_learn::run::{RunDir, RunLog, StopFlag, ensure_shape, plot};
use mujoban_learn::train::{Counters, DiscreteLearner, DiscreteNetConfig, Learner, TrainConfig, Trainer};
use mujoban_levels::encoding::ABSTRACT_LEN;
use mujoban_levels::{Action, Difficulty};
use mujoban_sim::{EnvConfig, LevelSource, TimeLimit};
use serde::{Deserialize, Serialize};
use std::path::PathBuf;

/// The `kind` of stage-2 planner runs.
pub const KIND: &str = "planner-stage2";

/// The physical env of stage 2 and where the networks start; every field but `init` has a
/// default.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Stage2Env {
    /// Difficulty of the generated training levels (default Hard, the paper's distribution).
    #[serde(default = "hard")]
    pub difficulty: Difficulty,
    /// Physical slots stepped together (default 16).
    #[serde(default = "sixteen")]
    pub batch: usize,
    /// Episode limit in control steps (default 4800 = 240 s, the evaluation's limit: the
    /// 900-step training limit of the original's tasks is shorter than the 1,496 steps the
    /// classical agent needs on average on hard levels).
    #[serde(default = "eval_steps")]
    pub time_limit: u32,
    /// Subtracted from every planner step's reward (default 0.01, AGENT.md section 3).
    #[serde(default = "penalty")]
    pub step_penalty: f32,
    /// Where policy and critic start: a planner MPO run folder (stage 1; its latest
    /// checkpoint, learner step count included, so a `policy_delay` already served is not
    /// served again) or a planner model folder (`net.toml` + `weights.bpk`; the critic's Q
    /// head is then untrained). The network must equal `[task.net]`.
    pub init: PathBuf,
    /// The learned controller's model folder (default: the shipped one, `models/controller`
    /// or `$MUJOBAN_MODELS/controller`).
    #[serde(default)]
    pub controller: Option<PathBuf>,
}

fn hard() -> Difficulty {
    Difficulty::Hard
}
fn sixteen() -> usize {
    16
}
fn eval_steps() -> u32 {
    TimeLimit::EVAL.steps()
}
fn penalty() -> f32 {
    0.01
}

/// The `[task]` table of a stage-2 run.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Stage2Task {
    /// Always [`KIND`].
    pub kind: String,
    /// The network of policy and critic (stage 1's).
    pub net: DrcConfig,
    /// The env and the starting weights.
    pub env: Stage2Env,
}

/// A whole stage-2 run configuration.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Stage2RunConfig {
    /// The task.
    pub task: Stage2Task,
    /// The MPO run (every field has a documented default).
    #[serde(default)]
    pub train: TrainConfig,
    /// Held-out levels of the greedy planner's before / after figure in the abstract game
    /// (evaluation seeds; default 1000).
    #[serde(default = "thousand")]
    pub eval_episodes: u64,
}

fn thousand() -> u64 {
    1000
}

impl Stage2RunConfig {
    /// Parses a TOML config (`source` names it in errors).
    pub fn from_toml(text: &str, source: impl Into<PathBuf>) -> Result<Stage2RunConfig> {
        let c: Stage2RunConfig = parse_run_config(text, &source.into(), KIND)?;
        let e = &c.task.env;
        if e.batch == 0 || e.time_limit == 0 || !(e.step_penalty.is_finite() && e.step_penalty >= 0.0) {
            return Err(Error::Config(format!(
                "task.env: batch {} and time_limit {} must be positive, step_penalty {} finite and >= 0",
                e.batch, e.time_limit, e.step_penalty
            )));
        }
        c.train.validate(e.batch).map_err(Error::Learn)?;
        Ok(c)
    }

    /// Whether `text` is a run config of this kind (its `task.kind` is [`KIND`]).
    pub fn is_stage2(text: &str) -> bool {
        task_kind(text).as_deref() == Some(KIND)
    }
}

/// What a finished (or stopped) stage-2 run reports.
#[derive(Clone, Debug)]
pub struct Stage2Report {
    /// The run's counters (env steps are planner steps).
    pub counters: Counters,
    /// Control steps of this session (summed over the slots; not kept across a resume).
    pub control_steps: u64,
    /// Instructions of this session that timed out (their transitions dropped).
    pub timeouts: u64,
    /// The raw greedy planner ([`Greedy::Any`]) on held-out levels of the abstract game,
    /// before and after.
    pub before: GreedyEval,
    /// The same after.
    pub after: GreedyEval,
    /// The model folder written (`model/` in the run folder).
    pub model: PathBuf,
    /// The curves.
    pub curves: PathBuf,
}

/// Trains (or, with `resume`, continues) the run in `run`.
pub fn train_planner_stage2(
    config: &Stage2RunConfig,
    run: RunDir,
    resume: bool,
    stop: &StopFlag,
) -> Result<Stage2Report> {
    if !resume {
        run.save_config(config)?;
    }
    let t = &config.task;
    let init = &t.env.init;
    // A run folder (it has a saved config), else a model folder.
    let stage1 = RunDir::open(init).ok();
    if stage1.is_none() {
        ensure_shape(init, &t.net, "task.env.init")?;
    }
    let controller_dir = t
        .env
        .controller
        .clone()
        .unwrap_or_else(|| module_dir("controller"));
    let controller = LearnedController::load(&controller_dir)?;
    let world = EnvConfig {
        level: LevelSource::Generated {
            difficulty: t.env.difficulty,
        },
        time_limit: TimeLimit::from_steps(t.env.time_limit)?,
        ..EnvConfig::default()
    };
    let make_env =
        || PhysicalPlannerEnv::new(world.clone(), t.env.batch, controller.clone(), t.env.step_penalty);
    let dev = Device::flex();
    let make_learner = || -> Result<DiscreteLearner> {
        let mut learner = DiscreteLearner::with_net(
            config.train.learner.clone(),
            &DiscreteNetConfig::Drc(t.net.clone()),
            ABSTRACT_LEN,
            Action::COUNT,
            config.train.seed,
            &dev,
        )?;
        match &stage1 {
            Some(run) => learner.load(&RunLog::latest_checkpoint(run)?)?,
            None => learner.start_from(init)?,
        }
        Ok(learner)
    };
    let before = PlannerNet::from_policy(t.net.clone(), &make_learner()?.snapshot());
    let mut trainer = Trainer::start(
        config.train.clone(),
        make_env()?,
        make_learner()?,
        run.clone(),
        resume,
    )?;
    let counters = trainer.run_to_end(stop)?;
    let model = run.root().join(mujoban_learn::task::MODEL_DIR);
    let after = PlannerNet::from_policy(t.net.clone(), trainer.policy());
    after.save(&model)?;
    // The abstract game's step limit, stage 1's.
    let max_steps = PlannerMpoConfig::default().max_steps;
    let eval = |p: &PlannerNet| {
        evaluate_greedy(
            p,
            t.env.difficulty,
            config.eval_episodes as usize,
            max_steps,
            Greedy::Any,
        )
    };
    Ok(Stage2Report {
        counters,
        control_steps: trainer.env().control_steps(),
        timeouts: trainer.env().timeouts(),
        before: eval(&before)?,
        after: eval(&after)?,
        model,
        curves: plot(&run)?,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    const GOOD: &str =
        "[task]\nkind = \"planner-stage2\"\n[task.net]\ndepth = 1\nticks = 1\n[task.env]\ninit = \"m\"\n";

    #[test]
    fn configs_take_defaults_and_bad_values_are_refused_with_the_file_named() {
        let c = Stage2RunConfig::from_toml(GOOD, "ok.toml").unwrap();
        assert!(Stage2RunConfig::is_stage2(GOOD));
        let e = &c.task.env;
        assert_eq!(
            (e.difficulty, e.batch, e.time_limit),
            (Difficulty::Hard, 16, 4800)
        );
        assert_eq!((e.step_penalty, e.controller.clone()), (0.01, None));
        assert_eq!(c.eval_episodes, 1000);
        let zero = GOOD.replace("init = \"m\"", "init = \"m\"\nbatch = 0");
        let err = Stage2RunConfig::from_toml(&zero, "bad.toml")
            .unwrap_err()
            .to_string();
        assert!(err.contains("batch 0"), "{err}");
        let other = GOOD.replace("planner-stage2", "controller");
        assert!(!Stage2RunConfig::is_stage2(&other));
        let err = Stage2RunConfig::from_toml(&other, "other.toml")
            .unwrap_err()
            .to_string();
        assert!(err.contains("other.toml"), "{err}");
        let missing = GOOD.replace("init = \"m\"\n", "");
        assert!(
            Stage2RunConfig::from_toml(&missing, "m.toml").is_err(),
            "init has no default"
        );
    }
}
