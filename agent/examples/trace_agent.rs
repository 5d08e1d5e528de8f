//! Prints one episode of the oracle planner with a controller (the scripted one by default, or
//! the learned one of `models/controller`), one line per instruction issued (or every step
//! with `V=1`): pose, goal, box poses, rewards; with `V=1` also the walker's velocity along
//! the move, what the scripted controller would command from there (the learned
//! controller's teacher) and the action the controller then executed. A debugging aid for
//! controller work.
//!
//! `cargo run --release -p mujoban-agent --example trace_agent -- DIFFICULTY EPISODE [MAX_STEPS] [scripted|learned]`
//! (EPISODE is the index of the evaluation episode, as in `mujoban eval`; the learned
//! controller runs in one slot here, so an episode can end otherwise than in a 16-slot
//! evaluation).

use glam::Vec2;
use mujoban_agent::eval::{EvalConfig, Observed, ObserverError, eval_seed, run_episodes_with_needs};
use mujoban_agent::scripted::ScriptedController;
use mujoban_agent::{AgentSpec, Controller, ControllerKind, build_agent};
use mujoban_levels::Difficulty;
use mujoban_sim::{EnvConfig, LevelSource, TimeLimit, VecEnv};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let difficulty: Difficulty = args
        .get(1)
        .map(|s| s.parse())
        .transpose()?
        .unwrap_or(Difficulty::Medium);
    let episode: usize = args.get(2).map(|s| s.parse()).transpose()?.unwrap_or(0);
    let max_steps: u32 = args.get(3).map(|s| s.parse()).transpose()?.unwrap_or(4800);
    let controller: ControllerKind = args
        .get(4)
        .map(|s| s.parse())
        .transpose()?
        .unwrap_or(ControllerKind::Scripted);
    let verbose = std::env::var_os("V").is_some();
    let env = VecEnv::new(
        EnvConfig {
            level: LevelSource::Generated { difficulty },
            time_limit: TimeLimit::from_steps(max_steps)?,
            ..EnvConfig::default()
        },
        1,
    )?;
    let seed = eval_seed(&EvalConfig::default(), Some(difficulty), episode);
    let mut issued = u32::MAX;
    let mut teacher = ScriptedController::default();
    let mut previous_label: Option<[f32; 2]> = None;
    let mut observer = |o: &Observed<'_>| -> Result<(), ObserverError> {
        let stats = o.instructions.stats(0);
        if o.steps[0] == 0 {
            println!("{}", o.envs[0].level().expect("reset"));
        }
        let obs = o.batch.slot(0);
        if verbose {
            // The action just executed was chosen at the previous observation, where the
            // teacher's label was `previous_label`.
            if let Some(label) = previous_label.take() {
                println!(
                    "  executed (roll, steer) = ({:.2}, {:.2}) where the teacher said ({:.2}, {:.2})",
                    o.actions[0], o.actions[1], label[0], label[1]
                );
            }
        }
        if verbose && let Some(goal) = o.instructions.goal(0) {
            if stats.issued != issued {
                teacher.begin(goal, &obs);
            }
            let mut label = [0.0f32; 2];
            teacher.act(goal, &obs, &mut label);
            previous_label = Some(label);
            let along = Vec2::from_slice(&obs.walker_velocity[..2]).dot(goal.heading());
            println!(
                "  velocity along the move {along:.2} m/s, teacher (roll, steer) = ({:.2}, {:.2})",
                label[0], label[1]
            );
        }
        if stats.issued != issued || o.batch.rewards[0] != 0.0 || verbose {
            issued = stats.issued;
            let goal = o.instructions.goal(0);
            let boxes: Vec<String> = obs
                .box_poses
                .iter()
                .map(|b| format!("({:.2},{:.2})", b[0], b[1]))
                .collect();
            println!(
                "t={} {:?} target={:?} push_to={:?} pose=({:.2},{:.2},{:.2}) boxes={boxes:?} r={} issued/completed/timed out={}/{}/{}",
                o.steps[0],
                goal.map(|g| g.instruction),
                goal.map(|g| g.target),
                goal.and_then(|g| g.push).map(|p| p.to),
                obs.pose[0],
                obs.pose[1],
                obs.pose[2],
                o.batch.rewards[0],
                stats.issued,
                stats.completed,
                stats.timed_out
            );
        }
        Ok(())
    };
    let mut agent = build_agent(AgentSpec {
        controller,
        ..AgentSpec::CLASSICAL
    })?;
    let records = run_episodes_with_needs(
        env,
        agent.as_mut(),
        &[seed],
        Some(difficulty),
        &|| {},
        Some(&mut observer),
    )?;
    let r = &records[0];
    println!(
        "end at step {}: solved {}, failure {:?}",
        r.steps, r.solved, r.failure
    );
    Ok(())
}
