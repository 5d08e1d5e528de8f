//! Greedy play of a [`PlannerNet`] in the abstract game: one attempt per level, the greedy
//! action ([`Greedy`]) at every step, until the level is solved or the step limit is reached.
//! Levels smaller than the network's grid are padded with walls the way the physical world
//! pads them (`Level::padded`).

use super::net::{Greedy, PlannerNet, choose};
use crate::error::{Error, Result};
use mujoban_levels::encoding::CHANNELS;
use mujoban_levels::rules::{self, Outcome};
use mujoban_levels::{Level, RewardConfig, State};
use std::collections::HashSet;

/// How one greedy attempt ended.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PlayResult {
    /// Every box ended on a target within the step limit.
    pub solved: bool,
    /// Steps taken (at most the limit).
    pub steps: u32,
    /// Steps that pushed a box.
    pub pushes: u32,
    /// Undiscounted return under the env's default reward (`RewardConfig::default()`).
    pub reward: f32,
    /// The position it ended in (on the padded grid the network played).
    pub end: State,
    /// It came back to a position it had been in: greedy play is deterministic, so from
    /// there it would cycle for ever.
    pub looped: bool,
}

/// Plays every level greedily (as `greedy` says) with `net`, `chunk` levels per batched
/// forward pass, at most `max_steps` steps each.
pub fn play_greedy(
    net: &PlannerNet,
    levels: &[Level],
    max_steps: u32,
    chunk: usize,
    greedy: Greedy,
) -> Result<Vec<PlayResult>> {
    let [h, w] = net.config().grid;
    let padded: Vec<Level> = levels
        .iter()
        .map(|l| l.padded(w, h))
        .collect::<std::result::Result<_, _>>()
        .map_err(|e| Error::Env(format!("a level does not fit the planner's {w}x{h} grid: {e}")))?;
    let reward = RewardConfig::default();
    let mut results = Vec::with_capacity(levels.len());
    for group in padded.chunks(chunk.max(1)) {
        let mut states: Vec<State> = group.iter().map(|l| *l.state()).collect();
        let mut out: Vec<PlayResult> = group
            .iter()
            .map(|l| PlayResult {
                solved: l.is_solved(),
                steps: 0,
                pushes: 0,
                reward: 0.0,
                end: *l.state(),
                looped: false,
            })
            .collect();
        let mut seen: Vec<HashSet<State>> = states.iter().map(|s| HashSet::from([*s])).collect();
        let cells = h * w * CHANNELS;
        let mut obs = vec![0u8; cells];
        for _ in 0..max_steps {
            let live: Vec<usize> = (0..group.len()).filter(|&i| !out[i].solved).collect();
            if live.is_empty() {
                break;
            }
            let mut batch = Vec::with_capacity(live.len() * cells);
            for &i in &live {
                mujoban_levels::encoding::encode(group[i].grid(), &states[i], &mut obs);
                batch.extend_from_slice(&obs);
            }
            let (logits, dead) = net.heads(&batch, live.len())?;
            let n = mujoban_levels::Action::COUNT;
            for (k, (&i, row)) in live.iter().zip(logits.chunks(n)).enumerate() {
                let grid = group[i].grid();
                let dead = dead.as_ref().map(|d| &d[k * n..(k + 1) * n]);
                let action = choose(row, dead, grid, &states[i], greedy, &seen[i]);
                let on = |s: &State| s.boxes.and(grid.targets()).len();
                let before = on(&states[i]);
                if let Outcome::Pushed { .. } = rules::apply(grid, &mut states[i], action) {
                    out[i].pushes += 1;
                }
                out[i].steps += 1;
                out[i].solved = rules::is_solved(grid, &states[i]);
                out[i].reward += reward.reward(before, on(&states[i]), out[i].solved);
                out[i].end = states[i];
                out[i].looped |= !seen[i].insert(states[i]);
            }
        }
        results.extend(out);
    }
    Ok(results)
}
