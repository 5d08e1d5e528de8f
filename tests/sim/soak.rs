//! Soak: many random-action steps over many generated levels with no panic, no NaN and flat
//! memory. Ignored by default; run with
//! `cargo test --release --test integration sim::soak -- --ignored --nocapture`
//! (`MUJOBAN_SOAK_STEPS` sets the total number of env steps, default 1,000,000).

use mujoban_sim::{EnvConfig, LevelSource, RandomPolicy, VecEnv};

fn rss_kib() -> Option<u64> {
    let s = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = s.lines().find(|l| l.starts_with("VmRSS:"))?;
    line.split_whitespace().nth(1)?.parse().ok()
}

#[test]
#[ignore = "long: about a minute or more in release on 2 cores"]
fn one_million_random_steps_without_panic_nan_or_growth() {
    let total: u64 = std::env::var("MUJOBAN_SOAK_STEPS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(1_000_000);
    let b = 16;
    let t0 = std::time::Instant::now();
    let (mut steps, mut episodes, mut diverged, mut solved) = (0u64, 0u64, 0u64, 0u64);
    let mut rss = Vec::new();
    let mut policy = RandomPolicy::new(1, 2, 1);
    let mut actions = vec![0.0; b * 2];
    let mut round = 0u64;
    while steps < total {
        // A new batch per round: each difficulty in turn, new levels every episode.
        let difficulty = mujoban_levels::Difficulty::ALL[(round % 5) as usize];
        let config = EnvConfig {
            level: LevelSource::Generated { difficulty },
            time_limit: mujoban_sim::TimeLimit::from_steps(200).unwrap(),
            ..EnvConfig::default()
        };
        let mut env = VecEnv::new(config, b).unwrap();
        env.reset(round).unwrap();
        for _ in 0..2000 {
            policy.fill(&mut actions);
            let out = env.step(&actions).unwrap();
            assert!(
                out.pose
                    .iter()
                    .chain(&out.proprio)
                    .chain(&out.box_poses)
                    .chain(&out.rewards)
                    .all(|x| x.is_finite())
            );
            episodes += out.step_types.iter().filter(|&&s| s == 2).count() as u64;
            diverged += out.diverged.iter().map(|&d| d as u64).sum::<u64>();
            solved += out.solved.iter().map(|&d| d as u64).sum::<u64>();
            steps += b as u64;
        }
        round += 1;
        rss.extend(rss_kib());
    }
    let secs = t0.elapsed().as_secs_f64();
    println!(
        "soak: {steps} steps, {episodes} episodes ended, {solved} solved, {diverged} diverged, {:.0} steps/s, RSS KiB first/last/max {:?}/{:?}/{:?}",
        steps as f64 / secs,
        rss.first(),
        rss.last(),
        rss.iter().max()
    );
    println!("RSS KiB after each round (difficulty 1-5 in turn): {rss:?}");
    // Flat memory: after the first cycle of five difficulties (which warms up allocator pools
    // and the generator's search buffers), RSS never exceeds that cycle's peak by 32 MiB.
    if rss.len() >= 10 {
        let first_cycle = rss[..5].iter().copied().max().unwrap_or(0);
        let later = rss[5..].iter().copied().max().unwrap_or(0);
        assert!(
            later <= first_cycle + 32 * 1024,
            "memory grew from {first_cycle} KiB to {later} KiB"
        );
    }
}
