//! A progress bar for training (indicatif): env steps done of the budget, with the rate and
//! the time left. It draws only on a terminal, so tests and logs stay clean.

use indicatif::{ProgressBar, ProgressStyle};

/// The training progress bar.
#[derive(Debug)]
pub struct Progress {
    bar: ProgressBar,
}

impl Progress {
    /// A bar over `total` env steps, starting at `done` (a resumed run).
    pub fn new(total: u64, done: u64) -> Progress {
        let bar = ProgressBar::new(total);
        let style = ProgressStyle::with_template(
            "{elapsed_precise} [{bar:30}] {pos}/{len} env steps  {per_sec}  ETA {eta}  {msg}",
        )
        .expect("the template is valid")
        .progress_chars("=> ");
        bar.set_style(style);
        bar.set_position(done);
        bar.reset_eta();
        Progress { bar }
    }

    /// Moves the bar to `env_steps` with a short status message (e.g. the last return).
    pub fn update(&self, env_steps: u64, message: impl Into<std::borrow::Cow<'static, str>>) {
        self.bar.set_position(env_steps);
        self.bar.set_message(message);
    }

    /// Leaves the final state on screen.
    pub fn finish(&self) {
        self.bar.finish();
    }
}
