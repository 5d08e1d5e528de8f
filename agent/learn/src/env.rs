//! The environment interface the learning loop drives: a batch of `B` environment slots
//! stepped together, observations and actions as flat `f32` rows (struct of arrays, as the
//! batched physical env will write them). The loop resets a slot whose episode ended with a
//! fresh seed; a termination (discount 0) and a truncation (time limit, discount 1) are
//! reported separately (dm_env's lifecycle).
//!
//! Implementations here: [`PointMass`] (a 2-D continuous-control task), [`SokobanBatch`]
//! (`mujoban_levels::SokobanEnv` slots with the abstract action space) and [`FakeEnv`] (a
//! deterministic stand-in for agent tests). In `mujoban-agent`, the planner's stage 2
//! implements it over the physical world in abstract time (one env step = one instruction
//! executed by the learned controller): an asynchronous env, whose slots can be idle in a
//! call ([`BatchStep::idle`]) and whose failed instructions are dropped
//! ([`BatchStep::dropped`]).
//!
//! Seeds: training episodes use [`train_seed`] (bit 63 clear), evaluation ones [`eval_seed`]
//! (bit 63 set); training never draws an evaluation seed.

mod fake;
mod point_mass;
mod sokoban;

pub use fake::FakeEnv;
pub use point_mass::{PointMass, PointMassConfig};
pub use sokoban::SokobanBatch;

use crate::error::Result;
use serde::{Deserialize, Serialize};

/// Bit 63, set in evaluation seeds and never in training seeds.
pub const EVAL_BIT: u64 = 1 << 63;

/// The seed of training episode `episode` of a run seeded `run_seed` (bit 63 clear).
pub fn train_seed(run_seed: u64, episode: u64) -> u64 {
    mix(run_seed ^ mix(episode)) & !EVAL_BIT
}

/// The seed of evaluation episode `episode` (bit 63 set); the same for every run, so that
/// evaluations are comparable.
pub fn eval_seed(episode: u64) -> u64 {
    mix(episode.wrapping_add(0x5eed)) | EVAL_BIT
}

/// SplitMix64's finaliser: a bijective scramble of 64 bits.
fn mix(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9e37_79b9_7f4a_7c15);
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

/// The action space.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub enum ActionSpace {
    /// `n` discrete actions; an action is its index stored in one `f32`.
    Discrete(usize),
    /// `dim` continuous values, each clipped to `[low, high]` by the env.
    Continuous {
        /// Dimensions.
        dim: usize,
        /// Lower bound of every dimension.
        low: f32,
        /// Upper bound of every dimension.
        high: f32,
    },
}

impl ActionSpace {
    /// `f32` values per action row (1 for discrete).
    pub fn width(&self) -> usize {
        match *self {
            ActionSpace::Discrete(_) => 1,
            ActionSpace::Continuous { dim, .. } => dim,
        }
    }
}

/// What a [`VecTask`] observes and accepts.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct EnvSpec {
    /// Values per observation row.
    pub obs_dim: usize,
    /// The action space.
    pub action: ActionSpace,
}

/// The result of one batched step, one entry per slot (`obs`: `[B, obs_dim]`).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct BatchStep {
    /// Observation after the step; for a slot whose episode just ended, its last observation
    /// (the loop then resets the slot).
    pub obs: Vec<f32>,
    /// Reward of the step.
    pub reward: Vec<f32>,
    /// The episode ended by reaching a terminal state (no bootstrap).
    pub terminal: Vec<bool>,
    /// The episode was cut by a time limit (bootstrap from `obs`).
    pub truncated: Vec<bool>,
    /// The episode ended in success (solved / goal reached); meaningful where it ended.
    pub success: Vec<bool>,
    /// The step's transition is dropped and the episode ends early at the observation
    /// *before* the step, bootstrapping from it: the planner's induced end when the
    /// controller does not complete an instruction in time (AGENT.md section 3). The loop
    /// then resets the slot.
    pub dropped: Vec<bool>,
    /// The slot took no step in this call: it is still executing its last action (an
    /// asynchronous env, where one action lasts a varying number of calls), or it is waiting
    /// for the episode its last reset asked for to begin. Nothing is recorded for it; its
    /// observation row is the one the loop holds for it (or the new episode's first), and
    /// its row of the next call's actions is ignored unless it is ready for one (the env
    /// knows which slots are). Every other field is meaningless for an idle slot.
    pub idle: Vec<bool>,
}

impl BatchStep {
    /// A result buffer for `batch` slots of `obs_dim`-value observations.
    pub fn new(batch: usize, obs_dim: usize) -> BatchStep {
        BatchStep {
            obs: vec![0.0; batch * obs_dim],
            reward: vec![0.0; batch],
            terminal: vec![false; batch],
            truncated: vec![false; batch],
            success: vec![false; batch],
            dropped: vec![false; batch],
            idle: vec![false; batch],
        }
    }
}

/// A batch of low-dimensional task slots stepped together (flat `f32` observations and
/// actions), what the MPO training loop drives. Not `mujoban_sim::BatchEnv`, the physical
/// world's batched env with its rich `Batch` observation.
pub trait VecTask {
    /// Observation and action layout.
    fn spec(&self) -> EnvSpec;

    /// Number of slots `B`.
    fn batch(&self) -> usize;

    /// Starts a new episode in each slot of `slots` with the matching seed of `seeds`, writing
    /// its first observation into that slot's row of `obs` (`[B, obs_dim]`).
    fn reset(&mut self, slots: &[usize], seeds: &[u64], obs: &mut [f32]) -> Result<()>;

    /// Steps every slot with its row of `actions` (`[B, action width]`).
    fn step(&mut self, actions: &[f32], out: &mut BatchStep) -> Result<()>;

    /// The state of every slot, for a checkpoint; `None` if the env cannot snapshot (a resumed
    /// run then restarts every slot's episode and is no longer bit-identical).
    fn save_state(&self) -> Option<Vec<u8>> {
        None
    }

    /// Restores a state from [`VecTask::save_state`].
    fn load_state(&mut self, _state: &[u8]) -> Result<()> {
        Err(crate::error::Error::Env(
            "this environment cannot restore a snapshot".into(),
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn training_and_evaluation_seeds_never_meet() {
        for i in 0..10_000u64 {
            assert_eq!(train_seed(42, i) & EVAL_BIT, 0);
            assert_eq!(eval_seed(i) & EVAL_BIT, EVAL_BIT);
        }
        let mut seen: Vec<u64> = (0..10_000).map(|i| train_seed(42, i)).collect();
        seen.sort_unstable();
        seen.dedup();
        assert!(
            seen.len() >= 9_999,
            "training seeds repeat: {} distinct",
            seen.len()
        );
    }
}
