//! Integration tests of the `render` crate.
