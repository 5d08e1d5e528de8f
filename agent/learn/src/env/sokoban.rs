//! A batch of abstract Sokoban environments (`mujoban_levels::SokobanEnv`) with the abstract
//! action space of `mujoban_levels::Action` (index order N, E, S, W, stay) and the
//! `H x W x 4` observation (wall, target, player, box) as 0/1 floats. The time limit is kept
//! here rather than in `SokobanEnv`, so that a snapshot (the position as a level, plus the
//! step count) restores a slot exactly.

use super::{ActionSpace, BatchStep, EnvSpec, VecTask};
use crate::error::{Error, Result};
use mujoban_levels::encoding::CHANNELS;
use mujoban_levels::{Action, Level, LevelSource, RewardConfig, SokobanEnv, SokobanEnvConfig};
use serde::{Deserialize, Serialize};

/// `B` Sokoban slots drawing levels from one source.
#[derive(Clone, Debug)]
pub struct SokobanBatch {
    envs: Vec<SokobanEnv>,
    steps: Vec<u32>,
    max_steps: u32,
    obs_dim: usize,
    buf: Vec<u8>,
}

#[derive(Serialize, Deserialize)]
struct SlotState {
    level: String,
    steps: u32,
}

impl SokobanBatch {
    /// `batch` slots on `source` with the given reward and time limit (`max_steps`, steps).
    pub fn new(
        source: LevelSource,
        reward: RewardConfig,
        max_steps: u32,
        batch: usize,
    ) -> Result<SokobanBatch> {
        if batch == 0 || max_steps == 0 {
            return Err(Error::Config {
                field: "sokoban",
                value: format!("batch {batch}, max_steps {max_steps}"),
                reason: "must be positive",
            });
        }
        let config = SokobanEnvConfig {
            reward,
            max_steps: None,
        };
        let env = SokobanEnv::new(source, config).map_err(|e| Error::Env(e.to_string()))?;
        let obs_dim = env.grid().cells() * CHANNELS;
        Ok(SokobanBatch {
            envs: vec![env; batch],
            steps: vec![0; batch],
            max_steps,
            obs_dim,
            buf: vec![0; obs_dim],
        })
    }

    fn write_obs(&mut self, slot: usize, obs: &mut [f32]) -> Result<()> {
        let env = &self.envs[slot];
        if env.grid().cells() * CHANNELS != self.obs_dim {
            return Err(Error::Env(format!(
                "level of {} cells in a batch of {}-value observations",
                env.grid().cells(),
                self.obs_dim
            )));
        }
        env.write_observation(&mut self.buf);
        let row = &mut obs[slot * self.obs_dim..(slot + 1) * self.obs_dim];
        for (o, &b) in row.iter_mut().zip(&self.buf) {
            *o = b as f32;
        }
        Ok(())
    }
}

impl VecTask for SokobanBatch {
    fn spec(&self) -> EnvSpec {
        EnvSpec {
            obs_dim: self.obs_dim,
            action: ActionSpace::Discrete(Action::ALL.len()),
        }
    }

    fn batch(&self) -> usize {
        self.envs.len()
    }

    fn reset(&mut self, slots: &[usize], seeds: &[u64], obs: &mut [f32]) -> Result<()> {
        for (&slot, &seed) in slots.iter().zip(seeds) {
            self.envs[slot]
                .reset(seed)
                .map_err(|e| Error::Env(e.to_string()))?;
            self.steps[slot] = 0;
            self.write_obs(slot, obs)?;
        }
        Ok(())
    }

    fn step(&mut self, actions: &[f32], out: &mut BatchStep) -> Result<()> {
        if actions.len() != self.envs.len() {
            return Err(Error::Env(format!(
                "{} actions for {} slots",
                actions.len(),
                self.envs.len()
            )));
        }
        for (i, &a) in actions.iter().enumerate() {
            let action = Action::ALL
                .get(a as usize)
                .copied()
                .filter(|_| a >= 0.0 && a.fract() == 0.0)
                .ok_or_else(|| Error::Env(format!("slot {i}: action {a} is not an index below 5")))?;
            let s = self.envs[i].step(action);
            self.steps[i] += 1;
            out.reward[i] = s.reward;
            out.terminal[i] = s.solved;
            out.truncated[i] = !s.solved && self.steps[i] >= self.max_steps;
            out.success[i] = s.solved;
            self.write_obs(i, &mut out.obs)?;
        }
        Ok(())
    }

    fn save_state(&self) -> Option<Vec<u8>> {
        let slots: Vec<SlotState> = self
            .envs
            .iter()
            .zip(&self.steps)
            .map(|(e, &steps)| SlotState {
                level: e.level().to_string(),
                steps,
            })
            .collect();
        serde_json::to_vec(&slots).ok()
    }

    fn load_state(&mut self, state: &[u8]) -> Result<()> {
        let slots: Vec<SlotState> =
            serde_json::from_slice(state).map_err(|e| Error::Env(format!("sokoban state: {e}")))?;
        if slots.len() != self.envs.len() {
            return Err(Error::Env(format!(
                "state of {} slots, batch of {}",
                slots.len(),
                self.envs.len()
            )));
        }
        for (i, s) in slots.into_iter().enumerate() {
            let level: Level = s
                .level
                .parse()
                .map_err(|e| Error::Env(format!("slot {i}: {e}")))?;
            self.envs[i].reset_to(&level);
            self.steps[i] = s.steps;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use mujoban_levels::Difficulty;

    fn batch(n: usize) -> SokobanBatch {
        SokobanBatch::new(
            LevelSource::Generated(Difficulty::Easy),
            RewardConfig::default(),
            5,
            n,
        )
        .unwrap()
    }

    /// Stay five times: no reward, truncated at the limit, observation unchanged and one-hot
    /// in the player channel.
    #[test]
    fn stay_truncates_at_the_limit() {
        let mut env = batch(2);
        let d = env.spec().obs_dim;
        let mut obs = vec![0.0; 2 * d];
        env.reset(&[0, 1], &[1, 2], &mut obs).unwrap();
        let first = obs.clone();
        let mut out = BatchStep::new(2, d);
        for t in 0..5 {
            env.step(&[4.0, 4.0], &mut out).unwrap();
            assert_eq!(out.truncated, vec![t == 4; 2]);
            assert_eq!(out.reward, vec![0.0; 2]);
        }
        assert_eq!(out.obs, first);
        let players: f32 = first[..d].chunks(CHANNELS).map(|c| c[2]).sum();
        assert_eq!(players, 1.0);
        assert!(env.step(&[7.0, 0.0], &mut out).is_err(), "action 7 is refused");
    }

    #[test]
    fn snapshot_restores_positions_and_steps() {
        let mut env = batch(3);
        let d = env.spec().obs_dim;
        let mut obs = vec![0.0; 3 * d];
        env.reset(&[0, 1, 2], &[5, 6, 7], &mut obs).unwrap();
        let mut out = BatchStep::new(3, d);
        env.step(&[0.0, 1.0, 2.0], &mut out).unwrap();
        let saved = env.save_state().unwrap();
        let mut other = batch(3);
        other.load_state(&saved).unwrap();
        let (mut a, mut b) = (BatchStep::new(3, d), BatchStep::new(3, d));
        for acts in [[3.0, 3.0, 1.0], [2.0, 0.0, 0.0], [1.0, 1.0, 3.0]] {
            env.step(&acts, &mut a).unwrap();
            other.step(&acts, &mut b).unwrap();
            assert_eq!(a, b);
        }
    }
}
