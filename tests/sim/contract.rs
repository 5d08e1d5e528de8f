//! The environment contract: dm_env step types, reward and discount, typed errors,
//! observations that agree with the physical state, scenes, and divergence handling.

use super::common::*;
use mujoban_sim::{
    ABSTRACT_LEN, Env, EnvConfig, Error, LevelSource, Material, PhysicsConfig, StepType, WalkerKind,
};

#[test]
fn reset_is_first_and_the_time_limit_truncates_with_discount_one() {
    let mut config = scenario(OPEN, true, 0.0);
    config.time_limit = mujoban_sim::TimeLimit::from_steps(5).unwrap();
    let mut env = Env::new(config).unwrap();
    let first = env.reset(1).unwrap();
    assert_eq!(
        (first.step_type, first.reward, first.discount),
        (StepType::First, 0.0, 1.0)
    );
    for i in 1..=5 {
        let ts = env.step(&[0.3, -0.2]).unwrap();
        assert_eq!(ts.discount, 1.0);
        assert_eq!(ts.reward, 0.0);
        if i < 5 {
            assert_eq!(ts.step_type, StepType::Mid);
        } else {
            assert_eq!(ts.step_type, StepType::Last);
            assert!(ts.truncated && !ts.solved && !ts.diverged);
        }
    }
    let next = env.step(&[0.0, 0.0]).unwrap();
    assert_eq!(
        (next.step_type, next.reward, next.discount),
        (StepType::First, 0.0, 1.0)
    );
    assert_eq!(env.episode_steps(), 0);
}

#[test]
fn a_solve_terminates_with_discount_zero_and_the_bonus() {
    let run = rollout(scenario(PUSH, true, 0.0), 80, |_| [-0.6, 0.0]);
    let last = run.last().unwrap();
    assert_eq!(
        (last.step_type, last.reward, last.discount),
        (StepType::Last, 11.0, 0.0)
    );
    assert!(last.solved && !last.truncated);
}

#[test]
fn invalid_actions_and_configs_are_typed_errors() {
    let mut env = Env::new(scenario(OPEN, true, 0.0)).unwrap();
    assert!(matches!(env.step(&[0.0, 0.0]), Err(Error::NotReset)));
    env.reset(0).unwrap();
    assert!(matches!(
        env.step(&[0.0]),
        Err(Error::ActionLength { expected: 2, got: 1 })
    ));
    assert!(matches!(
        env.step(&[0.0, f32::NAN]),
        Err(Error::ActionNotFinite { index: 1, .. })
    ));
    assert!(matches!(
        env.step(&[f32::INFINITY, 0.0]),
        Err(Error::ActionNotFinite { index: 0, .. })
    ));
    // The episode goes on after a rejected action.
    assert_eq!(env.step(&[5.0, -5.0]).unwrap().step_type, StepType::Mid);
    let bad = EnvConfig {
        physics: PhysicsConfig {
            substep: 0.0,
            ..PhysicsConfig::default()
        },
        ..EnvConfig::default()
    };
    assert!(matches!(Env::new(bad), Err(Error::InvalidConfig { .. })));
    // Before the first reset every accessor is an error or `None`, never a panic.
    let fresh = Env::new(EnvConfig::default()).unwrap();
    assert!(matches!(fresh.scene(), Err(Error::NotReset)));
    let mut obs = mujoban_sim::Observation::empty(0);
    assert!(matches!(fresh.observe(&mut obs), Err(Error::NotReset)));
    assert!(fresh.level().is_none() && fresh.world().is_none());
    let bad = EnvConfig {
        level: LevelSource::Inline {
            text: "#####\n#@$ #\n#####\n".into(),
        },
        ..EnvConfig::default()
    };
    assert!(Env::new(bad).is_err());
    let missing = EnvConfig {
        level: LevelSource::File {
            path: "/nonexistent/levels.txt".into(),
        },
        ..EnvConfig::default()
    };
    assert!(Env::new(missing).is_err());
}

fn cell(abs: &[u8], r: usize, c: usize, ch: usize) -> u8 {
    abs[(r * 10 + c) * 4 + ch]
}

#[test]
fn abstract_state_matches_the_level_and_the_physical_state() {
    let mut env = Env::new(scenario(PUSH, true, 0.0)).unwrap();
    let ts = env.reset(0).unwrap();
    let abs = &ts.observation.abstract_state;
    assert_eq!(abs.len(), ABSTRACT_LEN);
    let rows: Vec<&str> = PUSH.lines().collect();
    for (r, row) in rows.iter().enumerate() {
        for (c, ch) in row.chars().enumerate() {
            assert_eq!(cell(abs, r, c, 0), (ch == '#') as u8, "wall at {r},{c}");
            assert_eq!(cell(abs, r, c, 1), (ch == '.') as u8, "target at {r},{c}");
            assert_eq!(cell(abs, r, c, 2), (ch == '@') as u8, "player at {r},{c}");
            assert_eq!(cell(abs, r, c, 3), (ch == '$') as u8, "box at {r},{c}");
        }
    }
    let mut last = ts;
    for _ in 0..80 {
        last = env.step(&[-0.6, 0.0]).unwrap();
        let o = &last.observation;
        let (x, y) = (o.pose[0], o.pose[1]);
        let (pr, pc) = ((4.5 - y).round() as usize, (4.5 + x).round() as usize);
        let b = o.box_poses[0];
        let (br, bc) = ((4.5 - b[1]).round() as usize, (4.5 + b[0]).round() as usize);
        assert_eq!(
            cell(&o.abstract_state, br, bc, 3),
            1,
            "box channel at the rounded box"
        );
        let players: Vec<usize> = (0..100).filter(|i| o.abstract_state[i * 4 + 2] == 1).collect();
        assert_eq!(players.len(), 1);
        if (pr, pc) != (br, bc) {
            assert_eq!(players[0], pr * 10 + pc, "player channel at the rounded walker");
        }
        if last.step_type == StepType::Last {
            break;
        }
    }
    assert!(last.solved);
    assert_eq!(
        cell(&last.observation.abstract_state, 4, 6, 3),
        1,
        "box on the target cell"
    );
}

#[test]
fn proprio_reads_gravity_at_rest_and_velocity_in_the_head_frame() {
    let run = rollout(scenario(OPEN, false, 1.0), 40, |i| {
        if i < 10 { [-1.0, 0.0] } else { [0.0, 0.0] }
    });
    let moving = &run[9].observation;
    assert!(
        moving.proprio[0] > 1.0 && moving.proprio[1].abs() < 0.05,
        "velocimeter {:?}",
        moving.proprio
    );
    let v = moving.walker_velocity;
    let speed = (v[0] * v[0] + v[1] * v[1]).sqrt();
    assert!((speed - moving.proprio[0]).abs() < 1e-3);
    assert!((v[1].atan2(v[0]) - 1.0).abs() < 0.01, "moves along its heading");
    let rest = rollout(scenario(OPEN, false, 0.0), 10, |_| [0.0, 0.0]);
    let a = rest.last().unwrap().observation.proprio;
    println!("accelerometer at rest {:?}", &a[6..]);
    assert!((a[8] - 9.81).abs() < 0.05 && a[6].abs() < 0.05);
}

#[test]
fn scene_colours_follow_the_pads_and_cameras_follow_world_section_8() {
    let mut env = Env::new(scenario(PUSH, true, 0.0)).unwrap();
    env.reset(0).unwrap();
    let scene = env.scene().unwrap();
    let count = |m: Material| scene.dynamic_shapes.iter().filter(|s| s.material == m).count();
    assert_eq!((count(Material::Box), count(Material::Pad)), (1, 1));
    assert_eq!(
        scene
            .static_shapes
            .iter()
            .filter(|s| s.material == Material::Peg)
            .count(),
        81
    );
    let ego = scene.egocentric;
    assert!(
        (ego.position.z - 0.85).abs() < 0.01,
        "camera height {}",
        ego.position.z
    );
    assert!((ego.position.x - (-3.5 + 0.15)).abs() < 0.01);
    assert!((ego.forward.z.asin().to_degrees() + 5.71).abs() < 0.01);
    assert!((ego.fovy.to_degrees() - 80.0).abs() < 1e-3);
    assert!((scene.top_down.fovy.to_degrees() - 6.296).abs() < 1e-3);
    assert!(scene.appearance.wall < 8 && scene.appearance.floor < 6);
    let mut scene2 = scene.clone();
    let version = scene2.static_version;
    for _ in 0..80 {
        if env.step(&[-0.6, 0.0]).unwrap().step_type == StepType::Last {
            break;
        }
    }
    env.fill_scene(&mut scene2).unwrap();
    assert_eq!(scene2.static_version, version);
    let count = |m: Material| scene2.dynamic_shapes.iter().filter(|s| s.material == m).count();
    assert_eq!((count(Material::BoxOnPad), count(Material::PadActive)), (1, 1));
}

#[test]
fn divergence_ends_the_episode_with_a_flag_and_never_poisons_the_next() {
    let mut env = Env::new(scenario(PUSH, true, 0.0)).unwrap();
    env.reset(3).unwrap();
    env.step(&[-1.0, 0.0]).unwrap();
    let world = env.world_mut().unwrap();
    let ball = world.walker().bodies()[0];
    world.physics.bodies[ball].set_linvel(mujoban_sim::glam::Vec3::new(f32::NAN, 0.0, 0.0), true);
    let ts = env.step(&[-1.0, 0.0]).unwrap();
    assert_eq!(ts.step_type, StepType::Last);
    assert!(ts.diverged && !ts.solved && !ts.truncated);
    assert_eq!((ts.reward, ts.discount), (0.0, 0.0));
    assert!(
        ts.observation
            .proprio
            .iter()
            .chain(&ts.observation.pose)
            .all(|x| x.is_finite())
    );
    let first = env.step(&[0.0, 0.0]).unwrap();
    assert_eq!(first.step_type, StepType::First);
    // The next episode behaves like a fresh environment with the same seed.
    let seed = env.episode_seed().unwrap();
    let mut fresh = Env::new(scenario(PUSH, true, 0.0)).unwrap();
    fresh.reset(seed).unwrap();
    for _ in 0..20 {
        let a = env.step(&[-0.6, 0.1]).unwrap();
        let b = fresh.step(&[-0.6, 0.1]).unwrap();
        assert_eq!(a, b);
        assert!(!a.diverged);
    }
    // A body pushed out of the arena counts too.
    let world = env.world_mut().unwrap();
    let ball = world.walker().bodies()[0];
    world.physics.bodies[ball].set_translation(mujoban_sim::glam::Vec3::new(0.0, 0.0, -3.0), true);
    let ts = env.step(&[0.0, 0.0]).unwrap();
    assert!(ts.diverged && ts.step_type == StepType::Last);
}

#[test]
fn jumping_ball_takes_three_actions_and_hops() {
    let config = EnvConfig {
        walker: WalkerKind::JumpingBall,
        ..scenario(OPEN, true, 0.0)
    };
    let mut env = Env::new(config).unwrap();
    env.reset(0).unwrap();
    assert!(matches!(
        env.step(&[0.0, 0.0]),
        Err(Error::ActionLength { expected: 3, got: 2 })
    ));
    let mut top = 0.0f32;
    for _ in 0..30 {
        env.step(&[0.0, 0.0, 1.0]).unwrap();
        let z = env
            .world()
            .unwrap()
            .walker()
            .state(&env.world().unwrap().physics)
            .position
            .z;
        top = top.max(z - 0.2);
    }
    println!("jumping ball hop: {top:.2} m (original about 0.84 m)");
    assert!(top > 0.3, "the kick should lift the ball, got {top}");
}
