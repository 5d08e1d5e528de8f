//! The abstract state as the agent sees it (WORLD.md section 8): an `H x W x 4` array of 0/1
//! bytes, row-major `[row][col][channel]`, channels in the order of [`Channel`]. This is the
//! one encoder and the one decoder of that array: `SokobanEnv`, the physical world's
//! observation, the instruction layer and every network read and write it through here.

use crate::bits::Bits;
use crate::difficulty::PADDED_SIZE;
use crate::grid::{Grid, State};

/// Number of channels per cell.
pub const CHANNELS: usize = 4;

/// Length of the encoding of a padded 10x10 level: `10 * 10 * 4` bytes.
pub const ABSTRACT_LEN: usize = PADDED_SIZE * PADDED_SIZE * CHANNELS;

/// The channels of the abstract state, in their index order.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[repr(u8)]
pub enum Channel {
    /// 1 on wall cells.
    Wall = 0,
    /// 1 on target cells.
    Target = 1,
    /// 1 on the player's cell (exactly one cell).
    Player = 2,
    /// 1 on cells holding a box.
    Box = 3,
}

impl Channel {
    /// All four in index order.
    pub const ALL: [Channel; CHANNELS] = [Channel::Wall, Channel::Target, Channel::Player, Channel::Box];

    /// Index within a cell's `CHANNELS` bytes.
    #[inline]
    pub fn index(self) -> usize {
        self as usize
    }
}

/// Writes `state` on `grid` into `out` (`grid.cells() * CHANNELS` bytes). Every byte is
/// written, so `out` need not be cleared.
///
/// # Panics
/// If `out` has the wrong length (a programming error, not user input).
pub fn encode(grid: &Grid, state: &State, out: &mut [u8]) {
    assert_eq!(out.len(), grid.cells() * CHANNELS, "abstract state buffer size");
    for (cell, px) in out.chunks_exact_mut(CHANNELS).enumerate() {
        px[Channel::Wall.index()] = grid.is_wall(cell) as u8;
        px[Channel::Target.index()] = grid.is_target(cell) as u8;
        px[Channel::Player.index()] = (cell == state.player) as u8;
        px[Channel::Box.index()] = state.boxes.contains(cell) as u8;
    }
}

/// A read-only view of an encoded abstract state of a `width x height` grid. It does not
/// require the position to be valid Sokoban (a box may sit outside every target count); use
/// [`AbstractView::decode`] for a checked [`Grid`] and [`State`].
#[derive(Clone, Copy, Debug)]
pub struct AbstractView<'a> {
    data: &'a [u8],
    width: usize,
    height: usize,
}

impl<'a> AbstractView<'a> {
    /// A view of `data`, or `None` if its length is not `width * height * CHANNELS`.
    pub fn new(data: &'a [u8], width: usize, height: usize) -> Option<AbstractView<'a>> {
        (data.len() == width * height * CHANNELS).then_some(AbstractView { data, width, height })
    }

    /// A view of a padded 10x10 state, or `None` if `data` is not [`ABSTRACT_LEN`] bytes.
    pub fn padded(data: &'a [u8]) -> Option<AbstractView<'a>> {
        AbstractView::new(data, PADDED_SIZE, PADDED_SIZE)
    }

    /// Grid width in cells.
    pub fn width(&self) -> usize {
        self.width
    }

    /// Grid height in cells.
    pub fn height(&self) -> usize {
        self.height
    }

    /// Whether channel `ch` is set at (`row`, `col`); false outside the grid.
    #[inline]
    pub fn has(&self, row: usize, col: usize, ch: Channel) -> bool {
        row < self.height
            && col < self.width
            && self.data[(row * self.width + col) * CHANNELS + ch.index()] != 0
    }

    /// The first cell (row-major) with the player bit, if any.
    pub fn player(&self) -> Option<(usize, usize)> {
        (0..self.width * self.height)
            .find(|&i| self.data[i * CHANNELS + Channel::Player.index()] != 0)
            .map(|i| (i / self.width, i % self.width))
    }

    /// The cells with channel `ch` set, as a bit set of cell indices.
    pub fn layer(&self, ch: Channel) -> Bits {
        let mut bits = Bits::EMPTY;
        for cell in 0..self.width * self.height {
            if self.data[cell * CHANNELS + ch.index()] != 0 {
                bits.insert(cell);
            }
        }
        bits
    }

    /// The state in the standard text format, one string per row ([`cell_symbol`], so any
    /// combination of layers prints; a valid position prints as its level does).
    ///
    /// [`cell_symbol`]: crate::text::cell_symbol
    pub fn rows(&self) -> Vec<String> {
        (0..self.height)
            .map(|r| {
                (0..self.width)
                    .map(|c| {
                        let has = |ch| self.has(r, c, ch);
                        crate::text::cell_symbol(
                            has(Channel::Wall),
                            has(Channel::Target),
                            has(Channel::Player),
                            has(Channel::Box),
                        )
                    })
                    .collect()
            })
            .collect()
    }

    /// The grid and state shown, or `None` if they are not a valid Sokoban position: not
    /// exactly one player, a box or the player on a wall, box and target counts differ.
    pub fn decode(&self) -> Option<(Grid, State)> {
        let walls = self.layer(Channel::Wall);
        let targets = self.layer(Channel::Target);
        let boxes = self.layer(Channel::Box);
        let players = self.layer(Channel::Player);
        if players.len() != 1 || boxes.len() != targets.len() || !boxes.and(&walls).is_empty() {
            return None;
        }
        let player = players.iter().next()?;
        if walls.contains(player) || boxes.contains(player) {
            return None;
        }
        let grid = Grid::new(self.width, self.height, walls, targets).ok()?;
        Some((grid, State { player, boxes }))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Difficulty, generate};

    fn encoded(level: &crate::Level) -> Vec<u8> {
        let mut out = vec![0u8; level.grid().cells() * CHANNELS];
        encode(level.grid(), level.state(), &mut out);
        out
    }

    #[test]
    fn decodes_what_it_encodes() {
        for seed in 0..20 {
            let level = generate(Difficulty::Hard, seed).unwrap();
            let data = encoded(&level);
            assert_eq!(data.len(), ABSTRACT_LEN);
            let view = AbstractView::padded(&data).unwrap();
            let (grid, state) = view.decode().unwrap();
            assert_eq!(&grid, level.grid());
            assert_eq!(&state, level.state());
            let p = level.state().player;
            assert_eq!(view.player(), Some((p / 10, p % 10)));
        }
    }

    #[test]
    fn rows_print_a_position_as_its_level_and_any_other_state_too() {
        let level = generate(Difficulty::Hard, 3).unwrap();
        let mut data = encoded(&level);
        let view = AbstractView::padded(&data).unwrap();
        assert_eq!(view.rows().join("\n"), level.to_string());
        // Not a position: a second player on a floor cell, a box on the wall at (0, 0).
        let floor = (0..ABSTRACT_LEN / CHANNELS)
            .find(|&c| data[c * CHANNELS..(c + 1) * CHANNELS] == [0, 0, 0, 0])
            .unwrap();
        data[floor * CHANNELS + Channel::Player.index()] = 1;
        data[Channel::Box.index()] = 1;
        let rows = AbstractView::padded(&data).unwrap().rows();
        assert_eq!(rows[floor / 10].chars().nth(floor % 10), Some('@'));
        assert_eq!(rows[0].chars().next(), Some('#'), "the wall hides the box");
        assert_eq!(
            rows.iter().map(|r| r.matches(['@', '+']).count()).sum::<usize>(),
            2
        );
    }

    #[test]
    fn channel_order_is_wall_target_player_box() {
        let level: crate::Level = "#####\n#@$.#\n#####".parse().unwrap();
        let data = encoded(&level);
        let at = |cell: usize| &data[cell * CHANNELS..(cell + 1) * CHANNELS];
        assert_eq!(at(0), [1, 0, 0, 0], "wall");
        assert_eq!(at(6), [0, 0, 1, 0], "player");
        assert_eq!(at(7), [0, 0, 0, 1], "box");
        assert_eq!(at(8), [0, 1, 0, 0], "target");
    }

    #[test]
    fn rejects_inconsistent_states() {
        let level = generate(Difficulty::Medium, 5).unwrap();
        let mut data = encoded(&level);
        let b = level.state().boxes.iter().next().unwrap();
        data[b * CHANNELS + Channel::Box.index()] = 0;
        assert!(
            AbstractView::padded(&data).unwrap().decode().is_none(),
            "a box missing"
        );
        let mut data = encoded(&level);
        data[level.state().player * CHANNELS + Channel::Player.index()] = 0;
        assert!(
            AbstractView::padded(&data).unwrap().decode().is_none(),
            "no player"
        );
        assert!(AbstractView::padded(&data[1..]).is_none(), "wrong length");
    }
}
