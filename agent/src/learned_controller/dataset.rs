//! The aggregated dataset of the controller's training: per actor slot, a ring of the rows it
//! produced in order (so that fixed-length windows are contiguous in time), each row one
//! network step: the input image and features, the recurrent state before the step (as the
//! actor computed it), the teacher's action, the executed action, the completion label and,
//! for MPO fine-tuning, the critic's privileged inputs and the step's outcome (reward, and
//! whether the controller's episode ended or was cut there).
//!
//! Windows are sampled uniformly over every stored row that starts one, by a seeded
//! generator; the oldest rows of a slot are overwritten once its ring is full.

use super::inputs::{FEATURES, IMAGE_BYTES};
use super::net::ACTIONS;
use mujoban_learn::rng::SeededRng;
use rand::Rng;
use std::io::{self, Read, Write};

/// One network step of one slot.
#[derive(Clone, Debug, PartialEq)]
pub struct Row<'a> {
    /// The input image, `[32, 32, 3]` bytes.
    pub image: &'a [u8],
    /// The vector inputs, [`FEATURES`] values.
    pub features: &'a [f32],
    /// The recurrent state before the step (hidden then cell).
    pub state: &'a [f32],
    /// The teacher's action for this step.
    pub action: [f32; ACTIONS],
    /// Whether the action is a training target (0 on the step where an instruction is
    /// declared complete: no action is taken under it).
    pub act: bool,
    /// The privileged completion label of the step.
    pub label: bool,
    /// Weight of the completion loss on this step (1 + steps the predictor has missed).
    pub weight: f32,
    /// An instruction starts here (the state is zero).
    pub start: bool,
    /// The action executed on this step (the teacher's or the student's with its noise).
    pub executed: [f32; ACTIONS],
    /// The critic's privileged inputs (empty unless the dataset keeps them).
    pub critic: &'a [f32],
}

/// What followed a row's action, known only after the env step ([`Dataset::set_outcome`]).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Outcome {
    /// The controller's reward of the step.
    pub reward: f32,
    /// The controller's episode ended (the instruction completed or timed out, or the level
    /// was solved): the return is the reward alone.
    pub terminal: bool,
    /// The next step is not in the dataset (the episode or the segment was cut): no target.
    pub cut: bool,
}

#[derive(Clone, Debug, Default, PartialEq)]
struct Ring {
    images: Vec<u8>,
    features: Vec<f32>,
    states: Vec<f32>,
    actions: Vec<f32>,
    executed: Vec<f32>,
    critic: Vec<f32>,
    rewards: Vec<f32>,
    flags: Vec<u8>,
    weights: Vec<f32>,
    /// Next write position.
    head: usize,
    len: usize,
}

const ACT: u8 = 1;
const LABEL: u8 = 2;
const START: u8 = 4;
const TERMINAL: u8 = 8;
const CUT: u8 = 16;

/// A batch of windows, flattened `[N, T, ...]`.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Windows {
    /// `[N, T, 32, 32, 3]` bytes.
    pub images: Vec<u8>,
    /// `[N, T, FEATURES]`.
    pub features: Vec<f32>,
    /// `[N, 2 * hidden]`: the state before each window's first step.
    pub states: Vec<f32>,
    /// `[N, T, 2]`.
    pub actions: Vec<f32>,
    /// `[N, T]` 1 where the action is a target.
    pub act: Vec<f32>,
    /// `[N, T]` completion labels.
    pub labels: Vec<f32>,
    /// `[N, T]` completion loss weights.
    pub weights: Vec<f32>,
    /// `[N, T]` 1 where an instruction starts.
    pub starts: Vec<f32>,
    /// `[N, T, 2]` executed actions.
    pub executed: Vec<f32>,
    /// `[N, T, critic_len]` the critic's inputs.
    pub critic: Vec<f32>,
    /// `[N, T]` outcomes of each row's step.
    pub outcomes: Vec<Outcome>,
}

/// The dataset: `slots` rings of `capacity / slots` rows each.
#[derive(Clone, Debug, PartialEq)]
pub struct Dataset {
    rings: Vec<Ring>,
    per_slot: usize,
    state_len: usize,
    critic_len: usize,
    inserted: u64,
}

impl Dataset {
    /// An empty dataset for `slots` actors, `capacity` rows in all, states of `state_len`
    /// and critic inputs of `critic_len` values (0 where no critic learns).
    pub fn new(slots: usize, capacity: usize, state_len: usize, critic_len: usize) -> Dataset {
        let per_slot = (capacity / slots.max(1)).max(1);
        Dataset {
            rings: vec![Ring::default(); slots],
            per_slot,
            state_len,
            critic_len,
            inserted: 0,
        }
    }

    /// Rows stored.
    pub fn len(&self) -> usize {
        self.rings.iter().map(|r| r.len).sum()
    }

    /// Whether nothing is stored.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Rows ever inserted.
    pub fn inserted(&self) -> u64 {
        self.inserted
    }

    /// Appends `row` to slot `slot`'s ring.
    ///
    /// # Panics
    /// If the row's sizes are wrong or `slot` is out of range.
    pub fn push(&mut self, slot: usize, row: &Row) {
        assert_eq!(row.image.len(), IMAGE_BYTES);
        assert_eq!(row.features.len(), FEATURES);
        assert_eq!(row.state.len(), self.state_len);
        assert_eq!(row.critic.len(), self.critic_len);
        let cap = self.per_slot;
        let r = &mut self.rings[slot];
        let flags = (row.act as u8 * ACT) | (row.label as u8 * LABEL) | (row.start as u8 * START);
        if r.len < cap {
            r.images.extend_from_slice(row.image);
            r.features.extend_from_slice(row.features);
            r.states.extend_from_slice(row.state);
            r.actions.extend_from_slice(&row.action);
            r.executed.extend_from_slice(&row.executed);
            r.critic.extend_from_slice(row.critic);
            r.rewards.push(0.0);
            r.flags.push(flags);
            r.weights.push(row.weight);
            r.len += 1;
        } else {
            let i = r.head;
            r.images[i * IMAGE_BYTES..(i + 1) * IMAGE_BYTES].copy_from_slice(row.image);
            r.features[i * FEATURES..(i + 1) * FEATURES].copy_from_slice(row.features);
            let s = self.state_len;
            r.states[i * s..(i + 1) * s].copy_from_slice(row.state);
            r.actions[i * ACTIONS..(i + 1) * ACTIONS].copy_from_slice(&row.action);
            r.executed[i * ACTIONS..(i + 1) * ACTIONS].copy_from_slice(&row.executed);
            let k = self.critic_len;
            r.critic[i * k..(i + 1) * k].copy_from_slice(row.critic);
            r.rewards[i] = 0.0;
            r.flags[i] = flags;
            r.weights[i] = row.weight;
        }
        r.head = (r.head + 1) % cap;
        self.inserted += 1;
    }

    /// Records the outcome of the latest row of slot `slot` (pushed before the env step).
    ///
    /// # Panics
    /// If the slot has no row.
    pub fn set_outcome(&mut self, slot: usize, outcome: Outcome) {
        let r = &mut self.rings[slot];
        assert!(r.len > 0, "slot {slot} has no row");
        let i = (r.head + self.per_slot - 1) % self.per_slot;
        r.rewards[i] = outcome.reward;
        r.flags[i] &= !(TERMINAL | CUT);
        r.flags[i] |= (outcome.terminal as u8 * TERMINAL) | (outcome.cut as u8 * CUT);
    }

    /// Marks the latest row of every slot as cut unless its step was terminal (the episodes
    /// restart at a segment boundary, so no row follows it).
    pub fn cut_all(&mut self) {
        for r in &mut self.rings {
            if r.len > 0 {
                let i = (r.head + self.per_slot - 1) % self.per_slot;
                if r.flags[i] & TERMINAL == 0 {
                    r.flags[i] |= CUT;
                }
            }
        }
    }

    /// Windows of `t` rows that can start in slot `slot`'s ring.
    fn starts_in(&self, slot: usize, t: usize) -> usize {
        (self.rings[slot].len + 1).saturating_sub(t)
    }

    /// Windows of `t` rows that can be sampled.
    pub fn windows(&self, t: usize) -> usize {
        (0..self.rings.len()).map(|s| self.starts_in(s, t)).sum()
    }

    /// Samples `n` windows of `t` consecutive rows, uniformly over every possible start.
    ///
    /// # Panics
    /// If no window of `t` rows exists.
    pub fn sample(&self, rng: &mut SeededRng, n: usize, t: usize, out: &mut Windows) {
        let total = self.windows(t);
        assert!(total > 0, "no window of {t} rows yet");
        *out = Windows::default();
        for _ in 0..n {
            let mut k = rng.random_range(0..total);
            let mut slot = 0;
            while k >= self.starts_in(slot, t) {
                k -= self.starts_in(slot, t);
                slot += 1;
            }
            let r = &self.rings[slot];
            // Logical index 0 is the oldest row.
            let oldest = if r.len < self.per_slot { 0 } else { r.head };
            let physical = |j: usize| (oldest + j) % self.per_slot;
            let s = self.state_len;
            let first = physical(k);
            out.states
                .extend_from_slice(&r.states[first * s..(first + 1) * s]);
            for j in k..k + t {
                let i = physical(j);
                out.images
                    .extend_from_slice(&r.images[i * IMAGE_BYTES..(i + 1) * IMAGE_BYTES]);
                out.features
                    .extend_from_slice(&r.features[i * FEATURES..(i + 1) * FEATURES]);
                out.actions
                    .extend_from_slice(&r.actions[i * ACTIONS..(i + 1) * ACTIONS]);
                out.executed
                    .extend_from_slice(&r.executed[i * ACTIONS..(i + 1) * ACTIONS]);
                let k = self.critic_len;
                out.critic.extend_from_slice(&r.critic[i * k..(i + 1) * k]);
                let f = r.flags[i];
                out.outcomes.push(Outcome {
                    reward: r.rewards[i],
                    terminal: f & TERMINAL != 0,
                    cut: f & CUT != 0,
                });
                out.act.push((f & ACT != 0) as u8 as f32);
                out.labels.push((f & LABEL != 0) as u8 as f32);
                out.starts.push((f & START != 0) as u8 as f32);
                out.weights.push(r.weights[i]);
            }
        }
    }

    /// Writes the dataset (little-endian, versioned).
    pub fn save(&self, w: &mut impl Write) -> io::Result<()> {
        w.write_all(b"MJCD2")?;
        for v in [self.rings.len(), self.per_slot, self.state_len, self.critic_len] {
            w.write_all(&(v as u64).to_le_bytes())?;
        }
        w.write_all(&self.inserted.to_le_bytes())?;
        for r in &self.rings {
            w.write_all(&(r.head as u64).to_le_bytes())?;
            w.write_all(&(r.len as u64).to_le_bytes())?;
            w.write_all(&r.images)?;
            w.write_all(&r.flags)?;
            for v in [
                &r.features,
                &r.states,
                &r.actions,
                &r.weights,
                &r.executed,
                &r.critic,
                &r.rewards,
            ] {
                for x in v.iter() {
                    w.write_all(&x.to_le_bytes())?;
                }
            }
        }
        Ok(())
    }

    /// Reads a dataset written by [`Dataset::save`].
    pub fn load(r: &mut impl Read) -> io::Result<Dataset> {
        let mut magic = [0u8; 5];
        r.read_exact(&mut magic)?;
        if &magic != b"MJCD2" {
            return Err(io::Error::new(
                io::ErrorKind::InvalidData,
                "not a controller dataset",
            ));
        }
        let u64s = |n: usize, r: &mut dyn Read| -> io::Result<Vec<u64>> {
            (0..n)
                .map(|_| {
                    let mut b = [0u8; 8];
                    r.read_exact(&mut b)?;
                    Ok(u64::from_le_bytes(b))
                })
                .collect()
        };
        let h = u64s(5, r)?;
        let (slots, per_slot, state_len, critic_len, inserted) =
            (h[0] as usize, h[1] as usize, h[2] as usize, h[3] as usize, h[4]);
        let floats = |n: usize, r: &mut dyn Read| -> io::Result<Vec<f32>> {
            let mut bytes = vec![0u8; n * 4];
            r.read_exact(&mut bytes)?;
            Ok(bytes
                .chunks_exact(4)
                .map(|b| f32::from_le_bytes([b[0], b[1], b[2], b[3]]))
                .collect())
        };
        let mut rings = Vec::with_capacity(slots);
        for _ in 0..slots {
            let hl = u64s(2, r)?;
            let (head, len) = (hl[0] as usize, hl[1] as usize);
            if len > per_slot || head >= per_slot.max(1) {
                return Err(io::Error::new(io::ErrorKind::InvalidData, "ring out of range"));
            }
            let mut images = vec![0u8; len * IMAGE_BYTES];
            r.read_exact(&mut images)?;
            let mut flags = vec![0u8; len];
            r.read_exact(&mut flags)?;
            rings.push(Ring {
                images,
                flags,
                features: floats(len * FEATURES, r)?,
                states: floats(len * state_len, r)?,
                actions: floats(len * ACTIONS, r)?,
                weights: floats(len, r)?,
                executed: floats(len * ACTIONS, r)?,
                critic: floats(len * critic_len, r)?,
                rewards: floats(len, r)?,
                head,
                len,
            });
        }
        Ok(Dataset {
            rings,
            per_slot,
            state_len,
            critic_len,
            inserted,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row(v: u8, image: &mut Vec<u8>, features: &mut Vec<f32>, state: &mut Vec<f32>) -> Row<'static> {
        let critic: &'static [f32] = vec![v as f32 + 0.5; 3].leak();
        *image = vec![v; IMAGE_BYTES];
        *features = vec![v as f32; FEATURES];
        *state = vec![v as f32; 4];
        let (i, f, s) = (
            image.clone().leak(),
            features.clone().leak(),
            state.clone().leak(),
        );
        Row {
            image: i,
            features: f,
            state: s,
            action: [v as f32, -(v as f32)],
            act: v.is_multiple_of(2),
            label: v.is_multiple_of(3),
            weight: 1.0 + v as f32,
            start: v.is_multiple_of(4),
            executed: [0.5 * v as f32, 1.0],
            critic,
        }
    }

    #[test]
    fn windows_are_contiguous_in_a_slot_and_the_ring_overwrites_the_oldest() {
        let mut d = Dataset::new(2, 10, 4, 3);
        let (mut i, mut f, mut s) = (Vec::new(), Vec::new(), Vec::new());
        for v in 0..8u8 {
            d.push(0, &row(v, &mut i, &mut f, &mut s));
            d.set_outcome(
                0,
                Outcome {
                    reward: -(v as f32),
                    terminal: v == 5,
                    cut: false,
                },
            );
        }
        d.push(1, &row(100, &mut i, &mut f, &mut s));
        // Slot 0 keeps its last 5 rows (3..8); slot 1 has one row, too short for a window of 2.
        assert_eq!(d.len(), 6);
        assert_eq!(d.inserted(), 9);
        assert_eq!(d.windows(2), 4);
        let mut rng = SeededRng::new(3);
        let mut w = Windows::default();
        for _ in 0..20 {
            d.sample(&mut rng, 1, 2, &mut w);
            let first = w.features[0];
            assert!((3.0..=6.0).contains(&first), "window starts at {first}");
            assert_eq!(w.features[FEATURES], first + 1.0, "consecutive rows");
            assert_eq!(w.states, vec![first; 4], "state before the first row");
            assert_eq!(w.actions[..2], [first, -first]);
            assert_eq!(w.act[0], (first as u8).is_multiple_of(2) as u8 as f32);
            assert_eq!(w.starts[1], (first as u8 + 1).is_multiple_of(4) as u8 as f32);
            assert_eq!(w.executed[..2], [0.5 * first, 1.0]);
            assert_eq!(w.critic[..3], [first + 0.5; 3]);
            assert_eq!(w.outcomes[0].reward, -first);
            assert_eq!(w.outcomes[0].terminal, first == 5.0);
            assert!(!w.outcomes[0].cut);
        }
        // The segment cut marks slot 0's last row (7, not terminal); a terminal row stays.
        d.cut_all();
        d.sample(&mut SeededRng::new(1), 40, 2, &mut w);
        let cut: Vec<bool> = w.outcomes.chunks(2).map(|o| o[1].cut).collect();
        let last: Vec<bool> = w
            .features
            .chunks(FEATURES)
            .skip(1)
            .step_by(2)
            .map(|f| f[0] == 7.0)
            .collect();
        assert_eq!(cut, last, "exactly the last row is cut");
        assert!(cut.contains(&true));
        let mut bytes = Vec::new();
        d.save(&mut bytes).unwrap();
        assert_eq!(Dataset::load(&mut bytes.as_slice()).unwrap(), d);
    }
}
