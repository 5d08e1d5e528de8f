//! Determinism: the same seed and actions give bit-identical trajectories, whatever the rayon
//! thread count, and a `VecEnv` of 1 equals slot 0 of a `VecEnv` of N.

use mujoban_sim::{Batch, Env, EnvConfig, LevelSource, RandomPolicy, TimeStep, VecEnv};

fn config() -> EnvConfig {
    EnvConfig {
        level: LevelSource::Generated {
            difficulty: mujoban_levels::Difficulty::Hard,
        },
        time_limit: mujoban_sim::TimeLimit::from_steps(60).unwrap(),
        ..EnvConfig::default()
    }
}

fn trajectory(seed: u64, steps: usize) -> Vec<TimeStep> {
    let mut env = Env::new(config()).unwrap();
    let mut policy = RandomPolicy::new(seed, 2, 3);
    let mut out = vec![env.reset(seed).unwrap()];
    for _ in 0..steps {
        out.push(env.step(policy.act()).unwrap());
    }
    out
}

fn bits(ts: &[TimeStep]) -> Vec<u32> {
    ts.iter()
        .flat_map(|t| {
            let o = &t.observation;
            o.proprio
                .iter()
                .chain(&o.pose)
                .chain(&o.walker_velocity)
                .chain(o.box_poses.iter().flatten())
                .chain([t.reward, t.discount].iter())
                .map(|x| x.to_bits())
                .collect::<Vec<_>>()
        })
        .collect()
}

#[test]
fn same_seed_gives_bit_identical_trajectories_across_resets() {
    let a = trajectory(11, 150);
    let b = trajectory(11, 150);
    assert_eq!(bits(&a), bits(&b));
    assert_eq!(a, b);
    let c = trajectory(12, 150);
    assert_ne!(bits(&a), bits(&c), "different seeds should differ");
}

fn run_vec(n: usize, threads: usize, steps: usize) -> Vec<Batch> {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap();
    pool.install(|| {
        let mut env = VecEnv::new(config(), n).unwrap();
        let mut policy = RandomPolicy::new(5, 2, 1);
        let mut actions = vec![0.0; n * 2];
        let mut out = vec![env.reset(99).unwrap().clone()];
        for _ in 0..steps {
            // Slot i's action depends only on (step, i): draw slot 0's then the rest.
            policy.fill(&mut actions[..2]);
            for i in 1..n {
                actions[2 * i] = actions[0] * (i as f32 * 0.37).cos();
                actions[2 * i + 1] = -actions[1];
            }
            out.push(env.step(&actions).unwrap().clone());
        }
        out
    })
}

#[test]
fn vec_env_is_identical_for_any_thread_count() {
    let one = run_vec(4, 1, 100);
    let two = run_vec(4, 2, 100);
    let three = run_vec(4, 3, 100);
    assert_eq!(one, two);
    assert_eq!(one, three);
}

#[test]
fn vec_env_of_one_equals_slot_zero_of_vec_env_of_n() {
    let single = run_vec(1, 1, 130);
    let many = run_vec(3, 2, 130);
    for (s, m) in single.iter().zip(&many) {
        assert_eq!(s.rewards[0].to_bits(), m.rewards[0].to_bits());
        assert_eq!(s.step_types[0], m.step_types[0]);
        assert_eq!(s.pose[..3], m.pose[..3]);
        assert_eq!(s.proprio[..9], m.proprio[..9]);
        assert_eq!(s.abstract_state[..400], m.abstract_state[..400]);
        assert_eq!(s.box_poses[..24], m.box_poses[..24]);
    }
    // 130 steps with a 60-step limit crossed two auto-resets.
    assert!(single.iter().filter(|b| b.step_types[0] == 0).count() >= 3);
}
