//! VecEnv control steps/s for 1 and 2 rayon threads, physics only: `vec_speed [envs] [steps]`.
use mujoban_sim::{EnvConfig, LevelSource, RandomPolicy, VecEnv};

fn main() {
    let a: Vec<String> = std::env::args().collect();
    let n: usize = a.get(1).map_or(16, |s| s.parse().unwrap());
    let steps: usize = a.get(2).map_or(2000, |s| s.parse().unwrap());
    let level = mujoban_levels::generate(mujoban_levels::Difficulty::Hard, 1).unwrap();
    let config = EnvConfig {
        level: LevelSource::Inline {
            text: level.to_string(),
        },
        ..EnvConfig::default()
    };
    for threads in [1, 2, 1, 2] {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        let mut env = VecEnv::new(config.clone(), n).unwrap();
        env.set_write_observations(false);
        env.reset(1).unwrap();
        let mut policy = RandomPolicy::new(1, 2 * n, 5);
        let t0 = std::time::Instant::now();
        pool.install(|| {
            for _ in 0..steps {
                let actions = policy.act().to_vec();
                env.step(&actions).unwrap();
            }
        });
        let s = t0.elapsed().as_secs_f64();
        println!(
            "{n} envs, {threads} threads: {:.0} control steps/s",
            (n * steps) as f64 / s
        );
    }
}
