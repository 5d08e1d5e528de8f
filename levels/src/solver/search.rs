//! A* over push states.

use super::matching::{INFINITE, Matcher};
use super::{Outcome, Report, Solution, SolverConfig};
use crate::bits::Bits;
use crate::deadlock::is_freeze_deadlock;
use crate::direction::Direction;
use crate::distance::{PushDistances, UNREACHABLE};
use crate::grid::{Grid, State};
use crate::hash::FastMap;
use crate::level::Level;
use std::cmp::Reverse;
use std::collections::{BinaryHeap, VecDeque};
use std::time::Instant;

/// Solves `level` from its start state within `config`'s limits.
pub fn solve(level: &Level, config: &SolverConfig) -> Report {
    Solver::new(level.grid()).solve(level.state(), config)
}

/// A solver for one grid; its tables (push distances, dead squares) are computed once and can
/// serve many states of that grid (e.g. replanning).
pub struct Solver {
    grid: Grid,
    dist: PushDistances,
}

#[derive(Clone, Copy)]
struct Node {
    boxes: Bits,
    /// The player's actual cell after the push that led here.
    player: u16,
    parent: u32,
    g: u16,
}

const ROOT: u32 = u32::MAX;

impl Solver {
    /// Precomputes the tables of `grid`.
    pub fn new(grid: &Grid) -> Solver {
        Solver {
            grid: grid.clone(),
            dist: PushDistances::new(grid),
        }
    }

    /// The grid the tables were computed for.
    pub fn grid(&self) -> &Grid {
        &self.grid
    }

    /// Lower bound on the pushes left from `boxes`, or `None` if some box can reach no
    /// target in any matching.
    fn bound(&self, matcher: &mut Matcher, boxes: &[usize]) -> Option<u32> {
        matcher.min_cost(|b, t| match self.dist.get(t, boxes[b]) {
            UNREACHABLE => INFINITE,
            d => d as u32,
        })
    }

    /// Whether a push that left a box on `to`, giving the boxes `boxes` (which include `to`),
    /// made a position the search prunes: `to` is a dead square, the push froze a box off a
    /// target, or no assignment of boxes to targets exists. Each is a proven deadlock (`true`
    /// means the position can never be solved; `false` does not mean it can). Positions no
    /// level has but an estimate may (a box on the grid's outer ring, or not as many boxes
    /// as targets) are never called dead here, as the rules assume a level's shape.
    pub fn pruned_after_push(&self, boxes: &Bits, to: usize) -> bool {
        self.level_shaped(boxes)
            && (self.dead_or_frozen(self.dist.dead_squares(), boxes, to) || self.unmatched(boxes))
    }

    /// Whether the boxes `boxes` already stand in a position the search would prune, by the
    /// rules of [`Solver::pruned_after_push`] applied to every box: then every push from it
    /// is pruned too. (For an estimated position this says the estimate is wrong rather
    /// than that the game is lost.)
    pub fn pruned(&self, boxes: &Bits) -> bool {
        let dead = self.dist.dead_squares();
        self.level_shaped(boxes)
            && (boxes.iter().any(|b| self.dead_or_frozen(dead, boxes, b)) || self.unmatched(boxes))
    }

    /// Whether `boxes` are as many as the targets and all off the grid's outer ring, as in
    /// every level (the freeze test needs the walls around each box, the matching one box
    /// per target).
    fn level_shaped(&self, boxes: &Bits) -> bool {
        let (h, w) = (self.grid.height(), self.grid.width());
        boxes.len() == self.dist.targets().len()
            && boxes.iter().all(|c| {
                let (r, col) = self.grid.row_col(c);
                r > 0 && col > 0 && r + 1 < h && col + 1 < w
            })
    }

    /// Whether no assignment of the boxes `boxes` to the targets exists.
    fn unmatched(&self, boxes: &Bits) -> bool {
        let list: Vec<usize> = boxes.iter().collect();
        self.bound(&mut Matcher::new(list.len()), &list).is_none()
    }

    /// The two local rules of [`Solver::pruned_after_push`]: `to` is one of the `dead`
    /// squares, or the push froze a box off a target.
    fn dead_or_frozen(&self, dead: &Bits, boxes: &Bits, to: usize) -> bool {
        dead.contains(to) || is_freeze_deadlock(&self.grid, dead, boxes, to)
    }

    /// Searches for a push-optimal solution from `start`.
    pub fn solve(&self, start: &State, config: &SolverConfig) -> Report {
        let t0 = Instant::now();
        let grid = &self.grid;
        let n_boxes = start.boxes.len();
        let mut matcher = Matcher::new(n_boxes);
        let mut box_list = Vec::with_capacity(n_boxes);
        let report = |outcome, expanded, generated| Report {
            outcome,
            expanded,
            generated,
            elapsed: t0.elapsed(),
        };
        let dead = *self.dist.dead_squares();
        if start.boxes == *grid.targets() {
            return report(
                Outcome::Solved(Solution {
                    moves: vec![],
                    pushes: 0,
                }),
                0,
                1,
            );
        }
        box_list.extend(start.boxes.iter());
        let Some(h0) = self.bound(&mut matcher, &box_list) else {
            return report(Outcome::Unsolvable, 0, 1);
        };
        if !start.boxes.and_not(grid.targets()).and(&dead).is_empty() {
            return report(Outcome::Unsolvable, 0, 1);
        }

        let mut nodes: Vec<Node> = vec![Node {
            boxes: start.boxes,
            player: start.player as u16,
            parent: ROOT,
            g: 0,
        }];
        let mut seen: FastMap<(Bits, u16), u16> = FastMap::default();
        let root_reach = grid.flood(start.player, &start.boxes);
        seen.insert((start.boxes, first(&root_reach)), 0);
        // Max-heap on (-f, g): smallest f first, deeper nodes first among equals.
        let mut open: BinaryHeap<(Reverse<u32>, u16, u32)> = BinaryHeap::new();
        open.push((Reverse(h0), 0, 0));
        let mut expanded = 0usize;

        while let Some((Reverse(_f), g, idx)) = open.pop() {
            let node = nodes[idx as usize];
            if node.g != g {
                continue;
            }
            let reach = grid.flood(node.player as usize, &node.boxes);
            if seen
                .get(&(node.boxes, first(&reach)))
                .is_some_and(|&best| best < g)
            {
                continue;
            }
            expanded += 1;
            if expanded > config.max_nodes {
                return report(Outcome::NodeLimit, expanded - 1, nodes.len());
            }
            if expanded.is_multiple_of(1024) && t0.elapsed() > config.time_limit {
                return report(Outcome::TimeLimit, expanded, nodes.len());
            }
            for b in node.boxes.iter() {
                for dir in Direction::ALL {
                    let from = grid.neighbour(b, dir.opposite()).expect("enclosed");
                    let to = grid.neighbour(b, dir).expect("enclosed");
                    if !reach.contains(from) || grid.is_wall(to) || node.boxes.contains(to) {
                        continue;
                    }
                    let mut boxes = node.boxes;
                    boxes.remove(b);
                    boxes.insert(to);
                    if self.dead_or_frozen(&dead, &boxes, to) {
                        continue;
                    }
                    let child_g = g + 1;
                    let key = (boxes, first(&grid.flood(b, &boxes)));
                    if seen.get(&key).is_some_and(|&best| best <= child_g) {
                        continue;
                    }
                    box_list.clear();
                    box_list.extend(boxes.iter());
                    let Some(h) = self.bound(&mut matcher, &box_list) else {
                        continue;
                    };
                    seen.insert(key, child_g);
                    nodes.push(Node {
                        boxes,
                        player: b as u16,
                        parent: idx,
                        g: child_g,
                    });
                    let child = (nodes.len() - 1) as u32;
                    if boxes == *grid.targets() {
                        // With unit costs and a consistent bound, the first goal generated is
                        // optimal (its parent was popped with f equal to the goal's cost).
                        let solution = self.reconstruct(start, &nodes, child);
                        return report(Outcome::Solved(solution), expanded, nodes.len());
                    }
                    open.push((Reverse(child_g as u32 + h), child_g, child));
                }
            }
        }
        report(Outcome::Unsolvable, expanded, nodes.len())
    }

    /// Turns the chain of push states ending at `goal` into player moves.
    fn reconstruct(&self, start: &State, nodes: &[Node], goal: u32) -> Solution {
        let mut chain = Vec::new();
        let mut i = goal;
        while i != ROOT {
            chain.push(nodes[i as usize]);
            i = nodes[i as usize].parent;
        }
        chain.reverse();
        let grid = &self.grid;
        let mut moves = Vec::new();
        let mut state = *start;
        for pair in chain.windows(2) {
            let (before, after) = (pair[0], pair[1]);
            let moved_from = before
                .boxes
                .and_not(&after.boxes)
                .iter()
                .next()
                .expect("one box moved");
            let moved_to = after
                .boxes
                .and_not(&before.boxes)
                .iter()
                .next()
                .expect("one box moved");
            let dir = Direction::ALL
                .into_iter()
                .find(|&d| grid.neighbour(moved_from, d) == Some(moved_to))
                .expect("adjacent push");
            let stand = grid.neighbour(moved_from, dir.opposite()).expect("enclosed");
            moves.extend(path(grid, &state.boxes, state.player, stand).expect("reachable"));
            moves.push(dir);
            state = State {
                player: moved_from,
                boxes: after.boxes,
            };
        }
        Solution {
            pushes: chain.len() - 1,
            moves,
        }
    }
}

/// The smallest cell of a non-empty set (the normalised player position).
#[inline]
fn first(reach: &Bits) -> u16 {
    reach.iter().next().expect("the player's cell is reachable") as u16
}

/// A shortest walk from `from` to `to` that avoids walls and boxes.
pub fn path(grid: &Grid, boxes: &Bits, from: usize, to: usize) -> Option<Vec<Direction>> {
    if from == to {
        return Some(vec![]);
    }
    let mut prev: Vec<Option<(usize, Direction)>> = vec![None; grid.cells()];
    let mut queue = VecDeque::from([from]);
    let mut seen = Bits::EMPTY;
    seen.insert(from);
    while let Some(c) = queue.pop_front() {
        for d in Direction::ALL {
            let Some(n) = grid.neighbour(c, d) else { continue };
            if seen.contains(n) || grid.is_wall(n) || boxes.contains(n) {
                continue;
            }
            seen.insert(n);
            prev[n] = Some((c, d));
            if n == to {
                let mut out = Vec::new();
                let mut cur = to;
                while let Some((p, d)) = prev[cur] {
                    out.push(d);
                    cur = p;
                }
                out.reverse();
                return Some(out);
            }
            queue.push_back(n);
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rules::{apply_move, is_solved};

    fn replay(level: &Level, moves: &[Direction]) -> bool {
        let mut s = *level.state();
        for &d in moves {
            if apply_move(level.grid(), &mut s, d) == crate::rules::Outcome::Blocked {
                return false;
            }
        }
        is_solved(level.grid(), &s)
    }

    #[test]
    fn solves_a_small_level_and_the_moves_replay() {
        let level: Level = "#######\n#.  $ #\n# @ $.#\n#     #\n#######".parse().unwrap();
        let r = solve(&level, &SolverConfig::default());
        let s = r.solution().expect("solvable");
        assert!(replay(&level, &s.moves), "moves {}", s.lurd());
        assert_eq!(s.pushes, 4);
    }

    #[test]
    fn pushes_the_search_prunes_are_called_dead_and_others_not() {
        // Targets at (1, 4) and (3, 4); the boxes below are placed by hand.
        let level: Level = "#######\n#   .##\n# @$  #\n#  $. #\n#######".parse().unwrap();
        let g = level.grid();
        let solver = Solver::new(g);
        let boxes = |cells: &[(usize, usize)]| {
            let mut b = Bits::EMPTY;
            for &(r, c) in cells {
                b.insert(g.index(r, c));
            }
            b
        };
        let dead = |cells: &[(usize, usize)], (r, c): (usize, usize)| {
            solver.pruned_after_push(&boxes(cells), g.index(r, c))
        };
        // A corner off a target is a dead square.
        assert!(dead(&[(1, 1), (3, 3)], (1, 1)));
        // Two boxes side by side against the top wall freeze each other, neither on a target,
        // though each cell alone is live.
        assert!(dead(&[(1, 2), (1, 3)], (1, 3)));
        assert!(!dead(&[(1, 3), (3, 3)], (1, 3)));
        assert!(!dead(&[(2, 4), (3, 3)], (2, 4)));
        // Positions only an estimate has are never called dead: a box on the outer ring, or
        // not as many boxes as targets (even with a box in a corner).
        assert!(!dead(&[(0, 3), (3, 3)], (0, 3)));
        assert!(!dead(&[(1, 1)], (1, 1)));
        assert!(!dead(&[(1, 1), (2, 2), (3, 3)], (1, 1)));
        assert!(!solver.pruned(&boxes(&[(1, 1), (2, 2), (3, 3)])));
        // Whole positions: the same rules on every box.
        assert!(solver.pruned(&boxes(&[(1, 1), (3, 3)])));
        assert!(solver.pruned(&boxes(&[(1, 2), (1, 3)])));
        assert!(!solver.pruned(&boxes(&[(2, 4), (3, 3)])));
        assert!(!solver.pruned(&level.state().boxes));
    }

    #[test]
    fn reports_unsolvable_without_panicking() {
        let level: Level = "######\n#@ $.#\n#$  .#\n######".parse().unwrap();
        assert_eq!(
            solve(&level, &SolverConfig::default()).outcome,
            Outcome::Unsolvable
        );
    }
}
