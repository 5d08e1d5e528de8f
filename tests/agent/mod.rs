//! Integration tests of the instruction layer, the scripted controller, the classical agent and
//! the evaluation harness.

mod classical;
mod instructions;
mod rules;
