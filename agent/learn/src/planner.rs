//! The learned planner (issue 12): a DRC on the abstract state choosing the next instruction.
//!
//! - [`teacher`]: the solver's labels (best moves, or "unsolvable").
//! - [`dataset`]: the aggregated DAgger dataset.
//! - [`dagger`]: stage 1 of the `cpu` recipe, behaviour cloning from the solver with DAgger.
//! - [`dead_counts`]: the counts behind the dead head's recall and precision.
//! - [`mpo`]: the abstract env of the MPO stage (from scratch, or fine-tuning the clone).
//! - [`net`]: the trained network as a model folder, acting greedily.
//! - [`play`]: greedy play in the abstract game, one attempt per level.
//! - [`symmetry`]: the grid's eight symmetries, for augmenting the DAgger samples.

pub mod dagger;
pub mod dataset;
pub mod dead_counts;
pub mod mpo;
pub mod net;
pub mod play;
pub mod symmetry;
pub mod teacher;
pub mod visits;

pub use dagger::{DaggerConfig, DaggerCounters, DaggerTrainer, GreedyEval, evaluate_greedy};
pub use dead_counts::DeadCounts;
pub use mpo::PlannerMpoConfig;
pub use net::{Greedy, PlannerNet};
pub use play::{DeadAudit, PlayResult, WeighedPush, audit_dead, play_greedy};
pub use teacher::{Deadlocks, Label, Teacher};
pub use visits::Visits;
