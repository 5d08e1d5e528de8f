//! A ring buffer of rows with named fixed-width `f32` columns: the storage under both replays,
//! with an exact binary save and load for checkpoints.

use crate::error::{Error, Result};
use serde::{Deserialize, Serialize};
use std::io::{Read, Write};

/// First bytes of a saved table.
const MAGIC: &[u8; 8] = b"MJREPLAY";

/// Name and width (values per row) of one column.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub(crate) struct ColumnSpec {
    pub name: String,
    pub width: usize,
}

/// The ring buffer. Row `i` of column `c` is `data[c][i * width .. (i + 1) * width]`.
#[derive(Clone, Debug)]
pub(crate) struct Table {
    columns: Vec<ColumnSpec>,
    data: Vec<Vec<f32>>,
    capacity: usize,
    len: usize,
    next: usize,
}

#[derive(Serialize, Deserialize)]
struct Header {
    columns: Vec<ColumnSpec>,
    capacity: usize,
    len: usize,
    next: usize,
}

impl Table {
    pub fn new(columns: Vec<ColumnSpec>, capacity: usize) -> Table {
        let data = columns.iter().map(|_| Vec::new()).collect();
        Table {
            columns,
            data,
            capacity,
            len: 0,
            next: 0,
        }
    }

    pub fn len(&self) -> usize {
        self.len
    }

    /// Writes one row (one slice per column, in column order), overwriting the oldest row once
    /// the table is full.
    pub fn push(&mut self, row: &[&[f32]]) {
        assert_eq!(row.len(), self.columns.len(), "one slice per column");
        for ((col, data), values) in self.columns.iter().zip(&mut self.data).zip(row) {
            assert_eq!(values.len(), col.width, "width of column {}", col.name);
            if self.len < self.capacity {
                data.extend_from_slice(values);
            } else {
                data[self.next * col.width..(self.next + 1) * col.width].copy_from_slice(values);
            }
        }
        self.next = (self.next + 1) % self.capacity;
        self.len = (self.len + 1).min(self.capacity);
    }

    /// Appends row `i` of column `c` to `out`.
    pub fn gather(&self, c: usize, i: usize, out: &mut Vec<f32>) {
        let w = self.columns[c].width;
        out.extend_from_slice(&self.data[c][i * w..(i + 1) * w]);
    }

    pub fn save(&self, w: &mut impl Write) -> std::io::Result<()> {
        let header = Header {
            columns: self.columns.clone(),
            capacity: self.capacity,
            len: self.len,
            next: self.next,
        };
        let json = serde_json::to_vec(&header).map_err(std::io::Error::other)?;
        w.write_all(MAGIC)?;
        w.write_all(&(json.len() as u64).to_le_bytes())?;
        w.write_all(&json)?;
        for data in &self.data {
            let mut bytes = Vec::with_capacity(data.len() * 4);
            for v in data {
                bytes.extend_from_slice(&v.to_le_bytes());
            }
            w.write_all(&bytes)?;
        }
        Ok(())
    }

    /// Reads a table saved by [`Table::save`]; its columns must be `expected`.
    pub fn load(r: &mut impl Read, expected: &[ColumnSpec], what: &str) -> Result<Table> {
        let bad = |reason: String| Error::Checkpoint {
            what: what.to_string(),
            reason,
        };
        let io = |e: std::io::Error| bad(e.to_string());
        let mut magic = [0u8; 8];
        r.read_exact(&mut magic).map_err(io)?;
        if &magic != MAGIC {
            return Err(bad("not a replay file".into()));
        }
        let mut n = [0u8; 8];
        r.read_exact(&mut n).map_err(io)?;
        let mut json = vec![0u8; u64::from_le_bytes(n) as usize];
        r.read_exact(&mut json).map_err(io)?;
        let h: Header = serde_json::from_slice(&json).map_err(|e| bad(e.to_string()))?;
        if h.columns != expected || h.len > h.capacity || h.next >= h.capacity.max(1) {
            return Err(bad(format!(
                "layout {:?} does not match {:?}",
                h.columns, expected
            )));
        }
        let mut data = Vec::with_capacity(h.columns.len());
        for col in &h.columns {
            let mut bytes = vec![0u8; h.len * col.width * 4];
            r.read_exact(&mut bytes).map_err(io)?;
            data.push(
                bytes
                    .chunks_exact(4)
                    .map(|b| f32::from_le_bytes([b[0], b[1], b[2], b[3]]))
                    .collect(),
            );
        }
        Ok(Table {
            columns: h.columns,
            data,
            capacity: h.capacity,
            len: h.len,
            next: h.next,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn spec() -> Vec<ColumnSpec> {
        vec![
            ColumnSpec {
                name: "a".into(),
                width: 2,
            },
            ColumnSpec {
                name: "b".into(),
                width: 1,
            },
        ]
    }

    #[test]
    fn ring_overwrites_oldest_and_round_trips() {
        let mut t = Table::new(spec(), 3);
        for i in 0..5 {
            let x = i as f32;
            t.push(&[&[x, -x], &[x * 10.0]]);
        }
        assert_eq!(t.len(), 3);
        let mut out = Vec::new();
        t.gather(0, 0, &mut out); // slot 0 now holds row 3
        assert_eq!(out, vec![3.0, -3.0]);
        let mut bytes = Vec::new();
        t.save(&mut bytes).unwrap();
        let u = Table::load(&mut bytes.as_slice(), &spec(), "test").unwrap();
        assert_eq!((u.len, u.next, &u.data), (t.len, t.next, &t.data));
        let wrong = vec![ColumnSpec {
            name: "a".into(),
            width: 3,
        }];
        assert!(Table::load(&mut bytes.as_slice(), &wrong, "test").is_err());
    }
}
