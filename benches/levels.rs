//! Benchmarks of the `levels` crate: abstract env steps/s, generator levels/s per difficulty,
//! our solver against the `soukoban` crate on the same levels, and Boxoban loading.
//!
//! Run with `cargo bench --bench levels` (figures in BENCHMARKS.md).

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use mujoban_levels::{
    Action, Collection, Difficulty, Level, LevelSource, SokobanEnv, SokobanEnvConfig, SolverConfig, generate,
    solve,
};
use std::hint::black_box;
use std::str::FromStr;
use std::sync::Arc;
use std::time::Duration;

fn levels(difficulty: Difficulty, n: u64) -> Vec<Level> {
    (0..n)
        .map(|s| generate(difficulty, 9_000_000 + s).expect("generates"))
        .collect()
}

fn abstract_env(c: &mut Criterion) {
    let level = generate(Difficulty::Hard, 1).unwrap();
    let mut env = SokobanEnv::new(
        LevelSource::Fixed(Arc::new(level.clone())),
        SokobanEnvConfig::default(),
    )
    .unwrap();
    // A fixed pseudo-random action sequence, so the bench measures the env and not an RNG.
    let mut x: u32 = 0x9e37_79b9;
    let actions: Vec<Action> = (0..4096)
        .map(|_| {
            x ^= x << 13;
            x ^= x >> 17;
            x ^= x << 5;
            Action::ALL[1 + (x % 4) as usize]
        })
        .collect();
    const STEPS: u64 = 1 << 16;
    let mut g = c.benchmark_group("abstract_env");
    g.throughput(Throughput::Elements(STEPS));
    g.bench_function("step_10x10_4_boxes", |b| {
        b.iter(|| {
            let mut reward = 0.0;
            for i in 0..STEPS as usize {
                let s = env.step(actions[i & 4095]);
                reward += s.reward;
                if s.solved || s.truncated {
                    env.reset_to(&level);
                }
            }
            black_box(reward)
        })
    });
    g.finish();
}

fn generator(c: &mut Criterion) {
    let mut g = c.benchmark_group("generator");
    g.sample_size(10).measurement_time(Duration::from_secs(3));
    for d in Difficulty::ALL {
        const N: u64 = 20;
        g.throughput(Throughput::Elements(N));
        let mut seed = 0;
        g.bench_with_input(BenchmarkId::new("difficulty", d.number()), &d, |b, &d| {
            b.iter(|| {
                for _ in 0..N {
                    seed += 1;
                    black_box(generate(d, seed).unwrap());
                }
            })
        });
    }
    g.finish();
}

fn solvers(c: &mut Criterion) {
    let set = levels(Difficulty::Hard, 50);
    let texts: Vec<String> = set.iter().map(|l| l.to_string()).collect();
    let config = SolverConfig::default();
    let mut g = c.benchmark_group("solver_50_hard_levels");
    g.sample_size(10).measurement_time(Duration::from_secs(5));
    g.throughput(Throughput::Elements(set.len() as u64));
    g.bench_function("mujoban_astar", |b| {
        b.iter(|| {
            for l in &set {
                black_box(solve(l, &config).solution().expect("solvable").pushes);
            }
        })
    });
    g.bench_function("soukoban_astar_push_optimal", |b| {
        b.iter(|| {
            for t in &texts {
                let map = soukoban::map::Map::from_str(t).expect("soukoban parses");
                let solver = soukoban::solver::Solver::new(map, soukoban::solver::Strategy::PushOptimal);
                black_box(
                    solver
                        .search(soukoban::solver::Algorithm::AStar)
                        .expect("solvable"),
                );
            }
        })
    });
    g.finish();
}

/// Loading a Boxoban-sized split: 900 files of 1000 10x10 levels, written once to a temporary
/// directory from 50 generated levels repeated (loading cost does not depend on content).
fn boxoban_load(c: &mut Criterion) {
    let dir = std::env::temp_dir().join("mujoban-bench-boxoban-900k");
    if !dir.join("899.txt").exists() {
        std::fs::create_dir_all(&dir).unwrap();
        let set = levels(Difficulty::Hard, 50);
        for f in 0..900 {
            let mut text = String::new();
            for i in 0..1000 {
                text.push_str(&format!("; {i}\n{}\n\n", set[(f * 1000 + i) % set.len()]));
            }
            std::fs::write(dir.join(format!("{f:03}.txt")), text).unwrap();
        }
    }
    let mut g = c.benchmark_group("boxoban_load");
    g.sample_size(10).measurement_time(Duration::from_secs(10));
    g.throughput(Throughput::Elements(900_000));
    g.bench_function("900k_levels", |b| {
        b.iter(|| black_box(Collection::load(&dir).unwrap().len()))
    });
    g.finish();
}

criterion_group!(benches, abstract_env, generator, solvers, boxoban_load);
criterion_main!(benches);
