//! `mujoban train`: a training run from a preset (shipped in `presets/`) or a TOML config, in a
//! run folder (config saved before step 0, metrics, atomic checkpoints, curves), resumable
//! with `--resume RUN_DIR`; Ctrl-C checkpoints and stops.

use anyhow::{Context, Result, bail};
use mujoban_agent::learned_controller::{ControllerRunConfig, train_controller};
use mujoban_agent::perception::{PerceptionRunConfig, train_perception};
use mujoban_agent::planner_stage2::{Stage2RunConfig, train_planner_stage2};
use mujoban_learn::run::{RunDir, StopFlag};
use mujoban_learn::task::{MODEL_DIR, Task, TaskConfig, train_task};
use std::path::{Path, PathBuf};

use super::presets::PRESETS;
use super::recipe;

/// The learned modules, trained by `mujoban train MODULE --preset PRESET`.
const MODULES: [&str; 3] = ["controller", "planner", "perception"];

/// Arguments of `mujoban train`.
#[derive(clap::Args)]
pub struct Args {
    /// A learned module (`planner`, `controller`, `perception`) with `--preset` or `--recipe`,
    /// or a task preset by its full name (`point-mass`, `planner-cpu`, ...; an unknown name
    /// lists them all).
    #[arg(required_unless_present_any = ["config", "resume"])]
    target: Option<String>,
    /// The module's preset (default `cpu`): `train planner --preset cpu` reads
    /// `presets/planner-cpu.toml`.
    #[arg(long)]
    preset: Option<String>,
    /// A run configuration in TOML instead of a preset (see `presets/*.toml`).
    #[arg(long, conflicts_with_all = ["target", "preset"])]
    config: Option<PathBuf>,
    /// The run folder to create (must not hold a run yet); keep it outside the repository.
    #[arg(long, default_value = "runs/latest")]
    run_dir: PathBuf,
    /// Continue the run in this folder from its latest checkpoint, with its saved config.
    #[arg(long, conflicts_with_all = ["target", "preset", "config"])]
    resume: Option<PathBuf>,
    /// A recipe instead of one preset: its presets run one after the other in sub-folders of
    /// `--run-dir`, each starting from the model the one before wrote (`train controller
    /// --recipe cpu` makes the shipped controller from scratch). `--resume` on the folder
    /// continues it.
    #[arg(long, requires = "target", conflicts_with_all = ["preset", "config", "resume"])]
    recipe: Option<String>,
    /// With `--resume`: a new budget in env steps (e.g. to extend a finished run), written
    /// into the run's saved config before continuing.
    #[arg(long, requires = "resume")]
    env_steps: Option<u64>,
}

/// The preset name of `target` (a module or a full preset name) with `--preset`.
pub fn preset_name(target: &str, preset: Option<&str>) -> Result<String> {
    match (MODULES.contains(&target), preset) {
        (true, p) => Ok(format!("{target}-{}", p.unwrap_or("cpu"))),
        (false, None) => Ok(target.to_string()),
        (false, Some(p)) => bail!(
            "--preset {p} goes with a module ({}), not {target:?}",
            MODULES.join(", ")
        ),
    }
}

/// A run configuration: a learning-core task, a controller run or a perception run.
pub enum RunConfig {
    /// A task of `mujoban-learn` (point mass, abstract Sokoban, planner).
    Task(TaskConfig),
    /// The learned controller's run.
    Controller(ControllerRunConfig),
    /// Learned perception's run.
    Perception(PerceptionRunConfig),
    /// The planner's stage 2, through the learned controller in the physical world.
    PlannerStage2(Stage2RunConfig),
}

impl RunConfig {
    /// Sets the run's budget in env steps (planner steps for stage 2) and saves the config
    /// into `run`, printing the change.
    fn set_env_steps(&mut self, n: u64, run: &RunDir) -> Result<()> {
        match self {
            RunConfig::Task(c) => {
                println!("budget: {} -> {n} env steps", c.env_steps());
                c.set_env_steps(n);
                run.save_config(c)?;
            }
            RunConfig::Controller(c) => {
                println!("budget: {} -> {n} env steps", c.task.dagger.env_steps);
                c.task.dagger.env_steps = n;
                run.save_config(c)?;
            }
            RunConfig::Perception(c) => {
                println!("budget: {} -> {n} env steps", c.task.train.env_steps);
                c.task.train.env_steps = n;
                run.save_config(c)?;
            }
            RunConfig::PlannerStage2(c) => {
                println!("budget: {} -> {n} planner steps", c.train.env_steps);
                c.train.env_steps = n;
                run.save_config(c)?;
            }
        }
        Ok(())
    }

    /// The folder the run starts from (`init`), `None` for a run from scratch.
    pub fn init(&self) -> Option<&Path> {
        match self {
            RunConfig::Task(c) => match &c.task {
                Task::Planner { dagger, .. } => dagger.init.as_deref(),
                Task::PlannerMpo { env, .. } => env.init.as_deref(),
                Task::PointMass { .. } | Task::Sokoban { .. } => None,
            },
            RunConfig::Controller(c) => c.task.dagger.init.as_deref(),
            RunConfig::Perception(c) => c.task.train.init.as_deref(),
            RunConfig::PlannerStage2(c) => Some(&c.task.env.init),
        }
    }

    /// Points the run's `init` at `dir`; an error for a run that cannot start from a model.
    pub fn set_init(&mut self, dir: PathBuf) -> Result<()> {
        match self {
            RunConfig::Task(c) => match &mut c.task {
                Task::Planner { dagger, .. } => dagger.init = Some(dir),
                Task::PlannerMpo { env, .. } => env.init = Some(dir),
                Task::PointMass { .. } | Task::Sokoban { .. } => {
                    bail!("a point-mass or Sokoban MPO run does not start from a model folder")
                }
            },
            RunConfig::Controller(c) => c.task.dagger.init = Some(dir),
            RunConfig::Perception(c) => c.task.train.init = Some(dir),
            RunConfig::PlannerStage2(c) => c.task.env.init = dir,
        }
        Ok(())
    }

    /// The configuration saved in `run` (its `config.toml`).
    pub fn saved(run: &RunDir) -> Result<RunConfig> {
        let path = run.config_toml();
        let text = std::fs::read_to_string(&path).with_context(|| format!("reading {}", path.display()))?;
        RunConfig::parse(&text, &path)
    }

    /// Parses a run configuration of any kind from TOML (`source` names it in errors).
    pub fn parse(text: &str, source: impl Into<PathBuf>) -> Result<RunConfig> {
        Ok(if ControllerRunConfig::is_controller(text) {
            RunConfig::Controller(ControllerRunConfig::from_toml(text, source)?)
        } else if PerceptionRunConfig::is_perception(text) {
            RunConfig::Perception(PerceptionRunConfig::from_toml(text, source)?)
        } else if Stage2RunConfig::is_stage2(text) {
            RunConfig::PlannerStage2(Stage2RunConfig::from_toml(text, source)?)
        } else {
            RunConfig::Task(TaskConfig::from_toml(text, source)?)
        })
    }
}

/// The configuration a preset name or a file gives.
pub fn load_config(preset: Option<&str>, file: Option<&PathBuf>) -> Result<RunConfig> {
    if let Some(path) = file {
        let text = std::fs::read_to_string(path).with_context(|| format!("reading {}", path.display()))?;
        return RunConfig::parse(&text, path);
    }
    let name = preset.unwrap_or("point-mass");
    let Some((_, text)) = PRESETS.iter().find(|(n, _)| *n == name) else {
        let names: Vec<&str> = PRESETS.iter().map(|(n, _)| *n).collect();
        bail!("unknown preset {name:?}; available: {}", names.join(", "));
    };
    RunConfig::parse(text, format!("presets/{name}.toml"))
}

/// Runs the subcommand.
pub fn run(args: Args) -> Result<()> {
    let stop = StopFlag::new();
    let handler = stop.clone();
    ctrlc::set_handler(move || handler.raise()).context("installing the Ctrl-C handler")?;
    if let Some(dir) = &args.resume
        && recipe::is_recipe(dir)
    {
        if args.env_steps.is_some() {
            bail!(
                "--env-steps changes one run's budget; {} is a recipe (resume the stage's own folder inside it to change that stage)",
                dir.display()
            );
        }
        return recipe::resume(dir, &stop);
    }
    if let Some(name) = &args.recipe {
        let target = args
            .target
            .as_deref()
            .expect("clap requires a target with --recipe");
        let recipe = recipe::find(&preset_name(target, Some(name))?)?;
        return recipe::start(recipe, &args.run_dir, &stop);
    }
    let (config, run, resume) = match &args.resume {
        Some(dir) => {
            let run = RunDir::open(dir)?;
            let mut config = RunConfig::saved(&run)?;
            if let Some(n) = args.env_steps {
                config.set_env_steps(n, &run)?;
            }
            (config, run, true)
        }
        None => {
            let name = match &args.target {
                Some(t) => Some(preset_name(t, args.preset.as_deref())?),
                None => None,
            };
            let config = load_config(name.as_deref(), args.config.as_ref())?;
            (config, RunDir::create(&args.run_dir)?, false)
        }
    };
    train_one(config, &run, resume, &stop)?;
    Ok(())
}

/// What one run reports to a caller that chains runs (a recipe).
pub struct RunOutcome {
    /// The run's wall time over all its sessions, seconds (the run's own counter).
    pub wall_s: f64,
    /// The run's `model/` folder, where a module run writes its network (`None` for a
    /// learning-core task without one, such as the point mass).
    pub model: Option<PathBuf>,
}

/// Trains (or with `resume` continues) `config` in `run` until its budget or `stop`, printing
/// what it did.
pub fn train_one(config: RunConfig, run: &RunDir, resume: bool, stop: &StopFlag) -> Result<RunOutcome> {
    println!("run folder: {}", run.root().display());
    let config = match config {
        RunConfig::Task(c) => c,
        RunConfig::Controller(c) => {
            let report = train_controller(&c, run.clone(), resume, stop)?;
            let k = report.counters;
            let counts = format!(
                "{} env steps, {} learner steps, {} episodes, {} instructions, {:.1} s of training",
                k.env_steps, k.learner_steps, k.episodes, k.instructions, k.wall_s
            );
            print_module_run(run, stop, &counts, &report.model, &report.curves);
            return Ok(RunOutcome {
                wall_s: k.wall_s,
                model: Some(report.model),
            });
        }
        RunConfig::Perception(c) => {
            let report = train_perception(&c, run.clone(), resume, stop)?;
            let k = report.counters;
            let counts = format!(
                "{} env steps, {} learner steps, {} frames, {} episodes, {:.1} s of training",
                k.env_steps, k.learner_steps, k.frames, k.episodes, k.wall_s
            );
            print_module_run(run, stop, &counts, &report.model, &report.curves);
            return Ok(RunOutcome {
                wall_s: k.wall_s,
                model: Some(report.model),
            });
        }
        RunConfig::PlannerStage2(c) => {
            let report = train_planner_stage2(&c, run.clone(), resume, stop)?;
            let k = report.counters;
            let counts = format!(
                "{} planner steps ({} control steps and {} timed-out instructions this session), {} learner steps, {} abstract episodes, {:.1} s of training\n\
                 held-out greedy planner in the abstract game ({} levels of the training difficulty): solved {:.3} -> {:.3}",
                k.env_steps,
                report.control_steps,
                report.timeouts,
                k.learner_steps,
                k.episodes,
                k.wall_s,
                report.after.levels,
                report.before.solved,
                report.after.solved
            );
            print_module_run(run, stop, &counts, &report.model, &report.curves);
            return Ok(RunOutcome {
                wall_s: k.wall_s,
                model: Some(report.model),
            });
        }
    };
    let report = train_task(&config, run.clone(), resume, stop)?;
    let c = report.counters;
    if stop.is_raised() {
        println!(
            "stopped and checkpointed; continue with `mujoban train --resume {}`",
            run.root().display()
        );
    }
    println!(
        "{} env steps, {} learner steps, {} episodes, {:.1} s of training",
        c.env_steps, c.learner_steps, c.episodes, c.wall_s
    );
    println!(
        "held-out greedy policy ({} episodes, evaluation seeds): return {:.3} -> {:.3}, success {:.3} -> {:.3}",
        report.after.episodes,
        report.before.mean_return,
        report.after.mean_return,
        report.before.success_rate,
        report.after.success_rate
    );
    println!("curves: {}", report.curves.display());
    let model = run.root().join(MODEL_DIR);
    Ok(RunOutcome {
        wall_s: c.wall_s,
        model: model.is_dir().then_some(model),
    })
}

/// What a module's run (controller, perception) reports when it ends.
fn print_module_run(run: &RunDir, stop: &StopFlag, counts: &str, model: &Path, curves: &Path) {
    if stop.is_raised() {
        println!(
            "stopped and checkpointed; continue with `mujoban train --resume {}`",
            run.root().display()
        );
    }
    println!("{counts}");
    println!("model: {}", model.display());
    println!("curves: {}", curves.display());
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_shipped_preset_parses_into_its_task() {
        let task = |c: RunConfig| match c {
            RunConfig::Task(t) => t,
            _ => panic!("not a learning-core task"),
        };
        let pm = task(load_config(Some("point-mass"), None).unwrap());
        assert!(matches!(pm.task, Task::PointMass { .. }));
        assert_eq!((pm.train.env_steps, pm.train.seed), (64_000, 1));
        let sk = task(load_config(Some("sokoban-easy"), None).unwrap());
        assert!(matches!(
            sk.task,
            Task::Sokoban {
                max_steps: 40,
                batch: 16,
                ..
            }
        ));
        assert_eq!(sk.train.learner.hidden, vec![128, 128]);
        let pl = task(load_config(Some(&preset_name("planner", None).unwrap()), None).unwrap());
        assert!(matches!(pl.task, Task::Planner { .. }));
        assert_eq!(pl.eval_episodes, 1000);
        let Task::Planner { net: cloned, .. } = &pl.task else {
            unreachable!()
        };
        let mpo = task(load_config(Some(&preset_name("planner", Some("cpu-mpo")).unwrap()), None).unwrap());
        let Task::PlannerMpo { net, env } = &mpo.task else {
            panic!("the planner's fine-tuning is an MPO task");
        };
        let dead = task(load_config(Some(&preset_name("planner", Some("cpu-dead")).unwrap()), None).unwrap());
        let Task::Planner { net: with_dead, .. } = &dead.task else {
            panic!("the dead head's run is a DAgger task");
        };
        assert_eq!(
            *with_dead,
            mujoban_learn::nn::DrcConfig {
                dead_head: true,
                ..cloned.clone()
            },
            "the dead head's run continues the clone's network"
        );
        // The further DAgger runs: each continues the dead head's network from the model
        // folder the run before writes, where the README's commands put it.
        let further = |preset: &str, init: &str| {
            let c = task(load_config(Some(&preset_name("planner", Some(preset)).unwrap()), None).unwrap());
            let Task::Planner { net, dagger } = c.task else {
                panic!("{preset} is a DAgger task");
            };
            assert_eq!(&net, with_dead, "{preset} continues the dead head's network");
            assert_eq!(dagger.init.as_deref(), Some(Path::new(init)), "{preset}'s init");
            dagger
        };
        let dead2_dagger = further("cpu-dead-2", "../runs/planner-dead/model");
        let dead3_dagger = further("cpu-dead-3", "../runs/planner-dead-2/model");
        assert_ne!(dead3_dagger.seed, dead2_dagger.seed, "other training levels");
        let dead4_dagger = further("cpu-dead-4", "../runs/planner-dead-3/model");
        assert!(
            ![dead2_dagger.seed, dead3_dagger.seed].contains(&dead4_dagger.seed),
            "other training levels"
        );
        assert_eq!(dead4_dagger.student, mujoban_learn::planner::Greedy::Safe);
        assert_eq!(dead4_dagger.teacher_share(0), 0.5);
        let dead5_dagger = further("cpu-dead-5", "../runs/planner-dead-4/model");
        assert_eq!(
            dead5_dagger.learning_rate(0),
            dead4_dagger.lr,
            "it anneals from cpu-dead-4's rate"
        );
        assert_eq!(dead5_dagger.learning_rate(dead5_dagger.env_steps), 0.0);
        // The widened trial: version 5's network at twice the ConvLSTM and FC widths, from
        // version 5's folder, on levels no stage before trained on.
        let wide = task(load_config(Some(&preset_name("planner", Some("cpu-wide")).unwrap()), None).unwrap());
        let Task::Planner {
            net: wide_net,
            dagger: wide_dagger,
        } = wide.task
        else {
            panic!("cpu-wide is a DAgger task");
        };
        assert_eq!(
            wide_net,
            mujoban_learn::nn::DrcConfig {
                hidden: 2 * with_dead.hidden,
                fc: 2 * with_dead.fc,
                ..with_dead.clone()
            },
            "cpu-wide widens the dead head's network, nothing else"
        );
        assert_eq!(
            wide_dagger.init.as_deref(),
            Some(Path::new("../runs/planner-dead-3/model"))
        );
        assert!(
            ![
                dead2_dagger.seed,
                dead3_dagger.seed,
                dead4_dagger.seed,
                dead5_dagger.seed
            ]
            .contains(&wide_dagger.seed),
            "other training levels"
        );
        // The dead-weight trial: `cpu-wide`'s settings on version 5's own network, the dead
        // head's loss weighed 4, on levels no stage before trained on.
        let weighted_dagger = further("cpu-dead-weight", "../runs/planner-dead-3/model");
        assert_eq!(weighted_dagger.dead_weight, 4.0);
        assert_eq!(
            mujoban_learn::planner::DaggerConfig {
                seed: wide_dagger.seed,
                dead_weight: wide_dagger.dead_weight,
                ..weighted_dagger.clone()
            },
            wide_dagger,
            "otherwise cpu-wide's settings"
        );
        assert!(
            ![
                dead2_dagger.seed,
                dead3_dagger.seed,
                dead4_dagger.seed,
                dead5_dagger.seed,
                wide_dagger.seed
            ]
            .contains(&weighted_dagger.seed),
            "other training levels"
        );
        assert_eq!(net, with_dead, "the fine-tuning keeps that network's shape");
        assert_eq!(
            env.init.as_deref(),
            Some(Path::new("../runs/planner-dead-3/model")),
            "it starts from the cpu-dead-3 preset's model folder, where the README's command puts it"
        );
        assert!(mpo.train.learner.policy_delay > 0, "the critic learns first");
        let RunConfig::PlannerStage2(stage2) =
            load_config(Some(&preset_name("planner", Some("cpu-stage2")).unwrap()), None).unwrap()
        else {
            panic!("the planner's stage 2 is a stage-2 run");
        };
        assert_eq!(&stage2.task.net, net, "stage 2 keeps stage 1's network");
        assert_eq!(
            stage2.task.env.init,
            Path::new("../runs/planner-mpo"),
            "it starts from the cpu-mpo run's folder, where the README's command puts it"
        );
        assert_eq!(stage2.task.env.difficulty, mujoban_levels::Difficulty::Hard);
        let paper = task(load_config(Some(&preset_name("planner", Some("paper")).unwrap()), None).unwrap());
        let Task::PlannerMpo { net, env } = &paper.task else {
            panic!("the paper's planner recipe is an MPO task");
        };
        assert_eq!(
            *net,
            mujoban_learn::nn::DrcConfig::new(3, 3),
            "the paper's DRC(3, 3)"
        );
        assert_eq!(env.init, None, "from scratch");
        assert!(preset_name("point-mass", Some("cpu")).is_err());
        let RunConfig::Controller(ct) =
            load_config(Some(&preset_name("controller", None).unwrap()), None).unwrap()
        else {
            panic!("the controller preset is a controller run");
        };
        assert_eq!((ct.task.dagger.envs, ct.task.dagger.env_steps), (16, 440_000));
        assert_eq!(
            ct.task.net,
            mujoban_agent::learned_controller::ControllerNetConfig::default(),
            "the preset's network is the default shape (the acting bench's)"
        );
        assert_eq!(ct.task.dagger.init, None);
        let stage =
            |name: &str| match load_config(Some(&preset_name("controller", Some(name)).unwrap()), None)
                .unwrap()
            {
                RunConfig::Controller(c) => c,
                _ => panic!("controller-{name} is a controller run"),
            };
        for (name, init) in [
            ("cpu-stage2", "../runs/controller/model"),
            ("cpu-stage3", "../runs/controller-2/model"),
            ("cpu-stage4", "../runs/controller-3/model"),
            ("cpu-stage5", "../runs/controller-4/model"),
            ("cpu-stage6", "../runs/controller-5/model"),
            ("cpu-stage7", "../runs/controller-6/model"),
            ("cpu-stage8", "../runs/controller-7/model"),
            ("cpu-mpo", "../runs/controller-4/model"),
        ] {
            let c = stage(name);
            assert_eq!(
                c.task.net, ct.task.net,
                "{name} continues the first stage's network"
            );
            assert_eq!(
                c.task.dagger.init.as_deref(),
                Some(Path::new(init)),
                "{name} starts from the stage before's model folder, where the README's command puts it"
            );
        }
        assert_eq!(
            stage("cpu-stage3").task.dagger.time_limit.steps(),
            2400,
            "120 s training episodes"
        );
        assert!(
            ct.task.mpo.is_none() && stage("cpu-stage3").task.mpo.is_none(),
            "imitation"
        );
        let mpo = stage("cpu-mpo");
        assert!(mpo.task.mpo.is_some(), "cpu-mpo fine-tunes with MPO");
        assert_eq!(
            stage("cpu-stage4").task.dagger.imitation_loss,
            mujoban_agent::learned_controller::config::ImitationLoss::L1
        );
        assert!(
            stage("cpu-stage6").task.dagger.completion_head_only
                && stage("cpu-stage7").task.dagger.completion_head_only
                && !stage("cpu-stage5").task.dagger.completion_head_only
                && !stage("cpu-stage8").task.dagger.completion_head_only,
            "stages 6 and 7 retrain the completion head alone"
        );
        assert_eq!(
            stage("cpu-stage7").task.dagger.teacher_share(0),
            0.0,
            "the student executes every instruction"
        );
        assert_eq!(
            stage("cpu-stage8").task.dagger.teacher.accept_short,
            0.05,
            "stage 8's teacher retreats from a box within 5 cm once it has backed off"
        );
        for name in ["fast", "fast-stage2"] {
            let c = stage(name);
            assert_eq!(c.task.net, ct.task.net, "{name} has the cpu recipe's network");
            assert_eq!(
                (
                    c.task.dagger.teacher.accept_short,
                    c.task.dagger.completion_weight
                ),
                (0.05, 2.0),
                "{name} has the last cpu stage's teacher and completion weight"
            );
            assert_eq!(
                c.task.dagger.imitation_loss,
                mujoban_agent::learned_controller::config::ImitationLoss::L1
            );
            assert_eq!(c.task.dagger.time_limit.steps(), 2400, "{name}: 120 s episodes");
        }
        assert_eq!(
            stage("fast").task.dagger.init,
            None,
            "the fast recipe starts from scratch"
        );
        assert_eq!(
            stage("fast-stage2").task.dagger.init.as_deref(),
            Some(Path::new("../runs/controller-fast/1-controller-fast/model"))
        );
        assert_eq!(
            stage("cpu-stage7").task.dagger.teacher,
            mujoban_agent::scripted::ScriptedConfig::default(),
            "the stages before use the classical agent's controller as teacher"
        );
        assert_eq!(
            mpo.task.dagger.teacher_share(0),
            0.0,
            "the student executes everything"
        );
        let paper = stage("paper");
        assert!(
            paper.task.mpo.is_some() && paper.task.dagger.init.is_none(),
            "MPO from scratch"
        );
        assert_eq!(paper.task.dagger.teacher_share(0), 0.0);
        let RunConfig::Perception(pc) =
            load_config(Some(&preset_name("perception", None).unwrap()), None).unwrap()
        else {
            panic!("the perception preset is a perception run");
        };
        assert_eq!(
            pc.task.net,
            mujoban_agent::perception::PerceptionNetConfig::default(),
            "the preset's network is the default shape"
        );
        let e = TaskConfig::from_toml("[task]\nkind = \"point-mass\"\nbogus = 1\n", "x.toml").unwrap_err();
        assert!(e.to_string().contains("x.toml"), "{e}");
    }
}
