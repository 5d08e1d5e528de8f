//! The peg Mujoban world in rapier3d and its environment API.
//!
//! How the types connect: an [`EnvConfig`] (validated once) names a walker, a level source and
//! physics parameters. [`Env::reset`] picks a 10x10 level from the seed and builds a fresh
//! [`World`] (ground, merged walls, grid pegs, boxes and a [`Walker`] in a rapier3d
//! `PhysicsWorld`); [`Env::step`] applies an action for one 0.05 s control step of physics
//! substeps and returns a [`TimeStep`] (dm_env semantics) with an [`Observation`].
//! [`VecEnv`] runs many [`Env`]s with rayon into struct-of-arrays [`VecBuffers`]. A world
//! describes itself to the renderer as a plain [`Scene`] (no rapier types): `sim` is the one
//! description of the world, its shapes, colours and cameras (`scene_builder.rs`, camera poses
//! in [`camera`]); [`level_scene()`] gives the scene of any level with the walker at a chosen
//! [`WalkerPose`] through the same code, for golden images, tests and tools.
//!
//! This is the only crate of the workspace that knows rapier.

pub mod camera;
pub mod config;
pub mod env;
pub mod error;
pub mod instruction;
pub mod level_scene;
pub mod level_source;
pub mod observation;
pub mod pads;
pub mod policy;
pub mod scene;
pub mod scene_builder;
pub mod vec_env;
pub mod walker;
pub mod world;

pub use camera::{egocentric_camera, top_down_camera};
pub use config::{
    CONTROL_DT, DEFAULT_PGS_ITERATIONS, DEFAULT_SOLVER_ITERATIONS, DEFAULT_SUBSTEP, EVAL_TIME_LIMIT,
    EnvConfig, LevelSource, PhysicsConfig, TRAIN_TIME_LIMIT, WalkerKind,
};
pub use env::{Env, StepInfo, StepType, TimeStep, next_episode_seed};
pub use error::{Error, Result};
pub use glam;
pub use level_scene::{WalkerPose, level_scene};
pub use observation::{ABSTRACT_LEN, Observation, PROPRIO_LEN};
pub use policy::RandomPolicy;
pub use scene::{Appearance, Camera, Geometry, Material, Scene, Shape};
pub use vec_env::{MAX_BOXES, VecBuffers, VecEnv, slot_seed};
pub use walker::{RollingBall, Walker, WalkerState};
pub use world::{Health, World};
