//! `mujoban levels`: generate, solve and show Sokoban levels.

/// Arguments of `mujoban levels`.
#[derive(clap::Args)]
pub struct Args {}

/// Runs the subcommand.
pub fn run(_args: Args) -> anyhow::Result<()> {
    anyhow::bail!("`mujoban levels` is being written")
}
