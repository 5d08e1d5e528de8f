//! The one integration-test binary of mujoban-rs: one module per crate.

mod agent;
mod levels;
mod render;
mod sim;
