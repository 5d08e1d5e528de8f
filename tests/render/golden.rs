//! Golden images: fixed scenes and poses rendered and compared with checked-in PNGs.
//!
//! The scenes are built by `sim` ([`mujoban_sim::level_scene`]: the world of a fixed level,
//! built as an episode builds it and described by the same `World::fill_scene` as every live
//! scene, the walker at a chosen pose, no physics stepped), so the images cover the whole sim ->
//! render path and change when the world description or the renderer does, not when the
//! physics is tuned. Regenerate them (and look at them) after an intended change with
//! `MUJOBAN_UPDATE_GOLDEN=1 cargo test --release --test integration render::golden`.
//!
//! Tolerance: rasterisers legitimately disagree on pixels that straddle an edge (sub-pixel
//! precision and tie rules differ between lavapipe and GPU drivers) and by a unit or two on
//! shading (float rounding, derivative estimates of the pattern filter). A 64x64 view has
//! about 300 edge pixels (~7%), of which drivers disagree on a small part, so a run passes
//! when at most 2% of pixels differ by more than 24 levels in some channel and the mean
//! absolute difference is at most 2 levels per channel. Both sides of that are tested below,
//! on lavapipe: a 2 mm sideways camera move (under a tenth of a pixel at the nearest walls,
//! which is what differing sub-pixel rules amount to) flips 0.05% of the pixels (mean 0.04)
//! and passes; a 10 cm move (an eighth of a box) changes 7.5% (mean 4.8) and fails. For
//! scale, turning on 4x MSAA changes 3.1% (mean 1.3) and would fail too: goldens are made
//! without MSAA. The goldens were made on lavapipe from `sim`'s scenes (the egocentric ones
//! are bit-identical to the earlier goldens of render's own copy of the world; the top-down
//! one differs in the walker's head, 0.18 m in `sim` against 0.15 m in that copy); a GPU is
//! expected within the tolerance, but no GPU was at hand to confirm it.

use std::path::PathBuf;

use mujoban_render::{Image, RendererConfig, View};
use mujoban_sim::{Appearance, Scene, WalkerPose};

use super::{GOLDEN_LEVEL, level, renderer, scene_at, scene_facing_north};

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
    if !within_tolerance(&d) {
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
    scene_facing_north(&level(GOLDEN_LEVEL), Appearance { wall, floor })
}

#[test]
#[cfg_attr(
    mujoban_skip_gpu_tests,
    ignore = "needs a graphics adapter (MUJOBAN_SKIP_GPU_TESTS=1)"
)]
fn egocentric_view_matches_golden() {
    let mut r = renderer(RendererConfig::default());
    check(
        "ego_look0.png",
        &r.render_image(View::egocentric(&scene(0, 0))).unwrap(),
    );
    let pose = WalkerPose {
        x: -3.2,
        y: -3.4,
        yaw: 0.3,
    };
    let other = scene_at(&level(GOLDEN_LEVEL), Appearance { wall: 5, floor: 2 }, pose);
    check(
        "ego_look5_2.png",
        &r.render_image(View::egocentric(&other)).unwrap(),
    );
}

#[test]
#[cfg_attr(
    mujoban_skip_gpu_tests,
    ignore = "needs a graphics adapter (MUJOBAN_SKIP_GPU_TESTS=1)"
)]
fn top_down_view_matches_golden() {
    let mut r = renderer(RendererConfig::with_size(128, 128));
    check(
        "top_look3_4.png",
        &r.render_image(View::top_down(&scene(3, 4))).unwrap(),
    );
}

fn within_tolerance(d: &mujoban_render::ImageDiff) -> bool {
    d.fraction_over <= MAX_FRACTION && d.mean_abs <= MAX_MEAN
}

#[test]
#[cfg_attr(
    mujoban_skip_gpu_tests,
    ignore = "needs a graphics adapter (MUJOBAN_SKIP_GPU_TESTS=1)"
)]
fn the_tolerance_catches_a_small_camera_move() {
    let mut r = renderer(RendererConfig::default());
    let base = scene(0, 0);
    let mut moved = base.clone();
    moved.egocentric.position.x += 0.1;
    let a = r.render_image(View::egocentric(&base)).unwrap();
    let b = r.render_image(View::egocentric(&moved)).unwrap();
    let d = a.diff(&b, THRESHOLD);
    eprintln!("10 cm camera move: {d:?}");
    assert!(
        !within_tolerance(&d),
        "a 10 cm camera move passes the golden tolerance: {d:?}"
    );
}

#[test]
#[cfg_attr(
    mujoban_skip_gpu_tests,
    ignore = "needs a graphics adapter (MUJOBAN_SKIP_GPU_TESTS=1)"
)]
fn the_tolerance_admits_sub_pixel_edge_shifts() {
    // 2 mm sideways is under a tenth of a pixel at the nearest walls (a 64 px row spans 1.7 m
    // at 1 m): only pixels straddling an edge flip, as they do between rasterisers.
    let mut r = renderer(RendererConfig::default());
    for s in [scene(0, 0), scene(5, 2)] {
        let mut moved = s.clone();
        moved.egocentric.position.x += 0.002;
        let a = r.render_image(View::egocentric(&s)).unwrap();
        let b = r.render_image(View::egocentric(&moved)).unwrap();
        let d = a.diff(&b, THRESHOLD);
        eprintln!("2 mm camera move: {d:?}");
        assert!(d.max_abs > 0, "a 2 mm move changed nothing: {d:?}");
        assert!(
            within_tolerance(&d),
            "a sub-pixel camera move fails the golden tolerance: {d:?}"
        );
    }
}
