//! The Burger simulation: kinematics, LiDAR and mapping (docs/robots.md).
//!
//! * [`robot`]: differential-drive kinematics with speed and acceleration limits,
//!   and the waypoint controller.
//! * [`lidar`]: the LDS-01 ray-cast against the true world, with Gaussian noise.
//! * [`map`]: the robot's own map: a log-odds occupancy grid built from scans, and
//!   the inflated planning grid derived from it.
//! * [`footprint`]: the body that collides: a disc, or an oriented rectangle.
//! * [`base`]: the robot's own velocity controller between a command and the
//!   wheels (latency, dropped commands, lag).
//! * [`odometry`]: the pose the robot believes it has, from noisy wheel odometry
//!   (off by default: the belief is the truth).
//! * [`ekf`]: or from the Jackal's own filter of its wheels and IMU
//!   (`pose_estimate: ekf`, BARN's robot).
//!
//! The run loop that ties them to a planner lives in [`crate::run`].

pub mod base;
pub mod dynamics;
pub mod ekf;
pub mod footprint;
pub mod lidar;
pub mod map;
pub mod odometry;
pub mod robot;

use crate::burger;
use crate::param::ParamError;
use serde::{Deserialize, Serialize};

/// The most cells the robot's map may have (about 64 bytes each across the map
/// and an incremental search): 100 m x 100 m at 0.05 m.
pub const MAX_MAP_CELLS: f64 = 4_000_000.0;

/// The largest value of any simulation or planner quantity (seconds, metres,
/// rates, gains): far beyond any robot, and small enough that products of two stay
/// finite.
pub const MAX_QUANTITY: f64 = 1e6;

/// Every simulation setting, with the Burger's figures as defaults.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "schema", derive(utoipa::ToSchema))]
#[serde(default, deny_unknown_fields)]
pub struct SimConfig {
    /// Integration and control step (s); 20 Hz as in the paper's code.
    #[cfg_attr(feature = "schema", schema(exclusive_minimum = 0.0, maximum = 1e6))]
    pub dt: f64,
    /// LiDAR scans per second.
    #[cfg_attr(feature = "schema", schema(exclusive_minimum = 0.0, maximum = 1e6))]
    pub scan_rate_hz: f64,
    /// LiDAR beams per scan, evenly spaced over 360°.
    #[cfg_attr(feature = "schema", schema(minimum = 1, maximum = 4096))]
    #[serde(deserialize_with = "crate::integral::unsigned")]
    pub beams: usize,
    /// Minimum valid range (m).
    #[cfg_attr(feature = "schema", schema(minimum = 0.0, maximum = 1e6))]
    pub range_min: f64,
    /// Maximum range (m).
    #[cfg_attr(feature = "schema", schema(exclusive_minimum = 0.0, maximum = 1e6))]
    pub range_max: f64,
    /// Standard deviation of the range noise (m).
    #[cfg_attr(feature = "schema", schema(minimum = 0.0, maximum = 1e6))]
    pub range_noise_sd: f64,
    /// Occupancy grid cell size (m).
    #[cfg_attr(feature = "schema", schema(exclusive_minimum = 0.0, maximum = 1e6))]
    pub map_resolution: f64,
    /// Log-odds added to a cell a beam ends in.
    #[cfg_attr(
        feature = "schema",
        schema(exclusive_minimum = 0.0, maximum = 3.4028235e38)
    )]
    pub log_odds_hit: f32,
    /// Log-odds added to a cell a beam passes through (negative).
    #[cfg_attr(feature = "schema", schema(exclusive_maximum = 0.0, minimum = -3.4028235e38))]
    pub log_odds_miss: f32,
    /// Log-odds above which a cell counts as occupied.
    #[cfg_attr(feature = "schema", schema(minimum = -3.4028235e38, maximum = 3.4028235e38))]
    pub log_odds_occupied: f32,
    /// Clamp for log-odds, both signs.
    #[cfg_attr(
        feature = "schema",
        schema(exclusive_minimum = 0.0, maximum = 3.4028235e38)
    )]
    pub log_odds_clamp: f32,
    /// Robot footprint radius (m), at most 5.
    #[cfg_attr(feature = "schema", schema(exclusive_minimum = 0.0, maximum = 5.0))]
    pub footprint: f64,
    /// Extra clearance the planners keep beyond the footprint (m): occupied cells
    /// are inflated by `footprint + safety_margin`. At most 5: the inflation disc
    /// is drawn around every occupied cell, so its cost grows with the square of
    /// the radius (a run took 9 s at 50 m, in a debug build).
    #[cfg_attr(feature = "schema", schema(minimum = 0.0, maximum = 5.0))]
    pub safety_margin: f64,
    /// Maximum linear speed (m/s).
    #[cfg_attr(feature = "schema", schema(exclusive_minimum = 0.0, maximum = 1e6))]
    pub max_speed: f64,
    /// Maximum angular speed (rad/s).
    #[cfg_attr(feature = "schema", schema(exclusive_minimum = 0.0, maximum = 1e6))]
    pub max_turn_rate: f64,
    /// Linear acceleration limit (m/s²).
    #[cfg_attr(feature = "schema", schema(exclusive_minimum = 0.0, maximum = 1e6))]
    pub max_accel: f64,
    /// Angular acceleration limit (rad/s²).
    #[cfg_attr(feature = "schema", schema(exclusive_minimum = 0.0, maximum = 1e6))]
    pub max_turn_accel: f64,
    /// Distance to the goal that counts as arrival (m).
    #[cfg_attr(feature = "schema", schema(exclusive_minimum = 0.0, maximum = 1e6))]
    pub goal_tolerance: f64,
    /// Distance to a waypoint that counts as reaching it (m).
    #[cfg_attr(feature = "schema", schema(exclusive_minimum = 0.0, maximum = 1e6))]
    pub waypoint_tolerance: f64,
    /// Heading error above which the robot turns on the spot (rad).
    #[cfg_attr(feature = "schema", schema(exclusive_minimum = 0.0, maximum = 1e6))]
    pub turn_in_place: f64,
    /// Proportional gain from heading error to turn rate (1/s).
    #[cfg_attr(feature = "schema", schema(exclusive_minimum = 0.0, maximum = 1e6))]
    pub heading_gain: f64,
    /// Distance from a waypoint at which the robot starts to slow down (m).
    #[cfg_attr(feature = "schema", schema(exclusive_minimum = 0.0, maximum = 1e6))]
    pub slow_radius: f64,
    /// Simulated time limit (s).
    #[cfg_attr(feature = "schema", schema(exclusive_minimum = 0.0, maximum = 1e6))]
    pub time_limit: f64,
    /// A run with no 0.05 m of progress toward the goal for this long is stuck (s).
    #[cfg_attr(feature = "schema", schema(exclusive_minimum = 0.0, maximum = 1e6))]
    pub stuck_time: f64,
    /// Most planner decisions per run before the run counts as stuck.
    #[cfg_attr(feature = "schema", schema(minimum = 1, maximum = 4294967295_u64))]
    #[serde(deserialize_with = "crate::integral::unsigned")]
    pub max_decisions: u32,
    /// The LiDAR's field of view (degrees), centred on the heading: 360 (the
    /// default, the LDS-01) sees all around; less leaves what is behind unseen.
    #[cfg_attr(feature = "schema", schema(exclusive_minimum = 0.0, maximum = 360.0))]
    pub lidar_fov_deg: f64,
    /// Odometry noise on travel, m per √m driven (0: exact odometry, the
    /// default). See [`odometry`].
    #[cfg_attr(feature = "schema", schema(minimum = 0.0, maximum = 1.0))]
    pub odometry_translation_noise: f64,
    /// Odometry heading drift while driving, rad per √m (0: none, the default).
    #[cfg_attr(feature = "schema", schema(minimum = 0.0, maximum = 1.0))]
    pub odometry_heading_noise: f64,
    /// Odometry heading noise while turning, rad per √rad (0: none, the default).
    #[cfg_attr(feature = "schema", schema(minimum = 0.0, maximum = 1.0))]
    pub odometry_turn_noise: f64,
    /// Length of the robot's body along its heading (m): with
    /// `footprint_width`, the rectangle that collides with the world (the
    /// Jackal's 0.42 x 0.33 m). 0 (the default) makes the body the disc of
    /// radius `footprint`. Disc planners still plan with `footprint`.
    #[cfg_attr(feature = "schema", schema(minimum = 0.0, maximum = 10.0))]
    pub footprint_length: f64,
    /// Width of the robot's body across its heading (m); see `footprint_length`.
    #[cfg_attr(feature = "schema", schema(minimum = 0.0, maximum = 10.0))]
    pub footprint_width: f64,
    /// How far the body that collides reaches beyond the rectangle on every
    /// side (m): what a robot's bumpers and wheels add to its navigation
    /// footprint. 0 (the default): the rectangle itself. Planners never see it.
    #[cfg_attr(feature = "schema", schema(minimum = 0.0, maximum = 1.0))]
    pub body_margin: f64,
    /// Time from a velocity command to the robot's controller acting on it (s);
    /// 0 (the default): at once. Rounded to whole steps of `dt`.
    #[cfg_attr(feature = "schema", schema(minimum = 0.0, maximum = 10.0))]
    pub command_latency: f64,
    /// The robot's controller stops the wheels when no command has come for
    /// this long (s); 0 (the default): a command holds until the next.
    #[cfg_attr(feature = "schema", schema(minimum = 0.0, maximum = 1e6))]
    pub command_timeout: f64,
    /// Time constant of the wheels' first-order lag behind the commanded
    /// velocity (s), inside the acceleration limits; 0 (the default): none.
    #[cfg_attr(feature = "schema", schema(minimum = 0.0, maximum = 10.0))]
    pub velocity_lag: f64,
    /// Age of a scan when the planner first sees it (s); 0 (the default): at
    /// once. Rounded to whole steps of `dt`.
    #[cfg_attr(feature = "schema", schema(minimum = 0.0, maximum = 10.0))]
    pub scan_latency: f64,
    /// How far ahead of the robot's centre the LiDAR sits (m), along its
    /// heading; 0 (the default): at the centre.
    #[cfg_attr(feature = "schema", schema(minimum = 0.0, maximum = 1.0))]
    pub lidar_offset: f64,
    /// The share of a commanded turn rate the wheels lose to skidding (a
    /// skid-steer robot turns less than its wheels say): the robot turns at
    /// `(1 - turn_slip)` times what its controller asks. 0 (the default): none.
    #[cfg_attr(feature = "schema", schema(minimum = 0.0, maximum = 0.9))]
    pub turn_slip: f64,
    /// Relative noise on the velocities the wheels reach each step (σ as a
    /// fraction of the command, drawn from the run's wheel stream); 0 (the
    /// default): none.
    #[cfg_attr(feature = "schema", schema(minimum = 0.0, maximum = 1.0))]
    pub wheel_noise: f64,
    /// The tyres' friction coefficient, which turns on the skid-steer dynamics
    /// ([`dynamics`]): the body is pushed by four wheel contacts, each with
    /// Coulomb friction, instead of going where its commands say. 0 (the
    /// default): no dynamics, the kinematics of [`robot::Robot::step`].
    #[cfg_attr(feature = "schema", schema(minimum = 0.0, maximum = 2.0))]
    pub traction: f64,
    /// The robot's mass with its wheels (kg), for the dynamics.
    #[cfg_attr(feature = "schema", schema(minimum = 0.0, maximum = 1e4))]
    pub mass: f64,
    /// Its moment of inertia about the vertical axis (kg m²), wheels included.
    #[cfg_attr(feature = "schema", schema(minimum = 0.0, maximum = 1e4))]
    pub yaw_inertia: f64,
    /// Distance between the front and rear axles (m), for the dynamics.
    #[cfg_attr(feature = "schema", schema(minimum = 0.0, maximum = 10.0))]
    pub wheelbase: f64,
    /// Distance between the left and right wheels' centres (m).
    #[cfg_attr(feature = "schema", schema(minimum = 0.0, maximum = 10.0))]
    pub track: f64,
    /// The velocity controller's wheel separation as a multiple of `track`
    /// (ROS diff_drive_controller's `wheel_separation_multiplier`): it spins
    /// the wheels that much faster apart to make up for the scrub.
    #[cfg_attr(feature = "schema", schema(minimum = 0.0, maximum = 10.0))]
    pub wheel_separation_multiplier: f64,
    /// The slip speed (m/s) below which a contact's friction grows with the
    /// slip instead of being the full Coulomb force: regularises the stick.
    #[cfg_attr(feature = "schema", schema(minimum = 0.0, maximum = 1.0))]
    pub creep_speed: f64,
    /// How far ahead of the robot's centre (midway between the axles) its
    /// centre of mass sits (m; behind when negative), for the dynamics: the
    /// front wheels carry that much more of the weight, so a turn in place
    /// pivots nearer them and the rear swings out.
    #[cfg_attr(feature = "schema", schema(minimum = -1.0, maximum = 1.0))]
    pub com_offset: f64,
    /// How the tyres' friction bounds a contact's force, for the dynamics:
    /// `isotropic` (the default), the same bound in every direction (a
    /// circle); `box`, each of the force along the wheel and across it bounded
    /// on its own, as Gazebo's ODE applies `mu1` and `mu2` along `fdir1`.
    pub friction: Friction,
    /// The pose the robot's planner is given: `odometry` (the default), the
    /// wheel odometry of the `odometry_*` settings (the truth when they are 0);
    /// `ekf`, the Jackal's filter of its wheels and IMU ([`ekf`]), and the run
    /// ends when the true pose reaches the goal, as BARN's referee ends it.
    pub pose_estimate: PoseEstimate,
    /// The IMU's yaw noise (σ, rad) under `pose_estimate: ekf`.
    #[cfg_attr(feature = "schema", schema(minimum = 0.0, maximum = 1.0))]
    pub imu_yaw_noise: f64,
    /// What drives the IMU's yaw drift (rad; hector's `headingDrift`).
    #[cfg_attr(feature = "schema", schema(minimum = 0.0, maximum = 1.0))]
    pub imu_yaw_drift: f64,
    /// The IMU's yaw rate noise (σ, rad/s).
    #[cfg_attr(feature = "schema", schema(minimum = 0.0, maximum = 1.0))]
    pub imu_rate_noise: f64,
    /// What drives the IMU's yaw rate drift (rad/s; hector's `rateDrift`).
    #[cfg_attr(feature = "schema", schema(minimum = 0.0, maximum = 1.0))]
    pub imu_rate_drift: f64,
    /// The run's clock starts when the robot is this far from its start (m), as
    /// BARN's `run.py` starts it (0.1); the time limit and the reported time
    /// count from then. 0 (the default): from the first step.
    #[cfg_attr(feature = "schema", schema(minimum = 0.0, maximum = 10.0))]
    pub clock_start_distance: f64,
    /// How near the goal the robot's own side holds itself arrived, by the pose
    /// it believes (m), never more than `goal_tolerance` (a robot that stopped
    /// outside the referee's radius would wait out the clock); 0 (the
    /// default): `goal_tolerance`. BARN's robot aims at the goal itself
    /// (move_base's 0.25 m `xy_goal_tolerance`) while the referee ends the run
    /// at its 1 m of the truth.
    #[cfg_attr(feature = "schema", schema(minimum = 0.0, maximum = 1e6))]
    pub arrival_tolerance: f64,
    /// Length of the footprint the move_base stacks' costmaps plan with (m),
    /// before their padding: a navigation setting, not the body (BARN's
    /// `costmap_common_params.yaml`: the Jackal's 0.42 x 0.33 m chassis, while
    /// its wheels reach 0.458 x 0.416). 0 (the default): the body's rectangle
    /// (or disc).
    #[cfg_attr(feature = "schema", schema(minimum = 0.0, maximum = 10.0))]
    pub costmap_footprint_length: f64,
    /// Its width (m); see `costmap_footprint_length`.
    #[cfg_attr(feature = "schema", schema(minimum = 0.0, maximum = 10.0))]
    pub costmap_footprint_width: f64,
}

/// How the dynamics bound a tyre's friction force (see
/// [`SimConfig::friction`]).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[cfg_attr(feature = "schema", derive(utoipa::ToSchema))]
#[serde(rename_all = "snake_case")]
pub enum Friction {
    /// The same bound in every direction: a friction circle.
    #[default]
    Isotropic,
    /// Along the wheel and across it, each bounded alone: ODE's friction box.
    Box,
}

/// Where the planner's pose comes from (see [`SimConfig::pose_estimate`]).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[cfg_attr(feature = "schema", derive(utoipa::ToSchema))]
#[serde(rename_all = "snake_case")]
pub enum PoseEstimate {
    /// Wheel odometry with the `odometry_*` noise (none: the truth).
    #[default]
    Odometry,
    /// The Jackal's EKF of its wheels and IMU.
    Ekf,
}

impl Default for SimConfig {
    fn default() -> Self {
        SimConfig {
            dt: 1.0 / burger::CONTROL_RATE_HZ,
            scan_rate_hz: burger::LIDAR_RATE_HZ,
            beams: burger::LIDAR_BEAMS,
            range_min: burger::LIDAR_RANGE_MIN,
            range_max: burger::LIDAR_RANGE_MAX,
            range_noise_sd: burger::LIDAR_NOISE_SD,
            map_resolution: 0.05,
            log_odds_hit: 0.85,
            log_odds_miss: -0.4,
            log_odds_occupied: 0.6,
            log_odds_clamp: 3.5,
            footprint: burger::FOOTPRINT_RADIUS,
            safety_margin: 0.15,
            max_speed: burger::MAX_LINEAR_SPEED,
            max_turn_rate: burger::MAX_ANGULAR_SPEED,
            max_accel: burger::MAX_LINEAR_ACCEL,
            max_turn_accel: burger::MAX_ANGULAR_ACCEL,
            goal_tolerance: 0.1,
            waypoint_tolerance: 0.05,
            turn_in_place: 0.35,
            heading_gain: 3.0,
            slow_radius: 0.2,
            time_limit: 600.0,
            stuck_time: 60.0,
            max_decisions: 2000,
            lidar_fov_deg: 360.0,
            odometry_translation_noise: 0.0,
            odometry_heading_noise: 0.0,
            odometry_turn_noise: 0.0,
            footprint_length: 0.0,
            footprint_width: 0.0,
            body_margin: 0.0,
            command_latency: 0.0,
            command_timeout: 0.0,
            velocity_lag: 0.0,
            scan_latency: 0.0,
            lidar_offset: 0.0,
            turn_slip: 0.0,
            wheel_noise: 0.0,
            traction: 0.0,
            mass: 0.0,
            yaw_inertia: 0.0,
            wheelbase: 0.0,
            track: 0.0,
            wheel_separation_multiplier: 1.0,
            creep_speed: 0.02,
            com_offset: 0.0,
            friction: Friction::Isotropic,
            pose_estimate: PoseEstimate::Odometry,
            imu_yaw_noise: 0.0,
            imu_yaw_drift: 0.0,
            imu_rate_noise: 0.0,
            imu_rate_drift: 0.0,
            clock_start_distance: 0.0,
            arrival_tolerance: 0.0,
            costmap_footprint_length: 0.0,
            costmap_footprint_width: 0.0,
        }
    }
}

impl SimConfig {
    /// Checks that every setting is usable; the error names the field.
    pub fn validate(&self) -> Result<(), ParamError> {
        let positive = [
            ("dt", self.dt),
            ("scan_rate_hz", self.scan_rate_hz),
            ("range_max", self.range_max),
            ("map_resolution", self.map_resolution),
            ("footprint", self.footprint),
            ("max_speed", self.max_speed),
            ("max_turn_rate", self.max_turn_rate),
            ("max_accel", self.max_accel),
            ("max_turn_accel", self.max_turn_accel),
            ("goal_tolerance", self.goal_tolerance),
            ("waypoint_tolerance", self.waypoint_tolerance),
            ("turn_in_place", self.turn_in_place),
            ("heading_gain", self.heading_gain),
            ("slow_radius", self.slow_radius),
            ("time_limit", self.time_limit),
            ("stuck_time", self.stuck_time),
        ];
        // Every quantity has a generous upper bound, so that no product of two of
        // them overflows to infinity (and then to NaN) inside a run.
        for (name, v) in positive {
            if !(v.is_finite() && v > 0.0 && v <= MAX_QUANTITY) {
                return Err(ParamError::invalid(format!(
                    "sim.{name} must be a number > 0 and at most {MAX_QUANTITY} (got {v})"
                )));
            }
        }
        for (name, v) in [
            ("range_min", self.range_min),
            ("range_noise_sd", self.range_noise_sd),
            ("safety_margin", self.safety_margin),
        ] {
            if !(v.is_finite() && (0.0..=MAX_QUANTITY).contains(&v)) {
                return Err(ParamError::invalid(format!(
                    "sim.{name} must be a number >= 0 and at most {MAX_QUANTITY} (got {v})"
                )));
            }
        }
        for (name, v) in [
            (
                "odometry_translation_noise",
                self.odometry_translation_noise,
            ),
            ("odometry_heading_noise", self.odometry_heading_noise),
            ("odometry_turn_noise", self.odometry_turn_noise),
        ] {
            if !(v.is_finite() && (0.0..=1.0).contains(&v)) {
                return Err(ParamError::invalid(format!(
                    "sim.{name} must be a number from 0 to 1 (got {v})"
                )));
            }
        }
        for (name, v) in [
            ("footprint", self.footprint),
            ("safety_margin", self.safety_margin),
        ] {
            if v > 5.0 {
                return Err(ParamError::invalid(format!(
                    "sim.{name} must be at most 5 m (got {v})"
                )));
            }
        }
        for (name, v, max) in [
            ("footprint_length", self.footprint_length, 10.0),
            ("footprint_width", self.footprint_width, 10.0),
            ("body_margin", self.body_margin, 1.0),
            ("command_latency", self.command_latency, 10.0),
            ("command_timeout", self.command_timeout, MAX_QUANTITY),
            ("velocity_lag", self.velocity_lag, 10.0),
            ("scan_latency", self.scan_latency, 10.0),
            ("lidar_offset", self.lidar_offset, 1.0),
            ("turn_slip", self.turn_slip, 0.9),
            ("wheel_noise", self.wheel_noise, 1.0),
            ("traction", self.traction, 2.0),
            ("mass", self.mass, 1e4),
            ("yaw_inertia", self.yaw_inertia, 1e4),
            ("wheelbase", self.wheelbase, 10.0),
            ("track", self.track, 10.0),
            (
                "wheel_separation_multiplier",
                self.wheel_separation_multiplier,
                10.0,
            ),
            ("creep_speed", self.creep_speed, 1.0),
            ("imu_yaw_noise", self.imu_yaw_noise, 1.0),
            ("imu_yaw_drift", self.imu_yaw_drift, 1.0),
            ("imu_rate_noise", self.imu_rate_noise, 1.0),
            ("imu_rate_drift", self.imu_rate_drift, 1.0),
            ("clock_start_distance", self.clock_start_distance, 10.0),
            ("arrival_tolerance", self.arrival_tolerance, MAX_QUANTITY),
            (
                "costmap_footprint_length",
                self.costmap_footprint_length,
                10.0,
            ),
            (
                "costmap_footprint_width",
                self.costmap_footprint_width,
                10.0,
            ),
        ] {
            if !(v.is_finite() && (0.0..=max).contains(&v)) {
                return Err(ParamError::invalid(format!(
                    "sim.{name} must be a number from 0 to {max} (got {v})"
                )));
            }
        }
        if !(self.com_offset.is_finite() && self.com_offset.abs() <= 1.0) {
            return Err(ParamError::invalid(format!(
                "sim.com_offset must be a number from -1 to 1 (got {})",
                self.com_offset
            )));
        }
        if self.traction > 0.0 && self.com_offset.abs() >= 0.5 * self.wheelbase {
            return Err(ParamError::invalid(format!(
                "sim.com_offset {} puts the centre of mass outside the axles \
                 (sim.wheelbase {})",
                self.com_offset, self.wheelbase
            )));
        }
        if self.traction > 0.0 {
            for (name, v) in [
                ("mass", self.mass),
                ("yaw_inertia", self.yaw_inertia),
                ("wheelbase", self.wheelbase),
                ("track", self.track),
                (
                    "wheel_separation_multiplier",
                    self.wheel_separation_multiplier,
                ),
                ("creep_speed", self.creep_speed),
            ] {
                if v <= 0.0 {
                    return Err(ParamError::invalid(format!(
                        "sim.traction {} turns on the dynamics, which need sim.{name} > 0 \
                         (the Jackal profile has the robot's figures)",
                        self.traction
                    )));
                }
            }
        }
        if self.pose_estimate == PoseEstimate::Ekf
            && (self.odometry_translation_noise > 0.0
                || self.odometry_heading_noise > 0.0
                || self.odometry_turn_noise > 0.0)
        {
            return Err(ParamError::invalid(
                "sim.pose_estimate \"ekf\" takes the wheels' odometry as the wheels turn: \
                 sim.odometry_translation_noise, odometry_heading_noise and odometry_turn_noise \
                 must be 0 with it",
            ));
        }
        if (self.costmap_footprint_length > 0.0) != (self.costmap_footprint_width > 0.0) {
            return Err(ParamError::invalid(format!(
                "sim.costmap_footprint_length and sim.costmap_footprint_width are both 0 (the \
                 body's) or both > 0; got {} and {}",
                self.costmap_footprint_length, self.costmap_footprint_width
            )));
        }
        if (self.footprint_length > 0.0) != (self.footprint_width > 0.0) {
            return Err(ParamError::invalid(format!(
                "sim.footprint_length and sim.footprint_width are both 0 (a disc) or both > 0 \
                 (a rectangle); got {} and {}",
                self.footprint_length, self.footprint_width
            )));
        }
        if !(self.lidar_fov_deg > 0.0 && self.lidar_fov_deg <= 360.0) {
            return Err(ParamError::invalid(format!(
                "sim.lidar_fov_deg must be a number > 0 and at most 360 (got {})",
                self.lidar_fov_deg
            )));
        }
        if self.range_min >= self.range_max {
            return Err(ParamError::invalid("sim.range_min must be < sim.range_max"));
        }
        if !(1..=4096).contains(&self.beams) {
            return Err(ParamError::invalid(format!(
                "sim.beams must be in 1..=4096 (got {})",
                self.beams
            )));
        }
        if self.time_limit / self.dt > 1e7 {
            return Err(ParamError::invalid(
                "sim.time_limit / sim.dt must be at most 10^7 steps",
            ));
        }
        for (name, v) in [
            ("log_odds_hit", self.log_odds_hit),
            ("log_odds_clamp", self.log_odds_clamp),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return Err(ParamError::invalid(format!(
                    "sim.{name} must be a finite number > 0 (got {v})"
                )));
            }
        }
        if !(self.log_odds_miss.is_finite() && self.log_odds_miss < 0.0) {
            return Err(ParamError::invalid(
                "sim.log_odds_miss must be a finite number < 0",
            ));
        }
        if !self.log_odds_occupied.is_finite() {
            return Err(ParamError::invalid("sim.log_odds_occupied must be finite"));
        }
        if self.max_decisions == 0 {
            return Err(ParamError::invalid("sim.max_decisions must be > 0"));
        }
        Ok(())
    }

    /// Checks that the map of a world with these `bounds` fits [`MAX_MAP_CELLS`].
    pub fn check_map_size(&self, bounds: &crate::world::Bounds) -> Result<(), ParamError> {
        let [w, h] = bounds.extent();
        let cells = (w / self.map_resolution).ceil() * (h / self.map_resolution).ceil();
        if cells > MAX_MAP_CELLS {
            return Err(ParamError::invalid(format!(
                "sim.map_resolution {} m makes {cells} map cells of a {w} m x {h} m world; the limit is {MAX_MAP_CELLS}",
                self.map_resolution
            )));
        }
        Ok(())
    }

    /// How near the goal the robot's side holds itself arrived (m): see
    /// `arrival_tolerance`.
    pub fn arrival(&self) -> f64 {
        if self.arrival_tolerance > 0.0 {
            self.arrival_tolerance.min(self.goal_tolerance)
        } else {
            self.goal_tolerance
        }
    }

    /// Radius by which the planners inflate occupied cells (m).
    pub fn inflation_radius(&self) -> f64 {
        self.footprint + self.safety_margin
    }

    /// The deceleration a planner can count on (m/s²): the controller's
    /// `max_accel`, or with the dynamics on (`traction` > 0) the tyres' grip,
    /// `traction * g`, when that is less (the Jackal's 4.9 against 20).
    pub fn braking(&self) -> f64 {
        if self.traction > 0.0 {
            self.max_accel.min(self.traction * dynamics::G)
        } else {
            self.max_accel
        }
    }

    /// The robot's body, as it collides with the world.
    pub fn body(&self) -> footprint::Body {
        footprint::Body::of(self)
    }

    /// Whole control steps of `seconds`, as the latencies count them.
    pub fn steps_of(&self, seconds: f64) -> usize {
        (seconds / self.dt).round() as usize
    }

    /// Control steps per LiDAR scan (at least 1).
    pub fn steps_per_scan(&self) -> u64 {
        ((1.0 / (self.scan_rate_hz * self.dt)).round() as u64).max(1)
    }
}
