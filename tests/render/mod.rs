//! Integration tests of the `render` crate: golden images, camera placement in real renders,
//! top-down colours against the abstract state, batching, the pixel environments and errors.
//!
//! These tests need a graphics adapter; CI installs lavapipe (`mesa-vulkan-drivers`). Where
//! none can be had, `MUJOBAN_SKIP_GPU_TESTS=1` turns them into no-ops instead of failures.

mod batch;
mod errors;
mod geometry;
mod golden;

use mujoban_levels::{Level, parse_level};
use mujoban_render::{Renderer, RendererConfig};

/// A renderer for a test, or `None` (with a note) when GPU tests are switched off. Panics
/// with the renderer's error, which says how to install lavapipe, when no adapter exists.
pub fn renderer(config: RendererConfig) -> Option<Renderer> {
    if std::env::var_os("MUJOBAN_SKIP_GPU_TESTS").is_some_and(|v| v == "1") {
        eprintln!("MUJOBAN_SKIP_GPU_TESTS=1: skipping a render test");
        return None;
    }
    match Renderer::new(config) {
        Ok(r) => Some(r),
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
