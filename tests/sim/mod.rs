//! Integration tests of the `sim` crate: fidelity against the original's measured traces,
//! the environment contract, determinism, the batched env and a soak run (ignored).

mod common;
mod contract;
mod determinism;
mod fidelity;
mod soak;
mod vec_env;
