//! What the agent (and, for privileged fields, its critics and rewards) sees after each step
//! (WORLD.md section 8). Pixels are not here: render a [`Scene`](crate::Scene) for those.

use crate::config::ARENA_SIZE;
use crate::world::{World, world_to_cell};
use mujoban_levels::Level;
use serde::{Deserialize, Serialize};

/// Channels of the abstract state, in order.
pub const ABSTRACT_CHANNELS: usize = 4;
/// Channel index of walls.
pub const CH_WALL: usize = 0;
/// Channel index of targets.
pub const CH_TARGET: usize = 1;
/// Channel index of the player.
pub const CH_PLAYER: usize = 2;
/// Channel index of boxes.
pub const CH_BOX: usize = 3;
/// Length of the flattened abstract state: 10 x 10 x 4, row-major `[row][col][channel]`.
pub const ABSTRACT_LEN: usize = ARENA_SIZE * ARENA_SIZE * ABSTRACT_CHANNELS;
/// Length of the proprioception vector: velocimeter, gyro, accelerometer (3 each).
pub const PROPRIO_LEN: usize = 9;

/// One observation.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Observation {
    /// Head-frame velocimeter (m/s), gyro (rad/s), accelerometer (m/s^2, includes gravity:
    /// +9.81 on z at rest). Head frame: x forward (the face), y left, z up.
    pub proprio: [f32; PROPRIO_LEN],
    /// Walker `(x, y, yaw)`: ball centre in metres and heading in radians.
    pub pose: [f32; 3],
    /// Privileged: `[row][col][channel]` booleans as 0/1 (wall, target, player, box) with the
    /// rounding rule of WORLD.md section 8.
    pub abstract_state: Vec<u8>,
    /// Privileged: box centres, metres, in level order.
    pub box_poses: Vec<[f32; 3]>,
    /// Privileged: walker linear velocity (world frame, m/s) then angular velocity (rad/s).
    pub walker_velocity: [f32; 6],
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

/// Writes the abstract state into `out` (length [`ABSTRACT_LEN`]).
pub fn write_abstract_state(level: &Level, world: &World, player: (usize, usize), out: &mut [u8]) {
    let (w, h) = world.grid_size();
    let grid = level.grid();
    out.fill(0);
    for r in 0..h {
        for c in 0..w {
            let cell = grid.index(r, c);
            let o = (r * w + c) * ABSTRACT_CHANNELS;
            out[o + CH_WALL] = grid.is_wall(cell) as u8;
            out[o + CH_TARGET] = grid.is_target(cell) as u8;
        }
    }
    out[(player.0 * w + player.1) * ABSTRACT_CHANNELS + CH_PLAYER] = 1;
    for b in world.box_positions() {
        if let Some((r, c)) = world_to_cell(b.truncate(), w, h) {
            out[(r * w + c) * ABSTRACT_CHANNELS + CH_BOX] = 1;
        }
    }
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
}
