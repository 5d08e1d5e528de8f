//! One env slot of a DAgger run as its checkpoint stores it: the level, the steps taken, and
//! the positions the episode has entered with their counts (for a student rule that
//! remembers them).

use crate::planner::visits::Visits;
use mujoban_levels::State;
use serde::{Deserialize, Serialize};

#[derive(Serialize, Deserialize)]
pub(super) struct Slot {
    /// The level's text, at its start.
    pub(super) level: String,
    /// Steps taken in the episode.
    pub(super) steps: u32,
    /// The positions of the slot's episode so far, each entered once (checkpoints written
    /// before the rules counted entries; read only when `visits` is empty).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    seen: Vec<State>,
    /// The positions of the slot's episode so far with their entry counts, sorted so that
    /// the checkpoint is a function of the run.
    #[serde(default)]
    visits: Vec<(State, u32)>,
}

impl Slot {
    /// The slot of `level` after `steps` steps, having entered positions as `visits` says.
    pub(super) fn new(level: String, steps: u32, visits: &Visits) -> Slot {
        Slot {
            level,
            steps,
            seen: Vec::new(),
            visits: visits.sorted(),
        }
    }

    /// The slot's positions with their entry counts; a checkpoint from before the counts
    /// has each of its positions entered once.
    pub(super) fn visits(&self) -> Visits {
        if self.visits.is_empty() {
            self.seen.iter().map(|&p| (p, 1)).collect()
        } else {
            self.visits.iter().copied().collect()
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use mujoban_levels::Level;

    #[test]
    fn a_slot_keeps_its_entry_counts_and_reads_older_checkpoints_as_one_entry_each() {
        let level: Level = "#####\n#@$.#\n#####\n".parse().unwrap();
        let a = *level.state();
        let mut b = a;
        b.player += 1;
        let mut visits = Visits::starting_at(a);
        visits.enter(b);
        visits.enter(a);
        let slot = Slot::new(level.to_string(), 2, &visits);
        let json = serde_json::to_string(&slot).unwrap();
        assert!(!json.contains("\"seen\""), "{json}");
        let back: Slot = serde_json::from_str(&json).unwrap();
        assert_eq!(back.visits(), visits);
        let old = serde_json::to_string(&serde_json::json!({
            "level": level.to_string(),
            "steps": 2,
            "seen": [a, b],
        }))
        .unwrap();
        let old: Slot = serde_json::from_str(&old).unwrap();
        assert_eq!((old.visits().count(&a), old.visits().count(&b)), (1, 1));
    }
}
