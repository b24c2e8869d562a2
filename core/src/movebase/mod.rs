//! BARN's baseline navigation stack (docs/movebase.md): ROS 1 move_base with NavFn as
//! the global planner, base_local_planner's TrajectoryPlanner in DWA mode as
//! the local one, and costmap_2d's obstacle and inflation layers under both,
//! written from the packages' documented behaviour.
//!
//! * [`costmap`]: the global (fixed, 40 x 40 m) and local (rolling 10 x 10 m)
//!   costmaps, built from the scan.
//! * [`navfn`]: the global planner.
//! * [`trajectory`]: the local planner.
//! * this file: [`MoveBaseConfig`] (every setting, docs/movebase.md's figures as
//!   defaults) and [`MoveBase`], move_base's state machine run at the control
//!   rate: costmap updates at their rates, the planner at `planner_frequency`,
//!   the controller in CONTROLLING, and in CLEARING the recovery behaviours
//!   in order (conservative reset, rotation, aggressive reset, rotation), then
//!   the goal aborted.
//!
//! In ROS these run on threads of their own; here they run in a fixed order
//! each step (costmaps, planner, controller), each reading what the one before
//! wrote in the same step. The latencies this hides are the simulator's to
//! model (`sim.command_latency`, `sim.scan_latency`).

pub mod costmap;
pub mod mppi;
pub mod navfn;
pub mod trajectory;

use crate::geometry::Point;
use crate::sim::lidar::Scan;
use crate::sim::robot::{wrap_angle, Robot};
use costmap::{Costmap, CostmapConfig};
use navfn::NavFn;
use std::f64::consts::PI;
use trajectory::{footprint_cost, TrajectoryConfig, TrajectoryPlanner};

/// Every setting of the stack; the defaults are BARN's (docs/movebase.md).
#[derive(Clone, Debug, PartialEq)]
pub struct MoveBaseConfig {
    /// The robot's footprint (corners in its frame, m), before padding.
    pub footprint: Vec<Point>,
    /// Padding added around the footprint on every side (m).
    pub footprint_padding: f64,
    /// Costmap cell size (m).
    pub resolution: f64,
    /// Returns nearer than this mark obstacles (m).
    pub obstacle_range: f64,
    /// Beams clear cells up to this distance (m).
    pub raytrace_range: f64,
    /// Inflation radius (m).
    pub inflation_radius: f64,
    /// The inflation layer's cost decay (1/m).
    pub cost_scaling_factor: f64,
    /// Side of the global costmap, centred on the start (m).
    pub global_size: f64,
    /// Updates of the global costmap per second.
    pub global_update_frequency: f64,
    /// Side of the local costmap's rolling window (m).
    pub local_size: f64,
    /// Updates of the local costmap per second.
    pub local_update_frequency: f64,
    /// Global plans per second.
    pub planner_frequency: f64,
    /// Time without a plan before recovery (s).
    pub planner_patience: f64,
    /// Whether NavFn plans through unknown cells.
    pub allow_unknown: bool,
    /// Controller steps per second.
    pub controller_frequency: f64,
    /// Time without a legal velocity before recovery (s).
    pub controller_patience: f64,
    /// Whether the recovery behaviours run.
    pub recovery_behavior_enabled: bool,
    /// Whether the rotations are among them.
    pub clearing_rotation_allowed: bool,
    /// The conservative reset's square (m).
    pub conservative_reset_dist: f64,
    /// The rotation recovery's turn rates and acceleration (rad/s, rad/s²),
    /// read from the local planner's settings.
    pub rotate_max_vel: f64,
    /// Slowest turn of the rotation recovery (rad/s).
    pub rotate_min_vel: f64,
    /// Angular acceleration of the rotation recovery (rad/s²).
    pub rotate_acc_lim: f64,
    /// Heading step of the rotation recovery's collision check (rad).
    pub rotate_sim_granularity: f64,
    /// The local planner.
    pub trajectory: TrajectoryConfig,
}

impl Default for MoveBaseConfig {
    fn default() -> Self {
        MoveBaseConfig {
            footprint: vec![
                [-0.21, -0.165],
                [-0.21, 0.165],
                [0.21, 0.165],
                [0.21, -0.165],
            ],
            footprint_padding: 0.1,
            resolution: 0.05,
            obstacle_range: 2.5,
            raytrace_range: 3.0,
            inflation_radius: 0.30,
            cost_scaling_factor: 10.0,
            global_size: 40.0,
            global_update_frequency: 10.0,
            local_size: 10.0,
            local_update_frequency: 20.0,
            planner_frequency: 20.0,
            planner_patience: 5.0,
            allow_unknown: true,
            controller_frequency: 20.0,
            controller_patience: 15.0,
            recovery_behavior_enabled: true,
            clearing_rotation_allowed: true,
            conservative_reset_dist: 3.0,
            rotate_max_vel: 1.57,
            rotate_min_vel: 0.314,
            rotate_acc_lim: 20.0,
            rotate_sim_granularity: 0.017,
            trajectory: TrajectoryConfig::default(),
        }
    }
}

impl MoveBaseConfig {
    /// The footprint grown by the padding (costmap_2d's `padFootprint`).
    pub fn padded_footprint(&self) -> Vec<Point> {
        let p = self.footprint_padding;
        self.footprint
            .iter()
            .map(|c| [c[0] + p * c[0].signum(), c[1] + p * c[1].signum()])
            .collect()
    }

    /// The padded footprint's inscribed radius: its centre's distance to the
    /// nearest edge.
    pub fn inscribed_radius(&self) -> f64 {
        let fp = self.padded_footprint();
        (0..fp.len())
            .map(|i| {
                crate::geometry::point_segment_distance([0.0, 0.0], fp[i], fp[(i + 1) % fp.len()])
            })
            .fold(f64::INFINITY, f64::min)
    }

    /// The padded footprint's circumscribed radius.
    pub fn circumscribed_radius(&self) -> f64 {
        self.padded_footprint()
            .iter()
            .map(|c| c[0].hypot(c[1]))
            .fold(0.0, f64::max)
    }

    fn costmap(&self, size: f64, rolling: bool) -> CostmapConfig {
        CostmapConfig {
            resolution: self.resolution,
            size,
            rolling,
            obstacle_range: self.obstacle_range,
            raytrace_range: self.raytrace_range,
            inflation_radius: self.inflation_radius,
            cost_scaling_factor: self.cost_scaling_factor,
            inscribed_radius: self.inscribed_radius(),
        }
    }
}

/// move_base's state.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum State {
    /// Waiting for a global plan.
    Planning,
    /// Following the plan with the local planner.
    Controlling,
    /// Running recovery behaviours.
    Clearing,
}

/// What sent move_base into recovery.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Trigger {
    Planning,
    Controlling,
}

/// A rotation recovery under way.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Rotation {
    start: f64,
    got_180: bool,
}

/// Counters of one run of the stack.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct StackStats {
    /// Global plans made.
    pub plans: u32,
    /// Global plans that failed.
    pub failed_plans: u32,
    /// Control steps with no legal trajectory.
    pub failed_controls: u32,
    /// Recovery behaviours run.
    pub recoveries: u32,
    /// Potential cells expanded by NavFn, over all plans.
    pub expansions: u64,
}

/// move_base driving one robot to one goal.
#[derive(Clone, Debug)]
pub struct MoveBase {
    cfg: MoveBaseConfig,
    footprint: Vec<Point>,
    global: Costmap,
    local: Costmap,
    navfn: NavFn,
    controller: Local,
    plan: Vec<Point>,
    new_plan: Option<Vec<Point>>,
    state: State,
    run_planner: bool,
    trigger: Trigger,
    recovery_index: usize,
    rotation: Option<Rotation>,
    last_valid_plan: f64,
    last_valid_control: f64,
    next_global: f64,
    next_local: f64,
    next_plan: f64,
    next_control: f64,
    scan: Option<Scan>,
    goal: Point,
    goal_yaw: Option<f64>,
    /// Counters.
    pub stats: StackStats,
}

/// The local planner inside the stack.
#[derive(Clone, Debug)]
pub enum Local {
    /// base_local_planner's TrajectoryPlanner with `dwa: true` (BARN's).
    Dwa(Box<TrajectoryPlanner>),
    /// Nav2's MPPI controller.
    Mppi(Box<mppi::Mppi>),
}

impl Local {
    fn goal_reached(&self) -> bool {
        match self {
            Local::Dwa(p) => p.goal_reached(),
            Local::Mppi(p) => p.goal_reached(),
        }
    }

    /// Trajectories simulated, over the run.
    pub fn rollouts(&self) -> u64 {
        match self {
            Local::Dwa(p) => p.rollouts,
            Local::Mppi(p) => p.rollouts,
        }
    }
}

/// move_base's answer for one control step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Command {
    /// Publish this velocity (m/s, rad/s).
    Velocity(f64, f64),
    /// Publish nothing.
    Nothing,
    /// The goal is aborted: every recovery ran and nothing helped.
    Aborted,
    /// The local planner reports the goal reached (within its tolerances).
    Reached,
}

impl MoveBase {
    /// The stack at the start of a run: empty costmaps (the global one centred
    /// on `start`, the odometry frame's origin), no plan, PLANNING.
    pub fn new(cfg: MoveBaseConfig, start: Point, goal: Point) -> MoveBase {
        let local = Local::Dwa(Box::new(TrajectoryPlanner::new(cfg.trajectory.clone())));
        MoveBase::with_local(cfg, start, goal, local)
    }

    /// [`MoveBase::new`] with another local planner in the DWA's place.
    pub fn with_local(
        cfg: MoveBaseConfig,
        start: Point,
        goal: Point,
        controller: Local,
    ) -> MoveBase {
        let global = Costmap::new(cfg.costmap(cfg.global_size, false), start);
        let local = Costmap::new(cfg.costmap(cfg.local_size, true), start);
        MoveBase {
            footprint: cfg.padded_footprint(),
            global,
            local,
            navfn: NavFn::new(),
            controller,
            plan: Vec::new(),
            new_plan: None,
            state: State::Planning,
            run_planner: true,
            trigger: Trigger::Planning,
            recovery_index: 0,
            rotation: None,
            last_valid_plan: 0.0,
            last_valid_control: 0.0,
            next_global: 0.0,
            next_local: 0.0,
            next_plan: 0.0,
            next_control: 0.0,
            scan: None,
            goal,
            goal_yaw: None,
            stats: StackStats::default(),
            cfg,
        }
    }

    /// The stack with a heading at the goal (by default any heading will do:
    /// pathlab's goals are points).
    pub fn with_goal_yaw(mut self, yaw: f64) -> MoveBase {
        self.goal_yaw = Some(yaw);
        self
    }

    /// The state now.
    pub fn state(&self) -> State {
        self.state
    }

    /// The global plan the controller follows.
    pub fn plan(&self) -> &[Point] {
        &self.plan
    }

    /// The global costmap.
    pub fn global_costmap(&self) -> &Costmap {
        &self.global
    }

    /// The local costmap.
    pub fn local_costmap(&self) -> &Costmap {
        &self.local
    }

    /// The latest scan (a sensor's newest message is what the layers read).
    pub fn observe(&mut self, scan: &Scan) {
        self.scan = Some(scan.clone());
    }

    /// One control step at time `t` with the robot at `robot` (pose and
    /// measured velocity). Call it at the simulation's rate; each part runs
    /// when its own period has come.
    pub fn step(&mut self, robot: &Robot, t: f64) -> Command {
        let pose = [robot.x, robot.y, robot.theta];
        const EPS: f64 = 1e-9;
        if let Some(scan) = &self.scan {
            if t + EPS >= self.next_local {
                self.local.update(scan, pose, &self.footprint);
                self.next_local += 1.0 / self.cfg.local_update_frequency;
            }
            if t + EPS >= self.next_global {
                self.global.update(scan, pose, &self.footprint);
                self.next_global += 1.0 / self.cfg.global_update_frequency;
            }
        }
        if self.run_planner && t + EPS >= self.next_plan {
            self.next_plan += 1.0 / self.cfg.planner_frequency;
            self.make_plan(pose, t);
        }
        if t + EPS < self.next_control {
            return Command::Nothing;
        }
        self.next_control += 1.0 / self.cfg.controller_frequency;
        self.execute_cycle(robot, pose, t)
    }

    fn make_plan(&mut self, pose: [f64; 3], t: f64) {
        let plan = self.navfn.plan(
            &self.global,
            [pose[0], pose[1]],
            self.goal,
            self.cfg.allow_unknown,
        );
        self.stats.expansions += self.navfn.expanded as u64;
        match plan {
            Some(plan) => {
                self.stats.plans += 1;
                self.last_valid_plan = t;
                self.new_plan = Some(plan);
                if self.state != State::Clearing {
                    self.state = State::Controlling;
                }
            }
            None => {
                self.stats.failed_plans += 1;
                if self.state == State::Planning
                    && t > self.last_valid_plan + self.cfg.planner_patience
                {
                    self.state = State::Clearing;
                    self.run_planner = false;
                    self.trigger = Trigger::Planning;
                }
            }
        }
    }

    fn execute_cycle(&mut self, robot: &Robot, pose: [f64; 3], t: f64) -> Command {
        if let Some(rotation) = self.rotation {
            return self.rotate(rotation, pose);
        }
        if let Some(plan) = self.new_plan.take() {
            self.plan = plan;
            if self.trigger == Trigger::Planning {
                self.recovery_index = 0;
            }
        }
        match self.state {
            State::Planning => {
                self.run_planner = true;
                Command::Nothing
            }
            State::Controlling => {
                if self.controller.goal_reached() {
                    return Command::Reached;
                }
                let vel = [robot.v, robot.w];
                let velocity = match &mut self.controller {
                    Local::Dwa(p) => p.compute_velocity(
                        &self.local,
                        &self.plan,
                        pose,
                        vel,
                        &self.footprint,
                        self.goal,
                        self.goal_yaw,
                    ),
                    Local::Mppi(p) => p.compute_velocity(
                        &self.local,
                        &self.plan,
                        pose,
                        vel,
                        self.goal,
                        self.goal_yaw,
                    ),
                };
                match velocity {
                    Some([v, w]) => {
                        self.last_valid_control = t;
                        if self.trigger == Trigger::Controlling {
                            self.recovery_index = 0;
                        }
                        Command::Velocity(v, w)
                    }
                    None => {
                        self.stats.failed_controls += 1;
                        if t > self.last_valid_control + self.cfg.controller_patience {
                            self.state = State::Clearing;
                            self.trigger = Trigger::Controlling;
                        } else {
                            self.last_valid_plan = t;
                            self.state = State::Planning;
                        }
                        Command::Velocity(0.0, 0.0)
                    }
                }
            }
            State::Clearing => self.recover(pose),
        }
    }

    /// Runs the next recovery behaviour, or aborts when none is left.
    fn recover(&mut self, pose: [f64; 3]) -> Command {
        let behaviours = if self.cfg.clearing_rotation_allowed {
            4
        } else {
            2
        };
        if !self.cfg.recovery_behavior_enabled || self.recovery_index >= behaviours {
            return Command::Aborted;
        }
        self.stats.recoveries += 1;
        let here = [pose[0], pose[1]];
        let step = if self.cfg.clearing_rotation_allowed {
            self.recovery_index
        } else {
            2 * self.recovery_index
        };
        self.recovery_index += 1;
        match step {
            0 => self.reset_costmaps(here, self.cfg.conservative_reset_dist),
            2 => self.reset_costmaps(here, 4.0 * self.cfg.circumscribed_radius()),
            _ => {
                let rotation = Rotation {
                    start: pose[2],
                    got_180: false,
                };
                self.rotation = Some(rotation);
                return self.rotate(rotation, pose);
            }
        }
        self.state = State::Planning;
        self.run_planner = true;
        Command::Velocity(0.0, 0.0)
    }

    fn reset_costmaps(&mut self, here: Point, distance: f64) {
        self.global.clear_outside(here, distance);
        self.local.clear_outside(here, distance);
    }

    /// One step of the rotation recovery: a full turn in place, stopped at
    /// once if the footprint would touch an obstacle anywhere on what is left.
    fn rotate(&mut self, mut rotation: Rotation, pose: [f64; 3]) -> Command {
        let angle = pose[2];
        let left = if !rotation.got_180 {
            let to_180 = wrap_angle(rotation.start + PI - angle).abs();
            if to_180 < self.cfg.trajectory.yaw_goal_tolerance {
                rotation.got_180 = true;
            }
            PI + to_180
        } else {
            wrap_angle(angle - rotation.start).abs()
        };
        if rotation.got_180 && left <= self.cfg.trajectory.yaw_goal_tolerance {
            return self.end_rotation();
        }
        let mut sim = 0.0;
        while sim < left {
            if footprint_cost(
                &self.local,
                [pose[0], pose[1], angle + sim],
                &self.footprint,
            )
            .is_none()
            {
                return self.end_rotation();
            }
            sim += self.cfg.rotate_sim_granularity;
        }
        self.rotation = Some(rotation);
        let vel = (2.0 * self.cfg.rotate_acc_lim * left)
            .sqrt()
            .max(self.cfg.rotate_min_vel)
            .min(self.cfg.rotate_max_vel);
        Command::Velocity(0.0, vel)
    }

    fn end_rotation(&mut self) -> Command {
        self.rotation = None;
        self.state = State::Planning;
        self.run_planner = true;
        Command::Velocity(0.0, 0.0)
    }

    /// Trajectories the local planner simulated.
    pub fn rollouts(&self) -> u64 {
        self.controller.rollouts()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::FRAC_PI_2;

    /// A scan of posts all around the robot at `radius`.
    fn ring(radius: f64) -> Scan {
        let beams = 720;
        let directions: Vec<Point> = (0..beams)
            .map(|k| {
                let a = f64::from(k) * std::f64::consts::TAU / f64::from(beams);
                [a.cos(), a.sin()]
            })
            .collect();
        Scan {
            origin: [0.0, 0.0],
            heading: 0.0,
            full_circle: true,
            ranges: vec![Some(radius); directions.len()],
            directions,
        }
    }

    /// In the open the stack plans, controls and drives toward the goal at
    /// DWA's top speed.
    #[test]
    fn in_the_open_it_drives_to_the_goal() {
        let mut stack = MoveBase::new(MoveBaseConfig::default(), [0.0, 0.0], [5.0, 0.0]);
        let empty = Scan {
            ranges: vec![None; 720],
            ..ring(1.0)
        };
        let mut robot = Robot::at([0.0, 0.0], 0.0);
        let sim = crate::sim::SimConfig::default();
        let mut fastest: f64 = 0.0;
        for k in 0..100 {
            stack.observe(&empty);
            if let Command::Velocity(v, w) = stack.step(&robot, f64::from(k) * 0.05) {
                fastest = fastest.max(v);
                let cfg = crate::sim::SimConfig {
                    max_speed: 2.0,
                    max_accel: 20.0,
                    max_turn_rate: 4.0,
                    max_turn_accel: 25.0,
                    ..sim.clone()
                };
                robot.step(v, w, &cfg);
            }
        }
        assert_eq!(stack.state(), State::Controlling);
        assert!((fastest - 0.5).abs() < 1e-9, "{fastest}");
        assert!(robot.x > 2.0 && robot.y.abs() < 0.2, "{robot:?}");
    }

    /// Drives `stack` in the open (no returns) with the Jackal's limits until
    /// it reports the goal reached; the robot at that moment and every
    /// command sent.
    fn drive_to_goal(mut stack: MoveBase) -> (Robot, Vec<[f64; 2]>) {
        let empty = Scan {
            ranges: vec![None; 720],
            ..ring(1.0)
        };
        let cfg = crate::sim::SimConfig {
            max_speed: 2.0,
            max_accel: 20.0,
            max_turn_rate: 4.0,
            max_turn_accel: 25.0,
            ..crate::sim::SimConfig::default()
        };
        let mut robot = Robot::at([0.0, 0.0], 0.0);
        let mut commands = Vec::new();
        for k in 0..1000 {
            stack.observe(&empty);
            match stack.step(&robot, f64::from(k) * 0.05) {
                Command::Velocity(v, w) => {
                    commands.push([v, w]);
                    robot.step(v, w, &cfg);
                }
                Command::Reached => return (robot, commands),
                other => panic!("at step {k}: {other:?}"),
            }
        }
        panic!("never reached: {robot:?}");
    }

    /// TrajectoryPlannerROS's goal check: with any heading allowed the stack
    /// stops as soon as it is within `xy_goal_tolerance` (0.25 m: it does
    /// not drive onto the point), its last command zero.
    #[test]
    fn it_stops_within_the_goal_tolerance() {
        let stack = MoveBase::new(MoveBaseConfig::default(), [0.0, 0.0], [3.0, 0.0]);
        let (robot, commands) = drive_to_goal(stack);
        let off = (robot.x - 3.0).hypot(robot.y);
        assert!(off <= 0.25 && off > 0.15, "stopped {off} m from the goal");
        assert_eq!(commands.last(), Some(&[0.0, 0.0]));
    }

    /// With a heading at the goal it brakes, then turns in place (never
    /// slower than `min_in_place_vel_theta`) until the heading is within
    /// `yaw_goal_tolerance`.
    #[test]
    fn at_the_goal_it_turns_to_the_goal_heading() {
        let stack = MoveBase::new(MoveBaseConfig::default(), [0.0, 0.0], [3.0, 0.0])
            .with_goal_yaw(FRAC_PI_2);
        let (robot, commands) = drive_to_goal(stack);
        let off = (robot.x - 3.0).hypot(robot.y);
        assert!(off <= 0.3, "stopped {off} m from the goal");
        assert!(
            wrap_angle(robot.theta - FRAC_PI_2).abs() <= 0.157,
            "{robot:?}"
        );
        let turns: Vec<f64> = commands
            .iter()
            .filter(|c| c[0] == 0.0 && c[1] != 0.0)
            .map(|c| c[1])
            .collect();
        assert!(turns.len() >= 5, "{commands:?}");
        assert!(
            turns.iter().all(|&w| (0.314..=1.57).contains(&w)),
            "{turns:?}"
        );
    }

    /// MPPI in the DWA's place: in the open it reaches the goal's tolerance
    /// without ever exceeding its `vx_max`, and its runs repeat exactly.
    #[test]
    fn mppi_in_the_open_reaches_the_goal() {
        let drive = || {
            let rng = crate::seed::run_rng(3, "open", "mppi", 0);
            let local = Local::Mppi(Box::new(mppi::Mppi::new(mppi::MppiConfig::default(), rng)));
            let stack =
                MoveBase::with_local(MoveBaseConfig::default(), [0.0, 0.0], [3.0, 0.0], local);
            drive_to_goal(stack)
        };
        let (robot, commands) = drive();
        let off = (robot.x - 3.0).hypot(robot.y);
        assert!(off <= 0.3, "stopped {off} m from the goal");
        assert!(commands.iter().all(|c| c[0] <= 0.5 + 1e-12), "{commands:?}");
        assert!(
            commands.iter().any(|c| c[0] > 0.3),
            "never faster than 0.3 m/s"
        );
        assert_eq!(drive().1, commands);
    }

    /// MPPI with a heading at the goal: the goal checker holds the position
    /// once within 0.25 m, and the GoalAngle critic turns the robot until its
    /// heading is within 0.25 rad of the goal's.
    #[test]
    fn mppi_turns_to_the_goal_heading() {
        let rng = crate::seed::run_rng(3, "open", "mppi", 0);
        let local = Local::Mppi(Box::new(mppi::Mppi::new(mppi::MppiConfig::default(), rng)));
        let stack = MoveBase::with_local(MoveBaseConfig::default(), [0.0, 0.0], [3.0, 0.0], local)
            .with_goal_yaw(FRAC_PI_2);
        let (robot, commands) = drive_to_goal(stack);
        let off = (robot.x - 3.0).hypot(robot.y);
        assert!(off <= 0.5, "stopped {off} m from the goal");
        assert!(
            wrap_angle(robot.theta - FRAC_PI_2).abs() <= 0.25,
            "{robot:?}"
        );
        assert!(
            commands.iter().any(|c| c[1] > 0.3),
            "it turned: {commands:?}"
        );
    }

    /// Walled in all around: no plan for the planner's patience, then the four
    /// recovery behaviours in order (the rotations stop at once: the footprint
    /// would touch the wall), then the goal is aborted.
    #[test]
    fn walled_in_it_recovers_then_aborts() {
        let mut stack = MoveBase::new(MoveBaseConfig::default(), [0.0, 0.0], [5.0, 0.0]);
        let robot = Robot::at([0.0, 0.0], 0.0);
        let scan = ring(0.35);
        let mut aborted_at = None;
        for k in 0..1000 {
            stack.observe(&scan);
            let t = f64::from(k) * 0.05;
            if stack.step(&robot, t) == Command::Aborted {
                aborted_at = Some(t);
                break;
            }
            if t < 5.0 {
                assert_eq!(stack.state(), State::Planning, "at {t}");
            }
        }
        let t = aborted_at.expect("the stack never gave up");
        assert!(t > 5.0 && t < 6.0, "aborted at {t}");
        assert_eq!(stack.stats.recoveries, 4);
        assert!(stack.stats.plans == 0 && stack.stats.failed_plans > 90);
    }
}
