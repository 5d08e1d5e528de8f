//! The one integration-test binary of mujoban-rs: one module per crate.

mod levels;
mod render;
mod sim;
