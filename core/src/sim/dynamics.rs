//! Skid-steer dynamics: a rigid body on four wheels that grip by Coulomb
//! friction, for a robot whose commands the ground can refuse (the Jackal at
//! its own 2 m/s).
//!
//! The velocity controller turns its (v, w) into wheel rim speeds, `v ∓ w s/2`
//! with `s` the track times the controller's wheel separation multiplier; each
//! wheel's contact, at (±wheelbase/2, ±track/2), slips where the body's own
//! velocity there differs from its rim's, and the ground pushes back against
//! the slip with the wheel's share of the weight times `sim.traction` (the
//! full force once the slip passes `sim.creep_speed`, in proportion below
//! it). The forces move the body (`sim.mass`) and turn it (`sim.yaw_inertia`)
//! in substeps of at most 1 ms. What that gives, and what the kinematics
//! cannot: the body accelerates and brakes at most `traction * g` (the
//! controller's 20 m/s² for the Jackal turns into 4.9), so it slides past
//! where it meant to stop; it turns in place at about the rate asked (the
//! multiplier's purpose) and more than asked at speed, where the scrub that
//! the multiplier makes up for goes; it drifts sideways on a fast arc. Every
//! figure is the robot's own (jackal_description, jackal_control) but
//! `creep_speed`; docs/mujoco.md sets it beside MuJoCo.

use super::robot::{wrap_angle, Robot};
use super::{Friction, SimConfig};

/// Standard gravity (m/s²).
pub const G: f64 = 9.81;
/// The longest substep (s): the stiffest contact's rate (4 traction m g /
/// (creep_speed m), about 250/s for the Jackal) times it stays well below 2.
const MAX_SUBSTEP: f64 = 0.001;

/// The state the kinematics does not keep: the velocity the controller asks of
/// the wheels, and the body's sideways speed.
#[derive(Clone, Copy, Debug, Default)]
pub struct SkidSteer {
    wheels_v: f64,
    wheels_w: f64,
    lateral: f64,
}

impl SkidSteer {
    /// The velocity the wheels turn at, (v, w): what the diff-drive
    /// controller's odometry reports, whatever the body does.
    pub fn wheels(&self) -> (f64, f64) {
        (self.wheels_v, self.wheels_w)
    }

    /// One control period of `cfg.dt` under the command (v, w): the controller
    /// within its acceleration and speed limits, then the body under the
    /// wheels' friction. `robot.v` and `robot.w` are the body's forward speed
    /// and yaw rate.
    pub fn step(&mut self, robot: &mut Robot, v_cmd: f64, w_cmd: f64, cfg: &SimConfig) {
        let dt = cfg.dt;
        let dv = (v_cmd - self.wheels_v).clamp(-cfg.max_accel * dt, cfg.max_accel * dt);
        let dw = (w_cmd - self.wheels_w).clamp(-cfg.max_turn_accel * dt, cfg.max_turn_accel * dt);
        self.wheels_v = (self.wheels_v + dv).clamp(-cfg.max_speed, cfg.max_speed);
        self.wheels_w = (self.wheels_w + dw).clamp(-cfg.max_turn_rate, cfg.max_turn_rate);
        let half = 0.5 * cfg.track * cfg.wheel_separation_multiplier;
        let left = self.wheels_v - self.wheels_w * half;
        let right = self.wheels_v + self.wheels_w * half;
        let (a, b) = (0.5 * cfg.wheelbase, 0.5 * cfg.track);
        let grip = cfg.traction * cfg.mass * G / 4.0;
        // The body turns about its centre of mass, `c` ahead of the centre;
        // the contacts are placed from it, and each axle carries the weight
        // in proportion to the other's distance from it (statics).
        let c = cfg.com_offset;
        let (front, rear) = (grip * (1.0 + c / a), grip * (1.0 - c / a));
        let wheels = [
            (a - c, b, left, front),
            (-a - c, b, left, rear),
            (a - c, -b, right, front),
            (-a - c, -b, right, rear),
        ];
        let substeps = (dt / MAX_SUBSTEP).ceil().max(1.0);
        let h = dt / substeps;
        // The centre of mass's velocity in the body frame: the centre's less
        // the turn's part, w x (-c, 0).
        let (mut vx, mut vy, mut w) = (robot.v, self.lateral, robot.w);
        for _ in 0..substeps as usize {
            let (mut fx, mut fy, mut torque) = (0.0, 0.0, 0.0);
            for &(px, py, rim, grip) in &wheels {
                // The body's velocity at the contact, less the rim's, in the
                // body frame.
                let sx = vx - w * py - rim;
                let sy = vy + w * px;
                let (cx, cy) = match cfg.friction {
                    Friction::Isotropic => {
                        let k = grip / sx.hypot(sy).max(cfg.creep_speed);
                        (-k * sx, -k * sy)
                    }
                    // ODE's box: along the wheel (the body's x, `fdir1`) and
                    // across it, each saturating on its own.
                    Friction::Box => (
                        -grip * (sx / cfg.creep_speed).clamp(-1.0, 1.0),
                        -grip * (sy / cfg.creep_speed).clamp(-1.0, 1.0),
                    ),
                };
                fx += cx;
                fy += cy;
                torque += px * cy - py * cx;
            }
            // Semi-implicit Euler in the turning body frame.
            vx += (fx / cfg.mass + w * vy) * h;
            vy += (fy / cfg.mass - w * vx) * h;
            w += torque / cfg.yaw_inertia * h;
            // The centre moves with the centre of mass and the turn about it.
            let centre_vy = vy - w * c;
            let (sin, cos) = robot.theta.sin_cos();
            robot.x += (vx * cos - centre_vy * sin) * h;
            robot.y += (vx * sin + centre_vy * cos) * h;
            robot.theta += w * h;
        }
        robot.theta = wrap_angle(robot.theta);
        robot.v = vx;
        robot.w = w;
        self.lateral = vy;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::profile::RobotProfile;

    fn jackal() -> SimConfig {
        let mut cfg = RobotProfile::JackalKinematic.sim();
        cfg.traction = 0.5;
        cfg
    }

    fn drive(cfg: &SimConfig, commands: &[(f64, f64, f64)]) -> Robot {
        let mut robot = Robot::at([0.0, 0.0], 0.0);
        let mut body = SkidSteer::default();
        for &(seconds, v, w) in commands {
            for _ in 0..(seconds / cfg.dt).round() as usize {
                body.step(&mut robot, v, w, cfg);
            }
        }
        robot
    }

    /// What Coulomb friction at 0.5 allows: 4.9 m/s² of acceleration and of
    /// braking, so the run up to 2 m/s takes 0.41 s and 0.41 m more than
    /// the controller's 20 m/s² would, and the stop as much again.
    #[test]
    fn traction_bounds_acceleration_and_braking() {
        let cfg = jackal();
        let a = cfg.traction * G;
        let ran = drive(&cfg, &[(1.0, 2.0, 0.0)]);
        let expected = 2.0 * 1.0 - 2.0 * 2.0 / (2.0 * a);
        assert!(
            (ran.x - expected).abs() < 0.03,
            "{} m, not {expected}",
            ran.x
        );
        assert!(ran.y.abs() < 1e-9 && ran.theta.abs() < 1e-9);
        let stopped = drive(&cfg, &[(1.0, 2.0, 0.0), (2.0, 0.0, 0.0)]);
        let braking = stopped.x - ran.x;
        assert!(
            (braking - 4.0 / (2.0 * a)).abs() < 0.03,
            "{braking} m to stop"
        );
        assert!(stopped.v.abs() < 1e-6);
    }

    /// With the 1.5 wheel separation multiplier the Jackal turns in place at
    /// about the rate asked ((a² + b²) / b² = 1.49 on its geometry), and on
    /// a fast arc more than asked.
    #[test]
    fn the_multiplier_makes_up_the_scrub_in_place_and_overturns_at_speed() {
        let centred = SimConfig {
            com_offset: 0.0,
            ..jackal()
        };
        for cfg in [jackal(), centred.clone()] {
            for w in [0.5, 1.57, 4.0] {
                let r = drive(&cfg, &[(2.0, 0.0, w)]);
                let rate = r.w / w;
                assert!((0.9..1.08).contains(&rate), "{w} rad/s: {}", r.w);
            }
        }
        // With its centre of mass on the centre it turns on the spot.
        for w in [0.5, 1.57, 4.0] {
            let r = drive(&centred, &[(2.0, 0.0, w)]);
            assert!(r.x.hypot(r.y) < 1e-6, "it moved: {r:?}");
        }
        let cfg = jackal();
        let arc = drive(&cfg, &[(3.0, 2.0, 1.0)]);
        assert!(arc.w > 1.05, "{} rad/s on a 2 m/s arc", arc.w);
    }

    /// What a planner may brake at: the tyres' grip with the dynamics on,
    /// the controller's limit without (the Burger's, the kinematic Jackal's).
    #[test]
    fn braking_is_the_grip_with_the_dynamics_on() {
        assert!((jackal().braking() - 0.5 * G).abs() < 1e-12);
        let kinematic = RobotProfile::JackalKinematic.sim();
        assert_eq!(kinematic.braking(), kinematic.max_accel);
        let burger = RobotProfile::Burger.sim();
        assert_eq!(burger.braking(), burger.max_accel);
    }

    /// Off (traction 0) is the kinematics, to the bit: the Burger's runs are
    /// unchanged.
    #[test]
    fn without_traction_the_base_is_the_kinematics() {
        let cfg = RobotProfile::Burger.sim();
        let mut a = Robot::at([0.0, 0.0], 0.3);
        let mut b = a;
        let mut base = crate::sim::base::Base::new();
        let mut rng = crate::seed::wheel_rng(1, "t", 0);
        for k in 0..100u64 {
            base.command(k, 0.2, 0.5, &cfg);
            base.step(&mut a, k, &cfg, &mut rng);
            b.step(0.2, 0.5, &cfg);
        }
        assert_eq!(a, b);
    }

    /// With the Jackal's centre of mass 0.011 m ahead, the front axle carries
    /// 54% of the weight: a turn in place pivots about a point ahead of the
    /// centre, which circles it, and the rear swings out; MuJoCo's Jackal
    /// (docs/mujoco.md, open loop) ends a 5 s turn at 0.5 rad/s at (0.05, -0.02).
    #[test]
    fn a_turn_in_place_pivots_nearer_the_heavier_axle() {
        let cfg = jackal();
        assert!(
            (cfg.com_offset - 0.01076).abs() < 1e-4,
            "{}",
            cfg.com_offset
        );
        let r = drive(&cfg, &[(5.0, 0.0, 0.5)]);
        assert!((0.03..0.08).contains(&r.x), "{r:?}");
        assert!((-0.05..0.0).contains(&r.y), "{r:?}");
        // The centre circles the pivot over a full turn: at most a few
        // centimetres from where it started.
        let mut robot = Robot::at([0.0, 0.0], 0.0);
        let mut body = SkidSteer::default();
        let mut farthest: f64 = 0.0;
        for _ in 0..80 {
            body.step(&mut robot, 0.0, 1.57, &cfg);
            farthest = farthest.max(robot.x.hypot(robot.y));
        }
        assert!((0.02..0.1).contains(&farthest), "{farthest}");
    }

    /// ODE's friction box bounds the force along the wheel and across it
    /// each alone: straight ahead (slip along the wheel only) it is the
    /// circle's 4.9 m/s², but a turn in place, whose contacts slip both ways,
    /// gets more force from it and turns faster than with the circle.
    #[test]
    fn the_friction_box_bounds_each_direction_alone() {
        let circle = jackal();
        let boxed = SimConfig {
            friction: Friction::Box,
            ..jackal()
        };
        let (a, b) = (
            drive(&circle, &[(1.0, 2.0, 0.0)]),
            drive(&boxed, &[(1.0, 2.0, 0.0)]),
        );
        assert!((a.x - b.x).abs() < 1e-9, "{} against {}", a.x, b.x);
        let (a, b) = (
            drive(&circle, &[(2.0, 0.0, 1.57)]),
            drive(&boxed, &[(2.0, 0.0, 1.57)]),
        );
        assert!(b.w > 1.1 * a.w, "box {} rad/s, circle {}", b.w, a.w);
    }
}
