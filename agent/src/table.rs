//! The paper's results table (AGENT.md section 7): every agent configuration of the paper that
//! this project builds, evaluated with the paper's protocol (easy, medium and hard levels, 240 s),
//! with the paper's figures beside ours and the failure kinds of each row.

use crate::error::{Error, Result};
use crate::eval::{EvalConfig, EvalReport, evaluate};
use crate::registry::{AgentSpec, ControllerKind, PerceptionKind, PlannerKind, build_agent};
use mujoban_levels::Difficulty;
use serde::{Deserialize, Serialize};
use std::time::Instant;

/// The difficulties of the paper's columns, in order.
pub const TABLE_DIFFICULTIES: [Difficulty; 3] = [Difficulty::Easy, Difficulty::Medium, Difficulty::Hard];

/// What the paper reports for one configuration.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct PaperFigures {
    /// Mean episode reward on hard levels, where reported.
    pub reward_hard: Option<f64>,
    /// Success rates (fractions) on easy, medium and hard levels.
    pub success: [f64; 3],
}

/// One configuration of the table.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct TableRow {
    /// Short name, also the `--rows` key.
    pub key: &'static str,
    /// Description as in the paper's table.
    pub name: &'static str,
    /// The agent, where this project builds the configuration.
    pub spec: Option<AgentSpec>,
    /// The paper's figures, where the paper has the configuration.
    pub paper: Option<PaperFigures>,
}

const fn spec(p: PerceptionKind, q: PlannerKind, c: ControllerKind) -> Option<AgentSpec> {
    Some(AgentSpec {
        perception: p,
        planner: q,
        controller: c,
    })
}

const fn paper(reward_hard: Option<f64>, easy: f64, medium: f64, hard: f64) -> Option<PaperFigures> {
    Some(PaperFigures {
        reward_hard,
        success: [easy, medium, hard],
    })
}

/// The rows, in the paper's order (AGENT.md section 7), after this project's classical agent.
pub const ROWS: [TableRow; 6] = [
    TableRow {
        key: "classical",
        name: "classical (solver + scripted controller; not in the paper)",
        spec: Some(AgentSpec::CLASSICAL),
        paper: None,
    },
    TableRow {
        key: "oracle-learned",
        name: "modular: oracle planner + learned controller",
        spec: spec(PerceptionKind::True, PlannerKind::Oracle, ControllerKind::Learned),
        paper: paper(Some(13.3), 1.0, 0.979, 0.943),
    },
    TableRow {
        key: "true-learned-learned",
        name: "modular: true perception + learned planner + learned controller",
        spec: spec(
            PerceptionKind::True,
            PlannerKind::Learned,
            ControllerKind::Learned,
        ),
        paper: paper(Some(11.8), 1.0, 0.90, 0.818),
    },
    TableRow {
        key: "all-learned",
        name: "modular: all learned",
        spec: Some(AgentSpec::ALL_LEARNED),
        paper: paper(Some(11.4), 0.902, 0.787, 0.787),
    },
    TableRow {
        key: "monolithic",
        name: "monolithic MPO (best variant)",
        spec: None,
        paper: paper(Some(1.6), 0.516, 0.068, 0.015),
    },
    TableRow {
        key: "ant-ball",
        name: "ant controller + ball planner (true state)",
        spec: None,
        paper: paper(None, 0.996, 0.831, 0.737),
    },
];

/// What became of one row.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum RowOutcome {
    /// Evaluated.
    Evaluated(Box<EvalReport>),
    /// Not evaluated, and why (a module not trained, not selected, or a configuration this
    /// project does not build).
    Skipped(String),
}

/// The evaluated table.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Table {
    /// Episodes per difficulty, time limit and the rest, shared by every row.
    pub config: EvalConfig,
    /// Each row with its outcome, in [`ROWS`] order.
    pub rows: Vec<(TableRow, RowOutcome)>,
    /// Wall-clock seconds for the whole table.
    pub wall_seconds: f64,
}

/// The keys of [`ROWS`], comma-separated (for help texts and errors).
pub fn row_keys() -> String {
    ROWS.iter().map(|r| r.key).collect::<Vec<_>>().join(", ")
}

/// Checks that every key names a row; an unknown one is [`Error::UnknownModule`].
pub fn check_keys(keys: &[String]) -> Result<()> {
    for k in keys {
        if !ROWS.iter().any(|r| r.key == k) {
            return Err(Error::UnknownModule {
                what: "table row",
                name: k.clone(),
                options: row_keys(),
            });
        }
    }
    Ok(())
}

/// How many rows [`evaluate_table`] will run: those selected (all when `only` is empty) that
/// this project builds. A selected row whose modules are not trained still counts.
pub fn rows_to_run(only: &[String]) -> usize {
    ROWS.iter()
        .filter(|r| r.spec.is_some() && (only.is_empty() || only.iter().any(|k| k == r.key)))
        .count()
}

/// Evaluates every row selected by `only` (every row when empty) under `config`, whose
/// difficulties are replaced by the paper's three. A row whose module is not trained is
/// skipped with the reason; any other error stops the table. `progress` is called
/// after each episode.
pub fn evaluate_table(config: &EvalConfig, only: &[String], progress: &(dyn Fn() + Sync)) -> Result<Table> {
    check_keys(only)?;
    let config = EvalConfig {
        difficulties: TABLE_DIFFICULTIES.to_vec(),
        level_set: None,
        ..config.clone()
    };
    let start = Instant::now();
    let mut rows = Vec::with_capacity(ROWS.len());
    for row in ROWS {
        let selected = only.is_empty() || only.iter().any(|k| k == row.key);
        let outcome = match row.spec {
            None => RowOutcome::Skipped("not built in this project".into()),
            Some(_) if !selected => RowOutcome::Skipped("not selected (`--rows`)".into()),
            Some(spec) => match build_agent(spec) {
                Ok(mut agent) => {
                    RowOutcome::Evaluated(Box::new(evaluate(agent.as_mut(), &config, progress)?))
                }
                Err(e @ Error::NotTrained { .. }) => RowOutcome::Skipped(e.to_string()),
                Err(e) => return Err(e),
            },
        };
        rows.push((row, outcome));
    }
    Ok(Table {
        config,
        rows,
        wall_seconds: start.elapsed().as_secs_f64(),
    })
}

impl Table {
    /// The table as Markdown: ours beside the paper's per difficulty, reward on hard, failure
    /// kinds, then the skipped rows with their reasons.
    pub fn markdown(&self) -> String {
        let pct = |x: f64| format!("{:.1}%", 100.0 * x);
        let mut s = format!(
            "{} episodes per difficulty (the paper: 512), time limit {} steps ({:.0} s), {:.1} s wall.\n\n",
            self.config.episodes,
            self.config.time_limit.steps(),
            self.config.time_limit.seconds(self.config.env.control_dt),
            self.wall_seconds
        );
        s.push_str("| configuration | agent | reward hard (ours) | reward hard (paper) | easy (ours) | easy (paper) | medium (ours) | medium (paper) | hard (ours) | hard (paper) | failures (ours: easy / medium / hard) | wall s |\n");
        s.push_str("|---|---|---|---|---|---|---|---|---|---|---|---|\n");
        for (row, outcome) in &self.rows {
            let agent = row.spec.map_or("-".to_string(), |a| format!("`{a}`"));
            let paper_reward = row
                .paper
                .and_then(|p| p.reward_hard)
                .map_or("-".to_string(), |r| format!("{r:.1}"));
            let paper_success = |i: usize| row.paper.map_or("-".to_string(), |p| pct(p.success[i]));
            let (reward, ours, failures, wall) = match outcome {
                RowOutcome::Evaluated(report) => {
                    let by = |d: Difficulty| report.difficulties.iter().find(|r| r.difficulty == Some(d));
                    let reward = by(Difficulty::Hard).map_or("-".to_string(), |h| {
                        format!("{:.1} +- {:.1}", h.reward_mean, h.reward_std)
                    });
                    let ours: Vec<String> = TABLE_DIFFICULTIES
                        .iter()
                        .map(|&d| by(d).map_or("-".to_string(), |r| pct(r.success_rate)))
                        .collect();
                    let failures = TABLE_DIFFICULTIES
                        .iter()
                        .map(|&d| {
                            by(d).map_or("-".to_string(), |r| {
                                if r.failures.is_empty() {
                                    "none".to_string()
                                } else {
                                    r.failures
                                        .iter()
                                        .map(|(f, c)| format!("{} {c}", f.label()))
                                        .collect::<Vec<_>>()
                                        .join(", ")
                                }
                            })
                        })
                        .collect::<Vec<_>>()
                        .join(" / ");
                    (reward, ours, failures, format!("{:.0}", report.wall_seconds))
                }
                RowOutcome::Skipped(_) => (
                    "-".to_string(),
                    vec!["-".to_string(); 3],
                    "-".to_string(),
                    "-".to_string(),
                ),
            };
            s.push_str(&format!(
                "| {} | {agent} | {reward} | {paper_reward} | {} | {} | {} | {} | {} | {} | {failures} | {wall} |\n",
                row.name,
                ours[0],
                paper_success(0),
                ours[1],
                paper_success(1),
                ours[2],
                paper_success(2),
            ));
        }
        let skipped: Vec<String> = self
            .rows
            .iter()
            .filter_map(|(row, outcome)| match outcome {
                RowOutcome::Skipped(why) => Some(format!("- {}: {why}\n", row.name)),
                RowOutcome::Evaluated(_) => None,
            })
            .collect();
        if !skipped.is_empty() {
            s.push_str("\nNot evaluated:\n\n");
            s.extend(skipped);
        }
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_row_has_a_distinct_key_and_the_paper_rows_match_agent_md() {
        let keys: std::collections::HashSet<_> = ROWS.iter().map(|r| r.key).collect();
        assert_eq!(keys.len(), ROWS.len());
        let all = ROWS.iter().find(|r| r.key == "all-learned").unwrap();
        assert_eq!(all.paper.unwrap().success, [0.902, 0.787, 0.787]);
        assert!(ROWS.iter().any(|r| r.spec == Some(AgentSpec::CLASSICAL)));
    }

    #[test]
    fn unknown_row_keys_are_an_error_naming_the_options() {
        let err = check_keys(&["classical".into(), "nope".into()]).unwrap_err();
        let msg = err.to_string();
        assert!(msg.contains("nope") && msg.contains("oracle-learned"), "{msg}");
        assert_eq!(rows_to_run(&["classical".into(), "monolithic".into()]), 1);
        assert_eq!(rows_to_run(&[]), 4);
    }
}
