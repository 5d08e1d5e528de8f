//! `mujoban rollout`: episodes of the physical world under a simple policy, printing returns,
//! episode lengths and control steps per second, with or without egocentric pixels.

use super::args::{boxoban_dir, parse_time_limit};
use anyhow::{Context, Result, bail};
use mujoban_levels::Difficulty;
use mujoban_render::{PixelConfig, PixelVecEnv};
use mujoban_sim::{
    BatchEnv, EnvConfig, LevelSource, PhysicsConfig, RandomPolicy, TimeLimit, VecEnv, WalkerKind,
};
use std::path::PathBuf;
use std::time::Instant;

/// Policies `rollout` can run.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum Policy {
    /// Uniform random actions in [-1, 1], a fresh one every control step.
    Random,
    /// All-zero actions (the walker stays put): a physics baseline.
    Zero,
}

/// Arguments of `mujoban rollout`.
#[derive(clap::Args)]
pub struct Args {
    /// The policy.
    #[arg(long, value_enum, default_value = "random")]
    policy: Policy,
    /// Generated levels of this difficulty, 1-5 (ignored with --boxoban or --levels).
    #[arg(long, default_value = "1")]
    difficulty: Difficulty,
    /// Sample levels from a Boxoban directory (or file) instead of generating them; with no
    /// value, the directory named by MUJOBAN_BOXOBAN_DIR.
    #[arg(long, num_args = 0..=1)]
    boxoban: Option<Option<PathBuf>>,
    /// Sample levels from a level file instead of generating them.
    #[arg(long)]
    levels: Option<PathBuf>,
    /// Number of episodes to run.
    #[arg(long, default_value_t = 10)]
    episodes: usize,
    /// Environments stepped in parallel (a VecEnv on the rayon pool).
    #[arg(long, default_value_t = 1)]
    envs: usize,
    /// Seed of the VecEnv (slot i uses slot_seed(seed, i)) and of the policy.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Episode time limit, seconds of simulated time (default 45 s; 240 s with --eval).
    #[arg(long)]
    time_limit: Option<f64>,
    /// Use the evaluation time limit (240 s = 4800 steps).
    #[arg(long)]
    eval: bool,
    /// Render the egocentric 64x64 image of every slot after every step (the learned
    /// agent's observation), so the reported rate includes rendering.
    #[arg(long)]
    pixels: bool,
    /// Remove the grid pegs.
    #[arg(long)]
    no_pegs: bool,
    /// Use the jumping ball (3 actions) instead of the rolling ball.
    #[arg(long)]
    jumping: bool,
    /// Physics substep in seconds (default 1/60).
    #[arg(long)]
    substep: Option<f32>,
    /// Print one line per episode.
    #[arg(long)]
    verbose: bool,
}

/// Runs the subcommand.
pub fn run(args: Args) -> Result<()> {
    if args.episodes == 0 {
        bail!("--episodes must be at least 1");
    }
    let level = match (boxoban_dir(args.boxoban.clone())?, &args.levels) {
        (Some(dir), _) => LevelSource::Boxoban { dir },
        (None, Some(path)) => LevelSource::File { path: path.clone() },
        (None, None) => LevelSource::Generated {
            difficulty: args.difficulty,
        },
    };
    let mut physics = PhysicsConfig::default();
    if let Some(s) = args.substep {
        physics.substep = s;
    }
    let mut config = EnvConfig {
        walker: if args.jumping {
            WalkerKind::JumpingBall
        } else {
            WalkerKind::RollingBall
        },
        pegs: !args.no_pegs,
        level,
        physics,
        ..EnvConfig::default()
    };
    config.time_limit = match args.time_limit {
        Some(seconds) => parse_time_limit(seconds, &config)?,
        None if args.eval => TimeLimit::EVAL,
        None => TimeLimit::TRAIN,
    };
    let env = VecEnv::new(config, args.envs.max(1)).context("building the environments")?;
    if args.pixels {
        let env = PixelVecEnv::new(env, &PixelConfig::default()).context("opening the renderer")?;
        println!("adapter: {}", env.renderer().adapter());
        roll(env, &args, "egocentric 64x64 pixels")
    } else {
        roll(env, &args, "physics only")
    }
}

fn roll<E: BatchEnv>(mut env: E, args: &Args, what: &str) -> Result<()> {
    let (b, a) = (env.num_slots(), env.action_dim());
    let mut policy = RandomPolicy::new(args.seed, a, 1);
    let mut actions = vec![0.0f32; b * a];
    let mut returns = vec![0.0f64; b];
    let mut lengths = vec![0u32; b];
    let mut finished: Vec<(f64, u32, &'static str)> = Vec::with_capacity(args.episodes);
    let t0 = Instant::now();
    env.reset(args.seed).context("reset")?;
    let mut steps = 0u64;
    while finished.len() < args.episodes {
        match args.policy {
            Policy::Random => policy.fill(&mut actions),
            Policy::Zero => actions.fill(0.0),
        }
        let out = env.step(&actions).context("step")?;
        steps += b as u64;
        for i in 0..b {
            if out.is_first(i) {
                continue;
            }
            returns[i] += out.rewards[i] as f64;
            lengths[i] += 1;
            if out.is_last(i) && finished.len() < args.episodes {
                let how = if out.solved[i] == 1 {
                    "solved"
                } else if out.diverged[i] == 1 {
                    "diverged"
                } else {
                    "time limit"
                };
                if args.verbose {
                    println!(
                        "episode {:>5} (slot {i}): return {:>6.1}, length {:>5}, {how}",
                        finished.len(),
                        returns[i],
                        lengths[i]
                    );
                }
                finished.push((returns[i], lengths[i], how));
                returns[i] = 0.0;
                lengths[i] = 0;
            }
        }
    }
    let secs = t0.elapsed().as_secs_f64();
    let n = finished.len() as f64;
    let mean_return = finished.iter().map(|e| e.0).sum::<f64>() / n;
    let mean_length = finished.iter().map(|e| e.1 as f64).sum::<f64>() / n;
    let count = |k: &str| finished.iter().filter(|e| e.2 == k).count();
    println!(
        "{} episodes: mean return {mean_return:.3}, mean length {mean_length:.1} steps; {} solved, {} hit the time limit, {} diverged",
        finished.len(),
        count("solved"),
        count("time limit"),
        count("diverged")
    );
    let returns: Vec<String> = finished.iter().map(|e| format!("{:.0}", e.0)).collect();
    let lengths: Vec<String> = finished.iter().map(|e| e.1.to_string()).collect();
    println!("returns: {}", returns.join(" "));
    println!("lengths: {}", lengths.join(" "));
    println!(
        "{steps} control steps in {secs:.2} s: {:.0} control steps/s ({what}; {b} envs, {} rayon threads, level resets included)",
        steps as f64 / secs,
        rayon::current_num_threads()
    );
    Ok(())
}
