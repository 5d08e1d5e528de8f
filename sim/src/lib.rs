//! The peg Mujoban world in rapier3d and its environment API.
//!
//! How the types connect:
//! - [`EnvConfig`] (validated once) names a walker, a [`LevelSource`], a [`TimeLimit`] and
//!   [`PhysicsConfig`]. [`Env::reset`] picks a 10x10 level from the seed and builds a fresh
//!   [`World`] (ground, merged walls, grid pegs, boxes and a [`Walker`] in a rapier3d
//!   `PhysicsWorld`); [`Env::step`] applies an action for one 0.05 s control step of physics
//!   substeps and returns a [`TimeStep`] (dm_env semantics) with an [`Observation`].
//! - Batching: [`VecEnv`] runs many [`Env`]s with rayon and writes one [`Batch`] (the
//!   batched observation, struct of arrays: pose, proprioception, abstract state, box poses,
//!   step types; images when a pixel layer fills them). Every batched environment implements
//!   [`BatchEnv`] (`render::PixelVecEnv` too), and [`Batch::slot`] borrows one slot as an
//!   [`ObsView`], which goals, controllers and planners read.
//! - The instruction layer ([`instruction`]): [`instruction::InstructionEnv`] wraps any
//!   [`BatchEnv`] with the per-slot [`instruction::Instructions`] state machine (goals,
//!   completion labels, the controller's reward, timeouts, abstract transitions for the
//!   planner's replay).
//! - Pixels: a world describes itself to the renderer as a plain [`Scene`] (shapes, poses,
//!   materials, cameras; no rapier types): `sim` is the one description of the world, its
//!   shapes, colours and cameras ([`scene_builder`], camera poses in [`camera`]);
//!   [`level_scene()`] gives the scene of any level with the walker at a chosen
//!   [`WalkerPose`] through the same code, for golden images, tests and tools.
//! - Shared definitions come from `levels`: the action order ([`instruction::Instruction`] is
//!   `levels::Action`) and the abstract-state encoding (`levels::encoding`).
//!
//! This is the only crate of the workspace that knows rapier.

pub mod batch;
pub mod batch_env;
pub mod camera;
pub mod config;
pub mod env;
pub mod error;
pub mod fidelity;
pub mod instruction;
pub mod level_scene;
pub mod level_source;
pub mod observation;
pub mod pads;
pub mod policy;
pub mod scene;
pub mod scene_builder;
pub mod time_limit;
pub mod trace;
pub mod vec_env;
pub mod walker;
pub mod world;

pub use batch::{Batch, MAX_BOXES};
pub use batch_env::BatchEnv;
pub use camera::{egocentric_camera, top_down_camera};
pub use config::{
    CONTROL_DT, DEFAULT_PGS_ITERATIONS, DEFAULT_SOLVER_ITERATIONS, DEFAULT_STABILIZATION_ITERATIONS,
    DEFAULT_SUBSTEP, EnvConfig, LevelSource, PhysicsConfig, WalkerKind,
};
pub use env::{Env, StepInfo, StepType, TimeStep, next_episode_seed};
pub use error::{Error, Result};
pub use fidelity::{Check, Summary, Tolerances, TraceReport};
pub use glam;
pub use level_scene::{WalkerPose, level_scene};
pub use mujoban_levels::encoding::ABSTRACT_LEN;
pub use observation::{ObsView, Observation, PROPRIO_LEN};
pub use policy::RandomPolicy;
pub use scene::{Appearance, Camera, Geometry, Material, Scene, Shape};
pub use time_limit::TimeLimit;
pub use trace::{Replay, Trace, TraceFile};
pub use vec_env::{VecEnv, slot_seed};
pub use walker::{RollingBall, Walker, WalkerState};
pub use world::{Health, World};
