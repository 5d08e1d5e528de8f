//! `mujoban perception`: learned perception's accuracy on evaluation seeds (the classical agent
//! driving, optionally after looking around), at control step 100 and over every later frame, per difficulty.

use super::write_atomic;
use anyhow::{Context, Result};
use indicatif::{ProgressBar, ProgressStyle};
use mujoban_agent::models::module_dir;
use mujoban_agent::perception::{Decode, LookAround, Perception, PerceptionActing, perception_accuracy};
use mujoban_levels::Difficulty;
use std::path::PathBuf;

/// Arguments of `mujoban perception`.
#[derive(clap::Args)]
pub struct Args {
    /// The model folder (default: the shipped `models/perception`, or `$MUJOBAN_MODELS/perception`).
    #[arg(long)]
    model: Option<PathBuf>,
    /// Comma-separated difficulties (1-5, or easy / medium / hard).
    #[arg(long, value_delimiter = ',', default_value = "1,4,5")]
    difficulty: Vec<Difficulty>,
    /// Episodes per difficulty.
    #[arg(long, default_value_t = 64)]
    episodes: usize,
    /// Episode limit, control steps (20 steps per simulated second).
    #[arg(long, default_value_t = 300)]
    steps: u32,
    /// Slots of the batched environment.
    #[arg(long, default_value_t = 16)]
    batch: usize,
    /// How the logits are read: `independent` or `consistent` (default: the model folder's
    /// `acting.toml`, else `independent`).
    #[arg(long)]
    decode: Option<Decode>,
    /// Control steps the classical agent turns on the spot at the start of each episode, and
    /// only there (default: the whole look-around of the model folder's `acting.toml`, else
    /// none).
    #[arg(long, value_name = "STEPS")]
    look_around: Option<u32>,
    /// Whether cells hidden behind the estimate's walls are read as out of view (default:
    /// the model folder's `acting.toml`, else `false`).
    #[arg(long, value_name = "BOOL")]
    occlusion: Option<bool>,
    /// Instructions of each episode the classical agent spends exploring first (walking to
    /// floor of the estimate it has not been near; default: the model folder's
    /// `acting.toml`, else 0).
    #[arg(long, value_name = "MOVES")]
    explore_moves: Option<u32>,
    /// Whether the classical agent's completed pushes are written into the estimate
    /// (default `false`, whatever the model folder's `acting.toml` says: the classical
    /// agent's goals come from the true level, so its pushes would write boxes the
    /// estimate may never have held, and this command measures what frames give).
    #[arg(long, value_name = "BOOL")]
    remember_pushes: Option<bool>,
    /// Where to write `accuracy.json` and `accuracy.md`.
    #[arg(long, default_value = "out/perception")]
    out: PathBuf,
}

/// Runs the subcommand.
pub fn run(args: Args) -> Result<()> {
    let dir = args.model.clone().unwrap_or_else(|| module_dir("perception"));
    // `Perception::load` names the training command when the folder has no weights.
    let perception = Perception::load(&dir)?;
    let acting = PerceptionActing {
        decode: args.decode.unwrap_or(perception.decode()),
        look_around: args
            .look_around
            .map_or(perception.look_around(), LookAround::at_start),
        occlusion: args.occlusion.unwrap_or(perception.occlusion()),
        explore: args.explore_moves.map_or(perception.explore(), |moves| {
            mujoban_agent::perception::Explore {
                moves,
                ..perception.explore()
            }
        }),
        remember_pushes: args.remember_pushes.unwrap_or(false),
    };
    let bar = ProgressBar::new((args.episodes * args.difficulty.len()) as u64);
    bar.set_style(ProgressStyle::with_template(
        "{bar:40} {pos}/{len} episodes, {elapsed} elapsed, eta {eta}",
    )?);
    let report = perception_accuracy(
        perception.net(),
        acting,
        &args.difficulty,
        args.episodes,
        args.steps,
        args.batch,
        &|| bar.inc(1),
    )?;
    bar.finish_and_clear();
    std::fs::create_dir_all(&args.out).with_context(|| format!("creating {}", args.out.display()))?;
    let json = args.out.join("accuracy.json");
    let md = args.out.join("accuracy.md");
    write_atomic(&json, &serde_json::to_string_pretty(&report)?)?;
    let text = report.markdown();
    write_atomic(&md, &text)?;
    println!("{text}");
    println!("wrote {} and {}", json.display(), md.display());
    Ok(())
}
