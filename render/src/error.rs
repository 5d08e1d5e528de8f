//! The one error type of the crate.

use std::path::PathBuf;

/// What can go wrong while creating a renderer, rendering, or reading and writing images.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// No graphics adapter (GPU or software rasteriser) is available.
    #[error(
        "no graphics adapter found (backends tried: {backends}): {source}. \
         The renderer needs a Vulkan, Metal, DX12 or GL adapter; on Linux without a GPU, install \
         the lavapipe software rasteriser with `apt-get install mesa-vulkan-drivers libvulkan1` \
         (set XDG_RUNTIME_DIR to a writable folder to silence a harmless Mesa warning)"
    )]
    NoAdapter {
        /// The backends that were searched.
        backends: String,
        /// Why wgpu found none.
        #[source]
        source: wgpu::RequestAdapterError,
    },
    /// The adapter exists but refused to open a device.
    #[error("adapter '{adapter}' could not open a device: {source}")]
    RequestDevice {
        /// Name of the adapter.
        adapter: String,
        /// Why the device request failed.
        #[source]
        source: wgpu::RequestDeviceError,
    },
    /// A configuration value is out of range.
    #[error("invalid renderer config: {field} = {value}: {reason}")]
    BadConfig {
        /// The offending field.
        field: &'static str,
        /// Its value, printed.
        value: String,
        /// What is allowed.
        reason: &'static str,
    },
    /// A batch is too large for the largest texture the adapter supports.
    #[error(
        "a batch of {views} views of {width}x{height} pixels does not fit in a \
         {max_dimension}x{max_dimension} texture atlas; render fewer views per call"
    )]
    BatchTooLarge {
        /// Views requested.
        views: usize,
        /// View width, pixels.
        width: u32,
        /// View height, pixels.
        height: u32,
        /// Largest texture side of the adapter, pixels.
        max_dimension: u32,
    },
    /// The caller's output buffer has the wrong length.
    #[error("output buffer holds {got} bytes but [{views}, {height}, {width}, 3] needs {expected}")]
    OutputSize {
        /// Bytes given.
        got: usize,
        /// Bytes needed.
        expected: usize,
        /// Views rendered.
        views: usize,
        /// View width, pixels.
        width: u32,
        /// View height, pixels.
        height: u32,
    },
    /// Reading the rendered pixels back from the device failed.
    #[error("reading rendered pixels back failed: {0}")]
    Readback(String),
    /// The wrapped environment failed (pixel layers only).
    #[error(transparent)]
    Sim(#[from] mujoban_sim::Error),
    /// An image file could not be read or written.
    #[error("image file {path}: {reason}")]
    ImageFile {
        /// The file.
        path: PathBuf,
        /// What went wrong.
        reason: String,
    },
}

/// Result with this crate's [`Error`].
pub type Result<T, E = Error> = std::result::Result<T, E>;
