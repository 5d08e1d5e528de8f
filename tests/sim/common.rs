//! Scripted rollouts shared by the `sim` tests.

use mujoban_sim::{Env, EnvConfig, LevelSource, StepType, TimeStep};

/// The open room of the walker traces (`roll_*`, `steer_*`, `diag_*`): spawn at (-3.5, 0.5).
pub const OPEN: &str = "##########\n#        #\n#        #\n#        #\n#@       #\n#        #\n#        #\n#        #\n#      $.#\n##########\n";
/// The straight push: spawn (-3.5, 0.5), box (-1.5, 0.5), pad (1.5, 0.5).
pub const PUSH: &str = "##########\n#        #\n#        #\n#        #\n#@ $  .  #\n#        #\n#        #\n#        #\n#        #\n##########\n";

/// A config for a scripted scenario: one inline level, fixed heading, no time limit to speak of.
pub fn scenario(level: &str, pegs: bool, yaw: f32) -> EnvConfig {
    EnvConfig {
        level: LevelSource::Inline { text: level.into() },
        pegs,
        spawn_yaw: Some(yaw),
        time_limit: mujoban_sim::TimeLimit::from_steps(100_000).unwrap(),
        ..EnvConfig::default()
    }
}

/// Runs `steps` control steps of `action(i)` (stopping after a `Last`); returns the time
/// steps after each action (index `i` is at t = 0.05 (i + 1) s).
pub fn rollout(config: EnvConfig, steps: usize, action: impl Fn(usize) -> [f32; 2]) -> Vec<TimeStep> {
    let mut env = Env::new(config).expect("valid config");
    env.reset(0).expect("reset");
    let mut out = Vec::with_capacity(steps);
    for i in 0..steps {
        let ts = env.step(&action(i)).expect("step");
        let last = ts.step_type == StepType::Last;
        out.push(ts);
        if last {
            break;
        }
    }
    out
}
