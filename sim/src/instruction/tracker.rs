//! The per-slot instruction state machine of the modular agent (Algorithm 1 of the paper):
//! which instruction each slot is executing, when it ends (privileged completion, an external
//! completion signal, the 120-step limit, or the episode's end), the controller's reward of
//! every step, and the abstract transitions the planner learns from.
//!
//! It is the one implementation of that loop: [`InstructionEnv`](super::InstructionEnv) runs
//! it after every step of a batched environment, training and evaluation read its outputs,
//! and the classical agent issues its instructions through it.

use super::INSTRUCTION_TIME_LIMIT;
use super::goal::{ControllerReward, Goal, Instruction};
use crate::batch::Batch;
use crate::observation::ObsView;
use glam::Vec2;
use mujoban_levels::Action;
use mujoban_levels::encoding::ABSTRACT_LEN;
use serde::{Deserialize, Serialize};

/// Who decides that an instruction is complete.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub enum CompletionSource {
    /// The privileged test of [`Goal::is_complete`] ends the instruction (training, and the
    /// agents with true completion).
    #[default]
    Privileged,
    /// The caller ends instructions with [`Instructions::report_completion`] (a learned
    /// completion predictor); the privileged label is still computed for training and stats.
    External,
}

/// Settings of the instruction layer.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct InstructionConfig {
    /// Control steps before an instruction times out (default 120, AGENT.md T_instr).
    pub time_limit: u32,
    /// The controller's reward terms (default +4 / -5 / 0.01 per m/s backwards).
    pub reward: ControllerReward,
    /// Who ends instructions (default privileged).
    pub completion: CompletionSource,
    /// Keep [`AbstractTransition`]s for the planner's replay (default false).
    pub record_transitions: bool,
}

impl Default for InstructionConfig {
    fn default() -> Self {
        InstructionConfig {
            time_limit: INSTRUCTION_TIME_LIMIT,
            reward: ControllerReward::default(),
            completion: CompletionSource::Privileged,
            record_transitions: false,
        }
    }
}

/// Why an instruction ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum InstructionEnd {
    /// Completed (by the privileged test or the external signal).
    Completed,
    /// The time limit ran out first.
    TimedOut,
    /// The episode ended first (solved, truncated or diverged).
    EpisodeEnded,
}

/// One planner step in abstract time, for the planner's replay (AGENT.md section 3).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct AbstractTransition {
    /// The slot it happened in.
    pub slot: usize,
    /// The abstract state when the instruction was issued ([`ABSTRACT_LEN`] bytes).
    pub state: Vec<u8>,
    /// The instruction.
    pub instruction: Instruction,
    /// Sum of the environment's rewards over the instruction's steps (the planner adds its
    /// own per-step penalty).
    pub reward: f32,
    /// The abstract state when it ended.
    pub next_state: Vec<u8>,
    /// The episode terminated (solved or diverged): do not bootstrap.
    pub terminal: bool,
    /// Not completed within the limit: the paper drops such transitions and ends the
    /// abstract episode early (bootstrapping on that induced end).
    pub dropped: bool,
    /// Why it ended.
    pub end: InstructionEnd,
    /// Control steps it took.
    pub steps: u32,
}

/// Per-episode instruction counters of one slot.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct InstructionStats {
    /// Instructions issued.
    pub issued: u32,
    /// Instructions completed.
    pub completed: u32,
    /// Instructions cut by the time limit.
    pub timed_out: u32,
    /// Instructions the external completion signal ended while the privileged test did not
    /// hold (false completions of a learned predictor; always 0 under the privileged source).
    #[serde(default)]
    pub premature: u32,
    /// Instructions that timed out although the privileged test held on some step (missed
    /// completions of a learned predictor; always 0 under the privileged source).
    #[serde(default)]
    pub missed: u32,
}

/// Struct-of-arrays outputs of the instruction layer after each step, `B` slots.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct InstructionBatch {
    /// `[B]` index of the current (or, after it ended, the last) instruction in
    /// [`Action::ALL`]; [`Action::COUNT`] before the first one of an episode.
    pub instruction: Vec<u8>,
    /// `[B * 5]` one-hot of `instruction` (all zero before the first one): a network input.
    pub one_hot: Vec<f32>,
    /// `[B]` the completion signal of this step (1 where an instruction was declared
    /// complete by it): the "previous completion" input of the next step.
    pub completion_signal: Vec<f32>,
    /// `[B]` the controller's reward of this step.
    pub reward: Vec<f32>,
    /// `[B]` the controller's discount: 0 where the instruction ended by completion or
    /// timeout or the episode terminated, else 1 (a time-limit truncation bootstraps).
    pub discount: Vec<f32>,
    /// `[B]` 1 where the privileged completion test holds for the current instruction.
    pub completed_label: Vec<u8>,
    /// `[B]` 1 where the instruction ended on this step.
    pub ended: Vec<u8>,
    /// `[B]` 1 where the slot has no instruction and waits for one.
    pub pending: Vec<u8>,
    /// `[B]` control steps into the current instruction.
    pub steps: Vec<u32>,
}

#[derive(Clone, Debug)]
struct Slot {
    goal: Option<Goal>,
    last: Option<Instruction>,
    steps: u32,
    env_reward: f32,
    start_state: Vec<u8>,
    stats: InstructionStats,
    /// The privileged test held on some step of the running instruction.
    label_seen: bool,
}

/// The instruction state of every slot of a batch.
#[derive(Clone, Debug)]
pub struct Instructions {
    config: InstructionConfig,
    slots: Vec<Slot>,
    out: InstructionBatch,
    transitions: Vec<AbstractTransition>,
}

impl Instructions {
    /// The state of `slots` slots, all pending.
    pub fn new(config: InstructionConfig, slots: usize) -> Instructions {
        let slot = Slot {
            goal: None,
            last: None,
            steps: 0,
            env_reward: 0.0,
            start_state: Vec::new(),
            stats: InstructionStats::default(),
            label_seen: false,
        };
        let out = InstructionBatch {
            instruction: vec![Action::COUNT as u8; slots],
            one_hot: vec![0.0; slots * Action::COUNT],
            completion_signal: vec![0.0; slots],
            reward: vec![0.0; slots],
            discount: vec![1.0; slots],
            completed_label: vec![0; slots],
            ended: vec![0; slots],
            pending: vec![1; slots],
            steps: vec![0; slots],
        };
        Instructions {
            config,
            slots: vec![slot; slots],
            out,
            transitions: Vec::new(),
        }
    }

    /// The settings.
    pub fn config(&self) -> &InstructionConfig {
        &self.config
    }

    /// Number of slots.
    pub fn num_slots(&self) -> usize {
        self.slots.len()
    }

    /// The outputs of the latest step.
    pub fn outputs(&self) -> &InstructionBatch {
        &self.out
    }

    /// Whether slot `slot` waits for an instruction.
    pub fn is_pending(&self, slot: usize) -> bool {
        self.out.pending[slot] != 0
    }

    /// The goal slot `slot` is executing, if any.
    pub fn goal(&self, slot: usize) -> Option<&Goal> {
        self.slots[slot].goal.as_ref()
    }

    /// Slot `slot`'s counters over its current episode.
    pub fn stats(&self, slot: usize) -> InstructionStats {
        self.slots[slot].stats
    }

    /// Takes the abstract transitions recorded since the last call (empty unless
    /// `record_transitions`).
    pub fn drain_transitions(&mut self) -> std::vec::Drain<'_, AbstractTransition> {
        self.transitions.drain(..)
    }

    /// Issues `instruction` to slot `slot` at the state `obs`, fixing its goal. A running
    /// instruction is ended first (as completed: the caller decided it is done).
    pub fn issue(&mut self, slot: usize, instruction: Instruction, obs: &ObsView) {
        if self.slots[slot].goal.is_some() {
            self.end(slot, InstructionEnd::Completed, obs.abstract_state, false);
        }
        let s = &mut self.slots[slot];
        s.goal = Some(Goal::new(instruction, obs));
        s.last = Some(instruction);
        s.steps = 0;
        s.env_reward = 0.0;
        s.label_seen = false;
        if self.config.record_transitions {
            s.start_state.clear();
            s.start_state.extend_from_slice(obs.abstract_state);
        }
        s.stats.issued += 1;
        self.out.pending[slot] = 0;
        self.out.steps[slot] = 0;
        self.write_instruction(slot);
    }

    /// The external completion signal for slot `slot` at the state `obs` (with
    /// [`CompletionSource::External`]): `true` ends the running instruction as completed.
    pub fn report_completion(&mut self, slot: usize, completed: bool, obs: &ObsView) {
        if completed && self.slots[slot].goal.is_some() {
            // The label of the latest step belongs to the running goal (issuing resets it).
            if self.out.completed_label[slot] == 0 {
                self.slots[slot].stats.premature += 1;
            }
            self.end(slot, InstructionEnd::Completed, obs.abstract_state, false);
            self.out.completion_signal[slot] = 1.0;
        }
    }

    /// Resets every slot to pending with fresh counters (after a reset of the env).
    pub fn reset_all(&mut self) {
        for i in 0..self.slots.len() {
            self.reset_slot(i);
        }
    }

    fn reset_slot(&mut self, i: usize) {
        let s = &mut self.slots[i];
        s.goal = None;
        s.last = None;
        s.steps = 0;
        s.env_reward = 0.0;
        s.stats = InstructionStats::default();
        let o = &mut self.out;
        o.pending[i] = 1;
        o.completion_signal[i] = 0.0;
        o.reward[i] = 0.0;
        o.discount[i] = 1.0;
        o.completed_label[i] = 0;
        o.ended[i] = 0;
        o.steps[i] = 0;
        self.write_instruction(i);
    }

    fn write_instruction(&mut self, i: usize) {
        let n = Action::COUNT;
        let idx = self.slots[i].last.map_or(n, Instruction::index);
        self.out.instruction[i] = idx as u8;
        let hot = &mut self.out.one_hot[i * n..(i + 1) * n];
        hot.fill(0.0);
        if idx < n {
            hot[idx] = 1.0;
        }
    }

    fn end(&mut self, i: usize, end: InstructionEnd, state: &[u8], terminal: bool) {
        let record = self.config.record_transitions;
        let s = &mut self.slots[i];
        let Some(goal) = s.goal.take() else { return };
        match end {
            InstructionEnd::Completed => s.stats.completed += 1,
            InstructionEnd::TimedOut => {
                s.stats.timed_out += 1;
                s.stats.missed += s.label_seen as u32;
            }
            InstructionEnd::EpisodeEnded => {}
        }
        self.out.ended[i] = 1;
        self.out.pending[i] = 1;
        if record {
            debug_assert_eq!(state.len(), ABSTRACT_LEN);
            self.transitions.push(AbstractTransition {
                slot: i,
                state: std::mem::take(&mut s.start_state),
                instruction: goal.instruction,
                reward: s.env_reward,
                next_state: state.to_vec(),
                terminal,
                dropped: end == InstructionEnd::TimedOut,
                end,
                steps: s.steps,
            });
        }
    }

    /// Advances every slot past the environment step that produced `batch`: counts the step,
    /// computes the completion label and the controller's reward, and ends instructions
    /// (completion under the privileged source, timeout, episode end). Slots whose episode
    /// starts in `batch` are reset.
    pub fn after_step(&mut self, batch: &Batch) {
        let privileged = self.config.completion == CompletionSource::Privileged;
        for i in 0..self.slots.len() {
            if batch.is_first(i) {
                self.reset_slot(i);
                continue;
            }
            self.out.ended[i] = 0;
            self.out.completion_signal[i] = 0.0;
            self.out.reward[i] = 0.0;
            self.out.discount[i] = 1.0;
            self.out.completed_label[i] = 0;
            let obs = batch.slot(i);
            let s = &mut self.slots[i];
            let Some(goal) = s.goal else { continue };
            s.steps += 1;
            s.env_reward += batch.rewards[i];
            let label = goal.is_complete(&obs);
            s.label_seen |= label;
            let timed_out = !label && s.steps >= self.config.time_limit;
            let v = Vec2::new(obs.walker_velocity[0], obs.walker_velocity[1]);
            let reward = self.config.reward.reward(&goal, v, label, timed_out);
            let terminal = batch.is_last(i) && batch.discounts[i] == 0.0;
            self.out.steps[i] = s.steps;
            self.out.reward[i] = reward;
            self.out.completed_label[i] = label as u8;
            let end = if privileged && label {
                Some(InstructionEnd::Completed)
            } else if timed_out {
                Some(InstructionEnd::TimedOut)
            } else if batch.is_last(i) {
                Some(InstructionEnd::EpisodeEnded)
            } else {
                None
            };
            if let Some(end) = end {
                if end == InstructionEnd::Completed {
                    self.out.completion_signal[i] = 1.0;
                }
                let controller_terminal = end != InstructionEnd::EpisodeEnded || terminal;
                self.out.discount[i] = if controller_terminal { 0.0 } else { 1.0 };
                self.end(i, end, obs.abstract_state, terminal);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::env::StepType;
    use crate::world::cell_centre;
    use mujoban_levels::Channel;
    use mujoban_levels::encoding::CHANNELS;

    /// A one-slot batch of a 10x10 room with walls on the border, the player at (5, 5) and
    /// no boxes; the walker at `xy`.
    fn batch(xy: Vec2, step_type: StepType) -> Batch {
        let mut b = Batch::new(1);
        let mut set =
            |r: usize, c: usize, ch: Channel| b.abstract_state[(r * 10 + c) * CHANNELS + ch.index()] = 1;
        for i in 0..10 {
            for (r, c) in [(0, i), (9, i), (i, 0), (i, 9)] {
                set(r, c, Channel::Wall);
            }
        }
        set(5, 5, Channel::Player);
        b.pose[0] = xy.x;
        b.pose[1] = xy.y;
        b.step_types[0] = step_type as u8;
        b
    }

    fn config(completion: CompletionSource) -> InstructionConfig {
        InstructionConfig {
            time_limit: 3,
            completion,
            record_transitions: true,
            ..InstructionConfig::default()
        }
    }

    #[test]
    fn completion_ends_the_instruction_with_the_bonus_and_a_transition() {
        let start = cell_centre(5, 5, 10, 10);
        let mut t = Instructions::new(config(CompletionSource::Privileged), 1);
        let b0 = batch(start, StepType::First);
        assert!(t.is_pending(0));
        t.issue(0, Instruction::East, &b0.slot(0));
        assert!(!t.is_pending(0));
        assert_eq!(&t.outputs().one_hot[..], &[0.0, 1.0, 0.0, 0.0, 0.0]);
        let mut b1 = batch(start + Vec2::new(0.5, 0.0), StepType::Mid);
        b1.rewards[0] = 1.0;
        t.after_step(&b1);
        let o = t.outputs();
        assert_eq!((o.ended[0], o.completed_label[0], o.discount[0]), (0, 0, 1.0));
        let b2 = batch(cell_centre(5, 6, 10, 10), StepType::Mid);
        t.after_step(&b2);
        let o = t.outputs();
        assert_eq!((o.ended[0], o.completed_label[0], o.pending[0]), (1, 1, 1));
        assert_eq!(
            (o.reward[0], o.discount[0], o.completion_signal[0]),
            (4.0, 0.0, 1.0)
        );
        let tr: Vec<_> = t.drain_transitions().collect();
        assert_eq!(tr.len(), 1);
        assert_eq!(
            (tr[0].instruction, tr[0].reward, tr[0].steps),
            (Instruction::East, 1.0, 2)
        );
        assert!(!tr[0].dropped && !tr[0].terminal && tr[0].end == InstructionEnd::Completed);
        assert_eq!(tr[0].state, b0.abstract_state);
        assert_eq!(
            t.stats(0),
            InstructionStats {
                issued: 1,
                completed: 1,
                ..InstructionStats::default()
            }
        );
    }

    #[test]
    fn the_time_limit_ends_it_with_the_penalty_and_drops_the_transition() {
        let start = cell_centre(5, 5, 10, 10);
        let mut t = Instructions::new(config(CompletionSource::Privileged), 1);
        t.issue(0, Instruction::North, &batch(start, StepType::First).slot(0));
        for step in 1..=3 {
            t.after_step(&batch(start, StepType::Mid));
            assert_eq!(t.outputs().ended[0] == 1, step == 3, "step {step}");
        }
        assert_eq!(t.outputs().reward[0], -5.0);
        let tr: Vec<_> = t.drain_transitions().collect();
        assert!(tr[0].dropped && tr[0].end == InstructionEnd::TimedOut);
        assert_eq!(t.stats(0).timed_out, 1);
        // A new episode resets the slot and its counters.
        t.after_step(&batch(start, StepType::First));
        assert!(t.is_pending(0));
        assert_eq!(t.stats(0), InstructionStats::default());
        assert_eq!(t.outputs().instruction[0] as usize, Action::COUNT);
    }

    #[test]
    fn an_external_source_ends_instructions_only_when_told_or_at_the_limit() {
        let start = cell_centre(5, 5, 10, 10);
        let mut t = Instructions::new(config(CompletionSource::External), 1);
        t.issue(0, Instruction::Stay, &batch(start, StepType::First).slot(0));
        let b = batch(start, StepType::Mid);
        t.after_step(&b);
        assert_eq!(
            (t.outputs().completed_label[0], t.outputs().ended[0]),
            (1, 0),
            "label only"
        );
        t.report_completion(0, true, &b.slot(0));
        assert!(t.is_pending(0));
        assert_eq!(t.outputs().completion_signal[0], 1.0);
        assert_eq!(t.stats(0).completed, 1);
        assert_eq!(t.stats(0).premature, 0, "the label held");

        // Declared complete half a cell away from the target: a premature completion.
        t.issue(0, Instruction::East, &b.slot(0));
        let away = batch(start + Vec2::new(0.5, 0.0), StepType::Mid);
        t.after_step(&away);
        assert_eq!(t.outputs().completed_label[0], 0);
        t.report_completion(0, true, &away.slot(0));
        assert_eq!((t.stats(0).completed, t.stats(0).premature), (2, 1));

        // Complete on a step but never declared so, then off the target until the limit:
        // the timeout counts a missed completion.
        t.issue(0, Instruction::East, &b.slot(0));
        t.after_step(&batch(start + Vec2::new(1.0, 0.0), StepType::Mid));
        assert_eq!(t.outputs().completed_label[0], 1);
        t.after_step(&b);
        t.after_step(&b);
        assert_eq!((t.stats(0).timed_out, t.stats(0).missed), (1, 1));
    }
}
