//! `mujoban calibrate DIR`: chooses a trained controller's completion threshold on validation
//! seeds (`mujoban_agent::learned_controller::calibrate`) and writes it to `DIR/acting.toml`,
//! with the table of every threshold tried in `DIR/calibration.md`.

use anyhow::{Context, Result};
use indicatif::{ProgressBar, ProgressStyle};
use mujoban_agent::learned_controller::calibrate::DEFAULT_THRESHOLDS;
use mujoban_agent::learned_controller::{CalibrationConfig, LearnedController, calibrate};
use mujoban_learn::run::StopFlag;
use mujoban_levels::Difficulty;
use mujoban_sim::EnvConfig;

use super::args::parse_time_limit;
use std::path::{Path, PathBuf};

/// Arguments of `mujoban calibrate`.
#[derive(clap::Args)]
pub struct Args {
    /// The controller's model folder (`net.toml`, `weights.bpk`); its `acting.toml` is
    /// replaced.
    dir: PathBuf,
    /// Comma-separated candidate thresholds, each strictly between 0 and 1.
    #[arg(long, value_delimiter = ',', default_values_t = DEFAULT_THRESHOLDS)]
    thresholds: Vec<f32>,
    /// Validation episodes per threshold.
    #[arg(long, default_value_t = 64)]
    episodes: usize,
    /// The difficulty of the validation levels (1-5, or easy / medium / hard).
    #[arg(long, default_value = "hard")]
    difficulty: Difficulty,
    /// The episode limit in seconds of simulated time.
    #[arg(long, default_value_t = 240.0)]
    time_limit: f64,
}

/// Runs the subcommand.
pub fn run(args: Args) -> Result<()> {
    let config = CalibrationConfig {
        thresholds: args.thresholds,
        difficulty: args.difficulty,
        episodes: args.episodes,
        time_limit: parse_time_limit(args.time_limit, &EnvConfig::default())?,
        ..CalibrationConfig::default()
    };
    calibrate_folder(&args.dir, &config, &StopFlag::new())?;
    Ok(())
}

/// Calibrates the controller in `dir` under `config` and writes the result there; `false`
/// (and nothing written) when `stop` was raised first (it is read between thresholds).
pub fn calibrate_folder(dir: &Path, config: &CalibrationConfig, stop: &StopFlag) -> Result<bool> {
    let controller = LearnedController::load(dir)
        .with_context(|| format!("loading the controller in {}", dir.display()))?;
    let bar = ProgressBar::new((config.episodes * config.thresholds.len()) as u64);
    bar.set_style(ProgressStyle::with_template(
        "{bar:40} {pos}/{len} validation episodes, {elapsed} elapsed, eta {eta}",
    )?);
    let calibration = calibrate(&controller, config, &|| bar.inc(1), &|| stop.is_raised())?;
    bar.finish_and_clear();
    let Some(calibration) = calibration else {
        return Ok(false);
    };
    calibration.write(dir)?;
    println!("{}", calibration.markdown());
    println!(
        "threshold {} written to {}",
        calibration.chosen,
        dir.join(mujoban_agent::learned_controller::ACTING_FILE).display()
    );
    Ok(true)
}
