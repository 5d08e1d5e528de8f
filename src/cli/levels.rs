//! `mujoban levels`: generate, solve and show Sokoban levels.

use anyhow::{Context, Result, bail};
use indicatif::{ProgressBar, ProgressStyle};
use mujoban_levels::solver::{Outcome, SolverConfig};
use mujoban_levels::{Collection, Difficulty, NamedLevel, generate, solve};
use rayon::prelude::*;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

/// Arguments of `mujoban levels`.
#[derive(clap::Args)]
pub struct Args {
    #[command(subcommand)]
    command: Command,
}

#[derive(clap::Subcommand)]
enum Command {
    /// Print generated levels in the standard text format.
    Generate {
        /// Difficulty 1-5 (or easy, medium, hard).
        #[arg(long, default_value = "5")]
        difficulty: Difficulty,
        /// How many levels.
        #[arg(long, default_value_t = 1)]
        count: usize,
        /// Seed of the first level; level i uses seed + i.
        #[arg(long, default_value_t = 0)]
        seed: u64,
    },
    /// Solve every level of a file (or of every file in a directory) and print a summary.
    Solve {
        /// A level file (standard format, Boxoban files included) or a directory of them.
        path: PathBuf,
        /// Time limit per level, seconds.
        #[arg(long, default_value_t = 5.0)]
        time_limit: f64,
        /// Node limit per level.
        #[arg(long, default_value_t = 5_000_000)]
        max_nodes: usize,
        /// Also print each solution in LURD notation.
        #[arg(long)]
        moves: bool,
    },
    /// Print one level of a file.
    Show {
        /// A level file.
        path: PathBuf,
        /// 0-based index of the level in the file.
        #[arg(long, default_value_t = 0)]
        index: usize,
    },
}

/// Runs the subcommand.
pub fn run(args: Args) -> Result<()> {
    match args.command {
        Command::Generate {
            difficulty,
            count,
            seed,
        } => {
            let levels: Vec<_> = (0..count as u64)
                .into_par_iter()
                .map(|i| generate(difficulty, seed + i))
                .collect::<Result<_, _>>()?;
            for (i, level) in levels.iter().enumerate() {
                println!(
                    "; {} (difficulty {difficulty}, seed {})\n{level}\n",
                    i,
                    seed + i as u64
                );
            }
            Ok(())
        }
        Command::Solve {
            path,
            time_limit,
            max_nodes,
            moves,
        } => {
            let time_limit = Duration::try_from_secs_f64(time_limit)
                .ok()
                .filter(|d| !d.is_zero())
                .with_context(|| {
                    format!("--time-limit must be a positive number of seconds, got {time_limit}")
                })?;
            let config = SolverConfig {
                max_nodes,
                time_limit,
            };
            solve_all(&read_levels(&path)?, &config, moves)
        }
        Command::Show { path, index } => {
            let levels = read_levels(&path)?;
            let Some(named) = levels.get(index) else {
                bail!(
                    "{} holds {} levels; index {index} is out of range",
                    path.display(),
                    levels.len()
                );
            };
            if let Some(name) = &named.name {
                println!("; {name}");
            }
            let level = &named.level;
            println!("{level}");
            println!(
                "{}x{}, {} boxes, player at row {}, column {}",
                level.width(),
                level.height(),
                level.num_boxes(),
                level.player().0,
                level.player().1
            );
            Ok(())
        }
    }
}

/// Every level of a file, or of the `.txt` files of a directory in name order.
fn read_levels(path: &Path) -> Result<Vec<NamedLevel>> {
    Ok(Collection::load_named(path)?)
}

fn solve_all(levels: &[NamedLevel], config: &SolverConfig, moves: bool) -> Result<()> {
    let bar = ProgressBar::new(levels.len() as u64);
    bar.set_style(ProgressStyle::with_template(
        "{bar:40} {pos}/{len} levels, {elapsed} (eta {eta})",
    )?);
    let t0 = Instant::now();
    let reports: Vec<_> = levels
        .par_iter()
        .map(|l| {
            let r = solve(&l.level, config);
            bar.inc(1);
            r
        })
        .collect();
    bar.finish_and_clear();
    let wall = t0.elapsed();
    let mut times: Vec<Duration> = Vec::with_capacity(levels.len());
    let (mut solved, mut unsolvable, mut out_of_budget) = (0, 0, 0);
    for (i, (level, report)) in levels.iter().zip(&reports).enumerate() {
        let name = level.name.clone().unwrap_or_else(|| i.to_string());
        let ms = report.elapsed.as_secs_f64() * 1e3;
        times.push(report.elapsed);
        match &report.outcome {
            Outcome::Solved(s) => {
                solved += 1;
                let lurd = if moves {
                    format!(" {}", s.lurd())
                } else {
                    String::new()
                };
                println!(
                    "{name}: solved, {} pushes, {} moves, {ms:.2} ms, {} nodes{lurd}",
                    s.pushes,
                    s.moves.len(),
                    report.expanded
                );
            }
            Outcome::Unsolvable => {
                unsolvable += 1;
                println!("{name}: unsolvable ({ms:.2} ms, {} nodes)", report.expanded);
            }
            Outcome::NodeLimit | Outcome::TimeLimit => {
                out_of_budget += 1;
                println!(
                    "{name}: out of budget ({:?}) after {ms:.2} ms, {} nodes",
                    report.outcome, report.expanded
                );
            }
        }
    }
    times.sort();
    let ms = |d: Duration| d.as_secs_f64() * 1e3;
    let median = times[times.len() / 2];
    println!(
        "summary: {solved}/{} solved ({:.2}%), {unsolvable} unsolvable, {out_of_budget} out of budget; \
         per level median {:.2} ms, p99 {:.2} ms, max {:.2} ms; wall {:.2} s on {} threads",
        levels.len(),
        100.0 * solved as f64 / levels.len() as f64,
        ms(median),
        ms(times[(times.len() * 99 / 100).min(times.len() - 1)]),
        ms(*times.last().expect("non-empty")),
        wall.as_secs_f64(),
        rayon::current_num_threads()
    );
    Ok(())
}
