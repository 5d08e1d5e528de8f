//! Integration tests of the instruction layer, the scripted controller, the classical agent, the
//! learned planner in the world, learned perception and the evaluation harness.

mod classical;
mod instructions;
mod learned_controller;
mod learned_planner;
mod perception;
mod rules;
