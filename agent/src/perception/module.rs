//! Perception as a modular agent's first stage: one belief per slot over a shared network,
//! updated in one batched forward pass for the slots due a frame, its current estimate read
//! by the planner (and the instruction layer's goals) in place of the true abstract state.
//! How the logits are read into that estimate is the model folder's choice
//! ([`PerceptionActing`], its `acting.toml`), and so is whether the agent first looks around.

use super::decode::Decode;
use super::explore::Explore;
use super::geometry::{hidden_by_walls, walls_of};
use super::look_around::LookAround;
use super::net::{CELLS, IMAGE_BYTES, PerceptionNet};
use crate::error::{Error, Result};
use mujoban_levels::CHANNELS;
use mujoban_sim::Batch;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// How a perception model folder's network is read; every field has a default.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PerceptionActing {
    /// The rule that turns logits into the estimate (default [`Decode::Independent`]).
    pub decode: Decode,
    /// When the agent turns on the spot before it plans on this module's estimate (default
    /// none; see [`LookAround`]).
    pub look_around: LookAround,
    /// Whether a cell that the walls of the current estimate hide from the camera is read as
    /// out of view (default `false`; see [`hidden_by_walls`]): the frame then shows the
    /// wall in front, not the cell.
    pub occlusion: bool,
    /// How much the agent carrying this module explores before its planner plans (default
    /// none; see [`Explore`]).
    pub explore: Explore,
    /// Whether the agent carrying this module writes each push it completes into the
    /// estimate (default `false`; see [`Perception::moved_box`]).
    pub remember_pushes: bool,
}

impl PerceptionActing {
    /// The settings of the model folder `dir`: its `acting.toml`, or the defaults where the
    /// folder has none.
    pub fn load(dir: &Path) -> Result<PerceptionActing> {
        crate::models::load_acting(dir)
    }
}

struct SlotBelief {
    state: Vec<f32>,
    steps: u32,
    estimate: Vec<u8>,
    /// Whether the last [`Perception::observe`] read a frame of this slot.
    read: bool,
}

/// Learned perception for a batch of slots.
pub struct Perception {
    net: PerceptionNet,
    decode: Decode,
    look_around: LookAround,
    occlusion: bool,
    explore: Explore,
    remember_pushes: bool,
    slots: Vec<SlotBelief>,
}

impl Perception {
    /// Perception with `net`, read by `decode` (no slots yet: they appear with the first
    /// batch).
    pub fn new(net: PerceptionNet, decode: Decode) -> Perception {
        Perception {
            net,
            decode,
            look_around: LookAround::NONE,
            occlusion: false,
            explore: Explore::default(),
            remember_pushes: false,
            slots: Vec::new(),
        }
    }

    /// The same module, reading cells hidden behind its estimate's walls as out of view when
    /// `occlusion` is set (see [`PerceptionActing::occlusion`]).
    pub fn with_occlusion(mut self, occlusion: bool) -> Perception {
        self.occlusion = occlusion;
        self
    }

    /// The same module, asking the agent that carries it to look around as `look_around`
    /// says.
    pub fn with_look_around(mut self, look_around: LookAround) -> Perception {
        self.look_around = look_around;
        self
    }

    /// Loads the model folder `dir` (see [`PerceptionNet::load`]) with the decode rule and
    /// look-around of its `acting.toml` ([`PerceptionActing`]); a folder without weights is
    /// [`Error::NotTrained`] naming the command that trains it.
    pub fn load(dir: &Path) -> Result<Perception> {
        if !mujoban_learn::run::has_weights(dir) {
            return Err(Error::NotTrained {
                module: "perception",
                command: "mujoban train perception --preset cpu",
            });
        }
        let acting = PerceptionActing::load(dir)?;
        Ok(Perception::new(PerceptionNet::load(dir)?, acting.decode)
            .with_look_around(acting.look_around)
            .with_occlusion(acting.occlusion)
            .with_explore(acting.explore)
            .with_remember_pushes(acting.remember_pushes))
    }

    /// Advances every slot's belief by `batch`: a slot starting an episode forgets the last
    /// one, and a slot reads a frame on its episode's steps 0, `frame_skip`, `2 frame_skip`, ...
    /// (slots whose episode just ended read nothing).
    pub fn observe(&mut self, batch: &Batch) -> Result<()> {
        let n = batch.len();
        while self.slots.len() < n {
            self.slots.push(SlotBelief {
                state: self.net.initial_state(),
                steps: 0,
                estimate: vec![0; CELLS * CHANNELS],
                read: false,
            });
        }
        self.slots.truncate(n);
        let skip = self.net.config().frame_skip;
        let ego = batch.egocentric_bytes();
        if ego != IMAGE_BYTES {
            return Err(Error::Config(format!(
                "perception reads 64x64 egocentric renders ({IMAGE_BYTES} bytes), the batch has {ego}"
            )));
        }
        let mut due = Vec::new();
        for (i, s) in self.slots.iter_mut().enumerate() {
            if batch.is_first(i) {
                s.state.fill(0.0);
                s.estimate.fill(0);
                s.steps = 0;
            }
            s.read = !batch.is_last(i) && s.steps.is_multiple_of(skip);
            if s.read {
                due.push(i);
            }
            s.steps += 1;
        }
        if due.is_empty() {
            return Ok(());
        }
        let mut images = Vec::with_capacity(due.len() * IMAGE_BYTES);
        let mut poses = Vec::with_capacity(due.len());
        for &i in &due {
            images.extend_from_slice(&batch.egocentric[i * ego..(i + 1) * ego]);
            poses.push(*batch.slot(i).pose);
        }
        let mut estimates = vec![0u8; due.len() * CELLS * CHANNELS];
        let mut states: Vec<Vec<f32>> = due
            .iter()
            .map(|&i| std::mem::take(&mut self.slots[i].state))
            .collect();
        let hidden: Option<Vec<[bool; CELLS]>> = self.occlusion.then(|| {
            due.iter()
                .zip(&poses)
                .map(|(&i, &pose)| hidden_by_walls(pose, &walls_of(&self.slots[i].estimate)))
                .collect()
        });
        let mut refs: Vec<&mut Vec<f32>> = states.iter_mut().collect();
        self.net.step(
            &images,
            &poses,
            hidden.as_deref(),
            &mut refs,
            self.decode,
            &mut estimates,
        )?;
        let per = CELLS * CHANNELS;
        for (k, (&i, state)) in due.iter().zip(states).enumerate() {
            let s = &mut self.slots[i];
            s.state = state;
            s.estimate.copy_from_slice(&estimates[k * per..(k + 1) * per]);
        }
        Ok(())
    }

    /// The network.
    pub fn net(&self) -> &PerceptionNet {
        &self.net
    }

    /// The rule that reads the network's logits.
    pub fn decode(&self) -> Decode {
        self.decode
    }

    /// The same module, asking the agent that carries it to explore as `explore` says.
    pub fn with_explore(mut self, explore: Explore) -> Perception {
        self.explore = explore;
        self
    }

    /// How much the agent carrying this module explores before it plans.
    pub fn explore(&self) -> Explore {
        self.explore
    }

    /// The same module, asking the agent that carries it to write its completed pushes
    /// into the estimate when `on` (see [`Perception::moved_box`]).
    pub fn with_remember_pushes(mut self, on: bool) -> Perception {
        self.remember_pushes = on;
        self
    }

    /// Whether the agent carrying this module writes its completed pushes into the estimate.
    pub fn remember_pushes(&self) -> bool {
        self.remember_pushes
    }

    /// Tells slot `slot`'s belief that the agent has just pushed a box from cell `from` to
    /// cell `to` (row-major over the 10x10 map): the estimate shows the box moved at once,
    /// and the evidence map holds it so ([`PerceptionNet::write_box`]) until frames show
    /// otherwise. Frames alone show it late: after a push the walker stands on the box's
    /// old cell, which the camera does not see, so the evidence map keeps the box there.
    /// A hand-written motion model from the agent's own actions, not learned; the paper's
    /// perception reads frames and poses only.
    pub fn moved_box(&mut self, slot: usize, from: usize, to: usize) {
        let Some(s) = self.slots.get_mut(slot) else { return };
        if from >= CELLS || to >= CELLS {
            return;
        }
        self.net.write_box(&mut s.state, from, false);
        self.net.write_box(&mut s.state, to, true);
        let b = mujoban_levels::Channel::Box.index();
        s.estimate[from * CHANNELS + b] = 0;
        s.estimate[to * CHANNELS + b] = 1;
    }

    /// Whether cells hidden behind the estimate's walls are read as out of view.
    pub fn occlusion(&self) -> bool {
        self.occlusion
    }

    /// When and how long the agent carrying this module looks around.
    pub fn look_around(&self) -> LookAround {
        self.look_around
    }

    /// Whether the last [`Perception::observe`] read a frame of slot `slot`.
    pub fn read_frame(&self, slot: usize) -> bool {
        self.slots.get(slot).is_some_and(|s| s.read)
    }

    /// Slot `slot`'s current estimate of the abstract state (`levels`' encoding, 10x10), or
    /// `None` before a batch with that slot has been observed.
    pub fn estimate(&self, slot: usize) -> Option<&[u8]> {
        self.slots.get(slot).map(|s| s.estimate.as_slice())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::models::ACTING_FILE;
    use crate::perception::geometry::cells_in_view;
    use crate::perception::net::IMAGE_SIZE;
    use mujoban_levels::Channel;
    use mujoban_sim::config::ARENA_SIZE;

    #[test]
    fn a_moved_box_shows_at_once_and_stays_while_its_cells_are_out_of_view() {
        let config = crate::perception::net::tests::tiny_with_evidence();
        let skip = config.frame_skip;
        let n = ARENA_SIZE;
        // The walker at cell (2, 2) looking west (+x is east, yaw 0).
        let at = mujoban_sim::world::cell_centre(2, 2, n, n);
        let pose = [at.x, at.y, std::f32::consts::PI];
        let mut batch = Batch::new(1);
        batch.egocentric = (0..IMAGE_BYTES).map(|i| (i * 13 % 256) as u8).collect();
        batch.egocentric_size = (IMAGE_SIZE, IMAGE_SIZE);
        batch.pose.copy_from_slice(&pose);
        // An episode's first step, then steps up to the next frame read.
        let play = |p: &mut Perception, batch: &mut Batch, push: Option<(usize, usize)>| {
            batch.step_types[0] = 0;
            p.observe(batch).unwrap();
            let mut at_once = None;
            if let Some((from, to)) = push {
                p.moved_box(0, from, to);
                at_once = Some(p.estimate(0).unwrap().to_vec());
            }
            batch.step_types[0] = 1;
            for _ in 0..skip {
                p.observe(batch).unwrap();
            }
            assert!(p.read_frame(0));
            (at_once, p.estimate(0).unwrap().to_vec())
        };
        // An untrained network's own reading, and two cells out of view it reads as box and
        // as no box (the first initialisation that has both): the write must turn both.
        let view = cells_in_view(pose);
        let is_box = |e: &[u8], c: usize| e[c * CHANNELS + Channel::Box.index()] == 1;
        let (net, from, to) = (0..64)
            .find_map(|seed| {
                let net = PerceptionNet::init(config.clone(), seed).unwrap();
                let (_, own) = play(
                    &mut Perception::new(net.clone(), Decode::Independent),
                    &mut batch,
                    None,
                );
                let from = (0..CELLS).find(|&c| !view[c] && is_box(&own, c))?;
                let to = (0..CELLS).find(|&c| !view[c] && !is_box(&own, c))?;
                Some((net, from, to))
            })
            .expect("an initialisation reading both box and no box out of view");
        let mut moved = Perception::new(net, Decode::Independent);
        let (at_once, after) = play(&mut moved, &mut batch, Some((from, to)));
        let at_once = at_once.unwrap();
        assert!(
            !is_box(&at_once, from) && is_box(&at_once, to),
            "the push shows in the estimate at once"
        );
        assert!(
            !is_box(&after, from) && is_box(&after, to),
            "a frame that does not show the cells keeps the push"
        );
    }

    #[test]
    fn acting_reads_the_decode_rule_defaults_without_a_file_and_names_a_bad_one() {
        let dir = std::env::temp_dir().join(format!("mujoban-perception-acting-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        assert_eq!(PerceptionActing::load(&dir).unwrap().decode, Decode::Independent);
        std::fs::write(dir.join(ACTING_FILE), "decode = \"consistent\"\n").unwrap();
        assert_eq!(PerceptionActing::load(&dir).unwrap().decode, Decode::Consistent);
        let text = "decode = \"consistent\"\n[look_around]\nsteps = 40\nafter_timeout = true\n";
        std::fs::write(dir.join(ACTING_FILE), text).unwrap();
        let look = PerceptionActing::load(&dir).unwrap().look_around;
        assert_eq!((look.steps, look.after_timeout), (40, true));
        std::fs::write(dir.join(ACTING_FILE), "decode = \"greedy\"\n").unwrap();
        let err = PerceptionActing::load(&dir).unwrap_err().to_string();
        assert!(err.contains(ACTING_FILE) && err.contains("greedy"), "{err}");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
