//! How the learned controller executes each move from every spawn heading: one instruction
//! from the centre of an open room, for 24 headings, ended by the privileged completion test
//! or the 120-step limit. Prints completed / steps per heading, measured from the move's
//! direction. A debugging aid for controller work (dead zones of a cloned policy).
//!
//! `cargo run --release -p mujoban-agent --example probe_headings -- [MODEL_DIR]`
//! (default `models/controller`).

use mujoban_agent::Controller;
use mujoban_agent::learned_controller::LearnedController;
use mujoban_levels::Action;
use mujoban_render::{PixelConfig, PixelVecEnv};
use mujoban_sim::instruction::{InstructionConfig, InstructionEnd, InstructionEnv};
use mujoban_sim::{EnvConfig, LevelSource, VecEnv};

/// A 10x10 room: the player in the middle, one box and its target out of the way.
const OPEN: &str = "##########\n#       .#\n#        #\n#        #\n#   @    #\n#        #\n#        #\n#        #\n#$       #\n##########";

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let dir = std::env::args()
        .nth(1)
        .unwrap_or_else(|| "models/controller".into());
    let controller = LearnedController::load(std::path::Path::new(&dir))?;
    let moves = [Action::North, Action::East, Action::South, Action::West];
    println!("relative heading (deg): completed steps for N E S W");
    let mut stuck = 0;
    for k in 0..24 {
        let relative = k as f32 * 15.0;
        let mut row = format!("{relative:6.0}:");
        for m in moves {
            let (dr, dc) = m.direction().expect("a move").delta();
            // Yaw 0 faces world +x (east); north is world +y (row - 1).
            let move_yaw = (-(dr as f32)).atan2(dc as f32);
            let yaw = move_yaw + relative.to_radians();
            let vec = VecEnv::new(
                EnvConfig {
                    level: LevelSource::Inline { text: OPEN.into() },
                    spawn_yaw: Some(yaw),
                    ..EnvConfig::default()
                },
                1,
            )?;
            let pixels = PixelVecEnv::new(vec, &PixelConfig::default())?;
            let mut env = InstructionEnv::new(
                pixels,
                InstructionConfig {
                    record_transitions: true,
                    ..InstructionConfig::default()
                },
            );
            env.reset_with_seeds(&[1])?;
            let mut c = controller.clone();
            let (batch, instructions) = env.parts();
            instructions.issue(0, m, &batch.slot(0));
            let goal = *instructions.goal(0).expect("issued");
            c.begin(&goal, &env.batch().slot(0));
            let mut action = [0.0f32; 2];
            loop {
                c.act(&goal, &env.batch().slot(0), &mut action);
                let (_, out) = env.step(&action)?;
                if out.ended[0] == 1 {
                    break;
                }
            }
            let t = env
                .instructions_mut()
                .drain_transitions()
                .next()
                .expect("one transition");
            let done = t.end == InstructionEnd::Completed;
            stuck += (!done) as u32;
            row += &format!("  {} {:3}", if done { "ok" } else { "--" }, t.steps);
        }
        println!("{row}");
    }
    println!("{stuck} of 96 timed out");
    Ok(())
}
