//! Learner steps (forward + backward + Adam) and acting calls of the networks on burn `flex`:
//! the ResNet-LSTM controller torso with a Gaussian head at the paper's size, the old CPU
//! size and the shipped controller's preset shape and batch; DRC(3, 3) / DRC(1, 1) planners
//! and the planner preset's; one discrete MPO learner step (policy and critic both DRCs,
//! targets included) at the planner's MPO presets' shapes and batches; and perception's frame
//! processor (ResNet feature map + geometry-aware cell attention) at its preset's shape and
//! batch. Throughput is in samples (frames or states).
//!
//! `cargo bench -p mujoban-learn --bench nets`; `RAYON_NUM_THREADS` sets flex's threads.

use std::hint::black_box;
use std::time::Duration;

use burn::module::Module;
use burn::optim::{AdamConfig, GradientsParams};
use burn::tensor::{Device, Distribution, Tensor};
use criterion::measurement::WallTime;
use criterion::{BenchmarkGroup, BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use mujoban_learn::nn::{
    CellAttention, CellAttentionConfig, DiagGaussian, Drc, DrcConfig, GaussianHead, GaussianHeadConfig,
    ResNet, ResNetConfig, ResNetLstm, ResNetLstmConfig,
};
use mujoban_learn::replay::TransitionBatch;
use mujoban_learn::task::{Task, TaskConfig};
use mujoban_learn::train::{DiscreteLearner, DiscreteNetConfig, Learner};

/// Sequences x steps of a ResNet-LSTM learner batch.
const SEQ_BATCH: [usize; 2] = [16, 8];
/// States per DRC learner batch.
const DRC_BATCH: usize = 64;
/// Vector inputs of the controller: instruction one-hot (5), proprioception (stand-in: 6),
/// previous completion (1).
const EXTRA: usize = 12;

#[derive(Module, Debug)]
struct Controller {
    torso: ResNetLstm,
    head: GaussianHead,
}

/// One controller-shaped network of the bench: its encoder, vector inputs, LSTM width and
/// learner batch (sequences x steps).
struct ControllerShape {
    name: &'static str,
    encoder: ResNetConfig,
    extra: usize,
    lstm: usize,
    batch: [usize; 2],
}

/// The shipped controller's shape and learner batch, read from its last DAgger stage's preset
/// (`[task.net]`, `[task.net.encoder]`, `[task.dagger]`), so the bench follows the preset.
fn controller_preset() -> ControllerShape {
    let preset: toml::Table = include_str!("../../../presets/controller-cpu-stage4.toml")
        .parse()
        .expect("the shipped preset parses");
    let task = &preset["task"];
    let net = &task["net"];
    let dagger = &task["dagger"];
    let int = |v: &toml::Value| v.as_integer().expect("an integer field") as usize;
    ControllerShape {
        name: "controller_cpu_preset",
        encoder: net["encoder"].clone().try_into().expect("a ResNet config"),
        // The controller's vector inputs (`mujoban_agent::learned_controller` FEATURES).
        extra: 24,
        lstm: int(&net["lstm_hidden"]),
        batch: [int(&dagger["batch_windows"]), int(&dagger["window"])],
    }
}

impl Controller {
    fn new(shape: &ControllerShape, device: &Device) -> Self {
        let torso = ResNetLstmConfig {
            encoder: shape.encoder.clone(),
            extra_inputs: shape.extra,
            lstm_hidden: shape.lstm,
        }
        .init(device)
        .unwrap();
        let head = GaussianHeadConfig {
            input: shape.lstm,
            ..Default::default()
        }
        .init(device)
        .unwrap();
        Self { torso, head }
    }

    fn act(&self, images: Tensor<4>, extra: Tensor<2>) -> DiagGaussian {
        let (x, _) = self.torso.step(images, Some(extra), None);
        self.head.forward(x)
    }
}

/// A criterion group of 10 samples after 1 s of warm-up, measured for `seconds`: these steps
/// take tens of milliseconds to seconds each.
fn small_group<'a>(c: &'a mut Criterion, name: &str, seconds: u64) -> BenchmarkGroup<'a, WallTime> {
    let mut group = c.benchmark_group(name);
    group
        .sample_size(10)
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(seconds));
    group
}

fn controllers(c: &mut Criterion) {
    let mut group = small_group(c, "resnet_lstm", 8);
    let shapes = [
        ControllerShape {
            name: "paper",
            encoder: ResNetConfig::default(),
            extra: EXTRA,
            lstm: 256,
            batch: SEQ_BATCH,
        },
        ControllerShape {
            name: "cpu",
            encoder: ResNetConfig::cpu(),
            extra: EXTRA,
            lstm: 256,
            batch: SEQ_BATCH,
        },
        controller_preset(),
    ];
    for shape in &shapes {
        let name = shape.name;
        let [h, w] = shape.encoder.image_size;
        let train = Device::flex().autodiff();
        let [b, t] = shape.batch;
        let images = Tensor::<5>::random([b, t, 3, h, w], Distribution::Uniform(0.0, 1.0), &train);
        let extra = Tensor::<3>::random([b, t, shape.extra], Distribution::Normal(0.0, 1.0), &train);
        let actions = Tensor::<2>::random([b * t, 2], Distribution::Uniform(-1.0, 1.0), &train);
        let mut net = Some(Controller::new(shape, &train));
        let mut opt = AdamConfig::new().init();
        group.throughput(Throughput::Elements((b * t) as u64));
        group.bench_function(
            BenchmarkId::new(format!("{name}/learner_step"), format!("{b}x{t}")),
            |bench| {
                bench.iter(|| {
                    let model = net.take().unwrap();
                    let (x, _) = model
                        .torso
                        .forward(images.clone(), Some(extra.clone()), None, None);
                    let dist = model.head.forward(x.reshape([(b * t) as i32, -1]));
                    let loss = dist.log_prob(actions.clone()).mean().neg();
                    let grads = GradientsParams::from_grads(loss.backward(), &model);
                    net = Some(opt.step(1e-4, model, grads));
                })
            },
        );
        let act_device = Device::flex();
        let model = Controller::new(shape, &act_device);
        for batch in [1, 16] {
            let images = Tensor::<4>::random([batch, 3, h, w], Distribution::Uniform(0.0, 1.0), &act_device);
            let extra = Tensor::<2>::zeros([batch, shape.extra], &act_device);
            group.throughput(Throughput::Elements(batch as u64));
            group.bench_function(BenchmarkId::new(format!("{name}/act"), batch), |bench| {
                bench.iter(|| {
                    let mean: Vec<f32> = model
                        .act(images.clone(), extra.clone())
                        .mean
                        .into_data()
                        .try_into_vec_as::<f32>()
                        .unwrap();
                    black_box(mean)
                })
            });
        }
    }
    group.finish();
}

fn planners(c: &mut Criterion) {
    let mut group = small_group(c, "drc", 6);
    // The paper's widths at DRC(3, 3) and DRC(1, 1), and the planner's `cpu` preset at its
    // own learner batch (read from the preset, so the bench follows it).
    let preset = TaskConfig::from_toml(
        include_str!("../../../presets/planner-cpu.toml"),
        "planner-cpu.toml",
    )
    .expect("the shipped preset parses");
    let Task::Planner { net: cpu, dagger } = preset.task else {
        panic!("presets/planner-cpu.toml is a planner task")
    };
    let nets = [
        ("drc_3_3".to_string(), DrcConfig::new(3, 3), DRC_BATCH),
        ("drc_1_1".to_string(), DrcConfig::new(1, 1), DRC_BATCH),
        (
            "planner_cpu_drc_1_4_16ch_readout".to_string(),
            cpu,
            dagger.batch_size,
        ),
    ];
    for (name, config, learner_batch) in nets {
        let [gh, gw] = config.grid;
        let train = Device::flex().autodiff();
        let states = Tensor::<4>::random([learner_batch, 4, gh, gw], Distribution::Bernoulli(0.3), &train);
        let mut net: Option<Drc> = Some(config.init(&train).unwrap());
        let mut opt = AdamConfig::new().init();
        group.throughput(Throughput::Elements(learner_batch as u64));
        group.bench_function(
            BenchmarkId::new(format!("{name}/learner_step"), learner_batch),
            |bench| {
                bench.iter(|| {
                    let model = net.take().unwrap();
                    let out = model.forward(states.clone());
                    let loss = out.logits.powf_scalar(2.0).mean() + out.q.powf_scalar(2.0).mean();
                    let grads = GradientsParams::from_grads(loss.backward(), &model);
                    net = Some(opt.step(1e-4, model, grads));
                })
            },
        );
        let act_device = Device::flex();
        let model = config.init(&act_device).unwrap();
        for batch in [1, 16] {
            let states = Tensor::<4>::random([batch, 4, gh, gw], Distribution::Bernoulli(0.3), &act_device);
            group.throughput(Throughput::Elements(batch as u64));
            group.bench_function(BenchmarkId::new(format!("{name}/act"), batch), |bench| {
                bench.iter(|| {
                    let logits: Vec<f32> = model
                        .forward(states.clone())
                        .logits
                        .into_data()
                        .try_into_vec_as::<f32>()
                        .unwrap();
                    black_box(logits)
                })
            });
        }
    }
    group.finish();
}

/// One discrete MPO learner step with DRC policy and critic, at the shape and batch of the
/// planner's `cpu-mpo` (fine-tuning) and `paper` presets, read from the presets.
fn planner_mpo(c: &mut Criterion) {
    let mut group = small_group(c, "planner_mpo", 8);
    let presets = [
        ("cpu_mpo", include_str!("../../../presets/planner-cpu-mpo.toml")),
        ("paper", include_str!("../../../presets/planner-paper.toml")),
    ];
    for (name, text) in presets {
        let preset = TaskConfig::from_toml(text, name).expect("the shipped preset parses");
        let Task::PlannerMpo { net, .. } = preset.task else {
            panic!("the {name} preset is a planner MPO task")
        };
        let learner_config = preset.train.learner.clone();
        let batch = learner_config.batch_size;
        let obs_dim = net.grid[0] * net.grid[1] * net.input_channels;
        let mut learner = DiscreteLearner::with_net(
            learner_config,
            &DiscreteNetConfig::Drc(net.clone()),
            obs_dim,
            net.actions,
            0,
            &Device::flex(),
        )
        .unwrap();
        let bits = |i: usize| ((i * 2_654_435_761) >> 7 & 3 == 0) as u8 as f32;
        let transitions = TransitionBatch {
            obs: (0..batch * obs_dim).map(bits).collect(),
            action: (0..batch).map(|i| (i % net.actions) as f32).collect(),
            reward: (0..batch).map(|i| (i % 3) as f32 - 1.0).collect(),
            discount: vec![0.9; batch],
            next_obs: (0..batch * obs_dim).map(|i| bits(i + 17)).collect(),
        };
        group.throughput(Throughput::Elements(batch as u64));
        group.bench_function(BenchmarkId::new(format!("{name}/learner_step"), batch), |bench| {
            bench.iter(|| black_box(learner.step(&transitions).unwrap()))
        });
    }
    group.finish();
}

/// Perception's frame processor at its preset's shape (`presets/perception-cpu.toml`: the
/// ResNet's channels, blocks and first stride on 64x64 frames, the attention CNN's hidden
/// widths and kernel, over the 10x10 grid) and learner batch (`envs` x `chunk` frames): the
/// ResNet feature map, attended per cell, with a stand-in loss. The belief ConvLSTM, the
/// evidence map and the classifier that follow it in `mujoban_agent::perception` are not in
/// this step.
fn perception(c: &mut Criterion) {
    let mut group = small_group(c, "perception_frame", 8);
    let preset: toml::Table = include_str!("../../../presets/perception-cpu.toml")
        .parse()
        .expect("the shipped preset parses");
    let task = &preset["task"];
    let (net, train) = (&task["net"], &task["train"]);
    let int = |v: &toml::Value| v.as_integer().expect("an integer field") as usize;
    let ints = |v: &toml::Value| -> Vec<usize> { v.as_array().expect("an array").iter().map(int).collect() };
    let encoder = ResNetConfig {
        channels: ints(&net["channels"]),
        blocks: int(&net["blocks"]),
        first_stride: int(&net["first_stride"]),
        fc: None,
        ..ResNetConfig::default()
    };
    let attention = CellAttentionConfig {
        hidden: ints(&net["attention_hidden"]),
        kernel: int(&net["attention_kernel"]),
        ..CellAttentionConfig::default()
    };
    // Acting reads one frame per world; learning, `chunk` frames of each.
    let envs = int(&train["envs"]);
    let frames = envs * int(&train["chunk"]);
    let [h, w] = encoder.image_size;
    let cells = attention.cells();

    #[derive(Module, Debug)]
    struct Frame {
        encoder: ResNet,
        attention: CellAttention,
    }
    impl Frame {
        fn forward(&self, images: Tensor<4>, relative: Tensor<3>) -> Tensor<4> {
            self.attention.forward(self.encoder.features(images), relative)
        }
    }
    let build = |device: &Device| Frame {
        encoder: encoder.init(device).unwrap(),
        attention: attention.init(device).unwrap(),
    };

    let train = Device::flex().autodiff();
    let images = Tensor::<4>::random([frames, 3, h, w], Distribution::Uniform(0.0, 1.0), &train);
    let relative = Tensor::<3>::random([frames, cells, 2], Distribution::Uniform(-1.0, 1.0), &train);
    let mut model = Some(build(&train));
    let mut opt = AdamConfig::new().init();
    group.throughput(Throughput::Elements(frames as u64));
    group.bench_function(
        BenchmarkId::new("perception_cpu_preset/learner_step", frames),
        |bench| {
            bench.iter(|| {
                let m = model.take().unwrap();
                let loss = m
                    .forward(images.clone(), relative.clone())
                    .powf_scalar(2.0)
                    .mean();
                let grads = GradientsParams::from_grads(loss.backward(), &m);
                model = Some(opt.step(1e-4, m, grads));
            })
        },
    );
    let act_device = Device::flex();
    let m = build(&act_device);
    let batch = envs;
    let images = Tensor::<4>::random([batch, 3, h, w], Distribution::Uniform(0.0, 1.0), &act_device);
    let relative = Tensor::<3>::random([batch, cells, 2], Distribution::Uniform(-1.0, 1.0), &act_device);
    group.throughput(Throughput::Elements(batch as u64));
    group.bench_function(BenchmarkId::new("perception_cpu_preset/act", batch), |bench| {
        bench.iter(|| {
            let map: Vec<f32> = m
                .forward(images.clone(), relative.clone())
                .into_data()
                .try_into_vec_as::<f32>()
                .unwrap();
            black_box(map)
        })
    });
    group.finish();
}

criterion_group!(benches, controllers, planners, planner_mpo, perception);
criterion_main!(benches);
