//! Where things land in real renders: a box straight ahead in the middle of the egocentric
//! image, and the top-down image's cells coloured as the abstract state says.

use mujoban_render::appearance::{FLOORS, WALLS};
use mujoban_render::camera::{depth_range, project_to_pixel, projection_matrix, view_matrix};
use mujoban_render::{Image, RendererConfig, View};
use mujoban_sim::{Appearance, Env, EnvConfig, Material};

use super::{level, renderer, scene_facing_north};

const CORRIDOR: &str = "\
#######
#     #
#  $  #
#     #
#  @  #
#  .  #
#######
";

#[test]
#[cfg_attr(
    mujoban_skip_gpu_tests,
    ignore = "needs a graphics adapter (MUJOBAN_SKIP_GPU_TESTS=1)"
)]
fn a_box_straight_ahead_lands_in_the_image_centre() {
    let mut r = renderer(RendererConfig::default());
    let level = level(CORRIDOR);
    // Facing north, the box is two cells straight ahead.
    let with_box = scene_facing_north(&level, Appearance::default());
    let mut without = with_box.clone();
    without.dynamic_shapes.retain(|s| s.material != Material::Box);
    let a = r.render_image(View::egocentric(&with_box)).unwrap();
    let b = r.render_image(View::egocentric(&without)).unwrap();
    let (mut n, mut sx, mut sy) = (0.0, 0.0, 0.0);
    for y in 0..64 {
        for x in 0..64 {
            let (p, q) = (a.pixel(x, y), b.pixel(x, y));
            if (0..3).any(|k| p[k].abs_diff(q[k]) > 30) {
                n += 1.0;
                sx += x as f64 + 0.5;
                sy += y as f64 + 0.5;
            }
        }
    }
    assert!(n > 100.0, "the box covers only {n} pixels");
    let (cx, cy) = (sx / n, sy / n);
    // Horizontally centred; vertically where the projection puts the box centre.
    let box_centre = with_box
        .dynamic_shapes
        .iter()
        .find(|s| s.material == Material::Box)
        .unwrap()
        .position;
    let cam = with_box.egocentric;
    let (near, far) = depth_range(
        &cam,
        mujoban_render::glam::Vec3::splat(-4.0),
        mujoban_render::glam::Vec3::splat(4.0),
        0.02,
    );
    let vp = projection_matrix(&cam, 1.0, near, far) * view_matrix(&cam);
    let expected = project_to_pixel(&vp, box_centre, 64, 64).unwrap();
    assert!(
        (cx - 32.0).abs() < 1.0,
        "box centroid x {cx:.2}, expected 32 +- 1"
    );
    assert!(
        (cy - expected[1] as f64).abs() < 3.0,
        "box centroid y {cy:.2}, projected centre {:.2} +- 3",
        expected[1]
    );
    let [red, green, blue] = a.pixel(32, expected[1] as u32);
    assert!(
        red > 150 && green > 150 && blue < 110,
        "centre pixel {:?} is not olive",
        [red, green, blue]
    );
}

/// The colour of a surface facing the headlight: ambient 0.8 + diffuse 0.6, clamped.
fn lit(c: [f32; 3]) -> [f32; 3] {
    c.map(|v| (v * 1.4).min(1.0) * 255.0)
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Cell {
    Wall,
    Floor,
    Box,
    Pad,
}

fn classify(px: [u8; 3], appearance: Appearance) -> Cell {
    let wall = &WALLS[appearance.wall as usize];
    let floor = &FLOORS[appearance.floor as usize];
    let refs = [
        (Cell::Wall, lit(wall.color)),
        (Cell::Floor, lit(floor.color)),
        (Cell::Floor, lit(floor.secondary)),
        (Cell::Box, lit(Material::Box.base_color())),
        (Cell::Box, lit(Material::BoxOnPad.base_color())),
        (Cell::Pad, lit(Material::Pad.base_color())),
        (Cell::Pad, lit(Material::PadActive.base_color())),
    ];
    let dist = |c: [f32; 3]| (0..3).map(|k| (c[k] - px[k] as f32).powi(2)).sum::<f32>();
    refs.iter()
        .min_by(|a, b| dist(a.1).total_cmp(&dist(b.1)))
        .unwrap()
        .0
}

#[test]
#[cfg_attr(
    mujoban_skip_gpu_tests,
    ignore = "needs a graphics adapter (MUJOBAN_SKIP_GPU_TESTS=1)"
)]
fn top_down_cell_colours_agree_with_the_abstract_state() {
    // 110 pixels frame the 10x10 maze with a 10% margin: 5 margin pixels, 10 per cell.
    let mut r = renderer(RendererConfig::with_size(110, 110));
    let mut env = Env::new(EnvConfig::default()).unwrap();
    for seed in 0..4 {
        let step = env.reset(seed).unwrap();
        let scene = env.scene().unwrap();
        let image: Image = r.render_image(View::top_down(&scene)).unwrap();
        let abs = &step.observation.abstract_state;
        let [w, h] = scene.grid_size;
        let mut checked = 0;
        for row in 0..h {
            for col in 0..w {
                let ch = &abs[(row * w + col) * 4..(row * w + col) * 4 + 4];
                if ch[2] == 1 {
                    continue; // the walker covers its cell
                }
                let expected = if ch[3] == 1 {
                    Cell::Box
                } else if ch[1] == 1 {
                    Cell::Pad
                } else if ch[0] == 1 {
                    Cell::Wall
                } else {
                    Cell::Floor
                };
                let px = image.pixel(10 + 10 * col as u32, 10 + 10 * row as u32);
                let got = classify(px, scene.appearance);
                assert_eq!(
                    got, expected,
                    "seed {seed}, cell ({row}, {col}): pixel {px:?} looks like {got:?}, abstract \
                     state says {expected:?} (appearance {:?})",
                    scene.appearance
                );
                checked += 1;
            }
        }
        assert_eq!(checked, w * h - 1);
    }
}

#[test]
#[cfg_attr(
    mujoban_skip_gpu_tests,
    ignore = "needs a graphics adapter (MUJOBAN_SKIP_GPU_TESTS=1)"
)]
fn every_wall_and_floor_look_renders_differently() {
    let mut r = renderer(RendererConfig::default());
    let level = level(super::GOLDEN_LEVEL);
    let mut seen: Vec<Image> = Vec::new();
    for wall in 0..8 {
        for floor in [0, 3] {
            let scene = scene_facing_north(&level, Appearance { wall, floor });
            seen.push(r.render_image(View::egocentric(&scene)).unwrap());
        }
    }
    for floor in [1, 2, 4, 5] {
        let scene = scene_facing_north(&level, Appearance { wall: 2, floor });
        seen.push(r.render_image(View::egocentric(&scene)).unwrap());
    }
    for (i, a) in seen.iter().enumerate() {
        for b in &seen[i + 1..] {
            if a != b {
                continue;
            }
            panic!("two appearances render the same image (index {i})");
        }
    }
}
