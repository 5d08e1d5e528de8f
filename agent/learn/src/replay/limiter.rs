//! The insert/sample rate limiter (Reverb's `SampleToInsertRatio`): after a warm-up of
//! `min_size_to_sample` inserts, `samples - inserts * samples_per_insert` must stay within
//! `error_buffer` of its value at the end of the warm-up. Inserting blocks while the learner
//! lags behind; sampling blocks while the actors do. Counts are in items (transitions or
//! sequences), not batches.

use crate::error::{Error, Result};
use serde::{Deserialize, Serialize};

/// Settings of a [`RateLimiter`].
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct RateLimiterConfig {
    /// Items sampled per item inserted, on average (default 8).
    pub samples_per_insert: f64,
    /// Inserts before the first sample is allowed (default 1000 items).
    pub min_size_to_sample: u64,
    /// Slack around the target ratio, in sampled items (default 2000; must be at least a
    /// batch and `samples_per_insert`, or neither side could ever move).
    pub error_buffer: f64,
}

impl Default for RateLimiterConfig {
    fn default() -> Self {
        RateLimiterConfig {
            samples_per_insert: 8.0,
            min_size_to_sample: 1000,
            error_buffer: 2000.0,
        }
    }
}

impl RateLimiterConfig {
    /// Checks the fields against a learner batch of `batch` items.
    pub fn validate(&self, batch: usize) -> Result<()> {
        if !(self.samples_per_insert.is_finite() && self.samples_per_insert > 0.0) {
            return Err(Error::Config {
                field: "replay.limiter.samples_per_insert",
                value: self.samples_per_insert.to_string(),
                reason: "must be finite and > 0",
            });
        }
        if !(self.error_buffer >= batch as f64 && self.error_buffer >= self.samples_per_insert) {
            return Err(Error::Config {
                field: "replay.limiter.error_buffer",
                value: self.error_buffer.to_string(),
                reason: "must be at least one batch and samples_per_insert",
            });
        }
        if self.min_size_to_sample == 0 {
            return Err(Error::Config {
                field: "replay.limiter.min_size_to_sample",
                value: "0".into(),
                reason: "must be >= 1",
            });
        }
        Ok(())
    }
}

/// Counts inserts and samples and says which side may move.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RateLimiter {
    config: RateLimiterConfig,
    inserts: u64,
    samples: u64,
}

impl RateLimiter {
    /// A limiter with nothing inserted or sampled yet.
    pub fn new(config: RateLimiterConfig) -> RateLimiter {
        RateLimiter {
            config,
            inserts: 0,
            samples: 0,
        }
    }

    /// `inserts * samples_per_insert - samples`.
    fn diff(&self, inserts: u64, samples: u64) -> f64 {
        inserts as f64 * self.config.samples_per_insert - samples as f64
    }

    fn centre(&self) -> f64 {
        self.config.min_size_to_sample as f64 * self.config.samples_per_insert
    }

    /// Whether one more item may be inserted now.
    pub fn can_insert(&self) -> bool {
        self.inserts < self.config.min_size_to_sample
            || self.diff(self.inserts + 1, self.samples) <= self.centre() + self.config.error_buffer
    }

    /// Whether `n` more items may be sampled now.
    pub fn can_sample(&self, n: usize) -> bool {
        self.inserts >= self.config.min_size_to_sample
            && self.diff(self.inserts, self.samples + n as u64) >= self.centre() - self.config.error_buffer
    }

    /// Records one insert.
    pub fn insert(&mut self) {
        self.inserts += 1;
    }

    /// Records `n` sampled items.
    pub fn sample(&mut self, n: usize) {
        self.samples += n as u64;
    }

    /// Items inserted so far.
    pub fn inserts(&self) -> u64 {
        self.inserts
    }

    /// Items sampled so far.
    pub fn samples(&self) -> u64 {
        self.samples
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Alternating greedily between the two sides keeps samples / inserts at the target ratio
    /// within the error buffer, whatever the order in which they are tried.
    #[test]
    fn ratio_stays_within_the_buffer() {
        let config = RateLimiterConfig {
            samples_per_insert: 4.0,
            min_size_to_sample: 10,
            error_buffer: 16.0,
        };
        for learner_first in [false, true] {
            let mut l = RateLimiter::new(config);
            let mut ticks = 0;
            while l.inserts() < 1000 {
                ticks += 1;
                assert!(ticks < 100_000, "deadlock at {l:?}");
                if learner_first && l.can_sample(8) {
                    l.sample(8);
                } else if l.can_insert() {
                    l.insert();
                } else if l.can_sample(8) {
                    l.sample(8);
                } else {
                    panic!("neither side may move: {l:?}");
                }
                if l.inserts() >= 10 {
                    let off = l.diff(l.inserts(), l.samples()) - l.centre();
                    assert!(off.abs() <= 16.0 + 4.0, "off target by {off} at {l:?}");
                }
            }
            let ratio = l.samples() as f64 / (l.inserts() - 10) as f64;
            assert!((ratio - 4.0).abs() < 0.1, "samples per insert {ratio}, want 4");
        }
    }

    #[test]
    fn warm_up_blocks_sampling_only() {
        let mut l = RateLimiter::new(RateLimiterConfig {
            samples_per_insert: 1.0,
            min_size_to_sample: 3,
            error_buffer: 4.0,
        });
        for _ in 0..3 {
            assert!(!l.can_sample(1) && l.can_insert());
            l.insert();
        }
        assert!(
            l.can_sample(4) && !l.can_sample(8),
            "4 items of slack around the centre"
        );
    }
}
