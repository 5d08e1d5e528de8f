//! Integration tests of the instruction layer, the scripted controller, the classical agent, the
//! learned planner in the world and its stage 2 through the learned controller, learned
//! perception and the evaluation harness.

mod classical;
mod instructions;
mod learned_controller;
mod learned_planner;
mod perception;
mod planner_stage2;
mod rules;
