//! What perception knows from the pose alone, per abstract cell and frame: the cell's centre
//! in the walker's frame (the attention CNN's input), where the egocentric camera projects
//! it (a prior on the attention logits), whether it is in the field of view, and how far the
//! walker is inside it (the walker's cell is a function of its pose, up to the rounding rule),
//! and the frame's colour where the cell's centre projects at three heights (floor, box,
//! wall top): a wall shows one surface at all three, a floor cell the floor below and what is
//! behind above, a pad its colour at the floor, whatever the episode's wall and floor looks.
//! The camera is the world's ([`egocentric_camera`]) and the projection the renderer's, so the
//! prior and the samples agree with the frames.

use super::net::{CELLS, IMAGE_SIZE, RELATIVE_SCALE};
use burn::prelude::*;
use mujoban_learn::nn::pixel_axis;
use mujoban_levels::Channel;
use mujoban_levels::encoding::AbstractView;
use mujoban_render::camera::{project_to_pixel, projection_matrix, view_matrix};
use mujoban_sim::Camera;
use mujoban_sim::config::ARENA_SIZE;
use mujoban_sim::egocentric_camera;
use mujoban_sim::glam::{Mat4, Vec2, Vec3};
use mujoban_sim::walker::{BALL_RADIUS, CAMERA_HEIGHT};
use mujoban_sim::world::{WALL_HEIGHT, cell_centre, world_to_cell};

/// Heights at which a cell's centre is sampled in the frame, metres.
pub const SAMPLE_HEIGHTS: [f32; 3] = [0.02, 0.15, 0.7];

/// Per-cell inputs of the belief and the classifier besides the attended features: the cell
/// centre in the walker's frame (2, over [`RELATIVE_SCALE`]), in view (1), the walker tent
/// (1: `max(0, 1 - |dx|) max(0, 1 - |dy|)` of the world-frame offset, 1 on the walker's
/// cell centre, 0 beyond the neighbouring centres), then per sample height in view (1) and the
/// mean RGB of the 3x3 pixels there (3, in `[0, 1]`; zero out of view).
pub const CELL_FEATURES: usize = 4 + 4 * SAMPLE_HEIGHTS.len();

/// Index of the in-view flag among the [`CELL_FEATURES`].
pub const IN_VIEW: usize = 2;

/// Index of the walker tent among the [`CELL_FEATURES`].
pub const TENT: usize = 3;

/// Height of the point of a cell the prior projects, metres (a box's centre; pads lie on the
/// floor, walls rise above).
const PRIOR_HEIGHT: f32 = 0.15;

/// Spread of the attention prior around the projected point, in feature-map coordinates
/// (the map spans `[-1, 1]`).
const PRIOR_SIGMA: f32 = 0.3;

/// The pose-only inputs of a batch of frames.
pub struct CellGeometry {
    /// Cell centres in each walker's frame: `[B, CELLS, 2]`.
    pub relative: Tensor<3>,
    /// [`CELL_FEATURES`] maps: `[B, CELL_FEATURES, 10, 10]`.
    pub features: Tensor<4>,
    /// Attention prior logits: `[B, CELLS, H * W]` for an `H x W` feature map (zero for cells
    /// out of view).
    pub prior: Tensor<3>,
}

/// The geometry of `poses` (`[x, y, yaw]`) for a feature map of `feature_size`, with the
/// colour samples from `images` (`[B, 64, 64, 3]` bytes, one frame per pose). With `hidden`
/// (one mask per pose, e.g. [`hidden_by_walls`] of the current estimate), a hidden cell is
/// given as out of view: no in-view flag, no colour samples, no attention prior.
///
/// # Panics
/// If `images` does not hold one 64x64 RGB frame per pose, or `hidden` one mask per pose.
pub fn cell_geometry(
    poses: &[[f32; 3]],
    images: &[u8],
    hidden: Option<&[[bool; CELLS]]>,
    feature_size: [usize; 2],
    device: &Device,
) -> CellGeometry {
    let n = ARENA_SIZE;
    let [h, w] = feature_size;
    let b = poses.len();
    let centres: Vec<[f32; 2]> = (0..CELLS)
        .map(|k| {
            let c = cell_centre(k / n, k % n, n, n);
            [c.x, c.y]
        })
        .collect();
    let mut rel = vec![0.0f32; b * CELLS * 2];
    for (i, &[px, py, yaw]) in poses.iter().enumerate() {
        let (sin, cos) = yaw.sin_cos();
        for (k, &[cx, cy]) in centres.iter().enumerate() {
            let (dx, dy) = (cx - px, cy - py);
            rel[(i * CELLS + k) * 2] = (cos * dx + sin * dy) / RELATIVE_SCALE;
            rel[(i * CELLS + k) * 2 + 1] = (-sin * dx + cos * dy) / RELATIVE_SCALE;
        }
    }
    let frame = IMAGE_SIZE * IMAGE_SIZE * 3;
    assert_eq!(images.len(), b * frame, "one 64x64 RGB frame per pose");
    let mut features = vec![0.0f32; b * CELL_FEATURES * CELLS];
    let mut prior = vec![0.0f32; b * CELLS * h * w];
    let size = IMAGE_SIZE as u32;
    if let Some(hidden) = hidden {
        assert_eq!(hidden.len(), b, "one hidden-cell mask per pose");
    }
    for (i, &[px, py, yaw]) in poses.iter().enumerate() {
        let (camera, view_proj) = camera_of(px, py, yaw);
        let at = |f: usize, k: usize| (i * CELL_FEATURES + f) * CELLS + k;
        for (k, &[cx, cy]) in centres.iter().enumerate() {
            features[at(0, k)] = rel[(i * CELLS + k) * 2];
            features[at(1, k)] = rel[(i * CELLS + k) * 2 + 1];
            features[at(TENT, k)] = (1.0 - (cx - px).abs()).max(0.0) * (1.0 - (cy - py).abs()).max(0.0);
            if hidden.is_some_and(|h| h[i][k]) {
                continue;
            }
            let image = &images[i * frame..(i + 1) * frame];
            for (j, &z) in SAMPLE_HEIGHTS.iter().enumerate() {
                let point = Vec3::new(cx, cy, z);
                if (point - camera.position).dot(camera.forward) <= 0.05 {
                    continue;
                }
                let Some([x, y]) = project_to_pixel(&view_proj, point, size, size) else {
                    continue;
                };
                let (xi, yi) = (x.floor() as i64, y.floor() as i64);
                let last = IMAGE_SIZE as i64 - 1;
                if !(0..=last).contains(&xi) || !(0..=last).contains(&yi) {
                    continue;
                }
                let mut rgb = [0.0f32; 3];
                let mut count = 0.0;
                for yy in (yi - 1).max(0)..=(yi + 1).min(last) {
                    for xx in (xi - 1).max(0)..=(xi + 1).min(last) {
                        let p = (yy as usize * IMAGE_SIZE + xx as usize) * 3;
                        for (c, v) in rgb.iter_mut().enumerate() {
                            *v += image[p + c] as f32 / 255.0;
                        }
                        count += 1.0;
                    }
                }
                features[at(4 + 4 * j, k)] = 1.0;
                for (c, v) in rgb.iter().enumerate() {
                    features[at(5 + 4 * j + c, k)] = v / count;
                }
            }
            let Some([fx, fy]) = view_fraction(&camera, &view_proj, cx, cy) else {
                continue;
            };
            features[at(IN_VIEW, k)] = 1.0;
            // The projected point in the attention CNN's pixel coordinates.
            let to_axis = |frac: f32, len: usize| {
                let index = frac * len as f32 - 0.5;
                if len > 1 {
                    2.0 * index / (len - 1) as f32 - 1.0
                } else {
                    0.0
                }
            };
            let (u, v) = (to_axis(fx, w), to_axis(fy, h));
            let row = &mut prior[(i * CELLS + k) * h * w..(i * CELLS + k + 1) * h * w];
            for (p, logit) in row.iter_mut().enumerate() {
                let (du, dv) = (pixel_axis(w, p % w) - u, pixel_axis(h, p / w) - v);
                *logit = -(du * du + dv * dv) / (2.0 * PRIOR_SIGMA * PRIOR_SIGMA);
            }
        }
    }
    CellGeometry {
        relative: Tensor::from_data(TensorData::new(rel, [b, CELLS, 2]), device),
        features: Tensor::from_data(TensorData::new(features, [b, CELL_FEATURES, n, n]), device),
        prior: Tensor::from_data(TensorData::new(prior, [b, CELLS, h * w]), device),
    }
}

/// The egocentric camera of pose `(px, py, yaw)` and its view-projection matrix.
fn camera_of(px: f32, py: f32, yaw: f32) -> (Camera, Mat4) {
    let camera = egocentric_camera(Vec3::new(px, py, BALL_RADIUS), yaw);
    let view_proj = projection_matrix(&camera, 1.0, 0.05, 50.0) * view_matrix(&camera);
    (camera, view_proj)
}

/// Where the centre of cell `(cx, cy)` (at [`PRIOR_HEIGHT`]) lands in the frame, as
/// fractions of its width and height, or `None` when it is out of the field of view. Walls in
/// between are not considered: a cell in view may be hidden behind one.
fn view_fraction(camera: &Camera, view_proj: &Mat4, cx: f32, cy: f32) -> Option<[f32; 2]> {
    let size = IMAGE_SIZE as u32;
    let point = Vec3::new(cx, cy, PRIOR_HEIGHT);
    if (point - camera.position).dot(camera.forward) <= 0.05 {
        return None;
    }
    let [x, y] = project_to_pixel(view_proj, point, size, size)?;
    let (fx, fy) = (x / size as f32, y / size as f32);
    ((0.0..=1.0).contains(&fx) && (0.0..=1.0).contains(&fy)).then_some([fx, fy])
}

/// Which of the [`CELLS`] cells are in the field of view of pose `[x, y, yaw]` (the
/// [`IN_VIEW`] feature; occlusion is not considered).
pub fn cells_in_view(pose: [f32; 3]) -> [bool; CELLS] {
    let [px, py, yaw] = pose;
    let (camera, view_proj) = camera_of(px, py, yaw);
    let n = ARENA_SIZE;
    std::array::from_fn(|k| {
        let c = cell_centre(k / n, k % n, n, n);
        view_fraction(&camera, &view_proj, c.x, c.y).is_some()
    })
}

/// Half-width of the square a wall cell blocks sight through, metres (a little inside the
/// cell's 0.5, so a line of sight that grazes a wall's corner stays clear).
const BLOCKING_HALF_WIDTH: f32 = 0.48;

/// Spacing of the points a line of sight is tested at, metres.
const SIGHT_STEP: f32 = 0.05;

/// The wall layer of a 10x10 abstract state (`levels`' encoding), one flag per cell
/// (row-major), as [`hidden_by_walls`] reads it.
///
/// # Panics
/// If `state` is not a 10x10 abstract state.
pub fn walls_of(state: &[u8]) -> [bool; CELLS] {
    let view = AbstractView::padded(state).expect("a 10x10 abstract state");
    std::array::from_fn(|k| view.has(k / ARENA_SIZE, k % ARENA_SIZE, Channel::Wall))
}

/// Which of the [`CELLS`] cells the walls `walls` (one flag per cell, row-major) hide from
/// the egocentric camera of pose `[x, y, yaw]`: the straight line from the camera to the
/// cell's centre crosses another wall cell. Walls ([`WALL_HEIGHT`]) rise above the camera
/// ([`CAMERA_HEIGHT`]) and every sample height, so a wall in between hides a cell whole;
/// boxes are lower and are not counted. The field of view is not considered
/// ([`cells_in_view`] is).
pub fn hidden_by_walls(pose: [f32; 3], walls: &[bool; CELLS]) -> [bool; CELLS] {
    const _: () = assert!(WALL_HEIGHT > CAMERA_HEIGHT);
    let [px, py, yaw] = pose;
    let camera = egocentric_camera(Vec3::new(px, py, BALL_RADIUS), yaw).position;
    let n = ARENA_SIZE;
    let blocks = |x: f32, y: f32, own: usize| {
        world_to_cell(Vec2::new(x, y), n, n).is_some_and(|(r, c)| {
            let k = r * n + c;
            let centre = cell_centre(r, c, n, n);
            k != own
                && walls[k]
                && (x - centre.x).abs() <= BLOCKING_HALF_WIDTH
                && (y - centre.y).abs() <= BLOCKING_HALF_WIDTH
        })
    };
    std::array::from_fn(|k| {
        let c = cell_centre(k / n, k % n, n, n);
        let (dx, dy) = (c.x - camera.x, c.y - camera.y);
        let steps = ((dx * dx + dy * dy).sqrt() / SIGHT_STEP).ceil() as usize;
        (1..steps).any(|s| {
            let t = s as f32 / steps as f32;
            blocks(camera.x + t * dx, camera.y + t * dy, k)
        })
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn values<const D: usize>(t: Tensor<D>) -> Vec<f32> {
        t.into_data().try_to_vec::<f32>().unwrap()
    }

    #[test]
    fn the_cell_ahead_is_in_view_and_attended_low_in_the_image_the_cell_behind_is_not() {
        let device = Device::flex();
        // Walker on the centre of cell (5, 5), facing east (+x).
        let c = cell_centre(5, 5, ARENA_SIZE, ARENA_SIZE);
        let image: Vec<u8> = (0..64 * 64)
            .flat_map(|p| [(p % 64 * 4) as u8, 100, 200])
            .collect();
        let g = cell_geometry(&[[c.x, c.y, 0.0]], &image, None, [8, 8], &device);
        let f = values(g.features);
        let prior = values(g.prior);
        let n = ARENA_SIZE;
        let feature = |ch: usize, r: usize, col: usize| f[ch * CELLS + r * n + col];
        assert_eq!(feature(3, 5, 5), 1.0, "the walker's own cell");
        assert_eq!(feature(3, 5, 7), 0.0);
        assert_eq!(feature(2, 5, 7), 1.0, "two cells ahead is in view");
        assert_eq!(feature(2, 5, 3), 0.0, "two cells behind is not");
        assert!((feature(0, 5, 7) - 2.0 / RELATIVE_SCALE).abs() < 1e-6);
        // Colour samples: in view at every height two cells ahead, with the image's colour
        // there (red rises left to right, so the middle columns give about half of 252).
        for j in 0..SAMPLE_HEIGHTS.len() {
            assert_eq!(feature(4 + 4 * j, 5, 7), 1.0);
            assert!((feature(6 + 4 * j, 5, 7) - 100.0 / 255.0).abs() < 1e-6);
            assert!(
                (feature(5 + 4 * j, 5, 7) - 0.5).abs() < 0.1,
                "{}",
                feature(5 + 4 * j, 5, 7)
            );
            assert_eq!(feature(4 + 4 * j, 5, 3), 0.0);
        }
        // Two cells ahead lands on the middle columns, in the lower half of the image.
        let k = 5 * n + 7;
        let row = &prior[k * 64..(k + 1) * 64];
        let best = (0..64).max_by(|&a, &b| row[a].total_cmp(&row[b])).unwrap();
        assert!((3..=4).contains(&(best % 8)), "column {}", best % 8);
        assert!(best / 8 >= 4, "row {}", best / 8);
        let behind = 5 * n + 3;
        assert!(prior[behind * 64..(behind + 1) * 64].iter().all(|&x| x == 0.0));
    }

    #[test]
    fn a_wall_hides_the_cells_behind_it_not_itself_nor_the_cells_beside_the_walker() {
        let n = ARENA_SIZE;
        // Walker on the centre of cell (5, 5), facing east; a wall one cell east.
        let c = cell_centre(5, 5, n, n);
        let mut walls = [false; CELLS];
        walls[5 * n + 6] = true;
        let hidden = hidden_by_walls([c.x, c.y, 0.0], &walls);
        assert!(!hidden[5 * n + 6], "the wall itself is seen");
        assert!(
            hidden[5 * n + 7] && hidden[5 * n + 9],
            "the row behind it is hidden"
        );
        assert!(!hidden[5 * n + 4] && !hidden[3 * n + 5] && !hidden[7 * n + 6]);
        assert!(hidden[6 * n + 8], "a ray through the wall at an angle");
        assert!(
            hidden_by_walls([c.x, c.y, 0.0], &[false; CELLS])
                .iter()
                .all(|&h| !h)
        );
        // A hidden cell is given as out of view.
        let image = vec![128u8; 64 * 64 * 3];
        let g = cell_geometry(
            &[[c.x, c.y, 0.0]],
            &image,
            Some(&[hidden]),
            [8, 8],
            &Device::flex(),
        );
        let f = values(g.features);
        assert_eq!(f[IN_VIEW * CELLS + 5 * n + 7], 0.0);
        assert_eq!(f[IN_VIEW * CELLS + 5 * n + 6], 1.0);
        assert_eq!(f[4 * CELLS + 5 * n + 7], 0.0, "no colour sample of a hidden cell");
    }
}
