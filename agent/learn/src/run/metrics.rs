//! Metrics as JSON lines with a fixed set of names: every line is one flat object with the
//! counters `learner_steps`, `env_steps`, `wall_s` and some of the names of [`Metric`].

use crate::error::{Error, Result};
use serde_json::{Map, Value};
use std::collections::BTreeMap;
use std::io::{BufRead, Write};
use std::path::{Path, PathBuf};

/// The names a run may log (one definition, used by the writer, the reader and the plots).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Metric {
    /// Undiscounted return of finished training episodes (mean over those since the last log).
    EpisodeReturn,
    /// Length of finished training episodes, in env steps.
    EpisodeLength,
    /// Share of finished training episodes that succeeded (solved / reached the goal).
    Success,
    /// Return of evaluation episodes (seeds with bit 63 set).
    EvalReturn,
    /// Success rate of evaluation episodes.
    EvalSuccess,
    /// Critic loss (mean squared TD error).
    LossCritic,
    /// MPO policy loss `L_pi`.
    LossPolicy,
    /// MPO temperature loss `L_eta`.
    LossTemperature,
    /// MPO multipliers' loss `L_alpha`.
    LossAlpha,
    /// Temperature eta.
    Temperature,
    /// Mean (or categorical) KL multiplier.
    AlphaMean,
    /// Standard-deviation KL multiplier.
    AlphaStd,
    /// Mean (or categorical) KL between target and online policy.
    KlMean,
    /// Standard-deviation KL between target and online policy.
    KlStd,
    /// KL of the E-step weights from their prior.
    KlQ,
    /// Mean Q of the replayed actions.
    QMean,
    /// Global gradient norm of the critic before clipping.
    GradNormCritic,
    /// Global gradient norm of the policy before clipping.
    GradNormPolicy,
    /// Environment steps per second of wall time since the last log.
    EnvStepsPerS,
    /// Learner steps per second of wall time since the last log.
    LearnerStepsPerS,
    /// Cross-entropy of the policy against the teacher's labels (imitation, DAgger).
    LossImitation,
    /// Share of labelled states where the policy's greedy action is one the teacher names.
    TeacherAgreement,
    /// Continuous MPO beside a teacher: the cosine between the E-step's improvement (the
    /// weighted mean of the sampled actions minus the target's mean) and the teacher's
    /// correction (its label minus the target's mean), averaged over states. Positive where
    /// the critic ranks actions the way the teacher does.
    TeacherCosine,
    /// Share of actor steps on which the teacher's action was executed (DAgger's beta).
    TeacherShare,
    /// Share of finished training episodes that ended in a deadlock (no solution left).
    Deadlock,
    /// The planner's dead head: binary cross-entropy against the teacher's deadlock bits.
    LossDead,
    /// The dead head: share of the moves the teacher knows to be dead that it calls dead.
    DeadRecall,
    /// The dead head: share of the moves it calls dead that the teacher knows to be dead.
    DeadPrecision,
    /// The controller's DAgger run: the student's instructions completed over those issued,
    /// both counted within the logging window (so a window can exceed 1 when instructions
    /// issued in an earlier window complete in it).
    InstructionCompletion,
    /// Mean control steps of the student's completed instructions.
    InstructionSteps,
    /// The completion predictor's loss (weighted binary cross-entropy).
    LossCompletion,
    /// Precision of the completion predictor on the steps the actors visited.
    CompletionPrecision,
    /// Recall of the completion predictor on the steps the actors visited.
    CompletionRecall,
    /// Perception's loss (the layers' cross-entropies summed).
    LossPerception,
    /// Perception: share of wall cells right, on frames at least 100 env steps into an episode.
    WallAccuracy,
    /// Perception: share of target cells right, on the same frames.
    TargetAccuracy,
    /// Perception: share of box cells right, on the same frames.
    BoxAccuracy,
    /// Perception: share of those frames with the walker's cell right.
    AgentAccuracy,
    /// Perception: share of those frames with the whole abstract state right.
    ExactState,
}

impl Metric {
    /// Every metric, in the order plots draw them.
    pub const ALL: [Metric; 39] = [
        Metric::EpisodeReturn,
        Metric::EpisodeLength,
        Metric::Success,
        Metric::EvalReturn,
        Metric::EvalSuccess,
        Metric::LossCritic,
        Metric::LossPolicy,
        Metric::LossTemperature,
        Metric::LossAlpha,
        Metric::Temperature,
        Metric::AlphaMean,
        Metric::AlphaStd,
        Metric::KlMean,
        Metric::KlStd,
        Metric::KlQ,
        Metric::QMean,
        Metric::GradNormCritic,
        Metric::GradNormPolicy,
        Metric::EnvStepsPerS,
        Metric::LearnerStepsPerS,
        Metric::LossImitation,
        Metric::TeacherAgreement,
        Metric::TeacherCosine,
        Metric::TeacherShare,
        Metric::Deadlock,
        Metric::LossDead,
        Metric::DeadRecall,
        Metric::DeadPrecision,
        Metric::InstructionCompletion,
        Metric::InstructionSteps,
        Metric::LossCompletion,
        Metric::CompletionPrecision,
        Metric::CompletionRecall,
        Metric::LossPerception,
        Metric::WallAccuracy,
        Metric::TargetAccuracy,
        Metric::BoxAccuracy,
        Metric::AgentAccuracy,
        Metric::ExactState,
    ];

    /// The name in the JSON lines.
    pub fn name(self) -> &'static str {
        match self {
            Metric::EpisodeReturn => "episode_return",
            Metric::EpisodeLength => "episode_length",
            Metric::Success => "success",
            Metric::EvalReturn => "eval_return",
            Metric::EvalSuccess => "eval_success",
            Metric::LossCritic => "loss_critic",
            Metric::LossPolicy => "loss_policy",
            Metric::LossTemperature => "loss_temperature",
            Metric::LossAlpha => "loss_alpha",
            Metric::Temperature => "temperature",
            Metric::AlphaMean => "alpha_mean",
            Metric::AlphaStd => "alpha_std",
            Metric::KlMean => "kl_mean",
            Metric::KlStd => "kl_std",
            Metric::KlQ => "kl_q",
            Metric::QMean => "q_mean",
            Metric::GradNormCritic => "grad_norm_critic",
            Metric::GradNormPolicy => "grad_norm_policy",
            Metric::EnvStepsPerS => "env_steps_per_s",
            Metric::LearnerStepsPerS => "learner_steps_per_s",
            Metric::LossImitation => "loss_imitation",
            Metric::TeacherAgreement => "teacher_agreement",
            Metric::TeacherCosine => "teacher_cosine",
            Metric::TeacherShare => "teacher_share",
            Metric::Deadlock => "deadlock",
            Metric::LossDead => "loss_dead",
            Metric::DeadRecall => "dead_recall",
            Metric::DeadPrecision => "dead_precision",
            Metric::InstructionCompletion => "instruction_completion",
            Metric::InstructionSteps => "instruction_steps",
            Metric::LossCompletion => "loss_completion",
            Metric::CompletionPrecision => "completion_precision",
            Metric::CompletionRecall => "completion_recall",
            Metric::LossPerception => "loss_perception",
            Metric::WallAccuracy => "wall_accuracy",
            Metric::TargetAccuracy => "target_accuracy",
            Metric::BoxAccuracy => "box_accuracy",
            Metric::AgentAccuracy => "agent_accuracy",
            Metric::ExactState => "exact_state",
        }
    }

    /// The metric called `name`, if it is one.
    pub fn from_name(name: &str) -> Option<Metric> {
        Metric::ALL.into_iter().find(|m| m.name() == name)
    }
}

/// One line of `metrics.jsonl`.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct MetricsLine {
    /// Learner steps done when the line was written.
    pub learner_steps: u64,
    /// Environment steps done (summed over the batch).
    pub env_steps: u64,
    /// Wall time since the run started (summed over resumed sessions), seconds.
    pub wall_s: f64,
    /// The values logged.
    pub values: BTreeMap<Metric, f64>,
}

/// Where a metrics window began: the counters and the wall clock of the previous line. Kept
/// in a trainer's checkpointed window (flattened, as `env_steps_at`, `learner_steps_at` and
/// `wall_at`), so rates continue across a resume.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct LineMark {
    /// Env steps at the previous line.
    pub env_steps_at: u64,
    /// Learner steps at the previous line.
    pub learner_steps_at: u64,
    /// Wall seconds at the previous line.
    pub wall_at: f64,
}

impl MetricsLine {
    /// A line at these counters with the env and learner steps per second since `mark`
    /// (none when no time has passed); `mark` moves to this line.
    pub fn since(mark: &mut LineMark, env_steps: u64, learner_steps: u64, wall_s: f64) -> MetricsLine {
        let mut line = MetricsLine {
            learner_steps,
            env_steps,
            wall_s,
            ..MetricsLine::default()
        };
        let dt = wall_s - mark.wall_at;
        if dt > 0.0 {
            let v = &mut line.values;
            v.insert(Metric::EnvStepsPerS, (env_steps - mark.env_steps_at) as f64 / dt);
            v.insert(
                Metric::LearnerStepsPerS,
                (learner_steps - mark.learner_steps_at) as f64 / dt,
            );
        }
        *mark = LineMark {
            env_steps_at: env_steps,
            learner_steps_at: learner_steps,
            wall_at: wall_s,
        };
        line
    }
}

/// Appends lines to a run's `metrics.jsonl`.
#[derive(Debug)]
pub struct MetricsWriter {
    path: PathBuf,
    file: std::fs::File,
}

fn io(path: &Path) -> impl FnOnce(std::io::Error) -> Error + '_ {
    move |source| Error::Io {
        path: path.to_path_buf(),
        source,
    }
}

impl MetricsWriter {
    /// Opens `path` for appending. When resuming from a checkpoint of learner step
    /// `resume_from`, lines logged after it (by the interrupted session) are dropped first, so
    /// the file reads as one uninterrupted run.
    pub fn open(path: &Path, resume_from: Option<u64>) -> Result<MetricsWriter> {
        if let Some(step) = resume_from
            && path.exists()
        {
            let kept: Vec<MetricsLine> = read_metrics(path)?
                .into_iter()
                .filter(|l| l.learner_steps <= step)
                .collect();
            let mut text = String::new();
            for l in &kept {
                text.push_str(&to_json(l));
                text.push('\n');
            }
            super::atomic::write_atomic(path, text.as_bytes())?;
        }
        let file = std::fs::OpenOptions::new()
            .create(true)
            .append(true)
            .open(path)
            .map_err(io(path))?;
        Ok(MetricsWriter {
            path: path.to_path_buf(),
            file,
        })
    }

    /// Writes one line (non-finite values are written as `null`).
    pub fn write(&mut self, line: &MetricsLine) -> Result<()> {
        let mut text = to_json(line);
        text.push('\n');
        self.file.write_all(text.as_bytes()).map_err(io(&self.path))?;
        self.file.flush().map_err(io(&self.path))
    }
}

fn to_json(line: &MetricsLine) -> String {
    let mut obj = Map::new();
    obj.insert("learner_steps".into(), line.learner_steps.into());
    obj.insert("env_steps".into(), line.env_steps.into());
    obj.insert("wall_s".into(), line.wall_s.into());
    for (m, v) in &line.values {
        let v = serde_json::Number::from_f64(*v)
            .map(Value::Number)
            .unwrap_or(Value::Null);
        obj.insert(m.name().into(), v);
    }
    Value::Object(obj).to_string()
}

/// Reads every line of a `metrics.jsonl`; unknown names are an error (the set is fixed).
pub fn read_metrics(path: &Path) -> Result<Vec<MetricsLine>> {
    let file = std::fs::File::open(path).map_err(io(path))?;
    let mut out = Vec::new();
    for (i, line) in std::io::BufReader::new(file).lines().enumerate() {
        let line = line.map_err(io(path))?;
        if line.trim().is_empty() {
            continue;
        }
        let bad = |reason: String| Error::Parse {
            path: path.to_path_buf(),
            reason: format!("line {}: {reason}", i + 1),
        };
        let obj: Map<String, Value> = serde_json::from_str(&line).map_err(|e| bad(e.to_string()))?;
        let mut l = MetricsLine::default();
        for (k, v) in obj {
            match k.as_str() {
                "learner_steps" => l.learner_steps = v.as_u64().ok_or_else(|| bad("learner_steps".into()))?,
                "env_steps" => l.env_steps = v.as_u64().ok_or_else(|| bad("env_steps".into()))?,
                "wall_s" => l.wall_s = v.as_f64().unwrap_or(f64::NAN),
                name => {
                    let m = Metric::from_name(name).ok_or_else(|| bad(format!("unknown metric {name:?}")))?;
                    l.values.insert(m, v.as_f64().unwrap_or(f64::NAN));
                }
            }
        }
        out.push(l);
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_are_unique_and_round_trip() {
        let mut names: Vec<_> = Metric::ALL.iter().map(|m| m.name()).collect();
        names.sort();
        names.dedup();
        assert_eq!(names.len(), Metric::ALL.len());
        for m in Metric::ALL {
            assert_eq!(Metric::from_name(m.name()), Some(m));
        }
    }

    #[test]
    fn lines_round_trip_and_resume_truncates() {
        let path = crate::run::folder::tests::scratch("metrics").join("metrics.jsonl");
        let mut w = MetricsWriter::open(&path, None).unwrap();
        for step in [10u64, 20, 30] {
            let mut l = MetricsLine {
                learner_steps: step,
                env_steps: step * 4,
                wall_s: step as f64 / 10.0,
                ..Default::default()
            };
            l.values.insert(Metric::LossCritic, 1.0 / step as f64);
            l.values.insert(Metric::Success, 0.5);
            w.write(&l).unwrap();
        }
        drop(w);
        let lines = read_metrics(&path).unwrap();
        assert_eq!(lines.len(), 3);
        assert_eq!(lines[1].values[&Metric::LossCritic], 0.05);
        MetricsWriter::open(&path, Some(20)).unwrap();
        let kept = read_metrics(&path).unwrap();
        assert_eq!(kept, lines[..2].to_vec());
        std::fs::write(
            &path,
            "{\"learner_steps\":1,\"env_steps\":1,\"wall_s\":0,\"bogus\":1}\n",
        )
        .unwrap();
        assert!(
            read_metrics(&path).is_err(),
            "names outside the fixed set are refused"
        );
    }

    #[test]
    fn rates_are_taken_since_the_mark_which_then_moves() {
        let mut mark = LineMark::default();
        let first = MetricsLine::since(&mut mark, 400, 10, 2.0);
        assert_eq!(first.values[&Metric::EnvStepsPerS], 200.0);
        assert_eq!(first.values[&Metric::LearnerStepsPerS], 5.0);
        assert_eq!(
            (mark.env_steps_at, mark.learner_steps_at, mark.wall_at),
            (400, 10, 2.0)
        );
        let second = MetricsLine::since(&mut mark, 1_000, 40, 4.0);
        assert_eq!(second.values[&Metric::EnvStepsPerS], 300.0);
        assert_eq!(second.values[&Metric::LearnerStepsPerS], 15.0);
        let instant = MetricsLine::since(&mut mark, 1_000, 40, 4.0);
        assert!(instant.values.is_empty(), "no rates when no time has passed");
        let json = serde_json::to_value(mark).unwrap();
        assert_eq!(json["wall_at"], 4.0, "the checkpointed names stay");
    }
}
