//! The learned planner in the physical world reads the same input the abstract game gives it:
//! the world's 10x10x4 abstract state equals the encoding of the level padded the way the
//! planner's own greedy play pads it, and the planner then chooses the same instruction.

use mujoban_agent::{LearnedPlanner, Planner};
use mujoban_learn::nn::DrcConfig;
use mujoban_learn::planner::PlannerNet;
use mujoban_learn::planner::net::{Greedy, choose};
use mujoban_levels::encoding::{ABSTRACT_LEN, encode};
use mujoban_levels::{Difficulty, generate};
use mujoban_sim::{EnvConfig, LevelSource, VecEnv};
use std::collections::HashSet;

#[test]
fn learned_planner_sees_the_world_as_the_abstract_game_does() {
    // An untrained network: what is compared is the input path, not skill.
    let shape = DrcConfig {
        encoder: vec![8],
        hidden: 8,
        fc: 16,
        ..DrcConfig::new(1, 1)
    };
    let net = PlannerNet::init(shape, 1).unwrap();
    let dir = std::env::temp_dir().join(format!("mujoban-planner-model-{}", std::process::id()));
    net.save(&dir).unwrap();
    let mut planner = LearnedPlanner::load(&dir).unwrap().with_greedy(Greedy::Legal);
    for (difficulty, seed) in [
        (Difficulty::Easy, 3),
        (Difficulty::Medium, 4),
        (Difficulty::Hard, 5),
    ] {
        let level = generate(difficulty, seed).unwrap();
        let mut env = VecEnv::new(
            EnvConfig {
                level: LevelSource::Inline {
                    text: level.to_string(),
                },
                ..EnvConfig::default()
            },
            1,
        )
        .unwrap();
        let batch = env.reset(11).unwrap();
        let view = batch.slot(0);
        let padded = level.padded(10, 10).unwrap();
        let mut expected = vec![0u8; ABSTRACT_LEN];
        encode(padded.grid(), padded.state(), &mut expected);
        assert_eq!(view.abstract_state, &expected[..], "difficulty {difficulty}");
        let logits = net.logits(&expected, 1).unwrap();
        let want = choose(
            &logits,
            None,
            padded.grid(),
            padded.state(),
            Greedy::Legal,
            &HashSet::new(),
        );
        assert_eq!(planner.plan(&view), want, "difficulty {difficulty}");
    }
}
