//! Learned perception: its training run resumes exactly at a segment boundary, its model
//! folder round-trips, one slot at a time equals all slots together, and an agent with it
//! plans on its estimates rather than on the true abstract state.

use mujoban_agent::eval::{EvalConfig, evaluate};
use mujoban_agent::perception::geometry::hidden_by_walls;
use mujoban_agent::perception::net::{CELLS, IMAGE_BYTES};
use mujoban_agent::perception::{
    Decode, LookAround, Perception, PerceptionActing, PerceptionNet, PerceptionNetConfig,
    PerceptionTrainConfig, PerceptionTrainer,
};
use mujoban_agent::{ModularAgent, Planner, ScriptedController};
use mujoban_learn::run::{RunDir, StopFlag};
use mujoban_levels::{CHANNELS, Channel, Difficulty};
use mujoban_sim::ObsView;
use mujoban_sim::TimeLimit;
use mujoban_sim::instruction::Instruction;
use std::sync::{Arc, Mutex};

fn scratch(name: &str) -> std::path::PathBuf {
    crate::scratch(&format!("perc-{name}"))
}

fn tiny_net() -> PerceptionNetConfig {
    PerceptionNetConfig {
        channels: vec![4, 8],
        attention_hidden: vec![4],
        belief: 4,
        head_hidden: 4,
        ..PerceptionNetConfig::default()
    }
}

fn tiny_train() -> PerceptionTrainConfig {
    PerceptionTrainConfig {
        seed: 9,
        envs: 2,
        chunk: 2,
        env_steps: 64,
        segment_steps: 32,
        log_every: 1,
        progress: false,
        ..PerceptionTrainConfig::default()
    }
}

/// Estimates of `net` over three steps of fixed inputs (a fingerprint of its weights).
fn fingerprint(net: &PerceptionNet) -> Vec<u8> {
    let b = 2;
    let images: Vec<u8> = (0..b * IMAGE_BYTES).map(|i| (i * 37 % 251) as u8).collect();
    let poses = [[0.3, -1.2, 0.4], [-2.0, 2.5, -2.0]];
    let mut states: Vec<Vec<f32>> = (0..b).map(|_| net.initial_state()).collect();
    let mut all = Vec::new();
    for _ in 0..3 {
        let mut est = vec![0u8; b * CELLS * CHANNELS];
        let mut refs: Vec<&mut Vec<f32>> = states.iter_mut().collect();
        net.step(&images, &poses, None, &mut refs, Decode::Independent, &mut est)
            .unwrap();
        all.extend(est);
    }
    all.extend(states.iter().flatten().map(|x| (x * 1e4) as i32 as u8));
    all
}

#[test]
#[cfg_attr(
    mujoban_skip_gpu_tests,
    ignore = "needs a graphics adapter (MUJOBAN_SKIP_GPU_TESTS=1)"
)]
fn perception_resumed_at_a_segment_boundary_equals_the_uninterrupted_run() {
    // With and without occlusion (cells hidden behind the previous estimate's walls given
    // as out of view), which carries per-slot walls from chunk to chunk.
    let mut trained = Vec::new();
    for occlusion in [false, true] {
        let config = PerceptionTrainConfig {
            occlusion,
            ..tiny_train()
        };
        trained.push(resume_equals_whole(config, &format!("occ{occlusion}")));
    }
    assert_ne!(trained[0], trained[1], "occlusion changes what the learner sees");
}

/// Trains `config` whole and in two sessions; asserts they agree and returns the weights'
/// fingerprint.
fn resume_equals_whole(config: PerceptionTrainConfig, name: &str) -> Vec<u8> {
    let stop = StopFlag::new();
    let whole_dir = scratch(&format!("whole-{name}"));
    let mut whole = PerceptionTrainer::new(
        config.clone(),
        tiny_net(),
        Some(RunDir::create(&whole_dir).unwrap()),
    )
    .unwrap();
    let untrained = fingerprint(&whole.net());
    let done = whole.run(u64::MAX, &stop).unwrap();
    assert_eq!((done.env_steps, done.learner_steps, done.frames), (64, 4, 16));
    assert_ne!(
        fingerprint(&whole.net()),
        untrained,
        "the learner changed the weights"
    );

    let part_dir = scratch(&format!("part-{name}"));
    let part_run = RunDir::create(&part_dir).unwrap();
    part_run.save_config(&config).unwrap();
    let mut first = PerceptionTrainer::new(config.clone(), tiny_net(), Some(part_run)).unwrap();
    assert_eq!(first.run(32, &stop).unwrap().env_steps, 32);
    drop(first);
    let mut second = PerceptionTrainer::resume(config, tiny_net(), RunDir::open(&part_dir).unwrap()).unwrap();
    let resumed = second.run(u64::MAX, &stop).unwrap();
    assert_eq!(
        (
            resumed.env_steps,
            resumed.learner_steps,
            resumed.frames,
            resumed.episodes
        ),
        (done.env_steps, done.learner_steps, done.frames, done.episodes)
    );
    assert_eq!(
        fingerprint(&second.net()),
        fingerprint(&whole.net()),
        "same weights"
    );
    let metrics = std::fs::read_to_string(whole_dir.join("metrics.jsonl")).unwrap();
    assert!(metrics.contains("loss_perception"), "{metrics}");
    assert!(whole_dir.join("model").join("weights.bpk").exists());
    fingerprint(&whole.net())
}

#[test]
fn model_folder_round_trips_and_one_slot_at_a_time_equals_all_together() {
    let net = PerceptionNet::init(tiny_net(), 3).unwrap();
    let dir = scratch("model");
    net.save(&dir).unwrap();
    let loaded = PerceptionNet::load(&dir).unwrap();
    assert_eq!(fingerprint(&loaded), fingerprint(&net));
    assert_ne!(
        fingerprint(&PerceptionNet::init(tiny_net(), 4).unwrap()),
        fingerprint(&net)
    );
    assert_eq!(
        Perception::load(&dir).unwrap().decode(),
        Decode::Independent,
        "no acting.toml"
    );
    std::fs::write(dir.join("acting.toml"), "decode = \"consistent\"\n").unwrap();
    assert_eq!(
        Perception::load(&dir).unwrap().decode(),
        Decode::Consistent,
        "the folder's rule"
    );

    let b = 3;
    let images: Vec<u8> = (0..b * IMAGE_BYTES).map(|i| (i * 11 % 256) as u8).collect();
    let poses = [[0.0, 0.0, 0.0], [1.5, -0.5, 1.0], [-3.0, 3.0, 3.0]];
    // Each slot with cells hidden behind a wall ring of its own (occlusion).
    let hidden: Vec<[bool; CELLS]> = poses
        .iter()
        .enumerate()
        .map(|(i, &pose)| {
            let walls = std::array::from_fn(|c| (c + i) % 7 == 0);
            hidden_by_walls(pose, &walls)
        })
        .collect();
    assert!(hidden.iter().all(|h| h.iter().any(|&x| x)));
    let per = CELLS * CHANNELS;
    let mut together: Vec<Vec<f32>> = (0..b).map(|_| net.initial_state()).collect();
    let mut est_together = Vec::new();
    for _ in 0..2 {
        let mut est = vec![0u8; b * per];
        let mut refs: Vec<&mut Vec<f32>> = together.iter_mut().collect();
        net.step(
            &images,
            &poses,
            Some(&hidden),
            &mut refs,
            Decode::Consistent,
            &mut est,
        )
        .unwrap();
        est_together.push(est);
    }
    for i in 0..b {
        let mut alone = net.initial_state();
        for (step, all) in est_together.iter().enumerate() {
            let mut est = vec![0u8; per];
            net.step(
                &images[i * IMAGE_BYTES..(i + 1) * IMAGE_BYTES],
                &poses[i..i + 1],
                Some(&hidden[i..i + 1]),
                &mut [&mut alone],
                Decode::Consistent,
                &mut est,
            )
            .unwrap();
            assert_eq!(est, all[i * per..(i + 1) * per], "slot {i} step {step}");
        }
        let diff = alone
            .iter()
            .zip(&together[i])
            .map(|(x, y)| (x - y).abs())
            .fold(0.0f32, f32::max);
        assert!(diff < 1e-5, "slot {i}: states differ by {diff}");
    }
    let mut est = vec![0u8; per];
    assert!(
        net.step(
            &images[..IMAGE_BYTES],
            &poses,
            None,
            &mut [&mut net.initial_state()],
            Decode::Independent,
            &mut est
        )
        .is_err()
    );
}

/// A planner that records the abstract states it is shown and always says stay.
struct Recorder(Arc<Mutex<Vec<Vec<u8>>>>);

impl Planner for Recorder {
    fn reset(&mut self) {}
    fn plan(&mut self, obs: &ObsView) -> Instruction {
        self.0.lock().unwrap().push(obs.abstract_state.to_vec());
        Instruction::Stay
    }
}

/// The abstract states the planner is shown over a short episode, with or without `perception`.
fn shown(perception: Option<Perception>) -> Vec<Vec<u8>> {
    let seen = Arc::new(Mutex::new(Vec::new()));
    let recorder = seen.clone();
    let agent = ModularAgent::new(
        "recorder",
        Box::new(move || Box::new(Recorder(recorder.clone()))),
        Box::new(|| Box::new(ScriptedController::default())),
    );
    let mut agent = match perception {
        Some(p) => agent.with_perception(p),
        None => agent.with_needs(mujoban_agent::Needs {
            egocentric: true,
            top_down: false,
        }),
    };
    let config = EvalConfig {
        difficulties: vec![Difficulty::Hard],
        episodes: 1,
        batch: 1,
        time_limit: TimeLimit::from_steps(30).unwrap(),
        ..EvalConfig::default()
    };
    evaluate(&mut agent, &config, &|| {}).unwrap();

    seen.lock().unwrap().clone()
}

#[test]
#[cfg_attr(
    mujoban_skip_gpu_tests,
    ignore = "needs a graphics adapter (MUJOBAN_SKIP_GPU_TESTS=1)"
)]
fn an_agent_with_perception_plans_on_the_estimate_not_the_true_state() {
    let truth = shown(None);
    assert!(!truth.is_empty());
    assert!(
        truth
            .iter()
            .all(|s| s.len() == CELLS * CHANNELS && s.contains(&1)),
        "without perception the planner sees the true state"
    );
    let net = PerceptionNet::init(tiny_net(), 5).unwrap();
    let estimated = shown(Some(Perception::new(net, Decode::Independent)));
    assert!(!estimated.is_empty());
    // An untrained network's estimate is not the level: the state shown at the start differs
    // (what follows differs too: the goals come from the estimate).
    for (e, t) in estimated.iter().zip(&truth).take(1) {
        assert_eq!(e.len(), t.len());
        assert_ne!(e, t, "the planner was shown the true state");
    }
}

#[test]
#[cfg_attr(
    mujoban_skip_gpu_tests,
    ignore = "needs a graphics adapter (MUJOBAN_SKIP_GPU_TESTS=1)"
)]
fn accuracy_measures_each_episode_once_at_step_100_or_its_end() {
    use mujoban_agent::perception::perception_accuracy;
    let net = PerceptionNet::init(tiny_net(), 6).unwrap();
    // 3 episodes on 2 slots: one slot runs out of episodes and replays one unrecorded.
    let report = perception_accuracy(
        &net,
        PerceptionActing::default(),
        &[Difficulty::Easy, Difficulty::Hard],
        3,
        130,
        2,
        &|| {},
    )
    .unwrap();
    for d in &report.difficulties {
        assert_eq!(d.at_step.frames, 3, "{d:?}");
        assert!(d.ended_early <= 3);
        // From step 100 to the 130-step limit: at most 30 frames per episode.
        assert!(d.after.frames <= 3 * 30, "{d:?}");
    }
    let hard = &report.difficulties[1];
    assert_eq!(
        hard.ended_early, 0,
        "the classical agent takes longer than 100 steps on hard levels"
    );
    assert_eq!(hard.after.frames, 3 * 30);
    assert!(report.markdown().contains("| 5 | 3 |"), "{}", report.markdown());
    for d in &report.difficulties {
        // Every cell of every step-100 frame is either seen or not; the walker looked at
        // some of the level by then and not at all of the padded map.
        let v = &d.at_step_by_view;
        assert_eq!(v.seen + v.unseen, 3 * CELLS as u64, "{d:?}");
        let share = v.seen_share().unwrap();
        assert!(share > 0.05 && share < 1.0, "{}: {share}", d.difficulty);
        // The split re-adds to the layer totals.
        for ch in [Channel::Wall, Channel::Target, Channel::Box] {
            let k = ch.index();
            assert_eq!(
                v.seen_right[k] + v.unseen_right[k],
                d.at_step.cells_right[k],
                "{ch:?}"
            );
            // Misses are some of the wrong cells.
            assert!(d.at_step.cells_missed[k] <= 3 * CELLS as u64 - d.at_step.cells_right[k]);
        }
        // In sight is in view with no wall in between: fewer cells, as walls hide the
        // padding behind the level's outer walls.
        let sight = &d.at_step_by_sight;
        assert_eq!(sight.seen + sight.unseen, v.seen + v.unseen);
        assert!(sight.seen > 0 && sight.seen < v.seen, "{sight:?} {v:?}");
        // All three frames are kept as maps, and their sight maps count what the split does.
        assert_eq!(d.maps.len(), 3);
        let count = |pick: fn(char) -> bool| {
            d.maps
                .iter()
                .flat_map(|m| m.sight.iter().flat_map(|r| r.chars()))
                .filter(|&c| pick(c))
                .count() as u64
        };
        assert_eq!(count(|c| c == 'o'), sight.seen);
        assert_eq!(count(|c| c == 'o' || c == 'x'), v.seen);
        for m in &d.maps {
            assert_eq!(m.truth.len(), 10);
            assert!(m.truth.iter().chain(&m.estimate).all(|r| r.chars().count() == 10));
            assert_eq!(m.truth.join("").matches(['@', '+']).count(), 1, "{m:?}");
        }
    }
    assert!(report.markdown().contains("as maps"), "{}", report.markdown());
    // Turning on the spot first shows perception more of the same hard levels by step 100.
    let looked = perception_accuracy(
        &net,
        PerceptionActing {
            look_around: LookAround::at_start(LookAround::ALL_ROUND),
            ..PerceptionActing::default()
        },
        &[Difficulty::Hard],
        3,
        101,
        2,
        &|| {},
    )
    .unwrap();
    let before = hard.at_step_by_view.seen_share().unwrap();
    let after = looked.difficulties[0].at_step_by_view.seen_share().unwrap();
    assert!(
        after > before + 0.05,
        "seen by step 100: {after} with a look around, {before} without"
    );
    let said = format!(
        "(turning on the spot for {} steps at the start)",
        LookAround::ALL_ROUND
    );
    assert!(looked.markdown().contains(&said), "{}", looked.markdown());
}
