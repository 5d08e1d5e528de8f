//! The interface of every batched environment: [`VecEnv`](crate::VecEnv) (physics only) and,
//! in `render`, `PixelVecEnv` (physics plus images). Layers (the instruction layer) and
//! users (training, evaluation) are generic over it, so they run the same with or without
//! pixels.

use crate::batch::Batch;
use crate::env::Env;

/// `B` environments stepped together into one [`Batch`].
///
/// Semantics shared by every implementation:
/// - [`BatchEnv::reset`]`(seed)` seeds slot `i` with [`slot_seed`](crate::slot_seed)`(seed, i)`;
///   [`BatchEnv::reset_with_seeds`] gives each slot its own seed.
/// - After a slot returns `Last`, its next step ignores its action and starts the slot's
///   next episode, writing a `First` entry (auto-reset). That episode's seed is the one given
///   by [`BatchEnv::set_next_seed`] if any, else [`next_episode_seed`](crate::next_episode_seed)
///   of the previous one.
pub trait BatchEnv {
    /// The error of this environment (at least the simulator's).
    type Error: std::error::Error + From<crate::Error> + Send + Sync + 'static;

    /// Number of slots `B`.
    fn num_slots(&self) -> usize;

    /// Action components per slot.
    fn action_dim(&self) -> usize;

    /// Resets every slot, slot `i` with `slot_seed(seed, i)`.
    fn reset(&mut self, seed: u64) -> Result<&Batch, Self::Error>;

    /// Resets slot `i` with `seeds[i]` (`seeds.len()` must be `B`).
    fn reset_with_seeds(&mut self, seeds: &[u64]) -> Result<&Batch, Self::Error>;

    /// The seed of slot `slot`'s next auto-reset (for evaluation's fixed seed lists).
    fn set_next_seed(&mut self, slot: usize, seed: u64);

    /// Steps every slot; `actions` is `[B * action_dim]`, slot-major.
    fn step(&mut self, actions: &[f32]) -> Result<&Batch, Self::Error>;

    /// The outputs of the last call.
    fn batch(&self) -> &Batch;

    /// The slots' environments (levels, worlds, scenes).
    fn envs(&self) -> &[Env];
}
