//! The classical agent end to end, and the evaluation harness on a few episodes.

use mujoban_agent::classical_agent;
use mujoban_agent::eval::{EvalConfig, evaluate, run_episodes};
use mujoban_levels::Difficulty;
use mujoban_sim::{EnvConfig, LevelSource, TimeLimit, VecEnv};

/// One slot of a small two-box room, each episode at most `time_limit`.
fn two_box_room(time_limit: TimeLimit) -> VecEnv {
    let level = "##########\n##########\n##   #####\n## $ .####\n##@ $ .###\n##   #####\n##########\n##########\n##########\n##########";
    let config = EnvConfig {
        level: LevelSource::Inline { text: level.into() },
        time_limit,
        ..EnvConfig::default()
    };
    VecEnv::new(config, 1).unwrap()
}

#[test]
fn classical_agent_solves_a_small_level_end_to_end() {
    let env = two_box_room(TimeLimit::EVAL);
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
fn looking_around_turns_on_the_spot_once_then_the_agent_plays_on() {
    use mujoban_agent::perception::LookAround;
    let env = two_box_room(TimeLimit::EVAL);
    let look = LookAround::at_start(LookAround::ALL_ROUND);
    let mut agent = classical_agent().with_look_around(look);
    // Per step: the walker's pose and the action taken.
    let mut trace: Vec<([f32; 3], [f32; 2])> = Vec::new();
    let mut observer = |o: &mujoban_agent::eval::Observed<'_>| {
        if !o.batch.is_last(0) {
            trace.push((*o.batch.slot(0).pose, [o.actions[0], o.actions[1]]));
        }
        Ok(())
    };
    let records = run_episodes(env, &mut agent, &[7], None, &|| {}, Some(&mut observer)).unwrap();
    assert!(records[0].solved, "{:?}", records[0]);
    let n = LookAround::ALL_ROUND as usize;
    // trace[0] is the reset; trace[k] follows the k-th action.
    for (k, (_, a)) in trace.iter().enumerate().skip(1).take(n) {
        assert_eq!(*a, [0.0, LookAround::STEER], "step {k}");
    }
    assert_ne!(
        trace[n + 1].1,
        [0.0, LookAround::STEER],
        "the turn lasts its steps"
    );
    // Turning on the spot: over its steps the heading sweeps about one turn (with the
    // camera's field of view, every direction has been in view), and the walker stays in its
    // cell.
    let (start, _) = trace[0];
    let mut turned = 0.0f32;
    for w in trace[..=n].windows(2) {
        let d = w[1].0[2] - w[0].0[2];
        turned += (d + std::f32::consts::PI).rem_euclid(std::f32::consts::TAU) - std::f32::consts::PI;
    }
    println!("turned {turned} rad in {n} steps");
    let swept = turned.abs() + mujoban_sim::walker::CAMERA_FOVY;
    assert!(
        swept >= std::f32::consts::TAU && turned.abs() < std::f32::consts::TAU + 0.5,
        "turned {turned} rad in {n} steps, not about one turn"
    );
    let moved = trace[..=n]
        .iter()
        .map(|(p, _)| (p[0] - start[0]).hypot(p[1] - start[1]))
        .fold(0.0f32, f32::max);
    assert!(moved < 0.05, "the walker moved {moved} m while looking around");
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

/// A controller that never moves: every instruction it is given times out.
struct Idle;

impl mujoban_agent::Controller for Idle {
    fn begin(&mut self, _goal: &mujoban_sim::instruction::Goal, _obs: &mujoban_sim::ObsView) {}

    fn act(
        &mut self,
        _goal: &mujoban_sim::instruction::Goal,
        _obs: &mujoban_sim::ObsView,
        action: &mut [f32],
    ) {
        action.fill(0.0);
    }
}

/// Always asks to roll one cell east.
struct East;

impl mujoban_agent::Planner for East {
    fn reset(&mut self) {}

    fn plan(&mut self, _obs: &mujoban_sim::ObsView) -> mujoban_sim::instruction::Instruction {
        mujoban_sim::instruction::Instruction::East
    }
}

#[test]
fn looking_around_again_after_each_timed_out_instruction_only_when_asked() {
    use mujoban_agent::ModularAgent;
    use mujoban_agent::perception::LookAround;
    let open = "##########\n#        #\n#        #\n#        #\n#   @ $. #\n#        #\n#        #\n#        #\n#        #\n##########\n";
    // Episode steps at which a run of look-around actions starts, and the instructions that
    // timed out, for an agent whose controller never moves.
    let runs = |after_timeout: bool| {
        let env = VecEnv::new(
            EnvConfig {
                level: LevelSource::Inline { text: open.into() },
                time_limit: TimeLimit::from_steps(400).unwrap(),
                ..EnvConfig::default()
            },
            1,
        )
        .unwrap();
        let mut agent = ModularAgent::new("idle", Box::new(|| Box::new(East)), Box::new(|| Box::new(Idle)))
            .with_look_around(LookAround {
                steps: 5,
                after_timeout,
                ..LookAround::NONE
            });
        let mut starts = Vec::new();
        let mut turning = false;
        let mut observer = |o: &mujoban_agent::eval::Observed<'_>| {
            let now = o.actions[..2] == [0.0, LookAround::STEER];
            if now && !turning {
                starts.push(o.steps[0]);
            }
            turning = now;
            Ok(())
        };
        let records = run_episodes(env, &mut agent, &[1], None, &|| {}, Some(&mut observer)).unwrap();
        (starts, records[0].instructions[2])
    };
    let (once, timed_out) = runs(false);
    assert!(timed_out >= 2, "{timed_out} timeouts");
    assert_eq!(once, [1], "one look, at the start");
    let (again, timed_out_again) = runs(true);
    println!("looks start at {again:?}, {timed_out_again} timeouts (without: {timed_out})");
    assert_eq!(
        again.len() as u32,
        1 + timed_out_again,
        "a look at the start and after each timeout: {again:?}"
    );
    // Each look after a timeout starts the step after it: the instruction limit (120 steps)
    // apart, plus the look.
    for w in again.windows(2) {
        assert_eq!(w[1] - w[0], 5 + 120, "{again:?}");
    }
}

#[test]
fn looking_around_from_each_new_cell_once_when_asked() {
    use mujoban_agent::perception::LookAround;
    // Look-around runs (their first step) and the episode record, for the classical agent.
    let runs = |at_new_cells: bool| {
        let mut agent = classical_agent().with_look_around(LookAround {
            steps: 5,
            at_new_cells,
            ..LookAround::NONE
        });
        let mut starts = Vec::new();
        let mut cells = Vec::new();
        let mut turning = false;
        let mut looked = 0u32;
        let mut observer = |o: &mujoban_agent::eval::Observed<'_>| {
            let now = o.actions[..2] == [0.0, LookAround::STEER];
            looked += now as u32;
            if now && !turning {
                starts.push(o.steps[0]);
                let [x, y, _] = *o.batch.slot(0).pose;
                cells.push(mujoban_sim::world::world_to_cell(
                    mujoban_sim::glam::Vec2::new(x, y),
                    10,
                    10,
                ));
            }
            turning = now;
            Ok(())
        };
        let records = run_episodes(
            two_box_room(TimeLimit::EVAL),
            &mut agent,
            &[7],
            None,
            &|| {},
            Some(&mut observer),
        )
        .unwrap();
        (starts, cells, looked, records[0].clone())
    };
    let (once, _, looked_once, plain) = runs(false);
    assert_eq!((once, looked_once), (vec![1], 5));
    assert!(plain.solved);
    let (starts, cells, looked, record) = runs(true);
    println!("looks start at {starts:?} in cells {cells:?}");
    assert!(record.solved, "{record:?}");
    // One look at the start, then at most one per instruction, each from a different cell.
    assert!(
        starts.len() >= 2 && starts.len() as u32 <= 1 + record.instructions[0],
        "{starts:?}"
    );
    let mut distinct = cells.clone();
    distinct.sort();
    distinct.dedup();
    assert_eq!(distinct.len(), cells.len(), "a cell looked from twice: {cells:?}");
    assert_eq!(
        looked,
        5 * starts.len() as u32,
        "every look is 5 steps, none run together"
    );
    assert!(record.steps > plain.steps, "the looks take time");
}

#[test]
fn exploring_first_walks_the_room_before_any_push_then_the_planner_solves() {
    use mujoban_agent::perception::Explore;
    use mujoban_agent::perception::explore::ExploringPlanner;
    use mujoban_agent::{ModularAgent, OraclePlanner, ScriptedController};
    let cells_before_a_push = |moves: u32| {
        let env = two_box_room(TimeLimit::EVAL);
        let explore = Explore {
            moves,
            ..Explore::default()
        };
        let mut agent = ModularAgent::new(
            "explore",
            Box::new(move || Box::new(ExploringPlanner::new(Box::new(OraclePlanner::default()), explore))),
            Box::new(|| Box::new(ScriptedController::default())),
        );
        // The cells the walker stands on until a box first moves.
        let mut cells = std::collections::BTreeSet::new();
        let mut start: Option<Vec<[f32; 3]>> = None;
        let mut pushed = false;
        let mut observer = |o: &mujoban_agent::eval::Observed<'_>| {
            let slot = o.batch.slot(0);
            let boxes = slot.box_poses.to_vec();
            let first = start.get_or_insert_with(|| boxes.clone());
            pushed |= boxes
                .iter()
                .zip(first.iter())
                .any(|(a, b)| (a[0] - b[0]).hypot(a[1] - b[1]) > 0.2);
            if !pushed {
                let [x, y, _] = *slot.pose;
                let p = mujoban_sim::glam::Vec2::new(x, y);
                cells.insert(mujoban_sim::world::world_to_cell(p, 10, 10));
            }
            Ok(())
        };
        let records = run_episodes(env, &mut agent, &[7], None, &|| {}, Some(&mut observer)).unwrap();
        assert!(records[0].solved, "explore {moves}: {:?}", records[0]);
        cells.len()
    };
    let plain = cells_before_a_push(0);
    let explored = cells_before_a_push(8);
    println!("cells stood on before the first push: {plain} without exploring, {explored} with");
    assert!(explored >= plain + 2, "{explored} against {plain}");
}
