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

/// An abstract Sokoban action: stay, or move (and maybe push) in a direction.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum Action {
    /// Do nothing.
    NoOp,
    /// Move one cell, pushing a box if one is in the way.
    Move(Direction),
}

impl Action {
    /// The five actions in the order no-op, N, E, S, W (index 0..5).
    pub const ALL: [Action; 5] = [
        Action::NoOp,
        Action::Move(Direction::North),
        Action::Move(Direction::East),
        Action::Move(Direction::South),
        Action::Move(Direction::West),
    ];

    /// The action with the given index in [`Action::ALL`], if any.
    pub fn from_index(i: usize) -> Option<Action> {
        Action::ALL.get(i).copied()
    }
}
