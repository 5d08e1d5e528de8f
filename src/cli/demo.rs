//! The main job on built-in defaults: the all-learned agent (learned perception, planner and
//! controller, the shipped weights of `models/`) plays one easy (difficulty 1) level of the
//! physical peg world; the episode is written to `out/demo.gif` (first-person view, top-down
//! view, perception's current map) and summarised. `--classical` plays the classical agent
//! (true abstract state, the solver, the scripted controller) on a medium level instead.

use crate::cli::episode::{print_summary, record};
use anyhow::{Context, Result};
use mujoban_agent::{AgentSpec, build_agent, classical_agent};
use mujoban_levels::Difficulty;
use mujoban_sim::TimeLimit;
use std::path::Path;
use std::time::Instant;

/// The all-learned agent's demo level: difficulty and seed (a training-side seed, bit 63
/// clear). Chosen as one the shipped weights solve (README; RESULTS.md has the agent's rates
/// on evaluation seeds).
const LEARNED_LEVEL: (Difficulty, u64) = (Difficulty::Easy, 1);
/// The classical agent's demo level.
const CLASSICAL_LEVEL: (Difficulty, u64) = (Difficulty::Medium, 3);
/// Where the video goes.
const DEMO_GIF: &str = "out/demo.gif";

/// Runs the demo: the all-learned agent, or with `classical` the classical one.
pub fn run(classical: bool) -> Result<()> {
    let ((difficulty, seed), agent, name) = if classical {
        (
            CLASSICAL_LEVEL,
            Box::new(classical_agent()) as _,
            "the classical agent".to_string(),
        )
    } else {
        let spec = AgentSpec::ALL_LEARNED;
        let agent = build_agent(spec).with_context(|| {
            format!("building the all-learned agent ({spec}); `mujoban --classical` runs the classical demo")
        })?;
        (LEARNED_LEVEL, agent, format!("the all-learned agent ({spec})"))
    };
    println!("mujoban demo: {name} on a difficulty-{difficulty} level (seed {seed}) of the peg world");
    let t0 = Instant::now();
    let out = Path::new(DEMO_GIF);
    let summary = record(agent, difficulty, seed, out, 160, 2, TimeLimit::EVAL)?;
    print_summary(&summary, out, t0.elapsed().as_secs_f64());
    if !classical {
        println!("\nthe classical agent: `mujoban --classical`");
    }
    println!("more: `mujoban --help` (levels, rollout, render, eval, table, episode, train, calibrate)");
    Ok(())
}
