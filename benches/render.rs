//! Benchmarks of the `render` crate (placeholder until its issue lands).
fn main() {}
