//! The rules of Sokoban: moves, single-box pushes, the solved test and the reward.

use crate::direction::{Action, Direction};
use crate::grid::{Grid, State};
use serde::{Deserialize, Serialize};

/// What an action did.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Outcome {
    /// The action was the no-op.
    Stayed,
    /// The player moved to an empty cell.
    Moved,
    /// The player moved and pushed the box on `from` to `to`.
    Pushed {
        /// Cell the box left.
        from: usize,
        /// Cell the box entered.
        to: usize,
    },
    /// The move was refused (a wall ahead, or a box that cannot move: wall or box behind it).
    Blocked,
}

/// Applies `action` to `state` under the Sokoban rules: the player moves into a free cell or
/// pushes exactly one box into a free cell behind it; no pulls, no chain pushes.
///
/// The state's cells must be enclosed (a validated [`crate::Level`]'s are), so no neighbour
/// leaves the grid.
#[inline]
pub fn apply(grid: &Grid, state: &mut State, action: Action) -> Outcome {
    let Some(dir) = action.direction() else {
        return Outcome::Stayed;
    };
    apply_move(grid, state, dir)
}

/// [`apply`] for a move in direction `dir`.
#[inline]
pub fn apply_move(grid: &Grid, state: &mut State, dir: Direction) -> Outcome {
    let off = dir.offset(grid.width());
    let next = (state.player as isize + off) as usize;
    if grid.is_wall(next) {
        return Outcome::Blocked;
    }
    if state.boxes.contains(next) {
        let beyond = (next as isize + off) as usize;
        if grid.is_wall(beyond) || state.boxes.contains(beyond) {
            return Outcome::Blocked;
        }
        state.boxes.remove(next);
        state.boxes.insert(beyond);
        state.player = next;
        return Outcome::Pushed {
            from: next,
            to: beyond,
        };
    }
    state.player = next;
    Outcome::Moved
}

/// Whether every box is on a target.
#[inline]
pub fn is_solved(grid: &Grid, state: &State) -> bool {
    state.boxes == *grid.targets()
}

/// The reward of WORLD.md section 7, plus an optional per-step penalty.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct RewardConfig {
    /// Reward for a box entering a target (default +1).
    pub on_target: f32,
    /// Reward for a box leaving a target (default -1).
    pub off_target: f32,
    /// Bonus when every target holds a box (default +10).
    pub solved: f32,
    /// Added every step (default 0; gym-sokoban uses -0.1).
    pub per_step: f32,
}

impl Default for RewardConfig {
    fn default() -> Self {
        RewardConfig {
            on_target: 1.0,
            off_target: -1.0,
            solved: 10.0,
            per_step: 0.0,
        }
    }
}

impl RewardConfig {
    /// Reward of a step that took the boxes from `before` to `after` (both counted as the
    /// number of boxes on targets), with `solved` the solved flag after the step.
    #[inline]
    pub fn reward(&self, on_before: usize, on_after: usize, solved: bool) -> f32 {
        let mut r = self.per_step;
        if on_after > on_before {
            r += self.on_target * (on_after - on_before) as f32;
        } else if on_before > on_after {
            r += self.off_target * (on_before - on_after) as f32;
        }
        if solved {
            r += self.solved;
        }
        r
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::level::Level;

    fn state_of(text: &str) -> (Grid, State) {
        let level: Level = text.parse().unwrap();
        (level.grid().clone(), *level.state())
    }

    #[test]
    fn walking_into_a_wall_is_blocked() {
        let (grid, mut s) = state_of("#####\n#@$.#\n#####");
        assert_eq!(apply_move(&grid, &mut s, Direction::North), Outcome::Blocked);
        assert_eq!(apply_move(&grid, &mut s, Direction::West), Outcome::Blocked);
        assert_eq!(s.player, grid.index(1, 1));
    }

    #[test]
    fn single_push_moves_box_and_player() {
        let (grid, mut s) = state_of("######\n#@$ .#\n######");
        let out = apply_move(&grid, &mut s, Direction::East);
        assert_eq!(
            out,
            Outcome::Pushed {
                from: grid.index(1, 2),
                to: grid.index(1, 3)
            }
        );
        assert_eq!(s.player, grid.index(1, 2));
        assert!(!is_solved(&grid, &s));
        apply_move(&grid, &mut s, Direction::East);
        assert!(is_solved(&grid, &s));
    }

    #[test]
    fn push_into_wall_and_chain_push_are_refused() {
        let (grid, mut s) = state_of("#####\n#.@$#\n#####");
        assert_eq!(apply_move(&grid, &mut s, Direction::East), Outcome::Blocked);
        let (grid, mut s) = state_of("#######\n#@$$..#\n#######");
        let before = s;
        assert_eq!(apply_move(&grid, &mut s, Direction::East), Outcome::Blocked);
        assert_eq!(s, before);
    }

    #[test]
    fn no_pulls() {
        let (grid, mut s) = state_of("######\n# $@.#\n######");
        assert_eq!(apply_move(&grid, &mut s, Direction::East), Outcome::Moved);
        assert!(s.boxes.contains(grid.index(1, 2)), "the box stays behind");
    }

    #[test]
    fn reward_follows_world_section_7() {
        let r = RewardConfig::default();
        assert_eq!(r.reward(0, 1, false), 1.0);
        assert_eq!(r.reward(1, 0, false), -1.0);
        assert_eq!(r.reward(3, 4, true), 11.0);
        assert_eq!(r.reward(2, 2, false), 0.0);
        let p = RewardConfig { per_step: -0.1, ..r };
        assert!((p.reward(0, 0, false) + 0.1).abs() < 1e-6);
    }
}
