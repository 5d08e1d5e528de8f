//! `mujoban rollout` (placeholder until its issue lands).

/// Arguments of `mujoban rollout`.
#[derive(clap::Args)]
pub struct Args {}

/// Runs the subcommand.
pub fn run(_args: Args) -> anyhow::Result<()> {
    anyhow::bail!("`mujoban rollout` is not available yet")
}
