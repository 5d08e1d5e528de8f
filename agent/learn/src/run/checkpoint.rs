//! Checkpoints: a folder of files written under a temporary name and renamed into place when
//! complete, then named in `checkpoints/latest` (itself written atomically). A crash leaves at
//! worst a stale `.tmp-*` folder, never a half checkpoint that `latest` points to.

use super::atomic::{sync_dir, write_atomic};
use super::folder::RunDir;
use crate::error::{Error, Result};
use burn::module::Module;
use burn::optim::ModuleOptimizer;
use serde::Serialize;
use serde::de::DeserializeOwned;
use std::path::{Path, PathBuf};

const LATEST: &str = "latest";

fn io(path: &Path) -> impl FnOnce(std::io::Error) -> Error + '_ {
    move |source| Error::Io {
        path: path.to_path_buf(),
        source,
    }
}

fn record(path: &Path) -> impl FnOnce(burn::store::RecordError) -> Error + '_ {
    move |e| Error::Record {
        path: path.to_path_buf(),
        reason: e.to_string(),
    }
}

/// Name of the checkpoint taken after `step` learner steps.
fn step_name(step: u64) -> String {
    format!("step-{step:010}")
}

/// A checkpoint being written. Add its parts, then [`commit`](CheckpointWriter::commit).
#[derive(Debug)]
pub struct CheckpointWriter {
    checkpoints: PathBuf,
    tmp: PathBuf,
    name: String,
}

impl CheckpointWriter {
    /// Starts the checkpoint of learner step `step` in `run`.
    pub fn begin(run: &RunDir, step: u64) -> Result<CheckpointWriter> {
        let checkpoints = run.checkpoints();
        let name = step_name(step);
        let tmp = checkpoints.join(format!(".tmp-{name}"));
        if tmp.exists() {
            std::fs::remove_dir_all(&tmp).map_err(io(&tmp))?;
        }
        std::fs::create_dir_all(&tmp).map_err(io(&tmp))?;
        Ok(CheckpointWriter {
            checkpoints,
            tmp,
            name,
        })
    }

    /// Where part `name` goes (for parts written by their own writers).
    pub fn path(&self, name: &str) -> PathBuf {
        self.tmp.join(name)
    }

    /// Saves a module's parameters (burnpack, with the parameter ids that optimiser states
    /// are keyed by) as `name.bpk`.
    pub fn module<M: Module>(&self, name: &str, module: &M) -> Result<()> {
        let path = self.path(&format!("{name}.bpk"));
        module.clone().save_file(&path).map_err(record(&path))
    }

    /// Saves an optimiser's state as `name.bpk`.
    pub fn optimizer(&self, name: &str, optimizer: &ModuleOptimizer) -> Result<()> {
        let path = self.path(&format!("{name}.bpk"));
        optimizer.save(&path).map_err(record(&path))
    }

    /// Saves raw bytes as `name`.
    pub fn bytes(&self, name: &str, bytes: &[u8]) -> Result<()> {
        let path = self.path(name);
        std::fs::write(&path, bytes).map_err(io(&path))
    }

    /// Saves a value as `name.json`.
    pub fn json<T: Serialize>(&self, name: &str, value: &T) -> Result<()> {
        let path = self.path(&format!("{name}.json"));
        let text = serde_json::to_vec_pretty(value).map_err(|e| Error::Parse {
            path: path.clone(),
            reason: e.to_string(),
        })?;
        std::fs::write(&path, text).map_err(io(&path))
    }

    /// Flushes every part, renames the folder into place, points `latest` at it and deletes
    /// all but the newest `keep` (at least 1) checkpoints. Returns the checkpoint's folder.
    pub fn commit(self, keep: usize) -> Result<PathBuf> {
        for entry in std::fs::read_dir(&self.tmp).map_err(io(&self.tmp))? {
            let p = entry.map_err(io(&self.tmp))?.path();
            std::fs::File::open(&p)
                .and_then(|f| f.sync_all())
                .map_err(io(&p))?;
        }
        sync_dir(&self.tmp);
        let dest = self.checkpoints.join(&self.name);
        if dest.exists() {
            std::fs::remove_dir_all(&dest).map_err(io(&dest))?;
        }
        std::fs::rename(&self.tmp, &dest).map_err(io(&dest))?;
        sync_dir(&self.checkpoints);
        write_atomic(&self.checkpoints.join(LATEST), self.name.as_bytes())?;
        let mut all: Vec<String> = std::fs::read_dir(&self.checkpoints)
            .map_err(io(&self.checkpoints))?
            .filter_map(|e| e.ok()?.file_name().into_string().ok())
            .filter(|n| n.starts_with("step-"))
            .collect();
        all.sort();
        let drop = all.len().saturating_sub(keep.max(1));
        for old in &all[..drop] {
            let p = self.checkpoints.join(old);
            std::fs::remove_dir_all(&p).map_err(io(&p))?;
        }
        Ok(dest)
    }
}

/// A complete checkpoint, opened for reading.
#[derive(Clone, Debug)]
pub struct CheckpointReader {
    dir: PathBuf,
    step: u64,
}

impl CheckpointReader {
    /// The checkpoint `latest` names, or `None` if the run has none yet.
    pub fn latest(run: &RunDir) -> Result<Option<CheckpointReader>> {
        let latest = run.checkpoints().join(LATEST);
        if !latest.exists() {
            return Ok(None);
        }
        let name = std::fs::read_to_string(&latest).map_err(io(&latest))?;
        let step = name
            .trim()
            .strip_prefix("step-")
            .and_then(|s| s.parse().ok())
            .ok_or_else(|| Error::Checkpoint {
                what: latest.display().to_string(),
                reason: format!("names {name:?}, not a step-N checkpoint"),
            })?;
        let dir = run.checkpoints().join(name.trim());
        if !dir.is_dir() {
            return Err(Error::Checkpoint {
                what: dir.display().to_string(),
                reason: "named by latest but missing".into(),
            });
        }
        Ok(Some(CheckpointReader { dir, step }))
    }

    /// The learner step the checkpoint was taken at.
    pub fn step(&self) -> u64 {
        self.step
    }

    /// Where part `name` lies.
    pub fn path(&self, name: &str) -> PathBuf {
        self.dir.join(name)
    }

    /// Loads `name.bpk` into `module` (same architecture), restoring its parameter ids.
    pub fn module<M: Module>(&self, name: &str, module: M) -> Result<M> {
        let path = self.path(&format!("{name}.bpk"));
        module.try_load_file(&path).map_err(record(&path))
    }

    /// Loads `name.bpk` into a fresh optimiser of the same kind.
    pub fn optimizer(&self, name: &str, optimizer: ModuleOptimizer) -> Result<ModuleOptimizer> {
        let path = self.path(&format!("{name}.bpk"));
        optimizer.load(&path).map_err(record(&path))
    }

    /// Reads part `name` as bytes.
    pub fn bytes(&self, name: &str) -> Result<Vec<u8>> {
        let path = self.path(name);
        std::fs::read(&path).map_err(io(&path))
    }

    /// Reads `name.json`.
    pub fn json<T: DeserializeOwned>(&self, name: &str) -> Result<T> {
        let path = self.path(&format!("{name}.json"));
        let bytes = std::fs::read(&path).map_err(io(&path))?;
        serde_json::from_slice(&bytes).map_err(|e| Error::Parse {
            path,
            reason: e.to_string(),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use burn::optim::{AdamConfig, GradientsParams};
    use burn::prelude::*;

    #[test]
    fn commit_points_latest_and_prunes() {
        let run = RunDir::create(crate::run::folder::tests::scratch("ckpt").join("run")).unwrap();
        assert!(CheckpointReader::latest(&run).unwrap().is_none());
        for step in [10u64, 20, 30] {
            let w = CheckpointWriter::begin(&run, step).unwrap();
            w.json("counters", &step).unwrap();
            w.commit(2).unwrap();
        }
        let r = CheckpointReader::latest(&run).unwrap().unwrap();
        assert_eq!((r.step(), r.json::<u64>("counters").unwrap()), (30, 30));
        let mut names: Vec<_> = std::fs::read_dir(run.checkpoints())
            .unwrap()
            .map(|e| e.unwrap().file_name().into_string().unwrap())
            .collect();
        names.sort();
        assert_eq!(names, vec!["latest", "step-0000000020", "step-0000000030"]);
        // An interrupted write leaves latest alone.
        let w = CheckpointWriter::begin(&run, 40).unwrap();
        w.json("counters", &40u64).unwrap();
        drop(w);
        assert_eq!(CheckpointReader::latest(&run).unwrap().unwrap().step(), 30);
    }

    /// A module and its Adam state saved and loaded take the same next step, bit for bit.
    #[test]
    fn module_and_optimizer_round_trip_exactly() {
        let dev = Device::flex().autodiff();
        let mut net = burn::nn::LinearConfig::new(3, 2).init(&dev);
        let mut opt: ModuleOptimizer = AdamConfig::new().init();
        let x = Tensor::<2>::from_floats([[1.0, -2.0, 0.5]], &dev);
        let step = |net: burn::nn::Linear, opt: &mut ModuleOptimizer| {
            let loss = net.forward(x.clone()).square().sum();
            let g = GradientsParams::from_grads(loss.backward(), &net);
            opt.step(1e-2, net, g)
        };
        for _ in 0..3 {
            net = step(net, &mut opt);
        }
        let run = RunDir::create(crate::run::folder::tests::scratch("ckpt-net").join("run")).unwrap();
        let w = CheckpointWriter::begin(&run, 3).unwrap();
        w.module("policy", &net).unwrap();
        w.optimizer("policy_opt", &opt).unwrap();
        w.commit(1).unwrap();
        let r = CheckpointReader::latest(&run).unwrap().unwrap();
        let fresh = burn::nn::LinearConfig::new(3, 2).init(&dev);
        let net2 = r.module("policy", fresh).unwrap();
        let mut opt2 = r.optimizer("policy_opt", AdamConfig::new().init()).unwrap();
        let a = step(net, &mut opt).weight.val().into_data();
        let b = step(net2, &mut opt2).weight.val().into_data();
        assert_eq!(a, b);
    }
}
