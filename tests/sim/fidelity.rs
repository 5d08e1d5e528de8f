//! Fidelity against the original Mujoban (dm_control 1.0.14 / MuJoCo 2.3.7, 1 ms physics,
//! 0.05 s control steps), figures copied from `reference_traces.json`.
//!
//! Expected physics: at full throttle the rolling ball slips briefly (250 N of drive against
//! 216 N of friction), then rolls with time constant 22.4 kg x 0.2^2 / 2 = 0.45 s towards
//! 5 m/s; released it coasts on the roll damping alone; steering reaches a plateau where the
//! 30 N m drive balances 4 N m s damping and ~4.4 N m of torsional friction. Boxes follow the
//! grid lines between pegs or jam on them. Speed tolerances are 10% (the figure), the
//! straight push's solve step 15%; peg outcomes are qualitative, with stated bounds.

use super::common::*;
use mujoban_sim::StepType;
use std::f32::consts::FRAC_PI_4;

/// Forward speed of `roll_forward_full` (u = [-1, 0]) at 0.2, 0.5, 0.95 and 1.4 s, m/s.
const FORWARD_SPEED: [(f32, f32); 4] = [(0.2, 1.7751), (0.5, 3.3507), (0.95, 4.3951), (1.4, 4.7763)];
/// Distance covered in the first second of `roll_forward_full`, m (x from -3.5 to -0.5123).
const FORWARD_DISTANCE_1S: f32 = 2.9877;
/// `roll_then_coast`: speed at release (1.0 s) and while coasting at 1.4 and 2.0 s, m/s.
const COAST_SPEED: [(f32, f32); 2] = [(1.4, 1.8204), (2.0, 0.4749)];
/// Yaw rate of `steer_right_full` (u = [0, 1]) at 0.2, 0.5, 0.95 s and the plateau at 2.0 s,
/// rad/s (clockwise, so negative in the head frame).
const YAW_RATE: [(f32, f32); 4] = [(0.2, -3.1452), (0.5, -5.2263), (0.95, -6.1597), (2.0, -6.388)];
/// Plateau yaw rate of `steer_left_half` (u = [0, -0.5]) at 2.0 s, rad/s.
const YAW_RATE_LEFT_HALF: f32 = 2.6633;
/// Control step (1-based) at which `box_push_pegs` (u = [-0.6, 0]) solves with +11.
const PUSH_SOLVE_STEP: usize = 46;
/// Final box of `box_push_20deg_adjacent_pegs` (u = [-0.6, 0], heading -20 deg), m:
/// it jammed on the peg at (1, 0) after about one cell.
const JAM_BOX: [f32; 2] = [0.5074, 0.4596];
/// Final box of `box_push_20deg_adjacent_nopegs`, m: it drifted diagonally.
const DRIFT_BOX: [f32; 2] = [1.7993, 0.1878];
/// Final walker of `diag_45deg_peg_block` (u = [-0.5, 0], heading -45 deg), m: stopped by
/// the peg at (-3, 0) (ball radius 0.2 + the peg's half-width 0.0354 from its centre).
const DIAG_STOP: [f32; 2] = [-3.1663, 0.1663];
/// `chain_push_pegs` (u = [-0.7, 0]): +1 at 3.30 s when the front box reaches the first pad,
/// -1 at 3.50 s when it leaves it.
const CHAIN_REWARDS: [(f32, f32); 2] = [(3.3, 1.0), (3.5, -1.0)];

#[test]
fn full_throttle_speed_profile_matches_the_original() {
    let run = rollout(scenario(OPEN, false, 0.0), 30, |_| [-1.0, 0.0]);
    for (t, v) in FORWARD_SPEED {
        assert_rel(
            &format!("forward speed at {t} s"),
            run[at(t)].observation.proprio[0],
            v,
            0.10,
        );
    }
    let d = run[at(1.0)].observation.pose[0] + 3.5;
    assert_rel("distance after 1 s", d, FORWARD_DISTANCE_1S, 0.10);
    let lateral = run
        .iter()
        .map(|ts| (ts.observation.pose[1] - 0.5).abs())
        .fold(0.0, f32::max);
    assert!(lateral < 1e-3, "straight roll drifted sideways by {lateral} m");
}

#[test]
fn backward_roll_mirrors_the_forward_roll() {
    let run = rollout(scenario(OPEN, false, std::f32::consts::PI), 30, |_| [1.0, 0.0]);
    for (t, v) in FORWARD_SPEED {
        assert_rel(
            &format!("backward speed at {t} s"),
            -run[at(t)].observation.proprio[0],
            v,
            0.10,
        );
    }
}

#[test]
fn released_ball_coasts_down_like_the_original() {
    let run = rollout(scenario(OPEN, false, 0.0), 40, |i| {
        if i < 20 { [-1.0, 0.0] } else { [0.0, 0.0] }
    });
    for (t, v) in COAST_SPEED {
        assert_rel(
            &format!("coast speed at {t} s"),
            run[at(t)].observation.proprio[0],
            v,
            0.10,
        );
    }
}

#[test]
fn steering_yaw_rate_rises_to_the_original_plateau() {
    let run = rollout(scenario(OPEN, false, 0.0), 40, |_| [0.0, 1.0]);
    for (t, w) in YAW_RATE {
        assert_rel(
            &format!("yaw rate at {t} s"),
            run[at(t)].observation.proprio[5],
            w,
            0.10,
        );
    }
    let run = rollout(scenario(OPEN, false, 0.0), 40, |_| [0.0, -0.5]);
    assert_rel(
        "yaw rate at 2.0 s, steer -0.5",
        run[at(2.0)].observation.proprio[5],
        YAW_RATE_LEFT_HALF,
        0.10,
    );
    let moved = run.last().unwrap().observation.pose;
    assert!(
        (moved[0] + 3.5).abs() < 0.05 && (moved[1] - 0.5).abs() < 0.05,
        "turning on the spot moved to {moved:?}"
    );
}

fn straight_push(pegs: bool) {
    let run = rollout(scenario(PUSH, pegs, 0.0), 80, |_| [-0.6, 0.0]);
    let last = run.last().unwrap();
    assert!(
        last.solved && last.step_type == StepType::Last,
        "push did not solve"
    );
    assert_eq!(last.reward, 11.0);
    assert_eq!(last.discount, 0.0);
    assert!(run[..run.len() - 1].iter().all(|t| t.reward == 0.0));
    assert_rel(
        &format!("solve step of the straight push (pegs {pegs})"),
        run.len() as f32,
        PUSH_SOLVE_STEP as f32,
        0.15,
    );
    let b = last.observation.box_poses[0];
    assert!((b[1] - 0.5).abs() < 0.02, "box left its row: {b:?}");
}

#[test]
fn straight_push_solves_with_pegs_near_the_original_step() {
    straight_push(true);
}

#[test]
fn straight_push_solves_without_pegs_near_the_original_step() {
    straight_push(false);
}

#[test]
fn off_axis_push_jams_on_a_peg_after_about_one_cell() {
    let yaw = -20f32.to_radians();
    let run = rollout(scenario(PUSH_ADJACENT, true, yaw), 60, |_| [-0.6, 0.0]);
    let b = run.last().unwrap().observation.box_poses[0];
    let before = run[at(2.5)].observation.box_poses[0];
    println!(
        "jammed box: measured ({:.3}, {:.3}), original ({:.3}, {:.3})",
        b[0], b[1], JAM_BOX[0], JAM_BOX[1]
    );
    let cells = b[0] + 0.5;
    assert!(
        (0.7..=1.3).contains(&cells),
        "box moved {cells} cells, expected about 1 (original {:.2})",
        JAM_BOX[0] + 0.5
    );
    assert!(
        (b[1] - JAM_BOX[1]).abs() < 0.03,
        "box y {} vs {}",
        b[1],
        JAM_BOX[1]
    );
    assert!(
        (b[0] - before[0]).abs() < 0.01,
        "box still moving at the end: {before:?} -> {b:?}"
    );
}

#[test]
fn off_axis_push_drifts_diagonally_without_pegs() {
    let yaw = -20f32.to_radians();
    let run = rollout(scenario(PUSH_ADJACENT, false, yaw), 60, |_| [-0.6, 0.0]);
    let b = run.last().unwrap().observation.box_poses[0];
    println!(
        "drifting box: measured ({:.3}, {:.3}), original ({:.3}, {:.3})",
        b[0], b[1], DRIFT_BOX[0], DRIFT_BOX[1]
    );
    assert!(
        b[0] > 1.2,
        "box only reached x = {} (original {:.2}): it should pass the peg line",
        b[0],
        DRIFT_BOX[0]
    );
    assert!(
        b[1] < 0.35,
        "box y = {} stayed on its row (original {:.2}): it should drift",
        b[1],
        DRIFT_BOX[1]
    );
}

#[test]
fn diagonal_roll_is_stopped_by_the_lattice_peg() {
    let run = rollout(scenario(OPEN, true, -FRAC_PI_4), 40, |_| [-0.5, 0.0]);
    let p = run.last().unwrap().observation.pose;
    println!(
        "diagonal stop: measured ({:.4}, {:.4}), original ({:.4}, {:.4}), tolerance 0.02 m",
        p[0], p[1], DIAG_STOP[0], DIAG_STOP[1]
    );
    assert!((p[0] - DIAG_STOP[0]).abs() < 0.02 && (p[1] - DIAG_STOP[1]).abs() < 0.02);
    let free = rollout(scenario(OPEN, false, -FRAC_PI_4), 40, |_| [-0.5, 0.0]);
    let q = free.last().unwrap().observation.pose;
    assert!(q[0] > -2.0, "without pegs the ball should roll on, got {q:?}");
}

#[test]
fn chain_push_moves_both_boxes_with_plus_one_then_minus_one() {
    let run = rollout(scenario(CHAIN, true, 0.0), 80, |_| [-0.7, 0.0]);
    let rewards: Vec<(f32, f32)> = run
        .iter()
        .enumerate()
        .filter(|(_, t)| t.reward != 0.0)
        .map(|(i, t)| ((i + 1) as f32 * 0.05, t.reward))
        .collect();
    println!("chain push rewards (t, r): measured {rewards:?}, original {CHAIN_REWARDS:?}");
    assert!(rewards.len() >= 2, "expected +1 then -1");
    assert_eq!((rewards[0].1, rewards[1].1), (1.0, -1.0));
    let last = &run.last().unwrap().observation.box_poses;
    assert!(
        last[0][0] > 1.0 && last[1][0] > 2.0,
        "both boxes should move: {last:?}"
    );
    assert!(
        last.iter().all(|b| (b[1] - 0.5).abs() < 0.02),
        "boxes left their row: {last:?}"
    );
}

/// `roll_and_steer` (u = [-0.5, 0.5]): forward speed (m/s) and yaw rate (rad/s) at 0.2, 0.5,
/// 0.95 and 1.4 s on the clockwise curve.
const CURVE: [(f32, f32, f32); 4] = [
    (0.2, 0.8823, -1.3582),
    (0.5, 1.5586, -2.1772),
    (0.95, 1.9984, -2.539),
    (1.4, 2.1759, -2.6253),
];

#[test]
fn rolling_while_steering_follows_the_original_curve() {
    let run = rollout(scenario(OPEN, false, 0.0), 28, |_| [-0.5, 0.5]);
    for (t, v, w) in CURVE {
        let o = &run[at(t)].observation;
        assert_rel(&format!("curve speed at {t} s"), o.proprio[0], v, 0.10);
        assert_rel(&format!("curve yaw rate at {t} s"), o.proprio[5], w, 0.10);
    }
}
