//! The one integration-test binary of mujoban-rs: one module per crate.

mod agent;
mod cli;
mod learn;
mod levels;
mod render;
mod sim;

/// A fresh (removed if left over) scratch folder for one test: unique per test binary run and
/// per `name`, which must be unique across the binary.
pub fn scratch(name: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("mujoban-test-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    dir
}
