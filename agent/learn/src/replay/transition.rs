//! Replay of n-step transitions `(s_t, a_t, R, discount, s_{t+n})`, sampled uniformly.

use super::limiter::{RateLimiter, RateLimiterConfig};
use super::table::{ColumnSpec, Table};
use crate::error::{Error, Result};
use crate::rng::{RngState, SeededRng};
use serde::{Deserialize, Serialize};
use std::io::{Read, Write};

/// The layout of a transition.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct TransitionSpec {
    /// Values in one observation.
    pub obs_dim: usize,
    /// Values in one action (1 for a discrete action's index).
    pub action_dim: usize,
}

/// One n-step transition, borrowed.
#[derive(Clone, Copy, Debug)]
pub struct Transition<'a> {
    /// `s_t`, `[obs_dim]`.
    pub obs: &'a [f32],
    /// `a_t`, `[action_dim]`.
    pub action: &'a [f32],
    /// `R = sum_{k<n} (prod_{j<k} d_j) r_{t+k}`.
    pub reward: f32,
    /// `prod_{k<n} d_k`: `gamma^n`, or 0 past a termination.
    pub discount: f32,
    /// `s_{t+n}` (the last observation when the episode ended earlier).
    pub next_obs: &'a [f32],
}

/// A sampled batch, each field row-major over the batch.
///
/// # Shapes
/// `obs`, `next_obs`: `[B, obs_dim]`; `action`: `[B, action_dim]`; `reward`, `discount`: `[B]`.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct TransitionBatch {
    /// `s_t`.
    pub obs: Vec<f32>,
    /// `a_t`.
    pub action: Vec<f32>,
    /// n-step reward sums.
    pub reward: Vec<f32>,
    /// n-step discounts.
    pub discount: Vec<f32>,
    /// `s_{t+n}`.
    pub next_obs: Vec<f32>,
}

/// The replay: a ring of `capacity` transitions, a sampling generator and a rate limiter.
#[derive(Clone, Debug)]
pub struct TransitionReplay {
    spec: TransitionSpec,
    table: Table,
    rng: SeededRng,
    limiter: RateLimiter,
}

#[derive(Serialize, Deserialize)]
struct Counters {
    spec: TransitionSpec,
    rng: RngState,
    limiter: RateLimiter,
}

fn columns(spec: TransitionSpec) -> Vec<ColumnSpec> {
    let col = |name: &str, width| ColumnSpec {
        name: name.into(),
        width,
    };
    vec![
        col("obs", spec.obs_dim),
        col("action", spec.action_dim),
        col("reward", 1),
        col("discount", 1),
        col("next_obs", spec.obs_dim),
    ]
}

impl TransitionReplay {
    /// An empty replay holding at most `capacity` transitions, sampling with `seed`.
    pub fn new(spec: TransitionSpec, capacity: usize, seed: u64, limiter: RateLimiterConfig) -> Result<Self> {
        if capacity == 0 {
            return Err(Error::Config {
                field: "replay.capacity",
                value: "0".into(),
                reason: "must be >= 1",
            });
        }
        Ok(TransitionReplay {
            spec,
            table: Table::new(columns(spec), capacity),
            rng: SeededRng::new(seed),
            limiter: RateLimiter::new(limiter),
        })
    }

    /// The layout.
    pub fn spec(&self) -> TransitionSpec {
        self.spec
    }

    /// Transitions held now.
    pub fn len(&self) -> usize {
        self.table.len()
    }

    /// Whether nothing was inserted yet.
    pub fn is_empty(&self) -> bool {
        self.table.len() == 0
    }

    /// The rate limiter (ask it before inserting or sampling).
    pub fn limiter(&self) -> &RateLimiter {
        &self.limiter
    }

    /// Stores a transition (evicting the oldest when full) and counts the insert.
    pub fn insert(&mut self, t: Transition) {
        self.table
            .push(&[t.obs, t.action, &[t.reward], &[t.discount], t.next_obs]);
        self.limiter.insert();
    }

    /// `batch` transitions drawn uniformly with replacement; counts the samples. The caller
    /// checks [`RateLimiter::can_sample`] first when it wants the ratio kept.
    ///
    /// # Panics
    /// If the replay is empty.
    pub fn sample(&mut self, batch: usize) -> TransitionBatch {
        assert!(!self.is_empty(), "sampling an empty replay");
        let mut out = TransitionBatch::default();
        for _ in 0..batch {
            let i = self.rng.below(self.table.len());
            self.table.gather(0, i, &mut out.obs);
            self.table.gather(1, i, &mut out.action);
            self.table.gather(2, i, &mut out.reward);
            self.table.gather(3, i, &mut out.discount);
            self.table.gather(4, i, &mut out.next_obs);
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

    /// Reads a replay written by [`TransitionReplay::save`].
    pub fn load(r: &mut impl Read) -> Result<TransitionReplay> {
        let bad = |reason: String| Error::Checkpoint {
            what: "transition replay".into(),
            reason,
        };
        let mut n = [0u8; 8];
        r.read_exact(&mut n).map_err(|e| bad(e.to_string()))?;
        let mut json = vec![0u8; u64::from_le_bytes(n) as usize];
        r.read_exact(&mut json).map_err(|e| bad(e.to_string()))?;
        let c: Counters = serde_json::from_slice(&json).map_err(|e| bad(e.to_string()))?;
        let table = Table::load(r, &columns(c.spec), "transition replay")?;
        Ok(TransitionReplay {
            spec: c.spec,
            table,
            rng: SeededRng::from_state(c.rng),
            limiter: c.limiter,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn replay(capacity: usize, seed: u64) -> TransitionReplay {
        let spec = TransitionSpec {
            obs_dim: 2,
            action_dim: 1,
        };
        TransitionReplay::new(spec, capacity, seed, RateLimiterConfig::default()).unwrap()
    }

    fn fill(r: &mut TransitionReplay, n: usize) {
        for i in 0..n {
            let x = i as f32;
            r.insert(Transition {
                obs: &[x, x],
                action: &[x],
                reward: x,
                discount: 0.5,
                next_obs: &[x + 1.0, x + 1.0],
            });
        }
    }

    /// Same seed, same batches; the draws cover the buffer about uniformly; capacity evicts the
    /// oldest.
    #[test]
    fn uniform_seeded_sampling_within_capacity() {
        let (mut a, mut b) = (replay(100, 3), replay(100, 3));
        fill(&mut a, 150);
        fill(&mut b, 150);
        assert_eq!(a.len(), 100);
        let (x, y) = (a.sample(64), b.sample(64));
        assert_eq!(x, y);
        assert!(
            x.reward.iter().all(|&r| (50.0..150.0).contains(&r)),
            "only the newest 100 remain"
        );
        let mut counts = [0usize; 4];
        for _ in 0..200 {
            for r in a.sample(100).reward {
                counts[((r - 50.0) / 25.0) as usize] += 1;
            }
        }
        for c in counts {
            assert!(
                (4500..5500).contains(&c),
                "quartile counts {counts:?}, want ~5000 each"
            );
        }
    }

    #[test]
    fn save_and_load_continue_identically() {
        let mut a = replay(50, 9);
        fill(&mut a, 70);
        a.sample(10);
        let mut bytes = Vec::new();
        a.save(&mut bytes).unwrap();
        let mut b = TransitionReplay::load(&mut bytes.as_slice()).unwrap();
        assert_eq!(a.sample(32), b.sample(32));
        assert_eq!(a.limiter(), b.limiter());
    }
}
