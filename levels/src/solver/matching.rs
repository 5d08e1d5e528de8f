//! Minimum-cost perfect matching of boxes to targets (the Hungarian method), the solver's
//! admissible lower bound: every box needs at least its push distance to the target it ends
//! on, and each target takes one box.

/// Cost at or above which an assignment counts as impossible.
pub const INFINITE: u32 = 1 << 20;

/// Reusable buffers for [`Matcher::min_cost`], sized for `n` boxes.
#[derive(Clone, Debug)]
pub struct Matcher {
    n: usize,
    u: Vec<i64>,
    v: Vec<i64>,
    p: Vec<usize>,
    way: Vec<usize>,
    minv: Vec<i64>,
    used: Vec<bool>,
}

impl Matcher {
    /// Buffers for an `n x n` problem.
    pub fn new(n: usize) -> Matcher {
        Matcher {
            n,
            u: vec![0; n + 1],
            v: vec![0; n + 1],
            p: vec![0; n + 1],
            way: vec![0; n + 1],
            minv: vec![0; n + 1],
            used: vec![false; n + 1],
        }
    }

    /// The minimum total of `cost(row, col)` over perfect matchings of rows to columns, or
    /// `None` if every matching uses a cost of at least `INFINITE` (2^20).
    pub fn min_cost(&mut self, cost: impl Fn(usize, usize) -> u32) -> Option<u32> {
        let n = self.n;
        let big = i64::MAX / 4;
        self.u.fill(0);
        self.v.fill(0);
        self.p.fill(0);
        self.way.fill(0);
        // Rows and columns are 1-based inside; p[j] is the row matched to column j.
        for i in 1..=n {
            self.p[0] = i;
            let mut j0 = 0;
            self.minv.fill(big);
            self.used.fill(false);
            loop {
                self.used[j0] = true;
                let i0 = self.p[j0];
                let mut delta = big;
                let mut j1 = 0;
                for j in 1..=n {
                    if self.used[j] {
                        continue;
                    }
                    let c = cost(i0 - 1, j - 1).min(INFINITE) as i64;
                    let cur = c - self.u[i0] - self.v[j];
                    if cur < self.minv[j] {
                        self.minv[j] = cur;
                        self.way[j] = j0;
                    }
                    if self.minv[j] < delta {
                        delta = self.minv[j];
                        j1 = j;
                    }
                }
                for j in 0..=n {
                    if self.used[j] {
                        self.u[self.p[j]] += delta;
                        self.v[j] -= delta;
                    } else {
                        self.minv[j] -= delta;
                    }
                }
                j0 = j1;
                if self.p[j0] == 0 {
                    break;
                }
            }
            loop {
                let j1 = self.way[j0];
                self.p[j0] = self.p[j1];
                j0 = j1;
                if j0 == 0 {
                    break;
                }
            }
        }
        let mut total: u32 = 0;
        for j in 1..=n {
            let c = cost(self.p[j] - 1, j - 1);
            if c >= INFINITE {
                return None;
            }
            total += c;
        }
        Some(total)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn brute(m: &[Vec<u32>]) -> Option<u32> {
        fn go(m: &[Vec<u32>], row: usize, used: &mut Vec<bool>) -> u32 {
            if row == m.len() {
                return 0;
            }
            let mut best = u32::MAX;
            for c in 0..m.len() {
                if !used[c] && m[row][c] < INFINITE {
                    used[c] = true;
                    let rest = go(m, row + 1, used);
                    if rest != u32::MAX {
                        best = best.min(m[row][c] + rest);
                    }
                    used[c] = false;
                }
            }
            best
        }
        let b = go(m, 0, &mut vec![false; m.len()]);
        (b != u32::MAX).then_some(b)
    }

    #[test]
    fn agrees_with_brute_force() {
        let mut x: u64 = 12345;
        let mut next = || {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            x
        };
        for trial in 0..300 {
            let n = 1 + trial % 5;
            let m: Vec<Vec<u32>> = (0..n)
                .map(|_| {
                    (0..n)
                        .map(|_| {
                            if next() % 5 == 0 {
                                INFINITE
                            } else {
                                (next() % 20) as u32
                            }
                        })
                        .collect()
                })
                .collect();
            let got = Matcher::new(n).min_cost(|r, c| m[r][c]);
            assert_eq!(got, brute(&m), "matrix {m:?}");
        }
    }
}
