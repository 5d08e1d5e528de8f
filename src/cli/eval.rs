//! `mujoban eval`: the paper's evaluation protocol for an agent, with a progress bar, a JSON
//! result and a Markdown table.

use anyhow::{Context, Result, bail};
use indicatif::{ProgressBar, ProgressStyle};
use mujoban_agent::eval::{EvalConfig, evaluate};
use mujoban_agent::{Agent, classical_agent};
use std::path::PathBuf;

/// Arguments of `mujoban eval`.
#[derive(clap::Args)]
pub struct Args {
    /// The agent: `classical` (true abstract state, solver, scripted controller).
    #[arg(long, default_value = "classical")]
    agent: String,
    /// Comma-separated difficulties.
    #[arg(long, value_delimiter = ',', default_value = "1,4,5")]
    difficulty: Vec<u8>,
    /// Episodes per difficulty.
    #[arg(long, default_value_t = 512)]
    episodes: usize,
    /// Episode time limit, seconds of simulated time (240 s = 4800 steps).
    #[arg(long, default_value_t = 240.0)]
    time_limit: f64,
    /// Offset of the evaluation seeds.
    #[arg(long, default_value_t = 0)]
    seed_offset: u64,
    /// Evaluate on levels sampled from a Boxoban directory or a level file instead of the
    /// generated difficulties (then `--difficulty` is ignored).
    #[arg(long)]
    levels: Option<PathBuf>,
    /// Where to write `eval.json` and `eval.md`.
    #[arg(long, default_value = "out/eval")]
    out: PathBuf,
}

/// Makes the agent named `name`.
pub fn make_agent(name: &str) -> Result<Box<dyn Agent>> {
    match name {
        "classical" => Ok(Box::new(classical_agent())),
        other => bail!("unknown agent {other:?}; available: classical"),
    }
}

/// Runs the subcommand.
pub fn run(args: Args) -> Result<()> {
    make_agent(&args.agent)?;
    let mut config = EvalConfig {
        difficulties: args.difficulty.clone(),
        episodes: args.episodes,
        seed_offset: args.seed_offset,
        level_set: args.levels.clone(),
        ..EvalConfig::default()
    };
    config.time_limit = (args.time_limit / config.env.control_dt as f64).round() as u32;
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
    let agent = args.agent.clone();
    let make = move || make_agent(&agent).expect("checked above");
    let report = evaluate(&make, &config, &|| bar.inc(1))?;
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

/// Writes through a temporary file and a rename, so an interrupted run leaves no torn file.
fn write_atomic(path: &std::path::Path, text: &str) -> Result<()> {
    let tmp = path.with_extension("tmp");
    std::fs::write(&tmp, text).with_context(|| format!("writing {}", tmp.display()))?;
    std::fs::rename(&tmp, path).with_context(|| format!("renaming to {}", path.display()))?;
    Ok(())
}
