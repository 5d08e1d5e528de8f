//! The physical world of one episode: ground, walls, grid pegs, boxes and a walker in a
//! rapier3d [`PhysicsWorld`], built from a [`Level`] (WORLD.md sections 1-4).
//!
//! Friction (WORLD.md section 3) through rapier's combine rules, where the higher rule wins
//! (`Max > Min > Average`): ground 0.5 `Min`, boxes 1.0 `Min`, walls and pegs 1.0 `Average`,
//! the walker's ball 1.0 `Max`. Hence box-ground min(0.5, 1) = 0.5, walker-ground
//! max(0.5, 1) = 1, and every other pair 1.0. Restitution is 0 everywhere. Contact recycling is
//! off and friction is solved in every solver iteration (see `sim/README.md` for why).

use crate::config::{EnvConfig, WalkerKind};
use crate::walker::{RollingBall, Walker};
use glam::{Quat, Vec2, Vec3};
use mujoban_levels::Level;
use rapier3d::prelude::*;

/// Wall height, metres (original source).
pub const WALL_HEIGHT: f32 = 1.0;
/// Half-extents of a grid peg before its 45-degree turn about z, metres (original source).
pub const PEG_HALF_EXTENTS: Vec3 = Vec3::new(0.0354, 0.0354, 0.125);
/// Half-extents of a box, metres (original source).
pub const BOX_HALF_EXTENTS: Vec3 = Vec3::new(0.4, 0.4, 0.15);
/// Mass of a box, kg (original source).
pub const BOX_MASS: f32 = 2.5;
/// Box-ground friction (original source).
pub const GROUND_FRICTION: f32 = 0.5;
/// Friction of every other contact pair (original source).
pub const FRICTION: f32 = 1.0;

/// World coordinates of the centre of cell `(row, col)` of a `width` x `height` grid, metres.
pub fn cell_centre(row: usize, col: usize, width: usize, height: usize) -> Vec2 {
    Vec2::new(
        col as f32 - (width as f32 - 1.0) / 2.0,
        -(row as f32 - (height as f32 - 1.0) / 2.0),
    )
}

/// The cell `(row, col)` a world point rounds to, or `None` outside the grid.
pub fn world_to_cell(p: Vec2, width: usize, height: usize) -> Option<(usize, usize)> {
    let row = ((height as f32 - 1.0) / 2.0 - p.y).round();
    let col = ((width as f32 - 1.0) / 2.0 + p.x).round();
    if row >= 0.0 && col >= 0.0 && (row as usize) < height && (col as usize) < width {
        Some((row as usize, col as usize))
    } else {
        None
    }
}

/// A static axis-aligned cuboid (a merged block of wall cells): centre and half-extents.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Block {
    /// Centre, metres.
    pub centre: Vec3,
    /// Half-extents, metres.
    pub half_extents: Vec3,
}

/// How the physical state is doing.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Health {
    /// Everything finite and inside the arena.
    Ok,
    /// A body's pose or velocity went non-finite (or rapier quarantined it).
    Diverged,
    /// A body left the arena (tunnelled through a wall or the floor).
    Escaped,
}

/// The rapier world of one episode and the handles that give it meaning.
pub struct World {
    /// The rapier world (public for tests and tools; the environment drives it).
    pub physics: PhysicsWorld,
    walker: Box<dyn Walker>,
    boxes: Vec<RigidBodyHandle>,
    pads: Vec<Vec2>,
    walls: Vec<Block>,
    pegs: Vec<Vec2>,
    width: usize,
    height: usize,
}

impl World {
    /// Builds the world of `level` (any size; the environment pads to 10x10 first) with the
    /// walker facing `yaw` in the centre of the player cell.
    pub fn new(level: &Level, config: &EnvConfig, yaw: f32) -> World {
        let (w, h) = (level.width(), level.height());
        let grid = level.grid();
        let sleep = config.physics.sleeping;
        let mut physics = PhysicsWorld::new();
        physics.gravity = Vec3::new(0.0, 0.0, -9.81);
        physics.integration_parameters.dt = config.physics.substep;
        physics.integration_parameters.num_solver_iterations = config.physics.solver_iterations;
        physics.integration_parameters.num_internal_pgs_iterations = config.physics.pgs_iterations;
        // Contact recycling keeps a pair's contact points while it has moved less than
        // 5 cm, about a peg's half-width: a box sliding past a peg would keep pressing on a
        // stale point of the peg's 45-degree face and jam. Every pair is recomputed instead.
        physics.integration_parameters.contact_recycling = false;
        // Friction solved in every iteration, not only in the final relaxation sweep: a ball
        // rolling into a peg or a wall must be held by friction at the impact (the original's
        // walker pins and yaws there), and with one sweep the friction impulse stays far below
        // the Coulomb bound while the normal impulse is already resolved.
        physics.integration_parameters.friction_in_bias_pass = true;
        physics
            .integration_parameters
            .num_internal_stabilization_iterations = config.physics.stabilization_iterations;

        let ground = ColliderBuilder::cuboid(w as f32 / 2.0 + 2.0, h as f32 / 2.0 + 2.0, 0.5)
            .translation(Vec3::new(0.0, 0.0, -0.5))
            .friction(GROUND_FRICTION)
            .friction_combine_rule(CoefficientCombineRule::Min);
        physics.colliders.insert(ground);

        let walls = merge_walls(level);
        for b in &walls {
            let c = ColliderBuilder::cuboid(b.half_extents.x, b.half_extents.y, b.half_extents.z)
                .translation(b.centre)
                .friction(FRICTION);
            physics.colliders.insert(c);
        }

        let mut pegs = Vec::new();
        if config.pegs {
            for r in 1..h {
                for c in 1..w {
                    let around = [(r - 1, c - 1), (r - 1, c), (r, c - 1), (r, c)];
                    // A peg boxed in by four wall cells can never be touched: skip it.
                    if around.iter().all(|&(rr, cc)| grid.is_wall(grid.index(rr, cc))) {
                        continue;
                    }
                    let p = Vec2::new(c as f32 - w as f32 / 2.0, h as f32 / 2.0 - r as f32);
                    pegs.push(p);
                    let e = PEG_HALF_EXTENTS;
                    let col = ColliderBuilder::cuboid(e.x, e.y, e.z)
                        .position(Pose::from_parts(
                            Vec3::new(p.x, p.y, e.z),
                            Quat::from_rotation_z(std::f32::consts::FRAC_PI_4),
                        ))
                        .friction(FRICTION);
                    physics.colliders.insert(col);
                }
            }
        }

        let mut boxes = Vec::new();
        for (r, c) in level.boxes() {
            let p = cell_centre(r, c, w, h);
            let body = RigidBodyBuilder::dynamic()
                .translation(Vec3::new(p.x, p.y, BOX_HALF_EXTENTS.z))
                .lock_rotations()
                .can_sleep(sleep);
            let e = BOX_HALF_EXTENTS;
            let col = ColliderBuilder::cuboid(e.x, e.y, e.z)
                .mass(BOX_MASS)
                .friction(FRICTION)
                .friction_combine_rule(CoefficientCombineRule::Min);
            boxes.push(physics.insert(body, col).0);
        }
        let pads = level
            .targets()
            .into_iter()
            .map(|(r, c)| cell_centre(r, c, w, h))
            .collect();

        let (pr, pc) = level.player();
        let p = cell_centre(pr, pc, w, h);
        let jumping = config.walker == WalkerKind::JumpingBall;
        let walker: Box<dyn Walker> =
            Box::new(RollingBall::build(&mut physics, p.x, p.y, yaw, jumping, sleep));
        World {
            physics,
            walker,
            boxes,
            pads,
            walls,
            pegs,
            width: w,
            height: h,
        }
    }

    /// Advances the physics by one substep of `dt` seconds with the walker's action applied.
    pub fn substep(&mut self, action: &[f32], dt: f32) {
        self.walker.before_substep(&mut self.physics, action, dt);
        self.physics.step();
        self.walker.after_substep(&self.physics, dt);
    }

    /// Moves the walker by `offset` in the floor plane, metres (a start off the cell centre, as
    /// a trace's `place`); call before the first substep.
    pub fn offset_walker(&mut self, offset: Vec2) {
        let d = Vec3::new(offset.x, offset.y, 0.0);
        for &h in self.walker.bodies() {
            let b = &mut self.physics.bodies[h];
            let p = b.translation() + d;
            b.set_translation(p, true);
        }
    }

    /// The walker.
    pub fn walker(&self) -> &dyn Walker {
        self.walker.as_ref()
    }

    /// The rigid bodies of the boxes, in level order (for tests and tools that move them).
    pub fn box_bodies(&self) -> &[RigidBodyHandle] {
        &self.boxes
    }

    /// Box centres, metres, in level order.
    pub fn box_positions(&self) -> impl ExactSizeIterator<Item = Vec3> + Clone + '_ {
        self.boxes.iter().map(|&h| self.physics.bodies[h].translation())
    }

    /// Pad centres, metres.
    pub fn pads(&self) -> &[Vec2] {
        &self.pads
    }

    /// The merged wall blocks.
    pub fn walls(&self) -> &[Block] {
        &self.walls
    }

    /// Positions of the grid pegs present (xy, metres).
    pub fn pegs(&self) -> &[Vec2] {
        &self.pegs
    }

    /// Grid width and height in cells.
    pub fn grid_size(&self) -> (usize, usize) {
        (self.width, self.height)
    }

    /// Whether every body is finite and inside the arena.
    pub fn health(&self) -> Health {
        if !self.physics.quarantine().bodies().is_empty() {
            return Health::Diverged;
        }
        let (hx, hy) = (self.width as f32 / 2.0 + 0.5, self.height as f32 / 2.0 + 0.5);
        let handles = self.boxes.iter().chain(self.walker.bodies());
        for &h in handles {
            let b = &self.physics.bodies[h];
            let (p, v, w) = (b.translation(), b.linvel(), b.angvel());
            if !(p.is_finite() && v.is_finite() && w.is_finite()) || v.length() > 100.0 {
                return Health::Diverged;
            }
            if p.x.abs() > hx || p.y.abs() > hy || p.z < -0.5 || p.z > 5.0 {
                return Health::Escaped;
            }
        }
        Health::Ok
    }
}

/// Wall cells merged greedily into rectangles: runs along each row, grown downwards while the
/// rows below hold the same run. Collision is the same as one cuboid per cell, with fewer
/// colliders and no internal edges for boxes to catch on.
pub fn merge_walls(level: &Level) -> Vec<Block> {
    let (w, h) = (level.width(), level.height());
    let grid = level.grid();
    let mut used = vec![false; w * h];
    let wall = |r: usize, c: usize| grid.is_wall(grid.index(r, c));
    let mut out = Vec::new();
    for r in 0..h {
        let mut c = 0;
        while c < w {
            if !wall(r, c) || used[r * w + c] {
                c += 1;
                continue;
            }
            let c0 = c;
            while c < w && wall(r, c) && !used[r * w + c] {
                c += 1;
            }
            let mut r1 = r + 1;
            while r1 < h && (c0..c).all(|cc| wall(r1, cc) && !used[r1 * w + cc]) {
                r1 += 1;
            }
            for rr in r..r1 {
                for cc in c0..c {
                    used[rr * w + cc] = true;
                }
            }
            let a = cell_centre(r, c0, w, h);
            let b = cell_centre(r1 - 1, c - 1, w, h);
            let centre = (a + b) / 2.0;
            out.push(Block {
                centre: Vec3::new(centre.x, centre.y, WALL_HEIGHT / 2.0),
                half_extents: Vec3::new((c - c0) as f32 / 2.0, (r1 - r) as f32 / 2.0, WALL_HEIGHT / 2.0),
            });
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    const LEVEL: &str = "##########\n#        #\n#        #\n#        #\n#@ $  .  #\n#        #\n#        #\n#        #\n#        #\n##########\n";

    #[test]
    fn grid_and_world_coordinates_round_trip() {
        let p = cell_centre(4, 1, 10, 10);
        assert_eq!(p, Vec2::new(-3.5, 0.5));
        assert_eq!(world_to_cell(p, 10, 10), Some((4, 1)));
        assert_eq!(world_to_cell(Vec2::new(9.0, 0.0), 10, 10), None);
    }

    #[test]
    fn walls_merge_into_the_four_sides_and_pegs_skip_enclosed_corners() {
        let level = mujoban_levels::parse_level(LEVEL, "t").unwrap();
        let blocks = merge_walls(&level);
        let area: f32 = blocks
            .iter()
            .map(|b| 4.0 * b.half_extents.x * b.half_extents.y)
            .sum();
        assert_eq!(area, 36.0);
        assert_eq!(blocks.len(), 4);
        let world = World::new(&level, &EnvConfig::default(), 0.0);
        assert_eq!(world.pegs().len(), 81);
        assert_eq!(world.box_positions().len(), 1);
    }

    #[test]
    fn a_sliding_box_decelerates_at_half_g_so_box_ground_friction_is_half() {
        let level = mujoban_levels::parse_level(LEVEL, "t").unwrap();
        let config = EnvConfig {
            pegs: false,
            ..EnvConfig::default()
        };
        let mut world = World::new(&level, &config, std::f32::consts::PI);
        let dt = config.physics.substep;
        let b = world.boxes[0];
        world.physics.bodies[b].set_linvel(Vec3::new(2.0, 0.0, 0.0), true);
        let steps = (0.3 / dt).round() as usize;
        for _ in 0..steps {
            world.substep(&[0.0, 0.0], dt);
        }
        let v = world.physics.bodies[b].linvel().x;
        let expected = 2.0 - GROUND_FRICTION * 9.81 * steps as f32 * dt;
        assert!(
            (v - expected).abs() < 0.05,
            "box speed {v}, expected {expected} (mu 0.5)"
        );
    }
}
