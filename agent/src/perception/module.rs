//! Perception as a modular agent's first stage: one belief per slot over a shared network,
//! updated in one batched forward pass for the slots due a frame, its current estimate read
//! by the planner (and the instruction layer's goals) in place of the true abstract state.

use super::net::{CELLS, IMAGE_BYTES, PerceptionNet};
use crate::error::{Error, Result};
use mujoban_levels::CHANNELS;
use mujoban_sim::Batch;
use std::path::Path;

struct SlotBelief {
    state: Vec<f32>,
    steps: u32,
    estimate: Vec<u8>,
    /// Whether the last [`Perception::observe`] read a frame of this slot.
    read: bool,
}

/// Learned perception for a batch of slots.
pub struct Perception {
    net: PerceptionNet,
    slots: Vec<SlotBelief>,
}

impl Perception {
    /// Perception with `net` (no slots yet: they appear with the first batch).
    pub fn new(net: PerceptionNet) -> Perception {
        Perception {
            net,
            slots: Vec::new(),
        }
    }

    /// Loads the model folder `dir` (see [`PerceptionNet::load`]); a folder without weights
    /// is [`Error::NotTrained`] naming the command that trains it.
    pub fn load(dir: &Path) -> Result<Perception> {
        if !mujoban_learn::run::has_weights(dir) {
            return Err(Error::NotTrained {
                module: "perception",
                command: "mujoban train perception --preset cpu",
            });
        }
        Ok(Perception::new(PerceptionNet::load(dir)?))
    }

    /// Advances every slot's belief by `batch`: a slot starting an episode forgets the last
    /// one, and a slot reads a frame on its episode's steps 0, `frame_skip`, `2 frame_skip`, ...
    /// (slots whose episode just ended read nothing).
    pub fn observe(&mut self, batch: &Batch) -> Result<()> {
        let n = batch.len();
        while self.slots.len() < n {
            self.slots.push(SlotBelief {
                state: self.net.initial_state(),
                steps: 0,
                estimate: vec![0; CELLS * CHANNELS],
                read: false,
            });
        }
        self.slots.truncate(n);
        let skip = self.net.config().frame_skip;
        let ego = batch.egocentric_bytes();
        if ego != IMAGE_BYTES {
            return Err(Error::Config(format!(
                "perception reads 64x64 egocentric renders ({IMAGE_BYTES} bytes), the batch has {ego}"
            )));
        }
        let mut due = Vec::new();
        for (i, s) in self.slots.iter_mut().enumerate() {
            if batch.is_first(i) {
                s.state.fill(0.0);
                s.steps = 0;
            }
            s.read = !batch.is_last(i) && s.steps.is_multiple_of(skip);
            if s.read {
                due.push(i);
            }
            s.steps += 1;
        }
        if due.is_empty() {
            return Ok(());
        }
        let mut images = Vec::with_capacity(due.len() * IMAGE_BYTES);
        let mut poses = Vec::with_capacity(due.len());
        for &i in &due {
            images.extend_from_slice(&batch.egocentric[i * ego..(i + 1) * ego]);
            poses.push(*batch.slot(i).pose);
        }
        let mut estimates = vec![0u8; due.len() * CELLS * CHANNELS];
        let mut states: Vec<Vec<f32>> = due
            .iter()
            .map(|&i| std::mem::take(&mut self.slots[i].state))
            .collect();
        let mut refs: Vec<&mut Vec<f32>> = states.iter_mut().collect();
        self.net.step(&images, &poses, &mut refs, &mut estimates)?;
        let per = CELLS * CHANNELS;
        for (k, (&i, state)) in due.iter().zip(states).enumerate() {
            let s = &mut self.slots[i];
            s.state = state;
            s.estimate.copy_from_slice(&estimates[k * per..(k + 1) * per]);
        }
        Ok(())
    }

    /// The network.
    pub fn net(&self) -> &PerceptionNet {
        &self.net
    }

    /// Whether the last [`Perception::observe`] read a frame of slot `slot`.
    pub fn read_frame(&self, slot: usize) -> bool {
        self.slots.get(slot).is_some_and(|s| s.read)
    }

    /// Slot `slot`'s current estimate of the abstract state (`levels`' encoding, 10x10), or
    /// `None` before a batch with that slot has been observed.
    pub fn estimate(&self, slot: usize) -> Option<&[u8]> {
        self.slots.get(slot).map(|s| s.estimate.as_slice())
    }
}
