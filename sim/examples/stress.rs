//! High-speed stress: full throttle with a random steer held 40 steps, on generated
//! difficulty-5 levels; counts diverged/escaped episodes: `stress [episodes]`.
use mujoban_sim::{EnvConfig, LevelSource, RandomPolicy, StepType, VecEnv};

fn main() {
    let episodes: usize = std::env::args().nth(1).map_or(200, |s| s.parse().unwrap());
    let config = EnvConfig {
        level: LevelSource::Generated {
            difficulty: mujoban_levels::Difficulty::Hard,
        },
        time_limit: mujoban_sim::TimeLimit::from_steps(400).unwrap(),
        ..EnvConfig::default()
    };
    let b = 16;
    let mut env = VecEnv::new(config, b).unwrap();
    env.reset(7).unwrap();
    let mut policy = RandomPolicy::new(3, 2 * b, 40);
    let (mut done, mut diverged, mut max_speed) = (0, 0, 0.0f32);
    while done < episodes {
        let mut a = policy.act().to_vec();
        for i in 0..b {
            a[2 * i] = -1.0;
        }
        let out = env.step(&a).unwrap();
        for i in 0..b {
            max_speed = max_speed.max(out.proprio[9 * i].abs());
            if out.step_types[i] == StepType::Last as u8 {
                done += 1;
                diverged += out.diverged[i] as usize;
            }
        }
    }
    println!(
        "{done} episodes at full throttle: {diverged} diverged or escaped; max forward speed {max_speed:.2} m/s"
    );
}
