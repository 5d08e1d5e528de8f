//! Integration tests of the `render` crate: golden images, camera placement in real renders,
//! top-down colours against the abstract state, batching, the pixel environments and errors.
//! Every scene drawn here is built by `sim` (`Env::scene`, or `mujoban_sim::level_scene` for a
//! fixed level and walker pose), so these tests cover the sim -> render path.
//!
//! Tests that need a graphics adapter (CI installs lavapipe, `mesa-vulkan-drivers`) fail when
//! there is none, with the renderer's message on how to install one. Where none can be had,
//! build and run the tests with `MUJOBAN_SKIP_GPU_TESTS=1`: the build script (`build.rs`) then
//! sets the `mujoban_skip_gpu_tests` cfg, and each such test, marked
//! `#[cfg_attr(mujoban_skip_gpu_tests, ignore = "...")]`, is listed by the test harness as
//! `ignored, needs a graphics adapter (MUJOBAN_SKIP_GPU_TESTS=1)` and counted in its
//! "N ignored" total, never as passed. (The variable is read when the tests are compiled;
//! changing it rebuilds the `mujoban` package.)

mod batch;
mod errors;
mod geometry;
mod golden;

use mujoban_levels::{Level, parse_level};
use mujoban_render::{Error, Renderer, RendererConfig};
use mujoban_sim::{Appearance, EnvConfig, Scene, WalkerPose, level_scene};

/// A renderer for a test. Panics with the renderer's error, which says how to install lavapipe,
/// and for a missing adapter also how to skip these tests visibly.
pub fn renderer(config: RendererConfig) -> Renderer {
    gpu(Renderer::new(config))
}

/// The value of a call that opens a device, or a panic that says what to do without one.
pub fn gpu<T>(result: mujoban_render::Result<T>) -> T {
    match result {
        Ok(value) => value,
        Err(e @ Error::NoAdapter { .. }) => panic!(
            "{e}\nTo skip the tests that need an adapter (they are then reported as ignored), \
             run them with MUJOBAN_SKIP_GPU_TESTS=1."
        ),
        Err(e) => panic!("{e}"),
    }
}

/// The fixed 10x10 level of the golden images and geometry tests.
pub const GOLDEN_LEVEL: &str = "\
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

/// Parses a level of these tests.
pub fn level(text: &str) -> Level {
    parse_level(text, "render test").expect("test level parses")
}

/// The scene `sim` builds of `level` under the default config, the walker at `pose`.
pub fn scene_at(level: &Level, appearance: Appearance, pose: WalkerPose) -> Scene {
    level_scene(level, &EnvConfig::default(), appearance, pose).expect("level scene")
}

/// The scene of `level` with the walker on the player's cell, heading north.
pub fn scene_facing_north(level: &Level, appearance: Appearance) -> Scene {
    scene_at(
        level,
        appearance,
        WalkerPose::at_player(level, std::f32::consts::FRAC_PI_2),
    )
}
