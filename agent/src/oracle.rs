//! The oracle planner: the push-optimal solver of `levels` on the abstract state, replanning
//! whenever the state differs from what the plan expected.
//!
//! One case lies outside the abstraction: a box can round to its target cell while sitting
//! outside the pad's activation square (a push that overshot), so the abstract state is solved
//! and the episode is not. The solver then has nothing to do; the oracle, which reads the box
//! poses, re-seats that box instead, with the shortest of: walking behind it and seating it
//! where it stands (the instruction layer's seating move, for a box short of its centre that
//! cannot move a cell), or pushing it off the target and letting the solver bring a box back.

use crate::planner::Planner;
use mujoban_levels::rules::{Outcome, apply_move, is_solved};
use mujoban_levels::solver::{Solver, SolverConfig};
use mujoban_levels::{Direction, Grid, State};
use mujoban_sim::ObsView;
use mujoban_sim::config::ARENA_SIZE;
use mujoban_sim::glam::Vec2;
use mujoban_sim::instruction::{D_TOL, Instruction};
use mujoban_sim::pads::PAD_TOLERANCE;
use mujoban_sim::world::{cell_centre, world_to_cell};
use std::collections::VecDeque;

/// Plans with the solver and follows the plan while the world does what it expects.
pub struct OraclePlanner {
    config: SolverConfig,
    grid: Option<Grid>,
    solver: Option<Solver>,
    plan: VecDeque<Direction>,
    expected: Option<State>,
    stuck: bool,
    /// Whether the plan ends with a seating move (blocked under the Sokoban rules).
    seating: bool,
    /// Number of solver calls in this episode.
    pub replans: u32,
    /// Number of re-seat plans in this episode (see the module doc).
    pub reseats: u32,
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
            seating: false,
            replans: 0,
            reseats: 0,
        }
    }

    fn solve(&mut self, grid: &Grid, state: &State) -> Option<Vec<Direction>> {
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
        report.solution().map(|s| s.moves.clone())
    }

    fn replan(&mut self, grid: &Grid, state: &State, obs: &ObsView) {
        let solution = self.solve(grid, state);
        self.stuck = solution.is_none();
        self.plan = solution.unwrap_or_default().into();
        self.seating = false;
        if self.plan.is_empty()
            && is_solved(grid, state)
            && let Some((plan, seating)) = self.reseat(grid, state, obs)
        {
            self.reseats += 1;
            self.plan = plan.into();
            self.seating = seating;
        }
    }

    /// The shortest re-seat plan for the box farthest from its target's centre, and whether it
    /// ends with a seating move; `None` if every box on a target activates it by the default
    /// [`PAD_TOLERANCE`], or if the box can be neither seated nor pushed off to a solvable state.
    fn reseat(&mut self, grid: &Grid, state: &State, obs: &ObsView) -> Option<(Vec<Direction>, bool)> {
        let n = ARENA_SIZE;
        let offset = |b: &[f32; 3]| -> Option<(usize, Vec2)> {
            let p = Vec2::new(b[0], b[1]);
            let (r, c) = world_to_cell(p, n, n)?;
            Some((grid.index(r, c), p - cell_centre(r, c, n, n)))
        };
        let chebyshev = |d: Vec2| d.x.abs().max(d.y.abs());
        let (cell, off) = obs
            .box_poses
            .iter()
            .filter_map(offset)
            .filter(|&(cell, off)| state.boxes.contains(cell) && chebyshev(off) > PAD_TOLERANCE)
            .max_by(|a, b| chebyshev(a.1).total_cmp(&chebyshev(b.1)))?;
        let mut best: Option<(Vec<Direction>, bool)> = None;
        for dir in Direction::ALL {
            let Some(behind) = grid.neighbour(cell, dir.opposite()) else {
                continue;
            };
            let Some(mut moves) = walk(grid, state, behind) else {
                continue;
            };
            let mut next = State {
                player: behind,
                boxes: state.boxes,
            };
            moves.push(dir);
            let seating = if apply_move(grid, &mut next, dir) == Outcome::Blocked {
                // Seat it where it stands, if it is short of the centre along `dir`.
                let (dr, dc) = dir.delta();
                if off.dot(Vec2::new(dc as f32, -dr as f32)) >= -D_TOL {
                    continue;
                }
                true
            } else {
                let Some(rest) = self.solve(grid, &next) else {
                    continue;
                };
                moves.extend(rest);
                false
            };
            if best.as_ref().is_none_or(|b| moves.len() < b.0.len()) {
                best = Some((moves, seating));
            }
        }
        best
    }
}

/// The shortest walk (no pushes) of the player to `goal`, or `None` if boxes or walls cut it off.
fn walk(grid: &Grid, state: &State, goal: usize) -> Option<Vec<Direction>> {
    let free = |c: usize| !grid.is_wall(c) && !state.boxes.contains(c);
    if !free(goal) {
        return None;
    }
    let mut came: Vec<Option<(usize, Direction)>> = vec![None; grid.cells()];
    let mut queue = VecDeque::from([state.player]);
    let mut seen = vec![false; grid.cells()];
    seen[state.player] = true;
    while let Some(c) = queue.pop_front() {
        if c == goal {
            let mut path = Vec::new();
            let mut at = c;
            while let Some((from, dir)) = came[at] {
                path.push(dir);
                at = from;
            }
            path.reverse();
            return Some(path);
        }
        for dir in Direction::ALL {
            if let Some(next) = grid.neighbour(c, dir)
                && !seen[next]
                && free(next)
            {
                seen[next] = true;
                came[next] = Some((c, dir));
                queue.push_back(next);
            }
        }
    }
    None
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
        self.seating = false;
        self.replans = 0;
        self.reseats = 0;
    }

    fn plan(&mut self, obs: &ObsView) -> Instruction {
        let Some((grid, state)) = obs.abstract_view().decode() else {
            return Instruction::Stay;
        };
        if self.expected != Some(state) || self.plan.is_empty() {
            self.replan(&grid, &state, obs);
        }
        let Some(dir) = self.plan.pop_front() else {
            self.expected = None;
            return Instruction::Stay;
        };
        let mut next = state;
        if apply_move(&grid, &mut next, dir) == Outcome::Blocked {
            if self.seating && self.plan.is_empty() {
                // The seating move leaves the abstract state as it is.
                self.expected = Some(state);
                return Instruction::from_direction(dir);
            }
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

    /// Box poses at the centres of the state's box cells, the first one moved by `dx` metres.
    fn with_boxes_at_centres(o: &mut Observation, state: &State, dx: f32) {
        let n = ARENA_SIZE;
        for (i, cell) in state.boxes.iter().enumerate() {
            let c = cell_centre(cell / n, cell % n, n, n);
            o.box_poses[i] = [c.x + if i == 0 { dx } else { 0.0 }, c.y, 0.25];
        }
    }

    #[test]
    fn a_box_on_its_target_cell_but_off_the_pad_is_pushed_off_and_brought_back() {
        let seated = "##########\n#@ *     #\n#        #\n#        #\n#        #\n#        #\n#        #\n#        #\n#        #\n##########";
        let level = parse_level(seated, "t").unwrap();
        let grid = level.grid();
        let mut state = *level.state();
        assert!(is_solved(grid, &state));
        let mut p = OraclePlanner::default();
        // Centred on its pad: nothing to do.
        let mut o = obs_of(&level);
        with_boxes_at_centres(&mut o, &state, 0.0);
        let _ = p.plan(&o.view());
        assert_eq!(p.reseats, 0);
        let mut p = OraclePlanner::default();
        // 0.2 m east of the centre: a re-seat plan, which leaves the target and comes back.
        with_boxes_at_centres(&mut o, &state, 0.2);
        let mut instruction = p.plan(&o.view());
        assert_eq!(p.reseats, 1);
        let mut left = false;
        for _ in 0..60 {
            let dir = instruction.direction().expect("the re-seat plan moves");
            assert_ne!(apply_move(grid, &mut state, dir), Outcome::Blocked);
            left |= !is_solved(grid, &state);
            if left && is_solved(grid, &state) {
                break;
            }
            let mut o = obs_of(&level.with_state(state));
            with_boxes_at_centres(&mut o, &state, 0.0);
            instruction = p.plan(&o.view());
        }
        assert!(left && is_solved(grid, &state), "{state:?}");
        assert_eq!(p.reseats, 1);
    }

    #[test]
    fn a_box_stalled_short_of_a_wall_backed_target_is_seated_in_place() {
        // The target is against the east wall: the box cannot be pushed off eastwards, and
        // it stopped 0.2 m west of the centre.
        let seated = "##########\n#@      *#\n#        #\n#        #\n#        #\n#        #\n#        #\n#        #\n#        #\n##########";
        let level = parse_level(seated, "t").unwrap();
        let grid = level.grid();
        let mut state = *level.state();
        let mut p = OraclePlanner::default();
        let mut o = obs_of(&level);
        with_boxes_at_centres(&mut o, &state, -0.2);
        let mut instruction = p.plan(&o.view());
        for _ in 0..20 {
            let dir = instruction.direction().expect("the plan moves");
            if apply_move(grid, &mut state, dir) == Outcome::Blocked {
                break;
            }
            let mut o = obs_of(&level.with_state(state));
            with_boxes_at_centres(&mut o, &state, -0.2);
            o.pose = {
                let n = ARENA_SIZE;
                let c = cell_centre(state.player / n, state.player % n, n, n);
                [c.x, c.y, 0.0]
            };
            instruction = p.plan(&o.view());
        }
        // The walker walked to the box's west side and the last instruction pushes east,
        // which the instruction layer turns into seating the box.
        assert_eq!(instruction, Instruction::East);
        assert_eq!(state.player, grid.index(1, 7));
        let mut o = obs_of(&level.with_state(state));
        with_boxes_at_centres(&mut o, &state, -0.2);
        let goal = mujoban_sim::instruction::Goal::new(instruction, &o.view());
        assert_eq!(goal.push.map(|b| b.to_cell), Some((1, 8)));
        assert_eq!(p.reseats, 1);
        // The seat did not take: asked again, the planner seats again.
        assert_eq!(p.plan(&o.view()), Instruction::East);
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
