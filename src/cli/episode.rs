//! `mujoban episode`: one episode of an agent, recorded as a GIF of the first-person and
//! top-down views (and learned perception's current map, for agents with it) with the
//! instruction being executed.

use super::args::{AgentArgs, parse_time_limit};
use crate::cli::video::{GifWriter, abstract_map};
use anyhow::{Context, Result};
use mujoban_agent::Agent;
use mujoban_agent::eval::{EpisodeRecord, Observed, ObserverError, run_episodes_with_needs};
use mujoban_levels::{Action, Difficulty};
use mujoban_render::{Renderer, RendererConfig, View};
use mujoban_sim::{EnvConfig, LevelSource, Scene, TimeLimit, VecEnv};
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Arguments of `mujoban episode`.
#[derive(clap::Args)]
pub struct Args {
    #[command(flatten)]
    agent: AgentArgs,
    /// Difficulty 1-5 (or easy / medium / hard).
    #[arg(long, default_value = "4")]
    difficulty: Difficulty,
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
    #[arg(long, default_value = "240")]
    time_limit: f64,
}

/// What happened in a recorded episode.
pub struct Summary {
    /// The episode's record (as in an evaluation).
    pub record: EpisodeRecord,
    /// Frames written.
    pub frames: u32,
    /// The level's text.
    pub level: String,
}

/// Runs the subcommand.
pub fn run(args: Args) -> Result<()> {
    let agent = args.agent.build()?;
    let limit = parse_time_limit(args.time_limit, &EnvConfig::default())?;
    let t0 = Instant::now();
    let s = record(
        agent,
        args.difficulty,
        args.seed,
        &args.out,
        args.size,
        args.every,
        limit,
    )?;
    print_summary(&s, &args.out, t0.elapsed().as_secs_f64());
    Ok(())
}

/// Prints a recorded episode's summary.
pub fn print_summary(s: &Summary, out: &Path, seconds: f64) {
    let r = &s.record;
    println!("{}\n", s.level);
    println!(
        "{}: return {:.1} in {} steps ({:.1} s simulated); instructions issued {}, completed {} ({} prematurely), timed out {}",
        if r.solved { "solved" } else { "not solved" },
        r.reward,
        r.steps,
        r.steps as f64 * mujoban_sim::CONTROL_DT as f64,
        r.instructions[0],
        r.instructions[1],
        r.instructions[3],
        r.instructions[2]
    );
    println!("wrote {} ({} frames) in {seconds:.1} s", out.display(), s.frames);
}

/// Records one episode of `agent` on a generated level into a GIF at `out`.
pub fn record(
    mut agent: Box<dyn Agent>,
    difficulty: Difficulty,
    seed: u64,
    out: &Path,
    size: u32,
    every: u32,
    time_limit: TimeLimit,
) -> Result<Summary> {
    let env = VecEnv::new(
        EnvConfig {
            level: LevelSource::Generated { difficulty },
            time_limit,
            ..EnvConfig::default()
        },
        1,
    )?;
    let mut renderer =
        Renderer::new(RendererConfig::with_size(size, size)).context("starting the renderer")?;
    let panels = if agent.belief(0).is_some() { 3 } else { 2 };
    let mut gif = GifWriter::create(out, size as usize, panels, (every * 5) as u16)?;
    let mut scene: Option<Scene> = None;
    let mut level = String::new();
    let mut frames = 0u32;
    let mut observer = |o: &Observed<'_>| -> Result<(), ObserverError> {
        let env = &o.envs[0];
        if level.is_empty() {
            level = env.level().map(|l| l.to_string()).unwrap_or_default();
        }
        let steps = o.steps[0];
        let last = o.batch.is_last(0);
        if !last && !steps.is_multiple_of(every.max(1)) {
            return Ok(());
        }
        let label = if last {
            if o.batch.solved[0] != 0 { "DONE" } else { "END" }
        } else {
            match Action::from_index(o.instructions.outputs().instruction[0] as usize) {
                Some(Action::North) => "N",
                Some(Action::East) => "E",
                Some(Action::South) => "S",
                Some(Action::West) => "W",
                Some(Action::Stay) => "STAY",
                None => "",
            }
        };
        match &mut scene {
            Some(s) => env.fill_scene(s)?,
            None => scene = Some(env.scene()?),
        }
        let scene = scene.as_ref().expect("set above");
        let ego = renderer.render_image(View::egocentric(scene))?;
        let top = renderer.render_image(View::top_down(scene))?;
        let caption = format!(
            "{label:<5}T {:.1}S  R {:+.0}",
            steps as f32 * mujoban_sim::CONTROL_DT,
            o.returns[0]
        );
        if panels == 3 {
            let map = abstract_map(o.agent.belief(0).unwrap_or(&[]), size as usize);
            gif.push(&[&ego.pixels, &top.pixels, &map], &caption)?;
        } else {
            gif.push(&[&ego.pixels, &top.pixels], &caption)?;
        }
        frames += 1;
        Ok(())
    };
    // Agents that read pixels (learned controller, perception) get them from the pixel layer.
    let records = run_episodes_with_needs(
        env,
        agent.as_mut(),
        &[seed],
        Some(difficulty),
        &|| {},
        Some(&mut observer),
    )?;
    let record = records.into_iter().next().context("the episode ran")?;
    Ok(Summary {
        record,
        frames,
        level,
    })
}
