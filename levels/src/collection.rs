//! A level collection: a Boxoban split directory (or any folder of level files) loaded once,
//! indexed, and sampled uniformly by seed.
//!
//! Boxoban (deepmind/boxoban-levels) ships `unfiltered/{train,valid,test}`, `medium/{train,
//! valid}` and `hard`; each folder holds files of 1000 levels (`; N` header, 10 rows, blank
//! line). Users point at their copy with a path or the `MUJOBAN_BOXOBAN_DIR` variable; the
//! project ships no dataset. Files are parsed in parallel and kept in name order, so level `i`
//! is the same on every machine.

use crate::error::{Error, Result};
use crate::level::Level;
use crate::text::{NamedLevel, parse_levels};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;
use std::path::{Path, PathBuf};

/// Environment variable naming the default Boxoban split directory.
pub const BOXOBAN_DIR_VAR: &str = "MUJOBAN_BOXOBAN_DIR";

/// An indexed set of levels.
#[derive(Clone, Debug)]
pub struct Collection {
    levels: Vec<Level>,
    /// (file, number of levels in it), in index order.
    files: Vec<(PathBuf, usize)>,
}

impl Collection {
    /// Loads every `.txt` file of `dir` (not recursively), in file-name order; `dir` may also
    /// be a single level file.
    pub fn load(dir: &Path) -> Result<Collection> {
        let parsed = parse_files(dir)?;
        let total = parsed.iter().map(|(_, l)| l.len()).sum();
        let mut levels = Vec::with_capacity(total);
        let mut files = Vec::with_capacity(parsed.len());
        for (path, file_levels) in parsed {
            files.push((path, file_levels.len()));
            levels.extend(file_levels.into_iter().map(|n| n.level));
        }
        Ok(Collection { levels, files })
    }

    /// Every level of `dir` (a level file, or the `.txt` files of a directory in name order)
    /// with its name, for tools that print names.
    pub fn load_named(dir: &Path) -> Result<Vec<NamedLevel>> {
        Ok(parse_files(dir)?.into_iter().flat_map(|(_, l)| l).collect())
    }

    /// Loads `path` if given, else the directory named by `MUJOBAN_BOXOBAN_DIR`.
    pub fn from_env_or(path: Option<&Path>) -> Result<Collection> {
        match path {
            Some(p) => Collection::load(p),
            None => match std::env::var_os(BOXOBAN_DIR_VAR) {
                Some(dir) => Collection::load(Path::new(&dir)),
                None => Err(Error::NoBoxobanDir),
            },
        }
    }

    /// A collection of the given levels (e.g. generated ones).
    pub fn from_levels(levels: Vec<Level>) -> Result<Collection> {
        if levels.is_empty() {
            return Err(Error::Empty(PathBuf::from("<levels>")));
        }
        let files = vec![(PathBuf::from("<levels>"), levels.len())];
        Ok(Collection { levels, files })
    }

    /// Number of levels.
    pub fn len(&self) -> usize {
        self.levels.len()
    }

    /// Always false: a collection holds at least one level.
    pub fn is_empty(&self) -> bool {
        self.levels.is_empty()
    }

    /// The level with global index `i` (file order, then order within the file).
    pub fn get(&self, i: usize) -> Option<&Level> {
        self.levels.get(i)
    }

    /// All levels in index order.
    pub fn levels(&self) -> &[Level] {
        &self.levels
    }

    /// The file a global index comes from, and the level's position in that file.
    pub fn locate(&self, mut i: usize) -> Option<(&Path, usize)> {
        for (path, n) in &self.files {
            if i < *n {
                return Some((path, i));
            }
            i -= n;
        }
        None
    }

    /// Draws an index uniformly from `0..len()` (every level, the last included) with a
    /// ChaCha8 stream seeded by `seed`, and returns it with its level.
    pub fn sample(&self, seed: u64) -> (usize, &Level) {
        let i = ChaCha8Rng::seed_from_u64(seed).random_range(0..self.levels.len());
        (i, &self.levels[i])
    }
}

/// Parses `dir` (a file, or the `.txt` files of a directory in name order) in parallel; an
/// error if it holds no level.
fn parse_files(dir: &Path) -> Result<Vec<(PathBuf, Vec<NamedLevel>)>> {
    let io = |source| Error::Io {
        path: dir.to_path_buf(),
        source,
    };
    let mut paths: Vec<PathBuf> = if dir.is_file() {
        vec![dir.to_path_buf()]
    } else {
        std::fs::read_dir(dir)
            .map_err(io)?
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| p.is_file() && p.extension().is_some_and(|e| e == "txt"))
            .collect()
    };
    paths.sort();
    let parsed: Vec<(PathBuf, Vec<NamedLevel>)> = paths
        .into_par_iter()
        .map(|path| {
            let text = std::fs::read_to_string(&path).map_err(|source| Error::Io {
                path: path.clone(),
                source,
            })?;
            let levels = parse_levels(&text, &path.display().to_string())?;
            Ok((path, levels))
        })
        .collect::<Result<_>>()?;
    if parsed.iter().all(|(_, l)| l.is_empty()) {
        return Err(Error::Empty(dir.to_path_buf()));
    }
    Ok(parsed)
}
