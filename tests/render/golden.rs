//! Golden images: a fixed scene and pose rendered and compared with checked-in PNGs.
//!
//! The scene is built straight from a level ([`mujoban_render::level_scene`]), not by the
//! physics, so the images change only when the renderer does. Regenerate them (and look at
//! them) after an intended change with
//! `MUJOBAN_UPDATE_GOLDEN=1 cargo test --release --test integration render::golden`.
//!
//! Tolerance: rasterisers legitimately disagree on pixels that straddle an edge (sub-pixel
//! precision and tie rules differ between lavapipe and GPU drivers) and by a unit or two on
//! shading (float rounding, derivative estimates of the pattern filter). A 64x64 view has
//! about 300 edge pixels (~7%), of which drivers disagree on a small part, so a run passes
//! when at most 2% of pixels differ by more than 24 levels in some channel and the mean
//! absolute difference is at most 2 levels per channel. Real regressions change more than
//! that: moving the camera sideways by 10 cm (an eighth of a box) changes 7.5% of the pixels
//! (mean 4.8; a test below checks that it fails), and even turning on 4x MSAA, which
//! changes every edge pixel, changes 3.1% (mean 1.3). The goldens were made on lavapipe
//! (Vulkan and GL both match them exactly); a GPU is expected within the tolerance, but no
//! GPU was at hand to confirm it.

use std::path::PathBuf;

use mujoban_render::level_scene::move_walker;
use mujoban_render::{Image, RendererConfig, View, level_scene};
use mujoban_sim::{Appearance, Scene};

use super::{GOLDEN_LEVEL, level, renderer};

/// Largest fraction of pixels allowed to differ by more than [`THRESHOLD`].
const MAX_FRACTION: f64 = 0.02;
/// Per-channel difference above which a pixel counts as differing.
const THRESHOLD: u8 = 24;
/// Largest mean absolute difference per channel.
const MAX_MEAN: f64 = 2.0;

fn golden_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/render/golden")
}

fn check(name: &str, image: &Image) {
    let path = golden_dir().join(name);
    if std::env::var_os("MUJOBAN_UPDATE_GOLDEN").is_some_and(|v| v == "1") {
        image.save_png(&path).unwrap();
        eprintln!("wrote {}", path.display());
        return;
    }
    let golden = Image::load_png(&path).unwrap_or_else(|e| panic!("{e} (regenerate: see golden.rs)"));
    let d = image.diff(&golden, THRESHOLD);
    eprintln!("{name}: {d:?}");
    if d.fraction_over > MAX_FRACTION || d.mean_abs > MAX_MEAN {
        let actual = std::env::temp_dir().join(format!("actual_{name}"));
        image.save_png(&actual).ok();
        panic!(
            "{name}: {:.2}% of pixels off by > {THRESHOLD} (allowed {:.0}%), mean abs diff {:.2} \
             (allowed {MAX_MEAN}); this render is in {}",
            100.0 * d.fraction_over,
            100.0 * MAX_FRACTION,
            d.mean_abs,
            actual.display()
        );
    }
}

fn scene(wall: u8, floor: u8) -> Scene {
    level_scene(
        &level(GOLDEN_LEVEL),
        Appearance { wall, floor },
        std::f32::consts::FRAC_PI_2,
    )
}

#[test]
fn egocentric_view_matches_golden() {
    let Some(mut r) = renderer(RendererConfig::default()) else {
        return;
    };
    check(
        "ego_look0.png",
        &r.render_image(View::egocentric(&scene(0, 0))).unwrap(),
    );
    let mut other = scene(5, 2);
    move_walker(&mut other, -3.2, -3.4, 0.3);
    check(
        "ego_look5_2.png",
        &r.render_image(View::egocentric(&other)).unwrap(),
    );
}

#[test]
fn top_down_view_matches_golden() {
    let Some(mut r) = renderer(RendererConfig::with_size(128, 128)) else {
        return;
    };
    check(
        "top_look3_4.png",
        &r.render_image(View::top_down(&scene(3, 4))).unwrap(),
    );
}

#[test]
fn the_tolerance_catches_a_small_camera_move() {
    let Some(mut r) = renderer(RendererConfig::default()) else {
        return;
    };
    let base = scene(0, 0);
    let mut moved = base.clone();
    moved.egocentric.position.x += 0.1;
    let a = r.render_image(View::egocentric(&base)).unwrap();
    let b = r.render_image(View::egocentric(&moved)).unwrap();
    let d = a.diff(&b, THRESHOLD);
    eprintln!("10 cm camera move: {d:?}");
    assert!(
        d.fraction_over > MAX_FRACTION || d.mean_abs > MAX_MEAN,
        "a 10 cm camera move passes the golden tolerance: {d:?}"
    );
}
