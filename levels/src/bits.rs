//! A fixed-size bitset over the cells of a grid.
//!
//! Every board in this crate has at most [`MAX_CELLS`] cells (16 x 16, or e.g. 19 x 11 for
//! classic levels), so a set of cells fits in four machine words: copying, hashing and testing
//! membership cost a few instructions, which is what the solver, the generator and the abstract
//! environment need in their inner loops.

use serde::{Deserialize, Serialize};

/// The largest number of cells a grid may have (`width * height`).
pub const MAX_CELLS: usize = 256;

const WORDS: usize = MAX_CELLS / 64;

/// A set of cell indices in `0..MAX_CELLS`.
#[derive(Clone, Copy, PartialEq, Eq, Hash, Default, PartialOrd, Ord, Serialize, Deserialize)]
pub struct Bits([u64; WORDS]);

impl Bits {
    /// The empty set.
    pub const EMPTY: Bits = Bits([0; WORDS]);

    /// Whether `cell` is in the set.
    #[inline]
    pub fn contains(&self, cell: usize) -> bool {
        (self.0[cell >> 6] >> (cell & 63)) & 1 == 1
    }

    /// Adds `cell` to the set.
    #[inline]
    pub fn insert(&mut self, cell: usize) {
        self.0[cell >> 6] |= 1 << (cell & 63);
    }

    /// Removes `cell` from the set.
    #[inline]
    pub fn remove(&mut self, cell: usize) {
        self.0[cell >> 6] &= !(1 << (cell & 63));
    }

    /// Number of cells in the set.
    #[inline]
    pub fn len(&self) -> usize {
        self.0.iter().map(|w| w.count_ones() as usize).sum()
    }

    /// Whether the set is empty.
    #[inline]
    pub fn is_empty(&self) -> bool {
        self.0.iter().all(|&w| w == 0)
    }

    /// Cells in both sets.
    #[inline]
    pub fn and(&self, other: &Bits) -> Bits {
        let mut out = *self;
        for (o, b) in out.0.iter_mut().zip(other.0.iter()) {
            *o &= b;
        }
        out
    }

    /// Cells in either set.
    #[inline]
    pub fn or(&self, other: &Bits) -> Bits {
        let mut out = *self;
        for (o, b) in out.0.iter_mut().zip(other.0.iter()) {
            *o |= b;
        }
        out
    }

    /// Cells of `self` that are not in `other`.
    #[inline]
    pub fn and_not(&self, other: &Bits) -> Bits {
        let mut out = *self;
        for (o, b) in out.0.iter_mut().zip(other.0.iter()) {
            *o &= !b;
        }
        out
    }

    /// Whether every cell of `self` is in `other`.
    #[inline]
    pub fn is_subset(&self, other: &Bits) -> bool {
        self.and_not(other).is_empty()
    }

    /// The cells of the set in increasing order.
    pub fn iter(&self) -> BitsIter {
        BitsIter {
            words: self.0,
            word: 0,
        }
    }
}

impl std::fmt::Debug for Bits {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_set().entries(self.iter()).finish()
    }
}

impl FromIterator<usize> for Bits {
    fn from_iter<I: IntoIterator<Item = usize>>(iter: I) -> Self {
        let mut b = Bits::EMPTY;
        for c in iter {
            b.insert(c);
        }
        b
    }
}

/// Iterator over the cells of a [`Bits`], in increasing order.
pub struct BitsIter {
    words: [u64; WORDS],
    word: usize,
}

impl Iterator for BitsIter {
    type Item = usize;

    #[inline]
    fn next(&mut self) -> Option<usize> {
        while self.word < WORDS {
            let w = self.words[self.word];
            if w != 0 {
                let bit = w.trailing_zeros() as usize;
                self.words[self.word] = w & (w - 1);
                return Some(self.word * 64 + bit);
            }
            self.word += 1;
        }
        None
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn insert_remove_iterate_across_words() {
        let mut b = Bits::EMPTY;
        for c in [0, 63, 64, 130, 255] {
            b.insert(c);
        }
        assert_eq!(b.len(), 5);
        assert!(b.contains(130) && !b.contains(129));
        b.remove(63);
        assert_eq!(b.iter().collect::<Vec<_>>(), vec![0, 64, 130, 255]);
        let other: Bits = [64, 7].into_iter().collect();
        assert_eq!(b.and(&other).iter().collect::<Vec<_>>(), vec![64]);
        assert!(!other.is_subset(&b));
        assert!(b.and(&other).is_subset(&b));
    }
}
