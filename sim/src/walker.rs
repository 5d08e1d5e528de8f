//! The walkers: a small [`Walker`] trait and the rolling ball with head (and its jumping
//! variant) of dm_control's locomotion suite (WORLD.md section 5).
//!
//! Construction: the **ball** is a dynamic sphere (r 0.2 m, 1 kg, solid inertia 0.016 kg m^2)
//! joined by a revolute joint (the original's `roll` hinge) to the **head**, a collider-less
//! dynamic body of 21 kg (head 20 + camera 1) whose rotations about x and y are locked, so it
//! only translates and yaws. The head's origin is the ball centre; its yaw inertia is chosen
//! so that head + ball have the measured 1.185 kg m^2.
//! - roll: torque `-50 u` on the ball about the head's lateral (+y) axis, so `u = -1` drives
//!   forward (+x of the head, the face); the hinge's damping 2 N m s is an implicit joint
//!   motor (target velocity 0, force-based), like MuJoCo's implicit joint damping.
//! - steer: torque `-30 u` about z on the head (the original's hinge to the world), damping
//!   4 N m s, and the ball's torsional contact friction ([`TORSIONAL_FRICTION`] times the
//!   vertical part of its contact forces), which rapier does not model for a single contact
//!   point and which is what sets the measured yaw-rate plateau and the stick below it.

use crate::scene::{Camera, Geometry, Material, Shape};
use glam::{Quat, Vec3};
use rapier3d::prelude::*;

/// Ball radius, metres (original source).
pub const BALL_RADIUS: f32 = 0.2;
/// Ball mass, kg (original source).
pub const BALL_MASS: f32 = 1.0;
/// Head mass including the 1 kg camera body, kg (original source).
pub const HEAD_MASS: f32 = 21.0;
/// Yaw inertia of head and ball together, kg m^2 (measured on the original).
pub const YAW_INERTIA: f32 = 1.185;
/// Roll actuator gear, N m per unit action (original source).
pub const ROLL_GEAR: f32 = 50.0;
/// Roll hinge damping, N m s / rad (original source).
pub const ROLL_DAMPING: f32 = 2.0;
/// Steer actuator gear, N m per unit action (original source).
pub const STEER_GEAR: f32 = 30.0;
/// Steer hinge damping, N m s / rad (original source).
pub const STEER_DAMPING: f32 = 4.0;
/// Torsional friction of the ball's contacts, metres (torque = this x normal force).
///
/// Tuned: the original's plateau yaw rates (6.388 rad/s at steer 1, 2.663 at steer -0.5) give
/// a friction torque of 30 - 4 x 6.388 = 4.45 N m and 15 - 4 x 2.663 = 4.35 N m under the
/// walker's weight of 22 x 9.81 = 215.8 N, i.e. 0.0204 m and 0.0201 m; MuJoCo's default
/// torsional coefficient is in this range.
pub const TORSIONAL_FRICTION: f32 = 0.0203;
/// Height of the head centre above the floor when the ball rests on it, metres (original source).
pub const HEAD_HEIGHT: f32 = 0.6;
/// Radius of the drawn head sphere (visual only; the head does not collide), metres.
pub const HEAD_VISUAL_RADIUS: f32 = 0.18;
/// Egocentric camera height above the floor, metres (original source, measured).
pub const CAMERA_HEIGHT: f32 = 0.85;
/// Egocentric camera offset ahead of the head centre, metres (original source).
pub const CAMERA_AHEAD: f32 = 0.15;
/// Egocentric camera pitch below the horizon, radians (5.71 degrees) (original source).
pub const CAMERA_PITCH: f32 = 5.71 * std::f32::consts::PI / 180.0;
/// Egocentric vertical field of view, radians (80 degrees) (original source).
pub const CAMERA_FOVY: f32 = 80.0 * std::f32::consts::PI / 180.0;
/// Kick actuator force of the jumping ball, N per unit action (original source).
pub const KICK_FORCE: f32 = 1000.0;
/// How long one kick pushes, seconds.
///
/// Tuned: the original's kick is a slide joint with a limited stroke; pushing 1000 N for
/// this long on the 22 kg walker gives the documented hop of about 0.84 m.
pub const KICK_STROKE: f32 = 0.095;

/// Kinematic state of a walker, world frame unless named otherwise.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct WalkerState {
    /// Ball centre, metres.
    pub position: Vec3,
    /// Heading: direction of the face in world xy, radians in (-pi, pi].
    pub yaw: f32,
    /// Linear velocity of the head (= ball centre), m/s.
    pub linvel: Vec3,
    /// Angular velocity of the head, rad/s (only z is non-zero for the ball walkers).
    pub angvel: Vec3,
    /// Head orientation, local to world.
    pub rotation: Quat,
}

/// Something the agent drives. The environment calls [`Walker::before_substep`] before and
/// [`Walker::after_substep`] after every physics substep; everything else reads state.
pub trait Walker: Send {
    /// Number of action components.
    fn action_dim(&self) -> usize;
    /// Applies the (validated, clamped) action as forces for the next substep of `dt` seconds.
    fn before_substep(&mut self, world: &mut PhysicsWorld, action: &[f32], dt: f32);
    /// Records what the sensors need after a substep of `dt` seconds.
    fn after_substep(&mut self, world: &PhysicsWorld, dt: f32);
    /// The current kinematic state.
    fn state(&self, world: &PhysicsWorld) -> WalkerState;
    /// Proprioception in the head frame: velocimeter (3), gyro (3), accelerometer (3).
    fn proprio(&self, world: &PhysicsWorld) -> [f32; 9];
    /// The rigid bodies of the walker (for health checks).
    fn bodies(&self) -> &[RigidBodyHandle];
    /// Appends the walker's visible shapes.
    fn shapes(&self, world: &PhysicsWorld, out: &mut Vec<Shape>);
    /// The first-person camera.
    fn camera(&self, world: &PhysicsWorld) -> Camera;
}

/// Yaw of a head rotation: the angle of its local +x in world xy.
pub fn yaw_of(q: Quat) -> f32 {
    let f = q * Vec3::X;
    f.y.atan2(f.x)
}

/// The rolling ball with head, optionally with the jumping ball's kick (3rd action).
pub struct RollingBall {
    ball: RigidBodyHandle,
    head: RigidBodyHandle,
    ball_collider: ColliderHandle,
    handles: [RigidBodyHandle; 2],
    jumping: bool,
    kick_time: f32,
    prev_linvel: Vec3,
    accel: Vec3,
}

impl RollingBall {
    /// Builds the walker with the ball resting on the floor at `(x, y)`, facing `yaw`.
    pub fn build(world: &mut PhysicsWorld, x: f32, y: f32, yaw: f32, jumping: bool, sleep: bool) -> Self {
        let rot = Quat::from_rotation_z(yaw);
        let pose = Pose::from_parts(Vec3::new(x, y, BALL_RADIUS), rot);
        let ball_body = RigidBodyBuilder::dynamic().pose(pose).can_sleep(sleep);
        let ball_inertia = 0.4 * BALL_MASS * BALL_RADIUS * BALL_RADIUS;
        let ball_col = ColliderBuilder::ball(BALL_RADIUS)
            .mass_properties(MassProperties::new(
                Vec3::ZERO,
                BALL_MASS,
                Vec3::splat(ball_inertia),
            ))
            .friction(1.0)
            .friction_combine_rule(CoefficientCombineRule::Max)
            .restitution(0.0);
        let (ball, ball_collider) = world.insert(ball_body, ball_col);
        let head_props = MassProperties::new(
            Vec3::ZERO,
            HEAD_MASS,
            Vec3::new(1.0, 1.0, YAW_INERTIA - ball_inertia),
        );
        let head_body = RigidBodyBuilder::dynamic()
            .pose(pose)
            .additional_mass_properties(head_props)
            .enabled_rotations(false, false, true)
            .can_sleep(sleep);
        let head = world.insert_body(head_body);
        let joint = RevoluteJointBuilder::new(Vec3::Y)
            .local_anchor1(Vec3::ZERO)
            .local_anchor2(Vec3::ZERO)
            .contacts_enabled(false)
            .motor_model(MotorModel::ForceBased)
            .motor_velocity(0.0, ROLL_DAMPING);
        world.insert_impulse_joint(head, ball, joint);
        RollingBall {
            ball,
            head,
            ball_collider,
            handles: [ball, head],
            jumping,
            kick_time: 0.0,
            prev_linvel: Vec3::ZERO,
            accel: Vec3::ZERO,
        }
    }

    /// Normal force on the ball from all its contacts during the last substep, N.
    fn normal_force(&self, world: &PhysicsWorld, dt: f32) -> f32 {
        world
            .narrow_phase
            .contact_pairs_with(self.ball_collider)
            .map(|p| p.total_impulse_magnitude())
            .sum::<f32>()
            / dt
    }

    /// Vertical part of the contact forces on the ball during the last substep, N: what
    /// loads the torsional friction about z.
    fn vertical_force(&self, world: &PhysicsWorld, dt: f32) -> f32 {
        world
            .narrow_phase
            .contact_pairs_with(self.ball_collider)
            .map(|p| p.total_impulse().z.abs())
            .sum::<f32>()
            / dt
    }
}

impl Walker for RollingBall {
    fn action_dim(&self) -> usize {
        if self.jumping { 3 } else { 2 }
    }

    fn before_substep(&mut self, world: &mut PhysicsWorld, action: &[f32], dt: f32) {
        let (u_roll, u_steer) = (action[0], action[1]);
        let head = &world.bodies[self.head];
        let rot = *head.rotation();
        let omega = head.angvel().z;
        let lateral = rot * Vec3::Y;
        // Yaw: actuator and damping, then Coulomb torsional friction that may stick.
        let drive = -STEER_GEAR * u_steer - STEER_DAMPING * omega;
        // Torsional friction acts about each contact's normal, so only the vertical part of a
        // contact resists yaw: a peg, wall or box pressing on the ball's side adds nothing.
        let vertical = self.vertical_force(world, dt);
        let limit = TORSIONAL_FRICTION * vertical;
        let omega_free = omega + drive * dt / YAW_INERTIA;
        let stick = YAW_INERTIA * omega_free.abs() / dt;
        let friction = -omega_free.signum() * stick.min(limit);
        let yaw_torque = drive + friction;
        let mut kick = 0.0;
        if self.jumping {
            let normal = self.normal_force(world, dt);
            let u_kick = action[2].max(0.0);
            if u_kick > 0.0 && (normal > 0.0 || self.kick_time > 0.0) && self.kick_time < KICK_STROKE {
                kick = KICK_FORCE * u_kick;
                self.kick_time += dt;
            } else if u_kick == 0.0 && normal > 0.0 {
                self.kick_time = 0.0;
            }
        }
        let awake = u_roll != 0.0 || u_steer != 0.0 || kick != 0.0;
        let head = &mut world.bodies[self.head];
        head.reset_torques(false);
        head.reset_forces(false);
        head.add_torque(Vec3::new(0.0, 0.0, yaw_torque), awake);
        if kick != 0.0 {
            head.add_force(Vec3::new(0.0, 0.0, kick), true);
        }
        let ball = &mut world.bodies[self.ball];
        ball.reset_torques(false);
        ball.add_torque(lateral * (-ROLL_GEAR * u_roll), awake);
        self.prev_linvel = world.bodies[self.head].linvel();
    }

    fn after_substep(&mut self, world: &PhysicsWorld, dt: f32) {
        self.accel = (world.bodies[self.head].linvel() - self.prev_linvel) / dt;
    }

    fn state(&self, world: &PhysicsWorld) -> WalkerState {
        let head = &world.bodies[self.head];
        let rotation = *head.rotation();
        WalkerState {
            position: head.translation(),
            yaw: yaw_of(rotation),
            linvel: head.linvel(),
            angvel: head.angvel(),
            rotation,
        }
    }

    fn proprio(&self, world: &PhysicsWorld) -> [f32; 9] {
        let s = self.state(world);
        let inv = s.rotation.inverse();
        let v = inv * s.linvel;
        let w = inv * s.angvel;
        let a = inv * (self.accel + Vec3::new(0.0, 0.0, 9.81));
        [v.x, v.y, v.z, w.x, w.y, w.z, a.x, a.y, a.z]
    }

    fn bodies(&self) -> &[RigidBodyHandle] {
        &self.handles
    }

    fn shapes(&self, world: &PhysicsWorld, out: &mut Vec<Shape>) {
        let ball = &world.bodies[self.ball];
        out.push(Shape {
            geometry: Geometry::Sphere { radius: BALL_RADIUS },
            position: ball.translation(),
            rotation: *ball.rotation(),
            material: Material::WalkerBall,
        });
        let s = self.state(world);
        out.push(Shape {
            geometry: Geometry::Sphere {
                radius: HEAD_VISUAL_RADIUS,
            },
            position: s.position + Vec3::new(0.0, 0.0, HEAD_HEIGHT - BALL_RADIUS),
            rotation: s.rotation,
            material: Material::WalkerHead,
        });
    }

    fn camera(&self, world: &PhysicsWorld) -> Camera {
        let s = self.state(world);
        crate::camera::egocentric_camera(s.position, s.yaw)
    }
}
