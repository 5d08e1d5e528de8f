//! The evaluation protocol of the paper (AGENT.md section 6): episodes at difficulties 1, 4, 5
//! on seeds disjoint from training seeds, success = solved within the time limit (240 s =
//! 4800 steps), success rates, reward mean and std, steps, and why failures failed.
//!
//! Instead of generated difficulties, a level set (a Boxoban directory or a level file) can be
//! evaluated; it is reported as "difficulty" 0.

use crate::agent::Agent;
use crate::error::{Error, Result};
use mujoban_sim::{EnvConfig, LevelSource, StepType, env::Env};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::path::PathBuf;
use std::time::Instant;

/// Evaluation seeds have this bit set; training seeds must not (they are drawn below 2^63).
pub const EVAL_SEED_BIT: u64 = 1 << 63;

/// Settings of an evaluation run.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct EvalConfig {
    /// Difficulties to evaluate (default 1, 4, 5: easy, medium, hard).
    pub difficulties: Vec<u8>,
    /// Episodes per difficulty (default 512).
    pub episodes: usize,
    /// Episode limit in control steps (default 4800 = 240 s).
    pub time_limit: u32,
    /// Offset of the evaluation seeds (default 0); episode `i` of difficulty `d` uses seed
    /// `EVAL_SEED_BIT | offset + d * 1_000_000 + i`.
    pub seed_offset: u64,
    /// Evaluate on levels sampled (by episode seed) from this Boxoban directory or level file
    /// instead of the generated difficulties, reported as difficulty 0 (default `None`).
    pub level_set: Option<PathBuf>,
    /// The environment besides level and time limit (default: the peg world, rolling ball).
    pub env: EnvConfig,
}

impl Default for EvalConfig {
    fn default() -> Self {
        EvalConfig {
            difficulties: vec![1, 4, 5],
            episodes: 512,
            time_limit: mujoban_sim::EVAL_TIME_LIMIT,
            seed_offset: 0,
            level_set: None,
            env: EnvConfig::default(),
        }
    }
}

/// Why an episode was not solved.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize, PartialOrd, Ord)]
pub enum Failure {
    /// The planner met a state it could not solve (e.g. a box jammed off the grid lines or
    /// pushed into a deadlock).
    UnsolvableState,
    /// At least one instruction timed out, and the time limit ran out.
    InstructionTimeout,
    /// The time limit ran out with every instruction completing.
    TimeLimit,
    /// The physics diverged.
    Diverged,
}

impl Failure {
    /// A short label for tables.
    pub fn label(self) -> &'static str {
        match self {
            Failure::UnsolvableState => "unsolvable state",
            Failure::InstructionTimeout => "instruction timeout",
            Failure::TimeLimit => "time limit",
            Failure::Diverged => "diverged",
        }
    }
}

/// One evaluated episode.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct EpisodeRecord {
    /// Difficulty 1-5.
    pub difficulty: u8,
    /// Episode seed.
    pub seed: u64,
    /// Solved within the limit.
    pub solved: bool,
    /// Sum of rewards.
    pub reward: f32,
    /// Control steps taken.
    pub steps: u32,
    /// Why it failed, if it did.
    pub failure: Option<Failure>,
    /// Instructions issued, completed, timed out.
    pub instructions: [u32; 3],
}

/// Aggregates for one difficulty.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct DifficultyReport {
    /// Difficulty 1-5.
    pub difficulty: u8,
    /// Episodes run.
    pub episodes: usize,
    /// Fraction solved.
    pub success_rate: f64,
    /// Mean episode reward.
    pub reward_mean: f64,
    /// Standard deviation of the episode reward.
    pub reward_std: f64,
    /// Mean control steps per episode.
    pub steps_mean: f64,
    /// Mean control steps of solved episodes.
    pub steps_solved_mean: f64,
    /// Failure counts by kind.
    pub failures: Vec<(Failure, usize)>,
    /// Instructions issued, completed, timed out (summed).
    pub instructions: [u64; 3],
}

/// The result of [`evaluate`].
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct EvalReport {
    /// The agent's name.
    pub agent: String,
    /// The settings.
    pub config: EvalConfig,
    /// Per difficulty, in the order asked.
    pub difficulties: Vec<DifficultyReport>,
    /// Wall-clock seconds.
    pub wall_seconds: f64,
    /// Threads used.
    pub threads: usize,
    /// Every episode.
    pub episodes: Vec<EpisodeRecord>,
}

/// The seed of episode `i` at `difficulty`.
pub fn eval_seed(config: &EvalConfig, difficulty: u8, i: usize) -> u64 {
    EVAL_SEED_BIT | (config.seed_offset + difficulty as u64 * 1_000_000 + i as u64)
}

/// Runs one episode of `agent` in `env` from `seed`.
pub fn run_episode(env: &mut Env, agent: &mut dyn Agent, seed: u64, difficulty: u8) -> Result<EpisodeRecord> {
    let mut ts = env.reset(seed)?;
    agent.reset(&ts);
    let mut action = vec![0.0; env.action_dim()];
    let (mut reward, mut steps) = (0.0, 0);
    loop {
        agent.act(&ts, &mut action);
        ts = env.step(&action)?;
        reward += ts.reward;
        steps += 1;
        if ts.step_type == StepType::Last {
            break;
        }
    }
    let stats = agent.stats();
    let failure = if ts.solved {
        None
    } else if ts.diverged {
        Some(Failure::Diverged)
    } else if stats.unsolvable {
        Some(Failure::UnsolvableState)
    } else if stats.timed_out > 0 {
        Some(Failure::InstructionTimeout)
    } else {
        Some(Failure::TimeLimit)
    };
    Ok(EpisodeRecord {
        difficulty,
        seed,
        solved: ts.solved,
        reward,
        steps,
        failure,
        instructions: [stats.issued, stats.completed, stats.timed_out],
    })
}

/// Evaluates agents made by `make_agent` (one per worker) under `config`, on all rayon
/// threads; `progress` is called after each episode.
pub fn evaluate(
    make_agent: &(dyn Fn() -> Box<dyn Agent> + Sync),
    config: &EvalConfig,
    progress: &(dyn Fn() + Sync),
) -> Result<EvalReport> {
    let groups: Vec<u8> = if config.level_set.is_some() {
        vec![0]
    } else {
        config.difficulties.clone()
    };
    if config.episodes == 0 || groups.is_empty() {
        return Err(Error::Config(
            "need at least one difficulty and one episode".into(),
        ));
    }
    if let Some(d) = groups
        .iter()
        .find(|d| config.level_set.is_none() && !(1..=5).contains(*d))
    {
        return Err(Error::Config(format!("difficulty {d} is not in 1..=5")));
    }
    let t0 = Instant::now();
    let jobs: Vec<(u8, usize)> = groups
        .iter()
        .flat_map(|&d| (0..config.episodes).map(move |i| (d, i)))
        .collect();
    let name = make_agent().name().to_string();
    let episodes: Vec<EpisodeRecord> = jobs
        .par_iter()
        .map_init(
            || (make_agent(), None::<(u8, Env)>),
            |(agent, env_slot), &(d, i)| {
                if env_slot.as_ref().is_none_or(|(ed, _)| *ed != d) {
                    let level = match &config.level_set {
                        Some(path) if path.is_dir() => LevelSource::Boxoban { dir: path.clone() },
                        Some(path) => LevelSource::File { path: path.clone() },
                        None => LevelSource::Generated { difficulty: d },
                    };
                    let env_config = EnvConfig {
                        level,
                        time_limit: config.time_limit,
                        ..config.env.clone()
                    };
                    *env_slot = Some((d, Env::new(env_config)?));
                }
                let env = &mut env_slot.as_mut().expect("set above").1;
                let record = run_episode(env, agent.as_mut(), eval_seed(config, d, i), d);
                progress();
                record
            },
        )
        .collect::<Result<_>>()?;
    let difficulties = groups
        .iter()
        .map(|&d| summarise(d, episodes.iter().filter(|e| e.difficulty == d)))
        .collect();
    Ok(EvalReport {
        agent: name,
        config: config.clone(),
        difficulties,
        wall_seconds: t0.elapsed().as_secs_f64(),
        threads: rayon::current_num_threads(),
        episodes,
    })
}

fn summarise<'a>(difficulty: u8, eps: impl Iterator<Item = &'a EpisodeRecord>) -> DifficultyReport {
    let eps: Vec<&EpisodeRecord> = eps.collect();
    let n = eps.len().max(1) as f64;
    let mean = |f: &dyn Fn(&EpisodeRecord) -> f64| eps.iter().map(|e| f(e)).sum::<f64>() / n;
    let reward_mean = mean(&|e| e.reward as f64);
    let reward_std = (mean(&|e| (e.reward as f64 - reward_mean).powi(2))).sqrt();
    let solved: Vec<_> = eps.iter().filter(|e| e.solved).collect();
    let mut failures: Vec<(Failure, usize)> = Vec::new();
    for f in eps.iter().filter_map(|e| e.failure) {
        match failures.iter_mut().find(|(k, _)| *k == f) {
            Some((_, c)) => *c += 1,
            None => failures.push((f, 1)),
        }
    }
    failures.sort();
    let mut instructions = [0u64; 3];
    for e in &eps {
        for (acc, v) in instructions.iter_mut().zip(e.instructions) {
            *acc += v as u64;
        }
    }
    DifficultyReport {
        difficulty,
        episodes: eps.len(),
        success_rate: solved.len() as f64 / n,
        reward_mean,
        reward_std,
        steps_mean: mean(&|e| e.steps as f64),
        steps_solved_mean: solved.iter().map(|e| e.steps as f64).sum::<f64>() / solved.len().max(1) as f64,
        failures,
        instructions,
    }
}

impl EvalReport {
    /// The paper's table layout: success per difficulty, reward on the hardest, then details.
    pub fn markdown(&self) -> String {
        let mut s = String::new();
        let label = |d: u8| match d {
            0 => "level set".to_string(),
            1 => "easy (1)".to_string(),
            4 => "medium (4)".to_string(),
            5 => "hard (5)".to_string(),
            d => format!("level {d}"),
        };
        let hardest = self.difficulties.iter().max_by_key(|d| d.difficulty);
        s.push_str(&format!(
            "Agent `{}`, {} episodes per difficulty, time limit {} steps ({:.0} s), {:.1} s wall on {} threads.\n\n",
            self.agent,
            self.config.episodes,
            self.config.time_limit,
            self.config.time_limit as f64 * self.config.env.control_dt as f64,
            self.wall_seconds,
            self.threads
        ));
        s.push_str("| agent | reward (hardest) |");
        for d in &self.difficulties {
            s.push_str(&format!(" {} |", label(d.difficulty)));
        }
        s.push_str("\n|---|---|");
        for _ in &self.difficulties {
            s.push_str("---|");
        }
        let rw = hardest
            .map(|h| format!("{:.1} +- {:.1}", h.reward_mean, h.reward_std))
            .unwrap_or_default();
        s.push_str(&format!("\n| {} | {rw} |", self.agent));
        for d in &self.difficulties {
            s.push_str(&format!(" {:.1}% |", 100.0 * d.success_rate));
        }
        s.push_str("\n\n| difficulty | episodes | success | reward mean +- std | mean steps | mean steps (solved) | instructions issued / completed / timed out | failures |\n|---|---|---|---|---|---|---|---|\n");
        for d in &self.difficulties {
            let failures = if d.failures.is_empty() {
                "none".to_string()
            } else {
                d.failures
                    .iter()
                    .map(|(f, c)| format!("{}: {c}", f.label()))
                    .collect::<Vec<_>>()
                    .join(", ")
            };
            s.push_str(&format!(
                "| {} | {} | {:.1}% | {:.2} +- {:.2} | {:.0} | {:.0} | {} / {} / {} | {} |\n",
                d.difficulty,
                d.episodes,
                100.0 * d.success_rate,
                d.reward_mean,
                d.reward_std,
                d.steps_mean,
                d.steps_solved_mean,
                d.instructions[0],
                d.instructions[1],
                d.instructions[2],
                failures
            ));
        }
        s
    }
}
