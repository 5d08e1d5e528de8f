//! Run configurations of the learned modules trained in this crate (a `[task]` table whose
//! `kind` names the module): telling them apart and parsing them with errors that name the
//! file.

use crate::error::{Error, Result};
use serde::de::DeserializeOwned;
use std::path::Path;

/// The `task.kind` of a run configuration's TOML, if it has one.
pub fn task_kind(text: &str) -> Option<String> {
    toml::from_str::<toml::Table>(text)
        .ok()
        .and_then(|t| t.get("task")?.get("kind")?.as_str().map(str::to_string))
}

/// Parses `text` (from `source`) as a run configuration whose `task.kind` must be `kind`.
pub fn parse_run_config<T: DeserializeOwned>(text: &str, source: &Path, kind: &str) -> Result<T> {
    let c: T = toml::from_str(text).map_err(|e| Error::Config(format!("{}: {e}", source.display())))?;
    match task_kind(text) {
        Some(k) if k == kind => Ok(c),
        other => Err(Error::Config(format!(
            "{}: task.kind is {other:?}, not {kind:?}",
            source.display()
        ))),
    }
}
