//! The renderer: many views, one render pass, one submission, one read-back.
//!
//! Per batch: the CPU builds one instance list (culled per view), the GPU draws each view in
//! its own pass into one view-sized tile (two instanced draws: cubes and spheres) and copies
//! the tile into the view's place in an atlas, one copy brings the atlas back, and the rows
//! are unpacked into `[B, H, W, 3]` bytes. Every view is rasterised at the same window
//! coordinates, so its pixels do not depend on its place in the batch (drawn straight into
//! the atlas, views further down it differed by a level in the odd pixel, from float
//! rounding of the offset coordinates, and a learned agent's episode then depended on its
//! slot). Every buffer is kept and reused; nothing is allocated per frame once the batch size
//! is reached.

use std::sync::{Arc, Mutex};

use mujoban_sim::{Camera, Scene};

use crate::atlas::AtlasLayout;
use crate::config::RendererConfig;
use crate::error::{Error, Result};
use crate::gpu::{AdapterSummary, Gpu};
use crate::image::Image;
use crate::instances::{Batcher, GpuInstance, GpuView, Shading};
use crate::pipeline::{Pipeline, VIEW_STRIDE};

/// One image to render: a scene seen from a camera.
#[derive(Clone, Copy, Debug)]
pub struct View<'a> {
    /// What to draw.
    pub scene: &'a Scene,
    /// From where.
    pub camera: Camera,
}

impl<'a> View<'a> {
    /// The scene through its egocentric camera.
    pub fn egocentric(scene: &'a Scene) -> View<'a> {
        View {
            scene,
            camera: scene.egocentric,
        }
    }

    /// The scene through its top-down camera.
    pub fn top_down(scene: &'a Scene) -> View<'a> {
        View {
            scene,
            camera: scene.top_down,
        }
    }
}

/// The render target of a batch size: atlas textures, per-view uniforms, read-back buffer.
struct Target {
    layout: AtlasLayout,
    /// The atlas the tiles are copied into, read back whole.
    color: wgpu::Texture,
    /// One view's render target (the resolve target with MSAA).
    tile: wgpu::Texture,
    tile_view: wgpu::TextureView,
    msaa_view: Option<wgpu::TextureView>,
    depth_view: wgpu::TextureView,
    readback: wgpu::Buffer,
    views: wgpu::Buffer,
    bind_group: wgpu::BindGroup,
}

/// A headless renderer of scenes; create it once (device start-up is slow) and render many
/// batches with it.
pub struct Renderer {
    gpu: Arc<Gpu>,
    config: RendererConfig,
    pipeline: Pipeline,
    target: Target,
    instances: wgpu::Buffer,
    instance_capacity: usize,
    batcher: Batcher,
    view_bytes: Vec<u8>,
    frames: Vec<u8>,
    mapped: Arc<Mutex<Option<std::result::Result<(), wgpu::BufferAsyncError>>>>,
}

impl Renderer {
    /// Opens a device on the best adapter and prepares for `config.batch_capacity` views.
    pub fn new(config: RendererConfig) -> Result<Renderer> {
        config.validate()?;
        Renderer::with_gpu(Arc::new(Gpu::new()?), config)
    }

    /// A renderer on an existing device.
    pub fn with_gpu(gpu: Arc<Gpu>, config: RendererConfig) -> Result<Renderer> {
        config.validate()?;
        let pipeline = Pipeline::new(&gpu, config.msaa_samples);
        let target = Target::new(&gpu, &pipeline, &config, config.batch_capacity)?;
        let instance_capacity = 256 * config.batch_capacity;
        let instances = instance_buffer(&gpu, instance_capacity);
        Ok(Renderer {
            gpu,
            config,
            pipeline,
            target,
            instances,
            instance_capacity,
            batcher: Batcher::default(),
            view_bytes: Vec::new(),
            frames: Vec::new(),
            mapped: Arc::new(Mutex::new(None)),
        })
    }

    /// Another renderer (say at another image size) sharing this one's device.
    pub fn sibling(&self, config: RendererConfig) -> Result<Renderer> {
        Renderer::with_gpu(self.gpu.clone(), config)
    }

    /// The configuration.
    pub fn config(&self) -> &RendererConfig {
        &self.config
    }

    /// The adapter rendering runs on.
    pub fn adapter(&self) -> &AdapterSummary {
        self.gpu.adapter()
    }

    /// Bytes of one image, `height * width * 3`.
    pub fn image_bytes(&self) -> usize {
        (self.config.width * self.config.height * 3) as usize
    }

    /// Renders `views` and returns their pixels, `[views.len(), height, width, 3]` RGB bytes,
    /// borrowed until the next call.
    pub fn render(&mut self, views: &[View<'_>]) -> Result<&[u8]> {
        let mut frames = std::mem::take(&mut self.frames);
        frames.resize(views.len() * self.image_bytes(), 0);
        let result = self.render_into(views, &mut frames);
        self.frames = frames;
        result.map(|()| &self.frames[..])
    }

    /// Renders one view into an owned image.
    pub fn render_image(&mut self, view: View<'_>) -> Result<Image> {
        let (width, height) = (self.config.width, self.config.height);
        let pixels = self.render(&[view])?.to_vec();
        Ok(Image {
            width,
            height,
            pixels,
        })
    }

    /// Renders `views` into `out`, which must hold `[views.len(), height, width, 3]` bytes.
    pub fn render_into(&mut self, views: &[View<'_>], out: &mut [u8]) -> Result<()> {
        self.render_iter_into(views.iter().copied(), out)
    }

    /// Renders every scene through its egocentric camera into `out`, `[B, H, W, 3]` (the
    /// allocation-free path of the pixel environments).
    pub fn render_egocentric_into(&mut self, scenes: &[Scene], out: &mut [u8]) -> Result<()> {
        self.render_iter_into(scenes.iter().map(View::egocentric), out)
    }

    /// Renders every scene through its top-down camera into `out`, `[B, H, W, 3]`.
    pub fn render_top_down_into(&mut self, scenes: &[Scene], out: &mut [u8]) -> Result<()> {
        self.render_iter_into(scenes.iter().map(View::top_down), out)
    }

    fn render_iter_into<'a>(
        &mut self,
        views: impl ExactSizeIterator<Item = View<'a>>,
        out: &mut [u8],
    ) -> Result<()> {
        let n = views.len();
        let expected = n * self.image_bytes();
        if out.len() != expected {
            return Err(Error::OutputSize {
                got: out.len(),
                expected,
                views: n,
                width: self.config.width,
                height: self.config.height,
            });
        }
        if n == 0 {
            return Ok(());
        }
        if n > self.target.layout.capacity {
            let grown = (2 * self.target.layout.capacity).max(n);
            self.target = Target::new(&self.gpu, &self.pipeline, &self.config, grown)
                .or_else(|_| Target::new(&self.gpu, &self.pipeline, &self.config, n))?;
        }
        let shading = Shading {
            ambient: self.config.ambient,
            diffuse: self.config.diffuse,
            patterns: self.config.patterns,
            near: self.config.near,
            aspect: self.config.width as f32 / self.config.height as f32,
        };
        self.batcher.build(views.map(|v| (v.scene, v.camera)), shading);
        self.upload();
        self.draw();
        self.read_back(n, out)
    }

    fn upload(&mut self) {
        let needed = self.batcher.instances.len().max(1);
        if needed > self.instance_capacity {
            self.instance_capacity = needed.next_power_of_two();
            self.instances = instance_buffer(&self.gpu, self.instance_capacity);
        }
        let queue = &self.gpu.queue;
        if !self.batcher.instances.is_empty() {
            queue.write_buffer(&self.instances, 0, bytemuck::cast_slice(&self.batcher.instances));
        }
        self.view_bytes.clear();
        for draw in &self.batcher.draws {
            self.view_bytes.extend_from_slice(bytemuck::bytes_of(&draw.view));
            let padded = self.view_bytes.len().next_multiple_of(VIEW_STRIDE as usize);
            self.view_bytes.resize(padded, 0);
        }
        queue.write_buffer(&self.target.views, 0, &self.view_bytes);
    }

    fn draw(&mut self) {
        let t = &self.target;
        let [r, g, b] = self.config.sky_color.map(|c| c as f64);
        let mut encoder = self.gpu.device.create_command_encoder(&Default::default());
        let (view, resolve_target, store) = match &t.msaa_view {
            Some(msaa) => (msaa, Some(&t.tile_view), wgpu::StoreOp::Discard),
            None => (&t.tile_view, None, wgpu::StoreOp::Store),
        };
        let (w, h) = (self.config.width, self.config.height);
        let p = &self.pipeline;
        for (i, draw) in self.batcher.draws.iter().enumerate() {
            {
                let mut pass = encoder.begin_render_pass(&wgpu::RenderPassDescriptor {
                    label: Some("view"),
                    color_attachments: &[Some(wgpu::RenderPassColorAttachment {
                        view,
                        depth_slice: None,
                        resolve_target,
                        ops: wgpu::Operations {
                            load: wgpu::LoadOp::Clear(wgpu::Color { r, g, b, a: 1.0 }),
                            store,
                        },
                    })],
                    depth_stencil_attachment: Some(wgpu::RenderPassDepthStencilAttachment {
                        view: &t.depth_view,
                        depth_ops: Some(wgpu::Operations {
                            load: wgpu::LoadOp::Clear(1.0),
                            store: wgpu::StoreOp::Discard,
                        }),
                        stencil_ops: None,
                    }),
                    timestamp_writes: None,
                    occlusion_query_set: None,
                    multiview_mask: None,
                });
                pass.set_pipeline(&p.pipeline);
                pass.set_vertex_buffer(0, p.vertices.slice(..));
                pass.set_vertex_buffer(1, self.instances.slice(..));
                pass.set_index_buffer(p.indices.slice(..), wgpu::IndexFormat::Uint16);
                pass.set_bind_group(0, &t.bind_group, &[i as u32 * VIEW_STRIDE]);
                if !draw.cubes.is_empty() {
                    pass.draw_indexed(p.cube.clone(), 0, draw.cubes.clone());
                }
                if !draw.spheres.is_empty() {
                    pass.draw_indexed(p.sphere.clone(), p.sphere_base_vertex, draw.spheres.clone());
                }
            }
            let (x, y) = t.layout.origin(i);
            encoder.copy_texture_to_texture(
                wgpu::TexelCopyTextureInfo {
                    texture: &t.tile,
                    mip_level: 0,
                    origin: wgpu::Origin3d::ZERO,
                    aspect: wgpu::TextureAspect::All,
                },
                wgpu::TexelCopyTextureInfo {
                    texture: &t.color,
                    mip_level: 0,
                    origin: wgpu::Origin3d { x, y, z: 0 },
                    aspect: wgpu::TextureAspect::All,
                },
                wgpu::Extent3d {
                    width: w,
                    height: h,
                    depth_or_array_layers: 1,
                },
            );
        }
        let (atlas_w, _) = t.layout.size();
        let views = self.batcher.draws.len();
        encoder.copy_texture_to_buffer(
            wgpu::TexelCopyTextureInfo {
                texture: &t.color,
                mip_level: 0,
                origin: wgpu::Origin3d::ZERO,
                aspect: wgpu::TextureAspect::All,
            },
            wgpu::TexelCopyBufferInfo {
                buffer: &t.readback,
                layout: wgpu::TexelCopyBufferLayout {
                    offset: 0,
                    bytes_per_row: Some(t.layout.padded_bytes_per_row),
                    rows_per_image: None,
                },
            },
            wgpu::Extent3d {
                width: atlas_w,
                height: t.layout.rows_used(views),
                depth_or_array_layers: 1,
            },
        );
        self.gpu.queue.submit([encoder.finish()]);
    }

    fn read_back(&mut self, views: usize, out: &mut [u8]) -> Result<()> {
        let t = &self.target;
        let bytes = t.layout.bytes_used(views);
        let slice = t.readback.slice(..bytes);
        let mapped = self.mapped.clone();
        slice.map_async(wgpu::MapMode::Read, move |r| {
            *mapped.lock().unwrap_or_else(|e| e.into_inner()) = Some(r);
        });
        self.gpu
            .device
            .poll(wgpu::PollType::wait_indefinitely())
            .map_err(|e| Error::Readback(e.to_string()))?;
        let status = self.mapped.lock().unwrap_or_else(|e| e.into_inner()).take();
        match status {
            Some(Ok(())) => {}
            Some(Err(e)) => return Err(Error::Readback(e.to_string())),
            None => return Err(Error::Readback("buffer was not mapped after waiting".into())),
        }
        {
            let data = slice
                .get_mapped_range()
                .map_err(|e| Error::Readback(e.to_string()))?;
            t.layout.unpack(&data, views, out);
        }
        t.readback.unmap();
        Ok(())
    }
}

fn instance_buffer(gpu: &Gpu, capacity: usize) -> wgpu::Buffer {
    gpu.device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("instances"),
        size: (capacity * std::mem::size_of::<GpuInstance>()) as u64,
        usage: wgpu::BufferUsages::VERTEX | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    })
}

impl Target {
    fn new(gpu: &Gpu, pipeline: &Pipeline, config: &RendererConfig, capacity: usize) -> Result<Target> {
        let layout = AtlasLayout::new(config.width, config.height, capacity, gpu.max_texture_dimension)?;
        let (width, height) = layout.size();
        let texture = |label, size: (u32, u32), format, samples, usage| {
            gpu.device.create_texture(&wgpu::TextureDescriptor {
                label: Some(label),
                size: wgpu::Extent3d {
                    width: size.0,
                    height: size.1,
                    depth_or_array_layers: 1,
                },
                mip_level_count: 1,
                sample_count: samples,
                dimension: wgpu::TextureDimension::D2,
                format,
                usage,
                view_formats: &[],
            })
        };
        let attach = wgpu::TextureUsages::RENDER_ATTACHMENT;
        let copy = wgpu::TextureUsages::COPY_SRC | wgpu::TextureUsages::COPY_DST;
        let color = texture("atlas", (width, height), Pipeline::COLOR_FORMAT, 1, copy);
        let view_size = (config.width, config.height);
        let tile = texture(
            "tile",
            view_size,
            Pipeline::COLOR_FORMAT,
            1,
            attach | wgpu::TextureUsages::COPY_SRC,
        );
        let samples = config.msaa_samples;
        let msaa_view = (samples > 1).then(|| {
            texture("tile msaa", view_size, Pipeline::COLOR_FORMAT, samples, attach)
                .create_view(&Default::default())
        });
        let depth = texture("depth", view_size, Pipeline::DEPTH_FORMAT, samples, attach);
        let readback = gpu.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("readback"),
            size: layout.padded_bytes_per_row as u64 * height as u64,
            usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let views = gpu.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("views"),
            size: capacity as u64 * VIEW_STRIDE as u64,
            usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            mapped_at_creation: false,
        });
        let bind_group = pipeline.bind_group(gpu, &views, std::mem::size_of::<GpuView>() as u64);
        Ok(Target {
            layout,
            color,
            tile_view: tile.create_view(&Default::default()),
            tile,
            msaa_view,
            depth_view: depth.create_view(&Default::default()),
            readback,
            views,
            bind_group,
        })
    }
}
