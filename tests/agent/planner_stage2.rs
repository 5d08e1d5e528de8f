//! The planner's stage 2 (Algorithm 1): the physical world in abstract time through the
//! learned controller. Its env is asynchronous (slots wait while others execute) and each
//! slot's planner steps depend only on its seed and its actions (alone equals in a batch);
//! a stage-2 run starts exactly where a stage-1 MPO run's checkpoint ended and keeps
//! training from there. The shipped controller executes the instructions.

use mujoban_agent::LearnedController;
use mujoban_agent::planner_stage2::{
    PhysicalPlannerEnv, Stage2Env, Stage2RunConfig, Stage2Task, train_planner_stage2,
};
use mujoban_learn::env::{BatchStep, VecTask};
use mujoban_learn::nn::DrcConfig;
use mujoban_learn::planner::{PlannerMpoConfig, PlannerNet};
use mujoban_learn::replay::RateLimiterConfig;
use mujoban_learn::run::{RunDir, RunLog, StopFlag};
use mujoban_learn::task::{MODEL_DIR, Task, TaskConfig, train_task};
use mujoban_learn::train::{LearnerConfig, TrainConfig};
use mujoban_levels::Difficulty;
use mujoban_levels::encoding::ABSTRACT_LEN;
use mujoban_sim::{EnvConfig, LevelSource};
use std::path::PathBuf;

fn controller_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("models/controller")
}

fn hard_world() -> EnvConfig {
    EnvConfig {
        level: LevelSource::Generated {
            difficulty: Difficulty::Hard,
        },
        ..EnvConfig::default()
    }
}

/// One planner step of a slot: its row after the step and the step's figures.
type Row = (Vec<f32>, f32, bool, bool, bool);

/// Runs `env` until slot 0 has taken `n` planner steps, each slot choosing its k-th
/// instruction as `(k + slot) % 5` and starting a new episode (seed from a fixed list) when
/// one ends. Returns slot 0's steps and how many calls left some slot idle.
fn slot0_steps(env: &mut PhysicalPlannerEnv, n: usize) -> (Vec<Row>, usize) {
    let b = env.batch();
    let mut obs = vec![0.0; b * ABSTRACT_LEN];
    let slots: Vec<usize> = (0..b).collect();
    let seeds: Vec<u64> = (0..b as u64).map(|i| 100 + i).collect();
    env.reset(&slots, &seeds, &mut obs).unwrap();
    let mut out = BatchStep::new(b, ABSTRACT_LEN);
    let mut taken = vec![0usize; b];
    let mut episodes = vec![0u64; b];
    let mut rows = Vec::new();
    let mut idle_calls = 0;
    while rows.len() < n {
        let actions: Vec<f32> = (0..b).map(|i| ((taken[i] + i) % 5) as f32).collect();
        env.step(&actions, &mut out).unwrap();
        idle_calls += out.idle.iter().any(|&x| x) as usize;
        assert!(out.idle.iter().any(|&x| !x), "every call ends some slot's step");
        obs.copy_from_slice(&out.obs);
        for i in 0..b {
            if out.idle[i] {
                continue;
            }
            taken[i] += 1;
            let row = &out.obs[i * ABSTRACT_LEN..(i + 1) * ABSTRACT_LEN];
            assert!(row.iter().all(|&v| v == 0.0 || v == 1.0), "a 0/1 abstract state");
            if i == 0 {
                rows.push((
                    row.to_vec(),
                    out.reward[i],
                    out.terminal[i],
                    out.truncated[i],
                    out.dropped[i],
                ));
            }
            if out.terminal[i] || out.truncated[i] || out.dropped[i] {
                episodes[i] += 1;
                env.reset(&[i], &[1000 * (i as u64 + 1) + episodes[i]], &mut obs)
                    .unwrap();
            }
        }
    }
    (rows, idle_calls)
}

#[test]
#[cfg_attr(
    mujoban_skip_gpu_tests,
    ignore = "needs a graphics adapter (MUJOBAN_SKIP_GPU_TESTS=1)"
)]
fn physical_planner_steps_are_asynchronous_and_a_slot_alone_equals_it_in_a_batch() {
    let controller = LearnedController::load(&controller_dir()).unwrap();
    let mut alone = PhysicalPlannerEnv::new(hard_world(), 1, controller.clone(), 0.01).unwrap();
    let mut batch = PhysicalPlannerEnv::new(hard_world(), 3, controller, 0.01).unwrap();
    let n = 16;
    let (a, idle_alone) = slot0_steps(&mut alone, n);
    let (b, idle_batch) = slot0_steps(&mut batch, n);
    assert_eq!(idle_alone, 0, "a single slot is never idle");
    assert!(
        idle_batch > 0,
        "slots of a batch wait for each other's instructions to end"
    );
    assert_eq!(a, b, "slot 0's planner steps do not depend on the other slots");
    assert!(
        alone.control_steps() > n as u64,
        "{} control steps for {n} instructions",
        alone.control_steps()
    );
    // The penalty is in every reward; a move that is neither a push onto nor off a pad nor a
    // solve earns exactly -0.01.
    assert!(
        a.iter().any(|r| r.1 == -0.01),
        "{:?}",
        a.iter().map(|r| r.1).collect::<Vec<_>>()
    );
    println!(
        "stage-2 env: {n} planner steps of slot 0 in {} control steps alone; {} timed out \
         (dropped) in the batch of 3; {idle_batch} of its calls left a slot idle",
        alone.control_steps(),
        batch.timeouts()
    );
}

fn tiny_net() -> DrcConfig {
    DrcConfig {
        encoder: vec![8],
        hidden: 8,
        fc: 16,
        ..DrcConfig::new(1, 1)
    }
}

fn train(env_steps: u64, min_size: u64, batch: usize) -> TrainConfig {
    TrainConfig {
        seed: 8,
        env_steps,
        n_step: 3,
        discount: 0.97,
        replay_capacity: 10_000,
        limiter: RateLimiterConfig {
            samples_per_insert: 1.0,
            min_size_to_sample: min_size,
            error_buffer: 1_000.0,
        },
        log_every: 5,
        checkpoint_minutes: 1e6,
        progress: false,
        learner: LearnerConfig {
            batch_size: batch,
            ..LearnerConfig::default()
        },
        ..TrainConfig::default()
    }
}

#[test]
#[cfg_attr(
    mujoban_skip_gpu_tests,
    ignore = "needs a graphics adapter (MUJOBAN_SKIP_GPU_TESTS=1)"
)]
fn stage_two_continues_a_stage_one_run_through_the_learned_controller() {
    // Stage 1: a short MPO run in the abstract game, from scratch.
    let stage1 = RunDir::create(crate::scratch("stage2-from")).unwrap();
    let s1 = train_task(
        &TaskConfig {
            task: Task::PlannerMpo {
                net: tiny_net(),
                env: PlannerMpoConfig {
                    batch: 16,
                    ..PlannerMpoConfig::default()
                },
            },
            train: train(800, 200, 32),
            eval_episodes: 20,
        },
        stage1.clone(),
        false,
        &StopFlag::new(),
    )
    .unwrap();
    let learned_before: u64 = RunLog::latest_checkpoint(&stage1)
        .unwrap()
        .json("learner")
        .unwrap();
    assert!(learned_before > 0);

    // Stage 2 from its checkpoint.
    let config = Stage2RunConfig {
        task: Stage2Task {
            kind: mujoban_agent::planner_stage2::KIND.into(),
            net: tiny_net(),
            env: Stage2Env {
                difficulty: Difficulty::Hard,
                batch: 4,
                time_limit: 4800,
                step_penalty: 0.01,
                init: stage1.root().to_path_buf(),
                controller: Some(controller_dir()),
            },
        },
        train: train(48, 24, 8),
        eval_episodes: 20,
    };
    let run = RunDir::create(crate::scratch("stage2-run")).unwrap();
    let report = train_planner_stage2(&config, run.clone(), false, &StopFlag::new()).unwrap();
    assert_eq!(
        (report.before.solved, report.before.mean_return),
        (s1.after.success_rate, s1.after.mean_return),
        "stage 2 starts as stage 1 ended"
    );
    let k = report.counters;
    assert!(k.env_steps >= 48 && k.learner_steps > 0, "{k:?}");
    assert!(report.control_steps > k.env_steps, "{report:?}");
    let learned_after: u64 = RunLog::latest_checkpoint(&run).unwrap().json("learner").unwrap();
    assert_eq!(
        learned_after,
        learned_before + k.learner_steps,
        "the learner's step count (and so its schedules) carries on from stage 1"
    );
    let model = PlannerNet::load(&run.root().join(MODEL_DIR)).unwrap();
    assert_eq!(model.config(), &tiny_net());

    // A larger budget continues the run from its checkpoint (every slot starts a fresh
    // episode: the physical world is not snapshotted).
    let mut longer = config.clone();
    longer.train.env_steps = 72;
    let resumed = train_planner_stage2(&longer, run.clone(), true, &StopFlag::new()).unwrap();
    let r = resumed.counters;
    assert!(
        r.env_steps >= 72 && r.learner_steps > k.learner_steps,
        "{k:?} then {r:?}"
    );
    assert!(r.episodes > k.episodes);
    println!(
        "stage 2 from stage 1: {} planner steps, {} control steps, {} timed out, {} learner steps",
        k.env_steps, report.control_steps, report.timeouts, k.learner_steps
    );
}
