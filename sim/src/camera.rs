//! The two cameras of WORLD.md section 8, as poses in the world frame: the egocentric camera
//! mounted on the walker's head and the top-down camera above the maze.
//!
//! This is the one definition of both poses; the walker's [`Walker::camera`] and the
//! [`Scene`](crate::Scene)s built by [`World::fill_scene`] use it, and the renderer only turns
//! a [`Camera`] into matrices. The mount of the egocentric camera on the head (height, offset,
//! pitch, field of view) is part of the walker, in [`crate::walker`].
//!
//! [`Walker::camera`]: crate::Walker::camera
//! [`World::fill_scene`]: crate::World::fill_scene

use glam::Vec3;

use crate::scene::Camera;
use crate::walker::{BALL_RADIUS, CAMERA_AHEAD, CAMERA_FOVY, CAMERA_HEIGHT, CAMERA_PITCH};

/// Height of the top-down camera above the maze centre, metres (original source).
pub const TOP_DOWN_HEIGHT: f32 = 100.0;
/// Margin of the top-down view around the maze, as a fraction of its half-size (original source).
pub const TOP_DOWN_MARGIN: f32 = 0.1;

/// The egocentric camera of a walker whose head origin (the ball centre, 0.2 m above the floor
/// when the ball rests on it) is at `origin`, facing `yaw` radians anticlockwise from +x:
/// 0.15 m ahead of the head centre and 0.85 m above the floor at rest, pitched 5.71 degrees
/// down, vertical field of view 80 degrees. It rises and falls with the ball (a hop).
pub fn egocentric_camera(origin: Vec3, yaw: f32) -> Camera {
    let face = Vec3::new(yaw.cos(), yaw.sin(), 0.0);
    let (sp, cp) = CAMERA_PITCH.sin_cos();
    Camera {
        position: origin + face * CAMERA_AHEAD + Vec3::new(0.0, 0.0, CAMERA_HEIGHT - BALL_RADIUS),
        forward: face * cp - Vec3::Z * sp,
        up: face * sp + Vec3::Z * cp,
        fovy: CAMERA_FOVY,
    }
}

/// The top-down camera of a `width` x `height`-cell maze centred on the origin: 100 m above
/// the centre, looking down with north (+y) up in the image, its field of view framing the
/// larger side with a 10% margin (6.296 degrees for 10x10, as in the original).
pub fn top_down_camera(width: usize, height: usize) -> Camera {
    let half = width.max(height).max(1) as f32 / 2.0 * (1.0 + TOP_DOWN_MARGIN);
    Camera {
        position: Vec3::new(0.0, 0.0, TOP_DOWN_HEIGHT),
        forward: -Vec3::Z,
        up: Vec3::Y,
        fovy: 2.0 * (half / TOP_DOWN_HEIGHT).atan(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn egocentric_pose_matches_world_md() {
        let ball = Vec3::new(1.0, 2.0, BALL_RADIUS);
        let cam = egocentric_camera(ball, std::f32::consts::FRAC_PI_2);
        assert!(
            (cam.position - Vec3::new(1.0, 2.15, 0.85)).length() < 1e-6,
            "{cam:?}"
        );
        let pitch = (-cam.forward.z).asin().to_degrees();
        assert!((pitch - 5.71).abs() < 1e-4, "pitch {pitch} vs 5.71 deg");
        assert!(cam.forward.y > 0.99, "looks north: {:?}", cam.forward);
        assert!(cam.forward.dot(cam.up).abs() < 1e-6);
        assert!((cam.forward.length() - 1.0).abs() < 1e-6 && (cam.up.length() - 1.0).abs() < 1e-6);
        assert!((cam.fovy.to_degrees() - 80.0).abs() < 1e-4);
        // A hop lifts the camera with the ball.
        let up = egocentric_camera(ball + Vec3::Z * 0.5, 0.0);
        assert!((up.position.z - 1.35).abs() < 1e-6, "{up:?}");
    }

    #[test]
    fn top_down_fov_matches_the_original_for_10x10() {
        let cam = top_down_camera(10, 10);
        let deg = cam.fovy.to_degrees();
        assert!((deg - 6.296).abs() < 1e-3, "{deg}");
        assert_eq!(cam.position, Vec3::new(0.0, 0.0, 100.0));
        assert_eq!((cam.forward, cam.up), (-Vec3::Z, Vec3::Y));
        // A 5x5 maze is framed as tightly: half the field of view's tangent.
        let small = top_down_camera(5, 3);
        let ratio = (small.fovy / 2.0).tan() / (cam.fovy / 2.0).tan();
        assert!((ratio - 0.5).abs() < 1e-5, "{ratio}");
    }
}
