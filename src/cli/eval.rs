//! `mujoban eval`: the paper's evaluation protocol for an agent, with a progress bar, a JSON
//! result and a Markdown table.

use super::args::{AgentArgs, ProtocolArgs, boxoban_dir};
use super::write_atomic;
use anyhow::{Context, Result};
use indicatif::{ProgressBar, ProgressStyle};
use mujoban_agent::eval::{EvalConfig, evaluate};
use mujoban_levels::Difficulty;
use std::path::PathBuf;

/// Arguments of `mujoban eval`.
#[derive(clap::Args)]
pub struct Args {
    #[command(flatten)]
    agent: AgentArgs,
    /// Comma-separated difficulties (1-5, or easy / medium / hard).
    #[arg(long, value_delimiter = ',', default_value = "1,4,5")]
    difficulty: Vec<Difficulty>,
    #[command(flatten)]
    protocol: ProtocolArgs,
    /// Evaluate on levels sampled from a Boxoban directory or a level file instead of the
    /// generated difficulties (then `--difficulty` is ignored).
    #[arg(long, conflicts_with = "boxoban")]
    levels: Option<PathBuf>,
    /// Like `--levels DIR`; with no value, the directory named by MUJOBAN_BOXOBAN_DIR.
    #[arg(long, num_args = 0..=1)]
    boxoban: Option<Option<PathBuf>>,
    /// Where to write `eval.json` and `eval.md`.
    #[arg(long, default_value = "out/eval")]
    out: PathBuf,
}

/// Runs the subcommand.
pub fn run(args: Args) -> Result<()> {
    let mut agent = args.agent.build()?;
    let config = EvalConfig {
        difficulties: args.difficulty.clone(),
        level_set: args.levels.clone().or(boxoban_dir(args.boxoban.clone())?),
        ..args.protocol.config()?
    };
    let groups = if config.level_set.is_some() {
        1
    } else {
        config.difficulties.len()
    };
    let total = (config.episodes * groups) as u64;
    let bar = ProgressBar::new(total);
    bar.set_style(ProgressStyle::with_template(
        "{bar:40} {pos}/{len} episodes, {elapsed} elapsed, eta {eta}",
    )?);
    let report = evaluate(agent.as_mut(), &config, &|| bar.inc(1))?;
    bar.finish_and_clear();
    std::fs::create_dir_all(&args.out).with_context(|| format!("creating {}", args.out.display()))?;
    let json = args.out.join("eval.json");
    let md = args.out.join("eval.md");
    write_atomic(&json, &serde_json::to_string_pretty(&report)?)?;
    let table = report.markdown();
    write_atomic(&md, &table)?;
    println!("{table}");
    println!("wrote {} and {}", json.display(), md.display());
    Ok(())
}
