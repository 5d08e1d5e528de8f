//! Arguments shared by several subcommands, parsed into library values in one place.

use anyhow::{Context, Result};
use mujoban_agent::{
    Agent, AgentOptions, AgentSpec, ControllerKind, PerceptionKind, PlannerKind, build_agent_with,
};
use mujoban_learn::planner::Greedy;
use mujoban_levels::BOXOBAN_DIR_VAR;
use mujoban_sim::{EnvConfig, TimeLimit};
use std::path::PathBuf;

/// Which agent to run, named the way the paper's table composes them.
#[derive(clap::Args, Clone, Debug)]
pub struct AgentArgs {
    /// Shorthand for a whole agent: `classical` = `--perception true --planner oracle
    /// --controller scripted`, `all-learned` = every module learned. Overrides the three
    /// module flags.
    #[arg(long)]
    agent: Option<String>,
    /// Where the planner's abstract state comes from: `true` or `learned`.
    #[arg(long, default_value = "true")]
    perception: PerceptionKind,
    /// What chooses instructions: `oracle` (the solver) or `learned`.
    #[arg(long, default_value = "oracle")]
    planner: PlannerKind,
    /// What executes instructions: `scripted` or `learned`.
    #[arg(long, default_value = "scripted")]
    controller: ControllerKind,
    /// How a learned planner reads its action (default: the planner's `acting.toml`, else
    /// `safe`): `checked` (as `safe`, first skipping pushes the solver's pruning rules prove
    /// dead), `safe` (as `fresh`, first skipping moves the network's dead head calls dead),
    /// `fresh` (the best move that moves something and leads to a position the episode has
    /// not planned from, else to the one it planned from least often), `legal` (the best move that moves something) or `any` (the raw
    /// argmax).
    #[arg(long)]
    planner_greedy: Option<GreedyArg>,
    /// Whether a learned planner averages its network's outputs over the eight symmetries
    /// of the grid (default: the planner's `acting.toml`).
    #[arg(long, value_name = "BOOL")]
    planner_symmetries: Option<bool>,
    /// With learned perception, do not tell the planner when an instruction timed out (by
    /// default it then avoids that move from that estimated position for the rest of the
    /// episode).
    #[arg(long)]
    no_failure_feedback: bool,
    /// With learned perception, control steps the agent turns on the spot at the start of
    /// each episode before it plans (default: perception's `acting.toml`; in 40 steps every
    /// direction has been in view).
    #[arg(long, value_name = "STEPS")]
    look_around: Option<u32>,
    /// With learned perception, whether the agent also looks around after each instruction
    /// that timed out (default: perception's `acting.toml`).
    #[arg(long, value_name = "BOOL")]
    look_after_timeout: Option<bool>,
    /// With learned perception, whether the agent also looks around from each cell it is
    /// about to plan from for the first time in an episode (default: perception's
    /// `acting.toml`).
    #[arg(long, value_name = "BOOL")]
    look_at_new_cells: Option<bool>,
    /// With learned perception, how many instructions of each episode the agent may spend
    /// walking to floor it has not been near before its planner plans (default:
    /// perception's `acting.toml`; 0 turns it off).
    #[arg(long, value_name = "MOVES")]
    explore_moves: Option<u32>,
    /// With learned perception, how many instructions of each episode the agent may spend
    /// walking to floor it has not been near while its estimate is a position the solver's
    /// pruning rules prove dead (default: perception's `acting.toml`; 0 turns it off).
    #[arg(long, value_name = "MOVES")]
    explore_when_dead: Option<u32>,
    /// With learned perception, whether the agent writes each push it completes into
    /// perception's estimate (default: perception's `acting.toml`).
    #[arg(long, value_name = "BOOL")]
    remember_pushes: Option<bool>,
}

/// A learned planner's decoding rule on the command line (`mujoban_learn::planner::Greedy`).
#[derive(Clone, Copy, Debug, clap::ValueEnum)]
pub enum GreedyArg {
    /// As `fresh`, first skipping the moves the network's dead head calls dead.
    Safe,
    /// As `safe`, first skipping the pushes the solver's pruning rules prove dead (dead
    /// squares, frozen boxes, no box-target assignment): a hand-written check, not learned.
    Checked,
    /// The best move that changes the position and leads somewhere new in the attempt (else
    /// to the position entered least often).
    Fresh,
    /// The best move that changes the position.
    Legal,
    /// The raw argmax.
    Any,
}

impl From<GreedyArg> for Greedy {
    fn from(g: GreedyArg) -> Self {
        match g {
            GreedyArg::Safe => Greedy::Safe,
            GreedyArg::Checked => Greedy::Checked,
            GreedyArg::Fresh => Greedy::Fresh,
            GreedyArg::Legal => Greedy::Legal,
            GreedyArg::Any => Greedy::Any,
        }
    }
}

impl AgentArgs {
    /// The agent these arguments name.
    pub fn spec(&self) -> Result<AgentSpec> {
        match self.agent.as_deref() {
            None => Ok(AgentSpec {
                perception: self.perception,
                planner: self.planner,
                controller: self.controller,
            }),
            Some("classical") => Ok(AgentSpec::CLASSICAL),
            Some("all-learned") => Ok(AgentSpec::ALL_LEARNED),
            Some(other) => anyhow::bail!(
                "unknown agent {other:?}; available shorthands: classical, all-learned (or name the modules with --perception, --planner, --controller)"
            ),
        }
    }

    /// Builds the agent.
    pub fn build(&self) -> Result<Box<dyn Agent>> {
        let spec = self.spec()?;
        let options = AgentOptions {
            planner_greedy: self.planner_greedy.map(Into::into),
            planner_symmetries: self.planner_symmetries,
            failure_feedback: !self.no_failure_feedback,
            look_around_steps: self.look_around,
            look_after_timeout: self.look_after_timeout,
            look_at_new_cells: self.look_at_new_cells,
            explore_moves: self.explore_moves,
            explore_when_dead: self.explore_when_dead,
            remember_pushes: self.remember_pushes,
        };
        build_agent_with(spec, options).with_context(|| format!("building agent {spec}"))
    }
}

/// The episode limit of `seconds` at `env`'s control step.
pub fn parse_time_limit(seconds: f64, env: &EnvConfig) -> Result<TimeLimit> {
    TimeLimit::from_seconds(seconds, env.control_dt).context("--time-limit (seconds)")
}

/// The Boxoban directory of a `--boxoban [DIR]` flag: the given directory, or with no value
/// the one named by `MUJOBAN_BOXOBAN_DIR` (an error naming the variable when it is unset).
pub fn boxoban_dir(flag: Option<Option<PathBuf>>) -> Result<Option<PathBuf>> {
    match flag {
        None => Ok(None),
        Some(Some(dir)) => Ok(Some(dir)),
        Some(None) => match std::env::var_os(BOXOBAN_DIR_VAR) {
            Some(dir) => Ok(Some(PathBuf::from(dir))),
            None => Err(mujoban_levels::Error::NoBoxobanDir.into()),
        },
    }
}

/// The evaluation protocol's settings shared by `mujoban eval` and `mujoban table`.
#[derive(clap::Args)]
pub struct ProtocolArgs {
    /// Episodes per difficulty (the paper's protocol: 512).
    #[arg(long, default_value_t = 512)]
    pub episodes: usize,
    /// Episode time limit, seconds of simulated time (240 s = 4800 steps).
    #[arg(long, default_value = "240")]
    pub time_limit: f64,
    /// Offset of the seeds.
    #[arg(long, default_value_t = 0)]
    pub seed_offset: u64,
    /// Which seeds: `evaluation` (bit 63 set; every reported figure) or `validation` (bit 62
    /// set, bit 63 clear; for choosing an operating point without the evaluation seeds).
    #[arg(long, default_value = "evaluation")]
    pub seeds: mujoban_agent::SeedSet,
    /// Slots of the batched environment.
    #[arg(long, default_value_t = 16)]
    pub batch: usize,
}

impl ProtocolArgs {
    /// The evaluation settings these arguments give (the rest default).
    pub fn config(&self) -> Result<mujoban_agent::EvalConfig> {
        let mut config = mujoban_agent::EvalConfig {
            episodes: self.episodes,
            seed_offset: self.seed_offset,
            seeds: self.seeds,
            batch: self.batch,
            ..mujoban_agent::EvalConfig::default()
        };
        config.time_limit = parse_time_limit(self.time_limit, &config.env)?;
        Ok(config)
    }
}
