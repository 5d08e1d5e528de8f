//! Scene to GPU instances, on the CPU: one instance (3x4 model matrix, colour, flags) per
//! shape, grouped per view and per mesh, culled against each view's frustum.
//!
//! Static shapes are prepared once per distinct static layout and cached (keyed by a hash of
//! the shapes and the appearance, so a stale `static_version` cannot show the wrong maze):
//! shapes buried in walls (pegs where four wall cells meet) are dropped and wall faces pressed
//! against another wall or the floor are masked, which is what keeps a software rasteriser's
//! vertex count down.

use std::collections::HashMap;
use std::ops::Range;

use bytemuck::{Pod, Zeroable};
use glam::{Mat3, Mat4, Vec3};
use mujoban_sim::{Appearance, Camera, Geometry, Material, Scene, Shape};

use crate::appearance::material_look;
use crate::camera::{Frustum, depth_range, projection_matrix, view_matrix};
use crate::mesh::FACE_BITS;

/// Half-thickness given to quads, which are drawn as flattened cubes, metres.
const QUAD_HALF_THICKNESS: f32 = 1e-4;
/// Face mask of a quad: everything but its top (+z) face.
const QUAD_MASK: u32 = 0b10_1111;
/// Geometric tolerance of the adjacency tests, metres.
const EPS: f32 = 1e-3;

/// One instance as the vertex shader reads it (64 bytes).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct GpuInstance {
    /// Rows of the 3x4 local-to-world matrix.
    pub rows: [[f32; 4]; 3],
    /// Colour, linear RGB.
    pub color: [f32; 3],
    /// Bits 0-5: hidden cube faces; bits 8-15: look table index.
    pub flags: u32,
}

/// The per-view uniform block of the shader (96 bytes, placed every 256 bytes).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct GpuView {
    /// Projection times view, column-major.
    pub view_proj: [[f32; 4]; 4],
    /// xyz: unit vector towards the headlight; w: ambient.
    pub light: [f32; 4],
    /// x: diffuse; y: 1 to draw patterns.
    pub params: [f32; 4],
}

/// Which mesh a shape is drawn with.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum MeshKind {
    /// The cube (cuboids and quads).
    Cube,
    /// The sphere.
    Sphere,
}

/// A shape ready to draw: its instance, mesh and world bounding box.
#[derive(Clone, Copy, Debug)]
pub struct Prepared {
    /// The GPU instance.
    pub instance: GpuInstance,
    /// Mesh to draw.
    pub kind: MeshKind,
    /// World-space bounding box, minimum corner.
    pub min: Vec3,
    /// World-space bounding box, maximum corner.
    pub max: Vec3,
}

/// Turns a scene shape into an instance with the colour of `appearance`.
pub fn prepare(shape: &Shape, appearance: Appearance) -> Prepared {
    let (color, look) = material_look(shape.material, appearance);
    let position = shape.position;
    let (scale, kind, mask) = match shape.geometry {
        Geometry::Cuboid { half_extents } => (half_extents, MeshKind::Cube, 0),
        Geometry::Sphere { radius } => (Vec3::splat(radius), MeshKind::Sphere, 0),
        Geometry::Quad { half_size } => {
            let s = Vec3::new(half_size[0], half_size[1], QUAD_HALF_THICKNESS);
            (s, MeshKind::Cube, QUAD_MASK)
        }
    };
    let m = Mat3::from_quat(shape.rotation) * Mat3::from_diagonal(scale);
    let half = m.x_axis.abs() + m.y_axis.abs() + m.z_axis.abs();
    let rows = [0, 1, 2].map(|r| {
        let row = m.row(r);
        [row.x, row.y, row.z, position[r]]
    });
    Prepared {
        instance: GpuInstance {
            rows,
            color,
            flags: mask | (look << 8),
        },
        kind,
        min: position - half,
        max: position + half,
    }
}

/// A static layout prepared once: visible static shapes and their overall bounds.
struct StaticEntry {
    shapes: Vec<Prepared>,
    min: Vec3,
    max: Vec3,
    last_used: u64,
}

/// Whether a cuboid is axis-aligned (walls are), so its faces can be tested for contact.
fn axis_aligned(shape: &Shape) -> bool {
    matches!(shape.geometry, Geometry::Cuboid { .. })
        && Mat3::from_quat(shape.rotation).abs_diff_eq(Mat3::IDENTITY, 1e-4)
}

fn inside_any(p: Vec3, walls: &[(Vec3, Vec3)]) -> bool {
    walls
        .iter()
        .any(|(lo, hi)| p.cmpge(*lo - EPS).all() && p.cmple(*hi + EPS).all())
}

/// Prepares static shapes: drops those buried in walls and masks wall faces that touch another
/// wall or the floor.
fn prepare_static(shapes: &[Shape], appearance: Appearance) -> StaticEntry {
    let walls: Vec<(Vec3, Vec3)> = shapes
        .iter()
        .filter(|s| s.material == Material::Wall && axis_aligned(s))
        .map(|s| {
            let p = prepare(s, appearance);
            (p.min, p.max)
        })
        .collect();
    let mut out = StaticEntry {
        shapes: Vec::with_capacity(shapes.len()),
        min: Vec3::splat(f32::INFINITY),
        max: Vec3::splat(f32::NEG_INFINITY),
        last_used: 0,
    };
    for shape in shapes {
        let mut p = prepare(shape, appearance);
        out.min = out.min.min(p.min);
        out.max = out.max.max(p.max);
        let is_wall = shape.material == Material::Wall && axis_aligned(shape);
        if shape.material != Material::Wall && shape.material != Material::Floor {
            let buried = (0..9).all(|i| {
                let corner = if i == 8 {
                    (p.min + p.max) * 0.5
                } else {
                    Vec3::select(glam::BVec3::new(i & 1 != 0, i & 2 != 0, i & 4 != 0), p.max, p.min)
                };
                inside_any(corner, &walls)
            });
            if buried {
                continue;
            }
        }
        if is_wall {
            p.instance.flags |= wall_face_mask(p.min, p.max, &walls);
        }
        out.shapes.push(p);
    }
    out
}

/// Faces of the wall box `[min, max]` covered by another wall (or, for the bottom, the floor).
fn wall_face_mask(min: Vec3, max: Vec3, walls: &[(Vec3, Vec3)]) -> u32 {
    let mut mask = 0;
    if min.z <= EPS {
        mask |= FACE_BITS[5];
    }
    for axis in 0..3 {
        let (a, b) = ((axis + 1) % 3, (axis + 2) % 3);
        for (side, face) in [(1.0f32, 2 * axis), (-1.0, 2 * axis + 1)] {
            let plane = if side > 0.0 { max[axis] } else { min[axis] };
            let covered = walls.iter().any(|(lo, hi)| {
                let touching = if side > 0.0 {
                    (lo[axis] - plane).abs() < EPS
                } else {
                    (hi[axis] - plane).abs() < EPS
                };
                touching
                    && lo[a] <= min[a] + EPS
                    && hi[a] >= max[a] - EPS
                    && lo[b] <= min[b] + EPS
                    && hi[b] >= max[b] - EPS
            });
            if covered {
                mask |= FACE_BITS[face];
            }
        }
    }
    mask
}

/// A cheap, deterministic hash of what the static cache depends on.
fn static_key(scene: &Scene) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    let mut mix = |w: u32| h = (h ^ w as u64).wrapping_mul(0x0000_0100_0000_01b3).rotate_left(5);
    mix(scene.appearance.wall as u32 | (scene.appearance.floor as u32) << 8);
    mix(scene.static_shapes.len() as u32);
    mix(scene.static_version as u32);
    for s in &scene.static_shapes {
        let g = match s.geometry {
            Geometry::Cuboid { half_extents } => [1.0, half_extents.x, half_extents.y, half_extents.z],
            Geometry::Sphere { radius } => [2.0, radius, 0.0, 0.0],
            Geometry::Quad { half_size } => [3.0, half_size[0], half_size[1], 0.0],
        };
        let (pos, rot) = (s.position.to_array(), s.rotation.to_array());
        for w in g.iter().chain(&pos).chain(&rot) {
            mix(w.to_bits());
        }
        mix(s.material as u32);
    }
    h
}

/// The instances of one view: ranges in the batch's instance list and the view's uniforms.
#[derive(Clone, Debug)]
pub struct ViewDraw {
    /// Cube instances.
    pub cubes: Range<u32>,
    /// Sphere instances.
    pub spheres: Range<u32>,
    /// Uniforms.
    pub view: GpuView,
}

/// Lighting and culling settings the batcher needs from the renderer's config.
#[derive(Clone, Copy, Debug)]
pub struct Shading {
    /// Ambient intensity.
    pub ambient: f32,
    /// Diffuse intensity.
    pub diffuse: f32,
    /// Whether patterns are drawn.
    pub patterns: bool,
    /// Nearest allowed near plane, metres.
    pub near: f32,
    /// Image width / height.
    pub aspect: f32,
}

/// Builds the instance list of a batch of views, reusing its buffers and static cache.
#[derive(Default)]
pub struct Batcher {
    cache: HashMap<u64, StaticEntry>,
    scratch: Vec<Prepared>,
    spheres: Vec<GpuInstance>,
    frame: u64,
    /// All instances of the batch, view after view, cubes before spheres.
    pub instances: Vec<GpuInstance>,
    /// One entry per view.
    pub draws: Vec<ViewDraw>,
}

impl Batcher {
    /// Rebuilds `instances` and `draws` for `views` (scene and camera per view).
    pub fn build<'a>(&mut self, views: impl Iterator<Item = (&'a Scene, Camera)>, shading: Shading) {
        self.frame += 1;
        self.instances.clear();
        self.draws.clear();
        for (scene, camera) in views {
            let key = static_key(scene);
            let entry = self
                .cache
                .entry(key)
                .or_insert_with(|| prepare_static(&scene.static_shapes, scene.appearance));
            entry.last_used = self.frame;
            self.scratch.clear();
            let (mut min, mut max) = (entry.min, entry.max);
            for shape in &scene.dynamic_shapes {
                let p = prepare(shape, scene.appearance);
                min = min.min(p.min);
                max = max.max(p.max);
                self.scratch.push(p);
            }
            if !min.is_finite() || !max.is_finite() {
                (min, max) = (Vec3::splat(-1.0), Vec3::splat(1.0));
            }
            let (near, far) = depth_range(&camera, min, max, shading.near);
            let view_proj = projection_matrix(&camera, shading.aspect, near, far) * view_matrix(&camera);
            let frustum = Frustum::from_view_proj(&view_proj);
            let start = self.instances.len() as u32;
            self.spheres.clear();
            for p in entry.shapes.iter().chain(&self.scratch) {
                if frustum.intersects_aabb(p.min, p.max) {
                    match p.kind {
                        MeshKind::Cube => self.instances.push(p.instance),
                        MeshKind::Sphere => self.spheres.push(p.instance),
                    }
                }
            }
            let mid = self.instances.len() as u32;
            self.instances.extend_from_slice(&self.spheres);
            let end = self.instances.len() as u32;
            let to_light = -camera.forward.normalize();
            self.draws.push(ViewDraw {
                cubes: start..mid,
                spheres: mid..end,
                view: GpuView {
                    view_proj: view_proj.to_cols_array_2d(),
                    light: to_light.extend(shading.ambient).to_array(),
                    params: [shading.diffuse, shading.patterns as u32 as f32, 0.0, 0.0],
                },
            });
        }
        let frame = self.frame;
        if self.cache.len() > 2 * self.draws.len() + 16 {
            self.cache.retain(|_, e| e.last_used + 8 >= frame);
        }
    }

    /// Number of distinct static layouts cached.
    pub fn cached_layouts(&self) -> usize {
        self.cache.len()
    }
}

/// The local-to-world matrix of an instance (for tests and debugging).
pub fn instance_matrix(instance: &GpuInstance) -> Mat4 {
    let r = instance.rows;
    Mat4::from_cols_array_2d(&[
        [r[0][0], r[1][0], r[2][0], 0.0],
        [r[0][1], r[1][1], r[2][1], 0.0],
        [r[0][2], r[1][2], r[2][2], 0.0],
        [r[0][3], r[1][3], r[2][3], 1.0],
    ])
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Quat;
    use mujoban_levels::parse_level;
    use mujoban_sim::{EnvConfig, WalkerPose, level_scene};

    const LEVEL: &str = "#####\n#@$.#\n#   #\n#####\n";

    fn test_shading() -> Shading {
        Shading {
            ambient: 0.8,
            diffuse: 0.6,
            patterns: true,
            near: 0.02,
            aspect: 1.0,
        }
    }

    /// The scene `sim` builds of `LEVEL`, the walker facing east.
    fn level_scene_east() -> Scene {
        let level = parse_level(LEVEL, "test").unwrap();
        let pose = WalkerPose::at_player(&level, 0.0);
        level_scene(&level, &EnvConfig::default(), Appearance::default(), pose).unwrap()
    }

    fn shape(geometry: Geometry, position: Vec3, material: Material) -> Shape {
        Shape {
            geometry,
            position,
            rotation: Quat::IDENTITY,
            material,
        }
    }

    fn cuboid(centre: Vec3, half: Vec3, material: Material) -> Shape {
        shape(Geometry::Cuboid { half_extents: half }, centre, material)
    }

    #[test]
    fn the_top_camera_draws_every_shape_of_a_level() {
        let scene = level_scene_east();
        let mut batcher = Batcher::default();
        batcher.build(std::iter::once((&scene, scene.top_down)), test_shading());
        let draw = &batcher.draws[0];
        let shapes = scene.static_shapes.iter().chain(&scene.dynamic_shapes);
        let spheres = shapes
            .clone()
            .filter(|s| matches!(s.geometry, Geometry::Sphere { .. }));
        // Every peg of a 5x4 level touches an open cell, so none is buried; everything is in
        // view of the top camera: floor, merged wall blocks, pegs, pad and box as cubes, the
        // walker's ball and head as spheres.
        assert_eq!(draw.cubes.len(), shapes.count() - spheres.clone().count());
        assert_eq!(draw.spheres.len(), 2);
        assert_eq!(spheres.count(), 2);
        assert_eq!(batcher.instances.len(), draw.cubes.len() + 2);
    }

    #[test]
    fn buried_shapes_and_covered_wall_faces_are_dropped() {
        let half = Vec3::splat(0.5);
        let peg = Vec3::new(0.0354, 0.0354, 0.125);
        let floor = shape(
            Geometry::Quad {
                half_size: [2.0, 2.0],
            },
            Vec3::ZERO,
            Material::Floor,
        );
        let scene = Scene {
            static_shapes: vec![
                floor,
                // Two wall cubes side by side along x, sharing the face x = 0.
                cuboid(Vec3::new(-0.5, 0.5, 0.5), half, Material::Wall),
                cuboid(Vec3::new(0.5, 0.5, 0.5), half, Material::Wall),
                // A peg inside the first wall, and one in the open.
                cuboid(Vec3::new(-0.5, 0.5, 0.125), peg, Material::Peg),
                cuboid(Vec3::new(-0.5, -1.0, 0.125), peg, Material::Peg),
            ],
            dynamic_shapes: Vec::new(),
            static_version: 1,
            appearance: Appearance::default(),
            egocentric: mujoban_sim::top_down_camera(4, 4),
            top_down: mujoban_sim::top_down_camera(4, 4),
            grid_size: [4, 4],
        };
        let mut batcher = Batcher::default();
        batcher.build(std::iter::once((&scene, scene.top_down)), test_shading());
        // floor, two walls, the open peg
        assert_eq!(batcher.draws[0].cubes.len(), 4);
        let walls = &batcher.instances[1..3];
        // Each wall hides its bottom (on the floor) and the face it shares with the other.
        assert_eq!(
            walls[0].flags & 0x3f,
            FACE_BITS[5] | FACE_BITS[0],
            "{:#x}",
            walls[0].flags
        );
        assert_eq!(
            walls[1].flags & 0x3f,
            FACE_BITS[5] | FACE_BITS[1],
            "{:#x}",
            walls[1].flags
        );
        assert_eq!(instance_matrix(&batcher.instances[3]).w_axis.y, -1.0);
    }

    #[test]
    fn ego_view_culls_what_is_behind() {
        let scene = level_scene_east();
        let mut batcher = Batcher::default();
        batcher.build(
            [(&scene, scene.egocentric), (&scene, scene.top_down)].into_iter(),
            test_shading(),
        );
        let ego = batcher.draws[0].cubes.len();
        let top = batcher.draws[1].cubes.len();
        assert!(ego < top, "ego {ego} vs top {top}");
        assert_eq!(batcher.cached_layouts(), 1);
        // The walker's own spheres are below and behind the egocentric camera.
        assert_eq!(batcher.draws[0].spheres.len(), 0);
    }

    #[test]
    fn quads_are_drawn_where_the_scene_puts_them() {
        let scene = level_scene_east();
        let pad = scene
            .dynamic_shapes
            .iter()
            .find(|s| s.material == Material::Pad)
            .unwrap();
        let p = prepare(pad, scene.appearance);
        assert_eq!(instance_matrix(&p.instance).w_axis.truncate(), pad.position);
        assert_eq!(p.instance.flags & 0x3f, QUAD_MASK);
    }
}
