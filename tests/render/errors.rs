//! Errors are values with the offending numbers and, for a missing adapter, the fix.

use mujoban_render::wgpu::Backends;
use mujoban_render::{Error, Gpu, Renderer, RendererConfig, View};
use mujoban_sim::Appearance;

use super::{GOLDEN_LEVEL, level, renderer, scene_facing_north};

#[test]
fn no_adapter_is_an_error_that_says_how_to_get_one() {
    // No Metal or DX12 on Linux; BROWSER_WEBGPU elsewhere is not compiled in natively.
    let backends = if cfg!(target_os = "linux") {
        Backends::METAL | Backends::DX12
    } else {
        Backends::BROWSER_WEBGPU
    };
    match Gpu::with_backends(backends) {
        Err(e @ Error::NoAdapter { .. }) => {
            let message = e.to_string();
            assert!(message.contains("mesa-vulkan-drivers"), "{message}");
        }
        Err(other) => panic!("expected NoAdapter, got {other}"),
        Ok(gpu) => panic!(
            "an adapter was found on {backends:?} ({}): this test needs backends that have none",
            gpu.adapter()
        ),
    }
}

#[test]
fn bad_configs_are_rejected_before_touching_the_gpu() {
    let err = Renderer::new(RendererConfig::with_size(0, 64))
        .err()
        .expect("width 0 is rejected");
    assert!(matches!(err, Error::BadConfig { field: "width", .. }), "{err}");
}

#[test]
#[cfg_attr(
    mujoban_skip_gpu_tests,
    ignore = "needs a graphics adapter (MUJOBAN_SKIP_GPU_TESTS=1)"
)]
fn a_wrong_output_buffer_is_an_error() {
    let mut r = renderer(RendererConfig::default());
    let scene = scene_facing_north(&level(GOLDEN_LEVEL), Appearance::default());
    let mut out = vec![0u8; 10];
    let err = r.render_into(&[View::egocentric(&scene)], &mut out).unwrap_err();
    assert!(err.to_string().contains("12288"), "{err}");
}
