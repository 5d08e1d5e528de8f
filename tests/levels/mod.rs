//! Integration tests of the `levels` crate.
