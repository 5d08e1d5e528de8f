//! The dead head's training signal: a masked binary cross-entropy against the teacher's
//! deadlock bits, and the counts behind its recall and precision.

use crate::planner::teacher::Deadlocks;
use burn::prelude::*;
use mujoban_levels::Action;
use serde::{Deserialize, Serialize};

/// The dead head's loss on a batch: the binary cross-entropy of the logits `dead`
/// (`[B, actions]`) against `deadlocks`, averaged over the moves whose fate is known.
pub(super) fn dead_loss(dead: Tensor<2>, deadlocks: &[Deadlocks], device: &Device) -> Tensor<1> {
    let (y, mask) = dead_targets(deadlocks, device);
    let known = mask.clone().sum().clamp_min(1.0);
    // Binary cross-entropy with logits z: softplus(z) - y z over the known moves, with
    // softplus(z) = max(z, 0) + ln(1 + e^-|z|) (no overflow for large |z|).
    let softplus = dead.clone().clamp_min(0.0) + dead.clone().abs().neg().exp().log1p();
    ((softplus - dead * y) * mask).sum() / known
}

/// The dead head's targets and mask `[B, actions]`: 1 where the move is known dead, and 1
/// where its fate is known.
fn dead_targets(deadlocks: &[Deadlocks], device: &Device) -> (Tensor<2>, Tensor<2>) {
    let n = deadlocks.len();
    let bits = |f: fn(&Deadlocks, Action) -> bool| {
        let v: Vec<f32> = deadlocks
            .iter()
            .flat_map(|d| Action::ALL.map(|a| f(d, a) as u8 as f32))
            .collect();
        Tensor::<2>::from_data(TensorData::new(v, [n, Action::COUNT]), device)
    };
    (bits(Deadlocks::is_dead), bits(Deadlocks::is_known))
}

/// Counts over the known moves of the samples seen: dead ones, those the head called dead
/// (logit above 0), and both. Saved in checkpoints as `[truth, called, both]`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(from = "[u64; 3]", into = "[u64; 3]")]
pub(super) struct DeadCounts {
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
    pub(super) fn add(&mut self, logits: &[f32], deadlocks: &[Deadlocks]) {
        for (z, d) in logits.chunks(Action::COUNT).zip(deadlocks) {
            for a in Action::ALL.into_iter().filter(|&a| d.is_known(a)) {
                let (truth, called) = (d.is_dead(a), z[a.index()] > 0.0);
                self.truth += truth as u64;
                self.called += called as u64;
                self.both += (truth && called) as u64;
            }
        }
    }

    /// Share of the dead moves called dead, if any were dead.
    pub(super) fn recall(&self) -> Option<f64> {
        (self.truth > 0).then(|| self.both as f64 / self.truth as f64)
    }

    /// Share of the moves called dead that are dead, if any were called.
    pub(super) fn precision(&self) -> Option<f64> {
        (self.called > 0).then(|| self.both as f64 / self.called as f64)
    }
}
