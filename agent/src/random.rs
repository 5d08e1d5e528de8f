//! A monolithic baseline: uniform random torques, each held for a few steps, per slot.

use crate::agent::Agent;
use crate::error::Result;
use mujoban_sim::instruction::Instructions;
use mujoban_sim::{Batch, RandomPolicy};

/// Uniform random actions in [-1, 1], slot `i` seeded from `(seed, i)`, each held `hold`
/// control steps.
pub struct RandomAgent {
    seed: u64,
    hold: u32,
    slots: Vec<RandomPolicy>,
}

impl RandomAgent {
    /// A random agent (`hold` at least 1).
    pub fn new(seed: u64, hold: u32) -> RandomAgent {
        RandomAgent {
            seed,
            hold,
            slots: Vec::new(),
        }
    }
}

impl Agent for RandomAgent {
    fn name(&self) -> &str {
        "random"
    }

    fn act(&mut self, batch: &Batch, _instructions: &mut Instructions, actions: &mut [f32]) -> Result<()> {
        let n = batch.len();
        let a = actions.len() / n.max(1);
        while self.slots.len() < n {
            let i = self.slots.len();
            self.slots.push(RandomPolicy::new(
                mujoban_sim::slot_seed(self.seed, i),
                a,
                self.hold,
            ));
        }
        for (policy, out) in self.slots.iter_mut().zip(actions.chunks_mut(a.max(1))) {
            out.copy_from_slice(policy.act());
        }
        Ok(())
    }
}
