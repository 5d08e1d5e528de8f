//! `mujoban render`: the egocentric and top-down images of an episode's start state (and of
//! the steps of a random policy) as PNG files.

use std::path::{Path, PathBuf};

use anyhow::Context;
use mujoban_levels::Difficulty;
use mujoban_render::{Image, PixelConfig, PixelEnv, RendererConfig};
use mujoban_sim::{Env, EnvConfig, LevelSource, RandomPolicy, StepType};

/// Arguments of `mujoban render`.
#[derive(clap::Args)]
pub struct Args {
    /// Difficulty of the generated level, 1 (5x5, 1 box) to 5 (10x10, 4 boxes).
    #[arg(long, default_value = "5")]
    difficulty: Difficulty,
    /// Episode seed: picks the level, the spawn heading and the wall and floor looks.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Folder for the PNG files (created if missing).
    #[arg(long)]
    out: PathBuf,
    /// Control steps of a uniformly random policy to render after the start state, written
    /// as ego_0001.png, top_0001.png, ...
    #[arg(long, default_value_t = 0)]
    steps: u32,
    /// Side of the egocentric image, pixels.
    #[arg(long, default_value_t = 64)]
    ego_size: u32,
    /// Side of the top-down image, pixels (the original renders 128).
    #[arg(long, default_value_t = 128)]
    top_size: u32,
    /// Samples per pixel, 1 or 4 (anti-aliasing).
    #[arg(long, default_value_t = 1)]
    msaa: u32,
    /// A level file in Sokoban text format to use instead of a generated level.
    #[arg(long)]
    level: Option<PathBuf>,
}

/// Runs the subcommand.
pub fn run(args: Args) -> anyhow::Result<()> {
    let level = match &args.level {
        Some(path) => LevelSource::File { path: path.clone() },
        None => LevelSource::Generated {
            difficulty: args.difficulty,
        },
    };
    let env = Env::new(EnvConfig {
        level,
        ..EnvConfig::default()
    })
    .context("creating the environment")?;
    let renderer = |size| RendererConfig {
        msaa_samples: args.msaa,
        ..RendererConfig::with_size(size, size)
    };
    let config = PixelConfig {
        egocentric: renderer(args.ego_size),
        top_down: Some(renderer(args.top_size)),
    };
    let mut env = PixelEnv::new(env, &config).context("opening the renderer")?;
    std::fs::create_dir_all(&args.out).with_context(|| format!("creating {}", args.out.display()))?;
    env.reset(args.seed).context("resetting the environment")?;
    println!("adapter: {}", env.renderer().adapter());
    if let Some(level) = env.env().level() {
        println!("level (seed {}):\n{level}", args.seed);
    }
    if let Some(scene) = env.scene() {
        println!(
            "appearance: wall look {}, floor look {}",
            scene.appearance.wall, scene.appearance.floor
        );
    }
    write_pair(&env, &args, &args.out, "")?;
    let mut policy = RandomPolicy::new(args.seed, env.env().action_dim(), 1);
    for step in 1..=args.steps {
        let t = env.step(policy.act()).context("stepping the environment")?;
        write_pair(&env, &args, &args.out, &format!("_{step:04}"))?;
        if t.step_type == StepType::Last {
            println!("episode ended at step {step}");
            break;
        }
    }
    println!(
        "wrote ego{{,_NNNN}}.png ({0}x{0}) and top{{,_NNNN}}.png ({1}x{1}) to {2}",
        args.ego_size,
        args.top_size,
        args.out.display()
    );
    Ok(())
}

fn write_pair(env: &PixelEnv, args: &Args, out: &Path, suffix: &str) -> anyhow::Result<()> {
    let ego = Image {
        width: args.ego_size,
        height: args.ego_size,
        pixels: env.egocentric().to_vec(),
    };
    ego.save_png(&out.join(format!("ego{suffix}.png")))?;
    if let Some(top) = env.top_down() {
        let top = Image {
            width: args.top_size,
            height: args.top_size,
            pixels: top.to_vec(),
        };
        top.save_png(&out.join(format!("top{suffix}.png")))?;
    }
    Ok(())
}
