//! Reading a 10x10x4 abstract-state observation back into a Sokoban position.

use mujoban_levels::{Bits, Grid, State};
use mujoban_sim::config::ARENA_SIZE;
use mujoban_sim::observation::{ABSTRACT_CHANNELS, CH_BOX, CH_PLAYER, CH_TARGET, CH_WALL};

/// The grid and state an abstract observation shows, or `None` if it is not a valid Sokoban
/// position (no player, or box and target counts differ).
pub fn decode(abstract_state: &[u8]) -> Option<(Grid, State)> {
    let n = ARENA_SIZE;
    let mut layers = [Bits::EMPTY; ABSTRACT_CHANNELS];
    let mut player = None;
    for cell in 0..n * n {
        for (ch, layer) in layers.iter_mut().enumerate() {
            if abstract_state[cell * ABSTRACT_CHANNELS + ch] != 0 {
                layer.insert(cell);
            }
        }
        if abstract_state[cell * ABSTRACT_CHANNELS + CH_PLAYER] != 0 {
            player = Some(cell);
        }
    }
    let (walls, targets, boxes) = (layers[CH_WALL], layers[CH_TARGET], layers[CH_BOX]);
    if boxes.len() != targets.len() || !boxes.and(&walls).is_empty() {
        return None;
    }
    let grid = Grid::new(n, n, walls, targets).ok()?;
    Some((
        grid,
        State {
            player: player?,
            boxes,
        },
    ))
}

#[cfg(test)]
mod tests {
    use super::*;
    use mujoban_levels::{Difficulty, generate};

    fn encode(level: &mujoban_levels::Level) -> Vec<u8> {
        let mut out = vec![0u8; level.grid().cells() * ABSTRACT_CHANNELS];
        mujoban_levels::env::write_layers(level.grid(), level.state(), &mut out);
        out
    }

    #[test]
    fn decodes_what_a_level_encodes() {
        let level = generate(Difficulty::Hard, 5).unwrap();
        let (grid, state) = decode(&encode(&level)).unwrap();
        assert_eq!(&grid, level.grid());
        assert_eq!(&state, level.state());
    }

    #[test]
    fn rejects_inconsistent_states() {
        let level = generate(Difficulty::Medium, 5).unwrap();
        let mut obs = encode(&level);
        let b = level.state().boxes.iter().next().unwrap();
        obs[b * ABSTRACT_CHANNELS + CH_BOX] = 0;
        assert!(decode(&obs).is_none(), "box and target counts differ");
        let mut obs = encode(&level);
        obs[level.state().player * ABSTRACT_CHANNELS + CH_PLAYER] = 0;
        assert!(decode(&obs).is_none(), "no player");
    }
}
