//! Adders turn the per-step stream of a batch of environments into replay items: n-step
//! transitions ([`NStepAdder`]) or overlapping fixed-length sequences ([`SequenceAdder`]).
//! A termination has discount 0 and stops the bootstrap; a truncation keeps the discount and
//! bootstraps from the last observation (LEARNING.md section 1).

use super::sequence::{SequenceReplay, SequenceSpec};
use super::transition::{Transition, TransitionReplay};
use serde::{Deserialize, Serialize};
use std::collections::VecDeque;

#[derive(Clone, Debug, Serialize, Deserialize)]
struct Pending {
    obs: Vec<f32>,
    action: Vec<f32>,
    reward: f32,
    discount: f32,
}

/// Builds n-step transitions, one queue per environment slot (serialisable: its queues are
/// part of a checkpoint).
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct NStepAdder {
    n: usize,
    gamma: f32,
    slots: Vec<VecDeque<Pending>>,
}

impl NStepAdder {
    /// An adder for `slots` environments with horizon `n >= 1` and discount `gamma`.
    pub fn new(n: usize, gamma: f32, slots: usize) -> NStepAdder {
        NStepAdder {
            n: n.max(1),
            gamma,
            slots: vec![VecDeque::new(); slots],
        }
    }

    /// Records step `(obs, action) -> (reward, next_obs)` of environment `slot`; `terminal` and
    /// `truncated` say whether the episode ended with it. Writes every transition that became
    /// complete to `replay` and returns how many.
    #[allow(clippy::too_many_arguments)]
    pub fn add(
        &mut self,
        slot: usize,
        obs: &[f32],
        action: &[f32],
        reward: f32,
        terminal: bool,
        truncated: bool,
        next_obs: &[f32],
        replay: &mut TransitionReplay,
    ) -> usize {
        let discount = if terminal { 0.0 } else { self.gamma };
        self.slots[slot].push_back(Pending {
            obs: obs.to_vec(),
            action: action.to_vec(),
            reward,
            discount,
        });
        self.flush(slot, terminal || truncated, next_obs, replay)
    }

    /// Ends slot `slot`'s episode at `next_obs` without a new step, bootstrapping from it (as
    /// a truncation would): the planner's induced end, where the step that failed is dropped
    /// and `next_obs` is the observation before it. Writes the waiting transitions to
    /// `replay` and returns how many.
    pub fn end_episode(&mut self, slot: usize, next_obs: &[f32], replay: &mut TransitionReplay) -> usize {
        self.flush(slot, true, next_obs, replay)
    }

    /// Writes every complete transition of `slot` (all of them when the episode `ended`),
    /// each bootstrapping from `next_obs`.
    fn flush(&mut self, slot: usize, ended: bool, next_obs: &[f32], replay: &mut TransitionReplay) -> usize {
        let queue = &mut self.slots[slot];
        let mut written = 0;
        while queue.len() >= self.n || (ended && !queue.is_empty()) {
            let (mut ret, mut disc) = (0.0f32, 1.0f32);
            for p in queue.iter().take(self.n) {
                ret += disc * p.reward;
                disc *= p.discount;
            }
            let first = queue.pop_front().expect("queue is non-empty");
            replay.insert(Transition {
                obs: &first.obs,
                action: &first.action,
                reward: ret,
                discount: disc,
                next_obs,
            });
            written += 1;
        }
        written
    }

    /// Transitions waiting for later steps (a checkpoint taken now would lose them).
    pub fn pending(&self) -> usize {
        self.slots.iter().map(VecDeque::len).sum()
    }
}

#[derive(Clone, Debug, Default)]
struct SeqSlot {
    obs: Vec<f32>,
    action: Vec<f32>,
    reward: Vec<f32>,
    discount: Vec<f32>,
    log_behaviour: Vec<f32>,
    states: Vec<Vec<f32>>,
    fresh: usize,
}

/// Cuts each slot's stream into sequences of `burn_in + length` steps, starting a new one
/// every `period` steps; an episode's tail is written padded (valid 0) when it ends.
#[derive(Clone, Debug)]
pub struct SequenceAdder {
    spec: SequenceSpec,
    period: usize,
    gamma: f32,
    slots: Vec<SeqSlot>,
}

impl SequenceAdder {
    /// An adder for `slots` environments.
    pub fn new(spec: SequenceSpec, period: usize, gamma: f32, slots: usize) -> SequenceAdder {
        SequenceAdder {
            spec,
            period: period.clamp(1, spec.steps()),
            gamma,
            slots: vec![SeqSlot::default(); slots],
        }
    }

    /// Records one step of `slot`: `state` is the recurrent state before the step,
    /// `log_behaviour` the acting policy's `ln mu(action|obs)`. Returns sequences written.
    #[allow(clippy::too_many_arguments)]
    pub fn add(
        &mut self,
        slot: usize,
        obs: &[f32],
        action: &[f32],
        reward: f32,
        log_behaviour: f32,
        state: &[f32],
        terminal: bool,
        truncated: bool,
        next_obs: &[f32],
        replay: &mut SequenceReplay,
    ) -> usize {
        let spec = self.spec;
        let s = &mut self.slots[slot];
        s.obs.extend_from_slice(obs);
        s.action.extend_from_slice(action);
        s.reward.push(reward);
        s.discount.push(if terminal { 0.0 } else { self.gamma });
        s.log_behaviour.push(log_behaviour);
        s.states.push(state.to_vec());
        s.fresh += 1;
        let l = spec.steps();
        let mut written = 0;
        if s.reward.len() == l {
            write(s, spec, l, next_obs, replay);
            written += 1;
            let p = self.period;
            s.obs.drain(..p * spec.obs_dim);
            s.action.drain(..p * spec.action_dim);
            s.reward.drain(..p);
            s.discount.drain(..p);
            s.log_behaviour.drain(..p);
            s.states.drain(..p);
            s.fresh = 0;
        }
        if terminal || truncated {
            if s.fresh > 0 {
                let n = s.reward.len();
                write(s, spec, n, next_obs, replay);
                written += 1;
            }
            *s = SeqSlot::default();
        }
        written
    }
}

/// Writes the first `n <= L` steps of `s` padded to `L`.
fn write(s: &SeqSlot, spec: SequenceSpec, n: usize, next_obs: &[f32], replay: &mut SequenceReplay) {
    let l = spec.steps();
    let pad = |v: &[f32], width: usize| {
        let mut out = v[..n * width].to_vec();
        out.resize(l * width, 0.0);
        out
    };
    let mut obs = pad(&s.obs, spec.obs_dim);
    obs.truncate(n * spec.obs_dim);
    obs.extend_from_slice(next_obs);
    obs.resize((l + 1) * spec.obs_dim, 0.0);
    let mut valid = vec![1.0; n];
    valid.resize(l, 0.0);
    let state = s.states.first().cloned().unwrap_or_default();
    replay.insert_columns(&[
        &obs,
        &pad(&s.action, spec.action_dim),
        &pad(&s.reward, 1),
        &pad(&s.discount, 1),
        &pad(&s.log_behaviour, 1),
        &valid,
        &state,
    ]);
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::replay::{RateLimiterConfig, TransitionSpec};

    fn transitions() -> TransitionReplay {
        let spec = TransitionSpec {
            obs_dim: 1,
            action_dim: 1,
        };
        TransitionReplay::new(spec, 100, 0, RateLimiterConfig::default()).unwrap()
    }

    /// n = 2, gamma = 0.5, rewards 1, 2, 4 then a termination: the transitions are
    /// (s0: 1 + 0.5*2 = 2, d 0.25, s2), (s1: 2 + 0.5*4 = 4, d 0, s3), (s2: 4, d 0, s3).
    #[test]
    fn nstep_by_hand_with_termination() {
        let mut r = transitions();
        let mut a = NStepAdder::new(2, 0.5, 1);
        let steps = [(1.0, false), (2.0, false), (4.0, true)];
        for (t, (rew, term)) in steps.into_iter().enumerate() {
            let x = t as f32;
            a.add(0, &[x], &[0.0], rew, term, false, &[x + 1.0], &mut r);
        }
        assert_eq!(r.len(), 3);
        assert_eq!(a.pending(), 0);
        let mut seen: Vec<(f32, f32, f32, f32)> = Vec::new();
        let b = r.sample(60);
        for i in 0..60 {
            let row = (b.obs[i], b.reward[i], b.discount[i], b.next_obs[i]);
            if !seen.contains(&row) {
                seen.push(row);
            }
        }
        seen.sort_by(|x, y| x.0.total_cmp(&y.0));
        assert_eq!(
            seen,
            vec![(0.0, 2.0, 0.25, 2.0), (1.0, 4.0, 0.0, 3.0), (2.0, 4.0, 0.0, 3.0)]
        );
    }

    /// A truncation bootstraps: the last transition keeps discount gamma.
    #[test]
    fn truncation_keeps_the_discount() {
        let mut r = transitions();
        let mut a = NStepAdder::new(3, 0.9, 1);
        a.add(0, &[0.0], &[0.0], 1.0, false, true, &[1.0], &mut r);
        let b = r.sample(1);
        assert_eq!((b.reward[0], b.discount[0], b.next_obs[0]), (1.0, 0.9, 1.0));
    }

    /// An induced end (n = 3, gamma = 0.5): after steps s0 -> s1 (reward 1) and s1 -> s2
    /// (reward 2) the step from s2 fails and is dropped; the two waiting transitions bootstrap
    /// from s2: (s0: 1 + 0.5*2 = 2, d 0.25, s2) and (s1: 2, d 0.5, s2). Nothing else is kept.
    #[test]
    fn an_induced_end_bootstraps_from_the_state_before_the_dropped_step() {
        let mut r = transitions();
        let mut a = NStepAdder::new(3, 0.5, 1);
        a.add(0, &[0.0], &[0.0], 1.0, false, false, &[1.0], &mut r);
        a.add(0, &[1.0], &[0.0], 2.0, false, false, &[2.0], &mut r);
        assert_eq!((r.len(), a.pending()), (0, 2));
        assert_eq!(a.end_episode(0, &[2.0], &mut r), 2);
        assert_eq!((r.len(), a.pending()), (2, 0));
        let mut seen: Vec<(f32, f32, f32, f32)> = Vec::new();
        let b = r.sample(40);
        for i in 0..40 {
            let row = (b.obs[i], b.reward[i], b.discount[i], b.next_obs[i]);
            if !seen.contains(&row) {
                seen.push(row);
            }
        }
        seen.sort_by(|x, y| x.0.total_cmp(&y.0));
        assert_eq!(seen, vec![(0.0, 2.0, 0.25, 2.0), (1.0, 2.0, 0.5, 2.0)]);
        assert_eq!(
            a.end_episode(0, &[2.0], &mut r),
            0,
            "an empty queue writes nothing"
        );
    }

    /// burn_in 1 + length 2, period 2: steps 0..5 then an end give sequences [0,1,2] and
    /// [2,3,4], then the padded tail [4, 5] (step 5 is fresh).
    #[test]
    fn sequences_overlap_and_pad() {
        let spec = SequenceSpec {
            obs_dim: 1,
            action_dim: 1,
            state_dim: 1,
            burn_in: 1,
            length: 2,
        };
        let mut r = SequenceReplay::new(spec, 300, 0, RateLimiterConfig::default()).unwrap();
        let mut a = SequenceAdder::new(spec, 2, 0.9, 1);
        let mut written = 0;
        for t in 0..6 {
            let x = t as f32;
            written += a.add(
                0,
                &[x],
                &[x],
                x,
                0.0,
                &[10.0 + x],
                false,
                t == 5,
                &[x + 1.0],
                &mut r,
            );
        }
        assert_eq!(written, 3);
        let mut firsts: Vec<(Vec<f32>, Vec<f32>, Vec<f32>)> = Vec::new();
        let b = r.sample(60);
        for i in 0..60 {
            let row = (
                b.obs[i * 4..i * 4 + 4].to_vec(),
                b.valid[i * 3..i * 3 + 3].to_vec(),
                b.state[i..i + 1].to_vec(),
            );
            if !firsts.contains(&row) {
                firsts.push(row);
            }
        }
        firsts.sort_by(|x, y| x.0[0].total_cmp(&y.0[0]));
        assert_eq!(
            firsts,
            vec![
                (vec![0.0, 1.0, 2.0, 3.0], vec![1.0; 3], vec![10.0]),
                (vec![2.0, 3.0, 4.0, 5.0], vec![1.0; 3], vec![12.0]),
                (vec![4.0, 5.0, 6.0, 0.0], vec![1.0, 1.0, 0.0], vec![14.0]),
            ]
        );
    }
}
