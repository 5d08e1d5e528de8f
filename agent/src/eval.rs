//! The evaluation protocol of the paper (AGENT.md section 6): episodes at difficulties 1, 4, 5
//! on seeds disjoint from training seeds, success = solved within the time limit (240 s =
//! 4800 steps), success rates, reward mean and std, steps, and why failures failed.
//!
//! Instead of generated difficulties, a level set (a Boxoban directory or a level file) can be
//! evaluated; it is reported as "level set".
//!
//! Episodes run on the batched environment ([`VecEnv`], or [`PixelVecEnv`] when the agent
//! needs pixels) under the instruction layer, each slot taking the next evaluation seed when
//! its episode ends.

use crate::agent::{Agent, Needs};
use crate::error::{Error, Result};
use mujoban_levels::solver::{Outcome as SolveOutcome, Solver};
use mujoban_levels::{Difficulty, SolverConfig, rules};
use mujoban_render::{PixelConfig, PixelVecEnv, RendererConfig};
use mujoban_sim::instruction::{InstructionConfig, InstructionEnv, Instructions};
use mujoban_sim::{Batch, BatchEnv, Env, EnvConfig, LevelSource, ObsView, TimeLimit, VecEnv};
use serde::{Deserialize, Serialize};
use std::path::PathBuf;
use std::time::{Duration, Instant};

/// Evaluation seeds have this bit set; training seeds must not (they are drawn below 2^63).
pub const EVAL_SEED_BIT: u64 = 1 << 63;

/// Validation seeds have this bit set and [`EVAL_SEED_BIT`] clear: training-range seeds set
/// apart for choosing an operating point (a threshold, a decoding rule) without looking at the
/// evaluation seeds. Training runs draw their levels from their own seed streams below 2^63,
/// so they could meet a validation seed only by chance.
pub const VALIDATION_SEED_BIT: u64 = 1 << 62;

/// Which seeds an evaluation plays.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum SeedSet {
    /// The evaluation seeds ([`EVAL_SEED_BIT`] set): every reported figure.
    #[default]
    Evaluation,
    /// The validation seeds ([`VALIDATION_SEED_BIT`] set, [`EVAL_SEED_BIT`] clear).
    Validation,
}

impl std::str::FromStr for SeedSet {
    type Err = String;

    /// A set by its [`SeedSet::name`].
    fn from_str(s: &str) -> std::result::Result<SeedSet, String> {
        [SeedSet::Evaluation, SeedSet::Validation]
            .into_iter()
            .find(|set| set.name() == s)
            .ok_or_else(|| format!("unknown seed set '{s}' (expected evaluation or validation)"))
    }
}

impl SeedSet {
    /// The set's name on the command line and in reports: `evaluation` or `validation`.
    pub fn name(self) -> &'static str {
        match self {
            SeedSet::Evaluation => "evaluation",
            SeedSet::Validation => "validation",
        }
    }

    /// The bit that marks the set's seeds.
    pub fn bit(self) -> u64 {
        match self {
            SeedSet::Evaluation => EVAL_SEED_BIT,
            SeedSet::Validation => VALIDATION_SEED_BIT,
        }
    }
}

/// Settings of an evaluation run.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct EvalConfig {
    /// Difficulties to evaluate (default 1, 4, 5: easy, medium, hard).
    pub difficulties: Vec<Difficulty>,
    /// Episodes per difficulty (default 512).
    pub episodes: usize,
    /// Episode limit (default 4800 steps = 240 s).
    pub time_limit: TimeLimit,
    /// Offset of the seeds (default 0); episode `i` of difficulty `d` uses seed
    /// `bit | offset + d * 1_000_000 + i`, with `bit` the [`SeedSet`]'s.
    pub seed_offset: u64,
    /// Which seeds (default the evaluation seeds).
    #[serde(default)]
    pub seeds: SeedSet,
    /// Evaluate on levels sampled (by episode seed) from this Boxoban directory or level file
    /// instead of the generated difficulties, reported as "level set" (default `None`).
    pub level_set: Option<PathBuf>,
    /// Slots of the batched environment (default 16); results do not depend on it.
    pub batch: usize,
    /// The environment besides level and time limit (default: the peg world, rolling ball).
    pub env: EnvConfig,
}

impl Default for EvalConfig {
    fn default() -> Self {
        EvalConfig {
            difficulties: vec![Difficulty::Easy, Difficulty::Medium, Difficulty::Hard],
            episodes: 512,
            time_limit: TimeLimit::EVAL,
            seed_offset: 0,
            seeds: SeedSet::Evaluation,
            level_set: None,
            batch: 16,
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
    /// The time limit ran out in a true position with no solution: a box had been pushed
    /// into a deadlock (the privileged abstract state at the end, proven unsolvable by the
    /// solver within [`DEADLOCK_PROOF`]). A planner that says so itself is
    /// [`Failure::UnsolvableState`] instead.
    Deadlocked,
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
            Failure::Deadlocked => "deadlocked",
            Failure::InstructionTimeout => "instruction timeout",
            Failure::TimeLimit => "time limit",
            Failure::Diverged => "diverged",
        }
    }
}

/// One evaluated episode.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct EpisodeRecord {
    /// The difficulty, `None` for a level set.
    pub difficulty: Option<Difficulty>,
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
    /// Instructions issued, completed, timed out, completed prematurely (declared complete
    /// by a learned predictor while the privileged test did not hold) and missed (timed out
    /// although the test held on some step).
    pub instructions: [u32; 5],
}

/// Aggregates for one difficulty.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct DifficultyReport {
    /// The difficulty, `None` for a level set.
    pub difficulty: Option<Difficulty>,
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
    /// Mean control steps of solved episodes (0 when none was solved).
    pub steps_solved_mean: f64,
    /// Failure counts by kind.
    pub failures: Vec<(Failure, usize)>,
    /// Instructions issued, completed, timed out, premature, missed (summed).
    pub instructions: [u64; 5],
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

/// The seed of episode `i` of a group (`None` = the level set).
pub fn eval_seed(config: &EvalConfig, difficulty: Option<Difficulty>, i: usize) -> u64 {
    let d = difficulty.map_or(0, |d| d.number() as u64);
    config.seeds.bit() | (config.seed_offset + d * 1_000_000 + i as u64)
}

/// The pixels an agent's needs call for, or `None` for none.
pub fn pixel_config(needs: Needs) -> Option<PixelConfig> {
    (needs.egocentric || needs.top_down).then(|| PixelConfig {
        egocentric: RendererConfig::default(),
        top_down: needs.top_down.then(|| RendererConfig::with_size(128, 128)),
    })
}

/// Evaluates `agent` under `config` on a batched environment of `config.batch` slots (with
/// the pixels the agent needs), one difficulty after the other; `progress` is called after
/// each episode. Every episode is fully determined by its seed, so the report does not
/// depend on the batch size or the thread count.
pub fn evaluate(
    agent: &mut dyn Agent,
    config: &EvalConfig,
    progress: &(dyn Fn() + Sync),
) -> Result<EvalReport> {
    let groups: Vec<Option<Difficulty>> = if config.level_set.is_some() {
        vec![None]
    } else {
        config.difficulties.iter().copied().map(Some).collect()
    };
    if config.episodes == 0 || groups.is_empty() || config.batch == 0 {
        return Err(Error::Config(
            "need at least one difficulty, one episode and a batch of at least 1".into(),
        ));
    }
    let t0 = Instant::now();
    let mut episodes = Vec::with_capacity(groups.len() * config.episodes);
    for &group in &groups {
        let level = match (&config.level_set, group) {
            (Some(path), _) if path.is_dir() => LevelSource::Boxoban { dir: path.clone() },
            (Some(path), _) => LevelSource::File { path: path.clone() },
            (None, Some(difficulty)) => LevelSource::Generated { difficulty },
            (None, None) => unreachable!("groups are difficulties without a level set"),
        };
        let env_config = EnvConfig {
            level,
            time_limit: config.time_limit,
            ..config.env.clone()
        };
        let slots = config.batch.min(config.episodes);
        let vec = VecEnv::new(env_config, slots)?;
        let seeds: Vec<u64> = (0..config.episodes)
            .map(|i| eval_seed(config, group, i))
            .collect();
        let records = run_episodes_with_needs(vec, agent, &seeds, group, progress, None)?;
        episodes.extend(records);
    }
    let difficulties = groups
        .iter()
        .map(|&d| summarise(d, episodes.iter().filter(|e| e.difficulty == d)))
        .collect();
    Ok(EvalReport {
        agent: agent.name().to_string(),
        config: config.clone(),
        difficulties,
        wall_seconds: t0.elapsed().as_secs_f64(),
        threads: rayon::current_num_threads(),
        episodes,
    })
}

/// [`run_episodes`] on `env`, behind the pixel layer when `agent` needs pixels.
pub fn run_episodes_with_needs(
    env: VecEnv,
    agent: &mut dyn Agent,
    seeds: &[u64],
    difficulty: Option<Difficulty>,
    progress: &(dyn Fn() + Sync),
    observer: Option<&mut Observer<'_>>,
) -> Result<Vec<EpisodeRecord>> {
    match pixel_config(agent.needs()) {
        Some(pixels) => run_episodes(
            PixelVecEnv::new(env, &pixels)?,
            agent,
            seeds,
            difficulty,
            progress,
            observer,
        ),
        None => run_episodes(env, agent, seeds, difficulty, progress, observer),
    }
}

/// What an [`Observer`] sees after the reset and after every step of [`run_episodes`].
pub struct Observed<'a> {
    /// The batch after the step.
    pub batch: &'a Batch,
    /// The instruction state after the step.
    pub instructions: &'a Instructions,
    /// The slots' environments (levels, scenes).
    pub envs: &'a [Env],
    /// Control steps taken so far in each slot's episode.
    pub steps: &'a [u32],
    /// Sum of rewards so far in each slot's episode.
    pub returns: &'a [f32],
    /// The walker actions of the step just taken, `[B * 2]` (roll, steer; zero after the
    /// reset).
    pub actions: &'a [f32],
    /// The agent (e.g. for its perception's current estimate, [`Agent::belief`]).
    pub agent: &'a dyn Agent,
}

/// An observer's own failure (e.g. writing a video), passed through as [`Error::Observer`].
pub type ObserverError = Box<dyn std::error::Error + Send + Sync>;

/// Called after the reset and after every step (e.g. to record a video).
pub type Observer<'o> = dyn FnMut(&Observed<'_>) -> std::result::Result<(), ObserverError> + 'o;

/// Runs one episode per seed of `seeds` on the slots of `env` under the instruction layer,
/// giving each slot the next seed when its episode ends; records come back in seed order.
/// `observer`, if any, sees every step (the one episode loop of the project: evaluation,
/// videos and the demo all run here).
pub fn run_episodes<E: BatchEnv>(
    env: E,
    agent: &mut dyn Agent,
    seeds: &[u64],
    difficulty: Option<Difficulty>,
    progress: &(dyn Fn() + Sync),
    mut observer: Option<&mut Observer<'_>>,
) -> Result<Vec<EpisodeRecord>>
where
    Error: From<E::Error>,
{
    if seeds.is_empty() {
        return Ok(Vec::new());
    }
    let slots = env.num_slots();
    let action_dim = env.action_dim();
    let config = InstructionConfig {
        completion: agent.completion_source(),
        ..InstructionConfig::default()
    };
    let mut ienv = InstructionEnv::new(env, config);
    // Slots beyond the seeds replay the last seed; their episodes are not recorded.
    let first: Vec<u64> = (0..slots).map(|i| seeds[i.min(seeds.len() - 1)]).collect();
    ienv.reset_with_seeds(&first)?;
    let mut job: Vec<Option<usize>> = (0..slots).map(|i| (i < seeds.len()).then_some(i)).collect();
    let mut next = slots.min(seeds.len());
    let mut reward = vec![0.0f32; slots];
    let mut steps = vec![0u32; slots];
    let mut records: Vec<Option<EpisodeRecord>> = vec![None; seeds.len()];
    let mut actions = vec![0.0f32; slots * action_dim];
    let mut reseed: Vec<(usize, u64)> = Vec::new();
    let mut observe = |ienv: &InstructionEnv<E>,
                       steps: &[u32],
                       returns: &[f32],
                       actions: &[f32],
                       agent: &dyn Agent|
     -> Result<()> {
        if let Some(f) = observer.as_mut() {
            f(&Observed {
                batch: ienv.batch(),
                instructions: ienv.instructions(),
                envs: ienv.envs(),
                steps,
                returns,
                actions,
                agent,
            })
            .map_err(Error::Observer)?;
        }
        Ok(())
    };
    observe(&ienv, &steps, &reward, &actions, &*agent)?;
    while job.iter().any(Option::is_some) {
        let (batch, instructions) = ienv.parts();
        agent.act(batch, instructions, &mut actions)?;
        ienv.step(&actions)?;
        let batch = ienv.batch();
        for i in 0..slots {
            if job[i].is_none() || batch.is_first(i) {
                continue;
            }
            reward[i] += batch.rewards[i];
            steps[i] += 1;
        }
        observe(&ienv, &steps, &reward, &actions, &*agent)?;
        let batch = ienv.batch();
        for i in 0..slots {
            let Some(j) = job[i] else { continue };
            if !batch.is_last(i) {
                continue;
            }
            let stats = ienv.instructions().stats(i);
            let solved = batch.solved[i] != 0;
            let failure = if solved {
                None
            } else if batch.diverged[i] != 0 {
                Some(Failure::Diverged)
            } else if agent.unsolvable(i) {
                Some(Failure::UnsolvableState)
            } else if ends_deadlocked(&batch.slot(i)) {
                Some(Failure::Deadlocked)
            } else if stats.timed_out > 0 {
                Some(Failure::InstructionTimeout)
            } else {
                Some(Failure::TimeLimit)
            };
            records[j] = Some(EpisodeRecord {
                difficulty,
                seed: seeds[j],
                solved,
                reward: reward[i],
                steps: steps[i],
                failure,
                instructions: [
                    stats.issued,
                    stats.completed,
                    stats.timed_out,
                    stats.premature,
                    stats.missed,
                ],
            });
            progress();
            reward[i] = 0.0;
            steps[i] = 0;
            job[i] = (next < seeds.len()).then_some(next);
            if let Some(j) = job[i] {
                reseed.push((i, seeds[j]));
                next += 1;
            }
        }
        for (i, seed) in reseed.drain(..) {
            ienv.env_mut().set_next_seed(i, seed);
        }
    }
    Ok(records.into_iter().map(|r| r.expect("every seed ran")).collect())
}

/// The solver's budget for proving an episode's end position unsolvable
/// ([`Failure::Deadlocked`]): nodes only in practice (hard levels' positions are proven in
/// well under a second), so the verdict does not depend on the machine's speed; a position
/// beyond it is not called deadlocked.
pub const DEADLOCK_PROOF: SolverConfig = SolverConfig {
    max_nodes: 2_000_000,
    time_limit: Duration::from_secs(120),
};

/// Whether the true end position of an episode (`view`, the step that ended it) has no
/// solution. A position the grid cannot hold (a box between cells) is not called deadlocked.
fn ends_deadlocked(view: &ObsView<'_>) -> bool {
    let Some((grid, state)) = view.abstract_view().decode() else {
        return false;
    };
    if rules::is_solved(&grid, &state) {
        return false;
    }
    let outcome = Solver::new(&grid).solve(&state, &DEADLOCK_PROOF).outcome;
    matches!(outcome, SolveOutcome::Unsolvable)
}

fn summarise<'a>(
    difficulty: Option<Difficulty>,
    eps: impl Iterator<Item = &'a EpisodeRecord>,
) -> DifficultyReport {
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
    let mut instructions = [0u64; 5];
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
        // (`+ 0.0`: an empty f64 sum is -0.0.)
        steps_solved_mean: solved.iter().map(|e| e.steps as f64).sum::<f64>() / solved.len().max(1) as f64
            + 0.0,
        failures,
        instructions,
    }
}

/// Instruction-level rates of one difficulty (issue 11's measures of a controller and its
/// completion predictor).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct InstructionRates {
    /// Instructions truly completed (declared complete while the privileged test held) per
    /// instruction that ended by completion or timeout.
    pub completion: f64,
    /// Declared completions where the privileged test held.
    pub precision: f64,
    /// Truly completed instructions per instruction whose test held on some step (completed
    /// or missed).
    pub recall: f64,
}

impl InstructionRates {
    /// The rates of instruction counts issued, completed, timed out, premature, missed (1
    /// where nothing was counted).
    pub fn from_counts(instructions: [u64; 5]) -> InstructionRates {
        let [_, completed, timed_out, premature, missed] = instructions.map(|v| v as f64);
        let true_completions = completed - premature;
        let ratio = |a: f64, b: f64| if b > 0.0 { a / b } else { 1.0 };
        InstructionRates {
            completion: ratio(true_completions, completed + timed_out),
            precision: ratio(true_completions, completed),
            recall: ratio(true_completions, true_completions + missed),
        }
    }
}

impl DifficultyReport {
    /// The instruction-level rates (1 where nothing was counted).
    pub fn instruction_rates(&self) -> InstructionRates {
        InstructionRates::from_counts(self.instructions)
    }
}

impl EvalReport {
    /// The paper's table layout: success per difficulty, reward on the hardest, then details.
    pub fn markdown(&self) -> String {
        let mut s = String::new();
        let label = |d: Option<Difficulty>| match d {
            None => "level set".to_string(),
            Some(Difficulty::Easy) => "easy (1)".to_string(),
            Some(Difficulty::Medium) => "medium (4)".to_string(),
            Some(Difficulty::Hard) => "hard (5)".to_string(),
            Some(d) => format!("level {d}"),
        };
        let hardest = self.difficulties.iter().max_by_key(|d| d.difficulty);
        s.push_str(&format!(
            "Agent `{}`, {} episodes per difficulty on {} seeds, time limit {} steps ({:.0} s), {:.1} s wall on {} threads.\n\n",
            self.agent,
            self.config.episodes,
            self.config.seeds.name(),
            self.config.time_limit.steps(),
            self.config.time_limit.seconds(self.config.env.control_dt),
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
        s.push_str("\n\n| difficulty | episodes | success | reward mean +- std | mean steps | mean steps (solved) | instructions issued / completed / timed out / premature / missed | failures |\n|---|---|---|---|---|---|---|---|\n");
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
                "| {} | {} | {:.1}% | {:.2} +- {:.2} | {:.0} | {} | {} / {} / {} / {} / {} | {} |\n",
                d.difficulty.map_or("level set".to_string(), |d| d.to_string()),
                d.episodes,
                100.0 * d.success_rate,
                d.reward_mean,
                d.reward_std,
                d.steps_mean,
                if d.success_rate > 0.0 {
                    format!("{:.0}", d.steps_solved_mean)
                } else {
                    "-".to_string()
                },
                d.instructions[0],
                d.instructions[1],
                d.instructions[2],
                d.instructions[3],
                d.instructions[4],
                failures
            ));
        }
        s.push_str("\n| difficulty | instructions completed | completion precision | completion recall |\n|---|---|---|---|\n");
        for d in &self.difficulties {
            let r = d.instruction_rates();
            s.push_str(&format!(
                "| {} | {:.2}% | {:.2}% | {:.2}% |\n",
                d.difficulty.map_or("level set".to_string(), |d| d.to_string()),
                100.0 * r.completion,
                100.0 * r.precision,
                100.0 * r.recall
            ));
        }
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use mujoban_levels::Level;

    /// `ends_deadlocked` on the abstract state of `text` padded to the arena.
    fn deadlocked(text: &str) -> bool {
        let level: Level = text.parse().unwrap();
        let level = level.padded(10, 10).unwrap();
        let mut abstract_state = vec![0u8; mujoban_levels::ABSTRACT_LEN];
        mujoban_levels::encoding::encode(level.grid(), level.state(), &mut abstract_state);
        let view = ObsView {
            proprio: &[0.0; mujoban_sim::PROPRIO_LEN],
            pose: &[0.0; 3],
            abstract_state: &abstract_state,
            box_poses: &[],
            walker_velocity: &[0.0; 6],
            egocentric: &[],
            top_down: &[],
        };
        ends_deadlocked(&view)
    }

    #[test]
    fn an_end_position_is_deadlocked_only_when_the_solver_proves_it() {
        assert!(!deadlocked("######\n#@$ .#\n######\n"), "one push from solved");
        assert!(
            !deadlocked("#######\n#@ $ .#\n#  $ .#\n#     #\n#######\n"),
            "two boxes, each two pushes from a target"
        );
        assert!(
            deadlocked("######\n#$  .#\n# @  #\n######\n"),
            "a box in a corner off target"
        );
        assert!(
            deadlocked("#######\n# $$ .#\n#  @ .#\n#######\n"),
            "two boxes on the north wall's row and only one target there"
        );
        assert!(!deadlocked("#####\n#@* #\n#####\n"), "solved is not deadlocked");
    }

    #[test]
    fn validation_seeds_are_training_range_seeds_apart_from_the_evaluation_seeds() {
        let eval = EvalConfig::default();
        let val = EvalConfig {
            seeds: SeedSet::Validation,
            ..EvalConfig::default()
        };
        for d in [None, Some(Difficulty::Easy), Some(Difficulty::Hard)] {
            for i in [0, 1, 511] {
                let (e, v) = (eval_seed(&eval, d, i), eval_seed(&val, d, i));
                assert_ne!(e & EVAL_SEED_BIT, 0, "evaluation seed {e:#x}");
                assert_eq!(
                    v & EVAL_SEED_BIT,
                    0,
                    "validation seed {v:#x} is a training-range seed"
                );
                assert_ne!(v & VALIDATION_SEED_BIT, 0, "validation seed {v:#x}");
                assert_eq!(e & !EVAL_SEED_BIT, v & !VALIDATION_SEED_BIT, "same offsets");
            }
        }
        assert_eq!("validation".parse::<SeedSet>(), Ok(SeedSet::Validation));
        assert_eq!("evaluation".parse::<SeedSet>(), Ok(SeedSet::Evaluation));
        assert!(
            "test"
                .parse::<SeedSet>()
                .unwrap_err()
                .contains("expected evaluation or validation")
        );
    }
}
