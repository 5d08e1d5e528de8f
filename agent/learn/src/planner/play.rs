//! Greedy play of a [`PlannerNet`] in the abstract game: one attempt per level, the greedy
//! action ([`Greedy`]) at every step, until the level is solved or the step limit is reached.
//! Levels smaller than the network's grid are padded with walls the way the physical world
//! pads them (`Level::padded`). Each attempt records the pushes open at each step with the
//! dead head's verdicts ([`WeighedPush`]); [`audit_dead`] checks them against the solver.

use super::dead_counts::DeadCounts;
use super::net::{Greedy, PlannerNet, choose};
use super::visits::Visits;
use crate::error::{Error, Result};
use mujoban_levels::encoding::CHANNELS;
use mujoban_levels::rules::{self, Outcome};
use mujoban_levels::solver::{Outcome as SolveOutcome, Solver};
use mujoban_levels::{Action, Level, RewardConfig, SolverConfig, State};

/// A push the planner could have made at one step of an attempt, with its dead head's
/// verdict: what [`play_greedy`] records so that the verdicts can be checked against the
/// solver afterwards.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WeighedPush {
    /// The position the push was open in (on the padded grid the network played).
    pub from: State,
    /// The push.
    pub action: Action,
    /// The dead head's deadlock logit for it (as the decoding rule read it: averaged over the
    /// symmetries when the network is).
    pub dead_logit: f32,
    /// Whether the attempt made it.
    pub played: bool,
}

/// How one greedy attempt ended.
#[derive(Clone, Debug, PartialEq)]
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
    /// Every push open at every step, in order, with the dead head's verdict (empty when
    /// the network has no dead head).
    pub weighed: Vec<WeighedPush>,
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
                weighed: Vec::new(),
            })
            .collect();
        let mut seen: Vec<Visits> = states.iter().map(|s| Visits::starting_at(*s)).collect();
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
            let n = Action::COUNT;
            for (k, (&i, row)) in live.iter().zip(logits.chunks(n)).enumerate() {
                let grid = group[i].grid();
                let dead = dead.as_ref().map(|d| &d[k * n..(k + 1) * n]);
                let action = choose(row, dead, grid, &states[i], greedy, &seen[i]);
                if let Some(dead) = dead {
                    for a in Action::ALL {
                        let mut next = states[i];
                        if let Outcome::Pushed { .. } = rules::apply(grid, &mut next, a) {
                            out[i].weighed.push(WeighedPush {
                                from: states[i],
                                action: a,
                                dead_logit: dead[a.index()],
                                played: a == action,
                            });
                        }
                    }
                }
                let on = |s: &State| s.boxes.and(grid.targets()).len();
                let before = on(&states[i]);
                if let Outcome::Pushed { .. } = rules::apply(grid, &mut states[i], action) {
                    out[i].pushes += 1;
                }
                out[i].steps += 1;
                out[i].solved = rules::is_solved(grid, &states[i]);
                out[i].reward += reward.reward(before, on(&states[i]), out[i].solved);
                out[i].end = states[i];
                out[i].looped |= seen[i].enter(states[i]);
            }
        }
        results.extend(out);
    }
    Ok(results)
}

/// The dead head's verdicts in one attempt against the solver's answers ([`audit_dead`]).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct DeadAudit {
    /// Over the pushes weighed from positions with a solution: dead ones, those called
    /// dead, and both.
    pub counts: DeadCounts,
    /// Pushes played into a dead position (0 or 1: the audit ends there).
    pub played_dead: u64,
    /// Pushes the solver could not answer within its budget (left out of `counts`).
    pub unknown: u64,
}

impl DeadAudit {
    /// Adds another attempt's audit.
    pub fn merge(&mut self, other: &DeadAudit) {
        self.counts.merge(&other.counts);
        self.played_dead += other.played_dead;
        self.unknown += other.unknown;
    }
}

/// Checks the dead head's verdicts of one attempt (`weighed`, as [`PlayResult::weighed`])
/// against `solver`, on the padded grid played, under `config`: each push weighed
/// is dead if the position it leads to has no solution. The audit ends with the position
/// from which a push into a dead position was played: every position after it is dead too,
/// and every move from there leads to a dead position whatever the head says.
pub fn audit_dead(solver: &Solver, weighed: &[WeighedPush], config: &SolverConfig) -> DeadAudit {
    let grid = solver.grid();
    let mut audit = DeadAudit::default();
    // The position a dead push was played from: its other pushes are still counted.
    let mut last: Option<State> = None;
    for push in weighed {
        if last.is_some_and(|from| from != push.from) {
            break;
        }
        let mut next = push.from;
        rules::apply(grid, &mut next, push.action);
        let dead = match solver.solve(&next, config).outcome {
            SolveOutcome::Unsolvable => true,
            SolveOutcome::Solved(_) => false,
            SolveOutcome::NodeLimit | SolveOutcome::TimeLimit => {
                audit.unknown += 1;
                continue;
            }
        };
        audit.counts.count(push.dead_logit, dead);
        if push.played && dead {
            audit.played_dead = 1;
            last = Some(push.from);
        }
    }
    audit
}

#[cfg(test)]
mod tests {
    use super::*;
    use mujoban_levels::Level;

    #[test]
    fn the_audit_counts_the_pushes_weighed_until_a_dead_one_is_played() {
        // The player has a box above it and one to its right. North pushes the upper box
        // against the top wall, off both targets' row: dead. East pushes the right box onto
        // its target, and the other box can still reach the other target.
        let level: Level = "########\n#      #\n#   $  #\n#  .@$.#\n#      #\n########\n"
            .parse()
            .unwrap();
        let (grid, start) = (level.grid(), *level.state());
        let mut after = start;
        rules::apply(grid, &mut after, Action::North);
        let push = |from, action, dead_logit, played| WeighedPush {
            from,
            action,
            dead_logit,
            played,
        };
        let weighed = [
            push(start, Action::North, -0.5, true),
            push(start, Action::East, 0.7, false),
            // After the dead push: not counted.
            push(after, Action::East, 3.0, false),
        ];
        let audit = audit_dead(&Solver::new(grid), &weighed, &SolverConfig::default());
        let c = audit.counts;
        assert_eq!((c.dead(), c.called(), c.caught()), (1, 1, 0), "{audit:?}");
        assert_eq!((c.recall(), c.precision()), (Some(0.0), Some(0.0)));
        assert_eq!((audit.played_dead, audit.unknown), (1, 0));
        // Read the other way round, every verdict is right.
        let right = [
            push(start, Action::North, 2.0, false),
            push(start, Action::East, -2.0, true),
        ];
        let audit = audit_dead(&Solver::new(grid), &right, &SolverConfig::default());
        assert_eq!(
            (audit.counts.recall(), audit.counts.precision()),
            (Some(1.0), Some(1.0))
        );
        assert_eq!(audit.played_dead, 0);
    }
}
