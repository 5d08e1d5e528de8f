//! Physics-only control steps/s of the peg Mujoban world (`cargo bench --bench sim`).
//!
//! Scenario: one generated difficulty-5 level (10x10, 4 boxes) with pegs, the rolling ball under
//! a uniform random policy holding each action for 5 steps (0.25 s), default physics
//! (1/60 s substeps). `single_env`: one `Env::step_info` per iteration (no observation).
//! `vec_env_2_threads`: a `VecEnv` of 16 on a 2-thread rayon pool, one batched step per
//! iteration, throughput counted in env steps; `_obs` also writes every observation buffer.

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use mujoban_sim::{Env, EnvConfig, LevelSource, RandomPolicy, VecEnv};
use std::hint::black_box;

/// One generated difficulty-5 level (10x10, 4 boxes), fixed so that resets (every 900 steps)
/// rebuild the world without re-running the generator (~11 ms a level, measured separately).
fn config() -> EnvConfig {
    let level = mujoban_levels::generate(mujoban_levels::Difficulty::Hard, 1).unwrap();
    EnvConfig {
        level: LevelSource::Inline {
            text: level.to_string(),
        },
        ..EnvConfig::default()
    }
}

fn single_env(c: &mut Criterion) {
    let mut env = Env::new(config()).unwrap();
    env.reset(1).unwrap();
    let mut policy = RandomPolicy::new(1, 2, 5);
    let mut g = c.benchmark_group("sim");
    g.throughput(Throughput::Elements(1));
    g.bench_function("single_env", |b| {
        b.iter(|| black_box(env.step_info(policy.act()).unwrap()))
    });
    g.finish();
}

fn vec_env(c: &mut Criterion, obs: bool) {
    let pool = rayon::ThreadPoolBuilder::new().num_threads(2).build().unwrap();
    let n = 16;
    let mut env = VecEnv::new(config(), n).unwrap();
    env.set_write_observations(obs);
    env.reset(1).unwrap();
    let mut policies: Vec<RandomPolicy> = (0..n).map(|i| RandomPolicy::new(i as u64, 2, 5)).collect();
    let mut actions = vec![0.0f32; n * 2];
    let mut g = c.benchmark_group("sim");
    g.throughput(Throughput::Elements(n as u64));
    let name = if obs {
        "vec_env_2_threads_obs"
    } else {
        "vec_env_2_threads"
    };
    g.bench_function(name, |b| {
        b.iter(|| {
            for (a, p) in actions.chunks_mut(2).zip(&mut policies) {
                a.copy_from_slice(p.act());
            }
            pool.install(|| black_box(env.step(&actions).unwrap().rewards[0]))
        })
    });
    g.finish();
}

fn vec_env_physics(c: &mut Criterion) {
    vec_env(c, false);
}

fn vec_env_obs(c: &mut Criterion) {
    vec_env(c, true);
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(20).measurement_time(std::time::Duration::from_secs(5));
    targets = single_env, vec_env_physics, vec_env_obs
}
criterion_main!(benches);
