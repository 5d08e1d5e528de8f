//! (placeholder: filled by the learning-core work)
