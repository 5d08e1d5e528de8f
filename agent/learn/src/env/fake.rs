//! A fake environment for agent tests (as Acme's `fakes`): no physics, no GPU, deterministic.
//! Each episode lasts `length` steps; the observation is a one-hot of the step's "cue" (drawn
//! from the seed); the best action repeats the cue (discrete: reward 1 for action == cue, else
//! 0; continuous: reward `-(a - c)^2` summed over dimensions with `c` the cue scaled to
//! `[-1, 1]`). A learner that beats the random policy on it learns from observations.

use super::{ActionSpace, BatchStep, EnvSpec, VecTask};
use crate::error::{Error, Result};
use serde::{Deserialize, Serialize};

#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
struct Slot {
    seed: u64,
    step: u32,
}

/// The fake batch.
#[derive(Clone, Debug)]
pub struct FakeEnv {
    action: ActionSpace,
    cues: usize,
    length: u32,
    slots: Vec<Slot>,
}

impl FakeEnv {
    /// `batch` slots with `cues` possible cues (observation size), episodes of `length` steps
    /// and the given action space (discrete spaces need at least `cues` actions).
    pub fn new(batch: usize, cues: usize, length: u32, action: ActionSpace) -> Result<FakeEnv> {
        let ok = batch > 0
            && cues > 1
            && length > 0
            && match action {
                ActionSpace::Discrete(n) => n >= cues,
                ActionSpace::Continuous { dim, .. } => dim > 0,
            };
        if !ok {
            return Err(Error::Config {
                field: "fake_env",
                value: format!("batch {batch}, cues {cues}, length {length}, {action:?}"),
                reason: "need batch, length > 0, cues > 1 and enough actions",
            });
        }
        Ok(FakeEnv {
            action,
            cues,
            length,
            slots: vec![Slot::default(); batch],
        })
    }

    fn cue(&self, slot: usize) -> usize {
        let s = self.slots[slot];
        (super::mix(s.seed ^ super::mix(s.step as u64)) % self.cues as u64) as usize
    }

    fn write_obs(&self, slot: usize, obs: &mut [f32]) {
        let row = &mut obs[slot * self.cues..(slot + 1) * self.cues];
        row.fill(0.0);
        row[self.cue(slot)] = 1.0;
    }
}

impl VecTask for FakeEnv {
    fn spec(&self) -> EnvSpec {
        EnvSpec {
            obs_dim: self.cues,
            action: self.action,
        }
    }

    fn batch(&self) -> usize {
        self.slots.len()
    }

    fn reset(&mut self, slots: &[usize], seeds: &[u64], obs: &mut [f32]) -> Result<()> {
        for (&slot, &seed) in slots.iter().zip(seeds) {
            self.slots[slot] = Slot { seed, step: 0 };
            self.write_obs(slot, obs);
        }
        Ok(())
    }

    fn step(&mut self, actions: &[f32], out: &mut BatchStep) -> Result<()> {
        let width = self.action.width();
        for i in 0..self.slots.len() {
            let cue = self.cue(i);
            let a = &actions[i * width..(i + 1) * width];
            out.reward[i] = match self.action {
                ActionSpace::Discrete(_) => (a[0] as usize == cue) as u8 as f32,
                ActionSpace::Continuous { .. } => {
                    let c = 2.0 * cue as f32 / (self.cues - 1) as f32 - 1.0;
                    -a.iter().map(|x| (x.clamp(-1.0, 1.0) - c).powi(2)).sum::<f32>()
                }
            };
            self.slots[i].step += 1;
            out.terminal[i] = self.slots[i].step >= self.length;
            out.truncated[i] = false;
            out.success[i] = out.reward[i] > -0.01;
            self.write_obs(i, &mut out.obs);
        }
        Ok(())
    }

    fn save_state(&self) -> Option<Vec<u8>> {
        serde_json::to_vec(&self.slots).ok()
    }

    fn load_state(&mut self, state: &[u8]) -> Result<()> {
        self.slots = serde_json::from_slice(state).map_err(|e| Error::Env(format!("fake env state: {e}")))?;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn repeating_the_cue_earns_one_per_step() {
        let mut env = FakeEnv::new(2, 3, 4, ActionSpace::Discrete(5)).unwrap();
        let mut obs = vec![0.0; 6];
        env.reset(&[0, 1], &[11, 12], &mut obs).unwrap();
        let mut out = BatchStep::new(2, 3);
        let mut total = 0.0;
        for t in 0..4 {
            let cues: Vec<f32> = obs
                .chunks(3)
                .map(|r| r.iter().position(|&x| x == 1.0).unwrap() as f32)
                .collect();
            env.step(&cues, &mut out).unwrap();
            total += out.reward.iter().sum::<f32>();
            assert_eq!(out.terminal, vec![t == 3; 2]);
            obs.copy_from_slice(&out.obs);
        }
        assert_eq!(total, 8.0);
    }
}
