//! Push distances from every cell to every target, ignoring other boxes, and the dead squares
//! they imply.
//!
//! A box on `b` can be pushed to `b + d` when `b - d` (where the player stands) and `b + d` are
//! not walls. Searching backwards from each target by pulls gives, for every cell, the fewest
//! pushes that bring a lone box from that cell onto the target. A non-target cell from which
//! no target can be reached is a dead square: a box there can never be solved.

use crate::bits::Bits;
use crate::direction::Direction;
use crate::grid::Grid;
use std::collections::VecDeque;

/// Marks an unreachable (cell, target) pair.
pub const UNREACHABLE: u16 = u16::MAX;

/// Push distances of one grid.
#[derive(Clone, Debug)]
pub struct PushDistances {
    cells: usize,
    targets: Vec<usize>,
    /// `dist[t * cells + c]`: pushes from cell `c` to target `targets[t]`.
    dist: Vec<u16>,
    dead: Bits,
}

impl PushDistances {
    /// Computes the tables for `grid`.
    pub fn new(grid: &Grid) -> PushDistances {
        let cells = grid.cells();
        let targets: Vec<usize> = grid.targets().iter().collect();
        let mut dist = vec![UNREACHABLE; targets.len() * cells];
        let mut queue = VecDeque::new();
        for (t, &target) in targets.iter().enumerate() {
            let row = &mut dist[t * cells..(t + 1) * cells];
            row[target] = 0;
            queue.push_back(target);
            while let Some(b) = queue.pop_front() {
                for dir in Direction::ALL {
                    // Pull the box from b to b + d: the player stands on b + d and steps to b + 2d.
                    let Some(to) = grid.neighbour(b, dir) else {
                        continue;
                    };
                    let Some(stand) = grid.neighbour(to, dir) else {
                        continue;
                    };
                    if grid.is_wall(to) || grid.is_wall(stand) || row[to] != UNREACHABLE {
                        continue;
                    }
                    row[to] = row[b] + 1;
                    queue.push_back(to);
                }
            }
        }
        let mut dead = Bits::EMPTY;
        for c in 0..cells {
            let live = (0..targets.len()).any(|t| dist[t * cells + c] != UNREACHABLE);
            if !grid.is_wall(c) && !live {
                dead.insert(c);
            }
        }
        PushDistances {
            cells,
            targets,
            dist,
            dead,
        }
    }

    /// Pushes needed to bring a lone box from `cell` to the `t`-th target (row-major order),
    /// or [`UNREACHABLE`].
    #[inline]
    pub fn get(&self, t: usize, cell: usize) -> u16 {
        self.dist[t * self.cells + cell]
    }

    /// The target cells, in the order used by [`PushDistances::get`].
    pub fn targets(&self) -> &[usize] {
        &self.targets
    }

    /// Non-wall cells from which no target can be reached by pushes.
    pub fn dead_squares(&self) -> &Bits {
        &self.dead
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::level::Level;

    #[test]
    fn corners_are_dead_and_distances_count_pushes() {
        let level: Level = "######\n#    #\n# $ .#\n#@   #\n######".parse().unwrap();
        let g = level.grid();
        let d = PushDistances::new(g);
        for (r, c) in [(1, 1), (1, 4), (3, 1), (3, 4)] {
            assert!(
                d.dead_squares().contains(g.index(r, c)),
                "corner ({r},{c}) is dead"
            );
        }
        assert!(!d.dead_squares().contains(g.index(2, 2)));
        assert_eq!(d.get(0, g.index(2, 2)), 2);
        assert_eq!(d.get(0, g.index(2, 4)), 0);
        // Along the top wall a box can only slide sideways, never reach row 2.
        assert!(d.dead_squares().contains(g.index(1, 2)));
    }
}
