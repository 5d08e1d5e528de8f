//! A [`Scene`] built straight from a Sokoban [`Level`], with no physics: the geometry of
//! WORLD.md sections 1 to 5 at the level's starting state, and a walker pose of your choice.
//!
//! `sim` produces the scenes of a running episode; this builder gives tests, benches and the
//! command line fixed, reproducible scenes (golden images, a box straight ahead, top-down cell
//! colours) that do not move when the physics is tuned.

use glam::{Quat, Vec3};
use mujoban_levels::Level;
use mujoban_sim::{Appearance, Geometry, Material, Scene, Shape};

use crate::camera::{egocentric_camera, top_down_camera};

/// Radius of the walker's ball, metres (WORLD.md section 5).
pub const BALL_RADIUS: f32 = 0.2;
/// Radius of the sphere drawn for the walker's head, metres.
pub const HEAD_RADIUS: f32 = 0.15;
/// Height of the head centre above the floor, metres.
pub const HEAD_HEIGHT: f32 = 0.6;
/// Half-extents of a grid peg, metres (WORLD.md section 2).
pub const PEG_HALF_EXTENTS: Vec3 = Vec3::new(0.0354, 0.0354, 0.125);
/// Half-extents of a box, metres (WORLD.md section 3).
pub const BOX_HALF_EXTENTS: Vec3 = Vec3::new(0.4, 0.4, 0.15);

/// World position of the centre of cell (`row`, `col`) at height `z` (WORLD.md section 1).
pub fn cell_center(level: &Level, row: usize, col: usize, z: f32) -> Vec3 {
    let x = col as f32 - (level.width() as f32 - 1.0) / 2.0;
    let y = -(row as f32 - (level.height() as f32 - 1.0) / 2.0);
    Vec3::new(x, y, z)
}

fn shape(geometry: Geometry, position: Vec3, material: Material) -> Shape {
    Shape {
        geometry,
        position,
        rotation: Quat::IDENTITY,
        material,
    }
}

/// The scene of `level`'s starting state, walls and floor in `appearance`, the walker at the
/// centre of the player's cell heading `yaw` radians anticlockwise from east.
pub fn level_scene(level: &Level, appearance: Appearance, yaw: f32) -> Scene {
    let (w, h) = (level.width(), level.height());
    let mut static_shapes = vec![shape(
        Geometry::Quad {
            half_size: [w as f32 / 2.0, h as f32 / 2.0],
        },
        Vec3::ZERO,
        Material::Floor,
    )];
    for (row, col) in level.walls() {
        static_shapes.push(shape(
            Geometry::Cuboid {
                half_extents: Vec3::splat(0.5),
            },
            cell_center(level, row, col, 0.5),
            Material::Wall,
        ));
    }
    for row in 0..h.saturating_sub(1) {
        for col in 0..w.saturating_sub(1) {
            let corner = cell_center(level, row, col, PEG_HALF_EXTENTS.z) + Vec3::new(0.5, -0.5, 0.0);
            static_shapes.push(Shape {
                geometry: Geometry::Cuboid {
                    half_extents: PEG_HALF_EXTENTS,
                },
                position: corner,
                rotation: Quat::from_rotation_z(std::f32::consts::FRAC_PI_4),
                material: Material::Peg,
            });
        }
    }
    let boxes = level.boxes();
    let mut dynamic_shapes = Vec::new();
    for (row, col) in level.targets() {
        let active = boxes.contains(&(row, col));
        dynamic_shapes.push(shape(
            Geometry::Quad {
                half_size: [0.5, 0.5],
            },
            cell_center(level, row, col, 0.0),
            if active {
                Material::PadActive
            } else {
                Material::Pad
            },
        ));
    }
    let targets = level.targets();
    for &(row, col) in &boxes {
        let on_pad = targets.contains(&(row, col));
        dynamic_shapes.push(shape(
            Geometry::Cuboid {
                half_extents: BOX_HALF_EXTENTS,
            },
            cell_center(level, row, col, BOX_HALF_EXTENTS.z),
            if on_pad { Material::BoxOnPad } else { Material::Box },
        ));
    }
    let (prow, pcol) = level.player();
    let head = cell_center(level, prow, pcol, HEAD_HEIGHT);
    dynamic_shapes.push(shape(
        Geometry::Sphere { radius: BALL_RADIUS },
        Vec3::new(head.x, head.y, BALL_RADIUS),
        Material::WalkerBall,
    ));
    dynamic_shapes.push(shape(
        Geometry::Sphere { radius: HEAD_RADIUS },
        head,
        Material::WalkerHead,
    ));
    Scene {
        static_shapes,
        dynamic_shapes,
        static_version: 0,
        appearance,
        egocentric: egocentric_camera(head, yaw),
        top_down: top_down_camera(w, h),
        grid_size: [w, h],
    }
}

/// Moves the walker of a scene made by [`level_scene`] to (`x`, `y`) heading `yaw`, and its
/// egocentric camera with it.
pub fn move_walker(scene: &mut Scene, x: f32, y: f32, yaw: f32) {
    for s in &mut scene.dynamic_shapes {
        match s.material {
            Material::WalkerBall => s.position = Vec3::new(x, y, BALL_RADIUS),
            Material::WalkerHead => {
                s.position = Vec3::new(x, y, HEAD_HEIGHT);
                s.rotation = Quat::from_rotation_z(yaw);
            }
            _ => {}
        }
    }
    scene.egocentric = egocentric_camera(Vec3::new(x, y, HEAD_HEIGHT), yaw);
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::instances::{Batcher, Shading};
    use mujoban_levels::parse_level;

    const LEVEL: &str = "#####\n#@$.#\n#   #\n#####\n";

    #[test]
    fn scene_has_the_level_geometry() {
        let level = parse_level(LEVEL, "test").unwrap();
        let scene = level_scene(&level, Appearance::default(), 0.0);
        let walls = scene
            .static_shapes
            .iter()
            .filter(|s| s.material == Material::Wall);
        assert_eq!(walls.count(), level.walls().len());
        let pegs = scene.static_shapes.iter().filter(|s| s.material == Material::Peg);
        assert_eq!(pegs.count(), 4 * 3);
        let b = scene
            .dynamic_shapes
            .iter()
            .find(|s| s.material == Material::Box)
            .unwrap();
        assert_eq!(b.position, Vec3::new(0.0, 0.5, 0.15));
        assert_eq!(scene.grid_size, [5, 4]);
    }

    fn test_shading() -> Shading {
        Shading {
            ambient: 0.8,
            diffuse: 0.6,
            patterns: true,
            near: 0.02,
            aspect: 1.0,
        }
    }

    #[test]
    fn buried_pegs_and_hidden_faces_are_dropped() {
        let level = parse_level(LEVEL, "test").unwrap();
        let scene = level_scene(&level, Appearance::default(), 0.0);
        let mut batcher = Batcher::default();
        let shading = test_shading();
        batcher.build(std::iter::once((&scene, scene.top_down)), shading);
        let draw = &batcher.draws[0];
        let cubes = (draw.cubes.end - draw.cubes.start) as usize;
        // Every peg of a 5x4 level touches the open cells, so none is buried; all walls,
        // the floor, the pad and the box are in view of the top camera.
        assert_eq!(cubes, 1 + level.walls().len() + 12 + 1 + 1);
        assert_eq!(draw.spheres.end - draw.spheres.start, 2);
        // A corner wall touches two walls and the floor: three faces masked.
        let corner = batcher.instances[1];
        assert_eq!((corner.flags & 0x3f).count_ones(), 3, "{:#x}", corner.flags);
        // A solid block of walls buries the pegs between its cells: fewer are drawn than the
        // lattice has interior corners.
        let level = parse_level("#######\n#@$.###\n#  ####\n#  ####\n#######", "solid").unwrap();
        let scene = level_scene(&level, Appearance::default(), 0.0);
        batcher.build(std::iter::once((&scene, scene.top_down)), shading);
        let cubes = (batcher.draws[0].cubes.end - batcher.draws[0].cubes.start) as usize;
        let lattice = (level.width() - 1) * (level.height() - 1);
        // floor + walls + pad + box + the pegs that are not buried
        assert!(cubes < 1 + level.walls().len() + 1 + 1 + lattice, "{cubes}");
    }

    #[test]
    fn ego_view_culls_what_is_behind() {
        let level = parse_level(LEVEL, "test").unwrap();
        let scene = level_scene(&level, Appearance::default(), 0.0);
        let mut batcher = Batcher::default();
        let shading = test_shading();
        batcher.build(
            [(&scene, scene.egocentric), (&scene, scene.top_down)].into_iter(),
            shading,
        );
        let ego = batcher.draws[0].cubes.len();
        let top = batcher.draws[1].cubes.len();
        assert!(ego < top, "ego {ego} vs top {top}");
        assert_eq!(batcher.cached_layouts(), 1);
        // The walker's own spheres are behind or around the egocentric camera.
        assert_eq!(batcher.draws[0].spheres.len(), 0);
    }
}
