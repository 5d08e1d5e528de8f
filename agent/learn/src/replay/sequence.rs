//! Replay of fixed-length sequences for recurrent learners: each item holds `burn_in + length`
//! steps (the burn-in prefix only warms up the recurrent state), the observation after the
//! last step (for bootstrapping), the behaviour policy's log-probabilities (for Retrace), a
//! validity mask (steps past an episode's end are padding) and the recurrent state at the
//! first step.

use super::limiter::{RateLimiter, RateLimiterConfig};
use super::table::{ColumnSpec, Table};
use crate::error::{Error, Result};
use crate::rng::{RngState, SeededRng};
use serde::{Deserialize, Serialize};
use std::io::{Read, Write};

/// The layout of a sequence.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct SequenceSpec {
    /// Values in one observation.
    pub obs_dim: usize,
    /// Values in one action (1 for a discrete action's index).
    pub action_dim: usize,
    /// Values of the recurrent state stored at the first step (0 for none).
    pub state_dim: usize,
    /// Burn-in steps at the front (default in presets: 0-10).
    pub burn_in: usize,
    /// Steps trained on after the burn-in.
    pub length: usize,
}

impl SequenceSpec {
    /// Steps per sequence, `burn_in + length`.
    pub fn steps(&self) -> usize {
        self.burn_in + self.length
    }
}

/// A sampled batch of sequences, row-major.
///
/// # Shapes
/// With `L = burn_in + length`: `obs`: `[B, L + 1, obs_dim]`; `action`: `[B, L, action_dim]`;
/// `reward`, `discount`, `log_behaviour`, `valid`: `[B, L]`; `state`: `[B, state_dim]`.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct SequenceBatch {
    /// Observations, including the one after the last step.
    pub obs: Vec<f32>,
    /// Actions.
    pub action: Vec<f32>,
    /// Rewards.
    pub reward: Vec<f32>,
    /// Discounts (gamma, 0 at a termination).
    pub discount: Vec<f32>,
    /// `ln mu(a_t|s_t)` of the acting policy.
    pub log_behaviour: Vec<f32>,
    /// 1 for real steps, 0 for padding after an episode's end.
    pub valid: Vec<f32>,
    /// Recurrent state before the first step.
    pub state: Vec<f32>,
}

/// The replay: a ring of sequences, a sampling generator and a rate limiter (counting
/// sequences).
#[derive(Clone, Debug)]
pub struct SequenceReplay {
    spec: SequenceSpec,
    table: Table,
    rng: SeededRng,
    limiter: RateLimiter,
}

#[derive(Serialize, Deserialize)]
struct Counters {
    spec: SequenceSpec,
    rng: RngState,
    limiter: RateLimiter,
}

pub(crate) fn columns(s: SequenceSpec) -> Vec<ColumnSpec> {
    let l = s.steps();
    let col = |name: &str, width| ColumnSpec {
        name: name.into(),
        width,
    };
    vec![
        col("obs", (l + 1) * s.obs_dim),
        col("action", l * s.action_dim),
        col("reward", l),
        col("discount", l),
        col("log_behaviour", l),
        col("valid", l),
        col("state", s.state_dim),
    ]
}

impl SequenceReplay {
    /// An empty replay of at most `capacity_transitions / (burn_in + length)` sequences.
    pub fn new(
        spec: SequenceSpec,
        capacity_transitions: usize,
        seed: u64,
        limiter: RateLimiterConfig,
    ) -> Result<Self> {
        let sequences = capacity_transitions / spec.steps().max(1);
        if spec.length == 0 || sequences == 0 {
            return Err(Error::Config {
                field: "replay.capacity",
                value: capacity_transitions.to_string(),
                reason: "must hold at least one sequence of length >= 1",
            });
        }
        Ok(SequenceReplay {
            spec,
            table: Table::new(columns(spec), sequences),
            rng: SeededRng::new(seed),
            limiter: RateLimiter::new(limiter),
        })
    }

    /// The layout.
    pub fn spec(&self) -> SequenceSpec {
        self.spec
    }

    /// Sequences held now.
    pub fn len(&self) -> usize {
        self.table.len()
    }

    /// Whether nothing was inserted yet.
    pub fn is_empty(&self) -> bool {
        self.table.len() == 0
    }

    /// The rate limiter (counting sequences).
    pub fn limiter(&self) -> &RateLimiter {
        &self.limiter
    }

    /// Stores one sequence given column by column in the order of [`SequenceBatch`]'s fields.
    pub(crate) fn insert_columns(&mut self, row: &[&[f32]]) {
        self.table.push(row);
        self.limiter.insert();
    }

    /// `batch` sequences drawn uniformly with replacement; counts the samples.
    ///
    /// # Panics
    /// If the replay is empty.
    pub fn sample(&mut self, batch: usize) -> SequenceBatch {
        assert!(!self.is_empty(), "sampling an empty replay");
        let mut out = SequenceBatch::default();
        for _ in 0..batch {
            let i = self.rng.below(self.table.len());
            let fields = [
                &mut out.obs,
                &mut out.action,
                &mut out.reward,
                &mut out.discount,
                &mut out.log_behaviour,
                &mut out.valid,
                &mut out.state,
            ];
            for (c, field) in fields.into_iter().enumerate() {
                self.table.gather(c, i, field);
            }
        }
        self.limiter.sample(batch);
        out
    }

    /// Writes the contents, the generator's position and the counters.
    pub fn save(&self, w: &mut impl Write) -> std::io::Result<()> {
        let counters = Counters {
            spec: self.spec,
            rng: self.rng.state(),
            limiter: self.limiter.clone(),
        };
        let json = serde_json::to_vec(&counters).map_err(std::io::Error::other)?;
        w.write_all(&(json.len() as u64).to_le_bytes())?;
        w.write_all(&json)?;
        self.table.save(w)
    }

    /// Reads a replay written by [`SequenceReplay::save`].
    pub fn load(r: &mut impl Read) -> Result<SequenceReplay> {
        let bad = |reason: String| Error::Checkpoint {
            what: "sequence replay".into(),
            reason,
        };
        let mut n = [0u8; 8];
        r.read_exact(&mut n).map_err(|e| bad(e.to_string()))?;
        let mut json = vec![0u8; u64::from_le_bytes(n) as usize];
        r.read_exact(&mut json).map_err(|e| bad(e.to_string()))?;
        let c: Counters = serde_json::from_slice(&json).map_err(|e| bad(e.to_string()))?;
        let table = Table::load(r, &columns(c.spec), "sequence replay")?;
        Ok(SequenceReplay {
            spec: c.spec,
            table,
            rng: SeededRng::from_state(c.rng),
            limiter: c.limiter,
        })
    }
}
