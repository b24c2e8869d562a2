//! Robot profiles: each robot's simulation defaults (docs/robots.md for the Burger,
//! docs/barn.md for the Jackal), which `params` then override field by field.
//!
//! `jackal` is BARN's robot as BARN runs it (issue 44), every figure from
//! [`crate::jackal`]'s sources: the Hokuyo UST-10 (720 samples over ±2.35619 rad,
//! 50 Hz, 0.1-30 m, σ 1 mm) 0.055 m ahead of the centre; the chassis and wheels'
//! 0.458 x 0.416 m outline, which is what collides and what its planners are
//! told (the disc planners plan with the 0.31 m disc that covers it); the
//! skid-steer dynamics on at the wheels' μ 0.5 (a friction circle, which the
//! open-loop table against MuJoCo chose over ODE's box), the laser's 1.1 kg counted in the mass, centre of mass and inertia; the EKF's
//! pose (`jackal_control`'s filter of the wheels and the IMU) as what planners
//! see, the run judged on the truth; BARN's clock, from 0.1 m out. What has no
//! source is kept from `jackal_kinematic` and named there.
//!
//! `jackal_kinematic` is the Jackal as pathlab ran it until then. Its body is
//! the 0.42 x 0.33 m chassis rectangle, which is what collides;
//! its limits are its velocity controller's (2.0 m/s, 20 m/s², 4.0 rad/s,
//! 25 rad/s², commands dropped after 0.25 s; docs/barn.md), which every planner may
//! use (the `dwa` stack keeps its own 0.5 m/s and 1.57 rad/s, docs/movebase.md);
//! both Jackals have them.
//! Where the Jackal's sources are silent, the choices are named here (both
//! Jackals keep the first):
//! - latencies: a command acts 0.1 s after it is given and a scan reaches the
//!   planner 0.1 s after it is taken (`command_latency`, `scan_latency`). In
//!   ROS a scan waits for the next costmap update (20 Hz) and the controller
//!   for the next cycle (20 Hz), and a command for the velocity controller's
//!   next update: two or three periods of 50 ms each way. Calibrated on BARN's
//!   25 calibration worlds against Gazebo's DWA runs (docs/barn.md), this pair
//!   came closest among 0, 0.1 and 0.2 s each, though within the run-to-run
//!   noise of the others; the wheels' lag, slip and noise and the body margin
//!   stay 0 (no setting tried moved the figures beyond that noise either);
//!   so do the 0.05 m safety margin of the disc planners and the control rate
//!   (20 Hz: a 50 Hz LiDAR gives the planner the newest of its scans each period);
//! - the kinematic Jackal's LiDAR noise σ = 0.02 m: the UST-10LX's ±40 mm accuracy
//!   read as 2σ (BARN's Gazebo sensor has 1 mm);
//! - the disc planners (every planner but `dwa`) plan with a disc: safety
//!   margin 0.05 m, not BARN's 0.1 m padding as such. BARN pads the Jackal's
//!   0.42 x 0.33 m rectangle by 0.1 m, to 0.62 x 0.53 m. Those planners' robot is a disc
//!   (they cannot turn a rectangle to pass a gap), the 0.27 m one that covers the
//!   rectangle, so padding that disc by 0.1 m (0.37 m) would be stricter than BARN
//!   in every direction: gaps under 0.74 m closed, where BARN's padded Jackal
//!   passes 0.53 m head-on. The profile plans with 0.27 + 0.05 = 0.32 m, the padded
//!   rectangle's half-length (0.31 m) rounded up: as cautious as BARN ahead, more
//!   so sideways (0.265 m). `{"sim": {"safety_margin": 0.1}}` gives BARN's figure
//!   literally (docs/barn.md: both). The 0.30 m inflation radius is a cost gradient in
//!   move_base's costmap, which pathlab's binary planning grid does not have, so it
//!   is not added;
//! - the kinematic Jackal's 40 Hz LiDAR scans once per 20 Hz control step (the
//!   simulation's rate).

use crate::param::ParamError;
use crate::run::Params;
use crate::sim::{Friction, PoseEstimate, SimConfig};
use serde::{Deserialize, Serialize};

/// A robot whose figures an experiment starts from.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[cfg_attr(feature = "schema", derive(utoipa::ToSchema))]
#[serde(rename_all = "snake_case")]
pub enum RobotProfile {
    /// The TurtleBot3 Burger of the paper (docs/robots.md): the default.
    #[default]
    Burger,
    /// The Clearpath Jackal as BARN runs it (docs/barn.md): every figure from
    /// [`crate::jackal`]'s sources.
    Jackal,
    /// The Jackal as pathlab ran it before issue 44 (kinematic, the chassis's
    /// 0.42 x 0.33 m rectangle, the true pose, a 1081-beam LiDAR to 10 m at
    /// 40 Hz), kept so that earlier figures can be made again. Experiments
    /// stored as "jackal" before then read as this one.
    JackalKinematic,
}

/// BARN's Jackal: [`kinematic_jackal`]'s controller limits and calibrated
/// latencies, with every figure BARN's sources give (see [`crate::jackal`]).
fn barn_jackal() -> SimConfig {
    use crate::jackal as j;
    let outline_radius = (0.5 * j::OUTLINE_LENGTH).hypot(0.5 * j::OUTLINE_WIDTH);
    SimConfig {
        // The disc that covers the outline (0.309 m), to the centimetre above.
        footprint: (outline_radius * 100.0).ceil() / 100.0,
        footprint_length: j::OUTLINE_LENGTH,
        footprint_width: j::OUTLINE_WIDTH,
        beams: j::LASER_SAMPLES,
        lidar_fov_deg: j::LASER_FOV_DEG,
        range_min: j::LASER_RANGE_MIN,
        range_max: j::LASER_RANGE_MAX,
        scan_rate_hz: j::LASER_RATE_HZ,
        range_noise_sd: j::LASER_NOISE_SD,
        lidar_offset: j::LASER_X,
        traction: j::WHEEL_MU,
        // Gazebo's ODE bounds each wheel's force along and across it alone (a
        // box, `friction: box`); chosen instead by the open-loop table against
        // MuJoCo (docs/mujoco.md): the box turns in place at 137-146% of the
        // rate asked where MuJoCo turns at 91-100% and the circle at 102-103%.
        friction: Friction::Isotropic,
        mass: j::mass(),
        yaw_inertia: j::yaw_inertia(),
        com_offset: j::com_offset(),
        pose_estimate: PoseEstimate::Ekf,
        imu_yaw_noise: j::IMU_HEADING_NOISE,
        imu_yaw_drift: j::IMU_HEADING_DRIFT,
        imu_rate_noise: j::IMU_RATE_NOISE,
        imu_rate_drift: j::IMU_RATE_DRIFT,
        clock_start_distance: j::CLOCK_START_DISTANCE,
        // The robot aims at the goal itself, as move_base does (its 0.25 m
        // xy_goal_tolerance, the stacks' own), and the referee ends the run
        // at BARN's 1 m of the true pose.
        arrival_tolerance: 0.25,
        // BARN's move_base plans with the chassis (costmap_common_params.yaml).
        costmap_footprint_length: 0.42,
        costmap_footprint_width: 0.33,
        ..kinematic_jackal()
    }
}

/// The Jackal before issue 44 (the module's comment has its choices).
fn kinematic_jackal() -> SimConfig {
    SimConfig {
        footprint: 0.27,
        safety_margin: 0.05,
        footprint_length: 0.42,
        footprint_width: 0.33,
        max_speed: 2.0,
        max_turn_rate: 4.0,
        max_accel: 20.0,
        max_turn_accel: 25.0,
        command_timeout: 0.25,
        command_latency: 0.1,
        scan_latency: 0.1,
        beams: 1081,
        lidar_fov_deg: 270.0,
        range_min: 0.06,
        range_max: 10.0,
        scan_rate_hz: 40.0,
        range_noise_sd: 0.02,
        // The dynamics' figures (jackal_description, jackal_control),
        // used when sim.traction turns them on (0.5, the wheels' mu).
        mass: 16.523 + 4.0 * 0.477,
        // The chassis's 0.4485 and each wheel's 0.0013 plus
        // 0.477 kg at (0.131, 0.1878) m from the centre.
        yaw_inertia: 0.4485 + 4.0 * (0.0013 + 0.477 * (0.131 * 0.131 + 0.187795 * 0.187795)),
        wheelbase: 0.262,
        track: 0.37559,
        wheel_separation_multiplier: 1.5,
        // The chassis's centre of mass, 0.012 m ahead of base_link,
        // over the whole mass (the wheels sit symmetrically).
        com_offset: 16.523 * 0.012 / (16.523 + 4.0 * 0.477),
        ..SimConfig::default()
    }
}

impl RobotProfile {
    /// The profile's name, as in JSON.
    pub fn name(self) -> &'static str {
        crate::names::serde_name(&self)
    }

    /// The profile's simulation settings.
    pub fn sim(self) -> SimConfig {
        match self {
            RobotProfile::Burger => SimConfig::default(),
            RobotProfile::Jackal => barn_jackal(),
            RobotProfile::JackalKinematic => kinematic_jackal(),
        }
    }

    /// The profile's parameters (planner settings are the same for every robot).
    pub fn params(self) -> Params {
        Params {
            sim: self.sim(),
            ..Params::default()
        }
    }

    /// The profile's parameters with `overrides` (a params JSON object, as the
    /// API and `--params` take it) laid over them field by field.
    ///
    /// ```
    /// use pathlab_core::profile::RobotProfile;
    /// let p = RobotProfile::Jackal
    ///     .params_with(&serde_json::json!({"sim": {"max_speed": 0.3}}))
    ///     .unwrap();
    /// assert_eq!((p.sim.max_speed, p.sim.footprint), (0.3, 0.31));
    /// ```
    ///
    /// An error names the field's path: `sim.max_speed: invalid type: ...`.
    pub fn params_with(self, overrides: &serde_json::Value) -> Result<Params, ParamError> {
        self.params_under(overrides, "")
    }

    /// [`params_with`](Self::params_with) for overrides found at `root` in a larger
    /// document (e.g. `params`), which the error's path then starts with.
    pub fn params_under(
        self,
        overrides: &serde_json::Value,
        root: &str,
    ) -> Result<Params, ParamError> {
        let mut base = serde_json::to_value(self.params()).expect("params serialise");
        merge(&mut base, overrides);
        serde_path_to_error::deserialize(base).map_err(|e| {
            let path = e.path().to_string();
            let field = if path == "." { String::new() } else { path };
            ParamError::Malformed {
                field,
                reason: e.into_inner().to_string(),
            }
            .under(root)
        })
    }

    /// The profile named `name` as in JSON; the empty name is the default (proto3
    /// cannot tell an absent string from an empty one).
    pub fn named(name: &str) -> Result<Self, UnknownRobot> {
        match name {
            "" => Ok(RobotProfile::default()),
            _ => serde_json::from_value(serde_json::Value::String(name.into()))
                .map_err(|_| UnknownRobot(name.to_string())),
        }
    }
}

/// A robot name no profile has.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("unknown robot {0:?}: expected \"burger\", \"jackal\" or \"jackal_kinematic\"")]
pub struct UnknownRobot(pub String);

/// Lays `over` onto `base`: objects key by key, anything else replaced.
fn merge(base: &mut serde_json::Value, over: &serde_json::Value) {
    match (base, over) {
        (serde_json::Value::Object(b), serde_json::Value::Object(o)) => {
            for (k, v) in o {
                match b.get_mut(k) {
                    Some(slot) => merge(slot, v),
                    None => {
                        b.insert(k.clone(), v.clone());
                    }
                }
            }
        }
        (b, o) => *b = o.clone(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_kinematic_jackal_keeps_its_figures() {
        let s = RobotProfile::JackalKinematic.sim();
        assert_eq!(
            (s.footprint, s.max_speed, s.max_turn_rate),
            (0.27, 2.0, 4.0)
        );
        assert_eq!(
            (s.max_accel, s.max_turn_accel, s.command_timeout),
            (20.0, 25.0, 0.25)
        );
        assert_eq!((s.footprint_length, s.footprint_width), (0.42, 0.33));
        assert_eq!(
            (s.beams, s.range_min, s.range_max, s.scan_rate_hz),
            (1081, 0.06, 10.0, 40.0)
        );
        assert_eq!(s.lidar_fov_deg, 270.0);
        assert_eq!((s.traction, s.pose_estimate), (0.0, PoseEstimate::Odometry));
        assert_eq!(s.clock_start_distance, 0.0);
        s.validate().unwrap();
        assert_eq!(RobotProfile::Burger.params(), Params::default());
    }

    /// BARN's Jackal, against its sources' own numbers (written out here, not
    /// taken from `crate::jackal`).
    #[test]
    fn the_jackal_is_barns_robot() {
        let s = RobotProfile::Jackal.sim();
        assert_eq!((s.beams, s.scan_rate_hz), (720, 50.0));
        assert_eq!(
            (s.range_min, s.range_max, s.range_noise_sd),
            (0.1, 30.0, 0.001)
        );
        assert!((s.lidar_fov_deg.to_radians() - 2.0 * 2.35619).abs() < 1e-12);
        assert!((s.lidar_offset - 0.055).abs() < 1e-12);
        assert!((s.footprint_length - 0.458).abs() < 1e-12);
        assert!((s.footprint_width - 0.41559).abs() < 1e-12);
        assert_eq!(s.footprint, 0.31);
        assert!((s.mass - 19.531).abs() < 1e-9, "{}", s.mass);
        // (16.523 x 0.012 + 1.1 x 0.055) / 19.531.
        assert!((s.com_offset - 0.013249).abs() < 1e-6, "{}", s.com_offset);
        assert_eq!((s.traction, s.friction), (0.5, Friction::Isotropic));
        assert_eq!(s.pose_estimate, PoseEstimate::Ekf);
        assert_eq!((s.imu_yaw_noise, s.imu_rate_noise), (0.005, 0.005));
        assert_eq!(s.clock_start_distance, 0.1);
        assert_eq!(
            (s.costmap_footprint_length, s.costmap_footprint_width),
            (0.42, 0.33)
        );
        assert_eq!(s.arrival_tolerance, 0.25);
        // What no source gives stays the kinematic Jackal's.
        let k = RobotProfile::JackalKinematic.sim();
        assert_eq!(
            (s.command_latency, s.scan_latency),
            (k.command_latency, k.scan_latency)
        );
        assert_eq!(
            (s.max_speed, s.max_accel, s.safety_margin),
            (k.max_speed, k.max_accel, k.safety_margin)
        );
        s.validate().unwrap();
        assert_eq!(
            RobotProfile::named("jackal_kinematic"),
            Ok(RobotProfile::JackalKinematic)
        );
    }

    #[test]
    fn overrides_lay_over_the_profile_and_errors_name_the_field() {
        let p = RobotProfile::Jackal
            .params_with(&serde_json::json!({"planner": {"population": 30}}))
            .unwrap();
        assert_eq!((p.planner.population, p.sim.beams), (30, 720));
        let e = RobotProfile::Jackal
            .params_with(&serde_json::json!({"sim": {"colour": 1}}))
            .unwrap_err()
            .to_string();
        assert!(e.contains("colour"), "{e}");
        let e = RobotProfile::Jackal
            .params_with(&serde_json::json!({"sim": {"max_speed": "fast"}}))
            .unwrap_err();
        assert_eq!(e.field(), "sim.max_speed");
        let e = e.to_string();
        assert!(e.starts_with("sim.max_speed: invalid type"), "{e}");
        assert_eq!(RobotProfile::named(""), Ok(RobotProfile::Burger));
        assert_eq!(RobotProfile::named("jackal"), Ok(RobotProfile::Jackal));
        assert!(RobotProfile::named("husky")
            .unwrap_err()
            .to_string()
            .contains("\"husky\""));
    }
}
