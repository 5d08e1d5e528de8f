//! What the agent (and, for privileged fields, its critics and rewards) sees after each step
//! (WORLD.md section 8), for one environment ([`Observation`]) and as a borrowed view of one
//! slot of a batch ([`ObsView`]); goals, controllers and planners read [`ObsView`] so that
//! they work the same on a single env and on any slot of a [`Batch`](crate::Batch).
//!
//! The abstract state is encoded by `levels` ([`mujoban_levels::encoding`]), the one
//! definition of its channel order.

use crate::world::{World, world_to_cell};
use mujoban_levels::encoding::{ABSTRACT_LEN, AbstractView, encode};
use mujoban_levels::{Bits, Level, State};
use serde::{Deserialize, Serialize};

/// Length of the proprioception vector: velocimeter, gyro, accelerometer (3 each).
pub const PROPRIO_LEN: usize = 9;

/// One observation, owned (what [`Env`](crate::Env) returns in a [`TimeStep`](crate::TimeStep)).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Observation {
    /// Head-frame velocimeter (m/s), gyro (rad/s), accelerometer (m/s^2, includes gravity:
    /// +9.81 on z at rest). Head frame: x forward (the face), y left, z up.
    pub proprio: [f32; PROPRIO_LEN],
    /// Walker `(x, y, yaw)`: ball centre in metres and heading in radians.
    pub pose: [f32; 3],
    /// Privileged: the abstract state (`levels` encoding, 10 x 10 x 4) with the rounding rule
    /// of WORLD.md section 8.
    pub abstract_state: Vec<u8>,
    /// Privileged: box centres, metres, in level order.
    pub box_poses: Vec<[f32; 3]>,
    /// Privileged: walker linear velocity (world frame, m/s) then angular velocity (rad/s).
    pub walker_velocity: [f32; 6],
}

/// A borrowed observation of one environment or one slot of a batch. Image fields are empty
/// when the environment renders no pixels.
#[derive(Clone, Copy, Debug)]
pub struct ObsView<'a> {
    /// See [`Observation::proprio`].
    pub proprio: &'a [f32; PROPRIO_LEN],
    /// See [`Observation::pose`].
    pub pose: &'a [f32; 3],
    /// See [`Observation::abstract_state`] ([`ABSTRACT_LEN`] bytes).
    pub abstract_state: &'a [u8],
    /// See [`Observation::box_poses`] (this slot's boxes only).
    pub box_poses: &'a [[f32; 3]],
    /// See [`Observation::walker_velocity`].
    pub walker_velocity: &'a [f32; 6],
    /// Egocentric RGB image `[H, W, 3]`, or empty.
    pub egocentric: &'a [u8],
    /// Top-down RGB image `[H, W, 3]`, or empty.
    pub top_down: &'a [u8],
}

impl ObsView<'_> {
    /// The abstract state as a [`AbstractView`] of the 10x10 arena.
    pub fn abstract_view(&self) -> AbstractView<'_> {
        AbstractView::padded(self.abstract_state).expect("observations hold 10x10x4 abstract states")
    }
}

/// Replaces non-finite values by zero so a diverged step never leaks NaN to a learner.
pub(crate) fn finite_or_zero(x: f32) -> f32 {
    if x.is_finite() { x } else { 0.0 }
}

/// The player cell by the rounding rule: the walker's cell, unless a box rounds to the same
/// cell (or the walker rounds outside the grid), in which case the previous cell is kept.
pub fn player_cell(world: &World, previous: (usize, usize)) -> (usize, usize) {
    let (w, h) = world.grid_size();
    let p = world.walker().state(&world.physics).position;
    let Some(cell) = world_to_cell(p.truncate(), w, h) else {
        return previous;
    };
    let on_box = world
        .box_positions()
        .any(|b| world_to_cell(b.truncate(), w, h) == Some(cell));
    if on_box { previous } else { cell }
}

/// Writes the abstract state of `world` (walls and targets of `level`, the walker at cell
/// `player`, each box at the cell its centre rounds to) into `out` ([`ABSTRACT_LEN`] bytes).
pub fn write_abstract_state(level: &Level, world: &World, player: (usize, usize), out: &mut [u8]) {
    let (w, h) = world.grid_size();
    let mut boxes = Bits::EMPTY;
    for b in world.box_positions() {
        if let Some((r, c)) = world_to_cell(b.truncate(), w, h) {
            boxes.insert(r * w + c);
        }
    }
    let state = State {
        player: player.0 * w + player.1,
        boxes,
    };
    encode(level.grid(), &state, out);
}

/// Writes proprio, pose and walker velocity (non-finite values as 0).
pub fn write_walker(
    world: &World,
    proprio: &mut [f32; PROPRIO_LEN],
    pose: &mut [f32; 3],
    velocity: &mut [f32; 6],
) {
    let walker = world.walker();
    let s = walker.state(&world.physics);
    *proprio = walker.proprio(&world.physics).map(finite_or_zero);
    *pose = [s.position.x, s.position.y, s.yaw].map(finite_or_zero);
    *velocity = [
        s.linvel.x, s.linvel.y, s.linvel.z, s.angvel.x, s.angvel.y, s.angvel.z,
    ]
    .map(finite_or_zero);
}

impl Observation {
    /// An empty observation with buffers of the right sizes for `num_boxes` boxes.
    pub fn empty(num_boxes: usize) -> Observation {
        Observation {
            proprio: [0.0; PROPRIO_LEN],
            pose: [0.0; 3],
            abstract_state: vec![0; ABSTRACT_LEN],
            box_poses: vec![[0.0; 3]; num_boxes],
            walker_velocity: [0.0; 6],
        }
    }

    /// Fills every field from the world.
    pub fn fill(&mut self, level: &Level, world: &World, player: (usize, usize)) {
        write_walker(
            world,
            &mut self.proprio,
            &mut self.pose,
            &mut self.walker_velocity,
        );
        self.abstract_state.resize(ABSTRACT_LEN, 0);
        write_abstract_state(level, world, player, &mut self.abstract_state);
        self.box_poses.clear();
        self.box_poses
            .extend(world.box_positions().map(|b| b.to_array().map(finite_or_zero)));
    }

    /// A borrowed view (no images).
    pub fn view(&self) -> ObsView<'_> {
        ObsView {
            proprio: &self.proprio,
            pose: &self.pose,
            abstract_state: &self.abstract_state,
            box_poses: &self.box_poses,
            walker_velocity: &self.walker_velocity,
            egocentric: &[],
            top_down: &[],
        }
    }
}
