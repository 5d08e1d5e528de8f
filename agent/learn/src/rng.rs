//! The seeded generator of every random choice in training (replay sampling, action noise,
//! the learner's action samples), whose exact position is part of a checkpoint.

use rand::{Rng, RngCore, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

/// A seeded ChaCha8 generator that can be saved and restored exactly: its seed plus the
/// position in its stream.
#[derive(Clone, Debug)]
pub struct SeededRng {
    seed: u64,
    rng: ChaCha8Rng,
}

/// Delegates to the ChaCha8 stream, so the generator serves any `rand::Rng` consumer (the
/// networks' seeded sampling) and its position stays exact.
impl RngCore for SeededRng {
    fn next_u32(&mut self) -> u32 {
        self.rng.next_u32()
    }

    fn next_u64(&mut self) -> u64 {
        self.rng.next_u64()
    }

    fn fill_bytes(&mut self, dst: &mut [u8]) {
        self.rng.fill_bytes(dst)
    }
}

/// The saved position of a [`SeededRng`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct RngState {
    /// The seed it started from.
    pub seed: u64,
    /// 32-bit words consumed since then.
    pub word_pos: u128,
}

impl SeededRng {
    /// A generator at the start of `seed`'s stream.
    pub fn new(seed: u64) -> SeededRng {
        SeededRng {
            seed,
            rng: ChaCha8Rng::seed_from_u64(seed),
        }
    }

    /// A uniform index below `n` (`n > 0`).
    pub fn below(&mut self, n: usize) -> usize {
        self.rng.random_range(0..n)
    }

    /// Where the generator stands.
    pub fn state(&self) -> RngState {
        RngState {
            seed: self.seed,
            word_pos: self.rng.get_word_pos(),
        }
    }

    /// The generator at a saved position.
    pub fn from_state(state: RngState) -> SeededRng {
        let mut rng = ChaCha8Rng::seed_from_u64(state.seed);
        rng.set_word_pos(state.word_pos);
        SeededRng {
            seed: state.seed,
            rng,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn restored_generator_continues_the_stream() {
        let mut a = SeededRng::new(7);
        for _ in 0..13 {
            a.below(1000);
        }
        let mut b = SeededRng::from_state(a.state());
        let xs: Vec<usize> = (0..50).map(|_| a.below(1 << 20)).collect();
        let ys: Vec<usize> = (0..50).map(|_| b.below(1 << 20)).collect();
        assert_eq!(xs, ys);
    }
}
