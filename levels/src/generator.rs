//! The level generator of I2A / gym-sokoban (WORLD.md section 10), for any size and box count.
//!
//! 1. **Topology**: a random walk of `walk_steps` steps (default `1.7 * (H + W)`) that changes
//!    direction with probability 0.35 and ORs one of five 3x3 masks (two bars, two L-shapes, a
//!    2x2 block) into the floor around its position at each step; the border is wall.
//! 2. **Placement**: the player, then one target per box, on distinct random floor cells.
//! 3. **Reverse play** from the solved state (every box on a target): a depth-first search over
//!    pulls and plain moves (depth below `max_depth`, at most `max_states` distinct states)
//!    keeps the state maximising `box_swaps * sum(Manhattan(box, its target))`, where
//!    `box_swaps` counts changes of the pulled box along the path; states with a box on a target
//!    score 0. A topology whose best score is 0 is redrawn (up to `topology_tries` times per
//!    round, and rounds repeat up to `max_rounds`).
//!
//! Reverse play only undoes legal pushes, so every level is solvable; with `verify` on, the
//! solver confirms it anyway. Everything is drawn from one ChaCha8 stream seeded by the seed,
//! so the same seed gives the same level on any machine and thread count.
//!
//! \[choice\] gym-sokoban's code passes the parent's last pull down its recursion, which makes
//! `box_swaps` count every pull; we count changes of the pulled box, as its comments intend.

use crate::bits::Bits;
use crate::difficulty::{Difficulty, PADDED_SIZE};
use crate::direction::Direction;
use crate::error::{Error, Result};
use crate::grid::Grid;
use crate::hash::FastSet;
use crate::level::Level;
use crate::solver::{SolverConfig, solve};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

/// Parameters of the generator.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct GeneratorConfig {
    /// Grid width in cells, outer walls included (default 10).
    pub width: usize,
    /// Grid height in cells, outer walls included (default 10).
    pub height: usize,
    /// Number of boxes (default 4).
    pub boxes: usize,
    /// Random-walk length; `None` means `floor(1.7 * (width + height))` (default `None`).
    pub walk_steps: Option<usize>,
    /// Probability of changing direction at each walk step (default 0.35).
    pub p_change_direction: f64,
    /// Reverse-play depth limit (default 300, as gym-sokoban's `ttl`).
    pub max_depth: usize,
    /// Reverse-play limit on distinct states (default 300,000).
    pub max_states: usize,
    /// Topologies tried per round before giving up on the round (default 4).
    pub topology_tries: usize,
    /// Rounds before the generator reports failure (default 100).
    pub max_rounds: usize,
    /// Pad the result with walls to this size, centred (default `Some((10, 10))`).
    pub pad_to: Option<(usize, usize)>,
    /// Confirm every level with the solver, redrawing any it cannot solve (default true).
    pub verify: bool,
}

impl Default for GeneratorConfig {
    fn default() -> Self {
        GeneratorConfig {
            width: 10,
            height: 10,
            boxes: 4,
            walk_steps: None,
            p_change_direction: 0.35,
            max_depth: 300,
            max_states: 300_000,
            topology_tries: 4,
            max_rounds: 100,
            pad_to: Some((PADDED_SIZE, PADDED_SIZE)),
            verify: true,
        }
    }
}

impl GeneratorConfig {
    /// The configuration of one of the paper's difficulty levels.
    pub fn for_difficulty(difficulty: Difficulty) -> GeneratorConfig {
        GeneratorConfig {
            width: difficulty.size(),
            height: difficulty.size(),
            boxes: difficulty.boxes(),
            ..GeneratorConfig::default()
        }
    }

    fn validate(&self) -> Result<()> {
        let bad = |m: String| Err(Error::Generator(m));
        if self.width < 4 || self.height < 4 || self.width * self.height > crate::MAX_CELLS {
            return bad(format!(
                "grid {}x{} must be at least 4x4 and at most {} cells",
                self.width,
                self.height,
                crate::MAX_CELLS
            ));
        }
        if self.boxes == 0 || self.boxes + 1 >= (self.width - 2) * (self.height - 2) {
            return bad(format!(
                "{} boxes do not fit a {}x{} grid",
                self.boxes, self.width, self.height
            ));
        }
        if !(0.0..=1.0).contains(&self.p_change_direction) {
            return bad(format!(
                "p_change_direction {} is not a probability",
                self.p_change_direction
            ));
        }
        if let Some((w, h)) = self.pad_to
            && (w < self.width || h < self.height)
        {
            return bad(format!("cannot pad {}x{} to {w}x{h}", self.width, self.height));
        }
        if self.topology_tries == 0 || self.max_rounds == 0 || self.max_depth < 2 {
            return bad("topology_tries, max_rounds and max_depth must be positive".into());
        }
        Ok(())
    }
}

/// Generates a level of the paper's `difficulty`, padded to 10x10.
pub fn generate(difficulty: Difficulty, seed: u64) -> Result<Level> {
    generate_with(&GeneratorConfig::for_difficulty(difficulty), seed)
}

/// Generates a level with explicit parameters.
pub fn generate_with(config: &GeneratorConfig, seed: u64) -> Result<Level> {
    config.validate()?;
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let rounds = config.max_rounds;
    for _ in 0..rounds {
        for _ in 0..config.topology_tries {
            let Some(level) = attempt(config, &mut rng)? else {
                continue;
            };
            let level = match config.pad_to {
                Some((w, h)) => level.padded(w, h)?,
                None => level,
            };
            if config.verify && solve(&level, &SolverConfig::default()).solution().is_none() {
                continue;
            }
            return Ok(level);
        }
    }
    Err(Error::GeneratorGaveUp {
        attempts: rounds * config.topology_tries,
        seed,
    })
}

/// One topology and placement; `None` if it scores 0 or lacks room.
fn attempt(config: &GeneratorConfig, rng: &mut ChaCha8Rng) -> Result<Option<Level>> {
    let (w, h) = (config.width, config.height);
    let floor = topology(config, rng);
    let floor_cells: Vec<usize> = floor.iter().collect();
    if floor_cells.len() <= config.boxes + 1 {
        return Ok(None);
    }
    let walls: Bits = (0..w * h).filter(|c| !floor.contains(*c)).collect();
    let mut free = floor_cells;
    let player = free.swap_remove(rng.random_range(0..free.len()));
    let mut targets = Vec::with_capacity(config.boxes);
    for _ in 0..config.boxes {
        targets.push(free.swap_remove(rng.random_range(0..free.len())));
    }
    let target_bits: Bits = targets.iter().copied().collect();
    let grid = Grid::new(w, h, walls, target_bits)?;
    let mut search = ReversePlay::new(&grid, config, &targets);
    search.run(player);
    if search.best_score == 0 {
        return Ok(None);
    }
    let boxes = search.best_boxes.iter().copied().collect();
    let best_player = search.best_player;
    Ok(Some(Level::from_parts(grid, &[best_player], boxes)?))
}

/// The 3x3 masks ORed into the floor, as (row, col) offsets from the walk position.
const MASKS: [[(i64, i64); 3]; 5] = [
    [(0, -1), (0, 0), (0, 1)],  // horizontal bar
    [(-1, 0), (0, 0), (1, 0)],  // vertical bar
    [(0, -1), (0, 0), (1, 0)],  // L: left and down
    [(0, -1), (0, 0), (1, -1)], // with (1, 0) below: a 2x2 block
    [(0, 0), (0, 1), (1, 0)],   // L: right and down
];

fn topology(config: &GeneratorConfig, rng: &mut ChaCha8Rng) -> Bits {
    let (w, h) = (config.width as i64, config.height as i64);
    let steps = config
        .walk_steps
        .unwrap_or((1.7 * (config.width + config.height) as f64) as usize);
    let dirs = [(1, 0), (0, 1), (-1, 0), (0, -1)];
    let mut dir = dirs[rng.random_range(0..4)];
    let mut pos = (rng.random_range(1..h), rng.random_range(1..w));
    let mut floor = Bits::EMPTY;
    for _ in 0..steps {
        if rng.random_bool(config.p_change_direction) {
            dir = dirs[rng.random_range(0..4)];
        }
        pos = ((pos.0 + dir.0).clamp(1, h - 2), (pos.1 + dir.1).clamp(1, w - 2));
        let mask = rng.random_range(0..MASKS.len());
        let extra = if mask == 3 { Some((1, 0)) } else { None };
        for (dr, dc) in MASKS[mask].iter().copied().chain(extra) {
            let (r, c) = (pos.0 + dr, pos.1 + dc);
            if r > 0 && c > 0 && r < h - 1 && c < w - 1 {
                floor.insert((r * w + c) as usize);
            }
        }
    }
    floor
}

/// The reverse-play search of step 3.
struct ReversePlay<'a> {
    grid: &'a Grid,
    max_depth: usize,
    max_states: usize,
    origins: Vec<usize>,
    explored: FastSet<(u16, Bits)>,
    best_score: usize,
    best_player: usize,
    best_boxes: Vec<usize>,
}

impl<'a> ReversePlay<'a> {
    fn new(grid: &'a Grid, config: &GeneratorConfig, targets: &[usize]) -> Self {
        ReversePlay {
            grid,
            max_depth: config.max_depth,
            max_states: config.max_states,
            origins: targets.to_vec(),
            explored: FastSet::default(),
            best_score: 0,
            best_player: 0,
            best_boxes: targets.to_vec(),
        }
    }

    fn run(&mut self, player: usize) {
        let mut boxes = self.origins.clone();
        self.best_player = player;
        self.dfs(player, &mut boxes, 0, None, 0);
    }

    fn dfs(
        &mut self,
        player: usize,
        boxes: &mut Vec<usize>,
        swaps: usize,
        last: Option<usize>,
        depth: usize,
    ) {
        if depth + 1 >= self.max_depth || self.explored.len() >= self.max_states {
            return;
        }
        let set: Bits = boxes.iter().copied().collect();
        if !self.explored.insert((player as u16, set)) {
            return;
        }
        let on_target = !set.and(self.grid.targets()).is_empty();
        if !on_target {
            let displacement: usize = boxes
                .iter()
                .zip(&self.origins)
                .map(|(&b, &o)| manhattan(self.grid, b, o))
                .sum();
            let score = swaps * displacement;
            if score > self.best_score {
                self.best_score = score;
                self.best_player = player;
                self.best_boxes.clone_from(boxes);
            }
        }
        // Pulls first, then plain moves, each in the order N, S, W, E (gym-sokoban's order).
        const ORDER: [Direction; 4] = [
            Direction::North,
            Direction::South,
            Direction::West,
            Direction::East,
        ];
        for pull in [true, false] {
            for dir in ORDER {
                let next = self.grid.neighbour(player, dir).expect("enclosed");
                if self.grid.is_wall(next) || set.contains(next) {
                    continue;
                }
                let behind = self.grid.neighbour(player, dir.opposite()).expect("enclosed");
                let pulled = if pull {
                    boxes.iter().position(|&b| b == behind)
                } else {
                    None
                };
                match pulled {
                    Some(id) => {
                        boxes[id] = player;
                        let swaps = swaps + usize::from(last != Some(id));
                        self.dfs(next, boxes, swaps, Some(id), depth + 1);
                        boxes[id] = behind;
                    }
                    None if !pull => self.dfs(next, boxes, swaps, last, depth + 1),
                    None => {}
                }
            }
        }
    }
}

fn manhattan(grid: &Grid, a: usize, b: usize) -> usize {
    let ((ar, ac), (br, bc)) = (grid.row_col(a), grid.row_col(b));
    ar.abs_diff(br) + ac.abs_diff(bc)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn same_seed_same_level_and_seeds_differ() {
        let a = generate(Difficulty::Medium, 7).unwrap();
        let b = generate(Difficulty::Medium, 7).unwrap();
        let c = generate(Difficulty::Medium, 8).unwrap();
        assert_eq!(a, b);
        assert_ne!(a, c);
    }

    #[test]
    fn bad_parameters_are_errors() {
        let config = GeneratorConfig {
            boxes: 0,
            ..GeneratorConfig::default()
        };
        assert!(matches!(generate_with(&config, 1), Err(Error::Generator(_))));
        let config = GeneratorConfig {
            width: 12,
            pad_to: Some((10, 10)),
            ..GeneratorConfig::default()
        };
        assert!(generate_with(&config, 1).is_err());
    }
}
