//! Physics-only control steps/s of one env on a 4-box 10x10 level with pegs, random actions:
//! `speed substep,iters,pgs ...`.
use mujoban_sim::{Env, EnvConfig, LevelSource, PhysicsConfig};
use rand::{Rng, SeedableRng};

fn main() {
    let combos: Vec<(f32, usize, usize)> = std::env::args()
        .skip(1)
        .map(|a| {
            let v: Vec<&str> = a.split(',').collect();
            (
                v[0].parse().unwrap(),
                v[1].parse().unwrap(),
                v[2].parse().unwrap(),
            )
        })
        .collect();
    for (sub, it, pgs) in combos {
        let cfg = EnvConfig {
            level: LevelSource::Inline {
                text: mujoban_levels::generate(mujoban_levels::Difficulty::Hard, 1)
                    .unwrap()
                    .to_string(),
            },
            physics: PhysicsConfig {
                substep: sub,
                solver_iterations: it,
                pgs_iterations: pgs,
                ..PhysicsConfig::default()
            },
            ..EnvConfig::default()
        };
        let mut env = Env::new(cfg).unwrap();
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(1);
        env.reset(1).unwrap();
        let n: usize = std::env::var("N")
            .ok()
            .and_then(|s| s.parse().ok())
            .unwrap_or(20000);
        let t0 = std::time::Instant::now();
        let mut a = [0.0f32; 2];
        for i in 0..n {
            if i % 10 == 0 {
                a = [rng.random_range(-1.0..1.0), rng.random_range(-1.0..1.0)];
            }
            env.step_info(&a).unwrap();
        }
        let s = t0.elapsed().as_secs_f64();
        println!("sub {sub} it {it} pgs {pgs}: {:.0} control steps/s", n as f64 / s);
    }
}
