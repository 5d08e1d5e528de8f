//! The aggregated DAgger dataset: abstract states with the teacher's target distribution and
//! its deadlock bits ([`Deadlocks`]), in a ring of fixed capacity (the oldest are overwritten), sampled uniformly by a seeded
//! generator. States are stored as bits (a `10x10x4` 0/1 state takes 50 bytes), so a million
//! of them fit in 55 MB and a checkpoint holds the whole dataset.

use super::teacher::Deadlocks;
use crate::error::{Error, Result};
use crate::rng::SeededRng;
use mujoban_levels::Action;
use std::io::{Read, Write};

/// Version 2 added the deadlock bits; version 1 files are refused (they lack them).
const MAGIC: &[u8; 8] = b"MJBDAGR2";

/// States (as 0/1 bytes of `state_len` values), targets over `Action::ALL` and deadlock bits.
#[derive(Clone, Debug, PartialEq)]
pub struct Dataset {
    state_len: usize,
    capacity: usize,
    bits: Vec<u8>,
    targets: Vec<[f32; Action::COUNT]>,
    deadlocks: Vec<Deadlocks>,
    next: usize,
    inserted: u64,
}

impl Dataset {
    /// An empty dataset of states of `state_len` 0/1 values, holding at most `capacity`.
    pub fn new(state_len: usize, capacity: usize) -> Result<Dataset> {
        if state_len == 0 || capacity == 0 {
            return Err(Error::Config {
                field: "dataset",
                value: format!("state_len {state_len}, capacity {capacity}"),
                reason: "must be positive",
            });
        }
        Ok(Dataset {
            state_len,
            capacity,
            bits: Vec::new(),
            targets: Vec::new(),
            deadlocks: Vec::new(),
            next: 0,
            inserted: 0,
        })
    }

    fn row_bytes(&self) -> usize {
        self.state_len.div_ceil(8)
    }

    /// How many examples it holds.
    pub fn len(&self) -> usize {
        self.targets.len()
    }

    /// Whether it holds none.
    pub fn is_empty(&self) -> bool {
        self.targets.is_empty()
    }

    /// Examples inserted since creation (evicted ones included).
    pub fn inserted(&self) -> u64 {
        self.inserted
    }

    /// Adds one example, overwriting the oldest when full. `state` must be `state_len` bytes
    /// (any non-zero byte is a 1).
    pub fn push(&mut self, state: &[u8], target: [f32; Action::COUNT], deadlocks: Deadlocks) -> Result<()> {
        if state.len() != self.state_len {
            return Err(Error::Shape {
                what: "dataset state",
                expected: format!("{} values", self.state_len),
                actual: format!("{} values", state.len()),
            });
        }
        let rb = self.row_bytes();
        let mut row = vec![0u8; rb];
        for (i, &v) in state.iter().enumerate() {
            if v != 0 {
                row[i / 8] |= 1 << (i % 8);
            }
        }
        if self.targets.len() < self.capacity {
            self.bits.extend_from_slice(&row);
            self.targets.push(target);
            self.deadlocks.push(deadlocks);
        } else {
            self.bits[self.next * rb..(self.next + 1) * rb].copy_from_slice(&row);
            self.targets[self.next] = target;
            self.deadlocks[self.next] = deadlocks;
        }
        self.next = (self.next + 1) % self.capacity;
        self.inserted += 1;
        Ok(())
    }

    /// Appends `n` uniformly drawn examples: their states as 0/1 bytes to `states`, their
    /// targets to `targets` (flattened, `Action::COUNT` per example) and their deadlock bits
    /// to `deadlocks`.
    pub fn sample(
        &self,
        rng: &mut SeededRng,
        n: usize,
        states: &mut Vec<u8>,
        targets: &mut Vec<f32>,
        deadlocks: &mut Vec<Deadlocks>,
    ) {
        let rb = self.row_bytes();
        for _ in 0..n {
            let k = rng.below(self.len());
            let row = &self.bits[k * rb..(k + 1) * rb];
            states.extend((0..self.state_len).map(|i| (row[i / 8] >> (i % 8)) & 1));
            targets.extend_from_slice(&self.targets[k]);
            deadlocks.push(self.deadlocks[k]);
        }
    }

    /// Writes the dataset (a small header, the bits, the targets, the deadlock bits) to `w`.
    pub fn save(&self, w: &mut impl Write) -> std::io::Result<()> {
        w.write_all(MAGIC)?;
        for v in [
            self.state_len as u64,
            self.capacity as u64,
            self.len() as u64,
            self.next as u64,
            self.inserted,
        ] {
            w.write_all(&v.to_le_bytes())?;
        }
        w.write_all(&self.bits)?;
        for t in &self.targets {
            for v in t {
                w.write_all(&v.to_le_bytes())?;
            }
        }
        for d in &self.deadlocks {
            w.write_all(&[d.known, d.dead])?;
        }
        Ok(())
    }

    /// Reads a dataset written by [`Dataset::save`].
    pub fn load(r: &mut impl Read) -> Result<Dataset> {
        let bad = |reason: String| Error::Checkpoint {
            what: "dagger dataset".into(),
            reason,
        };
        let mut magic = [0u8; 8];
        r.read_exact(&mut magic).map_err(|e| bad(e.to_string()))?;
        if &magic == b"MJBDAGR1" {
            return Err(bad(
                "written by an older version without deadlock bits; start the run again".into(),
            ));
        }
        if &magic != MAGIC {
            return Err(bad("not a dataset file".into()));
        }
        let mut word = || -> Result<u64> {
            let mut b = [0u8; 8];
            r.read_exact(&mut b).map_err(|e| bad(e.to_string()))?;
            Ok(u64::from_le_bytes(b))
        };
        let (state_len, capacity, len, next, inserted) = (
            word()? as usize,
            word()? as usize,
            word()? as usize,
            word()? as usize,
            word()?,
        );
        let mut d = Dataset::new(state_len, capacity)?;
        if len > capacity || next >= capacity {
            return Err(bad(format!("{len} examples, next {next}, capacity {capacity}")));
        }
        d.bits = vec![0; len * d.row_bytes()];
        r.read_exact(&mut d.bits).map_err(|e| bad(e.to_string()))?;
        let mut raw = vec![0u8; len * Action::COUNT * 4];
        r.read_exact(&mut raw).map_err(|e| bad(e.to_string()))?;
        d.targets = raw
            .chunks_exact(Action::COUNT * 4)
            .map(|c| std::array::from_fn(|a| f32::from_le_bytes(c[a * 4..a * 4 + 4].try_into().unwrap())))
            .collect();
        let mut raw = vec![0u8; len * 2];
        r.read_exact(&mut raw).map_err(|e| bad(e.to_string()))?;
        d.deadlocks = raw
            .chunks_exact(2)
            .map(|c| Deadlocks {
                known: c[0],
                dead: c[1],
            })
            .collect();
        d.next = next;
        d.inserted = inserted;
        Ok(d)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn one_hot(a: usize) -> [f32; Action::COUNT] {
        std::array::from_fn(|i| (i == a) as u8 as f32)
    }

    #[test]
    fn samples_return_what_was_pushed_and_the_ring_evicts_the_oldest() {
        let mut d = Dataset::new(11, 2).unwrap();
        let s: Vec<Vec<u8>> = (0..3u8).map(|k| (0..11).map(|i| (i + k) % 2).collect()).collect();
        for (k, state) in s.iter().enumerate() {
            d.push(
                state,
                one_hot(k),
                Deadlocks {
                    known: 31,
                    dead: k as u8,
                },
            )
            .unwrap();
        }
        assert_eq!((d.len(), d.inserted()), (2, 3));
        let mut rng = SeededRng::new(3);
        let (mut states, mut targets, mut deadlocks) = (Vec::new(), Vec::new(), Vec::new());
        d.sample(&mut rng, 64, &mut states, &mut targets, &mut deadlocks);
        assert_eq!(deadlocks.len(), 64);
        for ((state, target), dead) in states
            .chunks(11)
            .zip(targets.chunks(Action::COUNT))
            .zip(&deadlocks)
        {
            let k = target.iter().position(|&v| v == 1.0).unwrap();
            assert!(k == 1 || k == 2, "example 0 was evicted, got {k}");
            assert_eq!(state, &s[k][..]);
            assert_eq!(dead.dead, k as u8, "the deadlock bits travel with their example");
        }
        assert!(
            d.push(&[0; 10], one_hot(0), Deadlocks::default()).is_err(),
            "wrong length"
        );
    }

    #[test]
    fn save_and_load_round_trip() {
        let mut d = Dataset::new(400, 5).unwrap();
        for k in 0..7 {
            let state: Vec<u8> = (0..400).map(|i| ((i * 7 + k) % 3 == 0) as u8).collect();
            let dead = Deadlocks {
                known: 0b11111,
                dead: k as u8,
            };
            d.push(&state, [0.2 * k as f32, 0.0, 0.5, 0.25, 0.05], dead)
                .unwrap();
        }
        let mut bytes = Vec::new();
        d.save(&mut bytes).unwrap();
        assert_eq!(Dataset::load(&mut bytes.as_slice()).unwrap(), d);
        assert!(Dataset::load(&mut &bytes[..20]).is_err(), "truncated");
    }
}
