//! `mujoban fidelity`: replays every trace of a reference trace file of the original Mujoban
//! in this world and prints, per trace, the errors and the verdict against the fidelity
//! targets, then a summary; `--json` writes the same report as JSON.

use anyhow::{Context, Result};
use mujoban_sim::fidelity::evaluate;
use mujoban_sim::{PhysicsConfig, Tolerances, TraceFile};
use std::path::PathBuf;

/// Arguments of `mujoban fidelity`.
#[derive(clap::Args)]
pub struct Args {
    /// The trace file (JSON: level, pegs, heading0, place and per-step actions of each trace,
    /// and what the original measured after each step).
    #[arg(long)]
    traces: PathBuf,
    /// Also write the report as JSON to this file.
    #[arg(long)]
    json: Option<PathBuf>,
    /// Physics substep in seconds (default 1/60); the control step must be a multiple of it.
    #[arg(long)]
    substep: Option<f32>,
    /// Solver iterations per substep (default the library's).
    #[arg(long)]
    solver_iterations: Option<usize>,
    /// Internal PGS iterations per solver iteration (default the library's).
    #[arg(long)]
    pgs_iterations: Option<usize>,
}

/// Runs the subcommand.
pub fn run(args: Args) -> Result<()> {
    let mut physics = PhysicsConfig::default();
    physics.substep = args.substep.unwrap_or(physics.substep);
    physics.solver_iterations = args.solver_iterations.unwrap_or(physics.solver_iterations);
    physics.pgs_iterations = args.pgs_iterations.unwrap_or(physics.pgs_iterations);
    let text = std::fs::read_to_string(&args.traces)
        .with_context(|| format!("reading {}", args.traces.display()))?;
    let file = TraceFile::from_json(&text, &args.traces.display().to_string())?;
    let summary = evaluate(&file.traces, &physics, &Tolerances::default())?;
    println!("{summary}");
    if let Some(out) = &args.json {
        std::fs::write(out, serde_json::to_string_pretty(&summary)?)
            .with_context(|| format!("writing {}", out.display()))?;
        println!("wrote {}", out.display());
    }
    Ok(())
}
