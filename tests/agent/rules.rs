//! Property test across crates: the physical world's abstract state after any sequence of
//! instructions executed by the classical agent's scripted controller matches what the
//! Sokoban rules of `levels` give for the same sequence of abstract actions (an infeasible
//! move stays put in both).

use mujoban_agent::{Controller, ScriptedController};
use mujoban_levels::encoding::{ABSTRACT_LEN, encode};
use mujoban_levels::{Action, Difficulty, generate, rules};
use mujoban_sim::instruction::{InstructionConfig, InstructionEnv};
use mujoban_sim::{EnvConfig, LevelSource, TimeLimit, VecEnv};
use proptest::prelude::*;

proptest! {
    #![proptest_config(ProptestConfig { cases: 12, ..ProptestConfig::default() })]

    #[test]
    fn physical_abstract_state_follows_the_rules(
        seed in 0u64..10_000,
        actions in proptest::collection::vec(0usize..Action::COUNT, 1..10),
    ) {
        let level = generate(Difficulty::Medium, seed).expect("generates");
        let vec = VecEnv::new(
            EnvConfig {
                level: LevelSource::Inline { text: level.to_string() },
                time_limit: TimeLimit::EVAL,
                ..EnvConfig::default()
            },
            1,
        )
        .expect("env");
        let mut env = InstructionEnv::new(vec, InstructionConfig::default());
        env.reset_with_seeds(&[seed]).expect("reset");
        let (grid, mut state) = (level.grid().clone(), *level.state());
        let mut expected = vec![0u8; ABSTRACT_LEN];
        let mut controller = ScriptedController::default();
        let mut torques = [0.0f32; 2];
        for (k, &a) in actions.iter().enumerate() {
            let action = Action::ALL[a];
            let (batch, instructions) = env.parts();
            instructions.issue(0, action, &batch.slot(0));
            let goal = *instructions.goal(0).expect("issued");
            controller.begin(&goal, &batch.slot(0));
            let (mut ended, mut completed, mut solved) = (false, false, false);
            while !ended {
                controller.act(&goal, &env.batch().slot(0), &mut torques);
                let (batch, out) = env.step(&torques).expect("step");
                if batch.is_last(0) {
                    prop_assert!(batch.solved[0] == 1, "the episode ended unsolved during instruction {k}");
                    solved = true;
                }
                ended = out.ended[0] == 1;
                completed = out.completed_label[0] == 1;
            }
            prop_assert!(completed, "instruction {k} ({action:?}) timed out\n{level}");
            rules::apply(&grid, &mut state, action);
            encode(&grid, &state, &mut expected);
            prop_assert_eq!(
                env.batch().slot(0).abstract_state,
                &expected[..],
                "after {:?} ({} of {:?})\n{}", action, k, actions, level
            );
            if solved {
                break;
            }
        }
    }
}
