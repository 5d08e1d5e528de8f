//! The dead head's training signal: a masked binary cross-entropy against the teacher's
//! deadlock bits.

use crate::planner::teacher::Deadlocks;
use burn::prelude::*;
use mujoban_levels::Action;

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
