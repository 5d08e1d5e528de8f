//! `mujoban render` (placeholder until its issue lands).

/// Arguments of `mujoban render`.
#[derive(clap::Args)]
pub struct Args {}

/// Runs the subcommand.
pub fn run(_args: Args) -> anyhow::Result<()> {
    anyhow::bail!("`mujoban render` is not available yet")
}
