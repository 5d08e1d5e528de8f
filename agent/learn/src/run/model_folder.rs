//! A learned module's model folder, the one layout every module ships in (`models/<module>/`)
//! and every run writes (`RUN_DIR/model/`): the network's shape as TOML ([`NET_FILE`]) and its
//! float32 weights as a burnpack ([`WEIGHTS_FILE`]), each written atomically.

use crate::error::{Error, Result};
use burn::module::Module;
use serde::Serialize;
use serde::de::DeserializeOwned;
use std::path::Path;

/// File of the network's shape inside a model folder.
pub const NET_FILE: &str = "net.toml";
/// File of the weights inside a model folder (burnpack, float32).
pub const WEIGHTS_FILE: &str = "weights.bpk";

/// Whether `dir` holds weights (a trained module).
pub fn has_weights(dir: &Path) -> bool {
    dir.join(WEIGHTS_FILE).exists()
}

/// The network shape saved in `dir`.
pub fn load_config<C: DeserializeOwned>(dir: &Path) -> Result<C> {
    let net = dir.join(NET_FILE);
    let text = std::fs::read_to_string(&net).map_err(|source| Error::Io {
        path: net.clone(),
        source,
    })?;
    toml::from_str(&text).map_err(|e| Error::Parse {
        path: net,
        reason: e.to_string(),
    })
}

/// Checks that `dir` holds a network of the shape `expected` (its [`NET_FILE`]), the test a
/// run makes before it starts from a model folder's weights; `field` names the setting that
/// pointed at `dir`.
pub fn ensure_shape<C: DeserializeOwned + PartialEq>(
    dir: &Path,
    expected: &C,
    field: &'static str,
) -> Result<()> {
    let saved: C = load_config(dir)?;
    if saved == *expected {
        Ok(())
    } else {
        Err(Error::Config {
            field,
            value: dir.display().to_string(),
            reason: "holds a network of another shape than [task.net]",
        })
    }
}

/// `model` (built from the shape of [`load_config`]) with the weights saved in `dir`.
pub fn load_weights<M: Module>(dir: &Path, model: M) -> Result<M> {
    let weights = dir.join(WEIGHTS_FILE);
    model.try_load_file(&weights).map_err(|e| Error::Record {
        path: weights,
        reason: e.to_string(),
    })
}

/// Writes `config` and `model`'s weights into `dir` (created if missing), each atomically.
pub fn save_model<C: Serialize, M: Module>(dir: &Path, config: &C, model: &M) -> Result<()> {
    std::fs::create_dir_all(dir).map_err(|source| Error::Io {
        path: dir.to_path_buf(),
        source,
    })?;
    let text = toml::to_string(config).map_err(|e| Error::Parse {
        path: dir.join(NET_FILE),
        reason: e.to_string(),
    })?;
    super::write_atomic(&dir.join(NET_FILE), text.as_bytes())?;
    let tmp = dir.join(format!(".{WEIGHTS_FILE}.tmp"));
    model.clone().save_file(&tmp).map_err(|e| Error::Record {
        path: tmp.clone(),
        reason: e.to_string(),
    })?;
    let dest = dir.join(WEIGHTS_FILE);
    std::fs::rename(&tmp, &dest).map_err(|source| Error::Io { path: dest, source })
}
