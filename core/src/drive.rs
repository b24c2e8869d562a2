//! The robot's side of a run, on its own: what a planner does with what the
//! robot senses, one control period at a time, whoever simulates (or is) the
//! robot.
//!
//! [`crate::run`] splits a run in two at the control period: the world side
//! (the true pose, the LiDAR's rays, the wheels, collisions) and this side, a
//! [`Session`], which is handed an [`Observation`] (the clock, the pose and
//! velocity odometry gives, the scans that arrived) and answers an [`Answer`]
//! (a velocity, or hold, or arrived, or failed with the reason). The run loop
//! calls it in process; the service's control stream (`pathlab.v1.Drive`)
//! calls the same code for a robot it does not simulate, so a run replayed
//! through the stream from pathlab's own simulator is the same run.
//!
//! The session judges what the robot side can know: the goal by the pose it is
//! given (as the run loop always did), progress toward the goal (`stuck`), the
//! time limit counted in control periods of `sim.dt` from its first
//! observation, and a planner's own ends (no path, out of decisions, a stack's
//! goal tolerance). Where a simulator knows better (the true pose), the run
//! loop judges progress there ([`Session::step_judged`]); with exact odometry
//! the two are the same point.

use crate::geometry::{dist, Point};
use crate::param::ParamError;
use crate::planners::{self, Control, ControlContext, PlanContext, PlannerStats};
// The messages of a control period live below the session and the run loop
// (`exchange`); here under their old paths.
pub use crate::exchange::{Answer, Failure, Observation, Reply};
use crate::exchange::{Params, RunError};
use crate::seed::{run_rng, RunRng};
use crate::sim::lidar::{BeamTable, Layout, Scan};
use crate::sim::map::KnownMap;
use crate::sim::robot::Robot;
use crate::sim::SimConfig;
use crate::world::World;

/// The most beams a scan may have (as `sim.beams`).
pub const MAX_BEAMS: usize = 4096;

/// A scan as a robot reports it: the fields of ROS's `sensor_msgs/LaserScan`
/// that a planner reads, and where the sensor sits on the robot.
#[derive(Clone, Debug, PartialEq)]
pub struct LaserScan {
    /// The first beam's angle from the sensor's heading (rad).
    pub angle_min: f64,
    /// The angle from one beam to the next (rad, > 0: counter-clockwise).
    pub angle_increment: f64,
    /// Shorter returns are invalid (m).
    pub range_min: f64,
    /// Longer returns, and `+inf`, are no return (m).
    pub range_max: f64,
    /// One range a beam (m), as REP 117 has them: `+inf` (or above
    /// `range_max`) no return, the beam clearing the map to `range_max`;
    /// `-inf` an object too close to measure and NaN an erroneous beam, from
    /// which the map learns nothing (as costmap_2d's obstacle layer: an
    /// object within `range_min` of the sensor is inside or at the robot's
    /// outline, where marking it would wall the robot in); a finite range
    /// below `range_min` (the LDS-01's 0) invalid too. A negative finite
    /// range is refused.
    pub ranges: Vec<f64>,
    /// The sensor on the robot: x forward, y left (m), yaw (rad).
    pub sensor: [f64; 3],
    /// The robot's odometry pose `[x, y, θ]` when the scan was taken (`None`:
    /// the observation's pose).
    pub taken_at: Option<[f64; 3]>,
}

impl LaserScan {
    /// A simulated scan as a robot with `cfg`'s LiDAR reports it, taken with
    /// the robot believed at `taken_at` (what a simulator sends over the
    /// control stream). [`LaserScan::to_scan`] gives `scan` back to the bit
    /// when it was taken where the robot believed it was (no odometry noise).
    pub fn of(scan: &Scan, cfg: &SimConfig, taken_at: &Robot) -> LaserScan {
        let layout = Layout::of(cfg);
        LaserScan {
            angle_min: layout.first_angle,
            angle_increment: layout.step,
            range_min: cfg.range_min,
            range_max: cfg.range_max,
            ranges: scan
                .ranges
                .iter()
                .map(|r| r.unwrap_or(f64::INFINITY))
                .collect(),
            sensor: [cfg.lidar_offset, 0.0, 0.0],
            taken_at: Some([taken_at.x, taken_at.y, taken_at.theta]),
        }
    }

    /// The scan in the odometry frame, for a robot now at `now`; `field`
    /// names the scan in errors (`scans[2]`). The beams go all around when
    /// `n` of them at `angle_increment` make a full turn.
    pub fn to_scan(
        &self,
        beams: &mut BeamTable,
        now: &Robot,
        field: &str,
    ) -> Result<Scan, ObservationError> {
        let bad =
            |name: &str, reason: String| ObservationError::new(format!("{field}.{name}"), reason);
        let n = self.ranges.len();
        if n == 0 || n > MAX_BEAMS {
            return Err(bad(
                "ranges",
                format!("needs 1 to {MAX_BEAMS} beams (got {n})"),
            ));
        }
        if !(self.angle_min.is_finite() && self.angle_min.abs() <= 2.0 * std::f64::consts::TAU) {
            return Err(bad(
                "angle_min",
                format!("must be finite and within ±4π (got {})", self.angle_min),
            ));
        }
        let turn = std::f64::consts::TAU;
        if !(self.angle_increment > 0.0 && self.angle_increment.is_finite()) {
            return Err(bad(
                "angle_increment",
                format!("must be above 0 and finite (got {})", self.angle_increment),
            ));
        }
        if (n - 1) as f64 * self.angle_increment > turn * (1.0 + 1e-9) {
            return Err(bad(
                "angle_increment",
                format!(
                    "{n} beams {} rad apart span more than a full turn",
                    self.angle_increment
                ),
            ));
        }
        if !(self.range_min >= 0.0 && self.range_min.is_finite()) {
            return Err(bad(
                "range_min",
                format!("must be at least 0 and finite (got {})", self.range_min),
            ));
        }
        if !(self.range_max > self.range_min && self.range_max.is_finite()) {
            return Err(bad(
                "range_max",
                format!(
                    "must be finite and above range_min {} (got {})",
                    self.range_min, self.range_max
                ),
            ));
        }
        for (name, v) in [
            ("sensor.x", self.sensor[0]),
            ("sensor.y", self.sensor[1]),
            ("sensor.yaw", self.sensor[2]),
        ] {
            if !(v.is_finite() && v.abs() <= 100.0) {
                return Err(bad(
                    name,
                    format!("must be finite and within 100 (got {v})"),
                ));
            }
        }
        let [x, y, theta] = match self.taken_at {
            Some(at) => {
                for (name, v) in [
                    ("taken_at.x", at[0]),
                    ("taken_at.y", at[1]),
                    ("taken_at.theta", at[2]),
                ] {
                    if !(v.is_finite() && v.abs() <= crate::sim::MAX_QUANTITY) {
                        return Err(bad(
                            name,
                            format!(
                                "must be finite and within {} (got {v})",
                                crate::sim::MAX_QUANTITY
                            ),
                        ));
                    }
                }
                at
            }
            None => [now.x, now.y, now.theta],
        };
        if let Some((i, r)) = self
            .ranges
            .iter()
            .enumerate()
            .find(|(_, r)| r.is_finite() && **r < 0.0)
        {
            return Err(bad(
                &format!("ranges[{i}]"),
                format!(
                    "is {r}: a range is at least 0 (REP 117: -inf for an object too close \
                     to measure, NaN for an erroneous beam, +inf for no return)"
                ),
            ));
        }
        let [sx, sy, yaw] = self.sensor;
        let (s, c) = theta.sin_cos();
        let origin = [x + (sx * c - sy * s), y + (sx * s + sy * c)];
        let heading = theta + yaw;
        let ranges = self
            .ranges
            .iter()
            .map(|&r| {
                if r > self.range_max {
                    None
                } else if r >= self.range_min {
                    Some(r)
                } else {
                    // Below range_min, -inf (too close) or NaN (erroneous):
                    // invalid, as the LDS-01's 0.
                    Some(0.0)
                }
            })
            .collect();
        Ok(Scan {
            origin,
            heading,
            full_circle: n as f64 * self.angle_increment >= turn * (1.0 - 1e-6),
            directions: beams.directions(self.angle_min, self.angle_increment, n, heading),
            ranges,
        })
    }
}

/// An observation the session cannot use; the message names the field.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("{field}: {reason}")]
pub struct ObservationError {
    /// The field's path (`t`, `pose.x`, `scans[0].ranges`...).
    pub field: String,
    /// What is wrong with it.
    pub reason: String,
}

impl ObservationError {
    fn new(field: impl Into<String>, reason: impl Into<String>) -> ObservationError {
        ObservationError {
            field: field.into(),
            reason: reason.into(),
        }
    }
}

/// The planner and what it keeps: its map, its waypoint, its random stream
/// and its counters. [`Session`] adds the referee.
struct Driver {
    planner: Box<dyn planners::Planner>,
    steers: bool,
    rng: RunRng,
    map: KnownMap,
    sim: SimConfig,
    goal: Point,
    stats: PlannerStats,
    waypoint: Option<Point>,
}

impl Driver {
    /// A scan arrived; `robot` is the belief now.
    fn sense(&mut self, scan: &Scan, robot: &Robot, t: f64) {
        let here = robot.position();
        if let Some(controller) = self.planner.controller() {
            controller.observe(scan, robot, t);
        } else if self.map.integrate(scan) {
            if let Some(wp) = self.waypoint {
                if !self.map.segment_clear(here, wp)
                    || self.planner.plan_invalidated(&self.map, here)
                {
                    self.waypoint = None;
                    self.stats.replans += 1;
                }
            }
        }
    }

    fn decide(&mut self, robot: &Robot, t: f64) -> Answer {
        if self.steers {
            let controller = self.planner.controller().expect("a steering planner");
            let mut ctx = ControlContext {
                robot: *robot,
                goal: self.goal,
                t,
                sim: &self.sim,
                stats: &mut self.stats,
                rng: &mut self.rng,
            };
            let reply = match controller.control(&mut ctx) {
                Control::Velocity(v, w) => Reply::Drive(v, w),
                Control::Hold => Reply::Hold,
                Control::Abort => Reply::Failed(Failure::NoPath),
                Control::Arrived => Reply::Arrived,
            };
            return Answer {
                recovering: controller.recovering(),
                ..Answer::of(reply)
            };
        }
        let here = robot.position();
        let mut new_waypoint = false;
        if self.waypoint.is_none() {
            if self.stats.decisions >= self.sim.max_decisions {
                return Answer::of(Reply::Failed(Failure::Stuck));
            }
            let mut ctx = PlanContext {
                robot: *robot,
                goal: self.goal,
                map: &self.map,
                sim: &self.sim,
                rng: &mut self.rng,
                stats: &mut self.stats,
            };
            match self.planner.decide(&mut ctx) {
                planners::Decision::Waypoint(p) => {
                    self.waypoint = Some(p);
                    new_waypoint = true;
                }
                planners::Decision::NoPath => return Answer::of(Reply::Failed(Failure::NoPath)),
            }
        }
        let wp = self.waypoint.expect("set above");
        let reply = if dist(here, wp) <= self.sim.waypoint_tolerance {
            self.waypoint = None;
            Reply::Again
        } else {
            let (v, w) = robot.command_toward(wp, &self.sim);
            Reply::Drive(v, w)
        };
        Answer {
            reply,
            new_waypoint,
            waypoint: Some(wp),
            recovering: false,
        }
    }
}

/// Progress toward the goal: the run is stuck after `stuck_time` without
/// getting 0.05 m closer than ever before.
#[derive(Clone, Copy, Debug)]
struct Progress {
    best: f64,
    since: f64,
}

impl Progress {
    fn stuck(&mut self, at: Point, goal: Point, t: f64, stuck_time: f64) -> bool {
        let d = dist(at, goal);
        if d < self.best - 0.05 {
            self.best = d;
            self.since = t;
            false
        } else {
            t - self.since > stuck_time
        }
    }
}

/// The rules a run ends by, whoever plans: at the goal (by the pose the robot
/// side knows, within `sim.arrival()`), out of time (`sim.time_limit` in
/// control periods from when the clock started), or stuck (no progress for
/// `sim.stuck_time`, judged where the robot truly is). A [`Session`] keeps one
/// for pathlab's planners; a planner pathlab does not run is held to the same
/// one ([`crate::run::Held`]).
#[derive(Clone, Debug)]
pub struct Referee {
    goal: Point,
    arrival: f64,
    dt: f64,
    stuck_time: f64,
    clock_start_distance: f64,
    max_steps: u64,
    /// The first observation's clock, and progress (both from the first
    /// observation on).
    start: Option<(f64, Progress)>,
    /// Where the robot truly was at the first observation, and when its
    /// clock started (`sim.clock_start_distance` from there; BARN's).
    origin: Option<Point>,
    clock: Option<f64>,
}

impl Referee {
    /// The referee of a drive toward `goal` by `sim`'s rules.
    pub fn new(goal: Point, sim: &SimConfig) -> Referee {
        Referee {
            goal,
            arrival: sim.arrival(),
            dt: sim.dt,
            stuck_time: sim.stuck_time,
            clock_start_distance: sim.clock_start_distance,
            max_steps: (sim.time_limit / sim.dt).ceil() as u64,
            start: None,
            origin: None,
            clock: None,
        }
    }

    /// The end at an observation at time `t` of a robot that believes it is
    /// at `believed` and truly is at `truth`, or `None` to go on.
    pub fn judge(&mut self, t: f64, believed: Point, truth: Point) -> Option<Reply> {
        let goal = self.goal;
        let (t0, progress) = self.start.get_or_insert_with(|| {
            (
                t,
                Progress {
                    best: dist(truth, goal),
                    since: 0.0,
                },
            )
        });
        let t0 = *t0;
        let origin = *self.origin.get_or_insert(truth);
        if self.clock.is_none() && dist(truth, origin) >= self.clock_start_distance {
            self.clock = Some(t);
        }
        // The time limit counts from the clock's start (from the first
        // observation until the robot has moved).
        let clock = self.clock.unwrap_or(t0);
        if dist(believed, goal) <= self.arrival {
            Some(Reply::Arrived)
        } else if ((t - clock) / self.dt).round() >= self.max_steps as f64 {
            Some(Reply::Failed(Failure::Timeout))
        } else if progress.stuck(truth, goal, t - t0, self.stuck_time) {
            Some(Reply::Failed(Failure::Stuck))
        } else {
            None
        }
    }
}

/// One robot's drive toward one goal: the planner, its map and the referee.
pub struct Session {
    driver: Driver,
    referee: Referee,
    last_t: Option<f64>,
    /// The velocity last commanded (held on hold and again).
    commanded: (f64, f64),
    beams: BeamTable,
    ended: bool,
}

impl Session {
    /// A session for `planner` in `world` (its bounds are the map's extent;
    /// only the oracle reads its obstacles) toward `world.goal`, drawing the
    /// planner's random numbers from the run identity (`seed`, `world.name`,
    /// `stream`, `run_index`).
    pub fn new(
        world: &World,
        planner: &str,
        stream: &str,
        seed: u64,
        run_index: u32,
        params: &Params,
    ) -> Result<Session, RunError> {
        params.validate()?;
        params.sim.check_map_size(&world.bounds)?;
        let sim = params.sim.clone();
        let mut planner = planners::create(planner, world, &params.planner)?;
        let steers = planner.controller().is_some();
        Ok(Session {
            driver: Driver {
                planner,
                steers,
                rng: run_rng(seed, &world.name, stream, run_index),
                map: KnownMap::new(&world.bounds, &sim),
                goal: world.goal,
                stats: PlannerStats::default(),
                waypoint: None,
                sim: sim.clone(),
            },
            referee: Referee::new(world.goal, &sim),
            last_t: None,
            commanded: (0.0, 0.0),
            beams: BeamTable::default(),
            ended: false,
        })
    }

    /// Whether the planner steers itself (a stack: a velocity every period)
    /// rather than choosing turning points for the controller.
    pub fn steers(&self) -> bool {
        self.driver.steers
    }

    /// The planner's counters so far.
    pub fn stats(&self) -> PlannerStats {
        self.driver.stats
    }

    /// The session's simulation settings (the robot's figures).
    pub fn sim(&self) -> &SimConfig {
        &self.driver.sim
    }

    /// Whether an answer has ended the session.
    pub fn ended(&self) -> bool {
        self.ended
    }

    /// A reported scan in the odometry frame, for a robot now at `now`
    /// (see [`LaserScan::to_scan`]; the session keeps the beams of the last
    /// scan shape).
    pub fn scan_of(
        &mut self,
        laser: &LaserScan,
        now: &Robot,
        field: &str,
    ) -> Result<Scan, ObservationError> {
        laser.to_scan(&mut self.beams, now, field)
    }

    /// One observation, progress judged at the pose it gives.
    pub fn step(&mut self, obs: &Observation) -> Result<Answer, ObservationError> {
        self.step_judged(obs, obs.robot.position())
    }

    /// One observation, progress judged at `truth` (a simulator's true
    /// position: what [`crate::run`] passes).
    pub fn step_judged(
        &mut self,
        obs: &Observation,
        truth: Point,
    ) -> Result<Answer, ObservationError> {
        self.check(obs)?;
        self.last_t = Some(obs.t);
        for scan in &obs.scans {
            self.driver.sense(scan, &obs.robot, obs.t);
        }
        // (The referee reads only the poses and the clock, not the scans.)
        let answer = match self.referee.judge(obs.t, obs.robot.position(), truth) {
            Some(end) => Answer::of(end),
            None => {
                let answer = self.driver.decide(&obs.robot, obs.t);
                within_limits(answer, &self.driver.sim, &mut self.commanded)
            }
        };
        self.ended = answer.ends();
        Ok(answer)
    }

    fn check(&self, obs: &Observation) -> Result<(), ObservationError> {
        if self.ended {
            return Err(ObservationError::new(
                "observation",
                "the session has ended; open a new one",
            ));
        }
        if !obs.t.is_finite() {
            return Err(ObservationError::new(
                "t",
                format!("must be finite (got {})", obs.t),
            ));
        }
        if let Some(last) = self.last_t {
            if obs.t < last {
                return Err(ObservationError::new(
                    "t",
                    format!("went back: {} after {last}", obs.t),
                ));
            }
        }
        let r = &obs.robot;
        for (field, v) in [
            ("pose.x", r.x),
            ("pose.y", r.y),
            ("pose.theta", r.theta),
            ("velocity.linear", r.v),
            ("velocity.angular", r.w),
        ] {
            if !(v.is_finite() && v.abs() <= crate::sim::MAX_QUANTITY) {
                return Err(ObservationError::new(
                    field,
                    format!(
                        "must be finite and within {} (got {v})",
                        crate::sim::MAX_QUANTITY
                    ),
                ));
            }
        }
        Ok(())
    }
}

/// `answer` with its velocity within the robot's limits, for a robot that
/// would otherwise have to clamp what it is told: its speed and turn rate,
/// and one period's acceleration from the velocity commanded before (`last`,
/// updated; a ramp, since a robot follows its commands in order whatever
/// their latency). A velocity within them is left as it is, to the bit; the
/// ramp's value is the one the simulator's own clamp reaches, so no stored
/// record moves (records_unchanged holds all 730; with half the acceleration
/// 663 of them change). The stacks also plan within the robot's limits
/// ([`crate::planners::dwa::config_for`]).
pub fn within_limits(mut answer: Answer, sim: &SimConfig, last: &mut (f64, f64)) -> Answer {
    if let Reply::Drive(v, w) = answer.reply {
        let ramp = |x: f64, from: f64, step: f64| {
            if x - from > step {
                from + step
            } else if x - from < -step {
                from - step
            } else {
                x
            }
        };
        // (The limits are validated above 0, so clamp cannot panic.)
        let (v_max, w_max) = (sim.max_speed, sim.max_turn_rate);
        let v = ramp(v, last.0, sim.max_accel * sim.dt).clamp(-v_max, v_max);
        let w = ramp(w, last.1, sim.max_turn_accel * sim.dt).clamp(-w_max, w_max);
        *last = (v, w);
        answer.reply = Reply::Drive(v, w);
    }
    answer
}

/// Builds a session's world from what a client gives: the region its map
/// covers and the goal (no obstacles; only the oracle would read them).
pub fn open_world(
    name: &str,
    bounds: crate::world::Bounds,
    goal: Point,
) -> Result<World, ParamError> {
    let ok = |p: Point| p.iter().all(|v| v.is_finite() && v.abs() <= 1e6);
    if !(ok(bounds.min) && ok(bounds.max)) {
        return Err(ParamError::invalid(
            "bounds: every coordinate must be finite and within 1e6 m",
        ));
    }
    if !(bounds.min[0] < bounds.max[0] && bounds.min[1] < bounds.max[1]) {
        return Err(ParamError::invalid(format!(
            "bounds: min {:?} must be below max {:?} on both axes",
            bounds.min, bounds.max
        )));
    }
    if !ok(goal) {
        return Err(ParamError::invalid("goal: must be finite and within 1e6 m"));
    }
    if !bounds.contains(goal, 0.0) {
        return Err(ParamError::invalid(format!(
            "goal {goal:?} is outside the bounds {:?}..{:?}",
            bounds.min, bounds.max
        )));
    }
    Ok(World {
        name: name.to_string(),
        bounds,
        start: goal,
        goal,
        obstacles: vec![],
        walls: vec![],
        reference_path: vec![],
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::profile::RobotProfile;
    use crate::seed::world_rng;
    use crate::sim::lidar::Lidar;
    use crate::world::builtin;

    /// A scan sent as a LaserScan comes back the same to the bit, with its
    /// no-returns and its too-close beams; ROS's other ways of saying them
    /// (a range past range_max, NaN, -inf) read the same.
    #[test]
    fn a_laser_scan_gives_the_scan_back() {
        let world = builtin("hard").unwrap();
        let mut rng = world_rng(1, "hard", 0);
        for (profile, offset) in [(RobotProfile::Burger, 0.0), (RobotProfile::Jackal, 0.2)] {
            let mut sim = profile.sim();
            sim.lidar_offset = offset;
            // Short, so that some beams have no return.
            sim.range_max = 1.5;
            let robot = Robot::at([1.2, 0.7], 0.4);
            let origin = [
                robot.x + offset * robot.theta.cos(),
                robot.y + offset * robot.theta.sin(),
            ];
            let scan = Lidar::new(&world, &sim).scan(origin, robot.theta, &mut rng);
            assert!(scan.ranges.iter().any(Option::is_none), "{profile:?}");
            assert!(scan.ranges.iter().any(Option::is_some), "{profile:?}");
            let laser = LaserScan::of(&scan, &sim, &robot);
            let mut beams = BeamTable::default();
            let back = laser.to_scan(&mut beams, &robot, "scans[0]").unwrap();
            assert_eq!(back, scan, "{profile:?}");
            // Twice through the table's cache: the same.
            assert_eq!(laser.to_scan(&mut beams, &robot, "s").unwrap(), scan);
        }
        let laser = LaserScan {
            angle_min: 0.0,
            angle_increment: std::f64::consts::TAU / 4.0,
            range_min: 0.1,
            range_max: 3.0,
            ranges: vec![f64::INFINITY, f64::NAN, f64::NEG_INFINITY, 0.05],
            sensor: [0.0; 3],
            taken_at: None,
        };
        let scan = laser
            .to_scan(&mut BeamTable::default(), &Robot::at([0.0, 0.0], 0.0), "s")
            .unwrap();
        assert_eq!(scan.ranges, vec![None, Some(0.0), Some(0.0), Some(0.0)]);
        assert!(scan.full_circle);
    }

    /// What a robot side cannot use is refused by name, and the session
    /// goes on as before the refused observation.
    #[test]
    fn malformed_observations_are_refused_by_field() {
        let world = open_world(
            "open",
            crate::world::Bounds {
                min: [0.0, 0.0],
                max: [10.0, 10.0],
            },
            [8.0, 8.0],
        )
        .unwrap();
        let mut session = Session::new(&world, "astar", "astar", 1, 0, &Params::default()).unwrap();
        let at = Robot::at([1.0, 1.0], 0.0);
        let obs = |t: f64, robot: Robot| Observation {
            t,
            robot,
            scans: vec![],
        };
        let first = session.step(&obs(0.0, at)).unwrap();
        assert!(matches!(first.reply, Reply::Drive(..)), "{first:?}");
        let field = |r: Result<Answer, ObservationError>| r.unwrap_err().field;
        let mut nan = at;
        nan.y = f64::NAN;
        assert_eq!(field(session.step(&obs(0.05, nan))), "pose.y");
        assert_eq!(field(session.step(&obs(-1.0, at))), "t");
        assert_eq!(field(session.step(&obs(f64::INFINITY, at))), "t");
        let good = LaserScan {
            angle_min: -1.0,
            angle_increment: 0.01,
            range_min: 0.1,
            range_max: 3.0,
            ranges: vec![1.0; 201],
            sensor: [0.1, 0.0, 0.0],
            taken_at: None,
        };
        let refused = |session: &mut Session, f: &dyn Fn(&mut LaserScan)| {
            let mut l = good.clone();
            f(&mut l);
            session.scan_of(&l, &at, "scans[3]").unwrap_err().field
        };
        assert!(session.scan_of(&good, &at, "scans[0]").is_ok());
        assert_eq!(
            refused(&mut session, &|l| l.ranges.clear()),
            "scans[3].ranges"
        );
        assert_eq!(
            refused(&mut session, &|l| l.angle_increment = 0.0),
            "scans[3].angle_increment"
        );
        assert_eq!(
            refused(&mut session, &|l| l.angle_increment = 0.1),
            "scans[3].angle_increment"
        );
        assert_eq!(
            refused(&mut session, &|l| l.angle_min = f64::NAN),
            "scans[3].angle_min"
        );
        assert_eq!(
            refused(&mut session, &|l| l.range_max = 0.05),
            "scans[3].range_max"
        );
        assert_eq!(
            refused(&mut session, &|l| l.range_min = -1.0),
            "scans[3].range_min"
        );
        assert_eq!(
            refused(&mut session, &|l| l.ranges[7] = -0.5),
            "scans[3].ranges[7]"
        );
        assert_eq!(
            refused(&mut session, &|l| l.sensor[2] = f64::INFINITY),
            "scans[3].sensor.yaw"
        );
        assert_eq!(
            refused(&mut session, &|l| l.taken_at = Some([0.0, f64::NAN, 0.0])),
            "scans[3].taken_at.y"
        );
        // The refused ones changed nothing: the next good observation drives on.
        let next = session.step(&obs(0.05, at)).unwrap();
        assert!(matches!(next.reply, Reply::Drive(..)), "{next:?}");
    }

    /// Every command within the robot's limits: from rest a waypoint
    /// planner's first command (full speed toward its turning point) comes
    /// up by the robot's acceleration a period, never above its speed and
    /// turn rate, and a command within them is passed as it is.
    #[test]
    fn commands_keep_to_the_robots_limits() {
        let world = open_world(
            "open",
            crate::world::Bounds {
                min: [0.0, 0.0],
                max: [10.0, 10.0],
            },
            [8.0, 1.0],
        )
        .unwrap();
        let params = Params::default();
        let sim = &params.sim;
        let mut session = Session::new(&world, "astar", "astar", 1, 0, &params).unwrap();
        let mut last = (0.0, 0.0);
        let mut robot = Robot::at([1.0, 1.0], 0.0);
        let mut ramped = 0;
        for k in 0..200 {
            let obs = Observation {
                t: k as f64 * sim.dt,
                robot,
                scans: vec![],
            };
            let answer = session.step(&obs).unwrap();
            let Reply::Drive(v, w) = answer.reply else {
                break;
            };
            let (want_v, want_w) = robot.command_toward(answer.waypoint.unwrap(), sim);
            assert!(v.abs() <= sim.max_speed && w.abs() <= sim.max_turn_rate);
            assert!(
                (v - last.0).abs() <= sim.max_accel * sim.dt + 1e-12,
                "{k}: {v} after {}",
                last.0
            );
            assert!(
                (w - last.1).abs() <= sim.max_turn_accel * sim.dt + 1e-12,
                "{k}"
            );
            if (v, w) != (want_v, want_w) {
                ramped += 1;
            }
            last = (v, w);
            robot.step(v, w, sim);
        }
        assert!(ramped > 0, "no command was beyond the robot's acceleration");
        assert!(last.0 > 0.2, "the robot got up to speed: {last:?}");
    }

    /// The session's own ends: arrived by the pose it is given, the time
    /// limit counted from its first observation, and no more observations
    /// after an end.
    #[test]
    fn a_session_ends_by_its_own_referee() {
        let bounds = crate::world::Bounds {
            min: [0.0, 0.0],
            max: [10.0, 10.0],
        };
        let world = open_world("open", bounds, [8.0, 8.0]).unwrap();
        let mut params = Params::default();
        params.sim.time_limit = 1.0;
        let mut session = Session::new(&world, "astar", "astar", 1, 0, &params).unwrap();
        let obs = |t: f64, p: Point| Observation {
            t,
            robot: Robot::at(p, 0.0),
            scans: vec![],
        };
        // The clock starts at the first observation, whatever its value.
        let mut t = 100.0;
        let mut x = 1.0;
        let mut last = None;
        for _ in 0..40 {
            let a = session.step(&obs(t, [x, 1.0])).unwrap();
            t += params.sim.dt;
            x += 0.05;
            if a.ends() {
                last = Some(a.reply);
                break;
            }
        }
        assert_eq!(last, Some(Reply::Failed(Failure::Timeout)));
        assert!((t - 100.0 - params.sim.dt - 1.0).abs() < 1e-9, "{t}");
        assert_eq!(
            session.step(&obs(t, [x, 1.0])).unwrap_err().field,
            "observation"
        );
        let mut session = Session::new(&world, "astar", "astar", 1, 0, &params).unwrap();
        assert_eq!(
            session.step(&obs(0.0, [7.95, 8.0])).unwrap().reply,
            Reply::Arrived
        );
        assert!(open_world("bad", bounds, [11.0, 1.0]).is_err());
        let flat = crate::world::Bounds {
            min: [0.0, 0.0],
            max: [10.0, 0.0],
        };
        assert!(open_world("bad", flat, [1.0, 0.0]).is_err());
    }
}
