//! The learned planner in the physical world reads the same input the abstract game gives it:
//! the world's 10x10x4 abstract state equals the encoding of the level padded the way the
//! planner's own greedy play pads it, and the planner then chooses the same instruction.

use mujoban_agent::{LearnedPlanner, Planner};
use mujoban_learn::nn::DrcConfig;
use mujoban_learn::planner::PlannerNet;
use mujoban_learn::planner::Visits;
use mujoban_learn::planner::net::{Greedy, choose};
use mujoban_levels::encoding::{ABSTRACT_LEN, encode};
use mujoban_levels::{Difficulty, generate};
use mujoban_sim::{EnvConfig, LevelSource, VecEnv};

/// A small untrained planner network of seed `seed`, saved to a scratch model folder, and
/// the learned planner loaded from it reading its action by `Greedy::Legal`.
fn untrained(name: &str, seed: u64) -> (PlannerNet, LearnedPlanner) {
    let shape = DrcConfig {
        encoder: vec![8],
        hidden: 8,
        fc: 16,
        ..DrcConfig::new(1, 1)
    };
    let net = PlannerNet::init(shape, seed).unwrap();
    let dir = crate::scratch(&format!("planner-{name}"));
    net.save(&dir).unwrap();
    let planner = LearnedPlanner::load(&dir).unwrap().with_greedy(Greedy::Legal);
    (net, planner)
}

#[test]
fn learned_planner_sees_the_world_as_the_abstract_game_does() {
    // An untrained network: what is compared is the input path, not skill.
    let (net, mut planner) = untrained("model", 1);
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
            &Visits::new(),
        );
        assert_eq!(planner.plan(&view), want, "difficulty {difficulty}");
    }
}

/// A move reported failed (`Planner::failed`) is not chosen again from the same position
/// while another move exists, and `reset` forgets it.
#[test]
fn a_failed_move_is_avoided_from_the_same_position_until_reset() {
    let (_, mut planner) = untrained("failed", 2);
    let open = "##########\n#        #\n#        #\n#        #\n#   @ $. #\n#        #\n#        #\n#        #\n#        #\n##########\n";
    let mut env = VecEnv::new(
        EnvConfig {
            level: LevelSource::Inline { text: open.into() },
            ..EnvConfig::default()
        },
        1,
    )
    .unwrap();
    let batch = env.reset(3).unwrap();
    let view = batch.slot(0);
    planner.reset();
    let first = planner.plan(&view);
    planner.failed();
    let second = planner.plan(&view);
    assert_ne!(
        second, first,
        "the failed move is skipped while others move the walker"
    );
    planner.failed();
    let third = planner.plan(&view);
    assert!(third != first && third != second, "both failed moves are skipped");
    planner.reset();
    assert_eq!(planner.plan(&view), first, "reset forgets the failures");
}
