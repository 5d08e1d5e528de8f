//! The paper's five difficulty levels (generated, then padded with walls to 10x10).

use crate::error::{Error, Result};
use serde::{Deserialize, Serialize};
use std::fmt;
use std::str::FromStr;

/// Difficulty levels 1-5 of the paper (WORLD.md section 10).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
pub enum Difficulty {
    /// Level 1, "easy": 5x5 grid, 1 box.
    Easy,
    /// Level 2: 7x7 grid, 1 box.
    Two,
    /// Level 3: 7x7 grid, 2 boxes.
    Three,
    /// Level 4, "medium": 8x8 grid, 3 boxes.
    Medium,
    /// Level 5, "hard": 10x10 grid, 4 boxes (Boxoban-sized).
    Hard,
}

/// Size of the padded board every difficulty is placed on.
pub const PADDED_SIZE: usize = 10;

impl Difficulty {
    /// All five levels in order.
    pub const ALL: [Difficulty; 5] = [
        Difficulty::Easy,
        Difficulty::Two,
        Difficulty::Three,
        Difficulty::Medium,
        Difficulty::Hard,
    ];

    /// The level with number `n` in 1..=5.
    pub fn from_number(n: u8) -> Result<Difficulty> {
        Difficulty::ALL
            .get((n as usize).wrapping_sub(1))
            .copied()
            .ok_or_else(|| Error::Generator(format!("difficulty must be 1-5, got {n}")))
    }

    /// The number of this level, 1..=5.
    pub fn number(self) -> u8 {
        self as u8 + 1
    }

    /// Grid side in cells, outer wall ring included.
    pub fn size(self) -> usize {
        match self {
            Difficulty::Easy => 5,
            Difficulty::Two | Difficulty::Three => 7,
            Difficulty::Medium => 8,
            Difficulty::Hard => 10,
        }
    }

    /// Number of boxes.
    pub fn boxes(self) -> usize {
        match self {
            Difficulty::Easy | Difficulty::Two => 1,
            Difficulty::Three => 2,
            Difficulty::Medium => 3,
            Difficulty::Hard => 4,
        }
    }
}

impl fmt::Display for Difficulty {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}", self.number())
    }
}

impl FromStr for Difficulty {
    type Err = Error;

    fn from_str(s: &str) -> Result<Difficulty> {
        match s.trim().to_ascii_lowercase().as_str() {
            "easy" => Ok(Difficulty::Easy),
            "medium" => Ok(Difficulty::Medium),
            "hard" => Ok(Difficulty::Hard),
            other => other
                .parse::<u8>()
                .map_err(|_| {
                    Error::Generator(format!(
                        "unknown difficulty {other:?}: use 1-5, easy, medium or hard"
                    ))
                })
                .and_then(Difficulty::from_number),
        }
    }
}
