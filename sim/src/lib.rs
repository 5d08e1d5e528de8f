//! The peg Mujoban world in rapier3d and its environment API.
//!
//! How the types connect: an [`EnvConfig`] (validated once) names a walker, a level source and
//! physics parameters. [`Env::reset`] picks a 10x10 level from the seed and builds a fresh
//! [`World`] (ground, merged walls, grid pegs, boxes and a [`Walker`] in a rapier3d
//! `PhysicsWorld`); [`Env::step`] applies an action for one 0.05 s control step of physics
//! substeps and returns a [`TimeStep`] (dm_env semantics) with an [`Observation`].
//! [`VecEnv`] runs many [`Env`]s with rayon into struct-of-arrays [`VecBuffers`]. A world
//! describes itself to the renderer as a plain [`Scene`] (no rapier types).
//!
//! This is the only crate of the workspace that knows rapier.

pub mod config;
pub mod env;
pub mod error;
pub mod fidelity;
pub mod instruction;
pub mod level_source;
pub mod observation;
pub mod pads;
pub mod policy;
pub mod scene;
pub mod scene_builder;
pub mod trace;
pub mod vec_env;
pub mod walker;
pub mod world;

pub use config::{
    CONTROL_DT, DEFAULT_PGS_ITERATIONS, DEFAULT_SOLVER_ITERATIONS, DEFAULT_STABILIZATION_ITERATIONS,
    DEFAULT_SUBSTEP, EVAL_TIME_LIMIT, EnvConfig, LevelSource, PhysicsConfig, TRAIN_TIME_LIMIT, WalkerKind,
};
pub use env::{Env, StepInfo, StepType, TimeStep, next_episode_seed};
pub use error::{Error, Result};
pub use fidelity::{Check, Summary, Tolerances, TraceReport};
pub use glam;
pub use observation::{ABSTRACT_LEN, Observation, PROPRIO_LEN};
pub use policy::RandomPolicy;
pub use scene::{Appearance, Camera, Geometry, Material, Scene, Shape};
pub use scene_builder::top_down_camera;
pub use trace::{Replay, Trace, TraceFile};
pub use vec_env::{MAX_BOXES, VecBuffers, VecEnv, slot_seed};
pub use walker::{RollingBall, Walker, WalkerState};
pub use world::{Health, World};
