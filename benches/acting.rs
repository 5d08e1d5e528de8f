//! The full acting loop (`cargo bench --bench acting`): a batched environment of 16 slots
//! under the instruction layer, stepped with the actions of a batched agent, env steps per
//! second end to end. `stand_in_pixels`: physics + scenes + egocentric 64x64 rendering +
//! read-back + a stand-in batched policy that reads every pixel; `network_pixels`: the same
//! loop with a controller-shaped burn network in the stand-in's place (the `cpu` ResNet, an
//! LSTM of 256, a Gaussian head; one batched forward of the 16 images per step, state
//! carried), so the network's share is the difference; `classical_physics`: the classical
//! agent (solver + scripted controller) on physics only; `oracle_learned_controller_16` and
//! `all_learned_16` the modular agents with learned modules (the latter: learned perception,
//! the shipped learned planner, the learned controller).

use std::time::Duration;

use burn::prelude::*;
use criterion::measurement::WallTime;
use criterion::{BenchmarkGroup, Criterion, Throughput, criterion_group, criterion_main};
use mujoban_agent::learned_controller::{ControllerNet, ControllerNetConfig, LearnedController};
use mujoban_agent::models::module_dir;
use mujoban_agent::perception::{Decode, Perception, PerceptionNet, PerceptionNetConfig};
use mujoban_agent::{Agent, LearnedPlanner, OraclePlanner, classical_agent};
use mujoban_learn::nn::input::images;
use mujoban_learn::nn::{CoreState, GaussianHeadConfig, ResNetConfig, ResNetLstmConfig};
use mujoban_render::{PixelConfig, PixelVecEnv};
use mujoban_sim::instruction::{CompletionSource, InstructionConfig, InstructionEnv};
use mujoban_sim::{Batch, BatchEnv, EnvConfig, VecEnv};

const SLOTS: usize = 16;

/// A stand-in for a pixel policy: per slot, the mean of each colour channel of the
/// egocentric image drives roll and steer (cheap, but it touches every byte like a network's
/// input conversion would).
fn stand_in_policy(batch: &Batch, actions: &mut [f32]) {
    let bytes = batch.egocentric_bytes();
    for (i, a) in actions.chunks_mut(2).enumerate() {
        let img = &batch.egocentric[i * bytes..(i + 1) * bytes];
        let mut sum = [0u32; 3];
        for px in img.chunks_exact(3) {
            sum[0] += px[0] as u32;
            sum[1] += px[1] as u32;
            sum[2] += px[2] as u32;
        }
        let n = (bytes / 3).max(1) as f32 * 255.0;
        a[0] = -(sum[0] as f32 / n);
        a[1] = sum[1] as f32 / n - sum[2] as f32 / n;
    }
}

/// 16 slots of the instruction layer over the pixel env (64x64 egocentric views), reset.
fn pixel_env(instructions: InstructionConfig) -> InstructionEnv<PixelVecEnv> {
    let vec = VecEnv::new(EnvConfig::default(), SLOTS).expect("vec env");
    let pixels = PixelVecEnv::new(vec, &PixelConfig::default()).unwrap_or_else(|e| panic!("{e}"));
    let mut env = InstructionEnv::new(pixels, instructions);
    env.reset(0).expect("reset");
    env
}

/// The `acting` group, measured per env step of the 16 slots.
fn acting_group(c: &mut Criterion) -> BenchmarkGroup<'_, WallTime> {
    let mut g = c.benchmark_group("acting");
    g.sample_size(10);
    g.warm_up_time(Duration::from_secs(1));
    g.measurement_time(Duration::from_secs(4));
    g.throughput(Throughput::Elements(SLOTS as u64));
    g
}

fn stand_in_pixels(c: &mut Criterion) {
    let mut env = pixel_env(InstructionConfig::default());
    let mut actions = vec![0.0f32; SLOTS * 2];
    let mut g = acting_group(c);
    g.bench_function("stand_in_pixels_16", |b| {
        b.iter(|| {
            stand_in_policy(env.batch(), &mut actions);
            env.step(&actions).expect("step").0.rewards[0]
        })
    });
    g.finish();
}

fn network_pixels(c: &mut Criterion) {
    let device = Device::flex();
    let torso = ResNetLstmConfig {
        encoder: ResNetConfig::cpu(),
        extra_inputs: 0,
        lstm_hidden: 256,
    }
    .init(&device)
    .expect("network");
    let head = GaussianHeadConfig {
        input: 256,
        ..Default::default()
    }
    .init(&device)
    .expect("head");
    let mut env = pixel_env(InstructionConfig::default());
    let mut state: Option<CoreState> = None;
    let mut g = acting_group(c);
    g.bench_function("network_pixels_16", |b| {
        b.iter(|| {
            let batch = env.batch();
            let (h, w) = batch.egocentric_size;
            let x = images(&batch.egocentric, SLOTS, h, w, &device).expect("images");
            let (features, next) = torso.step(x, None, state.take());
            state = Some(next);
            let actions: Vec<f32> = head
                .forward(features)
                .mean
                .into_data()
                .try_to_vec::<f32>()
                .expect("f32 actions");
            env.step(&actions).expect("step").0.rewards[0]
        })
    });
    g.finish();
}

fn classical_physics(c: &mut Criterion) {
    let vec = VecEnv::new(EnvConfig::default(), SLOTS).expect("vec env");
    let mut env = InstructionEnv::new(vec, InstructionConfig::default());
    env.reset(0).expect("reset");
    let mut agent = classical_agent();
    let mut actions = vec![0.0f32; SLOTS * env.env().action_dim()];
    let mut g = acting_group(c);
    g.bench_function("classical_physics_16", |b| {
        b.iter(|| {
            let (batch, instructions) = env.parts();
            agent.act(batch, instructions, &mut actions).expect("act");
            env.step(&actions).expect("step").0.rewards[0]
        })
    });
    g.finish();
}

/// The oracle planner + learned controller agent (`true/oracle/learned`) with the `cpu`
/// preset's network shape (untrained weights: the cost does not depend on them), its
/// completion predictor ending instructions, on 64x64 egocentric pixels.
fn oracle_learned_controller(c: &mut Criterion) {
    let net = ControllerNet::init(ControllerNetConfig::default(), 1).expect("network");
    let mut agent = LearnedController::new(net).into_agent(
        "true/oracle/learned",
        Box::new(|| Box::new(OraclePlanner::default())),
    );
    let mut env = pixel_env(InstructionConfig {
        completion: CompletionSource::External,
        ..InstructionConfig::default()
    });
    let mut actions = vec![0.0f32; SLOTS * env.env().action_dim()];
    let mut g = acting_group(c);
    g.bench_function("oracle_learned_controller_16", |b| {
        b.iter(|| {
            let (batch, instructions) = env.parts();
            agent.act(batch, instructions, &mut actions).expect("act");
            env.step(&actions).expect("step").0.rewards[0]
        })
    });
    g.finish();
}

/// The all-learned agent (`learned/learned/learned`): perception (the `cpu` preset's shape,
/// untrained weights: the cost does not depend on them; read by the consistent rule, as the
/// shipped `acting.toml` says) in front of the shipped learned
/// planner and the learned controller, on 64x64 egocentric pixels.
fn all_learned(c: &mut Criterion) {
    let planner = LearnedPlanner::load(&module_dir("planner")).expect("the shipped planner");
    let controller = ControllerNet::init(ControllerNetConfig::default(), 1).expect("network");
    let perception = PerceptionNet::init(PerceptionNetConfig::default(), 1).expect("network");
    let mut agent = LearnedController::new(controller)
        .into_agent(
            "learned/learned/learned",
            Box::new(move || Box::new(planner.clone())),
        )
        .with_perception(Perception::new(perception, Decode::Consistent));
    let mut env = pixel_env(InstructionConfig {
        completion: CompletionSource::External,
        ..InstructionConfig::default()
    });
    let mut actions = vec![0.0f32; SLOTS * env.env().action_dim()];
    let mut g = acting_group(c);
    g.bench_function("all_learned_16", |b| {
        b.iter(|| {
            let (batch, instructions) = env.parts();
            agent.act(batch, instructions, &mut actions).expect("act");
            env.step(&actions).expect("step").0.rewards[0]
        })
    });
    g.finish();
}

criterion_group!(
    benches,
    stand_in_pixels,
    network_pixels,
    classical_physics,
    oracle_learned_controller,
    all_learned
);
criterion_main!(benches);
