//! The renderer's configuration, validated once in [`Renderer::new`](crate::Renderer::new).

use crate::error::{Error, Result};

/// How a [`Renderer`](crate::Renderer) draws: image size, batch size, lighting, sky.
///
/// Every view of one renderer has the same size; for views of another size (say a 128x128
/// top-down image next to 64x64 egocentric ones) make a second renderer on the same device with
/// [`Renderer::sibling`](crate::Renderer::sibling).
#[derive(Clone, Debug, PartialEq)]
pub struct RendererConfig {
    /// Image width, pixels; default 64 (the egocentric observation of WORLD.md section 8).
    pub width: u32,
    /// Image height, pixels; default 64.
    pub height: u32,
    /// Views that the buffers are sized for up front; a larger batch grows them once; default 16.
    pub batch_capacity: usize,
    /// Background colour where nothing is drawn, linear RGB in [0, 1]; default a pale sky blue
    /// (0.55, 0.70, 0.88) (the original's `sky_03` skybox, approximated by one colour).
    pub sky_color: [f32; 3],
    /// Headlight ambient intensity, unitless; default 0.8 (WORLD.md section 9).
    pub ambient: f32,
    /// Headlight diffuse intensity, unitless; default 0.6 (WORLD.md section 9).
    pub diffuse: f32,
    /// Samples per pixel for multisample anti-aliasing, 1 (off) or 4; default 1 (the measured
    /// figures of the README use 1; 4 smooths edges as MuJoCo's offscreen buffer does).
    pub msaa_samples: u32,
    /// Whether wall and floor looks draw their procedural pattern (bricks, tiles, stripes) or
    /// only their colour; default true.
    pub patterns: bool,
    /// Near clipping distance of the egocentric camera, metres; default 0.02.
    pub near: f32,
}

impl Default for RendererConfig {
    fn default() -> Self {
        RendererConfig {
            width: 64,
            height: 64,
            batch_capacity: 16,
            sky_color: [0.55, 0.70, 0.88],
            ambient: 0.8,
            diffuse: 0.6,
            msaa_samples: 1,
            patterns: true,
            near: 0.02,
        }
    }
}

impl RendererConfig {
    /// The default configuration at another image size.
    pub fn with_size(width: u32, height: u32) -> Self {
        RendererConfig {
            width,
            height,
            ..RendererConfig::default()
        }
    }

    /// Checks every field; the renderer calls this once on creation.
    pub fn validate(&self) -> Result<()> {
        fn bad(field: &'static str, value: impl std::fmt::Debug, reason: &'static str) -> Error {
            Error::BadConfig {
                field,
                value: format!("{value:?}"),
                reason,
            }
        }
        if !(1..=4096).contains(&self.width) {
            return Err(bad("width", self.width, "must be in 1..=4096 pixels"));
        }
        if !(1..=4096).contains(&self.height) {
            return Err(bad("height", self.height, "must be in 1..=4096 pixels"));
        }
        if self.batch_capacity == 0 {
            return Err(bad("batch_capacity", self.batch_capacity, "must be at least 1"));
        }
        if self.sky_color.iter().any(|c| !(0.0..=1.0).contains(c)) {
            return Err(bad("sky_color", self.sky_color, "channels must be in [0, 1]"));
        }
        if !(0.0..=4.0).contains(&self.ambient) {
            return Err(bad("ambient", self.ambient, "must be in [0, 4]"));
        }
        if !(0.0..=4.0).contains(&self.diffuse) {
            return Err(bad("diffuse", self.diffuse, "must be in [0, 4]"));
        }
        if self.msaa_samples != 1 && self.msaa_samples != 4 {
            return Err(bad("msaa_samples", self.msaa_samples, "must be 1 or 4"));
        }
        if !(self.near > 0.0 && self.near < 1.0) {
            return Err(bad("near", self.near, "must be in (0, 1) metres"));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_is_valid() {
        RendererConfig::default().validate().unwrap();
        RendererConfig::with_size(128, 96).validate().unwrap();
    }

    #[test]
    fn bad_fields_are_named_in_the_error() {
        let cases: [(RendererConfig, &str); 5] = [
            (RendererConfig::with_size(0, 64), "width"),
            (
                RendererConfig {
                    batch_capacity: 0,
                    ..Default::default()
                },
                "batch_capacity",
            ),
            (
                RendererConfig {
                    sky_color: [2.0, 0.0, 0.0],
                    ..Default::default()
                },
                "sky_color",
            ),
            (
                RendererConfig {
                    msaa_samples: 2,
                    ..Default::default()
                },
                "msaa_samples",
            ),
            (
                RendererConfig {
                    near: 0.0,
                    ..Default::default()
                },
                "near",
            ),
        ];
        for (config, field) in cases {
            let message = config.validate().unwrap_err().to_string();
            assert!(message.contains(field), "{message}");
        }
    }
}
