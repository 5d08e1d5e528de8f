//! How often one attempt has been in each position: what the remembering decoding rules
//! ([`Greedy::remembers`](super::net::Greedy::remembers)) read to prefer the moves that lead
//! somewhere new, and, when every move leads back, the one that leads to the position met
//! least often.

use mujoban_levels::State;
use std::collections::HashMap;

/// The positions one attempt has been in, each with the number of times it was entered.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Visits {
    counts: HashMap<State, u32>,
}

impl Visits {
    /// No position met yet.
    pub fn new() -> Visits {
        Visits::default()
    }

    /// An attempt that starts in `start` (met once).
    pub fn starting_at(start: State) -> Visits {
        let mut visits = Visits::new();
        visits.enter(start);
        visits
    }

    /// Records one more entry into `state`; whether it had been met before.
    pub fn enter(&mut self, state: State) -> bool {
        let count = self.counts.entry(state).or_insert(0);
        *count += 1;
        *count > 1
    }

    /// How many times the attempt has entered `state` (0 if never).
    pub fn count(&self, state: &State) -> u32 {
        self.counts.get(state).copied().unwrap_or(0)
    }

    /// Forgets every position (a new attempt).
    pub fn clear(&mut self) {
        self.counts.clear();
    }

    /// Every position met with its count, sorted by position (a stable order for
    /// checkpoints).
    pub fn sorted(&self) -> Vec<(State, u32)> {
        let mut v: Vec<(State, u32)> = self.counts.iter().map(|(s, &c)| (*s, c)).collect();
        v.sort_unstable_by_key(|&(s, _)| (s.player, s.boxes));
        v
    }
}

impl FromIterator<(State, u32)> for Visits {
    fn from_iter<I: IntoIterator<Item = (State, u32)>>(iter: I) -> Visits {
        Visits {
            counts: iter.into_iter().filter(|&(_, c)| c > 0).collect(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use mujoban_levels::Level;

    #[test]
    fn counts_entries_and_says_when_a_position_comes_back() {
        let level: Level = "#####\n#@$.#\n#####\n".parse().unwrap();
        let a = *level.state();
        let mut b = a;
        b.player += 1;
        let mut visits = Visits::starting_at(a);
        assert_eq!((visits.count(&a), visits.count(&b)), (1, 0));
        assert!(!visits.enter(b));
        assert!(visits.enter(a));
        assert!(visits.enter(a));
        assert_eq!((visits.count(&a), visits.count(&b)), (3, 1));
        let back: Visits = visits.sorted().into_iter().collect();
        assert_eq!(back, visits);
        visits.clear();
        assert_eq!(visits.count(&a), 0);
    }
}
