//! One environment with dm_env semantics: [`Env::reset`] starts an episode and returns a
//! `First` [`TimeStep`]; [`Env::step`] advances one 0.05 s control step.
//!
//! Episode end (WORLD.md sections 6, 7):
//! - **solved** (all pads active at the end of a step): `Last`, discount 0, reward includes
//!   the +10 bonus;
//! - **time limit** (`config.time_limit` steps): `Last`, discount 1 (a truncation);
//! - **diverged** (a body went non-finite or left the arena): `Last`, reward 0, discount 0,
//!   observation with non-finite values zeroed; the next episode rebuilds the world from
//!   scratch, so nothing carries over.
//!
//! Calling `step` after a `Last` time step starts the next episode (seeded by
//! [`next_episode_seed`]) and returns its `First` time step; the action is ignored.

use crate::config::EnvConfig;
use crate::error::{Error, Result};
use crate::level_source::LevelPool;
use crate::observation::{Observation, player_cell};
use crate::pads;
use crate::scene::{Appearance, FLOOR_LOOKS, Scene, WALL_LOOKS};
use crate::world::{Health, World, world_to_cell};
use mujoban_levels::Level;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

/// Where a time step sits in its episode.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[repr(u8)]
pub enum StepType {
    /// Returned by reset: reward 0, discount 1.
    First = 0,
    /// Any step that does not end the episode.
    Mid = 1,
    /// The last step of an episode (solved, truncated or diverged).
    Last = 2,
}

/// The result of `reset` or `step`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TimeStep {
    /// First, mid or last.
    pub step_type: StepType,
    /// Reward of the step just taken (0 on `First`).
    pub reward: f32,
    /// 0 when the episode terminated (solved or diverged), else 1.
    pub discount: f32,
    /// The observation after the step.
    pub observation: Observation,
    /// All pads active: the episode terminated with success.
    pub solved: bool,
    /// The time limit ended the episode.
    pub truncated: bool,
    /// The physics diverged or a body escaped; the episode was cut.
    pub diverged: bool,
}

/// The outcome of a step without the observation (what [`crate::VecEnv`] stores).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StepInfo {
    /// First, mid or last.
    pub step_type: StepType,
    /// Reward of the step.
    pub reward: f32,
    /// Discount of the step.
    pub discount: f32,
    /// Solved flag.
    pub solved: bool,
    /// Truncated flag.
    pub truncated: bool,
    /// Diverged flag.
    pub diverged: bool,
}

/// The seed of the episode after the one seeded `seed` (SplitMix64).
pub fn next_episode_seed(seed: u64) -> u64 {
    let mut z = seed.wrapping_add(0x9e37_79b9_7f4a_7c15);
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

pub(crate) struct Episode {
    pub(crate) level: Level,
    pub(crate) world: World,
    active: Vec<bool>,
    was: Vec<bool>,
    pub(crate) player: (usize, usize),
    steps: u32,
    done: bool,
    seed: u64,
    appearance: Appearance,
    static_version: u64,
}

/// A single peg Mujoban environment.
pub struct Env {
    config: EnvConfig,
    substeps: u32,
    pool: LevelPool,
    action: Vec<f32>,
    episode: Option<Episode>,
    next_seed: Option<u64>,
}

impl Env {
    /// Validates `config` and reads its level source.
    pub fn new(config: EnvConfig) -> Result<Env> {
        let substeps = config.validate()?;
        let pool = LevelPool::new(&config.level)?;
        Ok(Env {
            action: vec![0.0; action_dim(&config)],
            config,
            substeps,
            pool,
            episode: None,
            next_seed: None,
        })
    }

    /// The validated configuration.
    pub fn config(&self) -> &EnvConfig {
        &self.config
    }

    /// Number of action components (2 for the rolling ball, 3 for the jumping ball).
    pub fn action_dim(&self) -> usize {
        self.action.len()
    }

    /// Physics substeps per control step.
    pub fn substeps(&self) -> u32 {
        self.substeps
    }

    /// Starts the episode with this seed: picks the level, the spawn heading and the
    /// appearance from it, and builds a fresh world.
    pub fn reset(&mut self, seed: u64) -> Result<TimeStep> {
        self.reset_info(seed)?;
        Ok(self.time_step(StepInfo::first()))
    }

    /// [`Env::reset`] without building the observation.
    pub fn reset_info(&mut self, seed: u64) -> Result<StepInfo> {
        let level = self.pool.pick(seed)?;
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let drawn_yaw = rng.random_range(-std::f32::consts::PI..std::f32::consts::PI);
        let yaw = self.config.spawn_yaw.unwrap_or(drawn_yaw);
        let appearance = Appearance {
            wall: rng.random_range(0..WALL_LOOKS),
            floor: rng.random_range(0..FLOOR_LOOKS),
        };
        let world = World::new(&level, &self.config, yaw);
        let mut active = vec![false; world.pads().len()];
        pads::evaluate(
            world.box_positions(),
            world.pads(),
            self.config.pad_tolerance,
            &mut active,
        );
        let (w, h) = world.grid_size();
        let start = level.player();
        let player =
            world_to_cell(world.walker().state(&world.physics).position.truncate(), w, h).unwrap_or(start);
        let static_version = static_version(&level, self.config.pegs);
        self.episode = Some(Episode {
            was: active.clone(),
            active,
            level,
            world,
            player,
            steps: 0,
            done: false,
            seed,
            appearance,
            static_version,
        });
        Ok(StepInfo::first())
    }

    /// Advances one control step with `action` (each component clamped to [-1, 1]).
    pub fn step(&mut self, action: &[f32]) -> Result<TimeStep> {
        let info = self.step_info(action)?;
        Ok(self.time_step(info))
    }

    /// [`Env::step`] without building the observation (read it with [`Env::observe`]).
    pub fn step_info(&mut self, action: &[f32]) -> Result<StepInfo> {
        validate_action(action, self.action.len())?;
        let ep = self.episode.as_mut().ok_or(Error::NotReset)?;
        if ep.done {
            let seed = self
                .next_seed
                .take()
                .unwrap_or_else(|| next_episode_seed(ep.seed));
            return self.reset_info(seed);
        }
        for (a, &u) in self.action.iter_mut().zip(action) {
            *a = u.clamp(-1.0, 1.0);
        }
        let dt = self.config.physics.substep;
        let mut health = Health::Ok;
        for _ in 0..self.substeps {
            ep.world.substep(&self.action, dt);
            health = ep.world.health();
            if health != Health::Ok {
                break;
            }
        }
        ep.steps += 1;
        if health != Health::Ok {
            ep.done = true;
            return Ok(StepInfo {
                step_type: StepType::Last,
                reward: 0.0,
                discount: 0.0,
                solved: false,
                truncated: false,
                diverged: true,
            });
        }
        std::mem::swap(&mut ep.was, &mut ep.active);
        let n = pads::evaluate(
            ep.world.box_positions(),
            ep.world.pads(),
            self.config.pad_tolerance,
            &mut ep.active,
        );
        let reward = pads::reward(&ep.was, &ep.active);
        ep.player = player_cell(&ep.world, ep.player);
        let solved = n == ep.active.len();
        let truncated = !solved && ep.steps >= self.config.time_limit.steps();
        ep.done = solved || truncated;
        Ok(StepInfo {
            step_type: if ep.done { StepType::Last } else { StepType::Mid },
            reward,
            discount: if solved { 0.0 } else { 1.0 },
            solved,
            truncated,
            diverged: false,
        })
    }

    /// The seed of the episode that the next auto-reset starts, instead of
    /// [`next_episode_seed`] of the current one (used once).
    pub fn set_next_seed(&mut self, seed: u64) {
        self.next_seed = Some(seed);
    }

    /// Fills `obs` with the current observation; [`Error::NotReset`] before the first reset.
    pub fn observe(&self, obs: &mut Observation) -> Result<()> {
        let ep = self.episode.as_ref().ok_or(Error::NotReset)?;
        obs.fill(&ep.level, &ep.world, ep.player);
        Ok(())
    }

    fn time_step(&self, info: StepInfo) -> TimeStep {
        let mut observation = Observation::empty(0);
        let ep = self.episode();
        observation.fill(&ep.level, &ep.world, ep.player);
        TimeStep {
            step_type: info.step_type,
            reward: info.reward,
            discount: info.discount,
            observation,
            solved: info.solved,
            truncated: info.truncated,
            diverged: info.diverged,
        }
    }

    /// The current episode; only called where a reset has happened (after `reset_info` or on
    /// a slot of a reset `VecEnv`).
    pub(crate) fn episode(&self) -> &Episode {
        self.episode.as_ref().expect("Env used before reset")
    }

    /// The current level (padded to 10x10), or `None` before the first reset.
    pub fn level(&self) -> Option<&Level> {
        self.episode.as_ref().map(|e| &e.level)
    }

    /// The physical world, or `None` before the first reset.
    pub fn world(&self) -> Option<&World> {
        self.episode.as_ref().map(|e| &e.world)
    }

    /// The physical world, mutably, or `None` before the first reset. For tests and tools
    /// (e.g. injecting a fault); changing the world by hand voids the determinism guarantee.
    pub fn world_mut(&mut self) -> Option<&mut World> {
        self.episode.as_mut().map(|e| &mut e.world)
    }

    /// Control steps taken in the current episode.
    pub fn episode_steps(&self) -> u32 {
        self.episode.as_ref().map_or(0, |e| e.steps)
    }

    /// The seed of the current episode.
    pub fn episode_seed(&self) -> Option<u64> {
        self.episode.as_ref().map(|e| e.seed)
    }

    /// Which pads are active now.
    pub fn pads_active(&self) -> &[bool] {
        self.episode.as_ref().map_or(&[], |e| &e.active)
    }

    /// Fills a scene for the renderer (static shapes only rewritten after a reset);
    /// [`Error::NotReset`] before the first reset.
    pub fn fill_scene(&self, scene: &mut Scene) -> Result<()> {
        let ep = self.episode.as_ref().ok_or(Error::NotReset)?;
        ep.world
            .fill_scene(scene, ep.static_version, ep.appearance, self.config.pad_tolerance);
        Ok(())
    }

    /// A fresh scene of the current state; [`Error::NotReset`] before the first reset.
    pub fn scene(&self) -> Result<Scene> {
        let ep = self.episode.as_ref().ok_or(Error::NotReset)?;
        Ok(ep
            .world
            .scene(ep.static_version, ep.appearance, self.config.pad_tolerance))
    }
}

impl StepInfo {
    /// The info of a `First` time step: reward 0, discount 1, no flags.
    pub const FIRST: StepInfo = StepInfo {
        step_type: StepType::First,
        reward: 0.0,
        discount: 1.0,
        solved: false,
        truncated: false,
        diverged: false,
    };

    fn first() -> StepInfo {
        StepInfo::FIRST
    }
}

/// A content hash of what the static shapes depend on (walls and pegs), so that a renderer's
/// cache keyed by it is valid across environments and resets.
fn static_version(level: &Level, pegs: bool) -> u64 {
    use std::hash::{Hash, Hasher};
    let mut h = std::collections::hash_map::DefaultHasher::new();
    level.grid().walls().hash(&mut h);
    (level.width(), level.height(), pegs).hash(&mut h);
    h.finish()
}

fn action_dim(config: &EnvConfig) -> usize {
    match config.walker {
        crate::config::WalkerKind::RollingBall => 2,
        crate::config::WalkerKind::JumpingBall => 3,
    }
}

/// Checks an action's length and finiteness.
pub fn validate_action(action: &[f32], expected: usize) -> Result<()> {
    if action.len() != expected {
        return Err(Error::ActionLength {
            expected,
            got: action.len(),
        });
    }
    if let Some((index, &value)) = action.iter().enumerate().find(|(_, a)| !a.is_finite()) {
        return Err(Error::ActionNotFinite { index, value });
    }
    Ok(())
}
