//! Choosing a trained controller's completion threshold (its [`ActingConfig`]) on validation
//! seeds: the oracle planner and the controller play the same validation episodes once per
//! candidate threshold, and the threshold that completes the largest share of instructions
//! wins. Evaluation seeds are never played here, so the figures measured on them afterwards
//! are not fitted to.

use super::acting::{ACTING_FILE, ActingConfig};
use super::controller::LearnedController;
use crate::error::{Error, Result};
use crate::eval::{EvalConfig, InstructionRates, SeedSet, evaluate};
use crate::oracle::OraclePlanner;
use mujoban_levels::Difficulty;
use mujoban_sim::TimeLimit;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// The thresholds tried by default: the prior 0.5 and those tried for the shipped weights.
pub const DEFAULT_THRESHOLDS: [f32; 7] = [0.5, 0.72, 0.85, 0.93, 0.95, 0.97, 0.99];

/// What a calibration plays.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CalibrationConfig {
    /// The candidate thresholds (each strictly between 0 and 1).
    pub thresholds: Vec<f32>,
    /// The difficulty of the validation levels (default hard, the training difficulty).
    pub difficulty: Difficulty,
    /// Validation episodes per threshold (default 64).
    pub episodes: usize,
    /// The episode limit (default the protocol's 240 s).
    pub time_limit: TimeLimit,
    /// Slots of the batched environment (default 16; results do not depend on it).
    pub batch: usize,
}

impl Default for CalibrationConfig {
    fn default() -> Self {
        CalibrationConfig {
            thresholds: DEFAULT_THRESHOLDS.to_vec(),
            difficulty: Difficulty::Hard,
            episodes: 64,
            time_limit: TimeLimit::EVAL,
            batch: 16,
        }
    }
}

/// One threshold's validation figures.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CalibrationRow {
    /// The threshold played.
    pub threshold: f32,
    /// Share of the episodes solved.
    pub solved: f64,
    /// Instructions issued, completed, timed out, premature, missed.
    pub instructions: [u64; 5],
    /// Wall-clock seconds of the evaluation.
    pub wall_seconds: f64,
}

impl CalibrationRow {
    fn rates(&self) -> InstructionRates {
        InstructionRates::from_counts(self.instructions)
    }
}

/// The figures of every threshold and the one chosen.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Calibration {
    /// What was played.
    pub config: CalibrationConfig,
    /// One row per threshold, in the order tried.
    pub rows: Vec<CalibrationRow>,
    /// The chosen threshold ([`best_threshold`] of the rows).
    pub chosen: f32,
}

/// The threshold whose row completed the largest share of instructions; a tie goes to the
/// earlier row. `None` without rows.
pub fn best_threshold(rows: &[CalibrationRow]) -> Option<f32> {
    let mut best: Option<(&CalibrationRow, f64)> = None;
    for row in rows {
        let c = row.rates().completion;
        if best.is_none_or(|(_, b)| c > b) {
            best = Some((row, c));
        }
    }
    best.map(|(row, _)| row.threshold)
}

/// Plays `controller` (whatever threshold it carries is replaced) with the oracle planner on
/// the validation seeds of `config` once per threshold; `progress` is called after each
/// episode. `stop` is asked before each threshold: once it says so, the calibration ends
/// without a result (`None`).
pub fn calibrate(
    controller: &LearnedController,
    config: &CalibrationConfig,
    progress: &(dyn Fn() + Sync),
    stop: &dyn Fn() -> bool,
) -> Result<Option<Calibration>> {
    if config.thresholds.is_empty() {
        return Err(Error::Config("calibration needs at least one threshold".into()));
    }
    let eval = EvalConfig {
        difficulties: vec![config.difficulty],
        episodes: config.episodes,
        time_limit: config.time_limit,
        seeds: SeedSet::Validation,
        batch: config.batch,
        ..EvalConfig::default()
    };
    let mut rows = Vec::with_capacity(config.thresholds.len());
    for &threshold in &config.thresholds {
        if stop() {
            return Ok(None);
        }
        let acting = ActingConfig {
            completion_threshold: threshold,
        };
        acting.validate().map_err(Error::Config)?;
        let mut agent = controller.clone().with_acting(acting).into_agent(
            "true/oracle/learned",
            Box::new(|| Box::new(OraclePlanner::default())),
        );
        let report = evaluate(&mut agent, &eval, progress)?;
        let d = &report.difficulties[0];
        rows.push(CalibrationRow {
            threshold,
            solved: d.success_rate,
            instructions: d.instructions,
            wall_seconds: report.wall_seconds,
        });
    }
    let chosen = best_threshold(&rows).expect("at least one row");
    Ok(Some(Calibration {
        config: config.clone(),
        rows,
        chosen,
    }))
}

impl Calibration {
    /// A Markdown table of the rows, the chosen one in bold.
    pub fn markdown(&self) -> String {
        let c = &self.config;
        let mut s = format!(
            "# Completion threshold, chosen on validation seeds\n\n\
             {} validation episodes (bit 62 set, bit 63 clear) of difficulty {} per threshold, \
             {} control steps each, the oracle planner; the threshold that completes the largest \
             share of instructions is chosen.\n\n\
             | threshold | solved | instructions completed | predictor precision | predictor recall | issued / timed out / premature / missed | wall s |\n\
             |---|---|---|---|---|---|---|\n",
            c.episodes,
            c.difficulty.number(),
            c.time_limit.steps()
        );
        for row in &self.rows {
            let r = row.rates();
            let [issued, _, timed_out, premature, missed] = row.instructions;
            let mark = if row.threshold == self.chosen { "**" } else { "" };
            s.push_str(&format!(
                "| {mark}{}{mark} | {:.2}% | {:.2}% | {:.2}% | {:.2}% | {issued} / {timed_out} / {premature} / {missed} | {:.1} |\n",
                row.threshold,
                100.0 * row.solved,
                100.0 * r.completion,
                100.0 * r.precision,
                100.0 * r.recall,
                row.wall_seconds
            ));
        }
        s
    }

    /// Writes the chosen threshold as `dir/acting.toml` and the table as
    /// `dir/calibration.md` (each through a temporary file and a rename).
    pub fn write(&self, dir: &Path) -> Result<()> {
        let acting = ActingConfig {
            completion_threshold: self.chosen,
        };
        let text = format!(
            "# The completion threshold chosen on validation seeds (calibration.md).\n{}",
            toml::to_string(&acting).map_err(|e| Error::Model(e.to_string()))?
        );
        write_atomic(&dir.join(ACTING_FILE), &text)?;
        write_atomic(&dir.join("calibration.md"), &self.markdown())
    }
}

fn write_atomic(path: &Path, text: &str) -> Result<()> {
    mujoban_learn::run::write_atomic(path, text.as_bytes())
        .map_err(|e| Error::Model(format!("{}: {e}", path.display())))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row(threshold: f32, completed: u64, timed_out: u64, premature: u64) -> CalibrationRow {
        CalibrationRow {
            threshold,
            solved: 1.0,
            instructions: [completed + timed_out, completed, timed_out, premature, 0],
            wall_seconds: 0.0,
        }
    }

    #[test]
    fn the_threshold_that_completes_most_instructions_wins() {
        // 0.5: 90 true of 100 ended; 0.72: 93 of 100; 0.85: 93 of 100 as well (a tie).
        let rows = [row(0.5, 95, 5, 5), row(0.72, 95, 5, 2), row(0.85, 93, 7, 0)];
        assert_eq!(
            best_threshold(&rows),
            Some(0.72),
            "the tie goes to the earlier row"
        );
        assert_eq!(best_threshold(&rows[..1]), Some(0.5));
        assert_eq!(best_threshold(&[]), None);
    }

    #[test]
    fn the_chosen_threshold_is_written_where_the_controller_reads_it() {
        let dir = std::env::temp_dir().join(format!("mujoban-calibrate-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        let rows = vec![row(0.5, 95, 5, 5), row(0.85, 97, 3, 1)];
        let c = Calibration {
            config: CalibrationConfig::default(),
            chosen: best_threshold(&rows).unwrap(),
            rows,
        };
        c.write(&dir).unwrap();
        assert_eq!(ActingConfig::load(&dir).unwrap().completion_threshold, 0.85);
        let md = std::fs::read_to_string(dir.join("calibration.md")).unwrap();
        assert!(md.contains("| **0.85** |") && md.contains("| 0.5 |"), "{md}");
    }
}
