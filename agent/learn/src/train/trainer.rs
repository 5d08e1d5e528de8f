//! The deterministic single-threaded actor-learner loop with checkpoints and resume.
//!
//! Each turn of [`Trainer::run`] either takes a learner step (when the rate limiter lets the
//! learner sample a batch) or an actor step of the whole env batch (when it lets the actors
//! insert). The choice depends only on the counters, never on timing, so a run is a function
//! of its seed; a checkpoint holds everything the loop reads (networks, targets, optimiser
//! states, duals, the replay with its generator and limiter, the adder's queues, the actor's
//! generator, observations and episode sums, the env's state and the counters), so a resumed
//! run continues bit for bit.

use super::{Learner, Policy, TrainConfig};
use crate::env::{BatchStep, VecTask, train_seed};
use crate::error::{Error, Result};
use crate::replay::{NStepAdder, TransitionBatch, TransitionReplay, TransitionSpec};
use crate::rng::{RngState, SeededRng};
use crate::run::{
    CheckpointSchedule, CheckpointWriter, LineMark, Metric, MetricsLine, RunDir, RunLog, StopFlag,
    TrainingLoop, drive,
};
use serde::{Deserialize, Serialize};
use std::path::PathBuf;

/// How far a run has come.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Counters {
    /// Env steps, summed over the batch (an idle slot takes none).
    pub env_steps: u64,
    /// Learner steps.
    pub learner_steps: u64,
    /// Training episodes started (the next one's seed index).
    pub episodes: u64,
    /// Wall time of all sessions so far, seconds (at the last checkpoint or log).
    pub wall_s: f64,
}

/// Sums since the last metrics line.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
struct Window {
    episodes: u64,
    returns: f64,
    lengths: f64,
    successes: f64,
    sums: Vec<f64>,
    counts: Vec<u64>,
    #[serde(flatten)]
    mark: LineMark,
}

#[derive(Serialize, Deserialize)]
struct ActorState {
    rng: RngState,
    obs: Vec<f32>,
    episode_return: Vec<f64>,
    episode_length: Vec<u64>,
}

/// The actor-learner loop over an env batch `E` and a learner `L`.
pub struct Trainer<E: VecTask, L: Learner> {
    config: TrainConfig,
    env: E,
    learner: L,
    policy: L::Policy,
    replay: TransitionReplay,
    adder: NStepAdder,
    rng: SeededRng,
    obs: Vec<f32>,
    actions: Vec<f32>,
    out: BatchStep,
    episode_return: Vec<f64>,
    episode_length: Vec<u64>,
    counters: Counters,
    window: Window,
    log: RunLog,
    schedule: CheckpointSchedule,
}

impl<E: VecTask, L: Learner> Trainer<E, L> {
    /// A new run at step 0: every slot starts an episode. With a run folder, metrics and
    /// checkpoints go there; the caller saves the resolved config into it first
    /// ([`RunDir::save_config`]), and a folder that already has a checkpoint is refused.
    pub fn new(config: TrainConfig, mut env: E, learner: L, run: Option<RunDir>) -> Result<Self> {
        config.validate(env.batch())?;
        let log = RunLog::start(run, config.env_steps, config.progress)?;
        let spec = env.spec();
        let b = env.batch();
        let tspec = TransitionSpec {
            obs_dim: spec.obs_dim,
            action_dim: spec.action.width(),
        };
        let replay = TransitionReplay::new(
            tspec,
            config.replay_capacity,
            config.seed ^ 0x7e91_a4c3,
            config.limiter,
        )?;
        let mut obs = vec![0.0; b * spec.obs_dim];
        let slots: Vec<usize> = (0..b).collect();
        let seeds: Vec<u64> = (0..b as u64).map(|i| train_seed(config.seed, i)).collect();
        env.reset(&slots, &seeds, &mut obs)?;
        let window = Window {
            sums: vec![0.0; Metric::ALL.len()],
            counts: vec![0; Metric::ALL.len()],
            ..Window::default()
        };
        Ok(Trainer {
            policy: learner.snapshot(),
            adder: NStepAdder::new(config.n_step, config.discount, b),
            rng: SeededRng::new(config.seed ^ 0xac70_5eed),
            actions: vec![0.0; b * spec.action.width()],
            out: BatchStep::new(b, spec.obs_dim),
            episode_return: vec![0.0; b],
            episode_length: vec![0; b],
            counters: Counters {
                episodes: b as u64,
                ..Counters::default()
            },
            window,
            schedule: CheckpointSchedule::every_minutes(config.checkpoint_minutes),
            log,
            config,
            env,
            learner,
            replay,
            obs,
        })
    }

    /// Continues the run in `run` from its latest checkpoint. `env` and `learner` must be
    /// built as for the original run (from its saved config); their state is then replaced by
    /// the checkpoint's. Metrics lines the interrupted session wrote after the checkpoint are
    /// dropped. An env that cannot snapshot restarts every slot with fresh episodes (the run
    /// then is no longer bit-identical to an uninterrupted one).
    pub fn resume(config: TrainConfig, env: E, learner: L, run: RunDir) -> Result<Self> {
        let r = RunLog::latest_checkpoint(&run)?;
        let mut t = Trainer::new(config, env, learner, None)?;
        t.learner.load(&r)?;
        t.policy = t.learner.snapshot().load(&r, "actor_policy")?;
        let path = r.path("replay.bin");
        let file = std::fs::File::open(&path).map_err(|source| Error::Io { path, source })?;
        t.replay = TransitionReplay::load(&mut std::io::BufReader::new(file))?;
        t.adder = r.json("adder")?;
        let actor: ActorState = r.json("actor")?;
        t.counters = r.json("counters")?;
        t.window = r.json("window")?;
        if r.path("env.bin").exists() {
            t.env.load_state(&r.bytes("env.bin")?)?;
            t.obs = actor.obs;
            t.episode_return = actor.episode_return;
            t.episode_length = actor.episode_length;
        } else {
            let b = t.env.batch();
            let slots: Vec<usize> = (0..b).collect();
            let seeds: Vec<u64> = (0..b as u64)
                .map(|i| train_seed(t.config.seed, t.counters.episodes + i))
                .collect();
            t.counters.episodes += b as u64;
            t.env.reset(&slots, &seeds, &mut t.obs)?;
            t.adder = NStepAdder::new(t.config.n_step, t.config.discount, b);
        }
        t.rng = SeededRng::from_state(actor.rng);
        t.log.resume(run, &r, t.counters.wall_s, t.counters.env_steps)?;
        Ok(t)
    }

    /// A new run in the folder `run` ([`Trainer::new`]), or with `resume` the continuation of
    /// the run saved there ([`Trainer::resume`]).
    pub fn start(config: TrainConfig, env: E, learner: L, run: RunDir, resume: bool) -> Result<Self> {
        if resume {
            Trainer::resume(config, env, learner, run)
        } else {
            Trainer::new(config, env, learner, Some(run))
        }
    }

    /// Runs to the budget or until `stop` ([`Trainer::run`]), then writes the final state as a
    /// checkpoint (a stop has already written one), so a finished run's weights are on disk.
    pub fn run_to_end(&mut self, stop: &StopFlag) -> Result<Counters> {
        let counters = self.run(u64::MAX, stop)?;
        if !stop.is_raised() {
            self.checkpoint()?;
        }
        Ok(counters)
    }

    /// Runs until `until` env steps (or the configured budget, whichever is smaller) or until
    /// `stop` is raised; with a run folder it checkpoints every `checkpoint_minutes` and when
    /// stopped. Returns the counters.
    pub fn run(&mut self, until: u64, stop: &StopFlag) -> Result<Counters> {
        let until = until.min(self.config.env_steps);
        if self.config.threaded {
            self.run_threaded(until, stop)?;
        } else {
            drive(self, until, stop)?;
        }
        self.log.finish();
        self.counters.wall_s = self.wall();
        Ok(self.counters)
    }

    fn wall(&self) -> f64 {
        self.log.wall()
    }

    /// A learner step when the rate limiter lets the learner sample, else an actor step.
    fn turn(&mut self) -> Result<()> {
        let b = self.learner.batch_size();
        if self.replay.limiter().can_sample(b) {
            self.learn()
        } else if self.replay.limiter().can_insert() {
            self.act()
        } else {
            Err(Error::Config {
                field: "limiter",
                value: format!("{:?}", self.replay.limiter()),
                reason: "neither inserting nor sampling is allowed",
            })
        }
    }

    fn learn(&mut self) -> Result<()> {
        let batch = self.replay.sample(self.learner.batch_size());
        let stats = self.learner.step(&batch)?;
        let period = self.config.actor_update_period;
        let snapshot = self
            .learner
            .steps()
            .is_multiple_of(period)
            .then(|| self.learner.snapshot());
        self.absorb(stats, snapshot)
    }

    /// Books one finished learner step: its figures, the new actor policy if one came with
    /// it, and a metrics line when due.
    fn absorb(&mut self, stats: Vec<(Metric, f64)>, snapshot: Option<L::Policy>) -> Result<()> {
        for (m, v) in stats {
            let k = Metric::ALL.iter().position(|x| *x == m).expect("metric in ALL");
            self.window.sums[k] += v;
            self.window.counts[k] += 1;
        }
        self.counters.learner_steps += 1;
        if let Some(policy) = snapshot {
            self.policy = policy;
        }
        if self.counters.learner_steps.is_multiple_of(self.config.log_every) {
            self.log()?;
        }
        Ok(())
    }

    /// The threaded loop (`threaded = true`): the learner steps on its own thread on batches
    /// the main thread samples, while the main thread acts; snapshots come back every
    /// `actor_update_period` learner steps. The loop runs in segments that end at a due
    /// checkpoint, the budget or a stop; between segments the learner is back on the main
    /// thread and a checkpoint is written as in the deterministic loop. Results depend on
    /// timing (how far the actors get while the learner works), so runs are not repeatable.
    fn run_threaded(&mut self, until: u64, stop: &StopFlag) -> Result<()> {
        while self.counters.env_steps < until {
            if stop.is_raised() {
                if self.log.run().is_some() {
                    self.checkpoint()?;
                }
                break;
            }
            self.segment(until, stop)?;
            if self.log.run().is_some() && self.counters.env_steps < until && !stop.is_raised() {
                self.checkpoint()?;
            }
        }
        Ok(())
    }

    /// One segment of [`Trainer::run_threaded`].
    fn segment(&mut self, until: u64, stop: &StopFlag) -> Result<()> {
        type Done<P> = Result<(Vec<(Metric, f64)>, Option<P>)>;
        const IN_FLIGHT: usize = 2;
        let period = self.config.actor_update_period;
        let batch_size = self.learner.batch_size();
        let learner = self.learner.clone();
        let (batches, batch_rx) = std::sync::mpsc::sync_channel::<TransitionBatch>(IN_FLIGHT);
        let (done_tx, done) = std::sync::mpsc::channel::<Done<L::Policy>>();
        std::thread::scope(|scope| {
            let worker = scope.spawn(move || {
                let mut learner = learner;
                for batch in batch_rx {
                    let result = learner.step(&batch).map(|stats| {
                        let snap = learner.steps().is_multiple_of(period).then(|| learner.snapshot());
                        (stats, snap)
                    });
                    let failed = result.is_err();
                    if done_tx.send(result).is_err() || failed {
                        break;
                    }
                }
                learner
            });
            let mut in_flight = 0usize;
            let mut outcome = Ok(());
            while outcome.is_ok() {
                while let Ok(r) = done.try_recv() {
                    in_flight -= 1;
                    outcome = r.and_then(|(stats, snap)| self.absorb(stats, snap));
                }
                if outcome.is_err()
                    || self.counters.env_steps >= until
                    || stop.is_raised()
                    || (self.log.run().is_some() && self.schedule.due())
                {
                    break;
                }
                if in_flight < IN_FLIGHT && self.replay.limiter().can_sample(batch_size) {
                    let batch = self.replay.sample(batch_size);
                    if batches.send(batch).is_err() {
                        break; // the worker stopped on an error, reported below
                    }
                    in_flight += 1;
                } else if self.replay.limiter().can_insert() {
                    outcome = self.act();
                } else if in_flight > 0 {
                    match done.recv() {
                        Ok(r) => {
                            in_flight -= 1;
                            outcome = r.and_then(|(stats, snap)| self.absorb(stats, snap));
                        }
                        Err(_) => break,
                    }
                } else {
                    outcome = Err(Error::Config {
                        field: "limiter",
                        value: format!("{:?}", self.replay.limiter()),
                        reason: "neither inserting nor sampling is allowed",
                    });
                }
            }
            drop(batches);
            let learner = worker
                .join()
                .map_err(|_| Error::Env("the learner thread panicked".into()))?;
            for r in done.try_iter() {
                let step = r.and_then(|(stats, snap)| self.absorb(stats, snap));
                outcome = outcome.and(step);
            }
            self.learner = learner;
            outcome
        })
    }

    fn act(&mut self) -> Result<()> {
        let spec = self.env.spec();
        let (b, o, w) = (self.env.batch(), spec.obs_dim, spec.action.width());
        self.policy
            .act(&self.obs, b, true, &mut self.rng, &mut self.actions);
        self.env.step(&self.actions, &mut self.out)?;
        let mut ended = Vec::new();
        let mut stepped = 0u64;
        for i in 0..b {
            if self.out.idle[i] {
                continue;
            }
            stepped += 1;
            self.episode_length[i] += 1;
            let (r, term, trunc) = (self.out.reward[i], self.out.terminal[i], self.out.truncated[i]);
            let dropped = self.out.dropped[i];
            if dropped {
                self.adder
                    .end_episode(i, &self.obs[i * o..(i + 1) * o], &mut self.replay);
            } else {
                self.episode_return[i] += r as f64;
                self.adder.add(
                    i,
                    &self.obs[i * o..(i + 1) * o],
                    &self.actions[i * w..(i + 1) * w],
                    r,
                    term,
                    trunc,
                    &self.out.obs[i * o..(i + 1) * o],
                    &mut self.replay,
                );
            }
            if term || trunc || dropped {
                self.window.episodes += 1;
                self.window.returns += self.episode_return[i];
                self.window.lengths += self.episode_length[i] as f64;
                self.window.successes += (self.out.success[i] && !dropped) as u8 as f64;
                self.episode_return[i] = 0.0;
                self.episode_length[i] = 0;
                ended.push(i);
            }
        }
        self.obs.copy_from_slice(&self.out.obs);
        self.counters.env_steps += stepped;
        if !ended.is_empty() {
            let seeds: Vec<u64> = (0..ended.len() as u64)
                .map(|k| train_seed(self.config.seed, self.counters.episodes + k))
                .collect();
            self.counters.episodes += ended.len() as u64;
            self.env.reset(&ended, &seeds, &mut self.obs)?;
        }
        Ok(())
    }

    fn log(&mut self) -> Result<()> {
        let wall = self.wall();
        let w = &mut self.window;
        let mut line = MetricsLine::since(
            &mut w.mark,
            self.counters.env_steps,
            self.counters.learner_steps,
            wall,
        );
        if w.episodes > 0 {
            let n = w.episodes as f64;
            line.values.insert(Metric::EpisodeReturn, w.returns / n);
            line.values.insert(Metric::EpisodeLength, w.lengths / n);
            line.values.insert(Metric::Success, w.successes / n);
        }
        for (k, m) in Metric::ALL.iter().enumerate() {
            if w.counts[k] > 0 {
                line.values.insert(*m, w.sums[k] / w.counts[k] as f64);
            }
        }
        *w = Window {
            sums: vec![0.0; Metric::ALL.len()],
            counts: vec![0; Metric::ALL.len()],
            mark: w.mark,
            ..Window::default()
        };
        self.log.progress(self.counters.env_steps, || {
            line.values
                .get(&Metric::EpisodeReturn)
                .map(|r| format!("return {r:.2}"))
                .unwrap_or_default()
        });
        self.log.write(&line)?;
        Ok(())
    }

    /// Writes a checkpoint now (also what a raised [`StopFlag`] does); returns its folder.
    pub fn checkpoint(&mut self) -> Result<PathBuf> {
        let run = self.log.run().ok_or_else(|| Error::Checkpoint {
            what: "trainer".into(),
            reason: "a run without a run folder cannot checkpoint".into(),
        })?;
        self.counters.wall_s = self.wall();
        let w = CheckpointWriter::begin(run, self.counters.learner_steps)?;
        self.learner.save(&w)?;
        self.policy.save(&w, "actor_policy")?;
        let path = w.path("replay.bin");
        let io = |source| Error::Io {
            path: path.clone(),
            source,
        };
        let mut file = std::io::BufWriter::new(std::fs::File::create(&path).map_err(io)?);
        self.replay.save(&mut file).map_err(io)?;
        std::io::Write::flush(&mut file).map_err(io)?;
        drop(file);
        w.json("adder", &self.adder)?;
        w.json(
            "actor",
            &ActorState {
                rng: self.rng.state(),
                obs: self.obs.clone(),
                episode_return: self.episode_return.clone(),
                episode_length: self.episode_length.clone(),
            },
        )?;
        if let Some(state) = self.env.save_state() {
            w.bytes("env.bin", &state)?;
        }
        w.json("counters", &self.counters)?;
        w.json("window", &self.window)?;
        w.commit(self.config.keep_checkpoints)
    }

    /// The env batch.
    pub fn env(&self) -> &E {
        &self.env
    }

    /// The counters.
    pub fn counters(&self) -> Counters {
        self.counters
    }

    /// The actors' current policy snapshot.
    pub fn policy(&self) -> &L::Policy {
        &self.policy
    }

    /// The learner.
    pub fn learner(&self) -> &L {
        &self.learner
    }

    /// The replay.
    pub fn replay(&self) -> &TransitionReplay {
        &self.replay
    }
}

impl<E: VecTask, L: Learner> TrainingLoop for Trainer<E, L> {
    fn env_steps(&self) -> u64 {
        self.counters.env_steps
    }

    fn has_run(&self) -> bool {
        self.log.run().is_some()
    }

    fn schedule(&mut self) -> &mut CheckpointSchedule {
        &mut self.schedule
    }

    fn save_checkpoint(&mut self) -> Result<()> {
        self.checkpoint().map(|_| ())
    }

    fn turn(&mut self) -> Result<()> {
        Trainer::turn(self)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::env::{ActionSpace, EnvSpec};
    use crate::replay::RateLimiterConfig;
    use crate::train::DiscreteLearner;
    use burn::prelude::Device;

    /// Two slots counting up from 0 (the observation is the count): slot 0's actions take one
    /// call, slot 1's two (it is idle on every other call). The step from 3 fails: it is
    /// dropped, and the slot starts again from 0.
    struct Async {
        count: [u32; 2],
        busy: [bool; 2],
    }

    impl VecTask for Async {
        fn spec(&self) -> EnvSpec {
            EnvSpec {
                obs_dim: 1,
                action: ActionSpace::Discrete(2),
            }
        }

        fn batch(&self) -> usize {
            2
        }

        fn reset(&mut self, slots: &[usize], _seeds: &[u64], obs: &mut [f32]) -> Result<()> {
            for &i in slots {
                self.count[i] = 0;
                obs[i] = 0.0;
            }
            Ok(())
        }

        fn step(&mut self, _actions: &[f32], out: &mut BatchStep) -> Result<()> {
            for i in 0..2 {
                let waits = i == 1 && !self.busy[i];
                self.busy[i] = waits;
                out.idle[i] = waits;
                out.obs[i] = self.count[i] as f32;
                if waits {
                    continue;
                }
                out.dropped[i] = self.count[i] == 3;
                if !out.dropped[i] {
                    self.count[i] += 1;
                }
                out.obs[i] = self.count[i] as f32;
                out.reward[i] = 1.0;
            }
            Ok(())
        }
    }

    /// Idle slots record nothing and take no env step; a dropped step records nothing and
    /// ends the episode, its waiting transitions bootstrapping from the state before it.
    #[test]
    fn idle_slots_wait_and_dropped_steps_end_the_episode_before_them() {
        let config = TrainConfig {
            n_step: 2,
            discount: 0.9,
            env_steps: 12,
            limiter: RateLimiterConfig {
                samples_per_insert: 1.0,
                min_size_to_sample: 1_000,
                error_buffer: 1_000.0,
            },
            ..TrainConfig::default()
        };
        let dev = Device::flex();
        let learner = DiscreteLearner::new(config.learner.clone(), 1, 2, 0, &dev).unwrap();
        let env = Async {
            count: [0; 2],
            busy: [false; 2],
        };
        let mut t = Trainer::new(config, env, learner, None).unwrap();
        let counters = t.run(u64::MAX, &StopFlag::new()).unwrap();
        // 8 calls: slot 0 steps on each, slot 1 on every other one.
        assert_eq!(counters.env_steps, 12);
        // Each slot's episode is 0 -> 1 -> 2 -> 3, then the dropped step: slot 0 ran two
        // episodes of four steps, slot 1 one; the episodes started are the 2 first ones plus
        // one per end.
        assert_eq!(counters.episodes, 2 + 3);
        assert_eq!(t.replay().len(), 9, "three transitions per episode");
        let mut seen: Vec<(f32, f32, f32, f32)> = Vec::new();
        let b = t.replay.sample(200);
        for i in 0..200 {
            let row = (b.obs[i], b.reward[i], b.discount[i], b.next_obs[i]);
            if !seen.contains(&row) {
                seen.push(row);
            }
        }
        seen.sort_by(|x, y| x.0.total_cmp(&y.0));
        let r2 = 1.0 + 0.9;
        let d2 = 0.9f32 * 0.9;
        assert_eq!(
            seen,
            vec![(0.0, r2, d2, 2.0), (1.0, r2, d2, 3.0), (2.0, 1.0, 0.9, 3.0)],
            "nothing starts at 3, where the dropped step began"
        );
    }
}
