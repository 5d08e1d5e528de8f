//! The one render pipeline and its fixed resources: shader, mesh buffers, look table, layouts.

use std::ops::Range;

use wgpu::util::DeviceExt;

use crate::appearance::look_table;
use crate::gpu::Gpu;
use crate::instances::GpuInstance;
use crate::mesh::{Vertex, cube, sphere};

/// Bytes between the uniform blocks of consecutive views (the largest dynamic-offset
/// alignment wgpu allows an adapter to demand).
pub const VIEW_STRIDE: u32 = 256;

/// Pipeline, meshes and look table, shared by every batch of a renderer.
pub struct Pipeline {
    pub(crate) pipeline: wgpu::RenderPipeline,
    layout: wgpu::BindGroupLayout,
    looks: wgpu::Buffer,
    pub(crate) vertices: wgpu::Buffer,
    pub(crate) indices: wgpu::Buffer,
    /// Index range of the cube.
    pub(crate) cube: Range<u32>,
    /// Index range of the sphere.
    pub(crate) sphere: Range<u32>,
    /// First vertex of the sphere.
    pub(crate) sphere_base_vertex: i32,
}

impl Pipeline {
    /// Format of the colour atlas (read back as RGBA bytes; no sRGB conversion, like MuJoCo).
    pub const COLOR_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Rgba8Unorm;
    /// Format of the depth buffer.
    pub const DEPTH_FORMAT: wgpu::TextureFormat = wgpu::TextureFormat::Depth32Float;

    /// Compiles the shader and builds the pipeline for `samples` samples per pixel.
    pub fn new(gpu: &Gpu, samples: u32) -> Pipeline {
        let device = &gpu.device;
        let shader = device.create_shader_module(wgpu::ShaderModuleDescriptor {
            label: Some("shapes"),
            source: wgpu::ShaderSource::Wgsl(include_str!("shader.wgsl").into()),
        });
        let uniform = |binding, dynamic, visibility| wgpu::BindGroupLayoutEntry {
            binding,
            visibility,
            ty: wgpu::BindingType::Buffer {
                ty: wgpu::BufferBindingType::Uniform,
                has_dynamic_offset: dynamic,
                min_binding_size: None,
            },
            count: None,
        };
        let stages = wgpu::ShaderStages::VERTEX_FRAGMENT;
        let layout = device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("view and looks"),
            entries: &[
                uniform(0, true, stages),
                uniform(1, false, wgpu::ShaderStages::FRAGMENT),
            ],
        });
        let pipeline_layout = device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("shapes"),
            bind_group_layouts: &[Some(&layout)],
            immediate_size: 0,
        });
        let mesh_attributes = wgpu::vertex_attr_array![0 => Float32x3, 1 => Float32x3];
        let instance_attributes = wgpu::vertex_attr_array![
            2 => Float32x4, 3 => Float32x4, 4 => Float32x4, 5 => Float32x3, 6 => Uint32
        ];
        let pipeline = device.create_render_pipeline(&wgpu::RenderPipelineDescriptor {
            label: Some("shapes"),
            layout: Some(&pipeline_layout),
            vertex: wgpu::VertexState {
                module: &shader,
                entry_point: Some("vs_main"),
                compilation_options: Default::default(),
                buffers: &[
                    Some(wgpu::VertexBufferLayout {
                        array_stride: std::mem::size_of::<Vertex>() as u64,
                        step_mode: wgpu::VertexStepMode::Vertex,
                        attributes: &mesh_attributes,
                    }),
                    Some(wgpu::VertexBufferLayout {
                        array_stride: std::mem::size_of::<GpuInstance>() as u64,
                        step_mode: wgpu::VertexStepMode::Instance,
                        attributes: &instance_attributes,
                    }),
                ],
            },
            primitive: wgpu::PrimitiveState {
                topology: wgpu::PrimitiveTopology::TriangleList,
                front_face: wgpu::FrontFace::Ccw,
                cull_mode: Some(wgpu::Face::Back),
                ..Default::default()
            },
            depth_stencil: Some(wgpu::DepthStencilState {
                format: Self::DEPTH_FORMAT,
                depth_write_enabled: Some(true),
                depth_compare: Some(wgpu::CompareFunction::Less),
                stencil: Default::default(),
                bias: Default::default(),
            }),
            multisample: wgpu::MultisampleState {
                count: samples,
                ..Default::default()
            },
            fragment: Some(wgpu::FragmentState {
                module: &shader,
                entry_point: Some("fs_main"),
                compilation_options: Default::default(),
                targets: &[Some(wgpu::ColorTargetState {
                    format: Self::COLOR_FORMAT,
                    blend: None,
                    write_mask: wgpu::ColorWrites::ALL,
                })],
            }),
            multiview_mask: None,
            cache: None,
        });
        let (cube, sphere) = (cube(), sphere());
        let mut vertices = cube.vertices.clone();
        vertices.extend_from_slice(&sphere.vertices);
        let mut indices = cube.indices.clone();
        indices.extend_from_slice(&sphere.indices);
        let init = |label, contents: &[u8], usage| {
            device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
                label: Some(label),
                contents,
                usage,
            })
        };
        let looks = init(
            "looks",
            bytemuck::cast_slice(&look_table()),
            wgpu::BufferUsages::UNIFORM,
        );
        let n_cube = cube.indices.len() as u32;
        Pipeline {
            pipeline,
            layout,
            looks,
            vertices: init(
                "mesh vertices",
                bytemuck::cast_slice(&vertices),
                wgpu::BufferUsages::VERTEX,
            ),
            indices: init(
                "mesh indices",
                bytemuck::cast_slice(&pad4(indices)),
                wgpu::BufferUsages::INDEX,
            ),
            cube: 0..n_cube,
            sphere: n_cube..n_cube + sphere.indices.len() as u32,
            sphere_base_vertex: cube.vertices.len() as i32,
        }
    }

    /// The bind group of a batch's view uniforms (`view_size` bytes per view) and the looks.
    pub fn bind_group(&self, gpu: &Gpu, views: &wgpu::Buffer, view_size: u64) -> wgpu::BindGroup {
        gpu.device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("view and looks"),
            layout: &self.layout,
            entries: &[
                wgpu::BindGroupEntry {
                    binding: 0,
                    resource: wgpu::BindingResource::Buffer(wgpu::BufferBinding {
                        buffer: views,
                        offset: 0,
                        size: wgpu::BufferSize::new(view_size),
                    }),
                },
                wgpu::BindGroupEntry {
                    binding: 1,
                    resource: self.looks.as_entire_binding(),
                },
            ],
        })
    }
}

/// Pads a u16 index list to a multiple of 4 bytes, as buffer copies require.
fn pad4(mut indices: Vec<u16>) -> Vec<u16> {
    if indices.len() % 2 == 1 {
        indices.push(0);
    }
    indices
}
