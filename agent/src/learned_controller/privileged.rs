//! The asymmetric critic's inputs (AGENT.md section 2: "pose, box poses, proprio, action"):
//! privileged state that the controller never reads, used only in training. One definition
//! for acting (where the rows are written) and learning.

use super::inputs::FEATURES;
use glam::Vec2;
use mujoban_sim::ObsView;
use mujoban_sim::instruction::Goal;

/// Numbers in the critic's state input (the action is appended by the critic), in this order:
/// - [`FEATURES`]: the controller's own vector inputs (target offsets, heading, proprioception,
///   instruction, flags, previous completion, steps into the instruction);
/// - 5: the walker's linear velocity (x, y, m/s) and angular velocity (x, y, z, rad/s / 10),
///   world frame;
/// - 2: the walker's velocity along and across the instructed move (zero for stay or an
///   infeasible move);
/// - 2: the pushed box minus its destination, metres (zero without a push);
/// - 2: the pushed box minus the walker, metres (zero without a push);
/// - 2: the box nearest the walker minus the walker, metres.
pub const CRITIC_FEATURES: usize = FEATURES + 13;

/// Writes the critic's inputs of one step into `out`: `features` are the controller's inputs
/// of the same step (written by [`super::inputs::write_features`]).
///
/// # Panics
/// If `features` is not [`FEATURES`] long or `out` not [`CRITIC_FEATURES`].
pub fn write_critic_features(goal: &Goal, obs: &ObsView, features: &[f32], out: &mut [f32]) {
    assert_eq!(features.len(), FEATURES);
    assert_eq!(out.len(), CRITIC_FEATURES);
    out[..FEATURES].copy_from_slice(features);
    let v = obs.walker_velocity;
    let rest = &mut out[FEATURES..];
    rest[0] = v[0];
    rest[1] = v[1];
    rest[2] = v[3] / 10.0;
    rest[3] = v[4] / 10.0;
    rest[4] = v[5] / 10.0;
    let heading = goal.heading();
    let velocity = Vec2::new(v[0], v[1]);
    rest[5] = velocity.dot(heading);
    rest[6] = velocity.perp_dot(heading);
    let walker = Vec2::new(obs.pose[0], obs.pose[1]);
    let centre = |b: &[f32; 3]| Vec2::new(b[0], b[1]);
    let (to_destination, from_walker) = match goal.push {
        Some(p) => {
            let b = centre(&obs.box_poses[p.box_index]);
            (b - p.to, b - walker)
        }
        None => (Vec2::ZERO, Vec2::ZERO),
    };
    rest[7] = to_destination.x;
    rest[8] = to_destination.y;
    rest[9] = from_walker.x;
    rest[10] = from_walker.y;
    let nearest = obs
        .box_poses
        .iter()
        .map(|b| centre(b) - walker)
        .min_by(|a, b| a.length_squared().total_cmp(&b.length_squared()))
        .unwrap_or(Vec2::ZERO);
    rest[11] = nearest.x;
    rest[12] = nearest.y;
}
