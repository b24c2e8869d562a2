//! Differential-drive kinematics and the waypoint controller.

use super::SimConfig;
use crate::geometry::Point;
use serde::Serialize;
use std::f64::consts::{PI, TAU};

/// Wraps an angle into (-π, π].
pub fn wrap_angle(a: f64) -> f64 {
    let w = (a + PI).rem_euclid(TAU) - PI;
    if w <= -PI {
        w + TAU
    } else {
        w
    }
}

/// The robot's state: pose and wheel-derived velocities.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
pub struct Robot {
    /// Position x (m).
    pub x: f64,
    /// Position y (m).
    pub y: f64,
    /// Heading (rad).
    pub theta: f64,
    /// Linear velocity (m/s).
    pub v: f64,
    /// Angular velocity (rad/s).
    pub w: f64,
}

impl Robot {
    /// A robot at rest.
    pub fn at(p: Point, theta: f64) -> Robot {
        Robot {
            x: p[0],
            y: p[1],
            theta,
            v: 0.0,
            w: 0.0,
        }
    }

    /// Position.
    pub fn position(&self) -> Point {
        [self.x, self.y]
    }

    /// One step of `dt`: the commanded velocities are limited by the acceleration
    /// and speed limits, then the pose is integrated exactly along the arc.
    pub fn step(&mut self, v_cmd: f64, w_cmd: f64, cfg: &SimConfig) {
        let dt = cfg.dt;
        let dv = (v_cmd - self.v).clamp(-cfg.max_accel * dt, cfg.max_accel * dt);
        let dw = (w_cmd - self.w).clamp(-cfg.max_turn_accel * dt, cfg.max_turn_accel * dt);
        self.v = (self.v + dv).clamp(-cfg.max_speed, cfg.max_speed);
        self.w = (self.w + dw).clamp(-cfg.max_turn_rate, cfg.max_turn_rate);
        if self.w.abs() < 1e-9 {
            self.x += self.v * dt * self.theta.cos();
            self.y += self.v * dt * self.theta.sin();
        } else {
            let r = self.v / self.w;
            let th2 = self.theta + self.w * dt;
            self.x += r * (th2.sin() - self.theta.sin());
            self.y -= r * (th2.cos() - self.theta.cos());
        }
        self.theta = wrap_angle(self.theta + self.w * dt);
    }

    /// The controller's command toward `target`: turn on the spot while the heading
    /// error is large, otherwise drive, slowing down within `slow_radius`. The turn
    /// rate is also limited so that the robot can stop turning in time.
    pub fn command_toward(&self, target: Point, cfg: &SimConfig) -> (f64, f64) {
        let (dx, dy) = (target[0] - self.x, target[1] - self.y);
        let d = dx.hypot(dy);
        let err = wrap_angle(dy.atan2(dx) - self.theta);
        // The fastest turn rate from which the acceleration limit still stops the
        // turn at the target heading: w² = 2 a |err|.
        let w_stop = (2.0 * cfg.max_turn_accel * err.abs()).sqrt();
        // max/min rather than clamp: they never panic, even on a NaN bound.
        let w = (cfg.heading_gain * err)
            .max(-w_stop)
            .min(w_stop)
            .max(-cfg.max_turn_rate)
            .min(cfg.max_turn_rate);
        if err.abs() > cfg.turn_in_place {
            return (0.0, w);
        }
        let v_stop = (2.0 * cfg.max_accel * d).sqrt();
        let v = (cfg.max_speed * (d / cfg.slow_radius).min(1.0))
            .max(0.02)
            .min(v_stop)
            .min(cfg.max_speed)
            * err.cos();
        (v, w)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn respects_limits_and_reaches_a_point() {
        let cfg = SimConfig::default();
        let mut r = Robot::at([0.0, 0.0], 0.0);
        r.step(1.0, 10.0, &cfg);
        assert!((r.v - cfg.max_accel * cfg.dt).abs() < 1e-12);
        assert!((r.w - cfg.max_turn_accel * cfg.dt).abs() < 1e-12);
        let mut r = Robot::at([0.0, 0.0], 0.0);
        let target = [1.0, 1.0];
        let mut t = 0.0;
        while crate::geometry::dist(r.position(), target) > cfg.waypoint_tolerance && t < 60.0 {
            let (v, w) = r.command_toward(target, &cfg);
            r.step(v, w, &cfg);
            assert!(r.v.abs() <= cfg.max_speed + 1e-12 && r.w.abs() <= cfg.max_turn_rate + 1e-12);
            t += cfg.dt;
        }
        // √2 m at 0.22 m/s is 6.4 s, plus the turn and the slow-down.
        assert!(t > 6.4 && t < 12.0, "{t}");
    }

    #[test]
    fn wraps() {
        assert!((wrap_angle(3.0 * PI) - PI).abs() < 1e-12);
        assert!((wrap_angle(-PI) - PI).abs() < 1e-12);
        assert!((wrap_angle(0.5) - 0.5).abs() < 1e-12);
    }
}
