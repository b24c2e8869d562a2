//! The Clearpath Jackal's figures as BARN runs it, in SI units, each with its
//! source: `jackal_description` (branch melodic-devel, which BARN's
//! Singularityfile clones) with BARN's `JACKAL_LASER_MODEL=ust10` and
//! `JACKAL_LASER_OFFSET="-0.065 0 0.01"`, `jackal_control`, and
//! `the-barn-challenge`'s `run.py`. [`crate::profile`] builds the profile from
//! them.
//!
//! Frames: x ahead, y left, from `base_link`, midway between the axles.

/// Chassis mass (`jackal.urdf.xacro`, the `chassis_link` inertial; kg).
pub const CHASSIS_MASS: f64 = 16.523;
/// The chassis's centre of mass ahead of `base_link` (m).
pub const CHASSIS_COM_X: f64 = 0.012;
/// The chassis's yaw inertia about its centre of mass (kg m²).
pub const CHASSIS_IZZ: f64 = 0.4485;
/// One wheel's mass (kg) and yaw inertia (kg m²).
pub const WHEEL_MASS: f64 = 0.477;
/// One wheel's own inertia about the vertical (kg m²).
pub const WHEEL_IZZ: f64 = 0.0013;
/// Wheel radius and width (m).
pub const WHEEL_RADIUS: f64 = 0.098;
/// Wheel width (m).
pub const WHEEL_WIDTH: f64 = 0.040;
/// Front to rear axle (m).
pub const WHEELBASE: f64 = 0.262;
/// Left to right wheel centre (m).
pub const TRACK: f64 = 0.37559;
/// The wheels' Gazebo `mu1` and `mu2` (`jackal.gazebo`), along `fdir1` "1 0 0".
pub const WHEEL_MU: f64 = 0.5;
/// `jackal_control`'s `control.yaml`: `wheel_separation_multiplier`.
pub const WHEEL_SEPARATION_MULTIPLIER: f64 = 1.5;

/// The Hokuyo UST-10's mass (`accessories/hokuyo_ust10.urdf.xacro`; kg).
pub const LASER_MASS: f64 = 1.1;
/// Its own yaw inertia: the macro's box, 0.0833333 x 1.1 x (0.105² + 0.102²).
pub const LASER_IZZ: f64 = 0.0833333 * 1.1 * (0.105 * 0.105 + 0.102 * 0.102);
/// Where the laser sits ahead of `base_link`: `front_mount` (0.12 ahead of
/// `mid_mount`, which is over `base_link`) plus BARN's offset's -0.065 (m). Its
/// height (0.2414 m: the chassis top 0.184, the offset's 0.01 and the bracket's
/// 0.0474 to the focal point) does not matter in the plane.
pub const LASER_X: f64 = 0.12 - 0.065;
/// Samples per scan (`sample_size`).
pub const LASER_SAMPLES: usize = 720;
/// Field of view: `min_angle` -2.35619 to `max_angle` 2.35619 rad (degrees).
pub const LASER_FOV_DEG: f64 = 2.0 * 2.35619 * 180.0 / std::f64::consts::PI;
/// Scans per second (`update_rate`).
pub const LASER_RATE_HZ: f64 = 50.0;
/// Range limits (`min_range`, `max_range`; m).
pub const LASER_RANGE_MIN: f64 = 0.1;
/// See [`LASER_RANGE_MIN`].
pub const LASER_RANGE_MAX: f64 = 30.0;
/// The sensor's Gaussian noise (`<stddev>`; m).
pub const LASER_NOISE_SD: f64 = 0.001;

/// The outline that collides, the chassis with its wheels: along the heading
/// the wheels' rims (0.131 + 0.098 each way; the chassis box is 0.42), across it
/// their outer faces (0.18780 + 0.020 each way; the box is 0.31). BARN's
/// `collision_publisher.cpp` counts any link touching anything but the ground.
pub const OUTLINE_LENGTH: f64 = WHEELBASE + 2.0 * WHEEL_RADIUS;
/// See [`OUTLINE_LENGTH`].
pub const OUTLINE_WIDTH: f64 = TRACK + WHEEL_WIDTH;

/// The IMU (`jackal.gazebo`, `hector_gazebo_ros_imu`): `headingGaussianNoise`
/// (rad), `headingDrift`, `rateGaussianNoise` (rad/s), `rateDrift`.
pub const IMU_HEADING_NOISE: f64 = 0.005;
/// See [`IMU_HEADING_NOISE`].
pub const IMU_HEADING_DRIFT: f64 = 0.005;
/// See [`IMU_HEADING_NOISE`].
pub const IMU_RATE_NOISE: f64 = 0.005;
/// See [`IMU_HEADING_NOISE`].
pub const IMU_RATE_DRIFT: f64 = 0.005;

/// `run.py` starts a run's clock when the robot is this far from its start (m).
pub const CLOCK_START_DISTANCE: f64 = 0.1;

/// The whole mass: chassis, four wheels, the laser (kg).
pub fn mass() -> f64 {
    CHASSIS_MASS + 4.0 * WHEEL_MASS + LASER_MASS
}

/// The centre of mass ahead of `base_link` (m): the wheels sit symmetrically,
/// the chassis's and the laser's are ahead.
pub fn com_offset() -> f64 {
    (CHASSIS_MASS * CHASSIS_COM_X + LASER_MASS * LASER_X) / mass()
}

/// The yaw inertia about `base_link` (kg m²): the chassis's own, each wheel's
/// own plus its mass at (±wheelbase/2, ±track/2), the laser's own plus its mass
/// at [`LASER_X`] (the chassis's 0.012 m offset adds 0.002 and is left out, as
/// before the laser was counted).
pub fn yaw_inertia() -> f64 {
    let (a, b) = (0.5 * WHEELBASE, 0.5 * TRACK);
    CHASSIS_IZZ
        + 4.0 * (WHEEL_IZZ + WHEEL_MASS * (a * a + b * b))
        + LASER_IZZ
        + LASER_MASS * LASER_X * LASER_X
}
