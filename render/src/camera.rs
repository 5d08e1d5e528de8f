//! Camera maths: view and projection matrices, depth ranges and frustum culling of any
//! [`Camera`]. The camera poses themselves are part of the world and come with the scene
//! (`mujoban_sim::camera`). Nothing here needs a GPU.

use glam::{Mat4, Vec3, Vec4};
use mujoban_sim::Camera;

/// The world-to-camera matrix (right-handed, the camera looks down its -z).
pub fn view_matrix(camera: &Camera) -> Mat4 {
    glam::camera::rh::view::look_to_mat4(camera.position, camera.forward, camera.up)
}

/// The perspective projection with wgpu's depth range [0, 1] for `aspect` = width / height.
pub fn projection_matrix(camera: &Camera, aspect: f32, near: f32, far: f32) -> Mat4 {
    glam::camera::rh::proj::directx::perspective(camera.fovy, aspect, near, far)
}

/// Near and far clipping distances that enclose the box `[min, max]` as seen from `camera`:
/// as tight as the box allows (for depth precision at the top-down camera, 100 m away), never
/// nearer than `min_near`.
pub fn depth_range(camera: &Camera, min: Vec3, max: Vec3, min_near: f32) -> (f32, f32) {
    let mut lo = f32::INFINITY;
    let mut hi = f32::NEG_INFINITY;
    for i in 0..8 {
        let corner = Vec3::new(
            if i & 1 == 0 { min.x } else { max.x },
            if i & 2 == 0 { min.y } else { max.y },
            if i & 4 == 0 { min.z } else { max.z },
        );
        let depth = (corner - camera.position).dot(camera.forward);
        lo = lo.min(depth);
        hi = hi.max(depth);
    }
    let near = (0.99 * lo).max(min_near);
    let far = (1.01 * hi + 0.01).max(near + 1.0);
    (near, far)
}

/// Where a world point lands in a `width` x `height` image under `view_proj`: pixel
/// coordinates (x right, y down, the image centre at (width/2, height/2)), or `None` when it is
/// behind the camera.
pub fn project_to_pixel(view_proj: &Mat4, point: Vec3, width: u32, height: u32) -> Option<[f32; 2]> {
    let clip = *view_proj * point.extend(1.0);
    if clip.w <= 0.0 {
        return None;
    }
    let ndc = clip / clip.w;
    Some([
        (ndc.x + 1.0) * 0.5 * width as f32,
        (1.0 - ndc.y) * 0.5 * height as f32,
    ])
}

/// The six planes of a view frustum, for culling boxes on the CPU before they reach the GPU.
#[derive(Clone, Copy, Debug)]
pub struct Frustum {
    planes: [Vec4; 6],
}

impl Frustum {
    /// The frustum of a view-projection matrix with depth range [0, 1] (Gribb and Hartmann).
    pub fn from_view_proj(m: &Mat4) -> Frustum {
        let r0 = m.row(0);
        let r1 = m.row(1);
        let r2 = m.row(2);
        let r3 = m.row(3);
        Frustum {
            planes: [r3 + r0, r3 - r0, r3 + r1, r3 - r1, r2, r3 - r2],
        }
    }

    /// Whether the axis-aligned box `[min, max]` may be visible; conservative (a box near a
    /// frustum corner may pass although it is outside).
    pub fn intersects_aabb(&self, min: Vec3, max: Vec3) -> bool {
        self.planes.iter().all(|p| {
            let far_corner = Vec3::new(
                if p.x >= 0.0 { max.x } else { min.x },
                if p.y >= 0.0 { max.y } else { min.y },
                if p.z >= 0.0 { max.z } else { min.z },
            );
            p.truncate().dot(far_corner) + p.w >= 0.0
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use mujoban_sim::{egocentric_camera, top_down_camera};

    /// The ball centre of a walker resting on the floor at the origin.
    const BALL: Vec3 = Vec3::new(0.0, 0.0, mujoban_sim::walker::BALL_RADIUS);

    fn view_proj(camera: &Camera) -> Mat4 {
        projection_matrix(camera, 1.0, 0.02, 50.0) * view_matrix(camera)
    }

    #[test]
    fn top_down_projection_frames_the_maze() {
        let cam = top_down_camera(10, 10);
        // The maze corner (5, 5) lands 1/1.1 of the way from the centre to the image corner.
        let p = project_to_pixel(&view_proj(&cam), Vec3::new(5.0, 5.0, 0.0), 110, 110).unwrap();
        assert!((p[0] - 105.0).abs() < 0.01 && (p[1] - 5.0).abs() < 0.01, "{p:?}");
    }

    #[test]
    fn point_straight_ahead_projects_to_the_centre() {
        let cam = egocentric_camera(BALL, 0.3);
        let ahead = cam.position + cam.forward * 3.0;
        let p = project_to_pixel(&view_proj(&cam), ahead, 64, 64).unwrap();
        assert!((p[0] - 32.0).abs() < 1e-3 && (p[1] - 32.0).abs() < 1e-3, "{p:?}");
        let behind = cam.position - cam.forward;
        assert!(project_to_pixel(&view_proj(&cam), behind, 64, 64).is_none());
    }

    #[test]
    fn image_axes_follow_the_camera() {
        // Looking east, north (+y) is to the left and up (+z) is up in the image.
        let cam = egocentric_camera(BALL, 0.0);
        let vp = view_proj(&cam);
        let centre = project_to_pixel(&vp, cam.position + cam.forward * 3.0, 64, 64).unwrap();
        let left = project_to_pixel(&vp, cam.position + cam.forward * 3.0 + Vec3::Y, 64, 64);
        let up = project_to_pixel(&vp, cam.position + cam.forward * 3.0 + Vec3::Z * 0.5, 64, 64);
        assert!(left.unwrap()[0] < centre[0] - 5.0);
        assert!(up.unwrap()[1] < centre[1] - 5.0);
        // The edge of the 80 degree field of view: 40 degrees above the axis is the top row.
        let dir = cam.forward * 40f32.to_radians().cos() + cam.up * 40f32.to_radians().sin();
        let top = project_to_pixel(&vp, cam.position + dir * 2.0, 64, 64).unwrap();
        assert!(top[1].abs() < 1e-3, "{top:?}");
    }

    #[test]
    fn depth_range_is_tight_for_the_top_camera() {
        let cam = top_down_camera(10, 10);
        let (near, far) = depth_range(&cam, Vec3::new(-5.0, -5.0, 0.0), Vec3::new(5.0, 5.0, 1.0), 0.02);
        assert!(near > 98.0 && near < 99.0, "near {near}");
        assert!(far > 100.0 && far < 101.2, "far {far}");
        let ego = egocentric_camera(BALL, 0.0);
        let (near, _) = depth_range(&ego, Vec3::new(-5.0, -5.0, 0.0), Vec3::new(5.0, 5.0, 1.0), 0.02);
        assert_eq!(near, 0.02);
    }

    #[test]
    fn frustum_culls_what_is_behind_and_beside() {
        let cam = egocentric_camera(BALL, 0.0);
        let f = Frustum::from_view_proj(&view_proj(&cam));
        let unit = Vec3::splat(0.5);
        let ahead = Vec3::new(3.0, 0.0, 0.5);
        assert!(f.intersects_aabb(ahead - unit, ahead + unit));
        let behind = Vec3::new(-3.0, 0.0, 0.5);
        assert!(!f.intersects_aabb(behind - unit, behind + unit));
        let beside = Vec3::new(0.5, 6.0, 0.5);
        assert!(!f.intersects_aabb(beside - unit, beside + unit));
        let too_far = Vec3::new(60.0, 0.0, 0.5);
        assert!(!f.intersects_aabb(too_far - unit, too_far + unit));
    }
}
