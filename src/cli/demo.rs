//! The main job on built-in defaults.

/// Runs the demo.
pub fn run() -> anyhow::Result<()> {
    anyhow::bail!("the demo is being written")
}
