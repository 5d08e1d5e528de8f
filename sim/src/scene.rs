//! A plain description of what there is to see: shapes with poses and materials, and cameras.
//!
//! `sim` produces a [`Scene`] from its physics world; `render` turns it into pixels. Nothing
//! here refers to rapier: poses are glam vectors and quaternions in the world frame of
//! WORLD.md section 1 (x east, y north, z up; metres).

use glam::{Quat, Vec3};
use serde::{Deserialize, Serialize};

/// What a shape is made of; the renderer maps materials to colours (and, for walls and floor,
/// to the episode's appearance).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum Material {
    /// The ground plane.
    Floor,
    /// A wall cuboid.
    Wall,
    /// A grid peg, grey (0.5, 0.5, 0.5).
    Peg,
    /// A box not on a pad, olive (173, 179, 60) / 255.
    Box,
    /// A box that activates a pad, blue (0, 0, 1).
    BoxOnPad,
    /// An idle pad, red (1, 0, 0).
    Pad,
    /// An active pad, green (0, 1, 0).
    PadActive,
    /// The walker's ball.
    WalkerBall,
    /// The walker's head.
    WalkerHead,
}

impl Material {
    /// The fixed colour of WORLD.md (linear RGB in [0, 1]); walls and floor give their default
    /// look, which appearance randomisation replaces.
    pub fn base_color(self) -> [f32; 3] {
        match self {
            Material::Floor => [0.45, 0.45, 0.5],
            Material::Wall => [0.6, 0.55, 0.5],
            Material::Peg => [0.5, 0.5, 0.5],
            Material::Box => [173.0 / 255.0, 179.0 / 255.0, 60.0 / 255.0],
            Material::BoxOnPad => [0.0, 0.0, 1.0],
            Material::Pad => [1.0, 0.0, 0.0],
            Material::PadActive => [0.0, 1.0, 0.0],
            Material::WalkerBall => [0.3, 0.3, 0.35],
            Material::WalkerHead => [0.8, 0.8, 0.85],
        }
    }
}

/// The geometry of a shape, centred on its pose.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub enum Geometry {
    /// A box with the given half-extents along its local x, y, z.
    Cuboid {
        /// Half-extents in metres.
        half_extents: Vec3,
    },
    /// A sphere.
    Sphere {
        /// Radius in metres.
        radius: f32,
    },
    /// A flat square in the local xy plane facing +z (floor, pads).
    Quad {
        /// Half-size along local x and y, metres.
        half_size: [f32; 2],
    },
}

/// One visible shape.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Shape {
    /// Geometry in the shape's local frame.
    pub geometry: Geometry,
    /// Position of the shape's centre, world frame, metres.
    pub position: Vec3,
    /// Orientation, local to world.
    pub rotation: Quat,
    /// What it is made of.
    pub material: Material,
}

/// A pinhole camera.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Camera {
    /// Eye position, world frame, metres.
    pub position: Vec3,
    /// Unit viewing direction, world frame.
    pub forward: Vec3,
    /// Unit up direction of the image, world frame, orthogonal to `forward`.
    pub up: Vec3,
    /// Vertical field of view, radians.
    pub fovy: f32,
}

/// The appearance of an episode's walls and floor, drawn from the env seed.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Default, Serialize, Deserialize)]
pub struct Appearance {
    /// One of 8 wall looks, `0..8`.
    pub wall: u8,
    /// One of 6 floor looks, `0..6`.
    pub floor: u8,
}

/// Number of wall looks of WORLD.md section 9.
pub const WALL_LOOKS: u8 = 8;
/// Number of floor looks of WORLD.md section 9.
pub const FLOOR_LOOKS: u8 = 6;

/// Everything the renderer needs for one environment at one instant.
///
/// Static shapes (floor, walls, pegs) do not change during an episode; `static_version`
/// changes whenever they do, so a renderer may cache their geometry.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Scene {
    /// Shapes that never move in the episode: floor, walls, pegs.
    pub static_shapes: Vec<Shape>,
    /// Shapes that move or change colour: pads, boxes, the walker.
    pub dynamic_shapes: Vec<Shape>,
    /// Changes whenever `static_shapes` changes (e.g. on reset to a new level).
    pub static_version: u64,
    /// Wall and floor looks of this episode.
    pub appearance: Appearance,
    /// The first-person camera on the walker's head (WORLD.md section 8).
    pub egocentric: Camera,
    /// The top-down camera that frames the maze with a 10% margin.
    pub top_down: Camera,
    /// Width and height of the maze in cells.
    pub grid_size: [usize; 2],
}
