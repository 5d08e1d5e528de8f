//! The static part of a level (walls and targets) and the dynamic part (player and boxes).

use crate::bits::{Bits, MAX_CELLS};
use crate::direction::Direction;
use crate::error::InvalidLevel;
use serde::{Deserialize, Serialize};

/// What does not move: the size of the board, its walls and its targets.
///
/// Cells are addressed by index `row * width + col`; row 0 is the top (north) row.
#[derive(Clone, PartialEq, Eq, Hash, Debug, Serialize, Deserialize)]
pub struct Grid {
    width: usize,
    height: usize,
    walls: Bits,
    targets: Bits,
}

/// What moves: the player's cell and the set of box cells.
#[derive(Clone, Copy, PartialEq, Eq, Hash, Debug, Serialize, Deserialize)]
pub struct State {
    /// Cell index of the player.
    pub player: usize,
    /// Cell indices of the boxes.
    pub boxes: Bits,
}

impl Grid {
    /// A grid of the given size; fails if the size is outside 3x3 ..= [`MAX_CELLS`] cells.
    pub fn new(width: usize, height: usize, walls: Bits, targets: Bits) -> Result<Grid, InvalidLevel> {
        if width < 3 || height < 3 || width * height > MAX_CELLS {
            return Err(InvalidLevel::BadSize {
                width,
                height,
                max: MAX_CELLS,
            });
        }
        Ok(Grid {
            width,
            height,
            walls,
            targets,
        })
    }

    /// Width in cells.
    #[inline]
    pub fn width(&self) -> usize {
        self.width
    }

    /// Height in cells.
    #[inline]
    pub fn height(&self) -> usize {
        self.height
    }

    /// Number of cells.
    #[inline]
    pub fn cells(&self) -> usize {
        self.width * self.height
    }

    /// Cell index of (row, col).
    #[inline]
    pub fn index(&self, row: usize, col: usize) -> usize {
        row * self.width + col
    }

    /// (row, col) of a cell index.
    #[inline]
    pub fn row_col(&self, cell: usize) -> (usize, usize) {
        (cell / self.width, cell % self.width)
    }

    /// The set of wall cells.
    #[inline]
    pub fn walls(&self) -> &Bits {
        &self.walls
    }

    /// The set of target cells.
    #[inline]
    pub fn targets(&self) -> &Bits {
        &self.targets
    }

    /// Whether the cell is a wall.
    #[inline]
    pub fn is_wall(&self, cell: usize) -> bool {
        self.walls.contains(cell)
    }

    /// Whether the cell is a target.
    #[inline]
    pub fn is_target(&self, cell: usize) -> bool {
        self.targets.contains(cell)
    }

    /// The neighbour of `cell` in direction `dir`, or `None` off the grid.
    #[inline]
    pub fn neighbour(&self, cell: usize, dir: Direction) -> Option<usize> {
        let (r, c) = self.row_col(cell);
        let (dr, dc) = dir.delta();
        let (nr, nc) = (r as isize + dr, c as isize + dc);
        if nr < 0 || nc < 0 || nr >= self.height as isize || nc >= self.width as isize {
            None
        } else {
            Some(nr as usize * self.width + nc as usize)
        }
    }

    /// Cells reachable from `start` through non-wall cells not in `blocked` (4-connected),
    /// including `start` itself.
    pub fn flood(&self, start: usize, blocked: &Bits) -> Bits {
        let mut seen = Bits::EMPTY;
        let mut stack = [0usize; MAX_CELLS];
        let mut top = 0;
        seen.insert(start);
        stack[top] = start;
        top += 1;
        while top > 0 {
            top -= 1;
            let cell = stack[top];
            for dir in Direction::ALL {
                if let Some(n) = self.neighbour(cell, dir)
                    && !seen.contains(n)
                    && !self.walls.contains(n)
                    && !blocked.contains(n)
                {
                    seen.insert(n);
                    stack[top] = n;
                    top += 1;
                }
            }
        }
        seen
    }

    /// Non-wall cells connected to the outside of the grid (through the border).
    pub fn exterior(&self) -> Bits {
        let mut out = Bits::EMPTY;
        for cell in 0..self.cells() {
            let (r, c) = self.row_col(cell);
            let border = r == 0 || c == 0 || r + 1 == self.height || c + 1 == self.width;
            if border && !self.walls.contains(cell) && !out.contains(cell) {
                out = out.or(&self.flood(cell, &Bits::EMPTY));
            }
        }
        out
    }
}
