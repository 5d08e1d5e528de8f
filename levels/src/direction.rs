//! The four grid directions and the abstract actions built on them.

use serde::{Deserialize, Serialize};

/// A direction on the grid. North is row - 1 (towards world +y).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum Direction {
    /// Row - 1 (world +y).
    North,
    /// Column + 1 (world +x).
    East,
    /// Row + 1 (world -y).
    South,
    /// Column - 1 (world -x).
    West,
}

impl Direction {
    /// All four directions in the order N, E, S, W.
    pub const ALL: [Direction; 4] = [
        Direction::North,
        Direction::East,
        Direction::South,
        Direction::West,
    ];

    /// Change in (row, column) for one step.
    #[inline]
    pub fn delta(self) -> (isize, isize) {
        match self {
            Direction::North => (-1, 0),
            Direction::East => (0, 1),
            Direction::South => (1, 0),
            Direction::West => (0, -1),
        }
    }

    /// Change of the cell index for one step on a grid of the given width.
    #[inline]
    pub fn offset(self, width: usize) -> isize {
        let (dr, dc) = self.delta();
        dr * width as isize + dc
    }

    /// The opposite direction.
    #[inline]
    pub fn opposite(self) -> Direction {
        match self {
            Direction::North => Direction::South,
            Direction::East => Direction::West,
            Direction::South => Direction::North,
            Direction::West => Direction::East,
        }
    }

    /// Index in [`Direction::ALL`].
    #[inline]
    pub fn index(self) -> usize {
        self as usize
    }

    /// Lower-case letter in the LURD convention of Sokoban solutions (`u r d l`).
    pub fn lurd(self) -> char {
        match self {
            Direction::North => 'u',
            Direction::East => 'r',
            Direction::South => 'd',
            Direction::West => 'l',
        }
    }
}

/// The abstract action space, shared by the abstract env (`SokobanEnv`), the planner's
/// instructions in the physical world and every network head: move one cell north, east,
/// south or west (pushing a box if one is in the way), or stay.
///
/// **Index order** (the one definition every policy and Q head relies on):
/// 0 = north, 1 = east, 2 = south, 3 = west, 4 = stay. The four moves share
/// [`Direction::index`], so `Action::from_direction(d).index() == d.index()`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[repr(u8)]
pub enum Action {
    /// Move one cell north (row - 1, world +y).
    North = 0,
    /// Move one cell east (column + 1, world +x).
    East = 1,
    /// Move one cell south (row + 1, world -y).
    South = 2,
    /// Move one cell west (column - 1, world -x).
    West = 3,
    /// Stay on the current cell (a no-op in the abstract env).
    Stay = 4,
}

impl Action {
    /// Number of actions (the width of a policy or Q head).
    pub const COUNT: usize = 5;

    /// All five in index order: N, E, S, W, stay.
    pub const ALL: [Action; Action::COUNT] = [
        Action::North,
        Action::East,
        Action::South,
        Action::West,
        Action::Stay,
    ];

    /// Index in [`Action::ALL`] (the network index).
    #[inline]
    pub fn index(self) -> usize {
        self as usize
    }

    /// The action with the given index in [`Action::ALL`], if any.
    #[inline]
    pub fn from_index(i: usize) -> Option<Action> {
        Action::ALL.get(i).copied()
    }

    /// The grid direction, `None` for stay.
    #[inline]
    pub fn direction(self) -> Option<Direction> {
        match self {
            Action::North => Some(Direction::North),
            Action::East => Some(Direction::East),
            Action::South => Some(Direction::South),
            Action::West => Some(Direction::West),
            Action::Stay => None,
        }
    }

    /// The move in direction `d`.
    #[inline]
    pub fn from_direction(d: Direction) -> Action {
        Action::ALL[d.index()]
    }

    /// A short lower-case name (`north`, ..., `stay`).
    pub fn name(self) -> &'static str {
        match self {
            Action::North => "north",
            Action::East => "east",
            Action::South => "south",
            Action::West => "west",
            Action::Stay => "stay",
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn index_order_is_north_east_south_west_stay() {
        for (i, a) in Action::ALL.iter().enumerate() {
            assert_eq!(a.index(), i);
            assert_eq!(Action::from_index(i), Some(*a));
        }
        assert_eq!(Action::from_index(Action::COUNT), None);
        for d in Direction::ALL {
            assert_eq!(Action::from_direction(d).index(), d.index());
            assert_eq!(Action::from_direction(d).direction(), Some(d));
        }
        assert_eq!(Action::Stay.direction(), None);
    }
}
