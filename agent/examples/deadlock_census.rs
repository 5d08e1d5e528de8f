//! Where the all-learned agent's deadlocks come from: runs an agent (all learned by default)
//! on validation episodes and, for each episode whose true position becomes dead, looks at
//! the instruction during which it did. It prints per episode, and in a summary, what the
//! agent's estimate was when that instruction was planned: whether its walls, targets and
//! boxes were right; whether the instruction was a push on the estimate; whether the
//! estimate was already a dead position (by the solver) when the instruction was planned; and
//! whether the position the planner expected after it (on its estimate) was dead, by the
//! solver's pruning rules or by the solver. It also counts the estimate's box errors at every
//! planning moment: boxes read where a box had stood earlier in the episode (remembered after
//! a push moved it) or where none had, and boxes missed that had been pushed there or had
//! stood there from the start. A measurement (it reads the true state and the solver), not an
//! agent.
//!
//! `cargo run --release -p mujoban-agent --example deadlock_census -- DIFFICULTY EPISODES [true|learned] [REMEMBER_PUSHES] [EXPLORE_WHEN_DEAD]`

use mujoban_agent::eval::{EvalConfig, Observed, ObserverError, SeedSet, eval_seed, run_episodes_with_needs};
use mujoban_agent::{AgentOptions, AgentSpec, PerceptionKind, build_agent_with};
use mujoban_levels::encoding::{AbstractView, Channel};
use mujoban_levels::solver::{Outcome, Solver};
use mujoban_levels::{Difficulty, SolverConfig, rules};
use mujoban_sim::{EnvConfig, LevelSource, VecEnv};
use std::time::Duration;

const BUDGET: SolverConfig = SolverConfig {
    max_nodes: 300_000,
    time_limit: Duration::from_secs(20),
};

#[derive(Clone, Default)]
struct Snapshot {
    estimate: Vec<u8>,
    truth: Vec<u8>,
    push_on_estimate: bool,
    instruction: Option<mujoban_levels::Action>,
    step: u32,
}

#[derive(Default)]
struct Slot {
    last: Snapshot,
    issued: u32,
    boxes: Option<mujoban_levels::Bits>,
    dead: bool,
    /// False for a slot the harness has no seed left for (it replays, unrecorded).
    active: bool,
    episode_seed: u64,
    /// Cells that held a true box at some step of the episode, and the first step's boxes.
    ever_box: mujoban_levels::Bits,
    first_boxes: Option<mujoban_levels::Bits>,
}

/// Dead (Some(true)), alive (Some(false)) or not decodable / not decided (None).
fn dead(data: &[u8]) -> Option<bool> {
    let (grid, state) = AbstractView::padded(data)?.decode()?;
    if rules::is_solved(&grid, &state) {
        return Some(false);
    }
    match Solver::new(&grid).solve(&state, &BUDGET).outcome {
        Outcome::Unsolvable => Some(true),
        Outcome::Solved(_) => Some(false),
        _ => None,
    }
}

fn layer_diff(a: &[u8], b: &[u8], ch: Channel) -> usize {
    let (a, b) = (AbstractView::padded(a).unwrap(), AbstractView::padded(b).unwrap());
    let (x, y) = (a.layer(ch), b.layer(ch));
    (0..100).filter(|&c| x.contains(c) != y.contains(c)).count()
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let difficulty: Difficulty = args
        .get(1)
        .map(|s| s.parse())
        .transpose()?
        .unwrap_or(Difficulty::Hard);
    let episodes: usize = args.get(2).map(|s| s.parse()).transpose()?.unwrap_or(16);
    let perception = match args.get(3).map(String::as_str) {
        Some("true") => PerceptionKind::True,
        _ => PerceptionKind::Learned,
    };
    let config = EvalConfig {
        seeds: SeedSet::Validation,
        ..EvalConfig::default()
    };
    let env_config = EnvConfig {
        level: LevelSource::Generated { difficulty },
        time_limit: config.time_limit,
        ..config.env.clone()
    };
    let slots = config.batch.min(episodes);
    let env = VecEnv::new(env_config, slots)?;
    let seeds: Vec<u64> = (0..episodes)
        .map(|i| eval_seed(&config, Some(difficulty), i))
        .collect();
    let mut state: Vec<Slot> = (0..slots).map(|_| Slot::default()).collect();
    let mut lines: Vec<(u64, String)> = Vec::new();
    let mut counts = std::collections::BTreeMap::<String, usize>::new();
    let mut next_episode = 0usize;
    // Box errors of the estimate at every planning moment of recorded episodes:
    // [phantom stale, phantom never, missing moved, missing unmoved, plans, plans exact in boxes].
    let mut box_errors = [0usize; 6];
    let mut observer = |o: &Observed<'_>| -> Result<(), ObserverError> {
        for (i, s) in state.iter_mut().enumerate() {
            let obs = o.batch.slot(i);
            if o.batch.is_first(i) {
                // The harness hands out seeds in slot order as episodes end.
                *s = Slot {
                    episode_seed: seeds[next_episode.min(seeds.len() - 1)],
                    active: next_episode < seeds.len(),
                    ..Slot::default()
                };
                next_episode += 1;
            }
            let true_boxes = obs.abstract_view().layer(Channel::Box);
            if s.active {
                s.first_boxes.get_or_insert(true_boxes);
                for c in 0..100 {
                    if true_boxes.contains(c) {
                        s.ever_box.insert(c);
                    }
                }
            }
            let stats = o.instructions.stats(i);
            if stats.issued != s.issued {
                s.issued = stats.issued;
                if let Some(goal) = o.instructions.goal(i) {
                    let est = o
                        .agent
                        .belief(i)
                        .filter(|e| !e.is_empty())
                        .unwrap_or(obs.abstract_state);
                    if s.active {
                        let eb = AbstractView::padded(est).unwrap().layer(Channel::Box);
                        let first = s.first_boxes.unwrap_or(true_boxes);
                        let mut exact = true;
                        for c in 0..100 {
                            match (eb.contains(c), true_boxes.contains(c)) {
                                (true, false) => {
                                    exact = false;
                                    box_errors[if s.ever_box.contains(c) { 0 } else { 1 }] += 1;
                                }
                                (false, true) => {
                                    exact = false;
                                    box_errors[if first.contains(c) { 3 } else { 2 }] += 1;
                                }
                                _ => {}
                            }
                        }
                        box_errors[4] += 1;
                        box_errors[5] += exact as usize;
                    }
                    s.last = Snapshot {
                        estimate: est.to_vec(),
                        truth: obs.abstract_state.to_vec(),
                        push_on_estimate: goal.push.is_some(),
                        instruction: Some(goal.instruction),
                        step: o.steps[i],
                    };
                }
            }
            if s.dead || !s.active {
                continue;
            }
            let boxes = obs.abstract_view().layer(Channel::Box);
            if s.boxes == Some(boxes) {
                continue;
            }
            s.boxes = Some(boxes);
            if dead(obs.abstract_state) != Some(true) {
                continue;
            }
            s.dead = true;
            let l = &s.last;
            let (w, t, b) = (
                layer_diff(&l.estimate, &l.truth, Channel::Wall),
                layer_diff(&l.estimate, &l.truth, Channel::Target),
                layer_diff(&l.estimate, &l.truth, Channel::Box),
            );
            // Where the planner expected to be after its instruction, on its estimate.
            let before = dead(&l.estimate);
            let expected =
                AbstractView::padded(&l.estimate)
                    .and_then(|v| v.decode())
                    .map(|(grid, mut st)| {
                        if let Some(a) = l.instruction {
                            rules::apply(&grid, &mut st, a);
                        }
                        let pruned = Solver::new(&grid).pruned(&st.boxes);
                        let dead = matches!(
                            Solver::new(&grid).solve(&st, &BUDGET).outcome,
                            Outcome::Unsolvable
                        );
                        (pruned, dead)
                    });
            let kind = match (w + t + b, expected) {
                (_, None) => "estimate not a position",
                (_, Some(_)) if before == Some(true) => "estimate already dead when planned",
                (0, Some((_, true))) => "right map, planner pushed into a deadlock",
                (0, Some((_, false))) => "right map, expected alive (a push it did not plan?)",
                (_, Some((_, true))) => "wrong map, dead on its own map too",
                (_, Some((_, false))) if b + t > 0 => "wrong boxes/targets, alive on its map",
                _ => "wrong walls only, alive on its map",
            };
            *counts.entry(kind.to_string()).or_default() += 1;
            lines.push((
                s.episode_seed,
                format!(
                    "seed {:#x}: dead at step {} during {:?} (planned at step {}, push on estimate {}): estimate off by walls {w} targets {t} boxes {b}; expected after it: {:?} -> {kind}\n  estimate: {}\n  truth:    {}",
                    s.episode_seed,
                    o.steps[i],
                    l.instruction,
                    l.step,
                    l.push_on_estimate,
                    expected,
                    AbstractView::padded(&l.estimate).unwrap().rows().join("|"),
                    AbstractView::padded(&l.truth).unwrap().rows().join("|"),
                ),
            ));
        }
        Ok(())
    };
    let options = AgentOptions {
        remember_pushes: args.get(4).map(|s| s.parse()).transpose()?,
        explore_when_dead: args.get(5).map(|s| s.parse()).transpose()?,
        ..AgentOptions::default()
    };
    let mut agent = build_agent_with(
        AgentSpec {
            perception,
            ..AgentSpec::ALL_LEARNED
        },
        options,
    )?;
    let records = run_episodes_with_needs(
        env,
        agent.as_mut(),
        &seeds,
        Some(difficulty),
        &|| {},
        Some(&mut observer),
    )?;
    lines.sort();
    for (_, l) in &lines {
        println!("{l}");
    }
    let solved = records.iter().filter(|r| r.solved).count();
    println!(
        "solved {solved} of {}; episodes whose true position became dead: {}",
        records.len(),
        lines.len()
    );
    println!(
        "box errors at {} planning moments ({} with every box right): phantom boxes where a box had been {}, where none had been {}; missing boxes that had moved {}, that had not {}",
        box_errors[4], box_errors[5], box_errors[0], box_errors[1], box_errors[2], box_errors[3]
    );
    for (k, n) in counts {
        println!("  {n:3}  {k}");
    }
    Ok(())
}
