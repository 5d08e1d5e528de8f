//! Which pushes an agent has completed, for writing them into perception's estimate
//! ([`Perception::moved_box`]): one slot's running instruction's push, and the count of
//! completed instructions that says when it is done.
//!
//! [`Perception::moved_box`]: super::Perception::moved_box

use super::Perception;
use mujoban_sim::Batch;
use mujoban_sim::config::ARENA_SIZE;
use mujoban_sim::instruction::{Goal, Instructions};

/// One slot's watch over its pushes (see the module docs).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct PushWatch {
    /// The running instruction's push: the box's cell and the cell it goes to (row-major).
    push: Option<(usize, usize)>,
    /// The slot's instructions issued and completed, as last counted.
    issued: u32,
    completed: u32,
}

impl PushWatch {
    /// A new episode, with the slot's counts as they stand.
    pub fn reset(&mut self, issued: u32, completed: u32) {
        *self = PushWatch {
            push: None,
            issued,
            completed,
        };
    }

    /// Notes the slot's issued count and running goal: when the count has moved, `goal` is
    /// the new instruction's, and its push (if any) is the one watched.
    pub fn issued(&mut self, issued: u32, goal: Option<&Goal>) {
        if issued != self.issued {
            self.issued = issued;
            let cell = |(r, c): (usize, usize)| r * ARENA_SIZE + c;
            self.push = goal.and_then(|g| g.push.map(|p| (cell(g.cell), cell(p.to_cell))));
        }
    }

    /// One step of the slot: at an episode's `first` step a [`PushWatch::reset`], else
    /// [`PushWatch::completed`]; the push to write, if one is done.
    pub fn step(&mut self, first: bool, issued: u32, completed: u32) -> Option<(usize, usize)> {
        if first {
            self.reset(issued, completed);
            return None;
        }
        self.completed(completed)
    }

    /// Notes the slot's completed count: when it has risen, the watched push (if any) is
    /// done and comes back as (from, to), once. A push that timed out never comes back.
    pub fn completed(&mut self, completed: u32) -> Option<(usize, usize)> {
        let done = completed > self.completed;
        self.completed = completed;
        if done { self.push.take() } else { None }
    }
}

/// Steps slot `i`'s watch (the `i`-th of `watches`) over `batch` and `instructions`, and
/// writes every push completed since the last step into `perception`'s estimate.
pub(crate) fn write_completed<'a>(
    watches: impl IntoIterator<Item = &'a mut PushWatch>,
    batch: &Batch,
    instructions: &Instructions,
    perception: &mut Perception,
) {
    for (i, watch) in watches.into_iter().enumerate() {
        let stats = instructions.stats(i);
        if let Some((from, to)) = watch.step(batch.is_first(i), stats.issued, stats.completed) {
            perception.moved_box(i, from, to);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use mujoban_sim::glam::Vec2;
    use mujoban_sim::instruction::{Instruction, Push};

    /// A goal pushing the box on (2, 3) east to (2, 4), or walking east to (2, 3).
    fn goal(push: bool) -> Goal {
        Goal {
            instruction: Instruction::East,
            from_cell: (2, 2),
            cell: (2, 3),
            target: Vec2::ZERO,
            push: push.then_some(Push {
                box_index: 0,
                to_cell: (2, 4),
                to: Vec2::ZERO,
            }),
            feasible: true,
        }
    }

    #[test]
    fn a_push_comes_back_once_when_completed_and_never_when_it_timed_out() {
        let n = ARENA_SIZE;
        let mut w = PushWatch::default();
        w.reset(0, 0);
        w.issued(1, Some(&goal(true)));
        assert_eq!(w.completed(0), None, "still running");
        assert_eq!(w.completed(1), Some((2 * n + 3, 2 * n + 4)));
        assert_eq!(w.completed(1), None, "once");
        // A push that timed out: the next issue replaces it, and a later completion (of a
        // walk) gives nothing.
        w.issued(2, Some(&goal(true)));
        w.issued(3, Some(&goal(false)));
        assert_eq!(w.completed(2), None);
        // The same issued count again is the same instruction: its push is kept.
        w.issued(4, Some(&goal(true)));
        w.issued(4, None);
        assert_eq!(w.completed(3), Some((2 * n + 3, 2 * n + 4)));
        // A new episode forgets the running push.
        w.issued(5, Some(&goal(true)));
        w.reset(0, 0);
        assert_eq!(w.completed(1), None);
    }
}
