//! `mujoban table`: the paper's results table, every configuration this project builds
//! evaluated with the paper's protocol, the paper's figures beside ours.

use super::args::ProtocolArgs;
use super::write_atomic;
use anyhow::{Context, Result};
use indicatif::{ProgressBar, ProgressStyle};
use mujoban_agent::table::{TABLE_DIFFICULTIES, check_keys, evaluate_table, rows_to_run};
use std::path::PathBuf;

/// Arguments of `mujoban table`.
#[derive(clap::Args)]
pub struct Args {
    #[command(flatten)]
    protocol: ProtocolArgs,
    /// Comma-separated row keys to evaluate (default: every row): classical, oracle-learned,
    /// true-learned-learned, all-learned, monolithic, ant-ball.
    #[arg(long, value_delimiter = ',')]
    rows: Vec<String>,
    /// Where to write `eval.json` and `eval.md`.
    #[arg(long, default_value = "out/table")]
    out: PathBuf,
}

/// Runs the subcommand.
pub fn run(args: Args) -> Result<()> {
    check_keys(&args.rows)?;
    let config = args.protocol.config()?;
    let total = (rows_to_run(&args.rows) * TABLE_DIFFICULTIES.len() * config.episodes) as u64;
    let bar = ProgressBar::new(total);
    bar.set_style(ProgressStyle::with_template(
        "{bar:40} {pos}/{len} episodes, {elapsed} elapsed, eta {eta}",
    )?);
    let table = evaluate_table(&config, &args.rows, &|| bar.inc(1))?;
    bar.finish_and_clear();
    std::fs::create_dir_all(&args.out).with_context(|| format!("creating {}", args.out.display()))?;
    let json = args.out.join("eval.json");
    let md = args.out.join("eval.md");
    write_atomic(&json, &serde_json::to_string_pretty(&table)?)?;
    let text = table.markdown();
    write_atomic(&md, &text)?;
    println!("{text}");
    println!("wrote {} and {}", json.display(), md.display());
    Ok(())
}
