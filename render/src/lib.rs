//! Headless wgpu renderer of [`mujoban_sim::Scene`]s: the egocentric and top-down views of
//! WORLD.md section 8, batched, on any adapter (lavapipe on a CPU-only machine, or a GPU).
//!
//! How the types connect: a [`Renderer`] (made once from a [`RendererConfig`]) owns a [`Gpu`]
//! device and renders a slice of [`View`]s (a scene and a camera each) in one submission into
//! a `[B, H, W, 3]` byte array. [`camera`] has the projection and culling maths,
//! [`appearance`] the colours and patterns of the 8 wall and 6 floor looks, and [`PixelEnv`] /
//! [`PixelVecEnv`] add pixel observations to `sim`'s environments: [`PixelVecEnv`] is a
//! `sim::BatchEnv` that writes the images into the image fields of `sim::Batch`, so the
//! instruction layer, training and evaluation run on it as on a plain `VecEnv`.
//!
//! This crate declares no world of its own: every shape, material, pose and camera comes with
//! the scene, which `sim` builds (`Env::scene` for live episodes, `mujoban_sim::level_scene`
//! for a level with the walker at a chosen pose). Errors are one [`Error`] enum; no adapter is
//! [`Error::NoAdapter`], whose message says how to install one.

pub mod appearance;
pub mod atlas;
pub mod camera;
pub mod config;
pub mod error;
pub mod gpu;
pub mod image;
pub mod instances;
pub mod mesh;
pub mod pipeline;
pub mod pixel_env;
pub mod renderer;

pub use config::RendererConfig;
pub use error::{Error, Result};
/// The glam of the scene description's vectors.
pub use glam;
pub use gpu::{AdapterSummary, Gpu};
pub use image::{Image, ImageDiff};
pub use pixel_env::{PixelConfig, PixelEnv, PixelVecEnv};
pub use renderer::{Renderer, View};
/// The wgpu this crate is built on (for [`Gpu::with_backends`] and adapter details).
pub use wgpu;
