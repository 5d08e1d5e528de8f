//! Training: MPO learners for continuous ([`ContinuousLearner`]) and discrete
//! ([`DiscreteLearner`]) actions, the policies actors act with, and the actor-learner loop
//! ([`Trainer`]) over any [`VecTask`](crate::env::VecTask).
//!
//! The parts, as in Acme: the **actor** steps the env batch with a policy snapshot (on the
//! plain device, no autodiff) and writes n-step transitions to the **replay** through an
//! [`NStepAdder`](crate::replay::NStepAdder); the **learner** samples batches and takes MPO
//! steps; parameters flow learner -> actor every `actor_update_period` learner steps; the
//! replay's rate limiter decides which side moves next. [`Trainer::run`] is the deterministic
//! single-threaded schedule of that split (same seed, same results, bit for bit, across a
//! checkpoint and resume); a threaded schedule can drive the same parts, with actors on
//! their own threads blocking on the limiter.

mod config;
mod continuous;
mod discrete;
mod discrete_net;
mod eval;
pub(crate) mod nets;
mod trainer;

pub use config::{LearnerConfig, TrainConfig};
pub use continuous::{ContinuousLearner, GaussianSnapshot};
pub use discrete::{CategoricalSnapshot, DiscreteLearner};
pub use discrete_net::{DiscreteNet, DiscreteNetConfig, FlatDrc};
pub use eval::{EvalResult, evaluate};
pub use nets::{Critic, GaussianPolicy, Touch, seeded_init};
pub use trainer::{Counters, Trainer};

use crate::error::Result;
use crate::replay::TransitionBatch;
use crate::rng::SeededRng;
use crate::run::{CheckpointReader, CheckpointWriter, Metric};

/// A policy snapshot that actors act with.
pub trait Policy: Clone {
    /// Writes one action row per observation row: `obs` is `[B, obs_dim]`, `actions`
    /// `[B, action width]`. `explore` samples from the policy; otherwise it acts greedily
    /// (the mean, or the most likely action).
    fn act(&self, obs: &[f32], batch: usize, explore: bool, rng: &mut SeededRng, actions: &mut [f32]);

    /// Saves the snapshot into a checkpoint as `name`.
    fn save(&self, w: &CheckpointWriter, name: &str) -> Result<()>;

    /// Loads a snapshot saved by [`Policy::save`] into this one (same architecture).
    fn load(self, r: &CheckpointReader, name: &str) -> Result<Self>;
}

/// A learner: networks, optimisers and duals, stepped on replayed batches.
pub trait Learner: Clone + Send {
    /// The policy actors act with.
    type Policy: Policy + Send;

    /// One learning step on a batch; returns the figures to log.
    fn step(&mut self, batch: &TransitionBatch) -> Result<Vec<(Metric, f64)>>;

    /// A snapshot of the current policy for the actors.
    fn snapshot(&self) -> Self::Policy;

    /// Learner steps taken.
    fn steps(&self) -> u64;

    /// Batch size the learner samples.
    fn batch_size(&self) -> usize;

    /// Saves networks, target networks, optimiser states, duals and the sampling generator.
    fn save(&self, w: &CheckpointWriter) -> Result<()>;

    /// Restores what [`Learner::save`] wrote.
    fn load(&mut self, r: &CheckpointReader) -> Result<()>;
}
