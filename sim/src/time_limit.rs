//! Episode time limits: seconds where people speak (the command line, the paper's "240 s"),
//! control steps inside. [`TimeLimit::from_seconds`] is the one conversion.

use crate::error::{Error, Result};
use serde::{Deserialize, Serialize};
use std::fmt;

/// An episode limit in control steps (at least 1). Serialised as the number of steps.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(try_from = "u32", into = "u32")]
pub struct TimeLimit {
    steps: u32,
}

impl TimeLimit {
    /// Training episodes: 45 s of 0.05 s steps = 900 steps (WORLD.md section 6).
    pub const TRAIN: TimeLimit = TimeLimit { steps: 900 };
    /// Evaluation episodes: 240 s of 0.05 s steps = 4800 steps (WORLD.md section 6).
    pub const EVAL: TimeLimit = TimeLimit { steps: 4800 };

    /// A limit of `steps` control steps; an error for 0.
    pub fn from_steps(steps: u32) -> Result<TimeLimit> {
        if steps == 0 {
            return Err(Error::InvalidConfig {
                field: "time_limit",
                value: "0 steps".into(),
                reason: "must be at least 1 step",
            });
        }
        Ok(TimeLimit { steps })
    }

    /// The limit of `seconds` at a control step of `control_dt` seconds, rounded to the
    /// nearest step; an error unless `seconds` is finite and at least one step long.
    pub fn from_seconds(seconds: f64, control_dt: f32) -> Result<TimeLimit> {
        let invalid = |reason| Error::InvalidConfig {
            field: "time_limit",
            value: format!("{seconds} s"),
            reason,
        };
        if !seconds.is_finite() || seconds <= 0.0 {
            return Err(invalid("must be a positive number of seconds"));
        }
        if !(control_dt.is_finite() && control_dt > 0.0) {
            return Err(invalid("the control step must be positive"));
        }
        let steps = (seconds / control_dt as f64).round();
        if steps < 1.0 {
            return Err(invalid("is shorter than one control step"));
        }
        if steps > u32::MAX as f64 {
            return Err(invalid("is too long"));
        }
        Ok(TimeLimit { steps: steps as u32 })
    }

    /// Control steps.
    pub fn steps(self) -> u32 {
        self.steps
    }

    /// Seconds at a control step of `control_dt` seconds.
    pub fn seconds(self, control_dt: f32) -> f64 {
        // In f32, the precision of `control_dt`, so 4800 x 0.05 prints as 240.
        (self.steps as f32 * control_dt) as f64
    }
}

impl TryFrom<u32> for TimeLimit {
    type Error = Error;

    fn try_from(steps: u32) -> Result<TimeLimit> {
        TimeLimit::from_steps(steps)
    }
}

impl From<TimeLimit> for u32 {
    fn from(t: TimeLimit) -> u32 {
        t.steps
    }
}

impl fmt::Display for TimeLimit {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{} steps", self.steps)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn seconds_convert_to_steps_once() {
        assert_eq!(TimeLimit::from_seconds(240.0, 0.05).unwrap(), TimeLimit::EVAL);
        assert_eq!(TimeLimit::from_seconds(45.0, 0.05).unwrap(), TimeLimit::TRAIN);
        assert_eq!(TimeLimit::EVAL.seconds(0.05), 240.0);
        assert_eq!(TimeLimit::from_seconds(0.06, 0.05).unwrap().steps(), 1);
    }

    #[test]
    fn bad_limits_are_errors_not_panics() {
        for s in [f64::NAN, f64::INFINITY, -1.0, 0.0, 0.01, 1e12] {
            assert!(TimeLimit::from_seconds(s, 0.05).is_err(), "{s} s");
        }
        assert!(TimeLimit::from_steps(0).is_err());
        assert!(serde_json::from_str::<TimeLimit>("0").is_err());
        assert_eq!(
            serde_json::from_str::<TimeLimit>("4800").unwrap(),
            TimeLimit::EVAL
        );
    }
}
