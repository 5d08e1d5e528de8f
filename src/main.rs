//! `mujoban`: the command-line program of mujoban-rs.

mod cli;

use clap::{Parser, Subcommand};

/// Physically embedded Sokoban (peg Mujoban) and its modular RL agent.
#[derive(Parser)]
#[command(name = "mujoban", version, about)]
struct Cli {
    /// Without a subcommand (the demo): play the classical agent (true abstract state, the
    /// solver, the scripted controller) on a medium level instead of the all-learned agent.
    #[arg(long)]
    classical: bool,
    #[command(subcommand)]
    command: Option<Command>,
}

#[derive(Subcommand)]
enum Command {
    /// Sokoban levels: generate, solve, show.
    Levels(cli::levels::Args),
    /// Run episodes of the physical world with a simple policy and report returns and speed.
    Rollout(cli::rollout::Args),
    /// Render the first-person and top-down views of a level to PNG files.
    Render(cli::render::Args),
    /// Evaluate an agent with the paper's protocol (success rates, rewards, failure kinds).
    Eval(cli::eval::Args),
    /// Learned perception's accuracy on evaluation seeds, per difficulty.
    Perception(cli::perception::Args),
    /// The paper's results table: every configuration built here, beside the paper's figures.
    Table(cli::table::Args),
    /// Record one episode of an agent as a GIF (first-person and top-down views).
    Episode(cli::episode::Args),
    /// Replay reference traces of the original and report the fidelity of each.
    Fidelity(cli::fidelity::Args),
    /// Train a module or a learning task from a preset, a recipe or a config, in a resumable
    /// run folder.
    Train(cli::train::Args),
    /// Choose a trained controller's completion threshold on validation seeds.
    Calibrate(cli::calibrate::Args),
    /// Draw the learning curves of a run folder to PNG.
    Plot(cli::plot::Args),
}

fn main() -> anyhow::Result<()> {
    let cli = Cli::parse();
    if cli.classical && cli.command.is_some() {
        anyhow::bail!("--classical picks the demo's agent; subcommands take `--agent classical`");
    }
    match cli.command {
        Some(Command::Levels(args)) => cli::levels::run(args),
        Some(Command::Rollout(args)) => cli::rollout::run(args),
        Some(Command::Render(args)) => cli::render::run(args),
        Some(Command::Eval(args)) => cli::eval::run(args),
        Some(Command::Table(args)) => cli::table::run(args),
        Some(Command::Perception(args)) => cli::perception::run(args),
        Some(Command::Episode(args)) => cli::episode::run(args),
        Some(Command::Fidelity(args)) => cli::fidelity::run(args),
        Some(Command::Train(args)) => cli::train::run(args),
        Some(Command::Calibrate(args)) => cli::calibrate::run(args),
        Some(Command::Plot(args)) => cli::plot::run(args),
        None => cli::demo::run(cli.classical),
    }
}
