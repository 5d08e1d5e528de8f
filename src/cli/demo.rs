//! The main job on built-in defaults: a medium (difficulty 4) level generated, solved by the
//! oracle planner and replayed move by move under the Sokoban rules.

use anyhow::{Result, bail};
use mujoban_levels::rules::{Outcome, apply_move};
use mujoban_levels::{Difficulty, SolverConfig, generate, solve};

/// Seed of the demo level.
const DEMO_SEED: u64 = 2020;

/// Runs the demo.
pub fn run() -> Result<()> {
    let level = generate(Difficulty::Medium, DEMO_SEED)?;
    println!(
        "mujoban demo: difficulty {} level, seed {DEMO_SEED}\n{level}\n",
        Difficulty::Medium
    );
    let report = solve(&level, &SolverConfig::default());
    let Some(solution) = report.solution() else {
        bail!("the solver did not solve the demo level: {:?}", report.outcome);
    };
    println!(
        "solved in {:.2} ms ({} push states expanded): {} pushes, {} moves\n{}\n",
        report.elapsed.as_secs_f64() * 1e3,
        report.expanded,
        solution.pushes,
        solution.moves.len(),
        solution.lurd()
    );
    let mut state = *level.state();
    for &d in &solution.moves {
        if apply_move(level.grid(), &mut state, d) == Outcome::Blocked {
            bail!("the solution replays a blocked move");
        }
    }
    println!(
        "final position (replayed under the rules):\n{}",
        level.with_state(state)
    );
    println!("\nnext: `mujoban levels --help`, `mujoban rollout --help`, `mujoban render --help`");
    Ok(())
}
