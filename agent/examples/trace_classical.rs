//! Prints one episode of the classical agent, one line per instruction issued (or every step
//! with `V=1`): pose, goal, box poses, rewards. A debugging aid for controller work.
//!
//! `cargo run --release -p mujoban-agent --example trace_classical -- DIFFICULTY EPISODE [MAX_STEPS]`
//! (EPISODE is the index of the evaluation episode, as in `mujoban eval`).

use mujoban_agent::eval::{EvalConfig, eval_seed};
use mujoban_agent::{Agent, classical_agent};
use mujoban_sim::{EnvConfig, LevelSource, StepType, env::Env};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let difficulty: u8 = args.get(1).map(|s| s.parse()).transpose()?.unwrap_or(4);
    let episode: usize = args.get(2).map(|s| s.parse()).transpose()?.unwrap_or(0);
    let max_steps: u32 = args.get(3).map(|s| s.parse()).transpose()?.unwrap_or(4800);
    let verbose = std::env::var_os("V").is_some();
    let mut env = Env::new(EnvConfig {
        level: LevelSource::Generated { difficulty },
        time_limit: max_steps,
        ..EnvConfig::default()
    })?;
    let mut ts = env.reset(eval_seed(&EvalConfig::default(), difficulty, episode))?;
    println!("{}", env.level().expect("reset"));
    let mut agent = classical_agent();
    agent.reset(&ts);
    let mut action = vec![0.0; env.action_dim()];
    let mut issued = 0;
    for t in 0..max_steps {
        agent.act(&ts, &mut action);
        ts = env.step(&action)?;
        let stats = agent.stats();
        if stats.issued != issued || ts.reward != 0.0 || verbose {
            issued = stats.issued;
            let o = &ts.observation;
            let goal = agent.goal();
            let boxes: Vec<String> = o
                .box_poses
                .iter()
                .map(|b| format!("({:.2},{:.2})", b[0], b[1]))
                .collect();
            println!(
                "t={t} {:?} target={:?} push_to={:?} pose=({:.2},{:.2},{:.2}) action=({:.2},{:.2}) boxes={boxes:?} r={} issued/completed/timed out={}/{}/{}",
                goal.map(|g| g.instruction),
                goal.map(|g| g.target),
                goal.and_then(|g| g.push).map(|p| p.to),
                o.pose[0],
                o.pose[1],
                o.pose[2],
                action[0],
                action[1],
                ts.reward,
                stats.issued,
                stats.completed,
                stats.timed_out
            );
        }
        if ts.step_type == StepType::Last {
            println!("end at step {t}: solved {}", ts.solved);
            break;
        }
    }
    Ok(())
}
