//! The pose a Jackal's navigation stack sees in BARN: `odometry/filtered`, the
//! extended Kalman filter that `jackal_control` runs (robot_localization's
//! `ekf_localization_node` with `config/robot_localization.yaml`), fusing the
//! diff-drive controller's wheel odometry and the IMU.
//!
//! What the filter is given, as `jackal_control` and `jackal_description`
//! configure it:
//! - wheel odometry (`odom0`, not differential): the body's forward and sideways
//!   velocity and its yaw rate, from the wheels' own rotation: the controller's
//!   (v, w) as the wheels turn, so a wheel that spins or skids is believed, and
//!   the sideways velocity is always 0. Its covariance is `control.yaml`'s
//!   `twist_covariance_diagonal`: 0.001 (m/s)² for both velocities, 0.03
//!   (rad/s)² for the yaw rate;
//! - the IMU (`imu0`, not differential): its absolute yaw and its yaw rate, from
//!   `hector_gazebo_ros_imu` (`jackal.gazebo`): each the truth plus a drift
//!   (hector's sensor model: the drift decays at 1/3600 per second and is driven
//!   by `sim.imu_yaw_drift` / `sim.imu_rate_drift`) plus Gaussian noise
//!   (`sim.imu_yaw_noise`, `sim.imu_rate_noise`), reported with the noise's
//!   variance as its covariance.
//!
//! The filter: robot_localization's omnidirectional constant-velocity model in
//! the plane (x, y, yaw, forward and sideways velocity, yaw rate; the 3D
//! states, which nothing in the plane moves, and the accelerations, which no
//! sensor measures, are left out), its process noise the yaml's diagonal
//! (0.1 for x and y, 90° for yaw, 1.0 for the velocities, 90° for the yaw
//! rate) times the time step, its first covariance robot_localization's 1e-9.
//! It predicts and fuses both sensors once a control period (20 Hz; the
//! yaml's 50 Hz would fuse 2.5 readings of each a period: the velocities are
//! believed so tightly that the estimate follows them either way).
//!
//! What it gives: a heading close to the truth (the IMU's), a position that
//! integrates the wheels' own speed along it, so it runs ahead when the wheels
//! spin (a 20 m/s² command on tyres that give 4.9) and knows nothing of a
//! sideways slide.

use super::robot::{wrap_angle, Robot};
use super::SimConfig;
use crate::seed::RunRng;
use nalgebra::{SMatrix, SVector};
use rand_distr::{Distribution, StandardNormal};

type State = SVector<f64, 6>;
type Cov = SMatrix<f64, 6, 6>;

/// robot_localization's `process_noise_covariance` diagonal in
/// `jackal_control`'s `robot_localization.yaml`, in the filter's order (x, y,
/// yaw, vx, vy, yaw rate); per second.
const PROCESS_NOISE: [f64; 6] = [
    0.1,
    0.1,
    std::f64::consts::FRAC_PI_2,
    1.0,
    1.0,
    std::f64::consts::FRAC_PI_2,
];
/// robot_localization's default initial estimate covariance.
const INITIAL_COVARIANCE: f64 = 1e-9;
/// `control.yaml`'s `twist_covariance_diagonal`: vx, vy, yaw rate.
const WHEEL_ODOMETRY_COVARIANCE: [f64; 3] = [0.001, 0.001, 0.03];
/// hector's sensor model's default drift frequency (1/s).
const DRIFT_FREQUENCY: f64 = 1.0 / 3600.0;

/// The filter's state, and the IMU's drifts.
#[derive(Clone, Debug)]
pub struct Ekf {
    x: State,
    p: Cov,
    yaw_drift: f64,
    rate_drift: f64,
    imu: [f64; 4],
}

impl Ekf {
    /// A filter that starts at `robot`'s pose, at rest.
    pub fn new(robot: &Robot, cfg: &SimConfig) -> Ekf {
        Ekf {
            x: State::from([robot.x, robot.y, robot.theta, 0.0, 0.0, 0.0]),
            p: Cov::identity() * INITIAL_COVARIANCE,
            yaw_drift: 0.0,
            rate_drift: 0.0,
            imu: [
                cfg.imu_yaw_noise,
                cfg.imu_yaw_drift,
                cfg.imu_rate_noise,
                cfg.imu_rate_drift,
            ],
        }
    }

    /// One control period of `dt`: the prediction, then the wheels' `(v, w)`
    /// and the IMU's reading of the true robot `truth`. Four draws a period,
    /// whatever the motion.
    pub fn update(&mut self, dt: f64, wheels: (f64, f64), truth: &Robot, rng: &mut RunRng) {
        let [yaw_noise, yaw_drift, rate_noise, rate_drift] = self.imu;
        let mut draw = || -> f64 { StandardNormal.sample(rng) };
        let drive = (2.0 * DRIFT_FREQUENCY).sqrt();
        self.yaw_drift -= dt * (self.yaw_drift * DRIFT_FREQUENCY + draw() * drive * yaw_drift);
        self.rate_drift -= dt * (self.rate_drift * DRIFT_FREQUENCY + draw() * drive * rate_drift);
        let imu_yaw = wrap_angle(truth.theta + self.yaw_drift + draw() * yaw_noise);
        let imu_rate = truth.w + self.rate_drift + draw() * rate_noise;
        self.predict(dt);
        // The wheels: vx, vy (always 0) and the yaw rate.
        self.fuse(
            &[3, 4, 5],
            &[wheels.0, 0.0, wheels.1],
            &WHEEL_ODOMETRY_COVARIANCE,
        );
        // The IMU: the yaw and the yaw rate, each with its noise's variance
        // (a floor keeps a noiseless IMU's update finite).
        let var = |sd: f64| (sd * sd).max(1e-12);
        self.fuse(
            &[2, 5],
            &[imu_yaw, imu_rate],
            &[var(yaw_noise), var(rate_noise)],
        );
    }

    /// The pose and velocities the stack is told.
    pub fn estimate(&self) -> Robot {
        Robot {
            x: self.x[0],
            y: self.x[1],
            theta: wrap_angle(self.x[2]),
            v: self.x[3],
            w: self.x[5],
        }
    }

    fn predict(&mut self, dt: f64) {
        let (sin, cos) = self.x[2].sin_cos();
        let (vx, vy) = (self.x[3], self.x[4]);
        self.x[0] += (vx * cos - vy * sin) * dt;
        self.x[1] += (vx * sin + vy * cos) * dt;
        self.x[2] = wrap_angle(self.x[2] + self.x[5] * dt);
        let mut f = Cov::identity();
        f[(0, 2)] = (-vx * sin - vy * cos) * dt;
        f[(0, 3)] = cos * dt;
        f[(0, 4)] = -sin * dt;
        f[(1, 2)] = (vx * cos - vy * sin) * dt;
        f[(1, 3)] = sin * dt;
        f[(1, 4)] = cos * dt;
        f[(2, 5)] = dt;
        let q = Cov::from_diagonal(&State::from(PROCESS_NOISE.map(|q| q * dt)));
        self.p = f * self.p * f.transpose() + q;
    }

    /// A measurement `z` of the states `of`, each with its variance, fused one
    /// at a time (the covariances are diagonal, so this is the joint update).
    fn fuse(&mut self, of: &[usize], z: &[f64], variance: &[f64]) {
        for ((&i, &z), &r) in of.iter().zip(z).zip(variance) {
            let mut innovation = z - self.x[i];
            if i == 2 {
                innovation = wrap_angle(innovation);
            }
            let s = self.p[(i, i)] + r;
            let k: State = self.p.column(i) / s;
            self.x += k * innovation;
            self.x[2] = wrap_angle(self.x[2]);
            // (I - K H) P, H the unit row i.
            let row = self.p.row(i).into_owned();
            self.p -= k * row;
            self.p = 0.5 * (self.p + self.p.transpose());
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::profile::RobotProfile;
    use crate::seed::odometry_rng;

    /// Wheels that tell the truth and an IMU that does: the filter stays on
    /// the true pose of an arc to within millimetres after 10 s.
    #[test]
    fn truthful_sensors_keep_the_estimate_on_the_truth() {
        let cfg = RobotProfile::Jackal.sim();
        let mut truth = Robot::at([0.0, 0.0], 0.3);
        let mut ekf = Ekf::new(&truth, &cfg);
        let mut rng = odometry_rng(1, "w", 0);
        for _ in 0..200 {
            truth.step(0.8, 0.4, &cfg);
            ekf.update(cfg.dt, (truth.v, truth.w), &truth, &mut rng);
        }
        let e = ekf.estimate();
        let off = (e.x - truth.x).hypot(e.y - truth.y);
        assert!(off < 0.05, "{off} m off after an arc of 8 m");
        assert!(wrap_angle(e.theta - truth.theta).abs() < 0.02);
        assert!((e.v - 0.8).abs() < 0.01 && (e.w - 0.4).abs() < 0.02);
    }

    /// Wheels that say 1 m/s while the body stands (spinning on ice): the
    /// estimate drives away along the IMU's heading, about the 1 m a second
    /// the wheels claim, and no sideways.
    #[test]
    fn spinning_wheels_carry_the_estimate_away() {
        let cfg = RobotProfile::Jackal.sim();
        let truth = Robot::at([0.0, 0.0], 0.0);
        let mut ekf = Ekf::new(&truth, &cfg);
        let mut rng = odometry_rng(1, "w", 0);
        for _ in 0..40 {
            ekf.update(cfg.dt, (1.0, 0.0), &truth, &mut rng);
        }
        let e = ekf.estimate();
        assert!((e.x - 2.0).abs() < 0.1, "believed at x = {}", e.x);
        assert!(e.y.abs() < 0.02 && e.theta.abs() < 0.02, "{e:?}");
    }
}
