//! The main job on built-in defaults: the classical agent (true abstract state, the solver as
//! planner, the scripted controller) solves one medium (difficulty 4) level in the physical
//! peg world; the episode is written to `out/demo.gif` and summarised.

use crate::cli::episode::{print_summary, record};
use anyhow::Result;
use mujoban_agent::classical_agent;
use mujoban_levels::Difficulty;
use mujoban_sim::TimeLimit;
use std::path::Path;
use std::time::Instant;

/// Difficulty of the demo level (medium).
const DEMO_DIFFICULTY: Difficulty = Difficulty::Medium;
/// Seed of the demo episode.
const DEMO_SEED: u64 = 3;
/// Where the video goes.
const DEMO_GIF: &str = "out/demo.gif";

/// Runs the demo.
pub fn run() -> Result<()> {
    println!(
        "mujoban demo: the classical agent on a difficulty-{DEMO_DIFFICULTY} level (seed {DEMO_SEED}) of the peg world"
    );
    let t0 = Instant::now();
    let out = Path::new(DEMO_GIF);
    let summary = record(
        Box::new(classical_agent()),
        DEMO_DIFFICULTY,
        DEMO_SEED,
        out,
        160,
        2,
        TimeLimit::EVAL,
    )?;
    print_summary(&summary, out, t0.elapsed().as_secs_f64());
    println!("\nmore: `mujoban --help` (levels, rollout, render, eval, episode)");
    Ok(())
}
