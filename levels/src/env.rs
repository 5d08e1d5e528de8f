//! `SokobanEnv`: a fast abstract Sokoban environment for planner work, with the reward of the
//! physical world (WORLD.md section 7) and the 10x10x4 abstract-state observation.
//!
//! Episode lifecycle: `reset*` starts an episode; `step` applies one action and reports the
//! reward and whether the episode ended by a solve (a termination) or by the step limit (a
//! truncation). Stepping after the end keeps playing from the last state; call a reset.

use crate::collection::Collection;
use crate::difficulty::Difficulty;
use crate::direction::Action;
use crate::error::Result;
use crate::generator::generate;
use crate::grid::{Grid, State};
use crate::level::Level;
use crate::rules::{self, Outcome, RewardConfig};
use serde::{Deserialize, Serialize};
use std::sync::Arc;

/// Where `reset(seed)` takes its level from.
#[derive(Clone, Debug)]
pub enum LevelSource {
    /// A level generated at this difficulty with the reset seed.
    Generated(Difficulty),
    /// A level of the collection sampled with the reset seed.
    Collection(Arc<Collection>),
    /// Always this level.
    Fixed(Arc<Level>),
}

impl LevelSource {
    /// The level for `seed`.
    pub fn level(&self, seed: u64) -> Result<Level> {
        match self {
            LevelSource::Generated(d) => generate(*d, seed),
            LevelSource::Collection(c) => Ok(c.sample(seed).1.clone()),
            LevelSource::Fixed(l) => Ok((**l).clone()),
        }
    }
}

/// Settings of [`SokobanEnv`].
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct SokobanEnvConfig {
    /// Reward terms (default: +1 on, -1 off, +10 solved, 0 per step).
    pub reward: RewardConfig,
    /// Steps before truncation; `None` for no limit (default 120, as gym-sokoban).
    pub max_steps: Option<u32>,
}

impl Default for SokobanEnvConfig {
    fn default() -> Self {
        SokobanEnvConfig {
            reward: RewardConfig::default(),
            max_steps: Some(120),
        }
    }
}

/// What one step did.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Step {
    /// Reward of the step.
    pub reward: f32,
    /// All boxes are on targets: the episode terminated (discount 0).
    pub solved: bool,
    /// The step limit was reached without a solve (discount 1).
    pub truncated: bool,
    /// What the action did under the rules.
    pub outcome: Outcome,
}

/// The abstract environment.
#[derive(Clone, Debug)]
pub struct SokobanEnv {
    config: SokobanEnvConfig,
    source: LevelSource,
    grid: Grid,
    state: State,
    on_target: usize,
    steps: u32,
}

impl SokobanEnv {
    /// An environment drawing levels from `source`; it starts on the level of seed 0.
    pub fn new(source: LevelSource, config: SokobanEnvConfig) -> Result<SokobanEnv> {
        let level = source.level(0)?;
        let mut env = SokobanEnv {
            config,
            source,
            grid: level.grid().clone(),
            state: *level.state(),
            on_target: 0,
            steps: 0,
        };
        env.reset_to(&level);
        Ok(env)
    }

    /// Starts an episode on the source's level for `seed`.
    pub fn reset(&mut self, seed: u64) -> Result<()> {
        let level = self.source.level(seed)?;
        self.reset_to(&level);
        Ok(())
    }

    /// Starts an episode on `level`.
    pub fn reset_to(&mut self, level: &Level) {
        self.grid.clone_from(level.grid());
        self.state = *level.state();
        self.on_target = self.state.boxes.and(self.grid.targets()).len();
        self.steps = 0;
    }

    /// Applies one action.
    #[inline]
    pub fn step(&mut self, action: Action) -> Step {
        let outcome = rules::apply(&self.grid, &mut self.state, action);
        let before = self.on_target;
        if let Outcome::Pushed { from, to } = outcome {
            let t = self.grid.targets();
            self.on_target = self.on_target + t.contains(to) as usize - t.contains(from) as usize;
        }
        self.steps += 1;
        let solved = self.on_target == self.grid.targets().len();
        let reward = self.config.reward.reward(before, self.on_target, solved);
        let truncated = !solved && self.config.max_steps.is_some_and(|m| self.steps >= m);
        Step {
            reward,
            solved,
            truncated,
            outcome,
        }
    }

    /// The static grid of the current episode.
    pub fn grid(&self) -> &Grid {
        &self.grid
    }

    /// The current player and boxes.
    pub fn state(&self) -> &State {
        &self.state
    }

    /// Steps taken in this episode.
    pub fn steps(&self) -> u32 {
        self.steps
    }

    /// Whether all boxes are on targets.
    pub fn is_solved(&self) -> bool {
        self.on_target == self.grid.targets().len()
    }

    /// The current position as a level (for printing or solving).
    pub fn level(&self) -> Level {
        Level::from_parts(self.grid.clone(), &[self.state.player], self.state.boxes)
            .expect("a state reached by the rules stays valid")
    }

    /// Writes the abstract observation, `H x W x 4` booleans as 0/1 bytes in row-major order
    /// with channels wall, target, player, box. `out` must hold `H * W * 4` bytes.
    pub fn write_observation(&self, out: &mut [u8]) {
        crate::encoding::encode(&self.grid, &self.state, out);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::direction::Direction;
    use crate::encoding::CHANNELS;

    fn env(text: &str, max_steps: Option<u32>) -> SokobanEnv {
        let level: Level = text.parse().unwrap();
        let config = SokobanEnvConfig {
            max_steps,
            ..Default::default()
        };
        SokobanEnv::new(LevelSource::Fixed(Arc::new(level)), config).unwrap()
    }

    #[test]
    fn rewards_on_off_and_solve() {
        use Direction::{East as E, North as N, South as S, West as W};
        let mut e = env("#######\n#@$.  #\n#  $. #\n#     #\n#######", None);
        let mut rewards = Vec::new();
        let mut last = None;
        for d in [E, E, W, S, S, E, E, E, N, N, W, S, S, W, W, N, E] {
            let s = e.step(Action::from_direction(d));
            rewards.push(s.reward);
            last = Some(s);
        }
        let nonzero: Vec<f32> = rewards.into_iter().filter(|&r| r != 0.0).collect();
        assert_eq!(
            nonzero,
            vec![1.0, -1.0, 1.0, 11.0],
            "on, off, on again, last box solves"
        );
        assert!(last.unwrap().solved && e.is_solved());
    }

    #[test]
    fn step_limit_truncates() {
        let mut e = env("#####\n#@$.#\n#   #\n#####", Some(2));
        assert!(!e.step(Action::Stay).truncated);
        let s = e.step(Action::Stay);
        assert!(s.truncated && !s.solved);
    }

    #[test]
    fn observation_layers() {
        let e = env("#####\n#@$.#\n#####", None);
        let mut obs = vec![0u8; 15 * CHANNELS];
        e.write_observation(&mut obs);
        let at = |r: usize, c: usize| &obs[(r * 5 + c) * CHANNELS..(r * 5 + c + 1) * CHANNELS];
        assert_eq!(at(0, 0), &[1, 0, 0, 0]);
        assert_eq!(at(1, 1), &[0, 0, 1, 0]);
        assert_eq!(at(1, 2), &[0, 0, 0, 1]);
        assert_eq!(at(1, 3), &[0, 1, 0, 0]);
    }
}
