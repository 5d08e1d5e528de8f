//! When to checkpoint: every N minutes of wall time and whenever asked (the command line sets
//! the [`StopFlag`] from its Ctrl-C handler; the loop then checkpoints and stops).

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

/// A flag another thread (a signal handler) raises to ask for a checkpoint and a clean stop.
#[derive(Clone, Debug, Default)]
pub struct StopFlag(Arc<AtomicBool>);

impl StopFlag {
    /// A lowered flag.
    pub fn new() -> StopFlag {
        StopFlag::default()
    }

    /// Raises the flag.
    pub fn raise(&self) {
        self.0.store(true, Ordering::SeqCst);
    }

    /// Whether the flag was raised.
    pub fn is_raised(&self) -> bool {
        self.0.load(Ordering::SeqCst)
    }
}

/// A wall-clock checkpoint period. Checkpoint timing never changes what is computed, only
/// where a resumed run starts from.
#[derive(Clone, Debug)]
pub struct CheckpointSchedule {
    every: Option<Duration>,
    last: Instant,
}

impl CheckpointSchedule {
    /// Every `minutes` (0 or less: only on demand).
    pub fn every_minutes(minutes: f64) -> CheckpointSchedule {
        CheckpointSchedule {
            every: (minutes > 0.0 && minutes.is_finite()).then(|| Duration::from_secs_f64(minutes * 60.0)),
            last: Instant::now(),
        }
    }

    /// Whether a checkpoint is due now; if so the clock restarts.
    pub fn due(&mut self) -> bool {
        match self.every {
            Some(every) if self.last.elapsed() >= every => {
                self.last = Instant::now();
                true
            }
            _ => false,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn flag_and_schedule() {
        let f = StopFlag::new();
        let g = f.clone();
        assert!(!f.is_raised());
        g.raise();
        assert!(f.is_raised());
        let mut never = CheckpointSchedule::every_minutes(0.0);
        assert!(!never.due());
        let mut always = CheckpointSchedule::every_minutes(1e-9);
        std::thread::sleep(Duration::from_millis(1));
        assert!(always.due());
    }
}
