//! Fidelity against the original Mujoban (dm_control 1.0.14 / MuJoCo 2.3.7, 1 ms physics,
//! 0.05 s control steps): every trace of both public reference sets (`tests/data/`, copied from
//! the reference folder; the first set with its scripted actions written out per step) is
//! replayed through the library's [`mujoban_sim::fidelity::evaluate`] with the default physics,
//! and each trace's checks are asserted against the targets ([`Tolerances::default`]):
//! speed within 10% (median over steps with |v| >= 0.3 m/s), heading within 0.1 rad at the end
//! of steering traces, every box in the original's cell, the same reward sequence, a solve
//! within 15% of the original's step, the walker's end within 0.25 m.
//!
//! Expected physics: at full throttle the rolling ball slips briefly (250 N of drive against
//! 216 N of friction), then rolls with time constant 22.4 kg x 0.2^2 / 2 = 0.45 s towards
//! 5 m/s; released it coasts on the roll damping alone; steering from rest sticks below the
//! ~4.4 N m of torsional friction (steer 0.1 does not turn) and reaches a plateau where the
//! drive balances 4 N m s damping and that friction; boxes follow the grid lines between pegs
//! or jam on them; a ball rolling into a peg stops against it.

use mujoban_sim::fidelity::{Summary, evaluate};
use mujoban_sim::trace::replay;
use mujoban_sim::{Env, EnvConfig, LevelSource, PhysicsConfig, Tolerances, TraceFile};

const REFERENCE: &str = include_str!("../data/reference_traces.json");
const V2: &str = include_str!("../data/traces_v2.json");

/// Traces whose outcome is chaotic, with why; only their outcome checks are asserted.
const CHAOTIC: [(&str, &str); 0] = [];

/// Checks asserted on a chaotic trace: where the boxes end and what the rewards were.
const OUTCOME_CHECKS: [&str; 3] = ["box_cells", "rewards", "solve_step"];

fn summary(text: &str, origin: &str) -> Summary {
    let file = TraceFile::from_json(text, origin).expect("trace file parses");
    evaluate(&file.traces, &PhysicsConfig::default(), &Tolerances::default()).expect("replay")
}

/// Prints every asserted check of every trace (measured, limit), then asserts them all.
fn assert_every_trace_passes(s: &Summary, expected_traces: usize) {
    assert_eq!(s.traces.len(), expected_traces, "trace count");
    let mut failures = Vec::new();
    for r in &s.traces {
        let chaotic = CHAOTIC.iter().find(|(n, _)| *n == r.name);
        if let Some((_, why)) = chaotic {
            println!("{}: chaotic ({why}); outcome checks only", r.name);
        }
        for c in &r.checks {
            if chaotic.is_some() && !OUTCOME_CHECKS.contains(&c.name.as_str()) {
                continue;
            }
            println!(
                "{:<32} {:<10} measured {:>8.4} limit {:>6.3} {}",
                r.name,
                c.name,
                c.measured,
                c.limit,
                if c.pass { "ok" } else { "FAIL" }
            );
            if !c.pass {
                failures.push(format!("{} {}: {} > {}", r.name, c.name, c.measured, c.limit));
            }
        }
    }
    assert!(
        failures.is_empty(),
        "fidelity checks failed:\n{}",
        failures.join("\n")
    );
}

#[test]
fn every_trace_of_the_first_reference_set_meets_the_targets() {
    assert_every_trace_passes(&summary(REFERENCE, "reference_traces.json"), 12);
}

#[test]
fn every_trace_of_the_second_reference_set_meets_the_targets() {
    assert_every_trace_passes(&summary(V2, "traces_v2.json"), 27);
}

/// The replay builds its world as the environment does: replaying a trace and stepping an
/// `Env` on the same level, heading and actions give bit-identical walker poses and rewards.
#[test]
fn replay_steps_the_same_world_as_the_environment() {
    let file = TraceFile::from_json(V2, "traces_v2.json").unwrap();
    let trace = file.traces.iter().find(|t| t.name == "push_5deg_pegs").unwrap();
    let r = replay(trace, &PhysicsConfig::default()).unwrap();
    let config = EnvConfig {
        level: LevelSource::Inline {
            text: trace.level_text(),
        },
        pegs: trace.pegs,
        spawn_yaw: Some(-trace.heading0),
        time_limit: 100_000,
        ..EnvConfig::default()
    };
    let mut env = Env::new(config).unwrap();
    env.reset(0).unwrap();
    for (i, s) in r.steps.iter().enumerate() {
        let a = trace.actions[i.min(trace.actions.len() - 1)];
        let ts = env.step(&a).unwrap();
        let p = ts.observation.pose;
        assert_eq!(
            [p[0], p[1], p[2]],
            [s.walker_xy[0], s.walker_xy[1], s.walker_yaw],
            "step {i}"
        );
        assert_eq!(ts.reward, s.reward, "reward of step {i}");
    }
    assert!(r.solve_step.is_some(), "the 5-degree push solves");
}
