//! The learned planner's machinery (issue 12): DAgger from the solver learns, a resumed DAgger
//! run equals an uninterrupted one, and the model folder acts the same after a round trip and
//! in batches of any size. Tiny budgets on the CPU backend; every figure printed is asserted.

use super::params;
use burn::prelude::*;
use mujoban_learn::nn::DrcConfig;
use mujoban_learn::planner::{DaggerConfig, DaggerTrainer, Greedy, PlannerNet, evaluate_greedy, play_greedy};
use mujoban_learn::run::{CheckpointReader, RunDir, StopFlag};
use mujoban_levels::{Difficulty, Level, generate};

fn scratch(name: &str) -> std::path::PathBuf {
    crate::scratch(&format!("planner-{name}"))
}

fn tiny_net() -> DrcConfig {
    DrcConfig {
        encoder: vec![16],
        hidden: 16,
        fc: 64,
        ..DrcConfig::new(1, 1)
    }
}

fn easy_config(env_steps: u64) -> DaggerConfig {
    DaggerConfig {
        seed: 5,
        difficulty: Difficulty::Easy,
        envs: 32,
        max_steps: 30,
        env_steps,
        teacher_nodes: 10_000,
        teacher_decay_steps: env_steps / 3,
        min_dataset: 500,
        samples_per_insert: 2.0,
        batch_size: 64,
        lr: 2e-3,
        eval_every: 1_000_000,
        eval_levels: 100,
        log_every: 50,
        checkpoint_minutes: 1e6,
        progress: false,
        ..DaggerConfig::default()
    }
}

/// Cloning the solver with DAgger on difficulty 1 (5x5, one box, padded to 10x10) turns a
/// random network into a planner that solves held-out levels greedily in one attempt.
#[test]
fn dagger_clones_the_solver_on_easy_levels() {
    let config = easy_config(12_000);
    let mut t = DaggerTrainer::new(config.clone(), tiny_net(), None).unwrap();
    let before = evaluate_greedy(&t.net(), Difficulty::Easy, 200, 30, Greedy::Any).unwrap();
    let counters = t.run(u64::MAX, &StopFlag::new()).unwrap();
    let after = evaluate_greedy(&t.net(), Difficulty::Easy, 200, 30, Greedy::Any).unwrap();
    println!(
        "dagger, difficulty 1: greedy solved {:.3} -> {:.3} of 200 held-out levels \
         ({} env steps, {} learner steps, {:.1} s)",
        before.solved, after.solved, counters.env_steps, counters.learner_steps, counters.wall_s
    );
    assert!(after.solved >= 0.9, "solved {:.3}, want >= 0.9", after.solved);
    assert!(
        after.solved >= before.solved + 0.4,
        "learning added {:.3}",
        after.solved - before.solved
    );
}

/// The network's parameter values and the dataset file of the latest checkpoint, and its loop
/// state (wall-clock fields aside). (Weight files also hold parameter ids, which differ
/// between processes' modules, so values are compared, not bytes.)
fn checkpoint_contents(run: &RunDir, shape: &DrcConfig) -> (Vec<Vec<f32>>, Vec<u8>, serde_json::Value) {
    let r = CheckpointReader::latest(run).unwrap().unwrap();
    let net = params(&r.module("planner", shape.init(&Device::flex()).unwrap()).unwrap());
    let mut state: serde_json::Value = serde_json::from_slice(&r.bytes("dagger.json").unwrap()).unwrap();
    state["counters"].as_object_mut().unwrap().remove("wall_s");
    state["window"].as_object_mut().unwrap().remove("wall_at");
    (net, r.bytes("dataset.bin").unwrap(), state)
}

/// Interrupted by a stop request halfway and resumed in a fresh trainer, a DAgger run ends bit
/// for bit where the uninterrupted run ends: network, dataset, generator, envs and counters.
/// The run uses the `cpu` preset's player readout and symmetry augmentation, and the dead
/// head of `cpu-dead` (its deadlock bits in the dataset). It is checked twice: with the raw
/// argmax as the student's rule, and with the `safe` rule (which remembers each
/// episode's positions across the cut) and the teacher starting at a share of 0.6; the two
/// runs collect different datasets.
#[test]
fn resumed_dagger_run_equals_uninterrupted_run() {
    let mut datasets = Vec::new();
    for (student, teacher_start) in [(Greedy::Any, 1.0), (Greedy::Safe, 0.6)] {
        datasets.push(resumed_equals_uninterrupted(DaggerConfig {
            augment: true,
            student,
            teacher_start,
            ..easy_config(2_400)
        }));
    }
    assert!(datasets[0] != datasets[1], "the student's rule changed nothing");
}

/// Runs `config` whole and cut in two (see the test above), asserts the two end equal, and
/// returns the dataset file.
fn resumed_equals_uninterrupted(config: DaggerConfig) -> Vec<u8> {
    let tag = format!("{:?}", config.student).to_lowercase();
    let shape = DrcConfig {
        player_readout: true,
        dead_head: true,
        ..tiny_net()
    };
    let whole = RunDir::create(scratch(&format!("whole-{tag}"))).unwrap();
    let mut t = DaggerTrainer::new(config.clone(), shape.clone(), Some(whole.clone())).unwrap();
    let end = t.run(u64::MAX, &StopFlag::new()).unwrap();
    t.checkpoint().unwrap();
    drop(t);

    let split = RunDir::create(scratch(&format!("split-{tag}"))).unwrap();
    split.save_config(&config).unwrap();
    let mut t = DaggerTrainer::new(config.clone(), shape.clone(), Some(split.clone())).unwrap();
    let half = t.run(1_200, &StopFlag::new()).unwrap();
    let stop = StopFlag::new();
    stop.raise();
    t.run(u64::MAX, &stop).unwrap();
    drop(t);
    let mut t = DaggerTrainer::resume(config, shape.clone(), RunDir::open(split.root()).unwrap()).unwrap();
    assert_eq!(t.counters().env_steps, half.env_steps);
    let end_split = t.run(u64::MAX, &StopFlag::new()).unwrap();
    t.checkpoint().unwrap();
    drop(t);

    println!(
        "dagger determinism ({tag} student): cut at {} env steps / {} learner steps, both end at {} / {}",
        half.env_steps, half.learner_steps, end.env_steps, end.learner_steps
    );
    assert!(half.learner_steps > 0 && end.learner_steps > half.learner_steps);
    assert_eq!(
        (end.env_steps, end.learner_steps, end.episodes, end.labels),
        (
            end_split.env_steps,
            end_split.learner_steps,
            end_split.episodes,
            end_split.labels
        )
    );
    let (net_a, data_a, state_a) = checkpoint_contents(&whole, &shape);
    let (net_b, data_b, state_b) = checkpoint_contents(&split, &shape);
    // Training continued after the cut, so equal weights also need the optimiser's restored
    // moments to be exact.
    assert!(!net_a.is_empty() && net_a == net_b, "networks differ");
    assert!(
        data_a == data_b,
        "datasets differ ({} vs {} bytes)",
        data_a.len(),
        data_b.len()
    );
    assert_eq!(state_a, state_b);
    data_a
}

/// A DAgger run started from a cloned planner's folder (`init`) with a dead head added begins
/// as that planner (the same policy logits), and its dead head learns which moves lead to a
/// dead position: on the learner's samples it calls over 30% of the dead moves dead, and over
/// half of the moves it calls dead are dead (a head that never calls a move dead has recall
/// 0; one that always does has the positives' share as precision, a few percent here). A
/// folder of a narrower shape is refused; a wider shape starts as the trained network widened
/// (the same outputs).
#[test]
fn dagger_adds_a_dead_head_to_a_cloned_planner_and_it_learns_deadlocks() {
    use mujoban_learn::run::{Metric, read_metrics};
    let mut t = DaggerTrainer::new(easy_config(800), tiny_net(), None).unwrap();
    t.run(u64::MAX, &StopFlag::new()).unwrap();
    let clone_dir = scratch("dead-clone");
    t.net().save(&clone_dir).unwrap();
    let shape = DrcConfig {
        dead_head: true,
        ..tiny_net()
    };
    let config = DaggerConfig {
        init: Some(clone_dir.clone()),
        teacher_decay_steps: 0,
        // Medium levels: four 7x7 boxes give deadlocks to learn.
        difficulty: Difficulty::Medium,
        max_steps: 60,
        teacher_nodes: 50_000,
        log_every: 25,
        samples_per_insert: 4.0,
        lr: 3e-3,
        dead_weight: 5.0,
        ..easy_config(8_000)
    };
    let run = RunDir::create(scratch("dead-run")).unwrap();
    let mut t = DaggerTrainer::new(config.clone(), shape.clone(), Some(run.clone())).unwrap();
    let states: Vec<u8> = (0..3)
        .flat_map(|i| {
            let level = generate(Difficulty::Medium, 700 + i)
                .unwrap()
                .padded(10, 10)
                .unwrap();
            let mut obs = vec![0u8; mujoban_levels::encoding::ABSTRACT_LEN];
            mujoban_levels::encoding::encode(level.grid(), level.state(), &mut obs);
            obs
        })
        .collect();
    let clone = PlannerNet::load(&clone_dir).unwrap();
    assert_eq!(
        t.net().logits(&states, 3).unwrap(),
        clone.logits(&states, 3).unwrap()
    );
    assert!(
        clone.heads(&states, 3).unwrap().1.is_none(),
        "the clone has no dead head"
    );
    assert_eq!(t.net().heads(&states, 3).unwrap().1.map(|d| d.len()), Some(15));
    let counters = t.run(u64::MAX, &StopFlag::new()).unwrap();
    let trained = t.net();
    let trained_dir = scratch("dead-trained");
    trained.save(&trained_dir).unwrap();
    drop(t);
    let lines = read_metrics(&run.metrics()).unwrap();
    let read = |m: Metric, line: &mujoban_learn::run::MetricsLine| line.values.get(&m).copied();
    let last: Vec<_> = lines.iter().rev().take(4).collect();
    let mean = |m: Metric| {
        let v: Vec<f64> = last.iter().filter_map(|l| read(m, l)).collect();
        v.iter().sum::<f64>() / v.len().max(1) as f64
    };
    let (recall, precision) = (mean(Metric::DeadRecall), mean(Metric::DeadPrecision));
    let first_loss = lines.iter().find_map(|l| read(Metric::LossDead, l)).unwrap();
    println!(
        "dead head from a clone, difficulty 4: {} learner steps; loss {first_loss:.3} -> {:.3}, \
         recall {recall:.3}, precision {precision:.3} (last 4 windows)",
        counters.learner_steps,
        mean(Metric::LossDead)
    );
    assert!(
        recall > 0.3 && precision > 0.5,
        "recall {recall:.3}, precision {precision:.3}"
    );
    assert!(mean(Metric::LossDead) < first_loss);
    let other = DrcConfig {
        hidden: 8,
        dead_head: true,
        ..tiny_net()
    };
    let e = DaggerTrainer::new(config.clone(), other, None)
        .err()
        .expect("another shape")
        .to_string();
    assert!(e.contains("another shape"), "{e}");
    // A wider shape starts as the trained planner, widened: the same outputs.
    let wider = DrcConfig {
        hidden: 24,
        fc: 96,
        ..shape.clone()
    };
    let grown = DaggerTrainer::new(
        DaggerConfig {
            init: Some(trained_dir),
            ..config
        },
        wider,
        None,
    )
    .unwrap()
    .net();
    let (a, b) = (
        trained.heads(&states, 3).unwrap(),
        grown.heads(&states, 3).unwrap(),
    );
    let close = |x: &[f32], y: &[f32]| x.iter().zip(y).all(|(p, q)| (p - q).abs() < 1e-4);
    assert!(close(&a.0, &b.0), "policy {:?} -> {:?}", a.0, b.0);
    assert!(
        close(a.1.as_deref().unwrap(), b.1.as_deref().unwrap()),
        "dead head"
    );
}

/// A saved model folder loads to the same policy, and greedy play gives the same result
/// level by level whether levels are played one at a time or 7 at once.
#[test]
fn model_folder_round_trips_and_batching_does_not_change_play() {
    let mut t = DaggerTrainer::new(easy_config(800), tiny_net(), None).unwrap();
    t.run(u64::MAX, &StopFlag::new()).unwrap();
    let net = t.net();
    let dir = scratch("model");
    net.save(&dir).unwrap();
    let loaded = PlannerNet::load(&dir).unwrap();
    assert_eq!(loaded.config(), net.config());
    let levels: Vec<Level> = (0..21)
        .map(|i| generate(Difficulty::Medium, 900 + i).unwrap())
        .collect();
    for greedy in [Greedy::Any, Greedy::Legal, Greedy::Fresh, Greedy::Safe] {
        let one_by_one: Vec<_> = levels
            .iter()
            .flat_map(|l| play_greedy(&net, std::slice::from_ref(l), 40, 1, greedy).unwrap())
            .collect();
        let batched = play_greedy(&loaded, &levels, 40, 7, greedy).unwrap();
        assert_eq!(one_by_one, batched, "{greedy:?}");
    }
    assert!(PlannerNet::load(&scratch("missing")).is_err());
    let big: Level = "############\n#@$.       #\n############\n".parse().unwrap();
    let e = play_greedy(&net, &[big], 10, 1, Greedy::Any)
        .unwrap_err()
        .to_string();
    assert!(e.contains("does not fit"), "{e}");
}

/// Greedy play reports where each attempt ended and whether it came back to a position. A
/// difficulty-1 level has at most 9 floor cells and one box, so at most 72 positions: every
/// attempt of 200 steps that does not solve its level must have revisited one (and a
/// deterministic policy then cycles).
#[test]
fn greedy_play_reports_its_end_position_and_loops() {
    use mujoban_levels::rules;
    let net = PlannerNet::init(tiny_net(), 3).unwrap();
    let levels: Vec<Level> = (0..24)
        .map(|i| generate(Difficulty::Easy, 300 + i).unwrap())
        .collect();
    let mut unsolved = 0;
    for greedy in [Greedy::Any, Greedy::Legal] {
        let played = play_greedy(&net, &levels, 200, 8, greedy).unwrap();
        for (level, p) in levels.iter().zip(&played) {
            let padded = level.padded(10, 10).unwrap();
            assert_eq!(rules::is_solved(padded.grid(), &p.end), p.solved, "{greedy:?}");
            if !p.solved {
                unsolved += 1;
                assert_eq!(p.steps, 200);
                assert!(p.looped, "{greedy:?}: 200 steps without a repeat on a 5x5 level");
            }
        }
    }
    println!("greedy play of an untrained planner: {unsolved} of 48 attempts unsolved, all looping");
    assert!(
        unsolved > 0,
        "the untrained planner solved everything: the loop check saw nothing"
    );
}

/// Discrete MPO with DRC networks (the planner's MPO stage): a run started from a cloned
/// planner's model folder begins as that planner (its "before" figure is the clone's, digit
/// for digit), holds the policy still while only the critic learns (`policy_delay`), then
/// moves it, and saves a model folder the planner loads; a folder of another shape is refused.
#[test]
fn planner_mpo_starts_from_the_clone_and_fine_tunes_it() {
    use mujoban_learn::planner::PlannerMpoConfig;
    use mujoban_learn::replay::RateLimiterConfig;
    use mujoban_learn::task::{MODEL_DIR, Task, TaskConfig, train_task};
    use mujoban_learn::train::{LearnerConfig, TrainConfig};

    // The `cpu` preset's shape: with the player readout.
    let shape = DrcConfig {
        player_readout: true,
        ..tiny_net()
    };
    let mut t = DaggerTrainer::new(easy_config(6_000), shape.clone(), None).unwrap();
    t.run(u64::MAX, &StopFlag::new()).unwrap();
    let clone_dir = scratch("mpo-clone");
    t.net().save(&clone_dir).unwrap();
    let cloned = evaluate_greedy(&t.net(), Difficulty::Easy, 200, 30, Greedy::Any).unwrap();

    let config = |policy_delay: u64, init: Option<std::path::PathBuf>| TaskConfig {
        task: Task::PlannerMpo {
            net: shape.clone(),
            env: PlannerMpoConfig {
                difficulty: Difficulty::Easy,
                max_steps: 30,
                batch: 16,
                init,
                ..PlannerMpoConfig::default()
            },
        },
        train: TrainConfig {
            seed: 4,
            env_steps: 3_000,
            n_step: 3,
            discount: 0.95,
            replay_capacity: 10_000,
            limiter: RateLimiterConfig {
                samples_per_insert: 2.0,
                min_size_to_sample: 500,
                error_buffer: 1_000.0,
            },
            log_every: 20,
            checkpoint_minutes: 1e6,
            progress: false,
            learner: LearnerConfig {
                batch_size: 32,
                policy_delay,
                ..LearnerConfig::default()
            },
            ..TrainConfig::default()
        },
        eval_episodes: 200,
    };
    let logits = |dir: &std::path::Path| {
        let net = PlannerNet::load(dir).unwrap();
        let levels: Vec<u8> = (0..8)
            .flat_map(|i| {
                let level = generate(Difficulty::Easy, 77 + i).unwrap();
                let mut bytes = vec![0; level.grid().cells() * mujoban_levels::encoding::CHANNELS];
                mujoban_levels::encoding::encode(level.grid(), level.state(), &mut bytes);
                bytes
            })
            .collect();
        net.logits(&levels, 8).unwrap()
    };
    let start = logits(&clone_dir);

    // The critic alone: more delay than learner steps leaves the policy as cloned.
    let held = RunDir::create(scratch("mpo-held")).unwrap();
    let report = train_task(
        &config(1_000_000, Some(clone_dir.clone())),
        held.clone(),
        false,
        &StopFlag::new(),
    )
    .unwrap();
    assert_eq!(
        report.before.success_rate, cloned.solved,
        "the run starts as the clone"
    );
    assert_eq!(report.before.mean_return, cloned.mean_return);
    assert!(
        report.counters.learner_steps > 50,
        "{} learner steps",
        report.counters.learner_steps
    );
    assert_eq!(
        logits(&held.root().join(MODEL_DIR)),
        start,
        "policy_delay holds the policy"
    );

    // Then the policy learns too: it moves, and stays a working planner.
    let moved = RunDir::create(scratch("mpo-moved")).unwrap();
    let report = train_task(
        &config(20, Some(clone_dir.clone())),
        moved.clone(),
        false,
        &StopFlag::new(),
    )
    .unwrap();
    let after = logits(&moved.root().join(MODEL_DIR));
    let change = after
        .iter()
        .zip(&start)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0f32, f32::max);
    println!(
        "planner MPO from the clone, difficulty 1: greedy solved {:.3} -> {:.3} of 200 held-out \
         levels, return {:.2} -> {:.2} ({} env / {} learner steps); largest logit change {change:.4}",
        report.before.success_rate,
        report.after.success_rate,
        report.before.mean_return,
        report.after.mean_return,
        report.counters.env_steps,
        report.counters.learner_steps,
    );
    assert!(change > 1e-3, "the policy moved by {change}");
    assert!(
        report.after.success_rate >= report.before.success_rate - 0.1,
        "fine-tuning lost {:.3} of the clone's solve rate",
        report.before.success_rate - report.after.success_rate
    );

    // A folder of another shape is refused before anything runs.
    let wide = DrcConfig {
        hidden: 24,
        ..shape.clone()
    };
    let other = scratch("mpo-wide");
    PlannerNet::init(wide, 1).unwrap().save(&other).unwrap();
    let e = train_task(
        &config(0, Some(other)),
        RunDir::create(scratch("mpo-refused")).unwrap(),
        false,
        &StopFlag::new(),
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("another shape"), "{e}");
}
