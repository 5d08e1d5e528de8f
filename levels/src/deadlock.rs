//! Freeze deadlocks: a box that can move along neither axis and is not on a target.
//!
//! A box is blocked along an axis when a wall is beside it on that axis, when both cells beside
//! it on that axis are dead squares, or when a box beside it is itself frozen (checked with the
//! first box treated as a wall, which ends the recursion). A frozen box off a target can never
//! be solved; frozen boxes on targets are fine.

use crate::bits::Bits;
use crate::direction::Direction;
use crate::grid::Grid;

/// Whether the box on `cell` (just pushed there) makes the position a freeze deadlock, given
/// the boxes `boxes` (which include `cell`) and the grid's `dead` squares.
pub fn is_freeze_deadlock(grid: &Grid, dead: &Bits, boxes: &Bits, cell: usize) -> bool {
    let mut as_wall = Bits::EMPTY;
    if !frozen(grid, dead, boxes, cell, &mut as_wall) {
        return false;
    }
    if !grid.is_target(cell) {
        return true;
    }
    // The pushed box sits on a target; a frozen neighbour off a target is still a deadlock
    // (e.g. completing a 2x2 block of boxes).
    Direction::ALL.iter().any(|&d| {
        grid.neighbour(cell, d).is_some_and(|n| {
            boxes.contains(n) && !grid.is_target(n) && frozen(grid, dead, boxes, n, &mut Bits::default())
        })
    })
}

fn frozen(grid: &Grid, dead: &Bits, boxes: &Bits, cell: usize, as_wall: &mut Bits) -> bool {
    blocked(
        grid,
        dead,
        boxes,
        cell,
        [Direction::West, Direction::East],
        as_wall,
    ) && blocked(
        grid,
        dead,
        boxes,
        cell,
        [Direction::North, Direction::South],
        as_wall,
    )
}

fn blocked(
    grid: &Grid,
    dead: &Bits,
    boxes: &Bits,
    cell: usize,
    axis: [Direction; 2],
    as_wall: &mut Bits,
) -> bool {
    let side = |d| grid.neighbour(cell, d).expect("boxes are enclosed by walls");
    let (a, b) = (side(axis[0]), side(axis[1]));
    let solid = |c: usize| grid.is_wall(c) || as_wall.contains(c);
    if solid(a) || solid(b) {
        return true;
    }
    if dead.contains(a) && dead.contains(b) {
        return true;
    }
    as_wall.insert(cell);
    let result = (boxes.contains(a) && frozen(grid, dead, boxes, a, as_wall))
        || (boxes.contains(b) && frozen(grid, dead, boxes, b, as_wall));
    as_wall.remove(cell);
    result
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::distance::PushDistances;
    use crate::level::Level;

    fn check(text: &str, row: usize, col: usize) -> bool {
        let level: Level = text.parse().unwrap();
        let g = level.grid();
        let d = PushDistances::new(g);
        is_freeze_deadlock(g, d.dead_squares(), &level.state().boxes, g.index(row, col))
    }

    #[test]
    fn box_in_corner_off_target_is_frozen() {
        assert!(check("#####\n#$ .#\n#@  #\n#####", 1, 1));
    }

    #[test]
    fn box_in_corner_on_target_is_fine() {
        assert!(!check("#####\n#*  #\n#@  #\n#####", 1, 1));
    }

    #[test]
    fn two_boxes_against_a_wall_are_frozen() {
        // Side by side along the top wall: neither can move up/down, each blocks the other.
        assert!(check("#######\n# $$  #\n#  .. #\n#  @  #\n#######", 1, 3));
    }

    #[test]
    fn a_2x2_block_is_frozen_even_if_the_pushed_box_is_on_a_target() {
        let text = "########\n#      #\n# *$   #\n# $$ @ #\n#   .. #\n#   .  #\n########";
        assert!(check(text, 2, 2));
    }

    #[test]
    fn a_free_box_is_not_frozen() {
        assert!(!check("#######\n#     #\n#  $  #\n#  .@ #\n#######", 2, 3));
    }
}
