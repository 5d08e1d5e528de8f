//! Reference traces of the original Mujoban and their replay in this world.
//!
//! A trace file (JSON) holds scripted runs of the original (dm_control / MuJoCo): the level, the
//! walker's start (heading and an optional offset), the action of every 0.05 s control step,
//! and what the original measured after each step. [`replay`] runs the same actions here and
//! records the same quantities, so that [`crate::fidelity`] can compare the two. Conventions of
//! the original, which differ from ours and are converted here once:
//! - `heading0` is the steer-joint angle: positive turns clockwise, so our yaw is `-heading0`;
//! - `place` is an offset in metres added to the walker's start (the centre of the `@` cell);
//! - a trace that ends in a solve stores `last_step` (0-based) and actions up to it only.

use crate::config::{EnvConfig, PhysicsConfig};
use crate::error::{Error, Result};
use crate::pads;
use crate::world::{Health, World};
use glam::Vec2;
use serde::{Deserialize, Serialize};

/// How many more steps than the original's solve a replay may take, as a fraction of the
/// original's steps: a replay that is a few steps slower keeps applying the last action this
/// long before its solve step is judged (reference README).
pub const SOLVE_GRACE: f32 = 0.15;

/// A trace file: where it was recorded and its traces.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TraceFile {
    /// What recorded the traces (engine, versions, walker, time steps).
    #[serde(default)]
    pub source: String,
    /// The traces, in file order.
    pub traces: Vec<Trace>,
}

/// One scripted run of the original and what it measured after each control step.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Trace {
    /// Unique name.
    pub name: String,
    /// What the trace shows (empty if not given).
    #[serde(default)]
    pub what: String,
    /// Whether the grid pegs are present.
    pub pegs: bool,
    /// The original's steer-joint angle at start, radians (positive = clockwise).
    pub heading0: f32,
    /// Offset of the walker from the centre of the `@` cell at start, metres (default 0).
    #[serde(default)]
    pub place: [f32; 2],
    /// The level, one string per row (`#` wall, `@` walker, `$` box, `.` target).
    pub level: Vec<String>,
    /// Control step of the recording, seconds (must equal the replay's).
    pub control_dt: f32,
    /// `[roll, steer]` of each control step.
    pub actions: Vec<[f32; 2]>,
    /// Time after each step, seconds.
    pub t: Vec<f32>,
    /// Walker centre after each step, metres.
    pub walker_xy: Vec<[f32; 2]>,
    /// Walker heading (direction of the face) after each step, radians.
    pub walker_yaw: Vec<f32>,
    /// Forward velocimeter after each step, m/s.
    pub speed_fwd: Vec<f32>,
    /// Gyro z (head frame) after each step, rad/s.
    pub yaw_rate: Vec<f32>,
    /// Box centres after each step, metres, in level order.
    pub boxes_xyz: Vec<Vec<[f32; 3]>>,
    /// Reward of each step.
    pub reward: Vec<f32>,
    /// Index (0-based) of the step that solved the level, if it was solved.
    #[serde(default)]
    pub last_step: Option<usize>,
}

/// What the replay measured after one control step (same quantities as a [`Trace`] step).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ReplayStep {
    /// Walker centre, metres.
    pub walker_xy: [f32; 2],
    /// Walker heading, radians.
    pub walker_yaw: f32,
    /// Forward velocimeter, m/s.
    pub speed_fwd: f32,
    /// Gyro z, rad/s.
    pub yaw_rate: f32,
    /// Box centres, metres.
    pub boxes_xyz: Vec<[f32; 3]>,
    /// Reward of the step.
    pub reward: f32,
}

/// A replayed trace: one [`ReplayStep`] per control step taken.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Replay {
    /// The steps, in order; stops at a solve or a divergence.
    pub steps: Vec<ReplayStep>,
    /// Index (0-based) of the step that solved the level, if it was solved.
    pub solve_step: Option<usize>,
    /// Whether the physics diverged (the replay stopped there).
    pub diverged: bool,
}

impl TraceFile {
    /// Parses a trace file from JSON text and checks every trace; `origin` names it in errors.
    pub fn from_json(text: &str, origin: &str) -> Result<TraceFile> {
        let file: TraceFile = serde_json::from_str(text).map_err(|e| Error::Trace {
            name: origin.to_string(),
            reason: e.to_string(),
        })?;
        for t in &file.traces {
            t.validate()?;
        }
        Ok(file)
    }
}

impl Trace {
    fn error(&self, reason: impl Into<String>) -> Error {
        Error::Trace {
            name: self.name.clone(),
            reason: reason.into(),
        }
    }

    /// Checks that the per-step arrays agree in length and the values are usable.
    pub fn validate(&self) -> Result<()> {
        let n = self.t.len();
        let lens = [
            ("actions", self.actions.len()),
            ("walker_xy", self.walker_xy.len()),
            ("walker_yaw", self.walker_yaw.len()),
            ("speed_fwd", self.speed_fwd.len()),
            ("yaw_rate", self.yaw_rate.len()),
            ("boxes_xyz", self.boxes_xyz.len()),
            ("reward", self.reward.len()),
        ];
        if n == 0 {
            return Err(self.error("no steps"));
        }
        if let Some((field, len)) = lens.iter().find(|(_, len)| *len != n) {
            return Err(self.error(format!("{field} has {len} steps, t has {n}")));
        }
        if let Some(s) = self.last_step
            && s + 1 != n
        {
            return Err(self.error(format!("last_step {s} is not the last of {n} steps")));
        }
        let finite = self
            .actions
            .iter()
            .flatten()
            .chain(&self.place)
            .all(|x| x.is_finite());
        if !finite || !self.heading0.is_finite() {
            return Err(self.error("non-finite action, place or heading0"));
        }
        Ok(())
    }

    /// The level text (rows joined by newlines).
    pub fn level_text(&self) -> String {
        let mut s = self.level.join("\n");
        s.push('\n');
        s
    }

    /// Whether any step steers (the trace is judged on its final heading).
    pub fn steers(&self) -> bool {
        self.actions.iter().any(|a| a[1] != 0.0)
    }
}

/// Replays `trace` with `physics`: builds its world, places the walker, applies each stored
/// action for one control step and records what the original recorded. A trace that the
/// original solved gets up to [`SOLVE_GRACE`] more steps of its last action to solve.
pub fn replay(trace: &Trace, physics: &PhysicsConfig) -> Result<Replay> {
    trace.validate()?;
    let level = mujoban_levels::parse_level(&trace.level_text(), &trace.name)?;
    let config = EnvConfig {
        pegs: trace.pegs,
        control_dt: trace.control_dt,
        physics: *physics,
        ..EnvConfig::default()
    };
    let substeps = config.validate()?;
    let mut world = World::new(&level, &config, -trace.heading0);
    world.offset_walker(Vec2::from(trace.place));
    let mut was = vec![false; world.pads().len()];
    pads::evaluate(
        world.box_positions(),
        world.pads(),
        config.pad_tolerance,
        &mut was,
    );
    let mut now = was.clone();

    let n = trace.actions.len();
    let extra = if trace.last_step.is_some() {
        (n as f32 * SOLVE_GRACE).ceil() as usize
    } else {
        0
    };
    let mut out = Replay {
        steps: Vec::with_capacity(n + extra),
        solve_step: None,
        diverged: false,
    };
    let dt = physics.substep;
    for i in 0..n + extra {
        let a = trace.actions[i.min(n - 1)];
        let action = [a[0].clamp(-1.0, 1.0), a[1].clamp(-1.0, 1.0)];
        for _ in 0..substeps {
            world.substep(&action, dt);
        }
        if world.health() != Health::Ok {
            out.diverged = true;
            break;
        }
        let solved = pads::evaluate(
            world.box_positions(),
            world.pads(),
            config.pad_tolerance,
            &mut now,
        ) == now.len();
        let reward = pads::reward(&was, &now);
        std::mem::swap(&mut was, &mut now);
        let s = world.walker().state(&world.physics);
        let proprio = world.walker().proprio(&world.physics);
        out.steps.push(ReplayStep {
            walker_xy: [s.position.x, s.position.y],
            walker_yaw: s.yaw,
            speed_fwd: proprio[0],
            yaw_rate: proprio[5],
            boxes_xyz: world.box_positions().map(|b| b.to_array()).collect(),
            reward,
        });
        if solved {
            out.solve_step = Some(i);
            break;
        }
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn trace(actions: Vec<[f32; 2]>) -> Trace {
        let n = actions.len();
        Trace {
            name: "t".into(),
            what: String::new(),
            pegs: false,
            heading0: 0.0,
            place: [0.0, 0.0],
            level: ["#####", "#@ .#", "#  $#", "#####"].map(String::from).to_vec(),
            control_dt: 0.05,
            actions,
            t: (1..=n).map(|i| i as f32 * 0.05).collect(),
            walker_xy: vec![[0.0; 2]; n],
            walker_yaw: vec![0.0; n],
            speed_fwd: vec![0.0; n],
            yaw_rate: vec![0.0; n],
            boxes_xyz: vec![vec![[0.0; 3]]; n],
            reward: vec![0.0; n],
            last_step: None,
        }
    }

    #[test]
    fn mismatched_arrays_and_bad_json_are_typed_errors() {
        let mut t = trace(vec![[0.0, 0.0]; 3]);
        t.reward.pop();
        assert!(matches!(t.validate(), Err(Error::Trace { .. })));
        assert!(matches!(
            TraceFile::from_json("{\"traces\": 3}", "x.json"),
            Err(Error::Trace { .. })
        ));
    }

    #[test]
    fn replay_applies_heading_and_place_and_records_every_step() {
        let mut t = trace(vec![[0.0, 0.0]; 4]);
        t.heading0 = 0.5;
        t.place = [0.1, -0.05];
        let r = replay(&t, &PhysicsConfig::default()).unwrap();
        assert_eq!(r.steps.len(), 4);
        let s = &r.steps[3];
        // Cell (1, 1) of a 5x4 grid is at (-1, 0.5).
        assert!((s.walker_xy[0] + 0.9).abs() < 1e-3 && (s.walker_xy[1] - 0.45).abs() < 1e-3);
        assert!((s.walker_yaw + 0.5).abs() < 1e-3, "yaw {}", s.walker_yaw);
        assert_eq!(r.solve_step, None);
    }
}
