//! The peg Mujoban world in rapier3d and its environment API (work in progress: the scene
//! description is in place; the physics world, walker, environment and `VecEnv` follow in the
//! `sim` issue).

pub mod scene;

pub use scene::{Appearance, Camera, Geometry, Material, Scene, Shape};
