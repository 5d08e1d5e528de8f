//! Environment configuration: plain serde structs with defaults, validated once into
//! [`Error::InvalidConfig`].

use crate::error::{Error, Result};
use crate::time_limit::TimeLimit;
use mujoban_levels::Difficulty;
use serde::{Deserialize, Serialize};
use std::path::PathBuf;

/// Control step of the original (WORLD.md section 6), seconds.
pub const CONTROL_DT: f32 = 0.05;
/// Default physics substep, seconds (1/60 s, 3 substeps per control step): a finer one does
/// not change the fidelity verdicts enough to pay for itself (trade-off table in
/// `sim/README.md`).
pub const DEFAULT_SUBSTEP: f32 = 1.0 / 60.0;
/// Default rapier solver iterations per substep.
///
/// Tuned with friction solved in every iteration: 3 x [`DEFAULT_PGS_ITERATIONS`] meets as many
/// fidelity targets as 4 x 12 at about the old cost of 4 x 12 with friction in the relaxation
/// sweep only; 2 x 12 is cheaper but drags an off-centre pushed box further sideways than the
/// scripted controller's tests allow (table in `sim/README.md`).
pub const DEFAULT_SOLVER_ITERATIONS: usize = 3;
/// Default rapier relaxation (unbiased) sweeps per solver iteration.
///
/// Tuned: the second sweep removes the position-correction velocity left after an impact
/// with a peg or a box; one sweep leaves the walker bouncing where the original stops.
pub const DEFAULT_STABILIZATION_ITERATIONS: usize = 2;
/// Default rapier internal PGS iterations per solver iteration.
///
/// Tuned: the ball (0.016 kg m^2) hangs on a 21 kg head through a joint while its contact
/// friction drives the whole walker; rapier's projected Gauss-Seidel needs many sweeps to
/// pass the drive through that badly conditioned chain. With too few, the full-throttle speed
/// at 0.2 s falls 15-40% short of the original (table in `sim/README.md`).
pub const DEFAULT_PGS_ITERATIONS: usize = 12;
/// Side of the square arena every level is padded to, cells (WORLD.md section 10).
pub const ARENA_SIZE: usize = mujoban_levels::difficulty::PADDED_SIZE;

/// Which body the agent drives.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum WalkerKind {
    /// dm_control's `RollingBallWithHead`: actions `[roll, steer]` (WORLD.md section 5).
    #[default]
    RollingBall,
    /// `JumpingBallWithHead`: actions `[roll, steer, kick]`; the kick lets the ball hop.
    JumpingBall,
}

/// Where the levels of the episodes come from.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum LevelSource {
    /// Generated levels of one of the paper's difficulties, one per episode seed.
    Generated {
        /// Difficulty 1 (5x5, 1 box) to 5 (10x10, 4 boxes), WORLD.md section 10.
        difficulty: Difficulty,
    },
    /// A directory of Boxoban files; each episode samples one level from the episode seed.
    Boxoban {
        /// The directory (all files in it, sorted by name, are read).
        dir: PathBuf,
    },
    /// A file of one or more levels in Sokoban text format; one is sampled per episode.
    File {
        /// The file.
        path: PathBuf,
    },
    /// Levels given as text (several separated by blank lines); one is sampled per episode.
    Inline {
        /// The level text.
        text: String,
    },
}

impl Default for LevelSource {
    fn default() -> Self {
        LevelSource::Generated {
            difficulty: Difficulty::Hard,
        }
    }
}

/// Physics parameters of the world (rapier3d).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct PhysicsConfig {
    /// Physics substep, seconds (default [`DEFAULT_SUBSTEP`]); the control step must be an
    /// integer multiple of it.
    pub substep: f32,
    /// Rapier solver iterations per substep (default [`DEFAULT_SOLVER_ITERATIONS`] = 3).
    pub solver_iterations: usize,
    /// Rapier internal PGS iterations per solver iteration (default
    /// [`DEFAULT_PGS_ITERATIONS`] = 12).
    pub pgs_iterations: usize,
    /// Rapier relaxation sweeps per solver iteration (default
    /// [`DEFAULT_STABILIZATION_ITERATIONS`] = 2).
    pub stabilization_iterations: usize,
    /// Whether bodies at rest may sleep (default true; a large speed-up, no effect on results
    /// other than skipping bodies that do not move).
    pub sleeping: bool,
}

impl Default for PhysicsConfig {
    fn default() -> Self {
        PhysicsConfig {
            substep: DEFAULT_SUBSTEP,
            solver_iterations: DEFAULT_SOLVER_ITERATIONS,
            pgs_iterations: DEFAULT_PGS_ITERATIONS,
            stabilization_iterations: DEFAULT_STABILIZATION_ITERATIONS,
            sleeping: true,
        }
    }
}

/// Everything that defines an environment; validated by [`EnvConfig::validate`].
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct EnvConfig {
    /// The walker (default [`WalkerKind::RollingBall`]).
    pub walker: WalkerKind,
    /// Whether the 81 grid pegs are present (default true: the "peg" Mujoban).
    pub pegs: bool,
    /// Where levels come from (default generated difficulty 5).
    pub level: LevelSource,
    /// Control step, seconds (default [`CONTROL_DT`] = 0.05).
    pub control_dt: f32,
    /// Episode length limit, a truncation (default [`TimeLimit::TRAIN`] = 900 steps;
    /// [`TimeLimit::EVAL`] = 4800 for evaluation).
    pub time_limit: TimeLimit,
    /// A box activates a pad when its centre is within this distance of the pad centre in both
    /// x and y, metres (default 0.1, WORLD.md section 4).
    pub pad_tolerance: f32,
    /// Physics parameters (default [`PhysicsConfig::default`]).
    pub physics: PhysicsConfig,
    /// Heading at spawn, radians (face direction in world xy, 0 = +x); `None` (the default)
    /// draws it uniformly in [-pi, pi) from the episode seed, as the original does.
    pub spawn_yaw: Option<f32>,
}

impl Default for EnvConfig {
    fn default() -> Self {
        EnvConfig {
            walker: WalkerKind::RollingBall,
            pegs: true,
            level: LevelSource::default(),
            control_dt: CONTROL_DT,
            time_limit: TimeLimit::TRAIN,
            pad_tolerance: crate::pads::PAD_TOLERANCE,
            physics: PhysicsConfig::default(),
            spawn_yaw: None,
        }
    }
}

fn invalid(field: &'static str, value: impl ToString, reason: &'static str) -> Error {
    Error::InvalidConfig {
        field,
        value: value.to_string(),
        reason,
    }
}

impl EnvConfig {
    /// Checks every field's range; returns the number of substeps per control step.
    pub fn validate(&self) -> Result<u32> {
        let p = &self.physics;
        if !(p.substep.is_finite() && p.substep > 0.0 && p.substep <= 0.05) {
            return Err(invalid("physics.substep", p.substep, "must be in (0, 0.05] s"));
        }
        if !(self.control_dt.is_finite() && self.control_dt > 0.0 && self.control_dt <= 1.0) {
            return Err(invalid("control_dt", self.control_dt, "must be in (0, 1] s"));
        }
        let ratio = self.control_dt / p.substep;
        let n = ratio.round();
        if (ratio - n).abs() > 1e-3 || n < 1.0 {
            return Err(invalid(
                "physics.substep",
                p.substep,
                "control_dt must be an integer multiple of the substep",
            ));
        }
        if p.solver_iterations == 0 || p.solver_iterations > 64 {
            return Err(invalid(
                "physics.solver_iterations",
                p.solver_iterations,
                "must be in 1..=64",
            ));
        }
        if p.pgs_iterations == 0 || p.pgs_iterations > 64 {
            return Err(invalid(
                "physics.pgs_iterations",
                p.pgs_iterations,
                "must be in 1..=64",
            ));
        }
        if p.stabilization_iterations == 0 || p.stabilization_iterations > 16 {
            return Err(invalid(
                "physics.stabilization_iterations",
                p.stabilization_iterations,
                "must be in 1..=16",
            ));
        }
        if !(self.pad_tolerance.is_finite() && (0.0..0.5).contains(&self.pad_tolerance)) {
            return Err(invalid(
                "pad_tolerance",
                self.pad_tolerance,
                "must be in [0, 0.5) m",
            ));
        }
        if let Some(y) = self.spawn_yaw
            && !y.is_finite()
        {
            return Err(invalid("spawn_yaw", y, "must be finite"));
        }
        Ok(n as u32)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_is_valid_with_an_integer_substep_ratio() {
        let n = EnvConfig::default().validate().unwrap();
        assert_eq!(n, 3);
        assert!((n as f32 * DEFAULT_SUBSTEP - CONTROL_DT).abs() < 1e-6);
    }

    #[test]
    fn bad_fields_are_typed_errors() {
        let mut c = EnvConfig::default();
        c.physics.substep = 0.03;
        assert!(matches!(
            c.validate(),
            Err(Error::InvalidConfig {
                field: "physics.substep",
                ..
            })
        ));
        let c = EnvConfig {
            pad_tolerance: f32::NAN,
            ..EnvConfig::default()
        };
        assert!(c.validate().is_err());
    }
}
