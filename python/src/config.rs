//! Configuration crossing the language boundary: the environment config travels as the JSON of
//! `sim::EnvConfig` (serde, so the Rust defaults stay the one definition: Python starts from
//! [`default_env_config`] and overrides fields), pixels as two optional image sizes; plus the
//! seed functions that let Python reproduce any slot of a batch.

use crate::errors;
use mujoban_levels::Difficulty;
use mujoban_render::{PixelConfig, RendererConfig};
use mujoban_sim::EnvConfig;
use pyo3::prelude::*;

/// The JSON of `sim::EnvConfig::default()`.
#[pyfunction]
pub fn default_env_config() -> PyResult<String> {
    serde_json::to_string(&EnvConfig::default()).map_err(|e| errors::error(e.to_string()))
}

/// The name of difficulty `number` (1-5) in the config JSON (`levels::Difficulty`'s serde
/// name, e.g. `"Hard"` for 5); the `levels` error for any other number.
#[pyfunction]
pub fn difficulty_name(number: i64) -> PyResult<String> {
    let n =
        u8::try_from(number).map_err(|_| errors::error(format!("difficulty must be 1-5, got {number}")))?;
    let d = Difficulty::from_number(n).map_err(errors::rust)?;
    match serde_json::to_value(d).map_err(|e| errors::error(e.to_string()))? {
        serde_json::Value::String(name) => Ok(name),
        other => Err(errors::error(format!(
            "difficulty serialised as {other}, not a name"
        ))),
    }
}

/// Parses and validates an `EnvConfig` from its JSON.
pub fn env_config(json: &str) -> PyResult<EnvConfig> {
    let config: EnvConfig =
        serde_json::from_str(json).map_err(|e| errors::error(format!("invalid env config: {e}")))?;
    config.validate().map_err(errors::rust)?;
    Ok(config)
}

/// The pixel layer for an egocentric and an optional top-down image size `(width, height)`;
/// `None` when neither is asked for. The render crate always renders the egocentric view, so
/// a top-down-only request renders it at its default size too.
pub fn pixel_config(
    egocentric: Option<(u32, u32)>,
    top_down: Option<(u32, u32)>,
) -> PyResult<Option<PixelConfig>> {
    if egocentric.is_none() && top_down.is_none() {
        return Ok(None);
    }
    let renderer = |(w, h): (u32, u32)| -> PyResult<RendererConfig> {
        let c = RendererConfig::with_size(w, h);
        c.validate().map_err(errors::rust)?;
        Ok(c)
    };
    Ok(Some(PixelConfig {
        egocentric: egocentric.map(renderer).transpose()?.unwrap_or_default(),
        top_down: top_down.map(renderer).transpose()?,
    }))
}

/// The seed of slot `slot`'s first episode after `VecEnv.reset(seed)` (`sim::slot_seed`); a
/// single `Env.reset(episode_seed(seed, i))` replays slot `i` exactly.
#[pyfunction]
pub fn episode_seed(seed: u64, slot: usize) -> u64 {
    mujoban_sim::slot_seed(seed, slot)
}

/// The seed of the episode after the one seeded `seed` (what auto-reset uses).
#[pyfunction]
pub fn next_episode_seed(seed: u64) -> u64 {
    mujoban_sim::next_episode_seed(seed)
}
