//! In-memory replay: n-step transitions ([`TransitionReplay`], filled by an [`NStepAdder`]) and
//! fixed-length sequences with a burn-in prefix for recurrent policies ([`SequenceReplay`],
//! filled by a [`SequenceAdder`]). Both sample uniformly with their own seeded generator and
//! hold a [`RateLimiter`] on the ratio of sampled to inserted items (as Reverb's
//! `SampleToInsertRatio`), so that how often data is reused does not depend on how fast the
//! actors or the learner happen to run.
//!
//! Data is `f32` struct-of-arrays; a discrete action is stored as its index in one `f32`.
//! Capacities are in transitions (a sequence of length L counts L).

mod adder;
mod limiter;
mod sequence;
mod table;
mod transition;

pub use adder::{NStepAdder, SequenceAdder};
pub use limiter::{RateLimiter, RateLimiterConfig};
pub use sequence::{SequenceBatch, SequenceReplay, SequenceSpec};
pub use transition::{Transition, TransitionBatch, TransitionReplay, TransitionSpec};
