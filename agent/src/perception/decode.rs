//! How perception's per-cell logits become one abstract state.
//!
//! The network scores every cell and layer on its own (independent binary cross-entropies,
//! one softmax for the walker). [`Decode::Independent`] reads each logit at its own threshold
//! (0, probability one half), which can give states no level has: a box with no target, an
//! island of floor in the padding, a box on a wall. [`Decode::Consistent`] takes, under the
//! same per-cell probabilities, the most likely state that satisfies what every level of the
//! format has (generated and Boxoban levels alike):
//!
//! 1. one walker, on the cell of the largest walker logit, on floor;
//! 2. the 10x10 outer ring is wall;
//! 3. a wall cell holds no box and no target, so a cell is floor when "floor with its best box
//!    and target readings" is more likely than "wall with neither";
//! 4. every floor cell is 4-connected to the walker's through floor (the generator's room is
//!    one random walk); floor the walker cannot reach is wall;
//! 5. as many boxes as targets, at least one, no box on the walker: the `k` most likely box
//!    cells and the `k` most likely target cells, `k` the count that maximises the joint
//!    probability (the pairs whose summed log-odds are positive, and at least one).
//!
//! Steps 3 to 5 are done in that order (each exact given the ones before, not jointly).

use super::net::CELLS;
use crate::error::{Error, Result};
use mujoban_levels::{CHANNELS, Channel};
use mujoban_sim::config::ARENA_SIZE;
use serde::{Deserialize, Serialize};
use std::str::FromStr;

/// How logits `[CHANNELS, 10, 10]` are read into an abstract state (see the module docs).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Decode {
    /// Every cell and layer at its own threshold; the walker at the largest walker logit.
    #[default]
    Independent,
    /// The most likely state with the format's constraints (one walker, walled border, no
    /// box or target on a wall, floor connected, as many boxes as targets).
    Consistent,
}

impl Decode {
    /// Both rules, in the order reports list them.
    pub const ALL: [Decode; 2] = [Decode::Independent, Decode::Consistent];

    /// The rule's name as the command line and `acting.toml` spell it.
    pub fn name(self) -> &'static str {
        match self {
            Decode::Independent => "independent",
            Decode::Consistent => "consistent",
        }
    }

    /// Decodes `logits` (`[B, CHANNELS, 10, 10]`, flattened) into `out` (`[B, 10, 10,
    /// CHANNELS]` bytes as `levels` encodes them).
    pub fn apply(self, logits: &[f32], out: &mut [u8]) {
        let per = CHANNELS * CELLS;
        for (l, o) in logits.chunks(per).zip(out.chunks_mut(per)) {
            match self {
                Decode::Independent => independent(l, o),
                Decode::Consistent => consistent(l, o),
            }
        }
    }
}

impl FromStr for Decode {
    type Err = Error;

    fn from_str(s: &str) -> Result<Decode> {
        Decode::ALL.into_iter().find(|d| d.name() == s).ok_or_else(|| {
            Error::Config(format!(
                "unknown decode rule {s:?}; use independent or consistent"
            ))
        })
    }
}

impl std::fmt::Display for Decode {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// Layer `ch`'s logits of one state.
fn layer(l: &[f32], ch: Channel) -> &[f32] {
    &l[ch.index() * CELLS..(ch.index() + 1) * CELLS]
}

fn walker_cell(l: &[f32]) -> usize {
    let p = layer(l, Channel::Player);
    (0..CELLS).max_by(|&a, &b| p[a].total_cmp(&p[b])).unwrap_or(0)
}

fn independent(l: &[f32], o: &mut [u8]) {
    o.fill(0);
    for ch in [Channel::Wall, Channel::Target, Channel::Box] {
        for (cell, &x) in layer(l, ch).iter().enumerate() {
            o[cell * CHANNELS + ch.index()] = (x > 0.0) as u8;
        }
    }
    o[walker_cell(l) * CHANNELS + Channel::Player.index()] = 1;
}

/// `ln sigmoid(x)`, stable for large `|x|`.
fn log_sigmoid(x: f32) -> f32 {
    if x >= 0.0 {
        -(-x).exp().ln_1p()
    } else {
        x - x.exp().ln_1p()
    }
}

fn consistent(l: &[f32], o: &mut [u8]) {
    let n = ARENA_SIZE;
    let (lw, lt, lb) = (
        layer(l, Channel::Wall),
        layer(l, Channel::Target),
        layer(l, Channel::Box),
    );
    let walker = walker_cell(l);
    let border = |c: usize| {
        let (r, k) = (c / n, c % n);
        r == 0 || k == 0 || r == n - 1 || k == n - 1
    };
    // Steps 2 and 3: walls. `ln p(x)` and `ln (1 - p(x))` are log_sigmoid(x) and log_sigmoid(-x).
    let mut wall = [false; CELLS];
    for c in 0..CELLS {
        wall[c] = if c == walker {
            false
        } else if border(c) {
            true
        } else {
            let as_wall = log_sigmoid(lw[c]) + log_sigmoid(-lt[c]) + log_sigmoid(-lb[c]);
            let best = |x: f32| log_sigmoid(x).max(log_sigmoid(-x));
            let as_floor = log_sigmoid(-lw[c]) + best(lt[c]) + best(lb[c]);
            as_wall > as_floor
        };
    }
    // Step 4: floor the walker cannot reach becomes wall.
    let mut reached = [false; CELLS];
    let mut stack = vec![walker];
    reached[walker] = true;
    while let Some(c) = stack.pop() {
        let (r, k) = (c / n, c % n);
        let mut visit = |d: usize| {
            if !wall[d] && !reached[d] {
                reached[d] = true;
                stack.push(d);
            }
        };
        if r > 0 {
            visit(c - n);
        }
        if r + 1 < n {
            visit(c + n);
        }
        if k > 0 {
            visit(c - 1);
        }
        if k + 1 < n {
            visit(c + 1);
        }
    }
    for c in 0..CELLS {
        wall[c] = !reached[c];
    }
    // Step 5: `k` boxes and `k` targets on floor.
    let ranked = |x: &[f32], allowed: &dyn Fn(usize) -> bool| {
        let mut cells: Vec<usize> = (0..CELLS).filter(|&c| allowed(c)).collect();
        cells.sort_by(|&a, &b| x[b].total_cmp(&x[a]).then(a.cmp(&b)));
        cells
    };
    let targets = ranked(lt, &|c| !wall[c]);
    let boxes = ranked(lb, &|c| !wall[c] && c != walker);
    let pairs = targets.len().min(boxes.len());
    let k = (1..pairs)
        .take_while(|&i| lt[targets[i]] + lb[boxes[i]] > 0.0)
        .count()
        + pairs.min(1);
    o.fill(0);
    for c in 0..CELLS {
        o[c * CHANNELS + Channel::Wall.index()] = wall[c] as u8;
    }
    for i in 0..k {
        o[targets[i] * CHANNELS + Channel::Target.index()] = 1;
        o[boxes[i] * CHANNELS + Channel::Box.index()] = 1;
    }
    o[walker * CHANNELS + Channel::Player.index()] = 1;
}

#[cfg(test)]
mod tests {
    use super::*;
    use mujoban_levels::AbstractView;

    fn at(ch: Channel, cell: usize) -> usize {
        ch.index() * CELLS + cell
    }

    fn cell(r: usize, c: usize) -> usize {
        r * ARENA_SIZE + c
    }

    /// Logits that read as: walls everywhere but a 3x3 room at rows/cols 3..=5, walker at
    /// (4, 4), one box at (3, 3) and one target at (5, 5).
    fn room() -> Vec<f32> {
        let mut l = vec![-4.0f32; CHANNELS * CELLS];
        for c in 0..CELLS {
            l[at(Channel::Wall, c)] = 4.0;
        }
        for r in 3..=5 {
            for k in 3..=5 {
                l[at(Channel::Wall, cell(r, k))] = -4.0;
            }
        }
        l[at(Channel::Player, cell(4, 4))] = 5.0;
        l[at(Channel::Box, cell(3, 3))] = 3.0;
        l[at(Channel::Target, cell(5, 5))] = 3.0;
        l
    }

    fn decode(rule: Decode, l: &[f32]) -> Vec<u8> {
        let mut out = vec![7u8; CHANNELS * CELLS];
        rule.apply(l, &mut out);
        out
    }

    fn has(o: &[u8], ch: Channel, c: usize) -> bool {
        o[c * CHANNELS + ch.index()] == 1
    }

    fn count(o: &[u8], ch: Channel) -> usize {
        (0..CELLS).filter(|&c| has(o, ch, c)).count()
    }

    #[test]
    fn a_clean_reading_decodes_the_same_under_both_rules() {
        let l = room();
        let a = decode(Decode::Independent, &l);
        assert_eq!(a, decode(Decode::Consistent, &l));
        let (grid, state) = AbstractView::padded(&a).unwrap().decode().unwrap();
        assert_eq!(state.boxes.len(), 1);
        assert_eq!(grid.width(), ARENA_SIZE);
    }

    #[test]
    fn the_consistent_rule_repairs_what_no_level_has() {
        let mut l = room();
        // A floor island in the padding, a floor cell on the border, a second box without a
        // target (weak) and a weak target without a box, a box read on a wall.
        l[at(Channel::Wall, cell(8, 8))] = -1.0;
        l[at(Channel::Wall, cell(0, 4))] = -0.5;
        l[at(Channel::Box, cell(5, 3))] = 0.4;
        l[at(Channel::Target, cell(3, 5))] = 0.2;
        l[at(Channel::Box, cell(1, 1))] = 0.3;
        let raw = decode(Decode::Independent, &l);
        assert!(!has(&raw, Channel::Wall, cell(8, 8)) && !has(&raw, Channel::Wall, cell(0, 4)));
        assert_eq!((count(&raw, Channel::Box), count(&raw, Channel::Target)), (3, 2));
        let fixed = decode(Decode::Consistent, &l);
        assert!(
            has(&fixed, Channel::Wall, cell(8, 8)),
            "unreachable floor is wall"
        );
        assert!(has(&fixed, Channel::Wall, cell(0, 4)), "the border is wall");
        assert!(has(&fixed, Channel::Wall, cell(1, 1)) && !has(&fixed, Channel::Box, cell(1, 1)));
        // Second pair: box 0.4 + target 0.2 > 0, so two boxes and two targets.
        assert_eq!(
            (count(&fixed, Channel::Box), count(&fixed, Channel::Target)),
            (2, 2)
        );
        assert!(has(&fixed, Channel::Box, cell(5, 3)) && has(&fixed, Channel::Target, cell(3, 5)));
        // With a weaker second box (0.4 - 0.6 < 0) the pair is dropped.
        l[at(Channel::Target, cell(3, 5))] = -0.6;
        let fixed = decode(Decode::Consistent, &l);
        assert_eq!(
            (count(&fixed, Channel::Box), count(&fixed, Channel::Target)),
            (1, 1)
        );
        assert!(has(&fixed, Channel::Box, cell(3, 3)) && has(&fixed, Channel::Target, cell(5, 5)));
        assert_eq!(count(&fixed, Channel::Player), 1);
    }

    #[test]
    fn a_strong_box_reading_opens_a_wall_and_one_pair_is_kept_however_weak() {
        let mut l = room();
        // A box read strongly on a cell read weakly as wall, next to the room.
        l[at(Channel::Wall, cell(4, 6))] = 0.5;
        l[at(Channel::Box, cell(4, 6))] = 4.0;
        l[at(Channel::Box, cell(3, 3))] = -4.0;
        let fixed = decode(Decode::Consistent, &l);
        assert!(!has(&fixed, Channel::Wall, cell(4, 6)) && has(&fixed, Channel::Box, cell(4, 6)));
        // No box or target anywhere: still one pair (every level has one).
        let mut none = room();
        none[at(Channel::Box, cell(3, 3))] = -4.0;
        none[at(Channel::Target, cell(5, 5))] = -4.0;
        let fixed = decode(Decode::Consistent, &none);
        assert_eq!(
            (count(&fixed, Channel::Box), count(&fixed, Channel::Target)),
            (1, 1)
        );
        assert!(!has(&fixed, Channel::Box, cell(4, 4)), "no box on the walker");
    }

    #[test]
    fn rules_parse_by_name() {
        for d in Decode::ALL {
            assert_eq!(d.name().parse::<Decode>().unwrap(), d);
        }
        assert!("greedy".parse::<Decode>().is_err());
    }
}
