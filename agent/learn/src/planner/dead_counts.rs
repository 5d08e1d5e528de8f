//! Counts behind the dead head's recall and precision ([`DeadCounts`]): in DAgger over the
//! learner's samples (the teacher's bits), in greedy play over the pushes weighed (the
//! solver's answers, `play::audit_dead`).

use crate::planner::teacher::Deadlocks;
use mujoban_levels::Action;
use serde::{Deserialize, Serialize};

/// Counts over moves whose fate is known: dead ones, those the head called dead (logit
/// above 0), and both. Saved in DAgger's checkpoints as `[truth, called, both]`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(from = "[u64; 3]", into = "[u64; 3]")]
pub struct DeadCounts {
    truth: u64,
    called: u64,
    both: u64,
}

impl From<[u64; 3]> for DeadCounts {
    fn from([truth, called, both]: [u64; 3]) -> Self {
        DeadCounts { truth, called, both }
    }
}

impl From<DeadCounts> for [u64; 3] {
    fn from(c: DeadCounts) -> Self {
        [c.truth, c.called, c.both]
    }
}

impl DeadCounts {
    /// Adds a batch: the head's logits (flattened `[B * actions]`) and the samples' bits.
    pub fn add(&mut self, logits: &[f32], deadlocks: &[Deadlocks]) {
        for (z, d) in logits.chunks(Action::COUNT).zip(deadlocks) {
            for a in Action::ALL.into_iter().filter(|&a| d.is_known(a)) {
                self.count(z[a.index()], d.is_dead(a));
            }
        }
    }

    /// Adds one move: the head's logit for it, and whether it is dead.
    pub fn count(&mut self, logit: f32, dead: bool) {
        let called = logit > 0.0;
        self.truth += dead as u64;
        self.called += called as u64;
        self.both += (dead && called) as u64;
    }

    /// Adds another's counts.
    pub fn merge(&mut self, other: &DeadCounts) {
        self.truth += other.truth;
        self.called += other.called;
        self.both += other.both;
    }

    /// Dead moves counted.
    pub fn dead(&self) -> u64 {
        self.truth
    }

    /// Moves called dead.
    pub fn called(&self) -> u64 {
        self.called
    }

    /// Dead moves called dead.
    pub fn caught(&self) -> u64 {
        self.both
    }

    /// Share of the dead moves called dead, if any were dead.
    pub fn recall(&self) -> Option<f64> {
        (self.truth > 0).then(|| self.both as f64 / self.truth as f64)
    }

    /// Share of the moves called dead that are dead, if any were called.
    pub fn precision(&self) -> Option<f64> {
        (self.called > 0).then(|| self.both as f64 / self.called as f64)
    }
}
