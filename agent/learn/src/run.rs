//! Training runs on disk: one folder per run holding its resolved config (written before step
//! 0), the metrics as JSON lines, checkpoints written atomically, and plots.
//!
//! ```text
//! RUN_DIR/
//!   config.toml, config.json    the resolved config, before step 0
//!   metrics.jsonl               one JSON object per log call, names from [`Metric`]
//!   checkpoints/step-0000001200/  one complete checkpoint (networks, optimisers, duals,
//!                               replay with its RNG, counters); written as .tmp-* and renamed
//!   checkpoints/latest          the name of the newest complete checkpoint
//!   plots/curves.png            learning curves drawn by [`plot`]
//! ```

mod atomic;
mod checkpoint;
mod folder;
mod log;
mod metrics;
mod model_folder;
mod plot;
mod progress;
mod schedule;

pub use atomic::write_atomic;
pub use checkpoint::{CheckpointReader, CheckpointWriter};
pub use folder::RunDir;
pub use log::RunLog;
pub use metrics::{LineMark, Metric, MetricsLine, MetricsWriter, read_metrics};
pub use model_folder::{
    NET_FILE, WEIGHTS_FILE, ensure_shape, has_weights, load_config, load_weights, save_model,
};
pub use plot::{compare, plot};
pub use progress::Progress;
pub use schedule::{CheckpointSchedule, StopFlag, TrainingLoop, drive};
