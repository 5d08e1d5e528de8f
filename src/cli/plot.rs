//! `mujoban plot RUN_DIR`: the learning curves of a run (its metrics file) as a PNG; with
//! several run folders and `--metrics`, those metrics of every run overlaid in one PNG.

use anyhow::{Context, Result, bail};
use mujoban_learn::run::{Metric, RunDir, compare, plot, read_metrics};
use std::path::PathBuf;

/// Arguments of `mujoban plot`.
#[derive(clap::Args)]
pub struct Args {
    /// The run folder, or several to overlay (then `--metrics` and `--out` are required).
    #[arg(required = true)]
    run_dirs: Vec<PathBuf>,
    /// Metric names to overlay, comma-separated (e.g.
    /// `instruction_completion,instruction_steps`).
    #[arg(long, value_delimiter = ',')]
    metrics: Vec<String>,
    /// Legend labels, one per run folder, comma-separated (default: the folders' names).
    #[arg(long, value_delimiter = ',')]
    labels: Vec<String>,
    /// Each point of an overlaid curve is the mean of this many logged points, itself and the
    /// ones before it.
    #[arg(long, default_value_t = 1)]
    smooth: usize,
    /// The PNG to write when overlaying.
    #[arg(long)]
    out: Option<PathBuf>,
}

/// Runs the subcommand.
pub fn run(args: Args) -> Result<()> {
    if args.run_dirs.len() == 1 && args.metrics.is_empty() {
        let png = plot(&RunDir::open(&args.run_dirs[0])?)?;
        println!("wrote {}", png.display());
        return Ok(());
    }
    if args.metrics.is_empty() {
        bail!("overlaying runs needs `--metrics NAME,...`");
    }
    let Some(out) = args.out else {
        bail!("overlaying runs needs `--out FILE.png`");
    };
    if !args.labels.is_empty() && args.labels.len() != args.run_dirs.len() {
        bail!(
            "{} labels for {} run folders",
            args.labels.len(),
            args.run_dirs.len()
        );
    }
    let metrics = args
        .metrics
        .iter()
        .map(|name| Metric::from_name(name).with_context(|| format!("unknown metric `{name}`")))
        .collect::<Result<Vec<_>>>()?;
    let mut runs = Vec::with_capacity(args.run_dirs.len());
    for (i, dir) in args.run_dirs.iter().enumerate() {
        let run = RunDir::open(dir)?;
        let label = args.labels.get(i).cloned().unwrap_or_else(|| {
            dir.file_name()
                .map(|n| n.to_string_lossy().into_owned())
                .unwrap_or_else(|| dir.display().to_string())
        });
        runs.push((label, read_metrics(&run.metrics())?));
    }
    compare(&runs, &metrics, args.smooth, &out)?;
    println!("wrote {}", out.display());
    Ok(())
}
