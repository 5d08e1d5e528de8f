//! The batched environment: buffer shapes, auto-reset semantics and typed errors.

use super::common::*;
use mujoban_sim::{ABSTRACT_LEN, Error, MAX_BOXES, PROPRIO_LEN, StepType, VecEnv};

#[test]
fn buffers_have_struct_of_arrays_shapes() {
    let mut env = VecEnv::new(scenario(PUSH, true, 0.0), 3).unwrap();
    let b = env.reset(0).unwrap();
    assert_eq!(b.rewards.len(), 3);
    assert_eq!(b.pose.len(), 9);
    assert_eq!(b.proprio.len(), 3 * PROPRIO_LEN);
    assert_eq!(b.abstract_state.len(), 3 * ABSTRACT_LEN);
    assert_eq!(b.box_poses.len(), 3 * MAX_BOXES * 3);
    assert_eq!(b.num_boxes, vec![1, 1, 1]);
    assert!(b.step_types.iter().all(|&s| s == StepType::First as u8));
    assert!(matches!(
        env.step(&[0.0; 5]),
        Err(Error::BatchShape {
            expected: 6,
            got: 5,
            ..
        })
    ));
    assert!(matches!(
        env.step(&[0.0, 0.0, f32::NAN, 0.0, 0.0, 0.0]),
        Err(Error::ActionNotFinite { .. })
    ));
}

#[test]
fn slots_auto_reset_on_the_step_after_last() {
    let mut config = scenario(PUSH, true, 0.0);
    config.time_limit = mujoban_sim::TimeLimit::from_steps(4).unwrap();
    let mut env = VecEnv::new(config, 2).unwrap();
    env.reset(7).unwrap();
    let mut types = Vec::new();
    for _ in 0..10 {
        let b = env.step(&[-0.5, 0.0, 0.5, 0.2]).unwrap();
        types.push(b.step_types[0]);
        if b.step_types[0] == StepType::Last as u8 {
            assert_eq!(b.truncated[0], 1);
            assert_eq!(b.discounts[0], 1.0);
        }
        if b.step_types[0] == StepType::First as u8 {
            assert_eq!((b.rewards[0], b.discounts[0]), (0.0, 1.0));
            assert!((b.pose[0] + 3.5).abs() < 1e-4, "a first step is at the spawn");
        }
    }
    assert_eq!(types, vec![1, 1, 1, 2, 0, 1, 1, 1, 2, 0]);
}

#[test]
fn solving_slots_report_the_bonus_and_discount_zero() {
    let mut env = VecEnv::new(scenario(PUSH, true, 0.0), 2).unwrap();
    env.reset(0).unwrap();
    let mut solved_at = None;
    for i in 0..80 {
        // Slot 0 pushes; slot 1 idles.
        let b = env.step(&[-0.6, 0.0, 0.0, 0.0]).unwrap();
        if b.solved[0] == 1 {
            assert_eq!((b.rewards[0], b.discounts[0]), (11.0, 0.0));
            assert_eq!(b.step_types[1], StepType::Mid as u8);
            solved_at = Some(i);
            break;
        }
    }
    assert!(solved_at.is_some());
}

/// A batch slot reads the same observation as a single env of the same seed, and
/// `set_next_seed` chooses the seed of a slot's next auto-reset.
#[test]
fn slots_match_single_envs_and_next_seeds_are_honoured() {
    use mujoban_sim::{BatchEnv, Env, Observation};
    let mut config = scenario(PUSH, true, 0.0);
    config.spawn_yaw = None;
    config.time_limit = mujoban_sim::TimeLimit::from_steps(3).unwrap();
    let mut vec = VecEnv::new(config.clone(), 2).unwrap();
    vec.reset_with_seeds(&[11, 12]).unwrap();
    BatchEnv::set_next_seed(&mut vec, 1, 99);
    let mut single = Env::new(config).unwrap();
    single.reset(12).unwrap();
    let mut obs = Observation::empty(0);
    for _ in 0..3 {
        vec.step(&[0.3, 0.1, 0.3, 0.1]).unwrap();
        single.step(&[0.3, 0.1]).unwrap();
        single.observe(&mut obs).unwrap();
        let view = vec.batch().slot(1);
        assert_eq!(view.pose, &obs.pose);
        assert_eq!(view.abstract_state, &obs.abstract_state[..]);
        assert_eq!(view.box_poses, &obs.box_poses[..]);
    }
    assert!(vec.batch().is_last(1));
    vec.step(&[0.0; 4]).unwrap();
    assert!(vec.batch().is_first(1));
    assert_eq!(
        vec.envs()[1].episode_seed(),
        Some(99),
        "the seed given for the next episode"
    );
    assert_ne!(vec.envs()[0].episode_seed(), Some(99));
}

/// `from_configs` gives each slot its own config (here its own level source), slot `i`
/// playing what a `VecEnv` of `configs[i]` alone plays in that slot; configs that disagree
/// on the walker are refused.
#[test]
fn slots_of_mixed_configs_play_their_own_levels() {
    use mujoban_sim::{EnvConfig, LevelSource, WalkerKind};
    let generated = |difficulty| EnvConfig {
        level: LevelSource::Generated { difficulty },
        ..EnvConfig::default()
    };
    let configs = vec![
        generated(mujoban_levels::Difficulty::Easy),
        generated(mujoban_levels::Difficulty::Hard),
        scenario(PUSH, true, 0.0),
    ];
    let mut mixed = VecEnv::from_configs(configs.clone()).unwrap();
    mixed.reset(5).unwrap();
    for (i, config) in configs.into_iter().enumerate() {
        let mut alone = VecEnv::new(config, 3).unwrap();
        alone.reset(5).unwrap();
        let (a, b) = (mixed.batch().slot(i), alone.batch().slot(i));
        assert_eq!(a.abstract_state, b.abstract_state, "slot {i}");
        assert_eq!(a.pose, b.pose, "slot {i}");
    }
    let boxes = |i: usize| mixed.batch().num_boxes[i];
    assert_eq!(
        (boxes(0), boxes(1), boxes(2)),
        (1, 4, 1),
        "easy has 1 box, hard 4, PUSH 1"
    );
    let jumping = EnvConfig {
        walker: WalkerKind::JumpingBall,
        ..EnvConfig::default()
    };
    assert!(matches!(
        VecEnv::from_configs(vec![EnvConfig::default(), jumping]),
        Err(Error::InvalidConfig { field: "walker", .. })
    ));
    assert!(matches!(
        VecEnv::from_configs(Vec::new()),
        Err(Error::InvalidConfig { .. })
    ));
}
