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

/// A turn-based training loop (the MPO trainer, the planner's DAgger trainer): each turn is an
/// actor step or a learner step, chosen from counters only.
pub trait TrainingLoop {
    /// Env steps taken so far.
    fn env_steps(&self) -> u64;
    /// Whether the loop has a run folder to checkpoint into.
    fn has_run(&self) -> bool;
    /// The loop's checkpoint clock.
    fn schedule(&mut self) -> &mut CheckpointSchedule;
    /// Writes a checkpoint into the run folder.
    fn save_checkpoint(&mut self) -> crate::error::Result<()>;
    /// One turn.
    fn turn(&mut self) -> crate::error::Result<()>;
}

/// Runs `l` until `until` env steps or until `stop` is raised; with a run folder it
/// checkpoints when the schedule is due and when stopped.
pub fn drive(l: &mut impl TrainingLoop, until: u64, stop: &StopFlag) -> crate::error::Result<()> {
    while l.env_steps() < until {
        if stop.is_raised() {
            if l.has_run() {
                l.save_checkpoint()?;
            }
            break;
        }
        if l.has_run() && l.schedule().due() {
            l.save_checkpoint()?;
        }
        l.turn()?;
    }
    Ok(())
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
