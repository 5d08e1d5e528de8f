//! The learned controller: its DAgger run and its MPO fine-tuning resume exactly at a segment
//! boundary and a second stage starts from a model folder's weights, its model folder round-trips, stepping slots
//! one at a time equals stepping them together, the agent built on it drives the pixel
//! world through the completion predictor, it adds noise only to retries after a timeout, its
//! completion threshold is calibrated on validation seeds, and an evaluation with it depends on
//! the seeds and the batch size alone, and the shipped controller's episodes are the same in a
//! batch of 1 and a batch of 2.

use mujoban_agent::Controller;
use mujoban_agent::eval::{EpisodeRecord, EvalConfig, evaluate};
use mujoban_agent::learned_controller::dataset::Dataset;
use mujoban_agent::learned_controller::inputs::{FEATURES, IMAGE_BYTES};
use mujoban_agent::learned_controller::net::SlotState;
use mujoban_agent::learned_controller::{
    ControllerDagger, ControllerDaggerConfig, ControllerMpoConfig, ControllerNet, ControllerNetConfig,
    LearnedController, RETRY_NOISE,
};
use mujoban_agent::{Agent, OraclePlanner};
use mujoban_learn::mpo::MpoConfig;
use mujoban_learn::nn::ResNetConfig;
use mujoban_learn::run::{Metric, read_metrics};
use mujoban_learn::run::{RunDir, StopFlag};
use mujoban_levels::Difficulty;
use mujoban_render::{PixelConfig, PixelVecEnv};
use mujoban_sim::instruction::{
    CompletionSource, INSTRUCTION_TIME_LIMIT, Instruction, InstructionConfig, InstructionEnv,
};
use mujoban_sim::{EnvConfig, LevelSource, TimeLimit, VecEnv};

fn scratch(name: &str) -> std::path::PathBuf {
    crate::scratch(&format!("ctrl-{name}"))
}

fn tiny_net() -> ControllerNetConfig {
    ControllerNetConfig {
        encoder: ResNetConfig {
            image_size: [32, 32],
            channels: vec![4, 8],
            blocks: 1,
            fc: Some(16),
            ..ResNetConfig::default()
        },
        lstm_hidden: 8,
        head_hidden: vec![8],
    }
}

fn tiny_dagger() -> ControllerDaggerConfig {
    ControllerDaggerConfig {
        seed: 7,
        envs: 2,
        env_steps: 480,
        teacher_decay_steps: 300,
        dataset_capacity: 200,
        min_dataset: 60,
        window: 6,
        burn_in: 2,
        batch_windows: 3,
        samples_per_insert: 2.0,
        log_every: 5,
        segment_steps: 240,
        progress: false,
        ..ControllerDaggerConfig::default()
    }
}

/// Outputs of `net` on fixed inputs (a fingerprint of its weights).
fn fingerprint(net: &ControllerNet) -> Vec<f32> {
    let b = 3;
    let images: Vec<u8> = (0..b * IMAGE_BYTES).map(|i| (i * 37 % 251) as u8).collect();
    let features: Vec<f32> = (0..b * FEATURES)
        .map(|i| ((i * 13 % 17) as f32 - 8.0) / 8.0)
        .collect();
    let mut states: Vec<SlotState> = (0..b).map(|_| net.initial_state()).collect();
    let mut refs: Vec<&mut SlotState> = states.iter_mut().collect();
    let out = net.step(&images, &features, &mut refs).unwrap();
    out.iter()
        .flat_map(|o| [o.mean[0], o.mean[1], o.completion])
        .collect()
}

fn tiny_mpo() -> ControllerMpoConfig {
    ControllerMpoConfig {
        mpo: MpoConfig {
            action_samples: 4,
            ..MpoConfig::default()
        },
        critic_hidden: vec![16],
        target_update_period: 3,
        critic_warmup: 10,
        ..ControllerMpoConfig::default()
    }
}

/// Runs `name`'s tiny run whole, and again in two halves with a resume at the segment
/// boundary between them; checks that both end in the same state and returns the whole
/// run and its folder.
fn resumed_equals_whole(
    name: &str,
    mpo: Option<ControllerMpoConfig>,
) -> (ControllerDagger, std::path::PathBuf) {
    let stop = StopFlag::new();
    let whole_dir = scratch(&format!("{name}-whole"));
    let mut whole = ControllerDagger::new(
        tiny_dagger(),
        tiny_net(),
        mpo.clone(),
        Some(RunDir::create(&whole_dir).unwrap()),
    )
    .unwrap();
    let untrained = fingerprint(&whole.net());
    let done = whole.run(u64::MAX, &stop).unwrap();
    assert_eq!(done.env_steps, 480);
    assert!(done.learner_steps > 0 && done.instructions > 0, "{done:?}");
    assert_ne!(
        fingerprint(&whole.net()),
        untrained,
        "the learner changed the weights"
    );

    let part_dir = scratch(&format!("{name}-part"));
    let part_run = RunDir::create(&part_dir).unwrap();
    part_run.save_config(&tiny_dagger()).unwrap();
    let mut first = ControllerDagger::new(tiny_dagger(), tiny_net(), mpo.clone(), Some(part_run)).unwrap();
    let half = first.run(240, &stop).unwrap();
    assert_eq!(half.env_steps, 240);
    drop(first);
    let mut second =
        ControllerDagger::resume(tiny_dagger(), tiny_net(), mpo, RunDir::open(&part_dir).unwrap()).unwrap();
    let resumed = second.run(u64::MAX, &stop).unwrap();
    assert_eq!(
        (
            resumed.env_steps,
            resumed.learner_steps,
            resumed.episodes,
            resumed.instructions
        ),
        (
            done.env_steps,
            done.learner_steps,
            done.episodes,
            done.instructions
        )
    );
    assert_eq!(
        fingerprint(&second.net()),
        fingerprint(&whole.net()),
        "same weights"
    );
    let d: &Dataset = second.dataset();
    assert!(d == whole.dataset(), "same dataset");
    assert!(whole_dir.join("model").join("weights.bpk").exists());
    (whole, whole_dir)
}

#[test]
#[cfg_attr(
    mujoban_skip_gpu_tests,
    ignore = "needs a graphics adapter (MUJOBAN_SKIP_GPU_TESTS=1)"
)]
fn dagger_resumed_at_a_segment_boundary_equals_the_uninterrupted_run() {
    let (whole, whole_dir) = resumed_equals_whole("dagger", None);

    // A second stage starts from a model folder's weights (not the seed's initialisation),
    // and refuses a folder of another shape.
    let stage2 = ControllerDaggerConfig {
        seed: 8,
        init: Some(whole_dir.join("model")),
        ..tiny_dagger()
    };
    let continued = ControllerDagger::new(stage2.clone(), tiny_net(), None, None).unwrap();
    assert_eq!(fingerprint(&continued.net()), fingerprint(&whole.net()));
    let fresh = ControllerDagger::new(
        ControllerDaggerConfig {
            seed: 8,
            ..tiny_dagger()
        },
        tiny_net(),
        None,
        None,
    )
    .unwrap();
    assert_ne!(fingerprint(&fresh.net()), fingerprint(&whole.net()));
    let wider = ControllerNetConfig {
        lstm_hidden: 12,
        ..tiny_net()
    };
    let e = ControllerDagger::new(stage2, wider, None, None)
        .err()
        .expect("a shape mismatch");
    assert!(e.to_string().contains("another shape"), "{e}");
}

/// Training the completion head alone (`completion_head_only`) changes the predictor's
/// outputs and leaves every action output bit for bit as `init` gave it.
#[test]
#[cfg_attr(
    mujoban_skip_gpu_tests,
    ignore = "needs a graphics adapter (MUJOBAN_SKIP_GPU_TESTS=1)"
)]
fn completion_head_only_recalibrates_the_predictor_and_keeps_the_policy() {
    let init_dir = scratch("head-only-init");
    let start = ControllerDagger::new(tiny_dagger(), tiny_net(), None, None)
        .unwrap()
        .net();
    start.save(&init_dir).unwrap();
    let config = ControllerDaggerConfig {
        seed: 9,
        env_steps: 240,
        completion_head_only: true,
        init: Some(init_dir),
        ..tiny_dagger()
    };
    let mut run = ControllerDagger::new(config, tiny_net(), None, None).unwrap();
    let done = run.run(u64::MAX, &StopFlag::new()).unwrap();
    assert!(done.learner_steps > 0, "{done:?}");
    let (before, after) = (fingerprint(&start), fingerprint(&run.net()));
    let actions = |f: &[f32]| f.chunks(3).flat_map(|o| [o[0], o[1]]).collect::<Vec<f32>>();
    let completions = |f: &[f32]| f.chunks(3).map(|o| o[2]).collect::<Vec<f32>>();
    assert_eq!(actions(&before), actions(&after), "the policy is init's");
    assert_ne!(completions(&before), completions(&after), "the predictor learned");
}

/// MPO fine-tuning (critic, targets, duals, the rows' outcomes) resumes exactly as well, and
/// its log shows the critic learning from the first learner step and the policy's MPO terms
/// only after the critic's warm-up.
#[test]
#[cfg_attr(
    mujoban_skip_gpu_tests,
    ignore = "needs a graphics adapter (MUJOBAN_SKIP_GPU_TESTS=1)"
)]
fn mpo_fine_tuning_resumed_at_a_segment_boundary_equals_the_uninterrupted_run() {
    let (whole, dir) = resumed_equals_whole("mpo", Some(tiny_mpo()));
    let lines = read_metrics(&dir.join("metrics.jsonl")).unwrap();
    assert!(!lines.is_empty());
    assert!(
        lines.iter().all(|l| l.values.contains_key(&Metric::LossCritic)),
        "every line has a critic loss"
    );
    let warmup = tiny_mpo().critic_warmup;
    for l in lines.iter().filter(|l| l.learner_steps <= warmup) {
        assert_eq!(
            l.values.get(&Metric::KlMean),
            Some(&0.0),
            "the policy stands still in the warm-up: {l:?}"
        );
    }
    let last = lines.last().unwrap();
    assert!(last.learner_steps > tiny_mpo().critic_warmup + 5, "{last:?}");
    for m in [
        Metric::KlMean,
        Metric::Temperature,
        Metric::QMean,
        Metric::TeacherCosine,
    ] {
        let v = last.values.get(&m).copied().unwrap_or(f64::NAN);
        assert!(v.is_finite(), "{m:?} = {v} after the warm-up");
    }
    let cosine = last.values[&Metric::TeacherCosine];
    assert!((-1.0..=1.0).contains(&cosine), "a mean cosine: {cosine}");
    assert!(whole.counters().learner_steps > 0);
}

#[test]
fn model_folder_round_trips_and_one_slot_at_a_time_equals_all_together() {
    let net = ControllerNet::init(tiny_net(), 3).unwrap();
    let dir = scratch("model");
    net.save(&dir).unwrap();
    let loaded = ControllerNet::load(&dir).unwrap();
    assert_eq!(fingerprint(&loaded), fingerprint(&net));
    assert_ne!(
        fingerprint(&ControllerNet::init(tiny_net(), 4).unwrap()),
        fingerprint(&net),
        "the seed draws the weights"
    );

    // Two steps of three slots together, and of each slot alone.
    let b = 3;
    let images: Vec<u8> = (0..b * IMAGE_BYTES).map(|i| (i * 7 % 256) as u8).collect();
    let features: Vec<f32> = (0..b * FEATURES).map(|i| (i % 5) as f32 * 0.3 - 0.6).collect();
    let mut together: Vec<SlotState> = (0..b).map(|_| net.initial_state()).collect();
    let mut out_together = Vec::new();
    for _ in 0..2 {
        let mut refs: Vec<&mut SlotState> = together.iter_mut().collect();
        out_together.push(net.step(&images, &features, &mut refs).unwrap());
    }
    for i in 0..b {
        let mut alone = net.initial_state();
        for (step, all) in out_together.iter().enumerate() {
            let out = net
                .step(
                    &images[i * IMAGE_BYTES..(i + 1) * IMAGE_BYTES],
                    &features[i * FEATURES..(i + 1) * FEATURES],
                    &mut [&mut alone],
                )
                .unwrap();
            let (a, t) = (out[0], all[i]);
            let diff = (a.mean[0] - t.mean[0])
                .abs()
                .max((a.mean[1] - t.mean[1]).abs())
                .max((a.completion - t.completion).abs());
            assert!(diff < 1e-5, "slot {i} step {step}: alone {a:?}, together {t:?}");
        }
        assert!(
            alone.iter().zip(&together[i]).all(|(x, y)| (x - y).abs() < 1e-5),
            "slot {i}: same state"
        );
    }
    let bad = net.step(&images[..IMAGE_BYTES], &features, &mut [&mut net.initial_state()]);
    assert!(bad.is_err(), "sizes are checked");
}

#[test]
#[cfg_attr(
    mujoban_skip_gpu_tests,
    ignore = "needs a graphics adapter (MUJOBAN_SKIP_GPU_TESTS=1)"
)]
fn the_learned_controller_agent_runs_episodes_through_its_completion_predictor() {
    // An untrained network: what is checked is the plumbing (pixels, the predictor's verdicts
    // reaching the instruction layer, the counts in the report), not skill.
    let net = ControllerNet::init(tiny_net(), 5).unwrap();
    let mut agent = LearnedController::new(net).into_agent(
        "true/oracle/learned",
        Box::new(|| Box::new(OraclePlanner::default())),
    );
    assert!(agent.needs().egocentric && agent.completion_source() == CompletionSource::External);
    let config = EvalConfig {
        difficulties: vec![Difficulty::Easy],
        episodes: 2,
        batch: 2,
        time_limit: TimeLimit::from_steps(150).unwrap(),
        ..EvalConfig::default()
    };
    let report = evaluate(&mut agent, &config, &|| {}).unwrap();
    let [issued, completed, timed_out, premature, missed] = report.difficulties[0].instructions;
    assert_eq!(report.episodes.len(), 2);
    assert!(issued >= 2, "every episode gets instructions: {issued}");
    // Each instruction ended by the predictor, by the 120-step limit, or is still running.
    assert!(
        completed + timed_out <= issued && issued <= completed + timed_out + 2,
        "{issued} {completed} {timed_out}"
    );
    assert!(premature <= completed && missed <= timed_out);
}

#[test]
#[cfg_attr(
    mujoban_skip_gpu_tests,
    ignore = "needs a graphics adapter (MUJOBAN_SKIP_GPU_TESTS=1)"
)]
fn a_retry_after_a_timeout_acts_with_noise_and_other_instructions_with_the_mean() {
    let vec = VecEnv::new(
        EnvConfig {
            level: LevelSource::Generated {
                difficulty: Difficulty::Easy,
            },
            ..EnvConfig::default()
        },
        1,
    )
    .unwrap();
    let mut env = InstructionEnv::new(
        PixelVecEnv::new(vec, &PixelConfig::default()).unwrap(),
        InstructionConfig::default(),
    );
    env.reset_with_seeds(&[3]).unwrap();
    let (batch, instructions) = env.parts();
    instructions.issue(0, Instruction::North, &batch.slot(0));
    let goal = *instructions.goal(0).unwrap();
    let obs = env.batch().slot(0);
    let mut c = LearnedController::new(ControllerNet::init(tiny_net(), 6).unwrap());
    // The same observation every step: what differs is only the controller's own history.
    let first_action = |c: &mut LearnedController| {
        c.begin(&goal, &obs);
        let mut a = [0.0f32; 2];
        c.act(&goal, &obs, &mut a);
        a
    };
    let mean = first_action(&mut c);
    let mut a = [0.0f32; 2];
    for _ in 1..10 {
        c.act(&goal, &obs, &mut a);
    }
    assert_eq!(
        first_action(&mut c),
        mean,
        "after an instruction shorter than the limit: the mean"
    );
    for _ in 1..INSTRUCTION_TIME_LIMIT {
        c.act(&goal, &obs, &mut a);
    }
    let retry = first_action(&mut c);
    let shift = (retry[0] - mean[0]).abs().max((retry[1] - mean[1]).abs());
    assert!(
        shift > 1e-4 && shift < 6.0 * RETRY_NOISE,
        "after a timeout: the mean plus noise of {RETRY_NOISE}: {mean:?} -> {retry:?}"
    );
    for _ in 1..5 {
        c.act(&goal, &obs, &mut a);
    }
    assert_eq!(
        first_action(&mut c),
        mean,
        "the retry did not time out: the mean again"
    );
    // Without a reset the noise goes on: a second timeout's retry differs from the first.
    for _ in 1..INSTRUCTION_TIME_LIMIT {
        c.act(&goal, &obs, &mut a);
    }
    assert_ne!(first_action(&mut c), retry, "the noise went on");
    // A new episode starts it over: the same history then gives the first retry's action,
    // so an episode does not depend on what its slot ran before.
    c.reset();
    assert_eq!(first_action(&mut c), mean);
    for _ in 1..INSTRUCTION_TIME_LIMIT {
        c.act(&goal, &obs, &mut a);
    }
    assert_eq!(first_action(&mut c), retry, "reset restarts the noise");
}

#[test]
#[cfg_attr(
    mujoban_skip_gpu_tests,
    ignore = "needs a graphics adapter (MUJOBAN_SKIP_GPU_TESTS=1)"
)]
fn calibration_plays_each_threshold_on_validation_seeds_and_keeps_the_best() {
    use mujoban_agent::eval::SeedSet;
    use mujoban_agent::learned_controller::calibrate::best_threshold;
    use mujoban_agent::learned_controller::{ActingConfig, CalibrationConfig, calibrate};
    // An untrained network: the plumbing is checked, not skill.
    let controller = LearnedController::new(ControllerNet::init(tiny_net(), 5).unwrap());
    let config = CalibrationConfig {
        thresholds: vec![0.3, 0.9],
        difficulty: Difficulty::Easy,
        episodes: 2,
        time_limit: TimeLimit::from_steps(150).unwrap(),
        batch: 2,
    };
    let c = calibrate(&controller, &config, &|| {}, &|| false)
        .unwrap()
        .expect("not stopped");
    assert_eq!(
        c.rows.iter().map(|r| r.threshold).collect::<Vec<_>>(),
        vec![0.3, 0.9]
    );
    assert_eq!(Some(c.chosen), best_threshold(&c.rows));
    // Each row is the evaluation of that threshold on the validation seeds.
    let mut agent = controller
        .clone()
        .with_acting(ActingConfig {
            completion_threshold: 0.9,
        })
        .into_agent(
            "true/oracle/learned",
            Box::new(|| Box::new(OraclePlanner::default())),
        );
    let eval = EvalConfig {
        difficulties: vec![Difficulty::Easy],
        episodes: 2,
        batch: 2,
        time_limit: TimeLimit::from_steps(150).unwrap(),
        seeds: SeedSet::Validation,
        ..EvalConfig::default()
    };
    let report = evaluate(&mut agent, &eval, &|| {}).unwrap();
    assert_eq!(c.rows[1].instructions, report.difficulties[0].instructions);
    assert!(c.rows[1].instructions[0] >= 2, "instructions were issued");
    // Stopped before the first threshold: no result.
    assert!(
        calibrate(&controller, &config, &|| {}, &|| true)
            .unwrap()
            .is_none()
    );
    // A threshold out of range is refused.
    let bad = CalibrationConfig {
        thresholds: vec![1.0],
        ..config
    };
    assert!(calibrate(&controller, &bad, &|| {}, &|| false).is_err());
}

/// The episode records of `eval` played by `controller` under the oracle planner.
fn oracle_planner_episodes(controller: &LearnedController, eval: EvalConfig) -> Vec<EpisodeRecord> {
    let mut agent = controller.clone().into_agent(
        "true/oracle/learned",
        Box::new(|| Box::new(OraclePlanner::default())),
    );
    evaluate(&mut agent, &eval, &|| {}).unwrap().episodes
}

/// An evaluation with a learned module is a function of the seeds and the batch size: run
/// twice it gives the same records, and an episode's record does not depend on which
/// episodes share the batch with it (the README's determinism section).
#[test]
#[cfg_attr(
    mujoban_skip_gpu_tests,
    ignore = "needs a graphics adapter (MUJOBAN_SKIP_GPU_TESTS=1)"
)]
fn a_learned_agents_records_depend_on_the_seeds_and_the_batch_size_alone() {
    // An untrained network with its retry noise: the plumbing is checked, not skill.
    let controller = LearnedController::new(ControllerNet::init(tiny_net(), 7).unwrap());
    let run = |episodes: usize| {
        oracle_planner_episodes(
            &controller,
            EvalConfig {
                difficulties: vec![Difficulty::Easy],
                episodes,
                batch: 2,
                time_limit: TimeLimit::from_steps(200).unwrap(),
                ..EvalConfig::default()
            },
        )
    };
    let (two, again, three) = (run(2), run(2), run(3));
    assert_eq!(two, again, "the same evaluation twice");
    assert_eq!(
        two[..],
        three[..2],
        "a third episode in the batch changes nothing before it"
    );
    assert!(
        two.iter().map(|e| e.instructions[0]).sum::<u32>() >= 2,
        "instructions were issued: {two:?}"
    );
}

/// The shipped controller's episodes are the same in a batch of 1 and a batch of 2: the
/// second slot's frames equal the first's (the renderer draws every view at the same window
/// coordinates). Medium evaluation episode 65 is one the physics turns a one-level pixel
/// difference into a different run: drawn into the second tile of the atlas it took 1,012
/// steps instead of 1,014.
#[test]
#[cfg_attr(
    mujoban_skip_gpu_tests,
    ignore = "needs a graphics adapter (MUJOBAN_SKIP_GPU_TESTS=1)"
)]
fn the_shipped_controllers_episodes_do_not_depend_on_the_batch_size() {
    let dir = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("models/controller");
    let controller = LearnedController::load(&dir).unwrap();
    let run = |batch: usize| {
        oracle_planner_episodes(
            &controller,
            EvalConfig {
                difficulties: vec![Difficulty::Medium],
                episodes: 2,
                seed_offset: 64,
                batch,
                time_limit: TimeLimit::from_steps(1200).unwrap(),
                ..EvalConfig::default()
            },
        )
    };
    let (one, two) = (run(1), run(2));
    assert!(one.iter().all(|e| e.solved), "{one:?}");
    assert_eq!(one, two, "batch 1 vs batch 2");
}
