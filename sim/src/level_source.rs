//! Turning a [`LevelSource`] into one 10x10 level per episode seed.
//!
//! Files are read once when the environment is built (through
//! [`mujoban_levels::Collection`]); each reset then only picks, or generates with
//! [`mujoban_levels::generate`].

use crate::config::{ARENA_SIZE, LevelSource};
use crate::error::{Error, Result};
use mujoban_levels::{Collection, Difficulty, Level, parse_levels};
use std::path::Path;

/// Mixed into the episode seed before sampling or generating a level, so that the level and the
/// spawn heading (drawn from the plain seed) are independent streams.
const LEVEL_STREAM: u64 = 0x6c65_7665_6c73_0001;

/// The levels an environment draws from.
#[derive(Clone, Debug)]
pub enum LevelPool {
    /// Generated on demand from the episode seed.
    Generated(Difficulty),
    /// A fixed collection (already padded to 10x10), sampled uniformly by the episode seed.
    List(Collection),
}

impl LevelPool {
    /// Reads the levels of `source` (files are read here, once) and pads them to 10x10.
    pub fn new(source: &LevelSource) -> Result<LevelPool> {
        let collection = match source {
            LevelSource::Generated { difficulty } => {
                return Ok(LevelPool::Generated(*difficulty));
            }
            LevelSource::Inline { text } => {
                let levels = parse_levels(text, "inline").map_err(|source| Error::Levels {
                    path: "inline".into(),
                    source,
                })?;
                Collection::from_levels(levels.into_iter().map(|n| n.level).collect())?
            }
            LevelSource::File { path } => load(path)?,
            LevelSource::Boxoban { dir } => load(dir)?,
        };
        let padded = collection
            .levels()
            .iter()
            .map(|l| pad(l, "level"))
            .collect::<Result<Vec<_>>>()?;
        Ok(LevelPool::List(Collection::from_levels(padded)?))
    }

    /// The level of the episode with this seed, padded to 10x10.
    pub fn pick(&self, seed: u64) -> Result<Level> {
        match self {
            LevelPool::Generated(d) => pad(&mujoban_levels::generate(*d, seed ^ LEVEL_STREAM)?, "generated"),
            LevelPool::List(c) => Ok(c.sample(seed ^ LEVEL_STREAM).1.clone()),
        }
    }
}

fn load(path: &Path) -> Result<Collection> {
    Collection::load(path).map_err(|source| Error::Levels {
        path: path.to_path_buf(),
        source,
    })
}

/// Pads a level to the 10x10 arena, or says why it cannot be.
pub fn pad(level: &Level, name: &str) -> Result<Level> {
    if level.width() == ARENA_SIZE && level.height() == ARENA_SIZE {
        return Ok(level.clone());
    }
    level.padded(ARENA_SIZE, ARENA_SIZE).map_err(|e| Error::BadLevel {
        name: name.to_string(),
        reason: format!("cannot pad to {ARENA_SIZE}x{ARENA_SIZE}: {e}"),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn generated_levels_are_10x10_and_seeded() {
        for d in Difficulty::ALL {
            let pool = LevelPool::new(&LevelSource::Generated { difficulty: d }).unwrap();
            let l = pool.pick(3).unwrap();
            assert_eq!((l.width(), l.height()), (10, 10));
            assert_eq!(l, pool.pick(3).unwrap());
        }
    }

    #[test]
    fn small_inline_levels_are_padded() {
        let text = "#####\n#@$.#\n#####\n";
        let pool = LevelPool::new(&LevelSource::Inline { text: text.into() }).unwrap();
        let l = pool.pick(0).unwrap();
        assert_eq!((l.width(), l.height()), (10, 10));
    }
}
