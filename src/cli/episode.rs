//! `mujoban episode`: one episode of an agent, recorded as a GIF of the first-person and
//! top-down views with the instruction being executed.

use crate::cli::eval::make_agent;
use crate::cli::video::GifWriter;
use anyhow::{Context, Result};
use mujoban_agent::Agent;
use mujoban_render::{Renderer, RendererConfig, View};
use mujoban_sim::instruction::Instruction;
use mujoban_sim::{EnvConfig, LevelSource, StepType, env::Env};
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Arguments of `mujoban episode`.
#[derive(clap::Args)]
pub struct Args {
    /// The agent: `classical`.
    #[arg(long, default_value = "classical")]
    agent: String,
    /// Difficulty 1-5.
    #[arg(long, default_value_t = 4)]
    difficulty: u8,
    /// Episode seed.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// The GIF to write.
    #[arg(long, default_value = "out/episode.gif")]
    out: PathBuf,
    /// Side of each view in the video, pixels.
    #[arg(long, default_value_t = 160)]
    size: u32,
    /// Record every n-th control step (2 gives 10 frames per simulated second).
    #[arg(long, default_value_t = 2)]
    every: u32,
    /// Episode time limit, seconds of simulated time.
    #[arg(long, default_value_t = 240.0)]
    time_limit: f64,
}

/// What happened in a recorded episode.
pub struct Summary {
    /// Solved within the limit.
    pub solved: bool,
    /// Sum of rewards.
    pub reward: f32,
    /// Control steps.
    pub steps: u32,
    /// Frames written.
    pub frames: u32,
    /// The agent's counters.
    pub stats: mujoban_agent::AgentStats,
    /// The level's text.
    pub level: String,
}

/// Runs the subcommand.
pub fn run(args: Args) -> Result<()> {
    let agent = make_agent(&args.agent)?;
    let t0 = Instant::now();
    let s = record(
        agent,
        args.difficulty,
        args.seed,
        &args.out,
        args.size,
        args.every,
        args.time_limit,
    )?;
    print_summary(&s, &args.out, t0.elapsed().as_secs_f64());
    Ok(())
}

/// Prints a recorded episode's summary.
pub fn print_summary(s: &Summary, out: &Path, seconds: f64) {
    println!("{}\n", s.level);
    println!(
        "{}: return {:.1} in {} steps ({:.1} s simulated); instructions issued {}, completed {}, timed out {}",
        if s.solved { "solved" } else { "not solved" },
        s.reward,
        s.steps,
        s.steps as f64 * mujoban_sim::CONTROL_DT as f64,
        s.stats.issued,
        s.stats.completed,
        s.stats.timed_out
    );
    println!("wrote {} ({} frames) in {seconds:.1} s", out.display(), s.frames);
}

/// Records one episode of `agent` on a generated level into a GIF at `out`.
pub fn record(
    mut agent: Box<dyn Agent>,
    difficulty: u8,
    seed: u64,
    out: &Path,
    size: u32,
    every: u32,
    time_limit: f64,
) -> Result<Summary> {
    let mut env = Env::new(EnvConfig {
        level: LevelSource::Generated { difficulty },
        time_limit: (time_limit / mujoban_sim::CONTROL_DT as f64).round() as u32,
        ..EnvConfig::default()
    })?;
    let mut renderer =
        Renderer::new(RendererConfig::with_size(size, size)).context("starting the renderer")?;
    let mut gif = GifWriter::create(out, size as usize, (every * 5) as u16)?;
    let mut ts = env.reset(seed)?;
    let level = env.level().map(|l| l.to_string()).unwrap_or_default();
    agent.reset(&ts);
    let mut action = vec![0.0; env.action_dim()];
    let mut scene = env.scene();
    let (mut reward, mut steps, mut frames) = (0.0f32, 0u32, 0u32);
    let mut frame = |env: &Env, label: &str, steps: u32, reward: f32| -> Result<()> {
        env.fill_scene(&mut scene);
        let ego = renderer.render_image(View::egocentric(&scene))?;
        let top = renderer.render_image(View::top_down(&scene))?;
        let caption = format!(
            "{label:<5}T {:.1}S  R {reward:+.0}",
            steps as f32 * mujoban_sim::CONTROL_DT
        );
        gif.push(&ego.pixels, &top.pixels, &caption)?;
        frames += 1;
        Ok(())
    };
    loop {
        agent.act(&ts, &mut action);
        if steps.is_multiple_of(every.max(1)) {
            let label = match agent.instruction() {
                Some(Instruction::North) => "N",
                Some(Instruction::East) => "E",
                Some(Instruction::South) => "S",
                Some(Instruction::West) => "W",
                Some(Instruction::Stay) => "STAY",
                None => "",
            };
            frame(&env, label, steps, reward)?;
        }
        let next = env.step(&action)?;
        reward += next.reward;
        steps += 1;
        if next.step_type == StepType::Last {
            // The final state, before the environment moves on to the next episode.
            ts = next;
            break;
        }
        ts = next;
    }
    let label = if ts.solved { "DONE" } else { "END" };
    frame(&env, label, steps, reward)?;
    Ok(Summary {
        solved: ts.solved,
        reward,
        steps,
        frames,
        stats: agent.stats(),
        level,
    })
}
