//! Producing the renderer's [`Scene`] from a [`World`] (WORLD.md sections 3, 4, 8, 9): the one
//! place where the world's shapes, materials and cameras are described (camera poses in
//! [`crate::camera`]).

use crate::camera::top_down_camera;
use crate::pads::activates;
use crate::scene::{Appearance, Geometry, Material, Scene, Shape};
use crate::world::{BOX_HALF_EXTENTS, PEG_HALF_EXTENTS, World};
use glam::{Quat, Vec3};

/// Height of the drawn pad quads above the floor, metres: pads are flat and visual only (no
/// collider); the lift keeps them from z-fighting with the floor at the renderer's depth
/// precision, down to grazing angles of the egocentric camera.
pub const PAD_LIFT: f32 = 0.005;

impl World {
    /// Writes the static shapes: floor, wall blocks (merged, as in the physics), pegs.
    pub fn static_shapes(&self, out: &mut Vec<Shape>) {
        let (w, h) = self.grid_size();
        out.push(Shape {
            geometry: Geometry::Quad {
                half_size: [w as f32 / 2.0, h as f32 / 2.0],
            },
            position: Vec3::ZERO,
            rotation: Quat::IDENTITY,
            material: Material::Floor,
        });
        out.extend(self.walls().iter().map(|b| Shape {
            geometry: Geometry::Cuboid {
                half_extents: b.half_extents,
            },
            position: b.centre,
            rotation: Quat::IDENTITY,
            material: Material::Wall,
        }));
        let peg_rot = Quat::from_rotation_z(std::f32::consts::FRAC_PI_4);
        out.extend(self.pegs().iter().map(|p| Shape {
            geometry: Geometry::Cuboid {
                half_extents: PEG_HALF_EXTENTS,
            },
            position: Vec3::new(p.x, p.y, PEG_HALF_EXTENTS.z),
            rotation: peg_rot,
            material: Material::Peg,
        }));
    }

    /// Writes the dynamic shapes: pads (green when active), boxes (blue on a pad), walker.
    pub fn dynamic_shapes(&self, tolerance: f32, out: &mut Vec<Shape>) {
        for pad in self.pads() {
            let active = self.box_positions().any(|b| activates(b, *pad, tolerance));
            out.push(Shape {
                geometry: Geometry::Quad {
                    half_size: [0.5, 0.5],
                },
                position: Vec3::new(pad.x, pad.y, PAD_LIFT),
                rotation: Quat::IDENTITY,
                material: if active {
                    Material::PadActive
                } else {
                    Material::Pad
                },
            });
        }
        for b in self.box_positions() {
            let on_pad = self.pads().iter().any(|p| activates(b, *p, tolerance));
            out.push(Shape {
                geometry: Geometry::Cuboid {
                    half_extents: BOX_HALF_EXTENTS,
                },
                position: b,
                rotation: Quat::IDENTITY,
                material: if on_pad { Material::BoxOnPad } else { Material::Box },
            });
        }
        self.walker().shapes(&self.physics, out);
    }

    /// Fills `scene` in place (reusing its buffers); static shapes are rewritten only when
    /// `static_version` differs from the scene's.
    pub fn fill_scene(&self, scene: &mut Scene, static_version: u64, appearance: Appearance, tolerance: f32) {
        let (w, h) = self.grid_size();
        if scene.static_version != static_version || scene.static_shapes.is_empty() {
            scene.static_shapes.clear();
            self.static_shapes(&mut scene.static_shapes);
            scene.static_version = static_version;
        }
        scene.dynamic_shapes.clear();
        self.dynamic_shapes(tolerance, &mut scene.dynamic_shapes);
        scene.appearance = appearance;
        scene.egocentric = self.walker().camera(&self.physics);
        scene.top_down = top_down_camera(w, h);
        scene.grid_size = [w, h];
    }

    /// A fresh scene.
    pub fn scene(&self, static_version: u64, appearance: Appearance, tolerance: f32) -> Scene {
        let mut scene = Scene {
            static_shapes: Vec::new(),
            dynamic_shapes: Vec::new(),
            static_version,
            appearance,
            egocentric: top_down_camera(1, 1),
            top_down: top_down_camera(1, 1),
            grid_size: [0, 0],
        };
        self.fill_scene(&mut scene, static_version, appearance, tolerance);
        scene
    }
}
