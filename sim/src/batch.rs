//! The batched observation: one struct of arrays for `B` slots that every batched
//! environment fills ([`VecEnv`](crate::VecEnv) the physical fields,
//! `mujoban_render::PixelVecEnv` the images too) and that training and evaluation both read.
//!
//! Every array is slot-major: slot `i`'s entries are the `i`-th chunk of the per-slot size
//! given on the field. [`Batch::slot`] borrows one slot as an [`ObsView`].

use crate::env::StepType;
use crate::observation::{ObsView, PROPRIO_LEN};
use mujoban_levels::encoding::ABSTRACT_LEN;

/// Box poses stored per slot in [`Batch::box_poses`]; levels with more boxes report their
/// true count in `num_boxes` and the first `MAX_BOXES` poses.
pub const MAX_BOXES: usize = 8;

/// Struct-of-arrays outputs of a batched environment, `B` = number of slots.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Batch {
    /// `[B]` step type as `StepType as u8` (0 first, 1 mid, 2 last); a `First` entry marks
    /// the start of a slot's episode.
    pub step_types: Vec<u8>,
    /// `[B]` rewards.
    pub rewards: Vec<f32>,
    /// `[B]` discounts.
    pub discounts: Vec<f32>,
    /// `[B]` 1 where the episode was solved on this step.
    pub solved: Vec<u8>,
    /// `[B]` 1 where the time limit ended the episode on this step.
    pub truncated: Vec<u8>,
    /// `[B]` 1 where the physics diverged on this step.
    pub diverged: Vec<u8>,
    /// `[B * 3]` walker (x, y, yaw).
    pub pose: Vec<f32>,
    /// `[B * 9]` velocimeter, gyro, accelerometer (head frame).
    pub proprio: Vec<f32>,
    /// `[B * 6]` walker linear and angular velocity (world frame).
    pub walker_velocity: Vec<f32>,
    /// `[B * 400]` abstract state, `[slot][row][col][channel]` (`levels` encoding).
    pub abstract_state: Vec<u8>,
    /// `[B * MAX_BOXES * 3]` box centres (unused entries 0).
    pub box_poses: Vec<f32>,
    /// `[B]` number of boxes of each slot's level.
    pub num_boxes: Vec<u8>,
    /// `[B * H * W * 3]` egocentric RGB images; empty when no pixels are rendered.
    pub egocentric: Vec<u8>,
    /// `(H, W)` of the egocentric images, `(0, 0)` without pixels.
    pub egocentric_size: (usize, usize),
    /// `[B * H * W * 3]` top-down RGB images; empty unless asked for.
    pub top_down: Vec<u8>,
    /// `(H, W)` of the top-down images, `(0, 0)` without them.
    pub top_down_size: (usize, usize),
}

impl Batch {
    /// Buffers for `b` slots, without images.
    pub fn new(b: usize) -> Batch {
        Batch {
            step_types: vec![0; b],
            rewards: vec![0.0; b],
            discounts: vec![1.0; b],
            solved: vec![0; b],
            truncated: vec![0; b],
            diverged: vec![0; b],
            pose: vec![0.0; b * 3],
            proprio: vec![0.0; b * PROPRIO_LEN],
            walker_velocity: vec![0.0; b * 6],
            abstract_state: vec![0; b * ABSTRACT_LEN],
            box_poses: vec![0.0; b * MAX_BOXES * 3],
            num_boxes: vec![0; b],
            egocentric: Vec::new(),
            egocentric_size: (0, 0),
            top_down: Vec::new(),
            top_down_size: (0, 0),
        }
    }

    /// Number of slots `B`.
    pub fn len(&self) -> usize {
        self.step_types.len()
    }

    /// True for a batch of no slots (never made by the environments).
    pub fn is_empty(&self) -> bool {
        self.step_types.is_empty()
    }

    /// The step type of slot `i`.
    pub fn step_type(&self, i: usize) -> StepType {
        match self.step_types[i] {
            0 => StepType::First,
            1 => StepType::Mid,
            _ => StepType::Last,
        }
    }

    /// Slot `i` starts an episode here (after a reset or an auto-reset).
    pub fn is_first(&self, i: usize) -> bool {
        self.step_types[i] == StepType::First as u8
    }

    /// Slot `i`'s episode ended on this step.
    pub fn is_last(&self, i: usize) -> bool {
        self.step_types[i] == StepType::Last as u8
    }

    /// Bytes of one egocentric image (0 without pixels).
    pub fn egocentric_bytes(&self) -> usize {
        self.egocentric_size.0 * self.egocentric_size.1 * 3
    }

    /// Bytes of one top-down image (0 without them).
    pub fn top_down_bytes(&self) -> usize {
        self.top_down_size.0 * self.top_down_size.1 * 3
    }

    /// Slot `i` as a borrowed observation.
    ///
    /// # Panics
    /// If `i >= self.len()`.
    pub fn slot(&self, i: usize) -> ObsView<'_> {
        let nb = (self.num_boxes[i] as usize).min(MAX_BOXES);
        let boxes = &self.box_poses[i * MAX_BOXES * 3..(i + 1) * MAX_BOXES * 3];
        let (ego, top) = (self.egocentric_bytes(), self.top_down_bytes());
        ObsView {
            proprio: self.proprio[i * PROPRIO_LEN..(i + 1) * PROPRIO_LEN]
                .try_into()
                .expect("proprio chunk"),
            pose: self.pose[i * 3..(i + 1) * 3].try_into().expect("pose chunk"),
            abstract_state: &self.abstract_state[i * ABSTRACT_LEN..(i + 1) * ABSTRACT_LEN],
            box_poses: &boxes.as_chunks::<3>().0[..nb],
            walker_velocity: self.walker_velocity[i * 6..(i + 1) * 6]
                .try_into()
                .expect("velocity chunk"),
            egocentric: self.egocentric.get(i * ego..(i + 1) * ego).unwrap_or(&[]),
            top_down: self.top_down.get(i * top..(i + 1) * top).unwrap_or(&[]),
        }
    }
}
