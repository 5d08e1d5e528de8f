//! Exploring before planning: an agent with learned perception first walks to the floor it
//! has not been near, so that perception sees it from close by, then lets its planner plan.
//!
//! Perception reads the cells around the walker well and far cells poorly (most of its wrong
//! walls on medium and hard levels are floor it has had no close view of; the perception
//! card). [`ExploringPlanner`] wraps a planner: for the first [`Explore::moves`] instructions
//! of an episode it issues the first move of a shortest walk, over the estimate's floor and
//! around its boxes (no pushes), to the nearest floor cell with no cell the walker has stood
//! on within one step (a king's move) of it; then, or once no such cell is left, the wrapped
//! planner plans. With the look-around from new cells ([`LookAround::at_new_cells`]), the
//! agent turns on the spot at every cell it explores to. It may also explore later in the
//! episode, whenever the estimate is a position the solver's pruning rules prove dead
//! ([`Explore::when_dead`]): an estimate no solution can start from is wrong somewhere, and
//! pushing on it is pushing on a wrong map. A hand-written behaviour, not learned; the
//! paper's agent has nothing like it.
//!
//! [`LookAround::at_new_cells`]: super::LookAround::at_new_cells

use crate::planner::Planner;
use mujoban_levels::solver::Solver;
use mujoban_levels::{Action, Direction, Grid, State, rules};
use mujoban_sim::ObsView;
use mujoban_sim::config::ARENA_SIZE;
use mujoban_sim::instruction::Instruction;
use serde::{Deserialize, Serialize};
use std::collections::VecDeque;

/// How much an agent explores before its planner plans (perception's `acting.toml`,
/// `[explore]`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct Explore {
    /// Instructions at the start of each episode spent exploring at most (default 0: none).
    pub moves: u32,
    /// Instructions of each episode that may be spent exploring, at any time, while the
    /// estimate is a position the solver's pruning rules prove dead
    /// ([`Solver::pruned`]; default 0: none).
    pub when_dead: u32,
}

impl Explore {
    /// Whether the agent explores at all.
    pub fn any(&self) -> bool {
        self.moves > 0 || self.when_dead > 0
    }
}

/// A planner that explores first (see the module docs).
pub struct ExploringPlanner {
    inner: Box<dyn Planner>,
    explore: Explore,
    /// Exploring instructions still allowed at the start of this episode.
    left: u32,
    /// Exploring instructions still allowed this episode on a dead estimate.
    dead_left: u32,
    /// Cells the walker has planned from this episode (row-major over the arena).
    been: [bool; ARENA_SIZE * ARENA_SIZE],
    /// Cells given up on: an exploring move towards them timed out.
    dropped: [bool; ARENA_SIZE * ARENA_SIZE],
    /// The target of the last instruction, if it was an exploring one.
    exploring: Option<usize>,
}

impl ExploringPlanner {
    /// `inner`, exploring first as `explore` says.
    pub fn new(inner: Box<dyn Planner>, explore: Explore) -> ExploringPlanner {
        ExploringPlanner {
            inner,
            explore,
            left: explore.moves,
            dead_left: explore.when_dead,
            been: [false; ARENA_SIZE * ARENA_SIZE],
            dropped: [false; ARENA_SIZE * ARENA_SIZE],
            exploring: None,
        }
    }

    /// The first move of a shortest walk from the player to the nearest target cell, and
    /// that cell, if one is reachable without pushing a box.
    fn next_move(&self, grid: &Grid, state: &State) -> Option<(Action, usize)> {
        let cells = grid.cells();
        // Breadth-first from the player; `first[c]` is the move that starts the walk to c.
        let mut first: Vec<Option<Direction>> = vec![None; cells];
        let mut reached = vec![false; cells];
        let mut queue = VecDeque::from([state.player]);
        reached[state.player] = true;
        while let Some(c) = queue.pop_front() {
            if c != state.player && self.is_target(grid, c) {
                return first[c].map(|d| (Action::from_direction(d), c));
            }
            for d in Direction::ALL {
                let Some(n) = grid.neighbour(c, d) else { continue };
                if reached[n] || grid.is_wall(n) || state.boxes.contains(n) {
                    continue;
                }
                reached[n] = true;
                first[n] = if c == state.player { Some(d) } else { first[c] };
                queue.push_back(n);
            }
        }
        None
    }

    /// Whether floor cell `c` is worth walking to: not given up on, and no cell the walker
    /// has stood on is within a king's move of it.
    fn is_target(&self, grid: &Grid, c: usize) -> bool {
        if self.dropped[c] {
            return false;
        }
        let (r, col) = grid.row_col(c);
        let near = |a: usize, b: usize| a.abs_diff(b) <= 1;
        !(0..ARENA_SIZE * ARENA_SIZE)
            .any(|k| self.been[k] && near(k / ARENA_SIZE, r) && near(k % ARENA_SIZE, col))
    }
}

impl Planner for ExploringPlanner {
    fn reset(&mut self) {
        self.inner.reset();
        self.left = self.explore.moves;
        self.dead_left = self.explore.when_dead;
        self.been.fill(false);
        self.dropped.fill(false);
        self.exploring = None;
    }

    fn plan(&mut self, obs: &ObsView) -> Instruction {
        self.exploring = None;
        if let Some((grid, state)) = obs.abstract_view().decode()
            && grid.cells() == self.been.len()
        {
            self.been[state.player] = true;
            let dead = || !rules::is_solved(&grid, &state) && Solver::new(&grid).pruned(&state.boxes);
            let at_start = self.left > 0;
            if (at_start || self.dead_left > 0 && dead())
                && let Some((action, target)) = self.next_move(&grid, &state)
            {
                match at_start {
                    true => self.left -= 1,
                    false => self.dead_left -= 1,
                }
                self.exploring = Some(target);
                return action;
            }
            // Nothing left to see from close by: the start's exploring is over.
            self.left = 0;
        }
        self.inner.plan(obs)
    }

    fn stuck(&self) -> bool {
        self.exploring.is_none() && self.inner.stuck()
    }

    fn failed(&mut self) {
        match self.exploring.take() {
            // The estimate's floor was not there (or the walker could not get through).
            Some(target) => self.dropped[target] = true,
            None => self.inner.failed(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use mujoban_levels::Level;
    use mujoban_levels::encoding::encode;

    /// A planner that always says stay.
    struct Stay;

    impl Planner for Stay {
        fn reset(&mut self) {}
        fn plan(&mut self, _: &ObsView) -> Instruction {
            Instruction::Stay
        }
    }

    fn plan(p: &mut ExploringPlanner, level: &Level) -> Instruction {
        let padded = level.padded(ARENA_SIZE, ARENA_SIZE).unwrap();
        let mut bytes = vec![0u8; ARENA_SIZE * ARENA_SIZE * mujoban_levels::CHANNELS];
        encode(padded.grid(), padded.state(), &mut bytes);
        let obs = ObsView {
            proprio: &[0.0; mujoban_sim::observation::PROPRIO_LEN],
            pose: &[0.0; 3],
            abstract_state: &bytes,
            box_poses: &[],
            walker_velocity: &[0.0; 6],
            egocentric: &[],
            top_down: &[],
        };
        p.plan(&obs)
    }

    #[test]
    fn it_walks_round_boxes_to_the_floor_it_has_not_been_near_then_hands_over() {
        // A corridor: the walker at the west end, a box beside it on the way; the far east
        // is out of reach of a king's move from the start.
        let level: Level = "########\n#@$   .#\n#      #\n########\n".parse().unwrap();
        let mut p = ExploringPlanner::new(
            Box::new(Stay),
            Explore {
                moves: 3,
                when_dead: 0,
            },
        );
        // East is the box (no pushing): the walk goes south first.
        assert_eq!(plan(&mut p, &level), Action::South);
        // A timed-out exploring move drops its target and is not the planner's business.
        p.failed();
        assert!(p.dropped.iter().any(|&d| d));
        assert_ne!(plan(&mut p, &level), Action::Stay);
        assert_ne!(plan(&mut p, &level), Action::Stay);
        // The budget of three is spent: the wrapped planner plans.
        assert_eq!(plan(&mut p, &level), Action::Stay);
        p.reset();
        assert_eq!(p.left, 3);
        assert!(!p.been.iter().any(|&b| b));
    }

    #[test]
    fn on_a_dead_estimate_it_explores_within_its_budget_and_on_a_live_one_hands_over() {
        let explore = Explore {
            moves: 0,
            when_dead: 2,
        };
        // A box in the north-west corner, off every target: proven dead by the rules.
        let dead: Level = "#######\n#$    #\n#   @.#\n#     #\n#######\n".parse().unwrap();
        // The same room with the box free to reach its target.
        let live: Level = "#######\n#     #\n# $ @.#\n#     #\n#######\n".parse().unwrap();
        let mut p = ExploringPlanner::new(Box::new(Stay), explore);
        assert_eq!(
            plan(&mut p, &live),
            Action::Stay,
            "a live estimate: the planner plans"
        );
        assert_eq!(p.dead_left, 2);
        assert_ne!(
            plan(&mut p, &dead),
            Action::Stay,
            "a dead estimate: walk to see more"
        );
        assert_ne!(plan(&mut p, &dead), Action::Stay);
        assert_eq!(p.dead_left, 0);
        assert_eq!(
            plan(&mut p, &dead),
            Action::Stay,
            "the budget is spent: the planner plans"
        );
        p.reset();
        assert_eq!(p.dead_left, 2);
    }

    #[test]
    fn with_everything_near_it_hands_over_at_once() {
        let level: Level = "#####\n#@$.#\n#####\n".parse().unwrap();
        let mut p = ExploringPlanner::new(
            Box::new(Stay),
            Explore {
                moves: 5,
                when_dead: 0,
            },
        );
        assert_eq!(plan(&mut p, &level), Action::Stay);
        assert_eq!(p.left, 0, "nothing to explore: the planner plans from now on");
    }
}
