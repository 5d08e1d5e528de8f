//! A 2-D point mass reaching a goal: a small continuous-control task for testing continuous
//! MPO without a physics engine. Each step moves the point by `max_speed * clip(a, -1, 1)`; the
//! reward is minus the distance to the goal after the move; an episode is truncated after
//! `max_steps`; it succeeds when the final distance is below `goal_radius`.
//!
//! Observation (4): position x, y and the goal's offset from it, dx, dy; all in `[-2, 2]`.

use super::{ActionSpace, BatchStep, EnvSpec, VecTask};
use crate::error::{Error, Result};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

/// Settings of [`PointMass`].
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PointMassConfig {
    /// Slots in the batch (default 8).
    pub batch: usize,
    /// Distance moved per step at full action (default 0.1, arena units; the arena is
    /// `[-1, 1]^2`).
    pub max_speed: f32,
    /// Steps per episode (default 30).
    pub max_steps: u32,
    /// Final distance counted as success (default 0.1).
    pub goal_radius: f32,
}

impl Default for PointMassConfig {
    fn default() -> Self {
        PointMassConfig {
            batch: 8,
            max_speed: 0.1,
            max_steps: 30,
            goal_radius: 0.1,
        }
    }
}

#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
struct Slot {
    pos: [f32; 2],
    goal: [f32; 2],
    steps: u32,
}

/// The batch of point masses.
#[derive(Clone, Debug)]
pub struct PointMass {
    config: PointMassConfig,
    slots: Vec<Slot>,
}

impl PointMass {
    /// A batch per `config`; every slot starts at the origin with its goal there (reset it).
    pub fn new(config: PointMassConfig) -> Result<PointMass> {
        if config.batch == 0 || config.max_steps == 0 || config.max_speed.is_nan() || config.max_speed <= 0.0
        {
            return Err(Error::Config {
                field: "point_mass",
                value: format!("{config:?}"),
                reason: "batch, max_steps and max_speed must be positive",
            });
        }
        Ok(PointMass {
            config,
            slots: vec![Slot::default(); config.batch],
        })
    }

    fn write_obs(&self, slot: usize, obs: &mut [f32]) {
        let s = &self.slots[slot];
        obs[slot * 4..slot * 4 + 4].copy_from_slice(&[
            s.pos[0],
            s.pos[1],
            s.goal[0] - s.pos[0],
            s.goal[1] - s.pos[1],
        ]);
    }
}

impl VecTask for PointMass {
    fn spec(&self) -> EnvSpec {
        EnvSpec {
            obs_dim: 4,
            action: ActionSpace::Continuous {
                dim: 2,
                low: -1.0,
                high: 1.0,
            },
        }
    }

    fn batch(&self) -> usize {
        self.config.batch
    }

    fn reset(&mut self, slots: &[usize], seeds: &[u64], obs: &mut [f32]) -> Result<()> {
        for (&slot, &seed) in slots.iter().zip(seeds) {
            let mut rng = ChaCha8Rng::seed_from_u64(seed);
            let mut p = || rng.random_range(-1.0f32..1.0);
            self.slots[slot] = Slot {
                pos: [p(), p()],
                goal: [p(), p()],
                steps: 0,
            };
            self.write_obs(slot, obs);
        }
        Ok(())
    }

    fn step(&mut self, actions: &[f32], out: &mut BatchStep) -> Result<()> {
        let c = self.config;
        for i in 0..c.batch {
            let s = &mut self.slots[i];
            for d in 0..2 {
                let a = actions[i * 2 + d];
                let a = if a.is_finite() { a.clamp(-1.0, 1.0) } else { 0.0 };
                s.pos[d] = (s.pos[d] + c.max_speed * a).clamp(-1.0, 1.0);
            }
            s.steps += 1;
            let dist = ((s.goal[0] - s.pos[0]).powi(2) + (s.goal[1] - s.pos[1]).powi(2)).sqrt();
            out.reward[i] = -dist;
            out.terminal[i] = false;
            out.truncated[i] = s.steps >= c.max_steps;
            out.success[i] = dist < c.goal_radius;
            self.write_obs(i, &mut out.obs);
        }
        Ok(())
    }

    fn save_state(&self) -> Option<Vec<u8>> {
        serde_json::to_vec(&self.slots).ok()
    }

    fn load_state(&mut self, state: &[u8]) -> Result<()> {
        let slots: Vec<Slot> =
            serde_json::from_slice(state).map_err(|e| Error::Env(format!("point mass state: {e}")))?;
        if slots.len() != self.config.batch {
            return Err(Error::Env(format!(
                "state of {} slots, env has {}",
                slots.len(),
                self.config.batch
            )));
        }
        self.slots = slots;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Heading straight for the goal at full speed reaches it: the distance falls by
    /// `max_speed` a step until it is within one step.
    #[test]
    fn straight_line_reaches_the_goal() {
        let mut env = PointMass::new(PointMassConfig {
            batch: 1,
            ..Default::default()
        })
        .unwrap();
        let mut obs = vec![0.0; 4];
        env.reset(&[0], &[3], &mut obs).unwrap();
        let mut out = BatchStep::new(1, 4);
        let d0 = (obs[2].powi(2) + obs[3].powi(2)).sqrt();
        let mut last = d0;
        for _ in 0..30 {
            let (dx, dy) = (obs[2], obs[3]);
            let n = (dx * dx + dy * dy).sqrt().max(1e-6);
            let scale = (n / 0.1).min(1.0);
            env.step(&[dx / n * scale, dy / n * scale], &mut out).unwrap();
            obs.copy_from_slice(&out.obs);
            let d = -out.reward[0];
            assert!(d <= (last - 0.1).max(0.0) + 1e-5, "distance {d} after {last}");
            last = d;
        }
        assert!(
            out.truncated[0] && out.success[0] && last < 1e-4,
            "final distance {last} from {d0}"
        );
    }

    #[test]
    fn state_round_trips() {
        let mut env = PointMass::new(PointMassConfig::default()).unwrap();
        let mut obs = vec![0.0; 32];
        env.reset(&[0, 5], &[1, 2], &mut obs).unwrap();
        let saved = env.save_state().unwrap();
        let mut other = PointMass::new(PointMassConfig::default()).unwrap();
        other.load_state(&saved).unwrap();
        assert_eq!(env.slots, other.slots);
    }
}
