//! Pads (targets): the activation test of WORLD.md section 4 and the reward of section 7.

use glam::{Vec2, Vec3};

/// Default half-width of a pad's activation square, metres (WORLD.md section 4).
pub const PAD_TOLERANCE: f32 = 0.1;

/// Reward bonus when every pad is active at the end of a step (WORLD.md section 7).
pub const SOLVE_BONUS: f32 = 10.0;

/// Whether a box centred at `b` activates the pad centred at `pad`: within `tolerance` in
/// both x and y.
#[inline]
pub fn activates(b: Vec3, pad: Vec2, tolerance: f32) -> bool {
    (b.x - pad.x).abs() <= tolerance && (b.y - pad.y).abs() <= tolerance
}

/// Fills `active[i]` with whether any box activates pad `i`; returns how many are active.
pub fn evaluate(
    boxes: impl Iterator<Item = Vec3> + Clone,
    pads: &[Vec2],
    tolerance: f32,
    active: &mut [bool],
) -> usize {
    let mut n = 0;
    for (pad, a) in pads.iter().zip(active.iter_mut()) {
        *a = boxes.clone().any(|b| activates(b, *pad, tolerance));
        n += *a as usize;
    }
    n
}

/// The step reward: +1 per pad that turned on, -1 per pad that turned off, +10 when all are on.
pub fn reward(was: &[bool], now: &[bool]) -> f32 {
    let mut r = 0.0;
    for (&w, &a) in was.iter().zip(now) {
        if a && !w {
            r += 1.0;
        } else if w && !a {
            r -= 1.0;
        }
    }
    if !now.is_empty() && now.iter().all(|&a| a) {
        r += SOLVE_BONUS;
    }
    r
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reward_follows_world_section_7() {
        assert_eq!(reward(&[false], &[true]), 11.0);
        assert_eq!(reward(&[false, false], &[true, false]), 1.0);
        assert_eq!(reward(&[true, false], &[false, false]), -1.0);
        assert_eq!(reward(&[true, false], &[false, true]), 0.0);
        assert_eq!(reward(&[true, true], &[true, true]), 10.0);
    }

    #[test]
    fn activation_is_a_square_window() {
        let pad = Vec2::new(1.5, 0.5);
        assert!(activates(Vec3::new(1.59, 0.41, 0.15), pad, 0.1));
        assert!(!activates(Vec3::new(1.61, 0.5, 0.15), pad, 0.1));
        let mut active = [false; 1];
        assert_eq!(
            evaluate([Vec3::new(1.5, 0.5, 0.15)].into_iter(), &[pad], 0.1, &mut active),
            1
        );
    }
}
