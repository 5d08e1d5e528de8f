//! Time of a reset (level generation + world build) per difficulty: `gen_time`.
use mujoban_sim::{Env, EnvConfig, LevelSource};
fn main() {
    for d in mujoban_levels::Difficulty::ALL {
        let mut env = Env::new(EnvConfig {
            level: LevelSource::Generated { difficulty: d },
            ..EnvConfig::default()
        })
        .unwrap();
        let t0 = std::time::Instant::now();
        for s in 0..50 {
            env.reset_info(s).unwrap();
        }
        let gen_ = t0.elapsed().as_secs_f64() / 50.0;
        let l = mujoban_levels::generate(d, 3).unwrap();
        let t1 = std::time::Instant::now();
        for _ in 0..200 {
            std::hint::black_box(mujoban_sim::World::new(&l, env.config(), 0.0));
        }
        println!(
            "difficulty {d}: reset {:.2} ms, world build {:.3} ms",
            gen_ * 1e3,
            t1.elapsed().as_secs_f64() / 200.0 * 1e3
        );
    }
}
