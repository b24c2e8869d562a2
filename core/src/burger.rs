//! The TurtleBot3 Burger's physical figures (docs/robots.md), in SI units.
//!
//! These are facts about the robot, not tuning knobs: later modules take them as
//! defaults and let a caller override what an experiment varies.

/// Radius of the robot's circular footprint, used for collision and inflation (m).
pub const FOOTPRINT_RADIUS: f64 = 0.105;
/// Maximum linear speed (m/s).
pub const MAX_LINEAR_SPEED: f64 = 0.22;
/// Maximum angular speed (rad/s).
pub const MAX_ANGULAR_SPEED: f64 = 2.84;
/// Linear acceleration limit from the navigation configuration (m/s²).
pub const MAX_LINEAR_ACCEL: f64 = 2.5;
/// Angular acceleration limit from the navigation configuration (rad/s²).
pub const MAX_ANGULAR_ACCEL: f64 = 3.2;
/// Wheel radius (m).
pub const WHEEL_RADIUS: f64 = 0.033;
/// Distance between the wheels (m).
pub const WHEEL_SEPARATION: f64 = 0.160;
/// LiDAR beams per scan (1° apart).
pub const LIDAR_BEAMS: usize = 360;
/// LiDAR scan rate (Hz).
pub const LIDAR_RATE_HZ: f64 = 5.0;
/// LiDAR minimum range (m).
pub const LIDAR_RANGE_MIN: f64 = 0.12;
/// LiDAR maximum range (m).
pub const LIDAR_RANGE_MAX: f64 = 3.5;
/// Standard deviation of the LiDAR's Gaussian range noise (m).
pub const LIDAR_NOISE_SD: f64 = 0.01;
/// Control rate used by the paper's code (Hz).
pub const CONTROL_RATE_HZ: f64 = 20.0;
