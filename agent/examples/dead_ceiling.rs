//! How much a perfect dead head would give the learned planner: plays held-out hard levels
//! (seeds 2^63 + 0..N-1, as `mujoban levels generate --seed 9223372036854775808`) greedily
//! under `safe`, one attempt, 120 steps, with the dead head's verdict taken from
//! - `head`: the network's own dead head (the shipped rule; gives `mujoban levels solve`'s
//!   figure),
//! - `oracle`: the solver's exact answer to "does this push lead to an unsolvable position?"
//!   (a move that pushes nothing cannot make a solvable position unsolvable).
//!
//! A diagnostic, not an agent: `oracle` reads the solver. The planner is the model folder
//! `MUJOBAN_MODELS/planner` (default `models/planner`).
//!
//! `cargo run --release -p mujoban-agent --example dead_ceiling -- N head|oracle`

use mujoban_learn::planner::net::{Greedy, choose};
use mujoban_learn::planner::{PlannerNet, Visits};
use mujoban_levels::rules::{self, Outcome as Move};
use mujoban_levels::solver::{Outcome, Solver};
use mujoban_levels::{Action, Difficulty, SolverConfig, State, generate};
use std::path::PathBuf;
use std::time::Duration;

/// The first held-out seed (the evaluation bit).
const FIRST_SEED: u64 = 1 << 63;
/// Planner steps per attempt (as `mujoban levels solve`).
const MAX_STEPS: usize = 120;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let n: u64 = args.get(1).map_or(Ok(1000), |s| s.parse())?;
    let mode = args.get(2).map_or("oracle", String::as_str);
    let oracle = match mode {
        "head" => false,
        "oracle" => true,
        _ => return Err(format!("unknown mode '{mode}' (head or oracle)").into()),
    };
    let models = std::env::var_os("MUJOBAN_MODELS").map_or(PathBuf::from("models"), PathBuf::from);
    let net = PlannerNet::load(&models.join("planner"))?;
    let budget = SolverConfig {
        max_nodes: 200_000,
        time_limit: Duration::from_secs(60),
    };
    let (mut solved, mut deadlocked, mut other) = (0, 0, 0);
    let mut obs = vec![0u8; mujoban_levels::ABSTRACT_LEN];
    for i in 0..n {
        let level = generate(Difficulty::Hard, FIRST_SEED + i)?;
        let grid = level.grid();
        let solver = Solver::new(grid);
        let mut state: State = *level.state();
        let mut seen = Visits::starting_at(state);
        let mut done = false;
        for _ in 0..MAX_STEPS {
            mujoban_levels::encoding::encode(grid, &state, &mut obs);
            let (logits, dead) = net.heads(&obs, 1)?;
            let dead = dead.ok_or("the planner has no dead head")?;
            let dead = if oracle {
                // Logit +1 where the push leads to an unsolvable position, -1 elsewhere.
                let mut exact = vec![-1.0f32; Action::COUNT];
                for a in Action::ALL {
                    let mut next = state;
                    if let Move::Pushed { .. } = rules::apply(grid, &mut next, a)
                        && let Outcome::Unsolvable = solver.solve(&next, &budget).outcome
                    {
                        exact[a.index()] = 1.0;
                    }
                }
                exact
            } else {
                dead
            };
            let action = choose(&logits, Some(&dead), grid, &state, Greedy::Safe, &seen);
            rules::apply(grid, &mut state, action);
            seen.enter(state);
            if rules::is_solved(grid, &state) {
                done = true;
                break;
            }
        }
        if done {
            solved += 1;
        } else if let Outcome::Unsolvable = solver.solve(&state, &budget).outcome {
            deadlocked += 1;
        } else {
            other += 1;
        }
    }
    println!(
        "{mode}: {solved}/{n} solved ({:.1}%), {deadlocked} deadlocked, {other} unsolved in a solvable position",
        100.0 * solved as f64 / n as f64
    );
    Ok(())
}
