//! Headless wgpu renderer of `mujoban_sim::Scene` (not yet implemented: this crate is an empty
//! shell until the `render` issue).
