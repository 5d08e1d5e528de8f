//! One module per subcommand, plus the arguments they share.

pub mod args;
pub mod calibrate;
pub mod demo;
pub mod episode;
pub mod eval;
pub mod fidelity;
pub mod levels;
pub mod perception;
pub mod plot;
pub mod presets;
pub mod recipe;
pub mod render;
pub mod rollout;
pub mod table;
pub mod train;
pub mod video;

use anyhow::{Context, Result};
use std::path::Path;

/// Writes through a temporary file and a rename, so an interrupted run leaves no torn file.
pub fn write_atomic(path: &Path, text: &str) -> Result<()> {
    let tmp = path.with_extension("tmp");
    std::fs::write(&tmp, text).with_context(|| format!("writing {}", tmp.display()))?;
    std::fs::rename(&tmp, path).with_context(|| format!("renaming to {}", path.display()))?;
    Ok(())
}
