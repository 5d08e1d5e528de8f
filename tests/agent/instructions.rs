//! Each instruction, issued from a fixed pose at a cell centre, completes within the 120-step
//! instruction limit under the scripted controller: moves in all four directions from several
//! headings, a stay, a move into a wall (infeasible: stay), and a push in each direction.

use mujoban_agent::{Controller, ScriptedController};
use mujoban_sim::instruction::{
    Goal, INSTRUCTION_TIME_LIMIT, Instruction, InstructionConfig, InstructionEnd, InstructionEnv,
};
use mujoban_sim::{EnvConfig, LevelSource, VecEnv};

/// A 10x10 room: the player in the middle, one box and its target out of the way.
const OPEN: &str = "##########\n#       .#\n#        #\n#        #\n#   @    #\n#        #\n#        #\n#        #\n#$       #\n##########";

fn env(level: &str, yaw: f32) -> InstructionEnv<VecEnv> {
    let vec = VecEnv::new(
        EnvConfig {
            level: LevelSource::Inline {
                text: level.to_string(),
            },
            spawn_yaw: Some(yaw),
            ..EnvConfig::default()
        },
        1,
    )
    .unwrap();
    let mut env = InstructionEnv::new(
        vec,
        InstructionConfig {
            record_transitions: true,
            ..InstructionConfig::default()
        },
    );
    env.reset_with_seeds(&[1]).unwrap();
    env
}

/// What executing one instruction did.
struct Executed {
    goal: Goal,
    completed: bool,
    steps: u32,
    box0: [f32; 3],
}

/// Issues `instruction` in slot 0 and runs the scripted controller until the layer ends it.
fn execute(env: &mut InstructionEnv<VecEnv>, instruction: Instruction) -> Executed {
    let mut c = ScriptedController::default();
    let (batch, instructions) = env.parts();
    instructions.issue(0, instruction, &batch.slot(0));
    let goal = *instructions.goal(0).unwrap();
    c.begin(&goal, &batch.slot(0));
    let mut action = [0.0f32; 2];
    loop {
        c.act(&goal, &env.batch().slot(0), &mut action);
        let (_, out) = env.step(&action).unwrap();
        if out.ended[0] == 1 {
            break;
        }
    }
    let t = env
        .instructions_mut()
        .drain_transitions()
        .next()
        .expect("a transition per instruction");
    assert_eq!(t.instruction, instruction);
    Executed {
        goal,
        completed: t.end == InstructionEnd::Completed,
        steps: t.steps,
        box0: env.batch().slot(0).box_poses[0],
    }
}

fn run(level: &str, yaw: f32, instruction: Instruction) -> (bool, u32) {
    let mut env = env(level, yaw);
    let r = execute(&mut env, instruction);
    (r.completed, r.steps)
}

#[test]
fn moves_and_stay_complete_from_any_heading() {
    for yaw in [0.0, 1.3, 2.7, -2.0] {
        for instruction in Instruction::ALL {
            let (done, steps) = run(OPEN, yaw, instruction);
            println!(
                "{instruction:?} from yaw {yaw}: completed {done} in {steps} steps (limit {INSTRUCTION_TIME_LIMIT})"
            );
            assert!(
                done,
                "{instruction:?} from yaw {yaw} did not complete in {steps} steps"
            );
        }
    }
}

#[test]
fn a_move_into_a_wall_completes_by_staying() {
    let level = "##########\n#       .#\n#        #\n#   #    #\n#   @    #\n#        #\n#        #\n#        #\n#$       #\n##########";
    let (done, steps) = run(level, 0.5, Instruction::North);
    assert!(
        done && steps <= 5,
        "infeasible move: completed {done} after {steps} steps"
    );
}

#[test]
fn pushes_complete_in_every_direction() {
    // Player at (4, 4); the box on the neighbouring cell of each direction, targets elsewhere.
    let cases = [
        (Instruction::North, (3, 4)),
        (Instruction::East, (4, 5)),
        (Instruction::South, (5, 4)),
        (Instruction::West, (4, 3)),
    ];
    for (instruction, (r, c)) in cases {
        let mut rows: Vec<Vec<char>> = OPEN.lines().map(|l| l.chars().collect()).collect();
        rows[8][1] = ' ';
        rows[r][c] = '$';
        let level: String = rows
            .iter()
            .map(|r| r.iter().collect::<String>())
            .collect::<Vec<_>>()
            .join("\n");
        for yaw in [0.0, 2.0] {
            let (done, steps) = run(&level, yaw, instruction);
            println!("push {instruction:?} from yaw {yaw}: completed {done} in {steps} steps");
            assert!(
                done,
                "push {instruction:?} from yaw {yaw} did not complete in {steps} steps\n{level}"
            );
        }
    }
}

/// Boxes a few centimetres off their cell centre (along and across the push) are still pushed
/// onto the next cell's centre, never further off the grid line than they started, and within
/// 0.035 m of it (the pegs leave 0.05 m of slack), so the next push across a cell edge does
/// not jam. (Measured: a 0.03 m offset ends at 0.012 or 0.028 m depending on its side; the
/// ball can only drag a box sideways through friction.)
#[test]
fn pushes_recentre_boxes_that_start_off_centre() {
    let mut rows: Vec<Vec<char>> = OPEN.lines().map(|l| l.chars().collect()).collect();
    rows[8][1] = ' ';
    rows[4][5] = '$';
    let level: String = rows
        .iter()
        .map(|r| r.iter().collect::<String>())
        .collect::<Vec<_>>()
        .join("\n");
    for (dx, dy) in [(0.0, 0.03), (0.0, -0.03), (0.04, 0.02), (-0.04, -0.02)] {
        let mut vec = VecEnv::new(
            EnvConfig {
                level: LevelSource::Inline { text: level.clone() },
                spawn_yaw: Some(0.3),
                ..EnvConfig::default()
            },
            1,
        )
        .unwrap();
        vec.reset_with_seeds(&[1]).unwrap();
        let world = vec.envs_mut()[0].world_mut().unwrap();
        let handle = world.box_bodies()[0];
        let body = &mut world.physics.bodies[handle];
        let p = body.translation();
        body.set_translation(mujoban_sim::glam::Vec3::new(p.x + dx, p.y + dy, p.z), true);
        // Let the world settle one step with no action, then issue the push.
        vec.step(&[0.0, 0.0]).unwrap();
        let mut env = InstructionEnv::new(
            vec,
            InstructionConfig {
                record_transitions: true,
                ..InstructionConfig::default()
            },
        );
        let r = execute(&mut env, Instruction::East);
        let b = r.box0;
        let push = r.goal.push.expect("a push");
        println!(
            "box offset ({dx}, {dy}): completed {} in {} steps, box at ({:.3}, {:.3}), destination ({}, {})",
            r.completed, r.steps, b[0], b[1], push.to.x, push.to.y
        );
        assert!(r.completed, "offset ({dx}, {dy}) push did not complete");
        let off = (b[1] - push.to.y).abs();
        assert!(
            off <= 0.035 && off <= dy.abs() + 0.002,
            "box left {off:.3} m off the grid line (started {dy})"
        );
    }
}
