//! How closely a [`Replay`] follows the original's [`Trace`]: the figures of one trace, the
//! checks that make its verdict, and a summary over a trace file.
//!
//! The checks are the fidelity targets (issue 9), each with a limit in [`Tolerances`]:
//! - `speed`: median relative error of the forward speed over the steps where the original
//!   moves at least `min_speed`;
//! - `yaw_end`: heading error at the end, for traces that steer;
//! - `box_cells`: boxes whose final cell differs from the original's;
//! - `rewards`: whether the sequence of non-zero rewards differs;
//! - `solve_step`: relative error of the solve step, for traces the original solved;
//! - `walker_end`: distance between the final walker positions.
//!
//! Everything else in a [`TraceReport`] (speeds at fixed times, yaw-rate errors, box end
//! errors) is shown for diagnosis and does not enter the verdict.

use crate::config::PhysicsConfig;
use crate::error::Result;
use crate::trace::{Replay, Trace, replay};
use crate::world::world_to_cell;
use glam::Vec2;
use serde::{Deserialize, Serialize};

/// Times at which the forward speed is shown, seconds (those inside a trace).
pub const SPEED_TIMES: [f32; 5] = [0.25, 0.5, 1.0, 1.5, 2.0];

/// Limits of the checks of a verdict.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct Tolerances {
    /// Median relative speed error (default 0.10).
    pub speed: f32,
    /// Speed below which a step is left out of the speed error, m/s (default 0.3).
    pub min_speed: f32,
    /// Final heading error of a steering trace, radians (default 0.1).
    pub yaw_end: f32,
    /// Relative error of the solve step (default 0.15).
    pub solve_step: f32,
    /// Final walker position error, metres (default 0.25).
    pub walker_end: f32,
    /// Yaw rate below which a step is left out of the yaw-rate error, rad/s (default 0.5).
    pub min_yaw_rate: f32,
}

impl Default for Tolerances {
    fn default() -> Self {
        Tolerances {
            speed: 0.10,
            min_speed: 0.3,
            yaw_end: 0.1,
            solve_step: 0.15,
            walker_end: 0.25,
            min_yaw_rate: 0.5,
        }
    }
}

/// One check of a verdict: a measured figure against its limit (pass when `measured <= limit`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Check {
    /// Which target (`speed`, `yaw_end`, `box_cells`, `rewards`, `solve_step`, `walker_end`).
    pub name: String,
    /// The measured figure (unit of the target; counts for `box_cells` and `rewards`).
    pub measured: f32,
    /// The limit.
    pub limit: f32,
    /// `measured <= limit`.
    pub pass: bool,
}

/// The forward speed at one time, replay against original.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct SpeedAt {
    /// Time, seconds.
    pub t: f32,
    /// Replay, m/s.
    pub measured: f32,
    /// Original, m/s.
    pub original: f32,
}

/// The comparison of one replay with its trace.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TraceReport {
    /// Trace name.
    pub name: String,
    /// What the trace shows.
    pub what: String,
    /// Control steps compared (both runs have them).
    pub steps: usize,
    /// Forward speed at [`SPEED_TIMES`].
    pub speed_at: Vec<SpeedAt>,
    /// Median and max relative speed error over steps with |v| >= `min_speed` (None if none).
    pub speed_error: Option<[f32; 2]>,
    /// Heading error at the end and its max over the trace, radians.
    pub yaw_error: [f32; 2],
    /// Median and max absolute yaw-rate error over steps with |w| >= `min_yaw_rate`, rad/s.
    pub yaw_rate_error: Option<[f32; 2]>,
    /// Final walker position error, metres.
    pub walker_end_error: f32,
    /// Largest final box position error, metres (0 without boxes).
    pub box_end_error: f32,
    /// Final cell `(row, col)` of each box, replay then original.
    pub box_cells: [Vec<(usize, usize)>; 2],
    /// Non-zero rewards `(step, reward)`, 1-based steps, replay then original.
    pub rewards: [Vec<(usize, f32)>; 2],
    /// Solve step (1-based), replay then original.
    pub solve_step: [Option<usize>; 2],
    /// Whether the replay diverged.
    pub diverged: bool,
    /// The checks of the verdict.
    pub checks: Vec<Check>,
    /// Every check passed.
    pub pass: bool,
}

/// Reports over a whole trace file.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Summary {
    /// The physics that was replayed.
    pub physics: PhysicsConfig,
    /// The tolerances of the checks.
    pub tolerances: Tolerances,
    /// One report per trace, in file order.
    pub traces: Vec<TraceReport>,
    /// Traces that passed every check.
    pub passed: usize,
    /// For each check name, how many traces it failed.
    pub failed_checks: Vec<(String, usize)>,
}

fn wrap(a: f32) -> f32 {
    a.sin().atan2(a.cos())
}

fn median_max(mut v: Vec<f32>) -> Option<[f32; 2]> {
    if v.is_empty() {
        return None;
    }
    v.sort_by(f32::total_cmp);
    let m = v.len() / 2;
    let median = if v.len() % 2 == 1 {
        v[m]
    } else {
        0.5 * (v[m - 1] + v[m])
    };
    Some([median, v[v.len() - 1]])
}

fn nonzero(rewards: impl Iterator<Item = f32>) -> Vec<(usize, f32)> {
    rewards
        .enumerate()
        .filter(|(_, r)| *r != 0.0)
        .map(|(i, r)| (i + 1, r))
        .collect()
}

fn cells(boxes: &[[f32; 3]], w: usize, h: usize) -> Vec<(usize, usize)> {
    boxes
        .iter()
        .map(|b| world_to_cell(Vec2::new(b[0], b[1]), w, h).unwrap_or((usize::MAX, usize::MAX)))
        .collect()
}

fn check(name: &str, measured: f32, limit: f32) -> Check {
    Check {
        name: name.into(),
        measured,
        limit,
        pass: measured <= limit,
    }
}

/// Compares `replay` with the original's `trace`.
pub fn compare(trace: &Trace, replay: &Replay, tol: &Tolerances) -> TraceReport {
    let n = replay.steps.len().min(trace.t.len());
    let speed_at = SPEED_TIMES
        .iter()
        .filter_map(|&t| {
            let i = trace.t.iter().position(|&tt| (tt - t).abs() < 1e-3)?;
            (i < n).then(|| SpeedAt {
                t,
                measured: replay.steps[i].speed_fwd,
                original: trace.speed_fwd[i],
            })
        })
        .collect();
    let speed_error = median_max(
        (0..n)
            .filter(|&i| trace.speed_fwd[i].abs() >= tol.min_speed)
            .map(|i| (replay.steps[i].speed_fwd - trace.speed_fwd[i]).abs() / trace.speed_fwd[i].abs())
            .collect(),
    );
    let yaw_errors: Vec<f32> = (0..n)
        .map(|i| wrap(replay.steps[i].walker_yaw - trace.walker_yaw[i]).abs())
        .collect();
    let yaw_rate_error = median_max(
        (0..n)
            .filter(|&i| trace.yaw_rate[i].abs() >= tol.min_yaw_rate)
            .map(|i| (replay.steps[i].yaw_rate - trace.yaw_rate[i]).abs())
            .collect(),
    );
    let (h, w) = (
        trace.level.len(),
        trace.level.first().map_or(0, |r| r.chars().count()),
    );
    let ours = replay.steps.last();
    let theirs = trace.t.len() - 1;
    let walker_end_error = ours.map_or(f32::INFINITY, |s| {
        Vec2::from(s.walker_xy).distance(Vec2::from(trace.walker_xy[theirs]))
    });
    let our_boxes = ours.map_or(&[][..], |s| &s.boxes_xyz[..]);
    let box_end_error = our_boxes
        .iter()
        .zip(&trace.boxes_xyz[theirs])
        .map(|(a, b)| Vec2::new(a[0] - b[0], a[1] - b[1]).length())
        .fold(0.0, f32::max);
    let box_cells = [cells(our_boxes, w, h), cells(&trace.boxes_xyz[theirs], w, h)];
    let rewards = [
        nonzero(replay.steps.iter().map(|s| s.reward)),
        nonzero(trace.reward.iter().copied()),
    ];
    let solve_step = [replay.solve_step.map(|s| s + 1), trace.last_step.map(|s| s + 1)];

    let mut checks = Vec::new();
    if let Some([median, _]) = speed_error {
        checks.push(check("speed", median, tol.speed));
    }
    if trace.steers() {
        checks.push(check(
            "yaw_end",
            yaw_errors
                .get(n.wrapping_sub(1))
                .copied()
                .unwrap_or(f32::INFINITY),
            tol.yaw_end,
        ));
    }
    let moved = box_cells[0].len().abs_diff(box_cells[1].len())
        + box_cells[0]
            .iter()
            .zip(&box_cells[1])
            .filter(|(a, b)| a != b)
            .count();
    checks.push(check("box_cells", moved as f32, 0.0));
    let same_rewards = rewards[0].iter().map(|r| r.1).eq(rewards[1].iter().map(|r| r.1));
    checks.push(check("rewards", if same_rewards { 0.0 } else { 1.0 }, 0.0));
    if let Some(theirs) = solve_step[1] {
        let err = solve_step[0].map_or(f32::INFINITY, |s| s.abs_diff(theirs) as f32 / theirs as f32);
        checks.push(check("solve_step", err, tol.solve_step));
    }
    checks.push(check("walker_end", walker_end_error, tol.walker_end));
    if replay.diverged {
        checks.push(check("diverged", 1.0, 0.0));
    }
    let pass = checks.iter().all(|c| c.pass);
    TraceReport {
        name: trace.name.clone(),
        what: trace.what.clone(),
        steps: n,
        speed_at,
        speed_error,
        yaw_error: [
            yaw_errors.last().copied().unwrap_or(0.0),
            yaw_errors.iter().copied().fold(0.0, f32::max),
        ],
        yaw_rate_error,
        walker_end_error,
        box_end_error,
        box_cells,
        rewards,
        solve_step,
        diverged: replay.diverged,
        checks,
        pass,
    }
}

/// Replays every trace with `physics` and compares each with the original.
pub fn evaluate(traces: &[Trace], physics: &PhysicsConfig, tol: &Tolerances) -> Result<Summary> {
    let mut reports = Vec::with_capacity(traces.len());
    for t in traces {
        reports.push(compare(t, &replay(t, physics)?, tol));
    }
    let mut failed_checks: Vec<(String, usize)> = Vec::new();
    for c in reports.iter().flat_map(|r| &r.checks).filter(|c| !c.pass) {
        match failed_checks.iter_mut().find(|(n, _)| *n == c.name) {
            Some((_, k)) => *k += 1,
            None => failed_checks.push((c.name.clone(), 1)),
        }
    }
    Ok(Summary {
        physics: *physics,
        tolerances: *tol,
        passed: reports.iter().filter(|r| r.pass).count(),
        traces: reports,
        failed_checks,
    })
}

fn pct(x: Option<[f32; 2]>) -> String {
    x.map_or("-".into(), |[m, x]| format!("{:.1}/{:.1}%", 100.0 * m, 100.0 * x))
}

fn steps(x: Option<usize>) -> String {
    x.map_or("-".into(), |s| s.to_string())
}

/// One line per trace: verdict, speed error (median/max), speeds at fixed times (replay/
/// original), yaw error (end/max), yaw-rate error (median/max), walker and box end errors,
/// box cells, rewards and solve step (replay/original), and the failed checks.
impl std::fmt::Display for TraceReport {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let verdict = if self.pass { "pass" } else { "FAIL" };
        let at: Vec<String> = self
            .speed_at
            .iter()
            .map(|s| format!("{:.2}/{:.2}", s.measured, s.original))
            .collect();
        let rate = self
            .yaw_rate_error
            .map_or("-".into(), |[m, x]| format!("{m:.2}/{x:.2}"));
        let cells = if self.box_cells[0] == self.box_cells[1] {
            "same"
        } else {
            "DIFF"
        };
        let r = |v: &[(usize, f32)]| {
            v.iter()
                .map(|(i, r)| format!("{r:+}@{i}"))
                .collect::<Vec<_>>()
                .join(",")
        };
        let failed: Vec<&str> = self
            .checks
            .iter()
            .filter(|c| !c.pass)
            .map(|c| c.name.as_str())
            .collect();
        write!(
            f,
            "{:<32} {verdict} speed {} v[{}] yaw {:.3}/{:.3} rad rate {rate} rad/s walker {:.3} m box {:.3} m \
             cells {cells} rewards [{}]/[{}] solve {}/{}",
            self.name,
            pct(self.speed_error),
            at.join(" "),
            self.yaw_error[0],
            self.yaw_error[1],
            self.walker_end_error,
            self.box_end_error,
            r(&self.rewards[0]),
            r(&self.rewards[1]),
            steps(self.solve_step[0]),
            steps(self.solve_step[1]),
        )?;
        if !failed.is_empty() {
            write!(f, " failed: {}", failed.join(","))?;
        }
        Ok(())
    }
}

/// The per-trace lines, then the count of traces that passed and of each failed check.
impl std::fmt::Display for Summary {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        for r in &self.traces {
            writeln!(f, "{r}")?;
        }
        let failed: Vec<String> = self
            .failed_checks
            .iter()
            .map(|(n, k)| format!("{n} {k}"))
            .collect();
        write!(
            f,
            "summary: {}/{} traces pass; failed checks: {}",
            self.passed,
            self.traces.len(),
            if failed.is_empty() {
                "none".into()
            } else {
                failed.join(", ")
            }
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn median_of_even_and_odd_lists() {
        assert_eq!(median_max(vec![3.0, 1.0, 2.0]), Some([2.0, 3.0]));
        assert_eq!(median_max(vec![4.0, 1.0, 2.0, 3.0]), Some([2.5, 4.0]));
        assert_eq!(median_max(vec![]), None);
        assert!((wrap(2.0 * std::f32::consts::PI + 0.1) - 0.1).abs() < 1e-5);
    }
}
