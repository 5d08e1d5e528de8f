//! The physical world in abstract time, as a [`VecTask`] for the planner's MPO learner:
//! one env step of a slot is one instruction, executed by the learned controller in the peg
//! world (with its own pixels) until its completion predictor declares it done, it times out
//! (120 control steps), or the episode ends. The instruction layer
//! ([`Instructions`](mujoban_sim::instruction::Instructions), with `record_transitions`)
//! measures every planner step; this file turns its [`AbstractTransition`]s into the
//! learner's rows.
//!
//! Slots are asynchronous: instructions take a varying number of control steps, so a call of
//! [`VecTask::step`] runs the world until at least one slot's instruction has ended, and the
//! others are reported idle ([`BatchStep::idle`]) and keep executing theirs.
//!
//! What a planner step gives (AGENT.md section 3): reward = the env's rewards during the
//! instruction minus `step_penalty`; a solved (or diverged) episode terminates; the episode
//! time limit truncates; an instruction not completed in time is dropped
//! ([`BatchStep::dropped`]) and ends the abstract episode early, bootstrapping from the state
//! it started in. One departure from the paper, which also restarts the physical episode
//! there: here the physical episode goes on, and the next abstract episode starts from where
//! the timed-out instruction left the walker (the evaluation's agents replan from there too,
//! and no physical time is thrown away on this 2-core machine).

use crate::controller::Controller;
use crate::learned_controller::LearnedController;
use crate::modular::report_completions;
use mujoban_learn::env::{ActionSpace, BatchStep, EnvSpec, VecTask};
use mujoban_learn::error::{Error as LearnError, Result as LearnResult};
use mujoban_levels::Action;
use mujoban_levels::encoding::ABSTRACT_LEN;
use mujoban_render::{PixelConfig, PixelVecEnv};
use mujoban_sim::instruction::{AbstractTransition, CompletionSource, InstructionConfig, InstructionEnv};
use mujoban_sim::{BatchEnv, EnvConfig, VecEnv};
use rayon::prelude::*;

/// Where a slot is in its cycle.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Phase {
    /// Waiting for the planner's next instruction (read from the next call's actions).
    Ready,
    /// Executing an instruction.
    Running,
    /// Its physical episode ended; the next control step starts the next one.
    Restarting,
}

/// `B` physical slots, each driven by its own copy of the learned controller.
pub struct PhysicalPlannerEnv {
    env: InstructionEnv<PixelVecEnv>,
    controllers: Vec<LearnedController>,
    phase: Vec<Phase>,
    /// The observation the learner holds for each slot (`[B, ABSTRACT_LEN]`).
    rows: Vec<f32>,
    actions: Vec<f32>,
    step_penalty: f32,
    /// No control step since construction or the last full reset (so a reset of every slot
    /// starts every physical episode over).
    fresh: bool,
    control_steps: u64,
    timeouts: u64,
}

impl PhysicalPlannerEnv {
    /// `batch` slots of the world `config` (its level source and time limit included), each
    /// executing instructions with a copy of `controller`, whose completion predictor ends
    /// them; `step_penalty` is subtracted from every planner step's reward.
    pub fn new(
        config: EnvConfig,
        batch: usize,
        controller: LearnedController,
        step_penalty: f32,
    ) -> crate::error::Result<PhysicalPlannerEnv> {
        let vec = VecEnv::new(config, batch)?;
        let pixels = PixelVecEnv::new(vec, &PixelConfig::default())?;
        let layer = InstructionConfig {
            completion: CompletionSource::External,
            record_transitions: true,
            ..InstructionConfig::default()
        };
        let action_dim = pixels.action_dim();
        Ok(PhysicalPlannerEnv {
            env: InstructionEnv::new(pixels, layer),
            controllers: vec![controller; batch],
            phase: vec![Phase::Restarting; batch],
            rows: vec![0.0; batch * ABSTRACT_LEN],
            actions: vec![0.0; batch * action_dim],
            step_penalty,
            fresh: true,
            control_steps: 0,
            timeouts: 0,
        })
    }

    /// Control steps taken so far, summed over the slots (the physical steps of the run).
    pub fn control_steps(&self) -> u64 {
        self.control_steps
    }

    /// Instructions that timed out so far (their transitions were dropped).
    pub fn timeouts(&self) -> u64 {
        self.timeouts
    }

    /// Sets slot `slot`'s row to its current abstract state.
    fn write_row(&mut self, slot: usize) {
        set_row(&mut self.rows, slot, self.env.batch().slot(slot).abstract_state);
    }

    /// One control step of every slot: the controllers act (slots without an instruction
    /// send zeros, ignored by an auto-reset), the world steps, the completion predictors
    /// speak.
    fn control_step(&mut self) -> LearnResult<()> {
        let a = self.actions.len() / self.phase.len();
        let (batch, instructions) = self.env.parts();
        let running: &_ = instructions;
        self.controllers
            .par_iter_mut()
            .zip(self.actions.par_chunks_mut(a))
            .enumerate()
            .for_each(|(i, (c, action))| match running.goal(i) {
                Some(goal) if !batch.is_last(i) => c.act(goal, &batch.slot(i), action),
                _ => action.fill(0.0),
            });
        self.env
            .step(&self.actions)
            .map_err(|e| LearnError::Env(e.to_string()))?;
        self.fresh = false;
        self.control_steps += self.phase.len() as u64;
        let (batch, instructions) = self.env.parts();
        report_completions(self.controllers.par_iter_mut(), batch, instructions, |i| {
            batch.slot(i)
        });
        Ok(())
    }

    /// Writes slot `i`'s result row from its ended instruction `t`.
    fn finish(&mut self, t: &AbstractTransition, out: &mut BatchStep) {
        let i = t.slot;
        let last = self.env.batch().is_last(i);
        set_row(&mut self.rows, i, &t.next_state);
        out.idle[i] = false;
        out.reward[i] = t.reward - self.step_penalty;
        out.terminal[i] = t.terminal;
        out.truncated[i] = !t.terminal && last;
        out.dropped[i] = t.dropped;
        out.success[i] = self.env.batch().solved[i] != 0;
        self.timeouts += t.dropped as u64;
        self.phase[i] = Phase::Ready;
    }
}

/// Sets slot `slot`'s row of `rows` (`[B, ABSTRACT_LEN]`) to `state` (an abstract state's 0/1
/// bytes).
fn set_row(rows: &mut [f32], slot: usize, state: &[u8]) {
    let row = &mut rows[slot * ABSTRACT_LEN..(slot + 1) * ABSTRACT_LEN];
    for (r, &v) in row.iter_mut().zip(state) {
        *r = v as f32;
    }
}

impl VecTask for PhysicalPlannerEnv {
    fn spec(&self) -> EnvSpec {
        EnvSpec {
            obs_dim: ABSTRACT_LEN,
            action: ActionSpace::Discrete(Action::COUNT),
        }
    }

    fn batch(&self) -> usize {
        self.phase.len()
    }

    /// A reset of every slot before any control step (a new or resumed run) starts every
    /// physical episode with its seed. Otherwise a slot whose physical episode ended starts
    /// the next with its seed at the next control step (idle until then, its row zero), and
    /// a slot whose episode still runs (after a dropped instruction) starts its next abstract
    /// episode where it is, and its seed is not used.
    fn reset(&mut self, slots: &[usize], seeds: &[u64], obs: &mut [f32]) -> LearnResult<()> {
        let b = self.phase.len();
        let all = slots.len() == b && slots.iter().enumerate().all(|(k, &i)| k == i);
        if all && self.fresh {
            self.env
                .reset_with_seeds(seeds)
                .map_err(|e| LearnError::Env(e.to_string()))?;
            self.fresh = true;
            self.phase.fill(Phase::Ready);
            for i in 0..b {
                self.controllers[i].reset();
                self.write_row(i);
            }
        } else {
            for (&i, &seed) in slots.iter().zip(seeds) {
                if self.env.batch().is_last(i) {
                    self.env.env_mut().set_next_seed(i, seed);
                    self.phase[i] = Phase::Restarting;
                    self.rows[i * ABSTRACT_LEN..(i + 1) * ABSTRACT_LEN].fill(0.0);
                } else {
                    self.phase[i] = Phase::Ready;
                    self.write_row(i);
                }
            }
        }
        for &i in slots {
            let range = i * ABSTRACT_LEN..(i + 1) * ABSTRACT_LEN;
            obs[range.clone()].copy_from_slice(&self.rows[range]);
        }
        Ok(())
    }

    fn step(&mut self, actions: &[f32], out: &mut BatchStep) -> LearnResult<()> {
        let b = self.phase.len();
        if actions.len() != b {
            return Err(LearnError::Env(format!(
                "{} actions for {b} slots",
                actions.len()
            )));
        }
        for (i, &a) in actions.iter().enumerate() {
            if self.phase[i] != Phase::Ready {
                continue;
            }
            let instruction = Action::ALL
                .get(a as usize)
                .copied()
                .filter(|_| a >= 0.0 && a.fract() == 0.0)
                .ok_or_else(|| LearnError::Env(format!("slot {i}: action {a} is not an index below 5")))?;
            let (batch, instructions) = self.env.parts();
            let view = batch.slot(i);
            instructions.issue(i, instruction, &view);
            let goal = instructions.goal(i).expect("just issued");
            self.controllers[i].begin(goal, &view);
            self.phase[i] = Phase::Running;
        }
        out.idle.fill(true);
        let mut any = false;
        while !any {
            self.control_step()?;
            let ended: Vec<AbstractTransition> = self.env.instructions_mut().drain_transitions().collect();
            for t in &ended {
                self.finish(t, out);
            }
            any = !ended.is_empty();
            for i in 0..b {
                if self.phase[i] == Phase::Restarting && self.env.batch().is_first(i) {
                    self.phase[i] = Phase::Ready;
                    self.controllers[i].reset();
                    self.write_row(i);
                    any = true;
                }
            }
        }
        out.obs.copy_from_slice(&self.rows);
        Ok(())
    }
}
