//! Benchmarks of the `render` crate: egocentric 64x64 frames per second for one view and for
//! batches, and env steps per second of a `PixelVecEnv` (physics, scenes, rendering and
//! read-back end to end). Throughput is reported per frame / per env step.
//!
//! `cargo bench --bench render`; `MUJOBAN_BENCH_BATCHES=256,1024` adds batch sizes (for
//! GPUs). Kept short for 2-core machines: 10 samples, 3 s of measurement per case.

use std::time::Duration;

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use mujoban_render::{PixelConfig, PixelVecEnv, Renderer, RendererConfig};
use mujoban_sim::{Env, EnvConfig, Scene, VecEnv};

/// Start-state scenes of `n` episodes (distinct generated 10x10 levels, headings, looks).
fn scenes(n: usize) -> Vec<Scene> {
    let mut env = Env::new(EnvConfig::default()).expect("env");
    (0..n as u64)
        .map(|seed| {
            env.reset(seed).expect("reset");
            env.scene().expect("scene after reset")
        })
        .collect()
}

fn batches(default: &[usize]) -> Vec<usize> {
    let mut b = default.to_vec();
    if let Ok(extra) = std::env::var("MUJOBAN_BENCH_BATCHES") {
        b.extend(extra.split(',').filter_map(|s| s.trim().parse::<usize>().ok()));
    }
    b
}

fn ego_frames(c: &mut Criterion) {
    let sizes = batches(&[1, 16, 64]);
    let max = sizes.iter().copied().max().unwrap_or(1);
    let scenes = scenes(max);
    let mut renderer = Renderer::new(RendererConfig {
        batch_capacity: max,
        ..RendererConfig::default()
    })
    .unwrap_or_else(|e| panic!("{e}"));
    eprintln!("adapter: {}", renderer.adapter());
    let mut group = c.benchmark_group("render/ego_64x64");
    group.sample_size(10);
    group.warm_up_time(Duration::from_secs(1));
    group.measurement_time(Duration::from_secs(3));
    for &b in &sizes {
        let mut out = vec![0u8; b * renderer.image_bytes()];
        group.throughput(Throughput::Elements(b as u64));
        group.bench_with_input(BenchmarkId::new("batch", b), &b, |bench, &b| {
            bench.iter(|| renderer.render_egocentric_into(&scenes[..b], &mut out).unwrap())
        });
    }
    group.finish();
}

fn pixel_env_steps(c: &mut Criterion) {
    let mut group = c.benchmark_group("render/pixel_vec_env");
    group.sample_size(10);
    group.warm_up_time(Duration::from_secs(1));
    group.measurement_time(Duration::from_secs(3));
    for b in batches(&[16, 64]) {
        let vec = VecEnv::new(EnvConfig::default(), b).expect("vec env");
        let mut env = PixelVecEnv::new(vec, &PixelConfig::default()).unwrap_or_else(|e| panic!("{e}"));
        env.reset(0).expect("reset");
        // A fixed, varied action per slot: roll forward while turning.
        let actions: Vec<f32> = (0..b)
            .flat_map(|i| [-1.0, ((i * 37 % 17) as f32 / 8.0) - 1.0])
            .collect();
        group.throughput(Throughput::Elements(b as u64));
        group.bench_with_input(BenchmarkId::new("ego_steps", b), &b, |bench, _| {
            bench.iter(|| env.step(&actions).expect("step").rewards[0])
        });
    }
    group.finish();
}

criterion_group!(benches, ego_frames, pixel_env_steps);
criterion_main!(benches);
