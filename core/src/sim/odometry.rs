//! Wheel odometry with noise (docs/robots.md: optional, off by default): the pose the
//! robot believes it has, integrated from noisy measurements of each step's true
//! motion.
//!
//! The noise is a random walk whose variance grows with the distance driven and
//! the angle turned, not with the number of steps, so that the error does not
//! depend on the control rate: per step of true travel Δs and turn Δθ, the
//! measured travel is Δs + N(0, t² |Δs|) and the measured turn is
//! Δθ + N(0, h² |Δs| + r² |Δθ|), with t = `odometry_translation_noise` (m/√m),
//! h = `odometry_heading_noise` (rad/√m: drift while driving, e.g. unequal wheel
//! slip) and r = `odometry_turn_noise` (rad/√rad). After driving s metres
//! straight, the travel error has σ = t √s and the heading error σ = h √s.
//!
//! The believed pose is what the robot knows: it builds its map from scans placed
//! at that pose, and plans and steers from it. Collisions and the goal are judged
//! on the true pose (see [`crate::run`]).

use super::robot::{wrap_angle, Robot};
use super::SimConfig;
use crate::seed::RunRng;
use rand_distr::{Distribution, StandardNormal};

/// The odometry noise of a run; `None` from [`Odometry::new`] when all three
/// coefficients are zero (the default), and then the belief is the truth and no
/// random number is drawn.
#[derive(Clone, Copy, Debug)]
pub struct Odometry {
    translation: f64,
    heading: f64,
    turn: f64,
}

impl Odometry {
    /// The odometry of `cfg`, if it has any noise.
    pub fn new(cfg: &SimConfig) -> Option<Odometry> {
        let o = Odometry {
            translation: cfg.odometry_translation_noise,
            heading: cfg.odometry_heading_noise,
            turn: cfg.odometry_turn_noise,
        };
        (o.translation > 0.0 || o.heading > 0.0 || o.turn > 0.0).then_some(o)
    }

    /// Moves `believed` by the noisy measurement of the true step from `before`
    /// to `after`. Two draws per step, whatever the motion, so that step k of
    /// run i meets the same draws whichever planner drives.
    pub fn update(&self, believed: &mut Robot, before: &Robot, after: &Robot, rng: &mut RunRng) {
        let (zs, zt): (f64, f64) = (StandardNormal.sample(rng), StandardNormal.sample(rng));
        let dx = after.x - before.x;
        let dy = after.y - before.y;
        // Signed travel: negative when the robot backs up.
        let ds = dx.hypot(dy).copysign(after.v);
        let dtheta = wrap_angle(after.theta - before.theta);
        let ds_meas = ds + zs * self.translation * ds.abs().sqrt();
        let turn_var = self.heading.powi(2) * ds.abs() + self.turn.powi(2) * dtheta.abs();
        let dtheta_meas = dtheta + zt * turn_var.sqrt();
        let mid = believed.theta + 0.5 * dtheta_meas;
        believed.x += ds_meas * mid.cos();
        believed.y += ds_meas * mid.sin();
        believed.theta = wrap_angle(believed.theta + dtheta_meas);
        believed.v = after.v;
        believed.w = after.w;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::seed::world_rng;

    fn noisy(t: f64, h: f64, r: f64) -> SimConfig {
        SimConfig {
            odometry_translation_noise: t,
            odometry_heading_noise: h,
            odometry_turn_noise: r,
            ..SimConfig::default()
        }
    }

    #[test]
    fn off_by_default() {
        assert!(Odometry::new(&SimConfig::default()).is_none());
        assert!(Odometry::new(&noisy(0.0, 0.01, 0.0)).is_some());
    }

    /// Driving 4 m straight, many times: the travel error's spread is t √s and
    /// the heading error's h √s, whatever the control rate.
    #[test]
    fn errors_grow_with_distance_not_steps() {
        let (t, h) = (0.02, 0.01);
        for dt in [0.05, 0.01] {
            let cfg = SimConfig {
                dt,
                ..noisy(t, h, 0.0)
            };
            let odo = Odometry::new(&cfg).unwrap();
            let mut rng = world_rng(1, "odometry-test", 0);
            let (mut along, mut heading) = (Vec::new(), Vec::new());
            for _ in 0..400 {
                let mut truth = Robot::at([0.0, 0.0], 0.0);
                truth.v = 0.2;
                let mut believed = truth;
                while truth.x < 4.0 {
                    let before = truth;
                    truth.x += truth.v * dt;
                    odo.update(&mut believed, &before, &truth, &mut rng);
                }
                // Along-track error, and heading error.
                along.push(believed.x.hypot(believed.y) - truth.x);
                heading.push(believed.theta);
            }
            let sd = |v: &[f64]| (v.iter().map(|x| x * x).sum::<f64>() / v.len() as f64).sqrt();
            let (sa, sh) = (sd(&along), sd(&heading));
            assert!(
                (sa / (t * 2.0) - 1.0).abs() < 0.15,
                "dt {dt}: along sd {sa}"
            );
            assert!(
                (sh / (h * 2.0) - 1.0).abs() < 0.15,
                "dt {dt}: heading sd {sh}"
            );
        }
    }

    #[test]
    fn turning_in_place_drifts_only_with_turn_noise() {
        let odo = Odometry::new(&noisy(0.05, 0.05, 0.0)).unwrap();
        let mut rng = world_rng(2, "odometry-test", 0);
        let mut truth = Robot::at([1.0, 2.0], 0.0);
        let mut believed = truth;
        for _ in 0..100 {
            let before = truth;
            truth.theta = wrap_angle(truth.theta + 0.05);
            odo.update(&mut believed, &before, &truth, &mut rng);
        }
        assert_eq!(believed.position(), truth.position());
        assert!((believed.theta - truth.theta).abs() < 1e-12);
        let odo = Odometry::new(&noisy(0.0, 0.0, 0.05)).unwrap();
        let mut believed = Robot::at([1.0, 2.0], 0.0);
        let mut truth = believed;
        for _ in 0..100 {
            let before = truth;
            truth.theta = wrap_angle(truth.theta + 0.05);
            odo.update(&mut believed, &before, &truth, &mut rng);
        }
        assert_eq!(believed.position(), truth.position());
        assert!((believed.theta - truth.theta).abs() > 1e-6);
    }
}
