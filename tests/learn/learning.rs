//! Proof that the learners learn (issue 10, item 9), and that a resumed run equals an
//! uninterrupted one. Each test is a tiny-budget training run on the CPU (`flex`) backend;
//! run them in release: `cargo test --release --test integration learn::`.
//!
//! Every figure printed is asserted. Evaluations use seeds with bit 63 set, which training
//! never draws.

use super::params;
use burn::prelude::*;
use mujoban_learn::env::{ActionSpace, FakeEnv, PointMass, PointMassConfig, SokobanBatch, VecTask};
use mujoban_learn::mpo::{Duals, MpoConfig};
use mujoban_learn::replay::RateLimiterConfig;
use mujoban_learn::run::{CheckpointReader, Metric, RunDir, StopFlag, plot, read_metrics};
use mujoban_learn::train::{
    ContinuousLearner, Critic, DiscreteLearner, GaussianPolicy, Learner, LearnerConfig, TrainConfig, Trainer,
    evaluate,
};
use mujoban_levels::{Difficulty, LevelSource, RewardConfig};
use std::time::Instant;

fn scratch(name: &str) -> std::path::PathBuf {
    crate::scratch(&format!("learning-{name}"))
}

fn point_mass_config(seed: u64, env_steps: u64) -> TrainConfig {
    TrainConfig {
        seed,
        env_steps,
        n_step: 3,
        discount: 0.95,
        replay_capacity: 100_000,
        limiter: RateLimiterConfig {
            samples_per_insert: 8.0,
            min_size_to_sample: 500,
            error_buffer: 2000.0,
        },
        actor_update_period: 1,
        log_every: 50,
        checkpoint_minutes: 0.0,
        keep_checkpoints: 2,
        progress: false,
        threaded: false,
        learner: LearnerConfig {
            hidden: vec![64, 64],
            layer_norm: true,
            policy_lr: 1e-3,
            critic_lr: 1e-3,
            dual_lr: 1e-2,
            grad_clip: 40.0,
            target_update_period: 25,
            batch_size: 128,
            policy_delay: 0,
            init_std: 0.7,
            min_std: 1e-3,
            mpo: MpoConfig {
                epsilon: 0.1,
                epsilon_mean: 0.01,
                epsilon_std: 1e-4,
                action_samples: 16,
                init_temperature: 1.0,
                init_alpha_mean: 1.0,
                init_alpha_std: 10.0,
            },
        },
    }
}

fn point_mass_learner(config: &TrainConfig, env: &PointMass) -> ContinuousLearner {
    let spec = env.spec();
    let ActionSpace::Continuous { dim, low, high } = spec.action else {
        unreachable!()
    };
    ContinuousLearner::new(
        config.learner.clone(),
        spec.obs_dim,
        dim,
        (low, high),
        config.seed,
        &Device::flex(),
    )
    .unwrap()
}

/// Continuous MPO on the 2-D point mass (16 slots, 30 steps an episode, reward minus the
/// distance to the goal). Staying put scores about -31 (30 times the mean start distance
/// 1.04), heading straight at the goal at full speed about -6.2 (both expected over start and
/// goal). After 64k env steps the greedy policy must score above -9 and end within the goal
/// radius (0.1) in at least 90% of 256 held-out episodes; the untrained one below -15.
#[test]
fn continuous_mpo_reaches_the_goal() {
    let t0 = Instant::now();
    let config = point_mass_config(1, 64_000);
    let env_config = PointMassConfig {
        batch: 16,
        ..PointMassConfig::default()
    };
    let env = PointMass::new(env_config).unwrap();
    let learner = point_mass_learner(&config, &env);
    let run = RunDir::create(scratch("point-mass")).unwrap();
    run.save_config(&config).unwrap();
    let mut trainer = Trainer::new(config.clone(), env, learner, Some(run.clone())).unwrap();
    let counters = trainer.run(u64::MAX, &StopFlag::new()).unwrap();
    let mut eval_env = PointMass::new(env_config).unwrap();
    let untrained = point_mass_learner(&config, &eval_env).snapshot();
    let before = evaluate(&mut eval_env, &untrained, 256, 0).unwrap();
    let after = evaluate(&mut eval_env, trainer.policy(), 256, 0).unwrap();
    let png = plot(&run).unwrap();
    println!(
        "point mass: return {:.2} -> {:.2}, success {:.3} -> {:.3}, {} env / {} learner steps, {:.1} s",
        before.mean_return,
        after.mean_return,
        before.success_rate,
        after.success_rate,
        counters.env_steps,
        counters.learner_steps,
        t0.elapsed().as_secs_f64()
    );
    assert!(
        after.mean_return > -9.0,
        "mean return {:.2}, want > -9",
        after.mean_return
    );
    assert!(
        after.success_rate >= 0.9,
        "success {:.3}, want >= 0.9",
        after.success_rate
    );
    assert!(
        before.mean_return < -15.0,
        "the untrained policy scores {:.2}, the task is not trivial",
        before.mean_return
    );
    assert!(png.exists());
}

/// The threaded loop (learner on its own thread, actors on the main one) learns the same task,
/// checkpoints between its segments (every 0.05 minutes here), and resumes. Its runs depend on
/// timing, so the bar has margin: the return bar of the deterministic test (> -9; untrained
/// < -15, straight at the goal -6.2) and half the episodes ending within the goal radius (one
/// run measured -5.82 and 0.84).
#[test]
fn threaded_mpo_reaches_the_goal_and_resumes() {
    let mut config = point_mass_config(1, 64_000);
    config.threaded = true;
    config.checkpoint_minutes = 0.05;
    let env_config = PointMassConfig {
        batch: 16,
        ..PointMassConfig::default()
    };
    let env = PointMass::new(env_config).unwrap();
    let learner = point_mass_learner(&config, &env);
    let run = RunDir::create(scratch("point-mass-threaded")).unwrap();
    run.save_config(&config).unwrap();
    let mut trainer = Trainer::new(config.clone(), env, learner, Some(run.clone())).unwrap();
    let t0 = Instant::now();
    let counters = trainer.run(u64::MAX, &StopFlag::new()).unwrap();
    let wall = t0.elapsed().as_secs_f64();
    trainer.checkpoint().unwrap();
    let mut eval_env = PointMass::new(env_config).unwrap();
    let after = evaluate(&mut eval_env, trainer.policy(), 256, 0).unwrap();
    println!(
        "point mass, threaded: return {:.2}, success {:.3}, {} env / {} learner steps, {wall:.1} s",
        after.mean_return, after.success_rate, counters.env_steps, counters.learner_steps
    );
    assert!(
        after.mean_return > -9.0,
        "mean return {:.2}, want > -9",
        after.mean_return
    );
    assert!(
        after.success_rate >= 0.5,
        "success {:.3}, want >= 0.5",
        after.success_rate
    );
    assert!(counters.learner_steps > 0 && counters.env_steps >= 64_000);
    drop(trainer);
    let env = PointMass::new(env_config).unwrap();
    let learner = point_mass_learner(&config, &env);
    let resumed = Trainer::resume(config, env, learner, RunDir::open(run.root()).unwrap()).unwrap();
    assert_eq!(resumed.counters().env_steps, counters.env_steps);
    assert_eq!(resumed.counters().learner_steps, counters.learner_steps);
}

fn sokoban_env(batch: usize, max_steps: u32) -> SokobanBatch {
    SokobanBatch::new(
        LevelSource::Generated(Difficulty::Easy),
        RewardConfig::default(),
        max_steps,
        batch,
    )
    .unwrap()
}

/// Discrete MPO on `SokobanEnv` difficulty 1 (5x5, one box; reward +1 box on target, +10
/// solved; 40 steps an episode), 10x10x4 observations into MLPs. The greedy policy must solve
/// at least 95% of 400 held-out levels (evaluation seeds, bit 63 set) within 40 steps.
#[test]
fn discrete_mpo_solves_sokoban_difficulty_1() {
    let t0 = Instant::now();
    let max_steps = 40;
    let config = TrainConfig {
        seed: 7,
        env_steps: 80_000,
        n_step: 3,
        discount: 0.95,
        replay_capacity: 100_000,
        limiter: RateLimiterConfig {
            samples_per_insert: 8.0,
            min_size_to_sample: 1000,
            error_buffer: 4000.0,
        },
        actor_update_period: 1,
        log_every: 100,
        checkpoint_minutes: 0.0,
        keep_checkpoints: 1,
        progress: false,
        threaded: false,
        learner: LearnerConfig {
            hidden: vec![128, 128],
            policy_lr: 1e-3,
            critic_lr: 1e-3,
            target_update_period: 25,
            batch_size: 128,
            mpo: MpoConfig {
                epsilon: 0.1,
                epsilon_mean: 0.01,
                init_temperature: 1.0,
                init_alpha_mean: 1.0,
                ..MpoConfig::default()
            },
            ..LearnerConfig::default()
        },
    };
    let env = sokoban_env(16, max_steps);
    let spec = env.spec();
    let ActionSpace::Discrete(actions) = spec.action else {
        unreachable!()
    };
    let learner = DiscreteLearner::new(
        config.learner.clone(),
        spec.obs_dim,
        actions,
        config.seed,
        &Device::flex(),
    )
    .unwrap();
    let untrained = learner.snapshot();
    let run = RunDir::create(scratch("sokoban")).unwrap();
    run.save_config(&config).unwrap();
    let mut trainer = Trainer::new(config, env, learner, Some(run.clone())).unwrap();
    let counters = trainer.run(u64::MAX, &StopFlag::new()).unwrap();
    let mut eval_env = sokoban_env(16, max_steps);
    let before = evaluate(&mut eval_env, &untrained, 400, 0).unwrap();
    let after = evaluate(&mut eval_env, trainer.policy(), 400, 0).unwrap();
    let lines = read_metrics(&run.metrics()).unwrap();
    let train_success = lines
        .last()
        .and_then(|l| l.values.get(&Metric::Success))
        .copied()
        .unwrap_or(f64::NAN);
    println!(
        "sokoban d1: held-out success {:.4} -> {:.4} (mean length {:.1}), last training success {:.3}, {} env / {} learner steps, {:.1} s",
        before.success_rate,
        after.success_rate,
        after.mean_length,
        train_success,
        counters.env_steps,
        counters.learner_steps,
        t0.elapsed().as_secs_f64()
    );
    assert!(
        after.success_rate >= 0.95,
        "held-out success {:.4}, want >= 0.95",
        after.success_rate
    );
    assert!(
        before.success_rate < 0.5,
        "untrained greedy success {:.3}: the task is not trivial",
        before.success_rate
    );
    assert!(train_success.is_finite(), "training success was logged");
}

/// Discrete MPO on the fake env (repeat the one-hot cue; random scores 1/5 a step): the greedy
/// policy must earn at least 0.95 per step after 6k env steps.
#[test]
fn discrete_mpo_learns_the_fake_env() {
    let config = TrainConfig {
        seed: 3,
        env_steps: 6_000,
        n_step: 1,
        discount: 0.9,
        replay_capacity: 10_000,
        limiter: RateLimiterConfig {
            samples_per_insert: 8.0,
            min_size_to_sample: 200,
            error_buffer: 1000.0,
        },
        log_every: 1000,
        checkpoint_minutes: 0.0,
        learner: LearnerConfig {
            hidden: vec![32],
            policy_lr: 3e-3,
            critic_lr: 3e-3,
            target_update_period: 20,
            batch_size: 64,
            mpo: MpoConfig {
                epsilon_mean: 0.05,
                init_temperature: 1.0,
                init_alpha_mean: 1.0,
                ..MpoConfig::default()
            },
            ..LearnerConfig::default()
        },
        ..TrainConfig::default()
    };
    let env = FakeEnv::new(8, 3, 10, ActionSpace::Discrete(5)).unwrap();
    let learner = DiscreteLearner::new(config.learner.clone(), 3, 5, config.seed, &Device::flex()).unwrap();
    let mut trainer = Trainer::new(config, env, learner, None).unwrap();
    trainer.run(u64::MAX, &StopFlag::new()).unwrap();
    let mut eval_env = FakeEnv::new(8, 3, 10, ActionSpace::Discrete(5)).unwrap();
    let r = evaluate(&mut eval_env, trainer.policy(), 64, 0).unwrap();
    let per_step = r.mean_return / r.mean_length;
    println!("fake env: reward per step {per_step:.3} (random 0.2)");
    assert!(per_step >= 0.95, "reward per step {per_step:.3}, want >= 0.95");
}

/// The networks and duals of the latest checkpoint in `run` (as parameter values) and the
/// bytes of its replay, adder, actor and env files and of its metrics window (wall time aside).
fn checkpoint_contents(run: &RunDir, config: &TrainConfig) -> (Vec<Vec<Vec<f32>>>, Vec<Vec<u8>>) {
    let r = CheckpointReader::latest(run).unwrap().unwrap();
    let dev = Device::flex().autodiff();
    let l = &config.learner;
    let policy = || GaussianPolicy::new(4, 2, &l.hidden, l.layer_norm, l.init_std, l.min_std, &dev).unwrap();
    let critic = || Critic::new(4, 2, &l.hidden, l.layer_norm, &dev).unwrap();
    let nets = vec![
        params(&r.module("policy", policy()).unwrap()),
        params(&r.module("target_policy", policy()).unwrap()),
        params(&r.module("actor_policy", policy()).unwrap()),
        params(&r.module("critic", critic()).unwrap()),
        params(&r.module("target_critic", critic()).unwrap()),
        params(&r.module("duals", Duals::new(&l.mpo, &dev)).unwrap()),
    ];
    let mut files: Vec<Vec<u8>> = ["replay.bin", "adder.json", "actor.json", "env.bin"]
        .iter()
        .map(|f| r.bytes(f).unwrap())
        .collect();
    // The metrics window, less its wall-clock mark.
    let mut window: serde_json::Value = serde_json::from_slice(&r.bytes("window.json").unwrap()).unwrap();
    window.as_object_mut().unwrap().remove("wall_at").unwrap();
    files.push(window.to_string().into_bytes());
    (nets, files)
}

/// The deterministic loop interrupted by a stop request after 2400 env steps, then resumed
/// from its checkpoint in a fresh trainer, ends at 4800 env steps bit for bit where an
/// uninterrupted run ends: every network, target, actor snapshot and dual, the replay with its
/// generator and limiter, the adder, the actor's generator and observations, the env's state,
/// the counters and the metrics lines (rates and wall time aside).
#[test]
fn resumed_run_equals_uninterrupted_run() {
    let mut config = point_mass_config(11, 4800);
    config.learner.hidden = vec![32, 32];
    config.learner.batch_size = 32;
    config.learner.mpo.action_samples = 4;
    config.limiter.min_size_to_sample = 200;
    config.log_every = 20;
    let env_config = PointMassConfig {
        batch: 8,
        ..PointMassConfig::default()
    };
    let build = || {
        let env = PointMass::new(env_config).unwrap();
        let learner = point_mass_learner(&config, &env);
        (env, learner)
    };

    let whole = RunDir::create(scratch("whole")).unwrap();
    whole.save_config(&config).unwrap();
    let (env, learner) = build();
    let mut t = Trainer::new(config.clone(), env, learner, Some(whole.clone())).unwrap();
    t.checkpoint().unwrap(); // a checkpoint changes nothing the loop computes
    let initial = checkpoint_contents(&whole, &config).0[0].clone();
    let end_whole = t.run(u64::MAX, &StopFlag::new()).unwrap();
    t.checkpoint().unwrap();
    drop(t);

    let split = RunDir::create(scratch("split")).unwrap();
    split.save_config(&config).unwrap();
    let (env, learner) = build();
    let mut t = Trainer::new(config.clone(), env, learner, Some(split.clone())).unwrap();
    let half = t.run(2400, &StopFlag::new()).unwrap();
    let stop = StopFlag::new();
    stop.raise();
    t.run(u64::MAX, &stop).unwrap(); // a raised flag checkpoints and returns at once
    drop(t);
    let reopened = RunDir::open(split.root()).unwrap();
    let loaded: TrainConfig = reopened.load_config().unwrap();
    assert_eq!(loaded, config, "the saved config reads back");
    let (env, learner) = build();
    let mut t = Trainer::resume(loaded, env, learner, reopened).unwrap();
    assert_eq!(t.counters().env_steps, half.env_steps);
    let end_split = t.run(u64::MAX, &StopFlag::new()).unwrap();
    t.checkpoint().unwrap();
    drop(t);

    let strip = |c: mujoban_learn::train::Counters| (c.env_steps, c.learner_steps, c.episodes);
    println!(
        "determinism: interrupted at {:?}, both end at {:?}",
        strip(half),
        strip(end_whole)
    );
    assert!(
        half.learner_steps > 0 && end_whole.learner_steps > half.learner_steps,
        "learning happened on both sides of the cut"
    );
    assert_eq!(strip(end_whole), strip(end_split));
    let (nets_a, files_a) = checkpoint_contents(&whole, &config);
    let (nets_b, files_b) = checkpoint_contents(&split, &config);
    assert_ne!(nets_a[0], initial, "the policy trained");
    assert_eq!(nets_a, nets_b, "networks and duals differ");
    let names = ["replay.bin", "adder.json", "actor.json", "env.bin", "window.json"];
    for ((a, b), name) in files_a.iter().zip(&files_b).zip(names) {
        assert!(a == b, "{name} differs ({} vs {} bytes)", a.len(), b.len());
    }
    let metrics = |run: &RunDir| {
        read_metrics(&run.metrics())
            .unwrap()
            .into_iter()
            .map(|mut l| {
                l.wall_s = 0.0;
                l.values.remove(&Metric::EnvStepsPerS);
                l.values.remove(&Metric::LearnerStepsPerS);
                l
            })
            .collect::<Vec<_>>()
    };
    let (ma, mb) = (metrics(&whole), metrics(&split));
    assert!(ma.len() >= 10, "{} metrics lines", ma.len());
    assert_eq!(ma, mb, "metrics lines differ");
}
