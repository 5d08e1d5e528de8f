//! `mujoban plot RUN_DIR`: the learning curves of a run (its metrics file) as a PNG.

use anyhow::Result;
use mujoban_learn::run::{RunDir, plot};
use std::path::PathBuf;

/// Arguments of `mujoban plot`.
#[derive(clap::Args)]
pub struct Args {
    /// The run folder.
    run_dir: PathBuf,
}

/// Runs the subcommand.
pub fn run(args: Args) -> Result<()> {
    let png = plot(&RunDir::open(&args.run_dir)?)?;
    println!("wrote {}", png.display());
    Ok(())
}
