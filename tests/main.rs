//! The one integration-test binary of mujoban-rs: one module per crate.

mod agent;
mod cli;
mod learn;
mod levels;
mod render;
mod sim;
