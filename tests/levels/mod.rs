//! Integration tests of the `levels` crate.

mod boxoban;
mod generator;
mod properties;
mod solver;
