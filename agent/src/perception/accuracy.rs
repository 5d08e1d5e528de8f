//! Perception's accuracy on evaluation seeds: the classical agent plays each level while the
//! perception module watches (it reads the same egocentric frames and poses it would read in
//! a learned agent), and its estimate is compared with the true abstract state at control
//! step 100 of every episode (issue 13's protocol; at the episode's last step before its end
//! when it ends sooner) and on every frame from step 100 on. At step 100 the cells are also
//! split by whether they were ever in the camera's field of view on a frame perception read
//! (occlusion aside), and by whether they were ever in sight (in view with no true wall in
//! between): what was never in sight can only be inferred, not seen.

use super::decode::Decode;
use super::explore::{Explore, ExploringPlanner};
use super::geometry::{cells_in_view, hidden_by_walls, walls_of};
use super::look_around::LookAround;
use super::module::{Perception, PerceptionActing};
use super::net::{CELLS, PerceptionNet};
use super::push_watch::{self, PushWatch};
use super::trainer::AccuracyCounts;
use crate::classical::classical_agent;
use crate::error::{Error, Result};
use crate::eval::{EvalConfig, Observed, eval_seed, run_episodes};
use crate::modular::ModularAgent;
use crate::oracle::OraclePlanner;
use crate::scripted::ScriptedController;
use mujoban_levels::{AbstractView, CHANNELS, Channel, Difficulty};
use mujoban_render::{PixelConfig, PixelVecEnv};
use mujoban_sim::config::ARENA_SIZE;
use mujoban_sim::{EnvConfig, LevelSource, TimeLimit, VecEnv};
use serde::{Deserialize, Serialize};
use std::time::Instant;

/// A comparison waiting to be committed: estimate, truth, and the cells in view and in sight
/// by then.
type Pending = (Vec<u8>, Vec<u8>, [bool; CELLS], [bool; CELLS]);

/// The control step at which the headline accuracy is taken.
pub const MEASURE_STEP: u32 = 100;

/// Step-100 frames per difficulty whose maps the report keeps ([`StepMaps`]).
pub const MAPS_KEPT: usize = 4;

/// One frame at step 100 as maps, one string per row: the true state, perception's estimate
/// (both in the standard level format), and what the camera had shown of each cell by then:
/// `o` in sight, `x` in the field of view but behind a wall of the true level, `.` never in
/// the field of view.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct StepMaps {
    /// The true abstract state.
    pub truth: Vec<String>,
    /// Perception's estimate.
    pub estimate: Vec<String>,
    /// What the camera had shown of each cell.
    pub sight: Vec<String>,
}

impl StepMaps {
    fn new(estimate: &[u8], truth: &[u8], seen: &[bool; CELLS], sighted: &[bool; CELLS]) -> StepMaps {
        let rows = |s: &[u8]| AbstractView::padded(s).expect("a 10x10 abstract state").rows();
        let sight = (0..ARENA_SIZE)
            .map(|r| {
                (0..ARENA_SIZE)
                    .map(|c| {
                        let k = r * ARENA_SIZE + c;
                        match (sighted[k], seen[k]) {
                            (true, _) => 'o',
                            (false, true) => 'x',
                            (false, false) => '.',
                        }
                    })
                    .collect()
            })
            .collect();
        StepMaps {
            truth: rows(truth),
            estimate: rows(estimate),
            sight,
        }
    }
}

/// Accuracy on one difficulty.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct DifficultyAccuracy {
    /// The difficulty.
    pub difficulty: Difficulty,
    /// Episodes played.
    pub episodes: usize,
    /// One frame per episode: step 100, or the last step before the episode ended.
    pub at_step: AccuracyCounts,
    /// Every frame from step 100 on.
    pub after: AccuracyCounts,
    /// Episodes that ended before step 100 (measured at their last step).
    pub ended_early: usize,
    /// The frames of `at_step`, cell by cell, split by whether the cell was in view on some
    /// frame perception read so far.
    pub at_step_by_view: ViewSplit,
    /// The same frames split by whether the cell was in sight on some frame read so far: in
    /// view with no wall of the true level in between ([`hidden_by_walls`]).
    #[serde(default)]
    pub at_step_by_sight: ViewSplit,
    /// The first [`MAPS_KEPT`] frames of `at_step` as maps, in the order they were measured.
    #[serde(default)]
    pub maps: Vec<StepMaps>,
}

impl DifficultyAccuracy {
    /// Adds the frame of an episode's step 100 (or its last step): `seen` and `sighted` mark
    /// the cells that had been in view and in sight.
    fn measure(&mut self, estimate: &[u8], truth: &[u8], seen: &[bool; CELLS], sighted: &[bool; CELLS]) {
        self.at_step.add(estimate, truth);
        self.at_step_by_view.add(estimate, truth, seen);
        self.at_step_by_sight.add(estimate, truth, sighted);
        if self.maps.len() < MAPS_KEPT {
            self.maps.push(StepMaps::new(estimate, truth, seen, sighted));
        }
    }
}

/// Per-cell accuracy split by whether the cell has been in view.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct ViewSplit {
    /// Cells that have been in view (summed over frames).
    pub seen: u64,
    /// Cells that have not.
    pub unseen: u64,
    /// Per layer (`Channel` order), seen cells right.
    pub seen_right: [u64; CHANNELS],
    /// Per layer, unseen cells right.
    pub unseen_right: [u64; CHANNELS],
}

impl ViewSplit {
    /// Adds one frame; `seen` marks the cells that have been in view.
    pub fn add(&mut self, estimate: &[u8], truth: &[u8], seen: &[bool; CELLS]) {
        for (c, &was) in seen.iter().enumerate() {
            let (count, right) = if was {
                (&mut self.seen, &mut self.seen_right)
            } else {
                (&mut self.unseen, &mut self.unseen_right)
            };
            *count += 1;
            for ch in 0..CHANNELS {
                right[ch] += (estimate[c * CHANNELS + ch] == truth[c * CHANNELS + ch]) as u64;
            }
        }
    }

    /// Share of cells that have been in view.
    pub fn seen_share(&self) -> Option<f64> {
        let all = self.seen + self.unseen;
        (all > 0).then(|| self.seen as f64 / all as f64)
    }

    /// Layer `ch`'s accuracy on seen (`true`) or unseen cells.
    pub fn accuracy(&self, ch: Channel, seen: bool) -> Option<f64> {
        let (count, right) = if seen {
            (self.seen, &self.seen_right)
        } else {
            (self.unseen, &self.unseen_right)
        };
        (count > 0).then(|| right[ch.index()] as f64 / count as f64)
    }
}

/// Which [`ViewSplit`] of a difficulty's figures a report table shows.
type SplitOf = fn(&DifficultyAccuracy) -> &ViewSplit;

/// The result of [`perception_accuracy`].
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct AccuracyReport {
    /// Per difficulty, in the order asked.
    pub difficulties: Vec<DifficultyAccuracy>,
    /// The rule that read the logits.
    pub decode: Decode,
    /// When and how long the classical agent looked around.
    pub look_around: LookAround,
    /// Whether perception read cells hidden behind its estimate's walls as out of view.
    #[serde(default)]
    pub occlusion: bool,
    /// How much the classical agent explored first (over the true state's floor).
    #[serde(default)]
    pub explore: Explore,
    /// Whether the classical agent's completed pushes were written into the estimate
    /// ([`Perception::moved_box`]).
    #[serde(default)]
    pub remember_pushes: bool,
    /// Episode limit, control steps.
    pub time_limit: u32,
    /// Wall-clock seconds.
    pub wall_seconds: f64,
}

/// Plays `episodes` evaluation episodes (bit 63 seeds, as `mujoban eval`) of each difficulty
/// with the classical agent (looking around as `acting.look_around` says, and exploring
/// first as `acting.explore` says: the oracle planner then waits, see [`ExploringPlanner`]), each at most
/// `time_limit` control steps, on `batch` slots, and measures `net`'s estimates, read as
/// `acting` says (its decode rule and occlusion); `progress` is called after each episode.
pub fn perception_accuracy(
    net: &PerceptionNet,
    acting: PerceptionActing,
    difficulties: &[Difficulty],
    episodes: usize,
    time_limit: u32,
    batch: usize,
    progress: &(dyn Fn() + Sync),
) -> Result<AccuracyReport> {
    if episodes == 0 || difficulties.is_empty() || batch == 0 || time_limit <= MEASURE_STEP {
        return Err(Error::Config(format!(
            "perception accuracy: need episodes, difficulties, a batch and a time limit above {MEASURE_STEP} steps"
        )));
    }
    let t0 = Instant::now();
    let eval = EvalConfig {
        episodes,
        ..EvalConfig::default()
    };
    let mut out = Vec::with_capacity(difficulties.len());
    for &difficulty in difficulties {
        let env_config = EnvConfig {
            level: LevelSource::Generated { difficulty },
            time_limit: TimeLimit::from_steps(time_limit)?,
            ..EnvConfig::default()
        };
        let slots = batch.min(episodes);
        let env = PixelVecEnv::new(VecEnv::new(env_config, slots)?, &PixelConfig::default())?;
        let seeds: Vec<u64> = (0..episodes)
            .map(|i| eval_seed(&eval, Some(difficulty), i))
            .collect();
        let mut perception = Perception::new(net.clone(), acting.decode).with_occlusion(acting.occlusion);
        // Per slot, the running instruction's push, for `acting.remember_pushes`.
        let mut pushes = vec![PushWatch::default(); slots];
        let mut result = DifficultyAccuracy {
            difficulty,
            episodes,
            at_step: AccuracyCounts::default(),
            after: AccuracyCounts::default(),
            ended_early: 0,
            at_step_by_view: ViewSplit::default(),
            at_step_by_sight: ViewSplit::default(),
            maps: Vec::new(),
        };
        // Per slot, the cells in view (and those in sight) on some frame perception read this
        // episode.
        let mut seen: Vec<[bool; CELLS]> = vec![[false; CELLS]; slots];
        let mut sighted: Vec<[bool; CELLS]> = vec![[false; CELLS]; slots];
        // The latest comparison per slot (and the cells seen by then), committed at step 100
        // or at the episode's end.
        let mut latest: Vec<Option<Pending>> = vec![None; slots];
        let mut failure: Option<Error> = None;
        let mut observer = |o: &Observed<'_>| -> std::result::Result<(), crate::eval::ObserverError> {
            if acting.remember_pushes {
                push_watch::write_completed(&mut pushes, o.batch, o.instructions, &mut perception);
                // (The classical agent issues before the step that this observes.)
                for (i, watch) in pushes.iter_mut().enumerate() {
                    watch.issued(o.instructions.stats(i).issued, o.instructions.goal(i));
                }
            }
            if let Err(e) = perception.observe(o.batch) {
                failure = Some(e);
                return Err("perception failed".into());
            }
            for i in 0..o.batch.len() {
                let step = o.steps[i];
                if o.batch.is_last(i) {
                    // (A slot with no episode left to play replays one unrecorded, its step
                    // count held at 0: it is not measured.)
                    if let Some((est, truth, was, sight)) = latest[i].take().filter(|_| step > 0) {
                        result.measure(&est, &truth, &was, &sight);
                        result.ended_early += 1;
                    }
                    continue;
                }
                if o.batch.is_first(i) {
                    latest[i] = None;
                    seen[i] = [false; CELLS];
                    sighted[i] = [false; CELLS];
                }
                let truth = o.batch.slot(i).abstract_state;
                if perception.read_frame(i) {
                    let pose = *o.batch.slot(i).pose;
                    let view = cells_in_view(pose);
                    let hidden = hidden_by_walls(pose, &walls_of(truth));
                    for c in 0..CELLS {
                        seen[i][c] |= view[c];
                        sighted[i][c] |= view[c] && !hidden[c];
                    }
                }
                let est = perception.estimate(i).expect("observed above");
                if step < MEASURE_STEP {
                    latest[i] = Some((est.to_vec(), truth.to_vec(), seen[i], sighted[i]));
                } else {
                    if step == MEASURE_STEP {
                        latest[i] = None;
                        result.measure(est, truth, &seen[i], &sighted[i]);
                    }
                    result.after.add(est, truth);
                }
            }
            Ok(())
        };
        let explore = acting.explore;
        let mut agent = match explore.moves {
            0 => classical_agent(),
            _ => ModularAgent::new(
                "true/oracle/scripted, exploring first",
                Box::new(move || {
                    Box::new(ExploringPlanner::new(Box::new(OraclePlanner::default()), explore))
                }),
                Box::new(|| Box::new(ScriptedController::default())),
            ),
        }
        .with_look_around(acting.look_around);
        let run = run_episodes(
            env,
            &mut agent,
            &seeds,
            Some(difficulty),
            progress,
            Some(&mut observer),
        );
        if let Some(e) = failure {
            return Err(e);
        }
        run?;
        out.push(result);
    }
    Ok(AccuracyReport {
        difficulties: out,
        decode: acting.decode,
        look_around: acting.look_around,
        occlusion: acting.occlusion,
        explore: acting.explore,
        remember_pushes: acting.remember_pushes,
        time_limit,
        wall_seconds: t0.elapsed().as_secs_f64(),
    })
}

impl AccuracyReport {
    /// The report as Markdown tables (at step 100, and over every frame from step 100 on).
    pub fn markdown(&self) -> String {
        let pct = |x: Option<f64>| x.map_or("-".to_string(), |v| format!("{:.2}%", 100.0 * v));
        let row = |d: &DifficultyAccuracy, a: &AccuracyCounts| {
            format!(
                "| {} | {} | {} | {} | {} | {} | {} |\n",
                d.difficulty,
                a.frames,
                pct(a.cell_accuracy(Channel::Wall)),
                pct(a.cell_accuracy(Channel::Target)),
                pct(a.cell_accuracy(Channel::Box)),
                pct(a.agent_accuracy()),
                pct(a.exact_rate()),
            )
        };
        let header = "| difficulty | frames | walls (per cell) | targets (per cell) | boxes (per cell) | walker's cell | whole state exact |\n|---|---|---|---|---|---|---|\n";
        let mut s = format!(
            "Perception on evaluation seeds, the classical agent driving{}{}, logits read by the `{}` rule{}; episodes of at most {} control steps; {:.1} s wall. {CELLS} cells x {CHANNELS} layers per state.\n\n",
            match self.look_around.steps {
                0 => String::new(),
                _ => format!(" ({})", self.look_around),
            },
            match self.explore.moves {
                0 => String::new(),
                m => format!(
                    ", first spending up to {m} instructions walking to floor of the true level it has not been near"
                ),
            },
            self.decode,
            [
                (
                    self.occlusion,
                    ", cells hidden behind the estimate's walls read as out of view"
                ),
                (
                    self.remember_pushes,
                    ", the agent's completed pushes written into the estimate"
                ),
            ]
            .iter()
            .filter(|(on, _)| *on)
            .map(|(_, text)| *text)
            .collect::<String>(),
            self.time_limit,
            self.wall_seconds
        );
        s.push_str(&format!(
            "At control step {MEASURE_STEP} of each episode (at its last step if it ended sooner):\n\n{header}"
        ));
        for d in &self.difficulties {
            s.push_str(&row(d, &d.at_step));
        }
        s.push_str(&format!("\nEvery frame from step {MEASURE_STEP} on:\n\n{header}"));
        for d in &self.difficulties {
            s.push_str(&row(d, &d.after));
        }
        s.push_str(&format!(
            "\nAt step {MEASURE_STEP}, the wrong cells of each layer as misses (something there, read as empty) + false alarms (read where nothing is), shares of all cells:\n\n| difficulty | walls | targets | boxes |\n|---|---|---|---|\n"
        ));
        for d in &self.difficulties {
            let a = &d.at_step;
            let split = |ch: Channel| match (a.cell_accuracy(ch), a.missed_share(ch)) {
                (Some(right), Some(missed)) => {
                    format!("{:.2}% + {:.2}%", 100.0 * missed, 100.0 * (1.0 - right - missed))
                }
                _ => "-".to_string(),
            };
            s.push_str(&format!(
                "| {} | {} | {} | {} |\n",
                d.difficulty,
                split(Channel::Wall),
                split(Channel::Target),
                split(Channel::Box)
            ));
        }
        let splits: [(&str, SplitOf); 2] = [
            (
                "in the field of view on a frame perception read (occlusion aside)",
                |d| &d.at_step_by_view,
            ),
            (
                "in sight on a frame perception read (in view, no wall of the true level in between)",
                |d| &d.at_step_by_sight,
            ),
        ];
        for (what, split) in splits {
            s.push_str(&format!(
                "\nAt step {MEASURE_STEP}, cells that had been {what} and cells that had not:\n\n| difficulty | cells seen | walls (seen / unseen) | targets (seen / unseen) | boxes (seen / unseen) |\n|---|---|---|---|---|\n"
            ));
            for d in &self.difficulties {
                let v = split(d);
                let pair =
                    |ch: Channel| format!("{} / {}", pct(v.accuracy(ch, true)), pct(v.accuracy(ch, false)));
                s.push_str(&format!(
                    "| {} | {} | {} | {} | {} |\n",
                    d.difficulty,
                    pct(v.seen_share()),
                    pair(Channel::Wall),
                    pair(Channel::Target),
                    pair(Channel::Box),
                ));
            }
        }
        for d in self.difficulties.iter().filter(|d| !d.maps.is_empty()) {
            s.push_str(&format!(
                "\nDifficulty {}: the first {} frames at step {MEASURE_STEP} as maps (the true state, perception's estimate, and what the camera had shown of each cell: `o` in sight, `x` in view but behind a wall, `.` never in view):\n\n```\n",
                d.difficulty,
                d.maps.len()
            ));
            for m in &d.maps {
                for ((t, e), v) in m.truth.iter().zip(&m.estimate).zip(&m.sight) {
                    s.push_str(&format!("{t}   {e}   {v}\n"));
                }
                s.push('\n');
            }
            s.push_str("```\n");
        }
        let early: Vec<String> = self
            .difficulties
            .iter()
            .filter(|d| d.ended_early > 0)
            .map(|d| format!("{}: {} of {}", d.difficulty, d.ended_early, d.episodes))
            .collect();
        if !early.is_empty() {
            s.push_str(&format!(
                "\nEpisodes solved before step {MEASURE_STEP} (measured at their last step): {}.\n",
                early.join(", ")
            ));
        }
        s
    }
}
