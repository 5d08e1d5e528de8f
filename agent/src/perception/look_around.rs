//! Looking around before acting: for the first control steps of an episode (and, if asked,
//! after each timed-out instruction and from each new cell) the walker turns on the spot, so
//! that perception has seen the level around it before the planner plans on its estimate.
//!
//! This is a hand-written behaviour of the agent, not something a network learned; the
//! paper's agent has no such phase. At [`LookAround::STEER`] the steer actuator (30 N m per
//! unit) against the torsional friction (4.38 N m) and the yaw damping (4 N m s) settles at
//! about 3.4 rad/s with a time constant of 0.3 s, so perception, which reads every fourth
//! control step (0.2 s), gets a frame every ~40 degrees, half the egocentric camera's
//! 80-degree field of view.

use serde::{Deserialize, Serialize};

/// How long an episode starts by turning on the spot, and whether the agent does it again
/// when an instruction times out and from each new cell.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct LookAround {
    /// Control steps of turning at the start of each episode (0: none).
    pub steps: u32,
    /// Whether an instruction that timed out is followed by another `steps` of turning
    /// before the planner speaks (a timeout says the estimate is likely wrong near the
    /// walker, and a fresh look is what can correct it).
    pub after_timeout: bool,
    /// Whether the agent also turns for `steps` when it is about to plan from a cell it has
    /// not looked from before in this episode (the cell its pose rounds to; any look marks
    /// its cell): a new cell is a new viewpoint, and walls hide what lies behind them.
    pub at_new_cells: bool,
}

impl LookAround {
    /// No look-around.
    pub const NONE: LookAround = LookAround {
        steps: 0,
        after_timeout: false,
        at_new_cells: false,
    };

    /// Turning for `steps` at the start of each episode only.
    pub fn at_start(steps: u32) -> LookAround {
        LookAround {
            steps,
            ..LookAround::NONE
        }
    }

    /// The steer action while looking around (the walker's second action component).
    pub const STEER: f32 = 0.6;

    /// Control steps from rest at [`LookAround::STEER`] after which every direction has
    /// been in the camera's view: 5.86 rad of heading (a test measures it) plus the
    /// 80-degree field of view.
    pub const ALL_ROUND: u32 = 40;

    /// Writes the look-around action into `action` (roll 0, steer [`LookAround::STEER`], any
    /// further components 0).
    pub fn action(action: &mut [f32]) {
        action.fill(0.0);
        if let Some(steer) = action.get_mut(1) {
            *steer = Self::STEER;
        }
    }
}

impl std::fmt::Display for LookAround {
    /// In words, e.g. "turning on the spot for 40 steps at the start and after each timed-out
    /// instruction" ("no look-around" for none).
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        if self.steps == 0 {
            return f.write_str("no look-around");
        }
        let mut when = vec!["at the start"];
        if self.after_timeout {
            when.push("after each timed-out instruction");
        }
        if self.at_new_cells {
            when.push("from each new cell");
        }
        let last = when.pop().expect("at least one");
        let list = match when.is_empty() {
            true => last.to_string(),
            false => format!(
                "{}{} and {last}",
                when.join(", "),
                if when.len() > 1 { "," } else { "" }
            ),
        };
        write!(f, "turning on the spot for {} steps {list}", self.steps)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn writes_a_pure_turn() {
        let mut a = [0.7, -0.2, 0.5];
        LookAround::action(&mut a);
        assert_eq!(a, [0.0, LookAround::STEER, 0.0]);
    }

    #[test]
    fn says_when_it_looks() {
        assert_eq!(LookAround::NONE.to_string(), "no look-around");
        assert_eq!(
            LookAround::at_start(40).to_string(),
            "turning on the spot for 40 steps at the start"
        );
        let all = LookAround {
            steps: 40,
            after_timeout: true,
            at_new_cells: true,
        };
        assert_eq!(
            all.to_string(),
            "turning on the spot for 40 steps at the start, after each timed-out instruction, and from each new cell"
        );
        let two = LookAround {
            at_new_cells: false,
            ..all
        };
        assert!(
            two.to_string()
                .ends_with("at the start and after each timed-out instruction")
        );
    }
}
