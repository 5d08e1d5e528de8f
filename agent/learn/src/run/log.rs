//! What every trainer keeps beside its learning: the run folder (if any), the metrics file,
//! the progress bar and the wall clock summed over the sessions of a run.

use super::checkpoint::CheckpointReader;
use super::folder::RunDir;
use super::metrics::{MetricsLine, MetricsWriter};
use super::progress::Progress;
use crate::error::{Error, Result};
use std::time::Instant;

/// A trainer's run bookkeeping.
#[derive(Debug)]
pub struct RunLog {
    run: Option<RunDir>,
    metrics: Option<MetricsWriter>,
    progress: Option<Progress>,
    session: Instant,
    wall_before: f64,
    budget: u64,
}

impl RunLog {
    /// The log of a new run over `budget` env steps: metrics into `run` from step 0 (a folder
    /// that already holds a checkpoint is refused: it is resumed instead), a progress bar if
    /// `progress`, the wall clock at 0. Without a run folder nothing is written.
    pub fn start(run: Option<RunDir>, budget: u64, progress: bool) -> Result<RunLog> {
        let metrics = match &run {
            Some(r) => {
                if CheckpointReader::latest(r)?.is_some() {
                    return Err(Error::Checkpoint {
                        what: r.root().display().to_string(),
                        reason: "this run already has checkpoints; resume it instead".into(),
                    });
                }
                Some(MetricsWriter::open(&r.metrics(), Some(0))?)
            }
            None => None,
        };
        Ok(RunLog {
            run,
            metrics,
            progress: progress.then(|| Progress::new(budget, 0)),
            session: Instant::now(),
            wall_before: 0.0,
            budget,
        })
    }

    /// The latest checkpoint of `run`, which a resume needs.
    pub fn latest_checkpoint(run: &RunDir) -> Result<CheckpointReader> {
        CheckpointReader::latest(run)?.ok_or_else(|| Error::Checkpoint {
            what: run.root().display().to_string(),
            reason: "no checkpoint to resume from".into(),
        })
    }

    /// Turns this log (of a trainer built without a run folder) into that of `run` resumed
    /// from `checkpoint`: metrics lines written after it are dropped, the wall clock continues
    /// from `wall_before` (the checkpoint's) and the bar from `done` env steps.
    pub fn resume(
        &mut self,
        run: RunDir,
        checkpoint: &CheckpointReader,
        wall_before: f64,
        done: u64,
    ) -> Result<()> {
        self.metrics = Some(MetricsWriter::open(&run.metrics(), Some(checkpoint.step()))?);
        self.run = Some(run);
        self.progress = self.progress.is_some().then(|| Progress::new(self.budget, done));
        self.session = Instant::now();
        self.wall_before = wall_before;
        Ok(())
    }

    /// The run folder, if the run has one.
    pub fn run(&self) -> Option<&RunDir> {
        self.run.as_ref()
    }

    /// Seconds of training over all sessions of the run.
    pub fn wall(&self) -> f64 {
        self.wall_before + self.session.elapsed().as_secs_f64()
    }

    /// Appends `line` to the metrics (nothing without a run folder).
    pub fn write(&mut self, line: &MetricsLine) -> Result<()> {
        match &mut self.metrics {
            Some(m) => m.write(line),
            None => Ok(()),
        }
    }

    /// Moves the progress bar to `env_steps` with the status `message` builds (called only
    /// when there is a bar).
    pub fn progress(&self, env_steps: u64, message: impl FnOnce() -> String) {
        if let Some(p) = &self.progress {
            p.update(env_steps, message());
        }
    }

    /// Leaves the progress bar's final state on screen.
    pub fn finish(&self) {
        if let Some(p) = &self.progress {
            p.finish();
        }
    }
}
