//! The learned controller's inputs, one definition for training and acting: the egocentric
//! image at [`IMAGE_SIZE`] and the vector of [`FEATURES`] numbers built from what the agent
//! observes (pose, proprioception) and from its own instruction (the goal fixed from the
//! agent's abstract state when the instruction was issued).

use mujoban_levels::Action;
use mujoban_sim::instruction::{Goal, INSTRUCTION_TIME_LIMIT};
use mujoban_sim::{ObsView, PROPRIO_LEN};

/// Side of the image the network reads, pixels: the 64x64 egocentric render averaged over
/// 2x2 blocks (a quarter of the pixels to store and to convolve; boxes and pegs one cell
/// ahead stay several pixels wide).
pub const IMAGE_SIZE: usize = 32;

/// Bytes of one input image (`IMAGE_SIZE^2` RGB).
pub const IMAGE_BYTES: usize = IMAGE_SIZE * IMAGE_SIZE * 3;

/// Numbers in the vector input, in this order:
/// - 2: the goal's walker target minus the walker's position, in the head frame (x forward,
///   y left), metres;
/// - 2: the same in the world frame;
/// - 2: cosine and sine of the heading;
/// - 9: proprioception (velocimeter / 2, gyro / 5, accelerometer / 10 with gravity removed);
/// - 5: the instruction one-hot (`Action::ALL` order);
/// - 2: the goal pushes a box; the move is infeasible (both from the agent's abstract state);
/// - 1: the previous completion signal (1 on an instruction's first step after a completion);
/// - 1: control steps into the instruction / 120.
pub const FEATURES: usize = 24;

/// Averages a `[2S, 2S, 3]` egocentric image over 2x2 blocks into `out` (`[S, S, 3]`,
/// `S = IMAGE_SIZE`).
///
/// # Panics
/// If `image` is not `(2 * IMAGE_SIZE)^2 * 3` bytes or `out` not [`IMAGE_BYTES`].
pub fn downsample(image: &[u8], out: &mut [u8]) {
    let s = IMAGE_SIZE;
    let w = 2 * s;
    assert_eq!(
        image.len(),
        w * w * 3,
        "the controller reads 64x64 RGB egocentric images"
    );
    assert_eq!(out.len(), IMAGE_BYTES);
    for r in 0..s {
        for c in 0..s {
            for ch in 0..3 {
                let at = |rr: usize, cc: usize| image[(rr * w + cc) * 3 + ch] as u32;
                let sum =
                    at(2 * r, 2 * c) + at(2 * r, 2 * c + 1) + at(2 * r + 1, 2 * c) + at(2 * r + 1, 2 * c + 1);
                out[(r * s + c) * 3 + ch] = ((sum + 2) / 4) as u8;
            }
        }
    }
}

/// Writes the [`FEATURES`] inputs of one step into `out`: `goal` is the running instruction,
/// `obs` the current observation, `previous_completion` the completion signal before this
/// step and `steps` the control steps taken under the instruction so far.
///
/// # Panics
/// If `out` is not [`FEATURES`] long.
pub fn write_features(goal: &Goal, obs: &ObsView, previous_completion: bool, steps: u32, out: &mut [f32]) {
    assert_eq!(out.len(), FEATURES);
    let (x, y, yaw) = (obs.pose[0], obs.pose[1], obs.pose[2]);
    let (dx, dy) = (goal.target.x - x, goal.target.y - y);
    let (c, s) = (yaw.cos(), yaw.sin());
    out[0] = c * dx + s * dy;
    out[1] = -s * dx + c * dy;
    out[2] = dx;
    out[3] = dy;
    out[4] = c;
    out[5] = s;
    let p = obs.proprio;
    debug_assert_eq!(p.len(), PROPRIO_LEN);
    for i in 0..3 {
        out[6 + i] = p[i] / 2.0;
        out[9 + i] = p[3 + i] / 5.0;
        out[12 + i] = p[6 + i] / 10.0;
    }
    out[14] = (p[8] - 9.81) / 10.0;
    let hot = &mut out[15..15 + Action::COUNT];
    hot.fill(0.0);
    hot[goal.instruction.index()] = 1.0;
    out[20] = goal.push.is_some() as u8 as f32;
    out[21] = (!goal.feasible) as u8 as f32;
    out[22] = previous_completion as u8 as f32;
    out[23] = steps as f32 / INSTRUCTION_TIME_LIMIT as f32;
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn downsample_averages_blocks() {
        let w = 2 * IMAGE_SIZE;
        let mut image = vec![0u8; w * w * 3];
        // Top-left block: red 0, 100, 100, 200 -> 100.
        for (i, v) in [(0, 0u8), (1, 100), (w, 100), (w + 1, 200)] {
            image[i * 3] = v;
        }
        image[(w * w - 1) * 3 + 2] = 255;
        let mut out = vec![0u8; IMAGE_BYTES];
        downsample(&image, &mut out);
        assert_eq!(out[0], 100);
        assert_eq!(out[IMAGE_BYTES - 1], 64);
        assert_eq!(out.iter().map(|&v| v as u32).sum::<u32>(), 164);
    }
}
