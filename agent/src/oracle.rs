//! The oracle planner: the push-optimal solver of `levels` on the abstract state, replanning
//! whenever the state differs from what the plan expected.

use crate::planner::Planner;
use mujoban_levels::rules::{Outcome, apply_move};
use mujoban_levels::solver::{Solver, SolverConfig};
use mujoban_levels::{Direction, Grid, State};
use mujoban_sim::ObsView;
use mujoban_sim::instruction::Instruction;
use std::collections::VecDeque;

/// Plans with the solver and follows the plan while the world does what it expects.
pub struct OraclePlanner {
    config: SolverConfig,
    grid: Option<Grid>,
    solver: Option<Solver>,
    plan: VecDeque<Direction>,
    expected: Option<State>,
    stuck: bool,
    /// Number of solver calls in this episode.
    pub replans: u32,
}

impl OraclePlanner {
    /// A planner with the solver's limits.
    pub fn new(config: SolverConfig) -> OraclePlanner {
        OraclePlanner {
            config,
            grid: None,
            solver: None,
            plan: VecDeque::new(),
            expected: None,
            stuck: false,
            replans: 0,
        }
    }

    fn replan(&mut self, grid: &Grid, state: &State) {
        if self.grid.as_ref() != Some(grid) {
            self.solver = Some(Solver::new(grid));
            self.grid = Some(grid.clone());
        }
        self.replans += 1;
        let report = self
            .solver
            .as_ref()
            .expect("set above")
            .solve(state, &self.config);
        self.plan = report
            .solution()
            .map(|s| s.moves.iter().copied().collect())
            .unwrap_or_default();
        self.stuck = report.solution().is_none();
    }
}

impl Default for OraclePlanner {
    fn default() -> Self {
        OraclePlanner::new(SolverConfig::default())
    }
}

impl Planner for OraclePlanner {
    fn reset(&mut self) {
        self.plan.clear();
        self.expected = None;
        self.stuck = false;
        self.replans = 0;
    }

    fn plan(&mut self, obs: &ObsView) -> Instruction {
        let Some((grid, state)) = obs.abstract_view().decode() else {
            return Instruction::Stay;
        };
        if self.expected != Some(state) || self.plan.is_empty() {
            self.replan(&grid, &state);
        }
        let Some(dir) = self.plan.pop_front() else {
            self.expected = None;
            return Instruction::Stay;
        };
        let mut next = state;
        if apply_move(&grid, &mut next, dir) == Outcome::Blocked {
            self.plan.clear();
            self.expected = None;
            return Instruction::Stay;
        }
        self.expected = Some(next);
        Instruction::from_direction(dir)
    }

    fn stuck(&self) -> bool {
        self.stuck
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use mujoban_levels::{Level, parse_level};
    use mujoban_sim::Observation;

    fn obs_of(level: &Level) -> Observation {
        let mut o = Observation::empty(level.num_boxes());
        mujoban_levels::encoding::encode(level.grid(), level.state(), &mut o.abstract_state);
        o
    }

    const ROOM: &str = "##########\n#@ $  .  #\n#        #\n#        #\n#        #\n#        #\n#        #\n#        #\n#        #\n##########";

    #[test]
    fn follows_the_plan_while_the_world_agrees_and_replans_when_not() {
        let level = parse_level(ROOM, "t").unwrap();
        let mut p = OraclePlanner::default();
        assert_eq!(p.plan(&obs_of(&level).view()), Instruction::East);
        assert_eq!(p.replans, 1);
        // The world did what was expected: no new search.
        let mut s = *level.state();
        apply_move(level.grid(), &mut s, Direction::East);
        assert_eq!(p.plan(&obs_of(&level.with_state(s)).view()), Instruction::East);
        assert_eq!(p.replans, 1);
        // The walker ended somewhere else (say the move failed): the planner searches again.
        assert_eq!(p.plan(&obs_of(&level).view()), Instruction::East);
        assert_eq!(p.replans, 2);
        assert!(!p.stuck());
    }

    #[test]
    fn an_unsolvable_state_makes_it_stay_and_say_so() {
        let dead = "##########\n#@      $#\n#       .#\n#        #\n#        #\n#        #\n#        #\n#        #\n#        #\n##########";
        let level = parse_level(dead, "t").unwrap();
        let mut p = OraclePlanner::default();
        assert_eq!(p.plan(&obs_of(&level).view()), Instruction::Stay);
        assert!(p.stuck());
    }
}
