//! The classical agent end to end, and the evaluation harness on a few episodes.

use mujoban_agent::classical_agent;
use mujoban_agent::eval::{EvalConfig, evaluate, run_episodes};
use mujoban_levels::Difficulty;
use mujoban_sim::{EnvConfig, LevelSource, TimeLimit, VecEnv};

#[test]
fn classical_agent_solves_a_small_level_end_to_end() {
    let level = "##########\n##########\n##   #####\n## $ .####\n##@ $ .###\n##   #####\n##########\n##########\n##########\n##########";
    let env = VecEnv::new(
        EnvConfig {
            level: LevelSource::Inline {
                text: level.to_string(),
            },
            time_limit: TimeLimit::EVAL,
            ..EnvConfig::default()
        },
        1,
    )
    .unwrap();
    let mut agent = classical_agent();
    let records = run_episodes(env, &mut agent, &[7], None, &|| {}, None).unwrap();
    let record = &records[0];
    println!("{record:?}");
    assert!(record.solved, "not solved: {record:?}");
    assert_eq!(record.reward, 12.0, "+1 for the first box, +11 for the last");
    assert_eq!(record.failure, None);
    let [issued, completed, timed_out, premature, missed] = record.instructions;
    assert_eq!(
        (premature, missed),
        (0, 0),
        "the privileged test neither completes early nor misses"
    );
    assert_eq!(timed_out, 0);
    assert_eq!(
        completed,
        issued - 1,
        "every instruction completed but the last, which the solve cut"
    );
}

#[test]
fn evaluation_harness_writes_a_well_formed_table() {
    let config = EvalConfig {
        difficulties: vec![Difficulty::Easy, Difficulty::Two],
        episodes: 2,
        ..EvalConfig::default()
    };
    let report = evaluate(&mut classical_agent(), &config, &|| {}).unwrap();
    assert_eq!(report.episodes.len(), 4);
    assert_eq!(report.difficulties.len(), 2);
    let seeds: std::collections::HashSet<u64> = report.episodes.iter().map(|e| e.seed).collect();
    assert_eq!(seeds.len(), 4, "distinct evaluation seeds");
    assert!(seeds.iter().all(|s| s & mujoban_agent::eval::EVAL_SEED_BIT != 0));
    for d in &report.difficulties {
        let r = d.instruction_rates();
        assert_eq!((r.completion, r.precision, r.recall), (1.0, 1.0, 1.0), "{r:?}");
    }
    let md = report.markdown();
    println!("{md}");
    let lines: Vec<&str> = md.lines().collect();
    assert!(
        lines
            .iter()
            .any(|l| l.starts_with("| agent | reward (hardest) | easy (1) | level 2 |"))
    );
    assert!(lines.iter().any(|l| l.starts_with("| true/oracle/scripted |")));
    // Per difficulty: a detail row (8 columns) and an instruction-rates row (4 columns).
    let rows = |cols: usize| {
        lines
            .iter()
            .filter(|l| {
                (l.starts_with("| 1 |") || l.starts_with("| 2 |")) && l.matches('|').count() == cols + 1
            })
            .count()
    };
    assert_eq!((rows(8), rows(4)), (2, 2), "one row per difficulty in each table");
    for l in lines
        .iter()
        .filter(|l| l.starts_with('|') && !l.starts_with("|---"))
    {
        let pipes = l.matches('|').count();
        assert!(pipes == 9 || pipes == 5, "malformed row {l}");
    }
    let json = serde_json::to_string(&report).unwrap();
    assert!(json.contains("\"success_rate\""));
}

#[test]
fn evaluation_on_a_level_file_is_reported_as_a_level_set() {
    let dir = std::env::temp_dir().join(format!("mujoban-eval-set-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("set.txt");
    let a = "##########\n#@$  .   #\n##########\n##########\n##########\n##########\n##########\n##########\n##########\n##########";
    let b = "##########\n#   .$ @ #\n##########\n##########\n##########\n##########\n##########\n##########\n##########\n##########";
    std::fs::write(&file, format!("; 0\n{a}\n\n; 1\n{b}\n")).unwrap();
    let config = EvalConfig {
        level_set: Some(file),
        episodes: 3,
        ..EvalConfig::default()
    };
    let report = evaluate(&mut classical_agent(), &config, &|| {}).unwrap();
    assert_eq!(report.difficulties.len(), 1);
    assert_eq!(report.difficulties[0].difficulty, None);
    assert_eq!(report.episodes.len(), 3);
    assert_eq!(report.difficulties[0].success_rate, 1.0, "{:?}", report.episodes);
    assert!(report.markdown().contains("| level set |"));
}

/// The batched harness gives every episode the same outcome whatever the number of slots:
/// a batch of 1 equals a batch of 4 (episodes are determined by their seeds alone).
#[test]
fn evaluation_does_not_depend_on_the_batch_size() {
    let run = |batch| {
        let config = EvalConfig {
            difficulties: vec![Difficulty::Easy, Difficulty::Three],
            episodes: 5,
            batch,
            ..EvalConfig::default()
        };
        evaluate(&mut classical_agent(), &config, &|| {})
            .unwrap()
            .episodes
    };
    let (one, four) = (run(1), run(4));
    assert_eq!(one.len(), 10);
    assert_eq!(one, four, "batch 1 vs batch 4");
}
