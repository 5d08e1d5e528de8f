//! The scene of a level with the walker at a chosen pose, without running the physics: for
//! golden images, tests, benches and tools that need a fixed, reproducible view.
//!
//! There is no second description of the world here: [`level_scene`] builds the [`World`] an
//! episode of the level starts in (with [`World::new`], as [`Env::reset`](crate::Env::reset)
//! does), moves the walker to the pose with [`World::place_walker`] and describes it with
//! [`World::scene`], the code every live scene comes from. The scene of a level at its spawn
//! pose is therefore exactly the first scene of an episode of that level.

use std::hash::{Hash, Hasher};

use glam::{Quat, Vec3};
use mujoban_levels::Level;
use rapier3d::prelude::Pose;

use crate::config::EnvConfig;
use crate::error::{Error, Result};
use crate::scene::{Appearance, Geometry, Scene, Shape};
use crate::walker::BALL_RADIUS;
use crate::world::{World, cell_centre};

/// Where the walker stands in a level scene: the point under the ball centre and the heading.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct WalkerPose {
    /// East coordinate of the ball centre, metres (world frame of WORLD.md section 1).
    pub x: f32,
    /// North coordinate of the ball centre, metres.
    pub y: f32,
    /// Heading: direction of the face, radians anticlockwise from +x (east).
    pub yaw: f32,
}

impl WalkerPose {
    /// The spawn pose of `level`: the centre of the player's cell, heading `yaw`.
    pub fn at_player(level: &Level, yaw: f32) -> WalkerPose {
        let (row, col) = level.player();
        let p = cell_centre(row, col, level.width(), level.height());
        WalkerPose { x: p.x, y: p.y, yaw }
    }
}

impl World {
    /// Puts the walker at rest at `pose`, its ball on the floor: every walker body gets the
    /// pose the walker is built with ([`RollingBall::build`](crate::RollingBall::build): ball
    /// and head share the ball centre as origin) and zero velocity.
    pub fn place_walker(&mut self, pose: WalkerPose) {
        let at = Pose::from_parts(
            Vec3::new(pose.x, pose.y, BALL_RADIUS),
            Quat::from_rotation_z(pose.yaw),
        );
        let bodies = self.walker().bodies().to_vec();
        for handle in bodies {
            let body = &mut self.physics.bodies[handle];
            body.set_position(at, false);
            body.set_linvel(Vec3::ZERO, false);
            body.set_angvel(Vec3::ZERO, false);
        }
    }
}

/// The scene of `level`'s starting state (boxes where the level puts them) under `config`
/// (pegs, pad tolerance), walls and floor in `appearance`, the walker at `pose`.
///
/// The level is used as given; an [`Env`](crate::Env) pads its levels to 10x10 first
/// ([`level_source::pad`](crate::level_source::pad)). Errors: `config` out of range, or a
/// pose that is not finite.
pub fn level_scene(
    level: &Level,
    config: &EnvConfig,
    appearance: Appearance,
    pose: WalkerPose,
) -> Result<Scene> {
    config.validate()?;
    if !(pose.x.is_finite() && pose.y.is_finite() && pose.yaw.is_finite()) {
        return Err(Error::InvalidConfig {
            field: "walker pose",
            value: format!("{pose:?}"),
            reason: "x, y and yaw must be finite",
        });
    }
    let mut world = World::new(level, config, pose.yaw);
    world.place_walker(pose);
    let mut scene = world.scene(0, appearance, config.pad_tolerance);
    scene.static_version = static_version(&scene.static_shapes);
    Ok(scene)
}

/// A content hash of static shapes, so that level scenes of different levels never share a
/// [`Scene::static_version`].
fn static_version(shapes: &[Shape]) -> u64 {
    let mut h = std::collections::hash_map::DefaultHasher::new();
    for s in shapes {
        let g = match s.geometry {
            Geometry::Cuboid { half_extents } => [1.0, half_extents.x, half_extents.y, half_extents.z],
            Geometry::Sphere { radius } => [2.0, radius, 0.0, 0.0],
            Geometry::Quad { half_size } => [3.0, half_size[0], half_size[1], 0.0],
        };
        let (p, r) = (s.position.to_array(), s.rotation.to_array());
        for v in g.iter().chain(&p).chain(&r) {
            v.to_bits().hash(&mut h);
        }
        s.material.hash(&mut h);
    }
    h.finish()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::camera::{egocentric_camera, top_down_camera};
    use crate::config::LevelSource;
    use crate::env::Env;
    use crate::scene::Material;
    use crate::walker::HEAD_HEIGHT;
    use mujoban_levels::parse_level;

    const LEVEL: &str = "\
##########
#   ######
# $ .  ###
#  ##  ###
# @ $* . #
##  ###  #
##  ###  #
#    $  .#
#        #
##########
";

    fn config(yaw: f32) -> EnvConfig {
        EnvConfig {
            level: LevelSource::Inline { text: LEVEL.into() },
            spawn_yaw: Some(yaw),
            ..EnvConfig::default()
        }
    }

    #[test]
    fn the_spawn_scene_is_the_first_scene_of_an_episode() {
        let config = config(0.7);
        let mut env = Env::new(config.clone()).unwrap();
        env.reset(3).unwrap();
        let live = env.scene().unwrap();
        let level = parse_level(LEVEL, "test").unwrap();
        let built = level_scene(
            &level,
            &config,
            live.appearance,
            WalkerPose::at_player(&level, 0.7),
        )
        .unwrap();
        assert_eq!(built.static_shapes, live.static_shapes);
        assert_eq!(built.dynamic_shapes, live.dynamic_shapes);
        assert_eq!(
            (built.egocentric, built.top_down),
            (live.egocentric, live.top_down)
        );
        assert_eq!(
            (built.grid_size, built.appearance),
            (live.grid_size, live.appearance)
        );
    }

    #[test]
    fn the_walker_and_its_camera_go_to_the_pose() {
        let level = parse_level(LEVEL, "test").unwrap();
        let pose = WalkerPose {
            x: -3.2,
            y: -3.4,
            yaw: 0.3,
        };
        let scene = level_scene(&level, &config(0.0), Appearance::default(), pose).unwrap();
        let find = |m| scene.dynamic_shapes.iter().find(|s| s.material == m).unwrap();
        let ball = Vec3::new(-3.2, -3.4, BALL_RADIUS);
        assert_eq!(find(Material::WalkerBall).position, ball);
        let head = find(Material::WalkerHead);
        assert!((head.position - Vec3::new(-3.2, -3.4, HEAD_HEIGHT)).length() < 1e-6);
        assert!(head.rotation.angle_between(Quat::from_rotation_z(0.3)) < 1e-5);
        assert_eq!(scene.egocentric, egocentric_camera(ball, 0.3));
        assert_eq!(scene.top_down, top_down_camera(10, 10));
        // Four boxes, the one of `*` on its pad.
        let boxes: Vec<&Shape> = scene
            .dynamic_shapes
            .iter()
            .filter(|s| matches!(s.material, Material::Box | Material::BoxOnPad))
            .collect();
        assert_eq!(boxes.len(), 4);
        assert_eq!(
            boxes.iter().filter(|s| s.material == Material::BoxOnPad).count(),
            1
        );
    }

    #[test]
    fn different_levels_have_different_static_versions() {
        let level = parse_level(LEVEL, "test").unwrap();
        let other = parse_level(&LEVEL.replacen("#   ###", "#    ##", 1), "other").unwrap();
        let c = config(0.0);
        let pose = WalkerPose::at_player(&level, 0.0);
        let a = level_scene(&level, &c, Appearance::default(), pose).unwrap();
        let b = level_scene(&other, &c, Appearance::default(), pose).unwrap();
        assert_ne!(a.static_version, b.static_version);
        let again = level_scene(&level, &c, Appearance { wall: 3, floor: 1 }, pose).unwrap();
        assert_eq!(a.static_version, again.static_version);
    }

    #[test]
    fn bad_poses_and_configs_are_errors() {
        let level = parse_level(LEVEL, "test").unwrap();
        let pose = WalkerPose {
            x: f32::NAN,
            y: 0.0,
            yaw: 0.0,
        };
        let err = level_scene(&level, &config(0.0), Appearance::default(), pose).unwrap_err();
        assert!(err.to_string().contains("walker pose"), "{err}");
        let bad = EnvConfig {
            pad_tolerance: -1.0,
            ..config(0.0)
        };
        let err = level_scene(
            &level,
            &bad,
            Appearance::default(),
            WalkerPose::at_player(&level, 0.0),
        )
        .unwrap_err();
        assert!(err.to_string().contains("pad_tolerance"), "{err}");
    }
}
