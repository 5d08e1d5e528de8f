//! A seeded uniform-random policy, for rollouts, benches and soak runs.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Uniform actions in [-1, 1]^n, each held for `hold` control steps (1 = fresh every step).
pub struct RandomPolicy {
    rng: ChaCha8Rng,
    hold: u32,
    age: u32,
    last: Vec<f32>,
}

impl RandomPolicy {
    /// A policy for `action_dim` components, seeded, holding each action `hold` steps
    /// (at least 1).
    pub fn new(seed: u64, action_dim: usize, hold: u32) -> RandomPolicy {
        RandomPolicy {
            rng: ChaCha8Rng::seed_from_u64(seed),
            hold: hold.max(1),
            age: u32::MAX,
            last: vec![0.0; action_dim],
        }
    }

    /// The next action.
    pub fn act(&mut self) -> &[f32] {
        if self.age >= self.hold {
            for a in &mut self.last {
                *a = self.rng.random_range(-1.0..=1.0);
            }
            self.age = 0;
        }
        self.age += 1;
        &self.last
    }

    /// Fills `out` (any length) with fresh uniform values in [-1, 1] (no holding).
    pub fn fill(&mut self, out: &mut [f32]) {
        for a in out {
            *a = self.rng.random_range(-1.0..=1.0);
        }
    }
}
