//! `mujoban train MODULE --recipe NAME`: a module's whole training recipe in one command. A
//! recipe is a list of presets run one after the other, each in its own run folder inside the
//! recipe's folder and each starting from the model the stage before wrote (its `init` is
//! pointed there, whatever path the preset names). The recipe's folder holds a manifest,
//! `recipe.json`, that records the stages done; `mujoban train --resume FOLDER` skips those,
//! resumes the stage in progress from its latest checkpoint and starts the rest. When the last
//! stage ends its model is copied to `FOLDER/model`; a controller recipe then chooses that
//! model's completion threshold on validation seeds (`mujoban calibrate`) and writes it there.
//!
//! Layout:
//!
//! ```text
//! FOLDER/recipe.json            the recipe's name, its stages, how many are done, their wall times
//! FOLDER/1-controller-cpu/      stage 1's run folder (config, metrics, checkpoints, model/)
//! FOLDER/2-controller-cpu-stage2/
//! ...
//! FOLDER/model/                 the last stage's model, once every stage is done (with
//!                               acting.toml and calibration.md after a calibration)
//! ```

use anyhow::{Context, Result, bail, ensure};
use mujoban_learn::run::{CheckpointReader, NET_FILE, RunDir, StopFlag, has_weights};
use mujoban_learn::task::MODEL_DIR;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

use super::calibrate::calibrate_folder;
use super::train::{RunConfig, load_config, train_one};
use super::write_atomic;
use mujoban_agent::learned_controller::CalibrationConfig;

/// A module's recipe: the presets (names in `presets::PRESETS`) that make its shipped weights,
/// in order.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Recipe {
    /// `MODULE-NAME`, as `mujoban train MODULE --recipe NAME` names it.
    pub name: &'static str,
    /// The presets, in the order they run.
    pub stages: &'static [&'static str],
    /// Whether the last stage's model is a controller whose completion threshold is then
    /// chosen on validation seeds (`mujoban calibrate` with its defaults), written beside it.
    pub calibrate: bool,
}

/// The recipes shipped with the program. Each makes the weights shipped under `models/` from
/// scratch (the models' cards give the figures of the runs that made them).
pub const RECIPES: [Recipe; 4] = [
    Recipe {
        name: "controller-cpu",
        stages: &[
            "controller-cpu",
            "controller-cpu-stage2",
            "controller-cpu-stage3",
            "controller-cpu-stage4",
            "controller-cpu-stage5",
            "controller-cpu-stage6",
            "controller-cpu-stage7",
            "controller-cpu-stage8",
        ],
        calibrate: true,
    },
    Recipe {
        name: "controller-fast",
        stages: &["controller-fast", "controller-fast-stage2"],
        calibrate: true,
    },
    Recipe {
        name: "planner-cpu",
        stages: &[
            "planner-cpu",
            "planner-cpu-dead",
            "planner-cpu-dead-2",
            "planner-cpu-dead-3",
        ],
        calibrate: false,
    },
    Recipe {
        name: "perception-cpu",
        stages: &["perception-cpu", "perception-cpu-stage2"],
        calibrate: false,
    },
];

/// The recipe named `name` (`MODULE-NAME`).
pub fn find(name: &str) -> Result<Recipe> {
    match RECIPES.iter().find(|r| r.name == name) {
        Some(r) => Ok(*r),
        None => {
            let names: Vec<&str> = RECIPES.iter().map(|r| r.name).collect();
            bail!("unknown recipe {name:?}; available: {}", names.join(", "))
        }
    }
}

const MANIFEST: &str = "recipe.json";

/// What `recipe.json` records.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
struct Manifest {
    /// The recipe's name.
    recipe: String,
    /// Its presets, as they were when the recipe started.
    stages: Vec<String>,
    /// The wall time of each stage done, seconds (its run's counter); as many as stages done.
    done_wall_s: Vec<f64>,
    /// Whether the model's completion threshold is chosen once the stages are done.
    #[serde(default)]
    calibrate: bool,
    /// Whether that calibration is done.
    #[serde(default)]
    calibrated: bool,
}

impl Manifest {
    fn read(root: &Path) -> Result<Manifest> {
        let path = root.join(MANIFEST);
        let text = std::fs::read_to_string(&path).with_context(|| format!("reading {}", path.display()))?;
        serde_json::from_str(&text).with_context(|| format!("parsing {}", path.display()))
    }

    fn write(&self, root: &Path) -> Result<()> {
        write_atomic(&root.join(MANIFEST), &serde_json::to_string_pretty(self)?)
    }

    /// The run folder of stage `i` (from 0).
    fn stage_dir(&self, root: &Path, i: usize) -> PathBuf {
        root.join(format!("{}-{}", i + 1, self.stages[i]))
    }
}

/// Whether `dir` holds a recipe (rather than one run).
pub fn is_recipe(dir: &Path) -> bool {
    dir.join(MANIFEST).is_file()
}

/// Starts `recipe` in the new folder `root` (which must not exist or be empty).
pub fn start(recipe: Recipe, root: &Path, stop: &StopFlag) -> Result<()> {
    let stages: Vec<String> = recipe.stages.iter().map(|s| s.to_string()).collect();
    start_with(recipe.name, &stages, recipe.calibrate, root, stop, |name| {
        load_config(Some(name), None)
    })
}

/// Continues the recipe in `root`.
pub fn resume(root: &Path, stop: &StopFlag) -> Result<()> {
    run_stages(root, stop, |name| load_config(Some(name), None))
}

fn start_with(
    name: &str,
    stages: &[String],
    calibrate: bool,
    root: &Path,
    stop: &StopFlag,
    load: impl Fn(&str) -> Result<RunConfig>,
) -> Result<()> {
    ensure!(!stages.is_empty(), "recipe {name} has no stages");
    if root.exists() {
        let mut entries = std::fs::read_dir(root).with_context(|| format!("reading {}", root.display()))?;
        ensure!(
            entries.next().is_none(),
            "{} is not empty; a recipe starts in a new folder (resume one with `mujoban train --resume {}`)",
            root.display(),
            root.display()
        );
    }
    // Every stage's config is checked before the first one runs for hours.
    for (i, stage) in stages.iter().enumerate() {
        let config = load(stage).with_context(|| format!("stage {} of recipe {name}", i + 1))?;
        ensure!(
            i > 0 || config.init().is_none(),
            "recipe {name}'s first stage ({stage}) must train from scratch, but it starts from {}",
            config.init().map(|p| p.display().to_string()).unwrap_or_default()
        );
        ensure!(
            i == 0 || config.init().is_some(),
            "recipe {name}'s stage {} ({stage}) does not start from a model, so it cannot continue stage {i}",
            i + 1
        );
    }
    std::fs::create_dir_all(root).with_context(|| format!("creating {}", root.display()))?;
    Manifest {
        recipe: name.to_string(),
        stages: stages.to_vec(),
        done_wall_s: Vec::new(),
        calibrate,
        calibrated: false,
    }
    .write(root)?;
    run_stages(root, stop, load)
}

/// Runs the stages of the recipe in `root` not done yet, until the last or until `stop`.
fn run_stages(root: &Path, stop: &StopFlag, load: impl Fn(&str) -> Result<RunConfig>) -> Result<()> {
    let mut manifest = Manifest::read(root)?;
    let n = manifest.stages.len();
    for i in manifest.done_wall_s.len()..n {
        let dir = manifest.stage_dir(root, i);
        let stage = &manifest.stages[i];
        let started = RunDir::open(&dir).ok();
        // A stage stopped before its first checkpoint has nothing to resume: it starts again.
        let resumable = match &started {
            Some(run) => CheckpointReader::latest(run)?.is_some(),
            None => false,
        };
        println!(
            "recipe {}: stage {} of {n}, {stage}{}",
            manifest.recipe,
            i + 1,
            if resumable { " (resumed)" } else { "" }
        );
        let outcome = if resumable {
            let run = started.expect("resumable implies a run folder");
            train_one(RunConfig::saved(&run)?, &run, true, stop)?
        } else {
            if dir.exists() {
                std::fs::remove_dir_all(&dir).with_context(|| format!("clearing {}", dir.display()))?;
            }
            let mut config = load(stage)?;
            if i > 0 {
                let from = manifest.stage_dir(root, i - 1).join(MODEL_DIR);
                println!("  from {}", from.display());
                config.set_init(from)?;
            }
            train_one(config, &RunDir::create(&dir)?, false, stop)?
        };
        if stop.is_raised() {
            println!(
                "recipe stopped in stage {}; continue with `mujoban train --resume {}`",
                i + 1,
                root.display()
            );
            return Ok(());
        }
        let model = outcome
            .model
            .with_context(|| format!("stage {} ({stage}) wrote no model folder", i + 1))?;
        ensure!(
            model.join(NET_FILE).is_file() && has_weights(&model),
            "stage {} ({stage}) ended without a model in {}",
            i + 1,
            model.display()
        );
        manifest.done_wall_s.push(outcome.wall_s);
        manifest.write(root)?;
    }
    let last = manifest.stage_dir(root, n - 1).join(MODEL_DIR);
    let model = root.join(MODEL_DIR);
    copy_folder(&last, &model)?;
    if manifest.calibrate && !manifest.calibrated {
        println!(
            "recipe {}: the completion threshold, on validation seeds (Ctrl-C stops it between thresholds)",
            manifest.recipe
        );
        if !calibrate_folder(&model, &CalibrationConfig::default(), stop)? {
            println!(
                "recipe stopped before its calibration ended; continue with `mujoban train --resume {}`",
                root.display()
            );
            return Ok(());
        }
        manifest.calibrated = true;
        manifest.write(root)?;
    }
    let total: f64 = manifest.done_wall_s.iter().sum();
    println!(
        "recipe {} done: {n} stages, {total:.1} s of training by the runs' counters ({})",
        manifest.recipe,
        manifest
            .done_wall_s
            .iter()
            .map(|s| format!("{s:.1}"))
            .collect::<Vec<_>>()
            .join(" + ")
    );
    println!("model: {}", model.display());
    Ok(())
}

/// Copies the plain files of `from` into `to` (created; files there are replaced).
fn copy_folder(from: &Path, to: &Path) -> Result<()> {
    std::fs::create_dir_all(to).with_context(|| format!("creating {}", to.display()))?;
    for entry in std::fs::read_dir(from).with_context(|| format!("reading {}", from.display()))? {
        let entry = entry?;
        if entry.file_type()?.is_file() {
            let dest = to.join(entry.file_name());
            std::fs::copy(entry.path(), &dest)
                .with_context(|| format!("copying {} to {}", entry.path().display(), dest.display()))?;
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A path under the system temp folder that does not exist yet, unique per name and process.
    fn scratch(name: &str) -> PathBuf {
        let dir = std::env::temp_dir().join(format!("mujoban-recipe-{}-{name}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        dir
    }

    /// A tiny planner DAgger run on easy levels; `init` for the second stage.
    fn tiny(seed: u64, init: bool) -> RunConfig {
        let text = format!(
            r#"eval_episodes = 4
[task]
kind = "planner"
[task.net]
encoder = [4]
hidden = 4
depth = 1
ticks = 1
fc = 8
[task.dagger]
seed = {seed}
difficulty = "Easy"
envs = 4
max_steps = 20
env_steps = 96
min_dataset = 16
batch_size = 8
samples_per_insert = 1.0
eval_every = 1000
eval_levels = 4
log_every = 4
progress = false
{}
"#,
            if init { "init = \"../nowhere/model\"" } else { "" }
        );
        RunConfig::parse(&text, "tiny.toml").unwrap()
    }

    fn load(name: &str) -> Result<RunConfig> {
        match name {
            "a" => Ok(tiny(1, false)),
            "b" => Ok(tiny(2, true)),
            other => bail!("no stage {other}"),
        }
    }

    fn stages() -> Vec<String> {
        vec!["a".into(), "b".into()]
    }

    /// The logits of the model in `dir` on a few positions (weight files carry per-process
    /// parameter ids, so the networks are compared by what they compute).
    fn outputs(dir: &Path) -> Vec<f32> {
        let net = mujoban_learn::planner::PlannerNet::load(dir).unwrap();
        let mut states = Vec::new();
        for seed in 0..4 {
            let level = mujoban_levels::generate(mujoban_levels::Difficulty::Easy, seed)
                .unwrap()
                .padded(10, 10)
                .unwrap();
            let env = mujoban_levels::SokobanEnv::new(
                mujoban_levels::LevelSource::Fixed(std::sync::Arc::new(level)),
                mujoban_levels::SokobanEnvConfig::default(),
            )
            .unwrap();
            let mut row = vec![0u8; 10 * 10 * mujoban_levels::encoding::CHANNELS];
            env.write_observation(&mut row);
            states.extend(row);
        }
        net.logits(&states, 4).unwrap()
    }

    #[test]
    fn a_recipe_chains_its_stages_and_an_interrupted_one_resumes_to_the_same_model() {
        let root = scratch("whole");
        start_with("test", &stages(), false, &root, &StopFlag::new(), load).unwrap();
        let manifest = Manifest::read(&root).unwrap();
        assert_eq!(manifest.done_wall_s.len(), 2, "both stages done");
        let RunConfig::Task(second) = RunConfig::parse(
            &std::fs::read_to_string(root.join("2-b/config.toml")).unwrap(),
            "2-b",
        )
        .unwrap() else {
            panic!("a planner task")
        };
        let mujoban_learn::task::Task::Planner { dagger, .. } = &second.task else {
            panic!("a planner task")
        };
        assert_eq!(
            dagger.init.as_deref(),
            Some(root.join("1-a/model").as_path()),
            "stage 2 starts from stage 1's model, not the path its preset names"
        );
        assert_eq!(
            std::fs::read(root.join("model/weights.bpk")).unwrap(),
            std::fs::read(root.join("2-b/model/weights.bpk")).unwrap(),
            "the recipe's model is the last stage's"
        );
        assert_ne!(
            outputs(&root.join("1-a/model")),
            outputs(&root.join("model")),
            "stage 2 trained on"
        );
        // Resuming a finished recipe trains nothing more.
        let before = std::fs::read_to_string(root.join(MANIFEST)).unwrap();
        resume(&root, &StopFlag::new()).unwrap();
        assert_eq!(std::fs::read_to_string(root.join(MANIFEST)).unwrap(), before);

        // The same recipe, stopped at once (stage 1 checkpoints at step 0), then resumed.
        let cut = scratch("cut");
        let stop = StopFlag::new();
        stop.raise();
        start_with("test", &stages(), false, &cut, &stop, load).unwrap();
        assert!(
            Manifest::read(&cut).unwrap().done_wall_s.is_empty(),
            "nothing done"
        );
        assert!(!cut.join("model").exists());
        run_stages(&cut, &StopFlag::new(), load).unwrap();
        assert_eq!(
            outputs(&cut.join("model")),
            outputs(&root.join("model")),
            "the resumed recipe ends with the uninterrupted one's weights"
        );
    }

    #[test]
    fn a_recipe_refuses_a_used_folder_and_a_first_stage_with_an_init() {
        let root = scratch("refusals");
        std::fs::create_dir_all(&root).unwrap();
        std::fs::write(root.join("something"), "x").unwrap();
        let e = start_with("test", &stages(), false, &root, &StopFlag::new(), load).unwrap_err();
        assert!(e.to_string().contains("not empty"), "{e}");
        let fresh = scratch("refusals-2");
        let e = start_with("test", &["b".into()], false, &fresh, &StopFlag::new(), load).unwrap_err();
        assert!(e.to_string().contains("from scratch"), "{e}");
        assert!(!is_recipe(&fresh), "nothing written");
    }

    #[test]
    fn the_shipped_recipes_chain_their_presets() {
        for r in RECIPES {
            let stages: Vec<RunConfig> = r
                .stages
                .iter()
                .map(|s| load_config(Some(s), None).unwrap_or_else(|e| panic!("{}: {s}: {e}", r.name)))
                .collect();
            assert!(
                stages[0].init().is_none(),
                "{}: the first stage is from scratch",
                r.name
            );
            for (s, c) in r.stages.iter().zip(&stages).skip(1) {
                assert!(c.init().is_some(), "{}: {s} continues the stage before", r.name);
            }
            assert!(
                r.name.starts_with(r.stages[0]),
                "{} starts with its own preset",
                r.name
            );
            assert_eq!(find(r.name).unwrap(), r);
        }
        assert!(find("planner-nope").is_err());
    }
}
