//! Instructions and their goals.

use super::D_TOL;
use crate::config::ARENA_SIZE;
use crate::observation::ObsView;
use crate::world::cell_centre;
use glam::Vec2;
use mujoban_levels::Channel;

use serde::{Deserialize, Serialize};

/// The planner's five instructions are the abstract actions of `levels`: one type, one index
/// order (N, E, S, W, stay) for the abstract env, the physical world and every network head.
pub use mujoban_levels::Action as Instruction;

/// A box the instruction must push.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Push {
    /// Index of the box in `Observation::box_poses`.
    pub box_index: usize,
    /// The cell the box must reach.
    pub to_cell: (usize, usize),
    /// Centre of that cell, world xy.
    pub to: Vec2,
}

/// What completing an instruction means, fixed when it is issued.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Goal {
    /// The instruction.
    pub instruction: Instruction,
    /// The walker's cell when the instruction was issued.
    pub from_cell: (usize, usize),
    /// The cell the walker must end on (the start cell if infeasible, stay or seating).
    pub cell: (usize, usize),
    /// Centre of `cell`, world xy.
    pub target: Vec2,
    /// The box to push, if the move pushes one.
    pub push: Option<Push>,
    /// False if the move is impossible under the Sokoban rules (then: stay).
    pub feasible: bool,
}

impl Goal {
    /// The goal of `instruction` issued at the state of `obs` (its abstract state and box
    /// poses; the grid is [`ARENA_SIZE`] square).
    pub fn new(instruction: Instruction, obs: &ObsView) -> Goal {
        let n = ARENA_SIZE;
        let view = obs.abstract_view();
        let at = |r: usize, c: usize, ch: Channel| view.has(r, c, ch);
        let from_cell = view.player().unwrap_or((n / 2, n / 2));
        let centre = |(r, c): (usize, usize)| cell_centre(r, c, n, n);
        let stay = Goal {
            instruction,
            from_cell,
            cell: from_cell,
            target: centre(from_cell),
            push: None,
            feasible: instruction == Instruction::Stay,
        };
        let Some(dir) = instruction.direction() else {
            return stay;
        };
        let step = |(r, c): (usize, usize)| {
            let (dr, dc) = dir.delta();
            let (nr, nc) = (r as isize + dr, c as isize + dc);
            (nr >= 0 && nc >= 0 && (nr as usize) < n && (nc as usize) < n)
                .then_some((nr as usize, nc as usize))
        };
        let Some(next) = step(from_cell).filter(|&(r, c)| !at(r, c, Channel::Wall)) else {
            return stay;
        };
        let mut push = None;
        if at(next.0, next.1, Channel::Box) {
            let from = centre(next);
            let box_index = nearest_box(obs, from);
            let Some(beyond) =
                step(next).filter(|&(r, c)| !at(r, c, Channel::Wall) && !at(r, c, Channel::Box))
            else {
                // The box cannot move a cell. If it stopped short of its cell centre on the
                // walker's side (a push that stalled before the box was seated), the move
                // seats it: box to its own cell centre, walker back to its cell.
                let (dr, dc) = dir.delta();
                let b = obs.box_poses[box_index];
                let short = (Vec2::new(b[0], b[1]) - from).dot(Vec2::new(dc as f32, -dr as f32));
                if short >= -D_TOL {
                    return stay;
                }
                return Goal {
                    push: Some(Push {
                        box_index,
                        to_cell: next,
                        to: from,
                    }),
                    feasible: true,
                    ..stay
                };
            };
            push = Some(Push {
                box_index,
                to_cell: beyond,
                to: centre(beyond),
            });
        }
        Goal {
            instruction,
            from_cell,
            cell: next,
            target: centre(next),
            push,
            feasible: true,
        }
    }

    /// Whether the goal holds: the walker within [`D_TOL`] of `target` and, for a push, the
    /// box within [`D_TOL`] of its destination.
    pub fn is_complete(&self, obs: &ObsView) -> bool {
        let walker = Vec2::new(obs.pose[0], obs.pose[1]);
        if walker.distance(self.target) > D_TOL {
            return false;
        }
        match self.push {
            None => true,
            Some(p) => {
                let b = obs.box_poses[p.box_index];
                Vec2::new(b[0], b[1]).distance(p.to) <= D_TOL
            }
        }
    }

    /// Unit world direction of the instructed move, zero for stay or infeasible.
    pub fn heading(&self) -> Vec2 {
        match (self.feasible, self.instruction.direction()) {
            (true, Some(d)) => {
                let (dr, dc) = d.delta();
                Vec2::new(dc as f32, -dr as f32)
            }
            _ => Vec2::ZERO,
        }
    }
}

/// Index of the box whose centre is nearest `p`.
fn nearest_box(obs: &ObsView, p: Vec2) -> usize {
    obs.box_poses
        .iter()
        .enumerate()
        .min_by(|a, b| {
            let da = Vec2::new(a.1[0], a.1[1]).distance_squared(p);
            let db = Vec2::new(b.1[0], b.1[1]).distance_squared(p);
            da.total_cmp(&db)
        })
        .map(|(i, _)| i)
        .expect("a box is on the abstract state")
}

/// The controller's reward (AGENT.md section 2).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct ControllerReward {
    /// Reward when the instruction completes (default +4).
    pub completion: f32,
    /// Reward when it times out; the controller episode ends (default -5).
    pub timeout: f32,
    /// Penalty per (m/s) of walker speed against the instructed direction, per step
    /// (default 0.01).
    pub backwards: f32,
}

impl Default for ControllerReward {
    fn default() -> Self {
        ControllerReward {
            completion: 4.0,
            timeout: -5.0,
            backwards: 0.01,
        }
    }
}

impl ControllerReward {
    /// Reward of one control step under `goal`, given the walker's world velocity.
    pub fn reward(&self, goal: &Goal, velocity: Vec2, completed: bool, timed_out: bool) -> f32 {
        let backwards = (-velocity.dot(goal.heading())).max(0.0);
        let mut r = -self.backwards * backwards;
        if completed {
            r += self.completion;
        } else if timed_out {
            r += self.timeout;
        }
        r
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::observation::Observation;
    use mujoban_levels::encoding::CHANNELS;

    /// An observation of a 10x10 room (walls on the border) with the player at `player`, boxes
    /// at `boxes` (placed at their cell centres) and extra walls.
    fn obs(player: (usize, usize), boxes: &[(usize, usize)], walls: &[(usize, usize)]) -> Observation {
        let n = ARENA_SIZE;
        let mut o = Observation::empty(boxes.len());
        let mut set =
            |(r, c): (usize, usize), ch: Channel| o.abstract_state[(r * n + c) * CHANNELS + ch.index()] = 1;
        for i in 0..n {
            for cell in [(0, i), (n - 1, i), (i, 0), (i, n - 1)] {
                set(cell, Channel::Wall);
            }
        }
        for &w in walls {
            set(w, Channel::Wall);
        }
        for &b in boxes {
            set(b, Channel::Box);
            set((1, 1), Channel::Target);
        }
        set(player, Channel::Player);
        let p = cell_centre(player.0, player.1, n, n);
        o.pose = [p.x, p.y, 0.0];
        for (i, &(r, c)) in boxes.iter().enumerate() {
            let b = cell_centre(r, c, n, n);
            o.box_poses[i] = [b.x, b.y, 0.15];
        }
        o
    }

    fn place_walker(o: &mut Observation, xy: Vec2) {
        o.pose[0] = xy.x;
        o.pose[1] = xy.y;
    }

    #[test]
    fn a_move_completes_inside_the_tolerance_only() {
        let mut o = obs((5, 5), &[], &[]);
        let g = Goal::new(Instruction::East, &o.view());
        assert!(g.feasible && g.push.is_none());
        assert_eq!(g.cell, (5, 6));
        assert!(!g.is_complete(&o.view()), "still on the start cell");
        place_walker(&mut o, g.target + Vec2::new(0.0, 0.09));
        assert!(
            g.is_complete(&o.view()),
            "0.09 m from the centre is inside d_tol = 0.1"
        );
        place_walker(&mut o, g.target + Vec2::new(-0.11, 0.0));
        assert!(!g.is_complete(&o.view()), "0.11 m from the centre is outside");
        assert_eq!(g.heading(), Vec2::X);
    }

    #[test]
    fn a_move_into_a_wall_is_infeasible_and_completed_by_staying() {
        let mut o = obs((5, 5), &[], &[(4, 5)]);
        let g = Goal::new(Instruction::North, &o.view());
        assert!(!g.feasible);
        assert_eq!(g.cell, (5, 5));
        assert!(g.is_complete(&o.view()));
        place_walker(&mut o, g.target + Vec2::new(0.0, 0.3));
        assert!(!g.is_complete(&o.view()), "leaving the cell is not staying");
        assert_eq!(g.heading(), Vec2::ZERO);
    }

    #[test]
    fn a_push_needs_the_box_on_the_next_cell_centre_too() {
        let mut o = obs((5, 5), &[(5, 4)], &[]);
        let g = Goal::new(Instruction::West, &o.view());
        let push = g.push.expect("a box is in the way");
        assert_eq!((g.cell, push.to_cell, push.box_index), ((5, 4), (5, 3), 0));
        place_walker(&mut o, g.target);
        assert!(!g.is_complete(&o.view()), "the box has not moved");
        o.box_poses[0][0] = push.to.x + 0.05;
        o.box_poses[0][1] = push.to.y - 0.05;
        assert!(g.is_complete(&o.view()), "box 0.07 m from its destination");
        o.box_poses[0][0] = push.to.x + 0.12;
        assert!(!g.is_complete(&o.view()));
    }

    #[test]
    fn pushing_a_box_against_a_wall_or_a_box_is_infeasible() {
        let o = obs((5, 5), &[(5, 6)], &[(5, 7)]);
        assert!(!Goal::new(Instruction::East, &o.view()).feasible);
        let o = obs((5, 5), &[(6, 5), (7, 5)], &[]);
        assert!(!Goal::new(Instruction::South, &o.view()).feasible);
    }

    #[test]
    fn a_box_short_of_its_centre_against_a_wall_is_seated_not_moved() {
        let mut o = obs((5, 5), &[(5, 6)], &[(5, 7)]);
        // 0.15 m short of the centre, towards the walker: the move seats the box.
        o.box_poses[0][0] -= 0.15;
        let g = Goal::new(Instruction::East, &o.view());
        let push = g.push.expect("a seating push");
        assert!(g.feasible);
        assert_eq!((g.cell, push.to_cell), ((5, 5), (5, 6)));
        assert!(!g.is_complete(&o.view()), "the box is 0.15 m off");
        o.box_poses[0][0] += 0.1;
        assert!(
            g.is_complete(&o.view()),
            "box 0.05 m from its centre, walker home"
        );
        assert_eq!(g.heading(), Vec2::X);
        // Off sideways or past the centre, the move stays infeasible.
        let mut o = obs((5, 5), &[(5, 6)], &[(5, 7)]);
        o.box_poses[0][1] += 0.15;
        assert!(!Goal::new(Instruction::East, &o.view()).feasible);
        o.box_poses[0][1] -= 0.15;
        o.box_poses[0][0] += 0.05;
        assert!(!Goal::new(Instruction::East, &o.view()).feasible);
        // Within the tolerance it is already seated.
        o.box_poses[0][0] -= 0.14;
        assert!(!Goal::new(Instruction::East, &o.view()).feasible);
    }

    #[test]
    fn stay_holds_the_current_cell() {
        let o = obs((3, 3), &[], &[]);
        let g = Goal::new(Instruction::Stay, &o.view());
        assert!(g.feasible && g.is_complete(&o.view()));
        assert_eq!(g.cell, (3, 3));
    }

    #[test]
    fn controller_reward_terms() {
        let o = obs((5, 5), &[], &[]);
        let g = Goal::new(Instruction::East, &o.view());
        let r = ControllerReward::default();
        assert_eq!(r.reward(&g, Vec2::new(1.0, 0.0), true, false), 4.0);
        assert_eq!(r.reward(&g, Vec2::ZERO, false, true), -5.0);
        assert!((r.reward(&g, Vec2::new(-2.0, 0.0), false, false) + 0.02).abs() < 1e-6);
        assert_eq!(
            r.reward(&g, Vec2::new(0.0, 2.0), false, false),
            0.0,
            "sideways is not backwards"
        );
    }
}
