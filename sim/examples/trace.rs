//! Prints the reference scenarios of the fidelity tests (for tuning):
//! `trace [substep] [iters] [name-filter] [pgs]`.
use mujoban_sim::{Env, EnvConfig, LevelSource, PhysicsConfig};

const OPEN: &str = "##########\n#        #\n#        #\n#        #\n#@       #\n#        #\n#        #\n#        #\n#      $.#\n##########\n";
const PUSH: &str = "##########\n#        #\n#        #\n#        #\n#@ $  .  #\n#        #\n#        #\n#        #\n#        #\n##########\n";
const PUSH20: &str = "##########\n#        #\n#        #\n#        #\n#  @$  . #\n#        #\n#        #\n#        #\n#        #\n##########\n";
const CHAIN: &str = "##########\n#        #\n#        #\n#        #\n#@$$  .. #\n#        #\n#        #\n#        #\n#        #\n##########\n";

fn run(
    name: &str,
    level: &str,
    pegs: bool,
    yaw: f32,
    steps: usize,
    act: impl Fn(usize) -> [f32; 2],
    p: PhysicsConfig,
) {
    let cfg = EnvConfig {
        level: LevelSource::Inline { text: level.into() },
        pegs,
        spawn_yaw: Some(yaw),
        physics: p,
        time_limit: mujoban_sim::TimeLimit::from_steps(10_000).unwrap(),
        ..EnvConfig::default()
    };
    let mut env = Env::new(cfg).unwrap();
    env.reset(0).unwrap();
    println!("== {name}");
    let t0 = std::time::Instant::now();
    for i in 0..steps {
        let ts = env.step(&act(i)).unwrap();
        let o = &ts.observation;
        let k = i + 1;
        if k % 4 == 0 || k <= 2 || ts.reward != 0.0 || ts.step_type == mujoban_sim::StepType::Last {
            println!(
                " t={:.2} xy=({:.3},{:.3}) yaw={:.3} v={:.3} w={:.3} r={} boxes={:?}",
                k as f32 * 0.05,
                o.pose[0],
                o.pose[1],
                o.pose[2],
                o.proprio[0],
                o.proprio[5],
                ts.reward,
                o.box_poses
                    .iter()
                    .map(|b| [(b[0] * 1000.0).round() / 1000.0, (b[1] * 1000.0).round() / 1000.0])
                    .collect::<Vec<_>>()
            );
        }
        if ts.step_type == mujoban_sim::StepType::Last {
            break;
        }
    }
    println!(" ({:.1} ms)", t0.elapsed().as_secs_f64() * 1e3);
}

fn main() {
    let a: Vec<String> = std::env::args().collect();
    let substep: f32 = a.get(1).map_or(0.01, |s| s.parse().unwrap());
    let iters: usize = a.get(2).map_or(4, |s| s.parse().unwrap());
    let only = a.get(3).cloned().unwrap_or_default();
    let pgs: usize = a.get(4).map_or(1, |s| s.parse().unwrap());
    let p = PhysicsConfig {
        substep,
        solver_iterations: iters,
        pgs_iterations: pgs,
        ..PhysicsConfig::default()
    };
    let go = |n: &str| only.is_empty() || n.contains(&only);
    if go("roll") {
        run("roll_forward_full", OPEN, false, 0.0, 40, |_| [-1.0, 0.0], p);
    }
    if go("coast") {
        run(
            "roll_then_coast",
            OPEN,
            false,
            0.0,
            60,
            |i| if i < 20 { [-1.0, 0.0] } else { [0.0, 0.0] },
            p,
        );
    }
    if go("steer") {
        run("steer_right_full", OPEN, false, 0.0, 40, |_| [0.0, 1.0], p);
    }
    if go("steer") {
        run("steer_left_half", OPEN, false, 0.0, 40, |_| [0.0, -0.5], p);
    }
    if go("curve") {
        run("roll_and_steer", OPEN, false, 0.0, 60, |_| [-0.5, 0.5], p);
    }
    if go("push") {
        run("box_push_pegs", PUSH, true, 0.0, 60, |_| [-0.6, 0.0], p);
    }
    if go("push") {
        run("box_push_nopegs", PUSH, false, 0.0, 60, |_| [-0.6, 0.0], p);
    }
    if go("20") {
        run("push20_pegs", PUSH20, true, -0.349_065_85, 60, |_| [-0.6, 0.0], p);
    }
    if go("20") {
        run(
            "push20_nopegs",
            PUSH20,
            false,
            -0.349_065_85,
            60,
            |_| [-0.6, 0.0],
            p,
        );
    }
    if go("diag") {
        run(
            "diag_45deg_peg_block",
            OPEN,
            true,
            -std::f32::consts::FRAC_PI_4,
            40,
            |_| [-0.5, 0.0],
            p,
        );
    }
    if go("chain") {
        run("chain_push_pegs", CHAIN, true, 0.0, 80, |_| [-0.7, 0.0], p);
    }
}
