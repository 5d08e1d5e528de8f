//! The solver as a teacher: for a position it names the actions that keep the position on a
//! shortest solution (in pushes, then in the solver's moves), as a target distribution over
//! `Action::ALL`.
//!
//! The solver is push-optimal, not move-optimal, and its move count from a position is the one
//! of the solution it finds. The label looks one move ahead: every move that leads to a
//! solvable position is scored by `(pushes to go, moves to go)` from there, and the best
//! scores share the label's mass equally. "Stay" is never a label (it wastes a step). The same
//! questions say which moves lead to a dead position ([`Deadlocks`]).

use mujoban_levels::rules::{self, Outcome as Move};
use mujoban_levels::solver::{Outcome, Solver};
use mujoban_levels::{Action, SolverConfig, State};
use std::time::Duration;

/// Which moves of a position lead to a position with no solution, one bit per action of
/// `Action::ALL`: `known` where the move changes the position and the solver answered within
/// its budget, `dead` where that answer was "unsolvable" (a subset of `known`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Deadlocks {
    /// Moves whose fate is known.
    pub known: u8,
    /// Moves known to lead to a dead position.
    pub dead: u8,
}

impl Deadlocks {
    /// Whether `action`'s fate is known.
    pub fn is_known(&self, action: Action) -> bool {
        self.known >> action.index() & 1 == 1
    }

    /// Whether `action` is known to lead to a dead position.
    pub fn is_dead(&self, action: Action) -> bool {
        self.dead >> action.index() & 1 == 1
    }

    fn mark(&mut self, action: Action, dead: bool) {
        self.known |= 1 << action.index();
        self.dead |= (dead as u8) << action.index();
    }
}

/// What the teacher says about a position.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Label {
    /// The target distribution over `Action::ALL` (sums to 1, mass only on best moves), and
    /// which moves lead to a dead position.
    Actions([f32; Action::COUNT], Deadlocks),
    /// No solution exists from here (a deadlock): the episode cannot be won.
    Unsolvable,
    /// The solver ran out of its node budget; nothing is learned from this position.
    Unknown,
}

impl Label {
    /// The best action (the first of the best moves), if the label has one.
    pub fn best(&self) -> Option<Action> {
        match self {
            Label::Actions(p, _) => {
                let i = (0..Action::COUNT).max_by(|&a, &b| p[a].total_cmp(&p[b]).then(b.cmp(&a)))?;
                Action::from_index(i)
            }
            _ => None,
        }
    }
}

/// The solver with a deterministic budget (nodes, not seconds, so labels never depend on the
/// machine's speed).
#[derive(Clone, Debug)]
pub struct Teacher {
    config: SolverConfig,
}

impl Teacher {
    /// A teacher expanding at most `max_nodes` push states per question.
    pub fn new(max_nodes: usize) -> Teacher {
        Teacher {
            config: SolverConfig {
                max_nodes,
                // The node budget binds first; the clock is only a safety net.
                time_limit: Duration::from_secs(600),
            },
        }
    }

    /// `(pushes, moves)` to go from `state`, `None` if unsolvable, `Err(())` if over budget.
    fn cost(&self, solver: &Solver, state: &State) -> Result<Option<(usize, usize)>, ()> {
        match solver.solve(state, &self.config).outcome {
            Outcome::Solved(s) => Ok(Some((s.pushes, s.moves.len()))),
            Outcome::Unsolvable => Ok(None),
            Outcome::NodeLimit | Outcome::TimeLimit => Err(()),
        }
    }

    /// The label of `state` on `solver`'s grid (a solved position has no label: `Unknown`).
    pub fn label(&self, solver: &Solver, state: &State) -> Label {
        let grid = solver.grid();
        if rules::is_solved(grid, state) {
            return Label::Unknown;
        }
        let mut scores: [Option<(usize, usize)>; Action::COUNT] = [None; Action::COUNT];
        let mut over_budget = false;
        let mut deadlocks = Deadlocks::default();
        for action in Action::ALL {
            let mut next = *state;
            let pushed = match rules::apply(grid, &mut next, action) {
                Move::Stayed | Move::Blocked => continue,
                Move::Moved => 0,
                Move::Pushed { .. } => 1,
            };
            match self.cost(solver, &next) {
                Ok(Some((p, m))) => {
                    scores[action.index()] = Some((p + pushed, m + 1));
                    deadlocks.mark(action, false);
                }
                Ok(None) => deadlocks.mark(action, true),
                Err(()) => over_budget = true,
            }
        }
        let Some(best) = scores.iter().flatten().min().copied() else {
            return if over_budget {
                Label::Unknown
            } else {
                Label::Unsolvable
            };
        };
        let mut p = [0.0; Action::COUNT];
        let n = scores.iter().filter(|s| **s == Some(best)).count() as f32;
        for (pa, s) in p.iter_mut().zip(&scores) {
            if *s == Some(best) {
                *pa = 1.0 / n;
            }
        }
        Label::Actions(p, deadlocks)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use mujoban_levels::Level;

    fn label(text: &str) -> Label {
        let level: Level = text.parse().unwrap();
        Teacher::new(100_000).label(&Solver::new(level.grid()), level.state())
    }

    #[test]
    fn the_one_push_that_solves_is_the_whole_label() {
        // Player left of a box, target right of it: East pushes it home.
        let l = label("#####\n#@$.#\n#####\n");
        let Label::Actions(p, d) = l else { panic!("{l:?}") };
        assert_eq!(p, [0.0, 1.0, 0.0, 0.0, 0.0]);
        assert_eq!(d, Deadlocks { known: 0b10, dead: 0 }, "East alone moves");
        assert_eq!(l.best(), Some(Action::East));
    }

    #[test]
    fn equally_short_detours_share_the_mass() {
        // The player must reach the box's left side: up-around or down-around are equally long.
        let l = label("#######\n#     #\n# $@. #\n#     #\n#######\n");
        let Label::Actions(p, _) = l else { panic!("{l:?}") };
        assert_eq!(p[Action::North.index()], 0.5);
        assert_eq!(p[Action::South.index()], 0.5);
        assert_eq!(p[Action::West.index()], 0.0, "pushing the box west is longer");
        assert_eq!(p[Action::Stay.index()], 0.0);
    }

    #[test]
    fn pushes_into_dead_positions_are_marked_dead() {
        // Pushing the box north puts it against the top wall, off every target: dead. West
        // moves the player only; the box stays pushable east.
        let l = label("#######\n#     #\n#  $@.#\n#     #\n#######\n");
        let Label::Actions(_, d) = l else { panic!("{l:?}") };
        assert!(
            d.is_known(Action::North) && !d.is_dead(Action::North),
            "the player moves north"
        );
        let l = label("#######\n#     #\n#  $  #\n#  @ .#\n#######\n");
        let Label::Actions(p, d) = l else { panic!("{l:?}") };
        assert!(
            d.is_dead(Action::North),
            "the box pushed against the top wall: {d:?}"
        );
        assert!(d.is_known(Action::East) && !d.is_dead(Action::East));
        assert!(!d.is_known(Action::Stay), "stay changes nothing");
        assert_eq!(p[Action::North.index()], 0.0);
    }

    #[test]
    fn a_box_in_a_corner_off_target_is_unsolvable() {
        assert_eq!(label("#####\n#$  #\n# @.#\n#####\n"), Label::Unsolvable);
    }
}
