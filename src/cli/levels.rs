//! `mujoban levels`: generate, solve and show Sokoban levels.

use super::args::GreedyArg;
use anyhow::{Context, Result, bail};
use indicatif::{ProgressBar, ProgressStyle};
use mujoban_levels::solver::{Outcome, Solver, SolverConfig};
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

/// Who plays the levels of `mujoban levels solve`.
#[derive(Clone, Copy, Debug, clap::ValueEnum)]
enum LevelPlanner {
    /// The push-optimal solver.
    Solver,
    /// The learned planner (greedy).
    Learned,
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
        /// Also print each solution in LURD notation (solver only).
        #[arg(long)]
        moves: bool,
        /// Who plays: `solver` (the push-optimal search) or `learned` (the learned planner
        /// alone, greedy, one attempt per level, compared with the solver's optimum; with a
        /// dead head, the summary also checks its verdict on every push it weighed against
        /// the solver).
        #[arg(long, default_value = "solver")]
        planner: LevelPlanner,
        /// The learned planner's model folder (default: the shipped `models/planner`).
        #[arg(long)]
        model: Option<PathBuf>,
        /// Step limit of a learned planner's attempt.
        #[arg(long, default_value_t = 120)]
        max_steps: u32,
        /// How the learned planner's greedy action is read (default: the model folder's
        /// `acting.toml`, as the agents, else `safe`): `checked` (as `safe`, first skipping
        /// pushes the solver's pruning rules prove dead), `safe` (as `fresh`, first skipping
        /// moves the network's dead head calls dead), `fresh` (the best move that moves
        /// something and leads to a position not met before in the attempt, else to the one
        /// entered least often), `legal` (the best move that moves something) or `any` (the
        /// raw argmax).
        #[arg(long)]
        greedy: Option<GreedyArg>,
        /// Whether the learned planner averages its network's outputs over the eight
        /// symmetries of the grid (default: the model folder's `acting.toml`, as the agents).
        #[arg(long, value_name = "BOOL")]
        symmetries: Option<bool>,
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
            planner,
            model,
            max_steps,
            greedy,
            symmetries,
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
            let levels = read_levels(&path)?;
            match planner {
                LevelPlanner::Solver => solve_all(&levels, &config, moves),
                LevelPlanner::Learned => {
                    let dir = model.unwrap_or_else(|| mujoban_agent::models::module_dir("planner"));
                    play_all(
                        &levels,
                        &config,
                        &dir,
                        max_steps,
                        greedy.map(Into::into),
                        symmetries,
                    )
                }
            }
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

/// The learned planner alone on every level: greedy, one attempt, `max_steps` steps; each
/// line compares with the solver's push-optimal solution, and the summary checks the dead
/// head's verdicts (`planner::audit_dead`) when the network has one.
fn play_all(
    levels: &[NamedLevel],
    config: &SolverConfig,
    model: &Path,
    max_steps: u32,
    greedy: Option<mujoban_learn::planner::Greedy>,
    symmetries: Option<bool>,
) -> Result<()> {
    let acting = mujoban_agent::PlannerActing::load(model)?;
    let averaged = symmetries.unwrap_or(acting.average_symmetries);
    let greedy = greedy.unwrap_or(acting.greedy);
    let net = mujoban_learn::planner::PlannerNet::load(model)
        .with_context(|| {
            format!(
                "loading the learned planner from {} (train one with `mujoban train planner --preset cpu`)",
                model.display()
            )
        })?
        .with_symmetries_averaged(averaged);
    let bar = ProgressBar::new(levels.len() as u64);
    bar.set_style(ProgressStyle::with_template(
        "{bar:40} {pos}/{len} levels played, {elapsed} (eta {eta})",
    )?);
    let t0 = Instant::now();
    let plain: Vec<_> = levels.iter().map(|l| l.level.clone()).collect();
    let mut played = Vec::with_capacity(levels.len());
    for chunk in plain.chunks(256) {
        played.extend(mujoban_learn::planner::play_greedy(
            &net, chunk, max_steps, 256, greedy,
        )?);
        bar.inc(chunk.len() as u64);
    }
    bar.finish_and_clear();
    let wall = t0.elapsed();
    let optimal: Vec<_> = levels.par_iter().map(|l| solve(&l.level, config)).collect();
    // Per attempt, with one solver on its padded grid: why it failed if it did (the solver on
    // the position it ended in), and the dead head's verdicts on the pushes it weighed.
    let [h, w] = net.config().grid;
    let checked: Vec<(Option<Outcome>, mujoban_learn::planner::DeadAudit)> = levels
        .par_iter()
        .zip(&played)
        .map(|(l, p)| -> Result<_> {
            let padded = l.level.padded(w, h)?;
            let solver = Solver::new(padded.grid());
            let end = (!p.solved).then(|| solver.solve(&p.end, config).outcome);
            Ok((
                end,
                mujoban_learn::planner::audit_dead(&solver, &p.weighed, config),
            ))
        })
        .collect::<Result<_>>()?;
    let mut audit = mujoban_learn::planner::DeadAudit::default();
    for (_, a) in &checked {
        audit.merge(a);
    }
    let ends = checked.iter().map(|(end, _)| end);
    let (mut solved, mut ratio_sum, mut compared) = (0usize, 0.0f64, 0usize);
    let (mut deadlocked, mut looping, mut wandering, mut unknown) = (0usize, 0usize, 0usize, 0usize);
    for (i, (((level, p), report), end)) in levels.iter().zip(&played).zip(&optimal).zip(ends).enumerate() {
        let name = level.name.clone().unwrap_or_else(|| i.to_string());
        let best = match report.solution() {
            Some(s) => format!("solver: {} pushes, {} moves", s.pushes, s.moves.len()),
            None => format!("solver: {:?}", report.outcome),
        };
        if p.solved {
            solved += 1;
            if let Some(s) = report.solution().filter(|s| s.pushes > 0) {
                ratio_sum += p.pushes as f64 / s.pushes as f64;
                compared += 1;
            }
            println!("{name}: solved, {} pushes, {} moves ({best})", p.pushes, p.steps);
        } else {
            let why = match end {
                Some(Outcome::Unsolvable) => {
                    deadlocked += 1;
                    "ends deadlocked"
                }
                Some(Outcome::Solved(_)) if p.looped => {
                    looping += 1;
                    "ends in a loop, still solvable"
                }
                Some(Outcome::Solved(_)) => {
                    wandering += 1;
                    "still solvable, no loop"
                }
                _ => {
                    unknown += 1;
                    "end position beyond the solver's budget"
                }
            };
            println!(
                "{name}: not solved in {} steps, {} pushes, {why} ({best})",
                p.steps, p.pushes
            );
        }
    }
    println!(
        "failures: {deadlocked} deadlocked, {looping} in a loop while still solvable, \
         {wandering} still solvable without a loop, {unknown} beyond the solver's budget"
    );
    if played.iter().any(|p| !p.weighed.is_empty()) {
        let c = &audit.counts;
        let pct = |x: Option<f64>| x.map_or("-".to_string(), |v| format!("{:.2}%", 100.0 * v));
        println!(
            "dead head, on every push open at each step from a position with a solution (the solver's answers): \
             recall {} ({} of {} dead pushes called dead), precision {} ({} of {} calls); \
             {} attempts pushed into a dead position; {} pushes beyond the solver's budget left out",
            pct(c.recall()),
            c.caught(),
            c.dead(),
            pct(c.precision()),
            c.caught(),
            c.called(),
            audit.played_dead,
            audit.unknown
        );
    }
    println!(
        "summary: {solved}/{} solved ({:.2}%) by the learned planner ({greedy:?} greedy{}, one attempt, {max_steps} steps); \
         pushes / solver's optimum on the solved: {:.3} (mean over {compared}); wall {:.2} s",
        levels.len(),
        100.0 * solved as f64 / levels.len().max(1) as f64,
        if averaged {
            ", outputs averaged over the 8 symmetries"
        } else {
            ""
        },
        if compared > 0 {
            ratio_sum / compared as f64
        } else {
            f64::NAN
        },
        wall.as_secs_f64()
    );
    Ok(())
}
