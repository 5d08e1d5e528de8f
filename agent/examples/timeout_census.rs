//! Counts where a controller's instructions time out: runs evaluation episodes of the oracle
//! planner with a controller (the learned one of `models/controller` by default) and sorts
//! every timed-out instruction by what it asked (a plain move or a push, and around what)
//! and by how far it got. A diagnostic for controller work: `mujoban eval` says how many
//! instructions time out, this says which.
//!
//! `cargo run --release -p mujoban-agent --example timeout_census -- DIFFICULTY EPISODES [learned|scripted]`
//! (the first EPISODES evaluation seeds of DIFFICULTY, 16 slots, 240 s episodes).

use mujoban_agent::eval::{EvalConfig, Observed, ObserverError, eval_seed, run_episodes_with_needs};
use mujoban_agent::{AgentSpec, ControllerKind, build_agent};
use mujoban_levels::difficulty::PADDED_SIZE as ARENA_SIZE;
use mujoban_levels::{Channel, Difficulty};
use mujoban_sim::instruction::{D_TOL, Goal};
use mujoban_sim::{EnvConfig, LevelSource, TimeLimit, VecEnv};
use std::collections::BTreeMap;

/// What a slot's running instruction looked like when it was issued.
#[derive(Clone, Copy)]
struct Issued {
    goal: Goal,
    /// Walker xy at issue.
    walker: [f32; 2],
    /// The pushed box's xy at issue.
    box_at: Option<[f32; 2]>,
    /// The previous instruction of the slot timed out.
    after_timeout: bool,
}

fn dist(a: [f32; 2], b: [f32; 2]) -> f32 {
    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2)).sqrt()
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let difficulty: Difficulty = args
        .get(1)
        .map(|s| s.parse())
        .transpose()?
        .unwrap_or(Difficulty::Hard);
    let episodes: usize = args.get(2).map(|s| s.parse()).transpose()?.unwrap_or(32);
    let controller: ControllerKind = args
        .get(3)
        .map(|s| s.parse())
        .transpose()?
        .unwrap_or(ControllerKind::Learned);
    let slots = 16.min(episodes.max(1));
    let env = VecEnv::new(
        EnvConfig {
            level: LevelSource::Generated { difficulty },
            time_limit: TimeLimit::EVAL,
            ..EnvConfig::default()
        },
        slots,
    )?;
    let seeds: Vec<u64> = (0..episodes)
        .map(|i| eval_seed(&EvalConfig::default(), Some(difficulty), i))
        .collect();
    let mut running: Vec<Option<Issued>> = vec![None; slots];
    let mut last_stats = vec![(0u32, 0u32); slots];
    // The slot's last instruction ended by timing out (cleared when the next is issued).
    let mut ended_by_timeout = vec![false; slots];
    let mut counts: BTreeMap<String, u32> = BTreeMap::new();
    let mut issued_total = 0u32;
    let mut observer = |o: &Observed<'_>| -> Result<(), ObserverError> {
        for slot in 0..slots {
            let stats = o.instructions.stats(slot);
            let obs = o.batch.slot(slot);
            let walker = [obs.pose[0], obs.pose[1]];
            if o.steps[slot] == 0 {
                running[slot] = None;
                ended_by_timeout[slot] = false;
                last_stats[slot] = (stats.issued, stats.timed_out);
            }
            let (issued, timed_out) = last_stats[slot];
            let timed_out_now = stats.timed_out > timed_out;
            if timed_out_now && let Some(r) = running[slot] {
                let view = obs.abstract_view();
                let walls_around = |(row, col): (usize, usize)| {
                    [(0isize, 1isize), (0, -1), (1, 0), (-1, 0)]
                        .iter()
                        .filter(|(dr, dc)| {
                            let (rr, cc) = (row as isize + dr, col as isize + dc);
                            rr < 0
                                || cc < 0
                                || rr >= ARENA_SIZE as isize
                                || cc >= ARENA_SIZE as isize
                                || view.has(rr as usize, cc as usize, Channel::Wall)
                        })
                        .count()
                };
                let retry = if r.after_timeout { "retry" } else { "first" };
                let key = match (r.goal.push, r.goal.feasible && r.goal.cell != r.goal.from_cell) {
                    (Some(p), _) => {
                        let b = obs.box_poses[p.box_index];
                        let b = [b[0], b[1]];
                        let moved = r.box_at.map_or(0.0, |a| dist(a, b));
                        let left = dist(b, [p.to.x, p.to.y]);
                        let progress = if moved < 0.05 {
                            "box never moved"
                        } else if left <= D_TOL {
                            "box on its cell"
                        } else if left <= 0.3 {
                            "box 0.1-0.3 m short"
                        } else {
                            "box more than 0.3 m short"
                        };
                        let w = dist(walker, [r.goal.target.x, r.goal.target.y]);
                        let walker_at = if w <= D_TOL {
                            "walker on its cell"
                        } else if w <= 0.3 {
                            "walker 0.1-0.3 m off"
                        } else {
                            "walker more than 0.3 m off"
                        };
                        format!(
                            "push, {} wall side(s) at the box's new cell, {progress}, {walker_at}, {retry}",
                            walls_around(p.to_cell)
                        )
                    }
                    (None, true) => {
                        let left = dist(walker, [r.goal.target.x, r.goal.target.y]);
                        let moved = dist(walker, r.walker);
                        let progress = if moved < 0.1 {
                            "walker never left"
                        } else if left <= 0.3 {
                            "walker 0.1-0.3 m off"
                        } else {
                            "walker short of the cell"
                        };
                        format!(
                            "move, {} wall side(s) at the cell, {progress}, {retry}",
                            walls_around(r.goal.cell)
                        )
                    }
                    (None, false) => format!("stay / infeasible / seating, {retry}"),
                };
                *counts.entry(key).or_default() += 1;
            }
            if timed_out_now {
                ended_by_timeout[slot] = true;
            }
            if stats.issued != issued {
                issued_total += stats.issued - issued;
                running[slot] = o.instructions.goal(slot).map(|g| Issued {
                    goal: *g,
                    walker,
                    box_at: g.push.map(|p| {
                        let b = obs.box_poses[p.box_index];
                        [b[0], b[1]]
                    }),
                    after_timeout: ended_by_timeout[slot],
                });
                ended_by_timeout[slot] = false;
            }
            last_stats[slot] = (stats.issued, stats.timed_out);
        }
        Ok(())
    };
    let mut agent = build_agent(AgentSpec {
        controller,
        ..AgentSpec::CLASSICAL
    })?;
    let records = run_episodes_with_needs(
        env,
        agent.as_mut(),
        &seeds,
        Some(difficulty),
        &|| {},
        Some(&mut observer),
    )?;
    let solved = records.iter().filter(|r| r.solved).count();
    let total: u32 = counts.values().sum();
    println!(
        "{difficulty:?}, {episodes} episodes, {controller:?} controller: {solved} solved; {issued_total} instructions issued, {total} timed out"
    );
    println!("| timed-out instruction | count | share |");
    println!("|---|---|---|");
    let mut rows: Vec<(&String, &u32)> = counts.iter().collect();
    rows.sort_by(|a, b| b.1.cmp(a.1).then(a.0.cmp(b.0)));
    for (key, n) in rows {
        println!(
            "| {key} | {n} | {:.1}% |",
            100.0 * *n as f64 / total.max(1) as f64
        );
    }
    Ok(())
}
