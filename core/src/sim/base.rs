//! The robot's own velocity controller, between a planner's command and the
//! wheels: a command acts `command_latency` after it is given, the wheels stop
//! when none has come for `command_timeout`, and they follow the command with a
//! first-order lag `velocity_lag`, within the acceleration and speed limits
//! ([`Robot::step`]); the turn the robot makes is `1 - turn_slip` of the one
//! asked, and `wheel_noise` scatters both velocities a little each step. With
//! every one of these 0 (the Burger's defaults) a command goes straight to
//! [`Robot::step`], as it always did. With `sim.traction` the velocity it
//! reaches drives the wheels of [`super::dynamics::SkidSteer`] instead.

use super::robot::Robot;
use super::SimConfig;
use crate::seed::RunRng;
use rand_distr::{Distribution, Normal};
use std::collections::VecDeque;

/// The velocity controller's state.
#[derive(Clone, Debug, Default)]
pub struct Base {
    /// Commands on their way: (step at which they act, v, w).
    pending: VecDeque<(u64, f64, f64)>,
    /// The command acting now and the step it arrived at.
    current: Option<(f64, f64, u64)>,
    /// The wheels and the body's sideways speed, with `sim.traction`.
    body: super::dynamics::SkidSteer,
}

impl Base {
    /// A controller with no command yet (the wheels hold still).
    pub fn new() -> Base {
        Base::default()
    }

    /// A command given at control step `step`.
    pub fn command(&mut self, step: u64, v: f64, w: f64, cfg: &SimConfig) {
        let at = step + cfg.steps_of(cfg.command_latency) as u64;
        self.pending.push_back((at, v, w));
    }

    /// The velocity the wheels turned at in the last step, as wheel odometry
    /// measures it: the body's own without the dynamics (`robot`, after the
    /// step), the wheels' with them.
    pub fn wheel_odometry(&self, robot: &Robot, cfg: &SimConfig) -> (f64, f64) {
        if cfg.traction > 0.0 {
            self.body.wheels()
        } else {
            (robot.v, robot.w)
        }
    }

    /// Moves `robot` through the step `step` (of `cfg.dt`) under the commands
    /// that have reached the controller.
    pub fn step(&mut self, robot: &mut Robot, step: u64, cfg: &SimConfig, noise: &mut RunRng) {
        while self.pending.front().is_some_and(|&(at, _, _)| at <= step) {
            let (at, v, w) = self.pending.pop_front().expect("checked");
            self.current = Some((v, w, at));
        }
        let (mut v, mut w) = match self.current {
            Some((v, w, at)) => {
                let stale = cfg.command_timeout > 0.0
                    && (step - at) as f64 * cfg.dt > cfg.command_timeout + 1e-9;
                if stale {
                    (0.0, 0.0)
                } else {
                    (v, w)
                }
            }
            None => (0.0, 0.0),
        };
        if cfg.turn_slip > 0.0 {
            w *= 1.0 - cfg.turn_slip;
        }
        if cfg.wheel_noise > 0.0 {
            let n = Normal::new(0.0, cfg.wheel_noise).expect("validated: finite, >= 0");
            v *= 1.0 + n.sample(noise);
            w *= 1.0 + n.sample(noise);
        }
        if cfg.velocity_lag > 0.0 {
            let k = 1.0 - (-cfg.dt / cfg.velocity_lag).exp();
            v = robot.v + k * (v - robot.v);
            w = robot.w + k * (w - robot.w);
        }
        if cfg.traction > 0.0 {
            self.body.step(robot, v, w, cfg);
        } else {
            robot.step(v, w, cfg);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// With no latency, timeout or lag the controller is `Robot::step` itself;
    /// a latency delays the first motion by whole steps, and a timeout stops
    /// the wheels once commands stop coming.
    #[test]
    fn latency_delays_and_timeout_stops() {
        let mut cfg = SimConfig::default();
        let mut noise = crate::seed::wheel_rng(1, "w", 0);
        let (mut a, mut b) = (Robot::at([0.0, 0.0], 0.0), Robot::at([0.0, 0.0], 0.0));
        let mut base = Base::new();
        for k in 0..20 {
            base.command(k, 0.2, 0.5, &cfg);
            base.step(&mut a, k, &cfg, &mut noise);
            b.step(0.2, 0.5, &cfg);
        }
        assert_eq!(a, b);
        cfg.command_latency = 0.1;
        cfg.command_timeout = 0.25;
        let mut r = Robot::at([0.0, 0.0], 0.0);
        let mut base = Base::new();
        base.command(0, 0.2, 0.0, &cfg);
        base.step(&mut r, 0, &cfg, &mut noise);
        base.step(&mut r, 1, &cfg, &mut noise);
        assert_eq!(r.v, 0.0, "moved before the command arrived");
        base.step(&mut r, 2, &cfg, &mut noise);
        assert!(r.v > 0.0);
        for k in 3..20 {
            base.step(&mut r, k, &cfg, &mut noise);
        }
        assert_eq!(r.v, 0.0, "still moving 0.85 s after the last command");
    }
}
