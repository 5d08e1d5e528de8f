//! A Sokoban level: a [`Grid`] and a starting [`State`], validated once on construction.

use crate::bits::Bits;
use crate::error::InvalidLevel;
use crate::grid::{Grid, State};
use serde::{Deserialize, Serialize};

/// A valid Sokoban level: exactly one player, as many boxes as targets (at least one), and the
/// player, every box and every target enclosed by walls.
#[derive(Clone, PartialEq, Eq, Hash, Debug, Serialize, Deserialize)]
pub struct Level {
    grid: Grid,
    state: State,
}

impl Level {
    /// Builds and validates a level. `players` lists every player cell found in the input so
    /// that zero or several players are reported as such.
    pub fn from_parts(grid: Grid, players: &[usize], boxes: Bits) -> Result<Level, InvalidLevel> {
        let player = match players {
            [] => return Err(InvalidLevel::NoPlayer),
            [p] => *p,
            many => return Err(InvalidLevel::ManyPlayers(many.len())),
        };
        let (nb, nt) = (boxes.len(), grid.targets().len());
        if nb != nt {
            return Err(InvalidLevel::CountMismatch {
                boxes: nb,
                targets: nt,
            });
        }
        if nb == 0 {
            return Err(InvalidLevel::NoBoxes);
        }
        let exterior = grid.exterior();
        let mut things = boxes.or(grid.targets());
        things.insert(player);
        if let Some(cell) = things.and(&exterior).iter().next() {
            let (row, col) = grid.row_col(cell);
            return Err(InvalidLevel::NotEnclosed { row, col });
        }
        Ok(Level {
            grid,
            state: State { player, boxes },
        })
    }

    /// Replaces the dynamic state; the caller guarantees it is reachable-shaped (same box
    /// count, on non-wall cells).
    pub fn with_state(&self, state: State) -> Level {
        debug_assert_eq!(state.boxes.len(), self.state.boxes.len());
        debug_assert!(state.boxes.and(self.grid.walls()).is_empty());
        Level {
            grid: self.grid.clone(),
            state,
        }
    }

    /// The static grid.
    #[inline]
    pub fn grid(&self) -> &Grid {
        &self.grid
    }

    /// The starting state.
    #[inline]
    pub fn state(&self) -> &State {
        &self.state
    }

    /// Width in cells.
    pub fn width(&self) -> usize {
        self.grid.width()
    }

    /// Height in cells.
    pub fn height(&self) -> usize {
        self.grid.height()
    }

    /// (row, col) of the player.
    pub fn player(&self) -> (usize, usize) {
        self.grid.row_col(self.state.player)
    }

    /// (row, col) of each box, row-major order.
    pub fn boxes(&self) -> Vec<(usize, usize)> {
        self.state.boxes.iter().map(|c| self.grid.row_col(c)).collect()
    }

    /// (row, col) of each target, row-major order.
    pub fn targets(&self) -> Vec<(usize, usize)> {
        self.grid.targets().iter().map(|c| self.grid.row_col(c)).collect()
    }

    /// (row, col) of each wall cell, row-major order.
    pub fn walls(&self) -> Vec<(usize, usize)> {
        self.grid.walls().iter().map(|c| self.grid.row_col(c)).collect()
    }

    /// Number of boxes (equal to the number of targets).
    pub fn num_boxes(&self) -> usize {
        self.state.boxes.len()
    }

    /// Whether every box is on a target.
    pub fn is_solved(&self) -> bool {
        self.state.boxes == *self.grid.targets()
    }

    /// The level surrounded by walls to `width` x `height`, centred (an odd remainder goes to
    /// the right and bottom).
    pub fn padded(&self, width: usize, height: usize) -> Result<Level, InvalidLevel> {
        let (w, h) = (self.width(), self.height());
        if width < w || height < h {
            return Err(InvalidLevel::PadTooSmall {
                width: w,
                height: h,
                to_width: width,
                to_height: height,
            });
        }
        let (dc, dr) = ((width - w) / 2, (height - h) / 2);
        let map = |cell: usize| {
            let (r, c) = self.grid.row_col(cell);
            (r + dr) * width + c + dc
        };
        let mut walls = Bits::EMPTY;
        for r in 0..height {
            for c in 0..width {
                let inside = (dr..dr + h).contains(&r) && (dc..dc + w).contains(&c);
                if !inside || self.grid.is_wall((r - dr) * w + (c - dc)) {
                    walls.insert(r * width + c);
                }
            }
        }
        let targets = self.grid.targets().iter().map(map).collect();
        let grid = Grid::new(width, height, walls, targets)?;
        let boxes = self.state.boxes.iter().map(map).collect();
        Level::from_parts(grid, &[map(self.state.player)], boxes)
    }
}
