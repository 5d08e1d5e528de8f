//! Pixel observations as a layer over `sim`'s environments: [`PixelEnv`] wraps an [`Env`] and
//! [`PixelVecEnv`] a [`VecEnv`], rendering the egocentric image (and optionally the top-down
//! one) of every slot after each reset and step, all slots in one batch through one renderer,
//! into the image fields of `sim`'s [`Batch`]. [`PixelVecEnv`] is a [`BatchEnv`], so the
//! instruction layer, training and evaluation run on it as on a plain [`VecEnv`].
//!
//! The abstract `pixel_layer` and every other observation stay in `sim`; this layer only adds
//! images, so an agent that needs no pixels pays nothing for them.

use mujoban_sim::{Batch, BatchEnv, Env, Scene, TimeStep, VecEnv};

use crate::config::RendererConfig;
use crate::error::{Error, Result};
use crate::renderer::Renderer;

/// Which images the pixel layer renders, and how.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct PixelConfig {
    /// The egocentric camera's renderer; default 64x64 (WORLD.md section 8).
    pub egocentric: RendererConfig,
    /// The top-down camera's renderer, or `None` (the default) for no top-down image; the
    /// original's task renders it at 128x128.
    pub top_down: Option<RendererConfig>,
}

impl PixelConfig {
    /// The default egocentric camera plus a top-down image of `size` x `size` pixels.
    pub fn with_top_down(size: u32) -> Self {
        PixelConfig {
            top_down: Some(RendererConfig::with_size(size, size)),
            ..PixelConfig::default()
        }
    }
}

/// The renderers and image buffers of a pixel layer of `slots` environments.
struct Pixels {
    ego: Renderer,
    top: Option<Renderer>,
    ego_pixels: Vec<u8>,
    top_pixels: Vec<u8>,
}

impl Pixels {
    fn new(config: &PixelConfig, slots: usize) -> Result<Pixels> {
        let ego = Renderer::new(RendererConfig {
            batch_capacity: slots,
            ..config.egocentric.clone()
        })?;
        let top = match &config.top_down {
            Some(c) => Some(ego.sibling(RendererConfig {
                batch_capacity: slots,
                ..c.clone()
            })?),
            None => None,
        };
        let ego_pixels = vec![0; slots * ego.image_bytes()];
        let top_pixels = vec![0; slots * top.as_ref().map_or(0, Renderer::image_bytes)];
        Ok(Pixels {
            ego,
            top,
            ego_pixels,
            top_pixels,
        })
    }

    fn render(&mut self, scenes: &[Scene]) -> Result<()> {
        self.ego.render_egocentric_into(scenes, &mut self.ego_pixels)?;
        if let Some(top) = &mut self.top {
            top.render_top_down_into(scenes, &mut self.top_pixels)?;
        }
        Ok(())
    }
}

/// One environment with pixel observations.
pub struct PixelEnv {
    env: Env,
    scene: Vec<Scene>,
    pixels: Pixels,
}

impl PixelEnv {
    /// Wraps `env`, opening a renderer (create it once: device start-up is slow).
    pub fn new(env: Env, config: &PixelConfig) -> Result<PixelEnv> {
        Ok(PixelEnv {
            env,
            scene: Vec::with_capacity(1),
            pixels: Pixels::new(config, 1)?,
        })
    }

    /// Starts an episode (see [`Env::reset`]) and renders its first images.
    pub fn reset(&mut self, seed: u64) -> Result<TimeStep> {
        let step = self.env.reset(seed)?;
        self.refresh()?;
        Ok(step)
    }

    /// Steps the environment (see [`Env::step`]) and renders the new images.
    pub fn step(&mut self, action: &[f32]) -> Result<TimeStep> {
        let step = self.env.step(action)?;
        self.refresh()?;
        Ok(step)
    }

    fn refresh(&mut self) -> Result<()> {
        match self.scene.first_mut() {
            Some(scene) => self.env.fill_scene(scene)?,
            None => self.scene.push(self.env.scene()?),
        }
        self.pixels.render(&self.scene)
    }

    /// The egocentric image of the latest state, `[H, W, 3]` RGB bytes.
    pub fn egocentric(&self) -> &[u8] {
        &self.pixels.ego_pixels
    }

    /// The top-down image of the latest state, `[H, W, 3]`, if configured.
    pub fn top_down(&self) -> Option<&[u8]> {
        self.pixels.top.as_ref().map(|_| &self.pixels.top_pixels[..])
    }

    /// The scene of the latest state (after the first reset).
    pub fn scene(&self) -> Option<&Scene> {
        self.scene.first()
    }

    /// The wrapped environment.
    pub fn env(&self) -> &Env {
        &self.env
    }

    /// The egocentric renderer (for its size and adapter).
    pub fn renderer(&self) -> &Renderer {
        &self.pixels.ego
    }
}

/// A batch of environments with pixel observations, rendered in one batch per step into
/// the image fields of the [`Batch`] (`egocentric`, and `top_down` when configured).
pub struct PixelVecEnv {
    vec: VecEnv,
    scenes: Vec<Scene>,
    ego: Renderer,
    top: Option<Renderer>,
}

impl PixelVecEnv {
    /// Wraps `vec`, opening one renderer for all its slots.
    pub fn new(mut vec: VecEnv, config: &PixelConfig) -> Result<PixelVecEnv> {
        let slots = vec.len();
        let Pixels { ego, top, .. } = Pixels::new(config, slots)?;
        let (_, batch) = vec.envs_and_batch_mut();
        let size = |r: &Renderer| (r.config().height as usize, r.config().width as usize);
        batch.egocentric_size = size(&ego);
        batch.egocentric = vec![0; slots * ego.image_bytes()];
        if let Some(top) = &top {
            batch.top_down_size = size(top);
            batch.top_down = vec![0; slots * top.image_bytes()];
        }
        Ok(PixelVecEnv {
            vec,
            scenes: Vec::with_capacity(slots),
            ego,
            top,
        })
    }

    /// Resets every slot (see [`VecEnv::reset`]) and renders their first images.
    pub fn reset(&mut self, seed: u64) -> Result<&Batch> {
        self.vec.reset(seed)?;
        self.refresh()?;
        Ok(self.vec.batch())
    }

    /// Resets slot `i` with `seeds[i]` and renders the first images.
    pub fn reset_with_seeds(&mut self, seeds: &[u64]) -> Result<&Batch> {
        self.vec.reset_with_seeds(seeds)?;
        self.refresh()?;
        Ok(self.vec.batch())
    }

    /// Steps every slot (see [`VecEnv::step`], auto-reset included) and renders the images.
    pub fn step(&mut self, actions: &[f32]) -> Result<&Batch> {
        self.vec.step(actions)?;
        self.refresh()?;
        Ok(self.vec.batch())
    }

    fn refresh(&mut self) -> Result<()> {
        let (envs, batch) = self.vec.envs_and_batch_mut();
        if self.scenes.len() != envs.len() {
            self.scenes = envs
                .iter()
                .map(Env::scene)
                .collect::<std::result::Result<_, _>>()?;
        } else {
            for (env, scene) in envs.iter().zip(&mut self.scenes) {
                env.fill_scene(scene)?;
            }
        }
        self.ego
            .render_egocentric_into(&self.scenes, &mut batch.egocentric)?;
        if let Some(top) = &mut self.top {
            top.render_top_down_into(&self.scenes, &mut batch.top_down)?;
        }
        Ok(())
    }

    /// The outputs of the last call, images included.
    pub fn batch(&self) -> &Batch {
        self.vec.batch()
    }

    /// Egocentric images of every slot, `[B, H, W, 3]` RGB bytes.
    pub fn egocentric(&self) -> &[u8] {
        &self.vec.batch().egocentric
    }

    /// Top-down images of every slot, `[B, H, W, 3]`, if configured.
    pub fn top_down(&self) -> Option<&[u8]> {
        self.top.as_ref().map(|_| &self.vec.batch().top_down[..])
    }

    /// The scenes of the latest state, one per slot (after the first reset).
    pub fn scenes(&self) -> &[Scene] {
        &self.scenes
    }

    /// The wrapped environments.
    pub fn vec_env(&self) -> &VecEnv {
        &self.vec
    }

    /// The egocentric renderer (for its size and adapter).
    pub fn renderer(&self) -> &Renderer {
        &self.ego
    }
}

impl BatchEnv for PixelVecEnv {
    type Error = Error;

    fn num_slots(&self) -> usize {
        self.vec.len()
    }

    fn action_dim(&self) -> usize {
        self.vec.action_dim()
    }

    fn reset(&mut self, seed: u64) -> Result<&Batch> {
        PixelVecEnv::reset(self, seed)
    }

    fn reset_with_seeds(&mut self, seeds: &[u64]) -> Result<&Batch> {
        PixelVecEnv::reset_with_seeds(self, seeds)
    }

    fn set_next_seed(&mut self, slot: usize, seed: u64) {
        BatchEnv::set_next_seed(&mut self.vec, slot, seed);
    }

    fn step(&mut self, actions: &[f32]) -> Result<&Batch> {
        PixelVecEnv::step(self, actions)
    }

    fn batch(&self) -> &Batch {
        self.vec.batch()
    }

    fn envs(&self) -> &[Env] {
        self.vec.envs()
    }
}
