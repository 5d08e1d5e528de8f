//! Fidelity metrics and time for a substep / iteration sweep: `sweep SUBSTEP,ITERS,PGS ...`.
use mujoban_sim::{Env, EnvConfig, LevelSource, PhysicsConfig, StepType};
const OPEN: &str = "##########\n#        #\n#        #\n#        #\n#@       #\n#        #\n#        #\n#        #\n#      $.#\n##########\n";
const PUSH: &str = "##########\n#        #\n#        #\n#        #\n#@ $  .  #\n#        #\n#        #\n#        #\n#        #\n##########\n";
const PUSH20: &str = "##########\n#        #\n#        #\n#        #\n#  @$  . #\n#        #\n#        #\n#        #\n#        #\n##########\n";

fn roll(
    level: &str,
    pegs: bool,
    yaw: f32,
    steps: usize,
    p: PhysicsConfig,
    act: impl Fn(usize) -> [f32; 2],
) -> (Vec<[f32; 6]>, Option<usize>) {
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
    let mut out = Vec::new();
    let mut solved = None;
    for i in 0..steps {
        let ts = env.step(&act(i)).unwrap();
        let o = &ts.observation;
        let b = o.box_poses.first().copied().unwrap_or([0.0; 3]);
        out.push([o.pose[0], o.pose[1], o.proprio[0], o.proprio[5], b[0], b[1]]);
        if ts.solved {
            solved = Some(i + 1);
        }
        if ts.step_type == StepType::Last {
            break;
        }
    }
    (out, solved)
}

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
    for &(sub, it, pgs) in &combos {
        let p = PhysicsConfig {
            substep: sub,
            solver_iterations: it,
            pgs_iterations: pgs,
            ..PhysicsConfig::default()
        };
        let t0 = std::time::Instant::now();
        let (f, _) = roll(OPEN, false, 0.0, 30, p, |_| [-1.0, 0.0]);
        let (c, _) = roll(OPEN, false, 0.0, 28, p, |i| {
            if i < 20 { [-1.0, 0.0] } else { [0.0, 0.0] }
        });
        let (s, _) = roll(OPEN, false, 0.0, 40, p, |_| [0.0, 1.0]);
        let (_, solved) = roll(PUSH, true, 0.0, 80, p, |_| [-0.6, 0.0]);
        let (j, _) = roll(PUSH20, true, -0.349_065_85, 60, p, |_| [-0.6, 0.0]);
        let (d, _) = roll(PUSH20, false, -0.349_065_85, 60, p, |_| [-0.6, 0.0]);
        let (g, _) = roll(OPEN, true, -std::f32::consts::FRAC_PI_4, 40, p, |_| [-0.5, 0.0]);
        let ms = t0.elapsed().as_secs_f64() * 1e3;
        println!(
            "sub {sub} it {it} pgs {pgs}: v {:.2}/{:.2}/{:.2}/{:.2} (1.78/3.35/4.40/4.78) d1 {:.2} (2.99) coast {:.2} (1.82) yaw {:.2}/{:.2}/{:.2} (3.15/5.23/6.16) plateau {:.2} (6.39) solve {:?} (46) jam box {:.2},{:.2} (0.51,0.46) drift box {:.2},{:.2} (1.80,0.19) diag {:.3},{:.3} (-3.166,0.166) [{ms:.0} ms]",
            f[3][2],
            f[9][2],
            f[18][2],
            f[27][2],
            f[19][0] + 3.5,
            c[27][2],
            -s[3][3],
            -s[9][3],
            -s[18][3],
            -s[39][3],
            solved,
            j[59][4],
            j[59][5],
            d[59][4],
            d[59][5],
            g[39][0],
            g[39][1]
        );
    }
}
