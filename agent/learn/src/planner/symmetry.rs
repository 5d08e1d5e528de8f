//! The eight symmetries of the square grid (quarter turns and mirror images) acting on abstract
//! states and on distributions over `Action::ALL`. Sokoban's rules do not change under them,
//! so a labelled position seen through a symmetry is another correctly labelled position: the
//! DAgger learner draws one at random for every sample (`dagger.augment`).

use super::teacher::Deadlocks;
use mujoban_levels::encoding::CHANNELS;
use mujoban_levels::{Action, Direction};

/// One of the eight symmetries: `turns` quarter turns clockwise, then, if `mirror`, the
/// columns reversed.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Symmetry {
    turns: u8,
    mirror: bool,
}

impl Symmetry {
    /// The symmetries, the identity first.
    pub const ALL: [Symmetry; 8] = {
        let mut all = [Symmetry {
            turns: 0,
            mirror: false,
        }; 8];
        let mut i = 0;
        while i < 8 {
            all[i] = Symmetry {
                turns: (i % 4) as u8,
                mirror: i >= 4,
            };
            i += 1;
        }
        all
    };

    /// The `i`-th of [`Symmetry::ALL`] (`i` taken modulo 8).
    pub fn nth(i: usize) -> Symmetry {
        Symmetry::ALL[i % 8]
    }

    /// Where cell `(row, col)` of an `n x n` grid goes.
    pub fn cell(self, n: usize, (row, col): (usize, usize)) -> (usize, usize) {
        let (mut r, mut c) = (row, col);
        for _ in 0..self.turns {
            (r, c) = (c, n - 1 - r);
        }
        if self.mirror {
            c = n - 1 - c;
        }
        (r, c)
    }

    /// Where a step in direction `d` goes (the same map applied to the step's vector).
    pub fn direction(self, d: Direction) -> Direction {
        let (mut dr, mut dc) = d.delta();
        for _ in 0..self.turns {
            (dr, dc) = (dc, -dr);
        }
        if self.mirror {
            dc = -dc;
        }
        Direction::ALL
            .into_iter()
            .find(|d| d.delta() == (dr, dc))
            .expect("a unit step maps to a unit step")
    }

    /// Where action `a` goes ("stay" stays).
    pub fn action(self, a: Action) -> Action {
        a.direction()
            .map_or(Action::Stay, |d| Action::from_direction(self.direction(d)))
    }

    /// Writes the image of the `n x n` abstract state `src` (`[n, n, CHANNELS]` row-major, as
    /// `levels::encoding::encode` writes it) to `dst`, the same size.
    pub fn state(self, n: usize, src: &[u8], dst: &mut [u8]) {
        debug_assert_eq!(src.len(), n * n * CHANNELS);
        debug_assert_eq!(dst.len(), src.len());
        for row in 0..n {
            for col in 0..n {
                let (r, c) = self.cell(n, (row, col));
                let (from, to) = ((row * n + col) * CHANNELS, (r * n + c) * CHANNELS);
                dst[to..to + CHANNELS].copy_from_slice(&src[from..from + CHANNELS]);
            }
        }
    }

    /// The image of a distribution over `Action::ALL`: the mass of `a` moves to
    /// `self.action(a)`.
    pub fn distribution(self, p: &[f32]) -> [f32; Action::COUNT] {
        let mut out = [0.0; Action::COUNT];
        for a in Action::ALL {
            out[self.action(a).index()] = p[a.index()];
        }
        out
    }

    /// The image of a move's deadlock bits: the bits of `a` move to `self.action(a)`.
    pub fn deadlocks(self, d: Deadlocks) -> Deadlocks {
        let mut out = Deadlocks::default();
        for a in Action::ALL {
            let to = self.action(a).index();
            out.known |= (d.is_known(a) as u8) << to;
            out.dead |= (d.is_dead(a) as u8) << to;
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::planner::{Label, Teacher};
    use mujoban_levels::encoding::{AbstractView, encode};
    use mujoban_levels::solver::Solver;
    use mujoban_levels::{Difficulty, generator};

    #[test]
    fn the_eight_are_distinct_and_keep_neighbours_neighbours() {
        let n = 5;
        let images: Vec<Vec<(usize, usize)>> = Symmetry::ALL
            .iter()
            .map(|s| (0..n * n).map(|i| s.cell(n, (i / n, i % n))).collect())
            .collect();
        for (i, a) in images.iter().enumerate() {
            for b in &images[i + 1..] {
                assert_ne!(a, b, "two symmetries map the cells alike");
            }
        }
        // A step from a cell maps to the mapped step from the mapped cell.
        for s in Symmetry::ALL {
            for d in Direction::ALL {
                let (dr, dc) = d.delta();
                let (r, c) = s.cell(n, (2, 2));
                let (r2, c2) = s.cell(n, ((2 + dr) as usize, (2 + dc) as usize));
                assert_eq!(
                    (r2 as isize - r as isize, c2 as isize - c as isize),
                    s.direction(d).delta()
                );
            }
            assert_eq!(s.action(Action::Stay), Action::Stay);
        }
        let quarter = Symmetry::nth(1);
        assert_eq!(
            quarter.action(Action::North),
            Action::East,
            "a clockwise quarter turn"
        );
    }

    #[test]
    fn the_teachers_label_of_an_image_is_the_image_of_its_label() {
        // A real hard level and its eight images: the solver labels each image with the mapped
        // distribution of the original's label.
        let level = generator::generate(Difficulty::Hard, 5)
            .unwrap()
            .padded(10, 10)
            .unwrap();
        let n = 10;
        let mut src = vec![0u8; n * n * CHANNELS];
        encode(level.grid(), level.state(), &mut src);
        let teacher = Teacher::new(200_000);
        let label = |bytes: &[u8]| {
            let (grid, state) = AbstractView::new(bytes, n, n).unwrap().decode().unwrap();
            match teacher.label(&Solver::new(&grid), &state) {
                Label::Actions(p, d) => (p, d),
                other => panic!("{other:?}"),
            }
        };
        let original = label(&src);
        let mut dst = vec![0u8; src.len()];
        for s in Symmetry::ALL {
            s.state(n, &src, &mut dst);
            assert_eq!(
                label(&dst),
                (s.distribution(&original.0), s.deadlocks(original.1)),
                "{s:?}"
            );
        }
    }
}
