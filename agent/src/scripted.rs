//! A scripted feedback controller for the rolling ball, on privileged pose and box poses.
//!
//! The ball rolls along its head's facing axis, forwards or backwards alike, so the controller
//! never turns round: it faces whichever of the instructed axis or its opposite is nearer,
//! steers onto the grid line through the cell centres (pegs punish any diagonal), and
//! controls its speed along the line with a position-velocity cascade. A push drives the ball
//! against the box, slowing as the box nears the next cell's centre, then backs off onto the
//! centre of the cell the box left, which is where the completion test wants the walker.

use crate::controller::Controller;
use glam::Vec2;
use mujoban_sim::instruction::Goal;
use mujoban_sim::{
    ObsView,
    walker::BALL_RADIUS,
    world::{BOX_HALF_EXTENTS, GROUND_FRICTION},
};
use serde::{Deserialize, Serialize};

/// Gains and limits of [`ScriptedController`]; every field has a default.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ScriptedConfig {
    /// Position gain: desired speed per metre of remaining distance, 1/s (default 3.0).
    pub k_position: f32,
    /// Speed gain: roll command per m/s of speed error (default 1.2).
    pub k_speed: f32,
    /// Cruise speed between cells, m/s (default 1.6).
    pub cruise_speed: f32,
    /// Speed while pushing a box, m/s (default 0.9).
    pub push_speed: f32,
    /// Heading gain: desired yaw rate per radian of heading error, 1/s (default 8.0).
    pub k_heading: f32,
    /// Yaw-rate gain: steer command per rad/s of yaw-rate error (default 0.35).
    pub k_yaw_rate: f32,
    /// Largest commanded yaw rate, rad/s (default 5.0).
    pub max_yaw_rate: f32,
    /// Lateral gain: heading correction per metre off the grid line, rad/m (default 2.0).
    pub k_lateral: f32,
    /// Heading error above which the ball turns before it rolls, radians (default 0.5).
    pub turn_first: f32,
    /// The push phase ends when the box is this close to its destination plus its sliding
    /// distance at the current speed, metres (default 0.012). Boxes must end near the centre:
    /// a box more than 0.05 m off a grid line jams on a peg when pushed across it.
    pub push_done: f32,
    /// Once the ball has backed away from the box (a gap of more than [`BACKED_OFF`]), a push
    /// whose box is within this distance of its destination is over and the ball retreats,
    /// metres (default 0: it goes back and pushes on until `push_done`). Without it the push
    /// phase is latched: whether the ball pushes on or retreats from a box a few centimetres
    /// short depends on how fast it went at an earlier step, which a learner imitating it
    /// from pixels cannot see (`models/controller/README.md`, "Stage 8").
    pub accept_short: f32,
    /// Lowest speed commanded while the box is short of its destination, m/s (default 0.25).
    pub push_min_speed: f32,
    /// Roll command added while pushing, against the box's static friction (default 0.25).
    pub push_feedforward: f32,
    /// While pushing, the ball holds the line offset by this many times the box's lateral
    /// error, on the other side (default 1.0).
    pub k_box_lateral: f32,
}

impl Default for ScriptedConfig {
    fn default() -> Self {
        ScriptedConfig {
            k_position: 3.0,
            k_speed: 1.2,
            cruise_speed: 1.6,
            push_speed: 0.9,
            k_heading: 8.0,
            k_yaw_rate: 0.35,
            max_yaw_rate: 5.0,
            k_lateral: 2.0,
            turn_first: 0.5,
            push_done: 0.012,
            accept_short: 0.0,
            push_min_speed: 0.25,
            push_feedforward: 0.25,
            k_box_lateral: 1.0,
        }
    }
}

/// Phase of the current instruction.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Phase {
    /// Drive to the goal's walker target.
    Travel,
    /// Drive the box towards its destination.
    Push,
    /// Back off onto the goal's walker target after a push.
    Retreat,
}

/// The scripted controller.
#[derive(Clone, Debug)]
pub struct ScriptedController {
    config: ScriptedConfig,
    phase: Phase,
    /// The grid axis of the move (unit), or zero for stay / infeasible.
    axis: Vec2,
}

impl ScriptedController {
    /// A controller with the given gains.
    pub fn new(config: ScriptedConfig) -> ScriptedController {
        ScriptedController {
            config,
            phase: Phase::Travel,
            axis: Vec2::ZERO,
        }
    }
}

impl Default for ScriptedController {
    fn default() -> Self {
        ScriptedController::new(ScriptedConfig::default())
    }
}

/// Wraps an angle to (-pi, pi].
fn wrap(a: f32) -> f32 {
    let t = std::f32::consts::TAU;
    let mut a = a % t;
    if a > std::f32::consts::PI {
        a -= t;
    } else if a <= -std::f32::consts::PI {
        a += t;
    }
    a
}

/// Distance from the ball centre to a box centre when they touch face-on, metres.
const CONTACT: f32 = BALL_RADIUS + BOX_HALF_EXTENTS.x;

/// Gap between ball and box, beyond touching, from which the ball has backed off, metres.
pub const BACKED_OFF: f32 = 0.05;

/// Deceleration of a sliding box, m/s^2: box-ground friction times g.
const BOX_DECELERATION: f32 = GROUND_FRICTION * 9.81;

impl Controller for ScriptedController {
    fn begin(&mut self, goal: &Goal, _obs: &ObsView) {
        self.axis = goal.heading();
        self.phase = if goal.push.is_some() {
            Phase::Push
        } else {
            Phase::Travel
        };
    }

    fn act(&mut self, goal: &Goal, obs: &ObsView, action: &mut [f32]) {
        let c = &self.config;
        let p = Vec2::new(obs.pose[0], obs.pose[1]);
        let yaw = obs.pose[2];
        let v = Vec2::new(obs.walker_velocity[0], obs.walker_velocity[1]);
        let yaw_rate = obs.walker_velocity[5];
        let facing = Vec2::from_angle(yaw);

        // Reference: a point to reach along an axis, a line to stay on, a speed limit, and a
        // floor on the speed with a feedforward while a box must keep moving.
        let mut min_speed = 0.0;
        let mut feedforward = 0.0;
        if let (Phase::Push, Some(push)) = (self.phase, goal.push) {
            let b = Vec2::from_slice(&obs.box_poses[push.box_index][..2]);
            let remaining = (push.to - b).dot(self.axis);
            let speed = v.dot(self.axis).max(0.0);
            let backed_off = (b - p).dot(self.axis) > CONTACT + BACKED_OFF;
            if remaining <= c.push_done + speed * speed / (2.0 * BOX_DECELERATION)
                || (backed_off && remaining <= c.accept_short)
            {
                self.phase = Phase::Retreat;
            } else {
                min_speed = c.push_min_speed;
                let touching = (b - p).dot(self.axis) < CONTACT + 0.02;
                if touching {
                    feedforward = c.push_feedforward;
                }
            }
        }
        let (axis, target, line_point, speed) = match (self.phase, goal.push) {
            (Phase::Push, Some(push)) => {
                // Aim the ball where it touches the box at its destination. Laterally, hold the
                // grid line, offset against the box's own lateral error: ball-box friction then
                // drags the box back towards the line instead of away from it.
                let b = Vec2::from_slice(&obs.box_poses[push.box_index][..2]);
                let normal = self.axis.perp();
                let box_error = (b - push.to).dot(normal);
                let line = push.to - normal * (c.k_box_lateral * box_error);
                (self.axis, push.to - self.axis * CONTACT, line, c.push_speed)
            }
            _ if self.axis == Vec2::ZERO => {
                // Stay: hold the centre, on whichever axis the error lies.
                let e = goal.target - p;
                let axis = if e.length() > 1e-3 { e.normalize() } else { facing };
                (axis, goal.target, goal.target, c.cruise_speed)
            }
            _ => (self.axis, goal.target, goal.target, c.cruise_speed),
        };

        // Face the axis or its opposite, tilted to come back onto the line.
        let normal = axis.perp();
        let lateral = (p - line_point).dot(normal);
        let sign = if facing.dot(axis) >= 0.0 { 1.0 } else { -1.0 };
        let correction = (-c.k_lateral * lateral).clamp(-0.6, 0.6);
        let along_dist = (target - p).dot(axis);
        // Steering towards the line only makes sense while moving along it.
        let tilt = if along_dist.abs() > 0.05 {
            correction * along_dist.signum()
        } else {
            0.0
        };
        let desired_yaw = (axis * sign).to_angle() + tilt;
        let heading_error = wrap(desired_yaw - yaw);
        let yaw_rate_cmd = (c.k_heading * heading_error).clamp(-c.max_yaw_rate, c.max_yaw_rate);
        let steer = -(c.k_yaw_rate * (yaw_rate_cmd - yaw_rate)).clamp(-1.0, 1.0);

        // Speed along the axis; the ball's push along its facing is what we command.
        let mut v_cmd = (c.k_position * along_dist).clamp(-speed, speed);
        if min_speed > 0.0 {
            v_cmd = v_cmd.max(min_speed);
        }
        let v_along = v.dot(axis);
        let accel = c.k_speed * (v_cmd - v_along) + feedforward;
        let alignment = facing.dot(axis) * sign; // cos of the heading error, >= 0
        let gate = if heading_error.abs() > c.turn_first {
            0.0
        } else {
            alignment
        };
        // u = -1 rolls forward (along the facing); along the axis that is `sign` times it.
        let roll = -(accel * sign * gate).clamp(-1.0, 1.0);

        action[0] = roll;
        action[1] = steer;
        for a in action.iter_mut().skip(2) {
            *a = 0.0;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use mujoban_sim::instruction::{Instruction, Push};
    use mujoban_sim::observation::PROPRIO_LEN;

    /// The roll the controller commands at its first step of a push north from (0, 0) into a
    /// box bound for (0, 1), with the ball at rest at `walker_y` facing north and the box 3 cm
    /// short of its destination.
    fn first_roll(config: ScriptedConfig, walker_y: f32) -> f32 {
        let goal = Goal {
            instruction: Instruction::North,
            from_cell: (5, 5),
            cell: (4, 5),
            target: Vec2::ZERO,
            push: Some(Push {
                box_index: 0,
                to_cell: (3, 5),
                to: Vec2::new(0.0, 1.0),
            }),
            feasible: true,
        };
        let boxes = [[0.0, 0.97, 0.0]];
        let pose = [0.0, walker_y, std::f32::consts::FRAC_PI_2];
        let obs = ObsView {
            proprio: &[0.0; PROPRIO_LEN],
            pose: &pose,
            abstract_state: &[],
            box_poses: &boxes,
            walker_velocity: &[0.0; 6],
            egocentric: &[],
            top_down: &[],
        };
        let mut c = ScriptedController::new(config);
        c.begin(&goal, &obs);
        let mut action = [0.0; 2];
        c.act(&goal, &obs, &mut action);
        action[0]
    }

    #[test]
    fn a_box_a_little_short_is_pushed_on_unless_the_ball_backed_off_and_accepts_it() {
        // Roll -1 drives the ball forwards along its facing (north), +1 backwards.
        let touching = 0.97 - CONTACT;
        let backed_off = touching - 0.25;
        let latched = ScriptedConfig::default();
        let accepting = ScriptedConfig {
            accept_short: 0.05,
            ..latched
        };
        assert!(first_roll(latched, touching) < -0.1);
        assert!(first_roll(latched, backed_off) < -0.1);
        assert!(first_roll(accepting, touching) < -0.1);
        assert!(first_roll(accepting, backed_off) > 0.1);
    }
}
