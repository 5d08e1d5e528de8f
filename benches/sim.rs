//! Benchmarks of the `sim` crate (placeholder until its issue lands).
fn main() {}
