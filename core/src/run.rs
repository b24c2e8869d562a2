//! One run: a planner drives the simulated Burger from start to goal through a world
//! it discovers with its LiDAR (docs/experiment.md).
//!
//! The loop, at the control rate: every `steps_per_scan` steps the LiDAR scans and
//! the map is updated; if the segment to the current waypoint is now blocked in the
//! known map the robot stops there and the planner decides again (as do baselines
//! whose plan the change invalidated). Without a waypoint the planner is asked for
//! one; the controller then drives toward it. The run ends when the robot is
//! within the goal tolerance (`reached`), touches a box or the bounds in the true
//! world (`collision`), the planner knows no way (`no_path`), the time limit passes
//! (`timeout`), or it makes no progress toward the goal for `stuck_time` (`stuck`).
//!
//! The run's path (the paper's "path") is the start, each position at which the
//! planner chose a new turning point, and the goal when reached.

use crate::drive::{within_limits, Referee, Session};
use crate::exchange::{Answer, Observation, Reply};
// The run's settings and endings live below the run loop and the session
// (`exchange`); here under their old paths.
pub use crate::exchange::{Outcome, Params, RunError};
use crate::geometry::{dist, Point};
use crate::metrics::{ExactMetrics, PaperMetrics, Scorer};
use crate::planners::{PlannerConfig, PlannerStats};
use crate::seed::{odometry_rng, wheel_rng, world_rng};
use crate::sim::base::Base;
use crate::sim::ekf::Ekf;
use crate::sim::lidar::{self, Scan};
use crate::sim::odometry::Odometry;
use crate::sim::robot::Robot;
use crate::sim::PoseEstimate;
use crate::world::World;
use serde::{Deserialize, Serialize};
use std::borrow::Cow;
use std::collections::VecDeque;
use std::time::Instant;

/// Counters of a run.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "schema", derive(utoipa::ToSchema))]
pub struct RunStats {
    /// The planner's counters.
    #[serde(flatten)]
    pub planner: PlannerStats,
    /// LiDAR scans taken.
    pub scans: u32,
    /// Control steps simulated.
    pub steps: u64,
    /// How far the believed pose was from the true one at the end (m); 0, and
    /// left out of the JSON, without odometry noise.
    #[serde(default, skip_serializing_if = "is_zero")]
    pub pose_error_m: f64,
    /// When the run's clock started (s of simulated time): when the robot was
    /// first `sim.clock_start_distance` from its start, as BARN's `run.py`
    /// times a run; 0, and left out of the JSON, when the clock starts at once
    /// (or the robot never got that far).
    #[serde(default, skip_serializing_if = "is_zero")]
    pub clock_start_s: f64,
}

fn is_zero(v: &f64) -> bool {
    *v == 0.0
}

/// Everything one run produced.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "schema", derive(utoipa::ToSchema))]
pub struct RunRecord {
    /// World name.
    pub world: String,
    /// Planner name.
    pub planner: String,
    /// Run index within its (world, planner) group.
    pub run_index: u32,
    /// Experiment seed.
    pub seed: u64,
    /// How it ended.
    pub outcome: Outcome,
    /// The turning points.
    #[cfg_attr(feature = "schema", schema(value_type = Vec<crate::schema::PointSchema>))]
    pub path: Vec<Point>,
    /// The executed trajectory, `[t, x, y, θ]` at every scan.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub trajectory: Vec<[f64; 4]>,
    /// The paper's metrics of the turning points (`None` if the path is degenerate).
    pub paper: Option<PaperMetrics>,
    /// The exact metrics of the turning points.
    pub exact: Option<ExactMetrics>,
    /// The exact metrics of the executed trajectory.
    pub trajectory_exact: Option<ExactMetrics>,
    /// The oracle's length at its clearance, if known.
    pub oracle_length: Option<f64>,
    /// Path length over oracle length.
    pub length_ratio: Option<f64>,
    /// Simulated time (s).
    pub sim_time_s: f64,
    /// Wall-clock time of the run (ms); the only stored field that varies
    /// between identical runs.
    pub wall_ms: f64,
    /// Counters.
    pub stats: RunStats,
    /// The robot's compute of each control step, measured as the run went;
    /// in memory only (never stored or sent, never compared).
    #[serde(skip)]
    pub step_times: StepTimes,
}

/// Wall-clock time (ms) of the robot's side of every control step: reading
/// the scans that arrived (mapping, or the stack's costmaps), the planner's
/// decision or velocity, the command. The simulator's own work (the LiDAR's
/// rays, the physics) is not in it. A measurement, not part of a run's
/// identity: two records that differ only here are equal.
#[derive(Clone, Debug, Default)]
pub struct StepTimes(pub Vec<f32>);

impl PartialEq for StepTimes {
    fn eq(&self, _: &StepTimes) -> bool {
        true
    }
}

impl StepTimes {
    /// The `q` quantile (0 to 1, nearest rank) of the steps of every run in
    /// `runs`, or `None` when they have none.
    pub fn quantile<'a>(runs: impl IntoIterator<Item = &'a StepTimes>, q: f64) -> Option<f64> {
        let mut all: Vec<f32> = runs.into_iter().flat_map(|s| s.0.iter().copied()).collect();
        if all.is_empty() {
            return None;
        }
        let rank = ((q.clamp(0.0, 1.0) * all.len() as f64).ceil() as usize).clamp(1, all.len());
        let (_, kth, _) = all.select_nth_unstable_by(rank - 1, f32::total_cmp);
        Some(f64::from(*kth))
    }
}

/// The oracle's length for a world at the planner config's clearance, if a path exists.
pub fn oracle_length(world: &World, cfg: &PlannerConfig) -> Option<f64> {
    crate::visibility::shortest_path(world, cfg.oracle_clearance, world.start, world.goal)
        .map(|p| p.length)
}

/// Runs one simulation. `oracle` is the world's oracle length, when the caller has
/// it already (experiments compute it once per world).
pub fn execute(
    world: &World,
    planner_name: &str,
    seed: u64,
    run_index: u32,
    params: &Params,
    oracle: Option<f64>,
) -> Result<RunRecord, RunError> {
    execute_as(
        world,
        planner_name,
        planner_name,
        seed,
        run_index,
        params,
        oracle,
    )
}

/// The robot side of a run, as the world side sees it: handed what the robot
/// senses each control period, it answers a command. In process it is a
/// [`Session`]; a test puts a control stream's client here, so that the same
/// simulator drives a robot side it reaches over a socket.
pub trait Pilot {
    /// One control period. `taken_at[i]` is where the robot believed it was
    /// when `obs.scans[i]` was taken; `truth` is the true position (for the
    /// referee's progress).
    fn step(
        &mut self,
        obs: &Observation,
        taken_at: &[Robot],
        truth: Point,
    ) -> Result<Answer, RunError>;

    /// Whether the planner steers itself (a stack's velocity every step),
    /// rather than choosing turning points for the controller.
    fn steers(&self) -> bool;

    /// The planner's counters so far.
    fn stats(&self) -> PlannerStats;
}

impl Pilot for Session {
    fn step(&mut self, obs: &Observation, _: &[Robot], truth: Point) -> Result<Answer, RunError> {
        self.step_judged(obs, truth)
            .map_err(|e| RunError::Pilot(e.to_string()))
    }

    fn steers(&self) -> bool {
        Session::steers(self)
    }

    fn stats(&self) -> PlannerStats {
        Session::stats(self)
    }
}

/// What a planner pathlab does not run answers to one observation: the
/// answer, and its counters when it reports them.
pub type Reported = (Answer, Option<PlannerStats>);

/// The most `again` answers in a row (turning points reached with no time
/// passing) a planner pathlab does not run may give before its run fails:
/// pathlab's own planners give one, then a new turning point.
pub const MAX_AGAINS: u32 = 1000;

/// The rules a planner pathlab does not run (a client of the simulation
/// stream) is held to: the run ends by the rules pathlab's own planners' runs
/// end by ([`Referee`]), judged before the planner is asked, and every
/// velocity is held within the robot's limits as theirs are
/// ([`within_limits`]), so a planner outside is scored as one inside.
pub struct Held {
    referee: Referee,
    sim: crate::sim::SimConfig,
    steers: bool,
    stats: PlannerStats,
    commanded: (f64, f64),
    agains: u32,
}

impl Held {
    /// The rules toward `world.goal` under `params`; `steers` says the
    /// planner commands a velocity every period (its path is sampled every
    /// half metre) rather than choosing turning points it marks
    /// `new_waypoint` (its path is those).
    pub fn new(world: &World, params: &Params, steers: bool) -> Held {
        Held {
            referee: Referee::new(world.goal, &params.sim),
            sim: params.sim.clone(),
            steers,
            stats: PlannerStats::default(),
            commanded: (0.0, 0.0),
            agains: 0,
        }
    }

    /// The referee's end of the run before the planner is asked about `obs`
    /// (`truth`: the true position), as an answer.
    pub fn judge(&mut self, obs: &Observation, truth: Point) -> Option<Answer> {
        self.referee
            .judge(obs.t, obs.robot.position(), truth)
            .map(Answer::of)
    }

    /// The planner's answer as the run takes it: within the robot's limits,
    /// its counters kept; an error past [`MAX_AGAINS`] agains in a row.
    pub fn hold(&mut self, (answer, stats): Reported) -> Result<Answer, RunError> {
        if let Some(stats) = stats {
            self.stats = stats;
        }
        if answer.reply == Reply::Again {
            self.agains += 1;
            if self.agains > MAX_AGAINS {
                return Err(RunError::Pilot(format!(
                    "more than {MAX_AGAINS} answers in a row were again, and no time passed"
                )));
            }
        } else {
            self.agains = 0;
        }
        Ok(within_limits(answer, &self.sim, &mut self.commanded))
    }

    /// Whether the planner steers itself.
    pub fn steers(&self) -> bool {
        self.steers
    }

    /// The planner's counters as it last reported them.
    pub fn stats(&self) -> PlannerStats {
        self.stats
    }
}

/// The robot side of a run whose planner pathlab does not run, held to
/// [`Held`]'s rules: `ask` is handed each observation and answers for the
/// planner.
pub struct Refereed<F> {
    ask: F,
    held: Held,
}

impl<F> Refereed<F>
where
    F: FnMut(&Observation, &[Robot]) -> Result<Reported, RunError>,
{
    /// The robot side toward `world.goal` under `params` (see [`Held::new`]).
    pub fn new(world: &World, params: &Params, steers: bool, ask: F) -> Refereed<F> {
        Refereed {
            ask,
            held: Held::new(world, params, steers),
        }
    }
}

impl<F> Pilot for Refereed<F>
where
    F: FnMut(&Observation, &[Robot]) -> Result<Reported, RunError>,
{
    fn step(
        &mut self,
        obs: &Observation,
        taken_at: &[Robot],
        truth: Point,
    ) -> Result<Answer, RunError> {
        if let Some(end) = self.held.judge(obs, truth) {
            return Ok(end);
        }
        let reported = (self.ask)(obs, taken_at)?;
        self.held.hold(reported)
    }

    fn steers(&self) -> bool {
        self.held.steers()
    }

    fn stats(&self) -> PlannerStats {
        self.held.stats()
    }
}

/// [`execute`], with the planner stream named `stream` instead of the planner (so a
/// test can show that a planner's own draws are the only ones the name changes).
fn execute_as(
    world: &World,
    planner_name: &str,
    stream: &str,
    seed: u64,
    run_index: u32,
    params: &Params,
    oracle: Option<f64>,
) -> Result<RunRecord, RunError> {
    let mut session = Session::new(world, planner_name, stream, seed, run_index, params)?;
    execute_with(
        world,
        planner_name,
        seed,
        run_index,
        params,
        oracle,
        &mut session,
    )
}

/// The world side of a run, driven by `pilot`: the true pose, the LiDAR's
/// rays, the wheels and collisions, and the run's record. With a
/// [`Session`] for `planner_name` as the pilot it is [`execute`].
pub fn execute_with(
    world: &World,
    planner_name: &str,
    seed: u64,
    run_index: u32,
    params: &Params,
    oracle: Option<f64>,
    pilot: &mut dyn Pilot,
) -> Result<RunRecord, RunError> {
    let ids = RunIds {
        planner: planner_name.to_string(),
        seed,
        run_index,
        oracle,
    };
    let mut run = Stepped::start(
        Cow::Borrowed(world),
        Cow::Borrowed(params),
        ids,
        pilot.steers(),
    )?;
    while let Some(asked) = run.observe() {
        let deciding = Instant::now();
        let answer = pilot.step(&asked.obs, &asked.taken_at, asked.truth)?;
        run.answer(answer, deciding.elapsed());
    }
    Ok(run.finish(pilot.stats()))
}

/// What a run is called in its record: the planner's label, the seed and
/// run index of its identity, and the world's oracle length.
#[derive(Clone, Debug)]
pub struct RunIds {
    /// The planner's label.
    pub planner: String,
    /// The run's seed.
    pub seed: u64,
    /// The run's index (with the seed, its identity).
    pub run_index: u32,
    /// The world's oracle length, for the length ratio.
    pub oracle: Option<f64>,
}

/// One control period's question to the planner: what the robot senses,
/// where it believed it was when each scan was taken (`taken_at[i]` for
/// `obs.scans[i]`), and the true position (for a referee's progress).
#[derive(Clone, Debug)]
pub struct Asked {
    /// What the robot senses.
    pub obs: Observation,
    /// The belief at each scan's taking.
    pub taken_at: Vec<Robot>,
    /// The true position.
    pub truth: Point,
}

/// A run's world side stepped from outside, one question at a time: the
/// run loop of [`execute_with`] (which is it, with a [`Pilot`] answering),
/// for a caller that cannot block on its planner (the simulation stream's
/// task, whose planner is across the network). [`observe`](Self::observe)
/// runs the world up to the next question; [`answer`](Self::answer) applies
/// the planner's answer; [`finish`](Self::finish) makes the record.
pub struct Stepped<'a> {
    world: Cow<'a, World>,
    params: Cow<'a, Params>,
    ids: RunIds,
    wall: Instant,
    steers: bool,
    world_noise: crate::seed::RunRng,
    odometry_noise: crate::seed::RunRng,
    wheel_noise: crate::seed::RunRng,
    odometry: Option<Odometry>,
    // `robot` is the truth; `believed` is the pose the robot knows (the same
    // without odometry noise). The robot maps, plans and steers from its
    // belief; collisions, progress and the goal are judged on the truth.
    robot: Robot,
    believed: Robot,
    ekf: Option<Ekf>,
    clock_start: Option<f64>,
    base: Base,
    body: crate::sim::footprint::Body,
    stats: RunStats,
    path: Vec<Point>,
    trajectory: Vec<[f64; 4]>,
    steps_per_scan: u64,
    scan_delay: u64,
    // Scans on their way: (step they arrive, the scan, the belief when taken).
    scans_in_flight: VecDeque<(u64, Scan, Robot)>,
    // The robot's compute of the step under way (see `StepTimes`).
    step_times: Vec<f32>,
    compute: std::time::Duration,
    shapes: Vec<crate::geometry::Shape>,
    lidar: lidar::Lidar,
    outcome: Option<Outcome>,
}

impl<'a> Stepped<'a> {
    /// The run of `ids` in `world` under `params`, at its start; `steers`
    /// says the planner steers itself (a stack asked for a velocity every
    /// step, its path sampled) rather than picking waypoints the controller
    /// drives to (its path is where it chose them).
    pub fn start(
        world: Cow<'a, World>,
        params: Cow<'a, Params>,
        ids: RunIds,
        steers: bool,
    ) -> Result<Stepped<'a>, RunError> {
        params.validate()?;
        params.sim.check_map_size(&world.bounds)?;
        let wall = Instant::now();
        let cfg = &params.sim;
        // The world's noise shared by every planner's run `run_index` (common
        // random numbers: see `seed`); the planner's own draws are the pilot's.
        let (seed, index) = (ids.seed, ids.run_index);
        let world_noise = world_rng(seed, &world.name, index);
        let odometry_noise = odometry_rng(seed, &world.name, index);
        let wheel_noise = wheel_rng(seed, &world.name, index);
        let odometry = Odometry::new(cfg);
        let heading = (world.goal[1] - world.start[1]).atan2(world.goal[0] - world.start[0]);
        let robot = Robot::at(world.start, heading);
        let ekf = (cfg.pose_estimate == PoseEstimate::Ekf).then(|| Ekf::new(&robot, cfg));
        Ok(Stepped {
            body: cfg.body(),
            steps_per_scan: cfg.steps_per_scan(),
            scan_delay: cfg.steps_of(cfg.scan_latency) as u64,
            shapes: world.shapes().copied().collect(),
            lidar: lidar::Lidar::new(&world, cfg),
            path: vec![world.start],
            world_noise,
            odometry_noise,
            wheel_noise,
            odometry,
            robot,
            believed: robot,
            ekf,
            clock_start: None,
            base: Base::new(),
            stats: RunStats::default(),
            trajectory: Vec::new(),
            scans_in_flight: VecDeque::new(),
            step_times: Vec::new(),
            compute: std::time::Duration::ZERO,
            outcome: None,
            wall,
            steers,
            ids,
            world,
            params,
        })
    }

    /// The parameters the run keeps.
    pub fn params(&self) -> &Params {
        &self.params
    }

    /// The world the run is in.
    pub fn world(&self) -> &World {
        &self.world
    }

    /// The next question to the planner, the world run up to it; `None` once
    /// the run is over.
    pub fn observe(&mut self) -> Option<Asked> {
        if self.outcome.is_some() {
            return None;
        }
        let cfg = &self.params.sim;
        let t = self.stats.steps as f64 * cfg.dt;
        let here = self.believed.position();
        let truth = self.robot.position();
        if self.clock_start.is_none() && dist(truth, self.world.start) >= cfg.clock_start_distance {
            self.clock_start = Some(t);
        }
        // With the EKF's pose the referee ends the run on the truth, as BARN's
        // does; the planner may not know it has arrived.
        if self.ekf.is_some() && dist(truth, self.world.goal) <= cfg.goal_tolerance {
            self.outcome = Some(Outcome::Reached);
            return None;
        }
        if self.stats.steps.is_multiple_of(self.steps_per_scan) {
            let mount = |p: Point, theta: f64| {
                [
                    p[0] + cfg.lidar_offset * theta.cos(),
                    p[1] + cfg.lidar_offset * theta.sin(),
                ]
            };
            let (robot, believed) = (self.robot, self.believed);
            let mut scan = self.lidar.scan(
                mount(truth, robot.theta),
                robot.theta,
                &mut self.world_noise,
            );
            // A noisy pose: the scan as the robot believes it was taken.
            if self.odometry.is_some() || self.ekf.is_some() {
                scan = scan.seen_from(mount(here, believed.theta), believed.theta);
            }
            self.stats.scans += 1;
            self.trajectory.push([t, robot.x, robot.y, robot.theta]);
            self.scans_in_flight
                .push_back((self.stats.steps + self.scan_delay, scan, believed));
        }
        let mut scans = Vec::new();
        let mut taken_at = Vec::new();
        while let Some((_, scan, at)) = self
            .scans_in_flight
            .pop_front_if(|(due, _, _)| *due <= self.stats.steps)
        {
            scans.push(scan);
            taken_at.push(at);
        }
        Some(Asked {
            obs: Observation {
                t,
                robot: self.believed,
                scans,
            },
            taken_at,
            truth,
        })
    }

    /// Applies the planner's answer to the last question (`took`: the time
    /// the planner took), one control period on unless it decides again or
    /// the run ends.
    pub fn answer(&mut self, answer: Answer, took: std::time::Duration) {
        let cfg = &self.params.sim;
        let truth = self.robot.position();
        self.compute += took;
        if answer.new_waypoint && self.path.last() != Some(&truth) {
            self.path.push(truth);
        }
        match answer.reply {
            // The robot stops where it believes the goal is (or where the
            // stack holds it reached), judged where it truly is.
            Reply::Arrived => {
                let reached = dist(truth, self.world.goal) <= cfg.goal_tolerance;
                self.outcome = Some(if reached {
                    Outcome::Reached
                } else {
                    Outcome::Missed
                });
                return;
            }
            Reply::Failed(failure) => {
                self.outcome = Some(failure.outcome());
                return;
            }
            // A turning point reached: the planner decides again at once,
            // no time passing.
            Reply::Again => return,
            Reply::Drive(v, w) => self.base.command(self.stats.steps, v, w, cfg),
            Reply::Hold => {}
        }
        // The path of a steering planner: where it was every half metre.
        if self.steers
            && self
                .path
                .last()
                .is_none_or(|&last| dist(last, truth) >= 0.5)
        {
            self.path.push(truth);
        }
        self.step_times
            .push((self.compute.as_secs_f64() * 1e3) as f32);
        self.compute = std::time::Duration::ZERO;
        let before = self.robot;
        self.base.step(
            &mut self.robot,
            self.stats.steps,
            cfg,
            &mut self.wheel_noise,
        );
        match (&self.odometry, &mut self.ekf) {
            (_, Some(f)) => {
                let wheels = self.base.wheel_odometry(&self.robot, cfg);
                f.update(cfg.dt, wheels, &self.robot, &mut self.odometry_noise);
                self.believed = f.estimate();
            }
            (Some(o), None) => o.update(
                &mut self.believed,
                &before,
                &self.robot,
                &mut self.odometry_noise,
            ),
            (None, None) => self.believed = self.robot,
        }
        self.stats.steps += 1;
        let world = &self.world;
        if self.body.collides(
            self.robot.position(),
            self.robot.theta,
            &self.shapes,
            &world.bounds,
        ) {
            self.outcome = Some(Outcome::Collision);
        }
    }

    /// The run's record, with the planner's counters `planner`; a run not
    /// over is recorded as it stands (ended by its caller).
    pub fn finish(self, planner: PlannerStats) -> RunRecord {
        let Stepped {
            world,
            params,
            ids,
            mut stats,
            mut path,
            mut trajectory,
            robot,
            believed,
            clock_start,
            outcome,
            step_times,
            wall,
            ..
        } = self;
        let outcome = outcome.unwrap_or(Outcome::Missed);
        let cfg = &params.sim;
        stats.planner = planner;
        stats.pose_error_m = dist(believed.position(), robot.position());
        stats.clock_start_s = clock_start.unwrap_or(0.0);
        let end = robot.position();
        if path.last() != Some(&end) {
            path.push(end);
        }
        if outcome == Outcome::Reached && path.last() != Some(&world.goal) {
            path.push(world.goal);
        }
        let t_end = stats.steps as f64 * cfg.dt;
        if trajectory.last().is_none_or(|last| last[0] != t_end) {
            trajectory.push([t_end, robot.x, robot.y, robot.theta]);
        }
        let scorer = Scorer::with_footprint(&world, cfg.footprint);
        let paper = scorer.paper(&path).ok();
        let exact = scorer.exact(&path).ok();
        let traj_points: Vec<Point> = trajectory.iter().map(|s| [s[1], s[2]]).collect();
        let trajectory_exact = scorer.exact(&traj_points).ok();
        let length_ratio = match (ids.oracle, &paper) {
            (Some(o), Some(m)) if o > 0.0 => Some(m.length / o),
            _ => None,
        };
        RunRecord {
            world: world.name.clone(),
            planner: ids.planner,
            run_index: ids.run_index,
            seed: ids.seed,
            outcome,
            path,
            trajectory,
            paper,
            exact,
            trajectory_exact,
            oracle_length: ids.oracle,
            length_ratio,
            sim_time_s: t_end,
            wall_ms: wall.elapsed().as_secs_f64() * 1e3,
            step_times: StepTimes(step_times),
            stats,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::drive::LaserScan;
    use crate::profile::RobotProfile;
    use crate::world::builtin;

    /// Common random numbers: the sensor noise of run i is the world's, not the
    /// planner's. A* draws nothing of its own, so naming its planner stream
    /// differently must change nothing, while another run index (other noise)
    /// must change the run.
    #[test]
    fn sensor_noise_is_shared_by_planners() {
        let world = builtin("medium").unwrap();
        let params = Params::default();
        let run = |stream: &str, index: u32| {
            let r = execute_as(&world, "astar", stream, 3, index, &params, None).unwrap();
            (r.path, r.trajectory)
        };
        let a = run("astar", 0);
        assert_eq!(
            a,
            run("psofs", 0),
            "the planner's name changed the sensor noise"
        );
        assert_ne!(
            a,
            run("astar", 1),
            "the run index did not change the sensor noise"
        );
    }

    /// With odometry noise the robot stops where it believes the goal is, and the
    /// run is judged on where it truly is: reached within the tolerance, missed
    /// beyond it. Without noise the belief is the truth.
    #[test]
    fn odometry_noise_is_judged_on_the_true_pose() {
        let world = builtin("easy").unwrap();
        let mut params = Params::default();
        for i in 0..4 {
            let r = execute(&world, "astar", 1, i, &params, None).unwrap();
            assert_eq!((r.outcome, r.stats.pose_error_m), (Outcome::Reached, 0.0));
        }
        params.sim.odometry_translation_noise = 0.02;
        params.sim.odometry_heading_noise = 0.03;
        params.sim.odometry_turn_noise = 0.05;
        let mut outcomes = Vec::new();
        for i in 0..8 {
            let r = execute(&world, "astar", 1, i, &params, None).unwrap();
            let end = r.trajectory.last().unwrap();
            let off = dist([end[1], end[2]], world.goal);
            assert!(r.stats.pose_error_m > 0.0, "run {i}");
            match r.outcome {
                Outcome::Reached => assert!(off <= params.sim.goal_tolerance, "run {i}: {off}"),
                Outcome::Missed => assert!(off > params.sim.goal_tolerance, "run {i}: {off}"),
                _ => {}
            }
            outcomes.push(r.outcome);
        }
        assert!(outcomes.contains(&Outcome::Missed), "{outcomes:?}");
    }

    /// A steering planner's own goal tolerance ends the run, judged by the
    /// run's: `dwa` stops at move_base's 0.25 m, so with the Burger's 0.1 m
    /// its runs in the built-in worlds end `missed`, 0.15-0.25 m short.
    #[test]
    fn a_steering_planner_ends_the_run_by_its_own_tolerance() {
        for name in ["easy", "hard"] {
            let world = builtin(name).unwrap();
            let r = execute(&world, "dwa", 1, 0, &Params::default(), None).unwrap();
            let end = r.path.last().unwrap();
            let off = dist(*end, world.goal);
            assert_eq!(r.outcome, Outcome::Missed, "{name}: {off} m off");
            assert!(off > 0.15 && off <= 0.25, "{name}: {off} m off");
        }
    }

    /// Nearest-rank quantiles over the steps of several runs, and every run
    /// measured: one time per control step simulated.
    #[test]
    fn step_times_pool_runs_by_nearest_rank() {
        let a = StepTimes((1..=50).map(|k| k as f32).collect());
        let b = StepTimes((51..=100).map(|k| k as f32).collect());
        assert_eq!(StepTimes::quantile([&a, &b], 0.5), Some(50.0));
        assert_eq!(StepTimes::quantile([&a, &b], 0.99), Some(99.0));
        assert_eq!(StepTimes::quantile([&a, &b], 1.0), Some(100.0));
        assert_eq!(StepTimes::quantile([&StepTimes::default()], 0.5), None);
        let world = builtin("easy").unwrap();
        for planner in ["astar", "dwa"] {
            let r = execute(&world, planner, 1, 0, &Params::default(), None).unwrap();
            assert_eq!(r.step_times.0.len() as u64, r.stats.steps, "{planner}");
            assert!(r.step_times.0.iter().all(|&t| t >= 0.0 && t.is_finite()));
        }
    }

    /// A robot side reached the way the control stream reaches one: every
    /// scan goes out as a [`LaserScan`] and comes back through
    /// [`Session::scan_of`], and the session judges progress at the pose it
    /// is given ([`Session::step`]), as it must for a robot it does not
    /// simulate.
    struct Wire(Session);

    impl Pilot for Wire {
        fn step(
            &mut self,
            obs: &Observation,
            taken_at: &[Robot],
            _truth: Point,
        ) -> Result<Answer, RunError> {
            let sim = self.0.sim().clone();
            let scans = obs
                .scans
                .iter()
                .zip(taken_at)
                .enumerate()
                .map(|(i, (scan, at))| {
                    let laser = LaserScan::of(scan, &sim, at);
                    self.0.scan_of(&laser, &obs.robot, &format!("scans[{i}]"))
                })
                .collect::<Result<Vec<_>, _>>()
                .map_err(|e| RunError::Pilot(e.to_string()))?;
            let obs = Observation {
                scans,
                ..obs.clone()
            };
            self.0
                .step(&obs)
                .map_err(|e| RunError::Pilot(e.to_string()))
        }

        fn steers(&self) -> bool {
            self.0.steers()
        }

        fn stats(&self) -> PlannerStats {
            self.0.stats()
        }
    }

    /// A run driven through the wire's scans and the session's own referee
    /// is the run itself, to the byte, for waypoint planners and stacks, on
    /// the Burger's full circle and the Jackal's 270° fan set forward of the
    /// centre.
    #[test]
    fn a_run_through_the_wire_is_the_run() {
        let mut jackal = RobotProfile::Jackal.params();
        jackal.sim.lidar_offset = 0.12;
        jackal.sim.goal_tolerance = 0.3;
        let cases = [
            ("easy", "psofs", Params::default()),
            ("medium", "astar", Params::default()),
            ("hard", "dwa", Params::default()),
            ("easy", "dwa", jackal.clone()),
            ("medium", "psofs-fast", jackal),
        ];
        for (world, planner, params) in cases {
            let world = builtin(world).unwrap();
            let direct = execute(&world, planner, 7, 1, &params, None).unwrap();
            let session = Session::new(&world, planner, planner, 7, 1, &params).unwrap();
            let wired =
                execute_with(&world, planner, 7, 1, &params, None, &mut Wire(session)).unwrap();
            let json = |r: &RunRecord| {
                let mut v = serde_json::to_value(r).unwrap();
                v["wall_ms"] = 0.into();
                v.to_string()
            };
            assert!(direct.stats.steps > 20, "{planner}: {:?}", direct.outcome);
            assert_eq!(json(&direct), json(&wired), "{} {planner}", world.name);
        }
    }

    /// A planner held by the referee from outside ([`Refereed`]), reached
    /// through the wire, is the run itself to the byte: the referee ends it
    /// where pathlab's own session would, by the truth, and its velocity
    /// limits leave the session's commands as they are. With BARN's robot
    /// too (the EKF's pose, the referee's clock).
    #[test]
    fn a_planner_held_by_the_referee_from_outside_is_the_run() {
        let barn = crate::barn::rules(RobotProfile::Jackal.params());
        let cases = [
            ("easy", "psofs", Params::default()),
            ("medium", "astar", Params::default()),
            ("hard", "dwa", Params::default()),
            ("medium", "psofs-fast", barn),
        ];
        for (world, planner, params) in cases {
            let world = builtin(world).unwrap();
            let direct = execute(&world, planner, 7, 1, &params, None).unwrap();
            let mut wire = Wire(Session::new(&world, planner, planner, 7, 1, &params).unwrap());
            let steers = wire.steers();
            let ask = |obs: &Observation, taken_at: &[Robot]| {
                let answer = wire.step(obs, taken_at, [0.0, 0.0])?;
                Ok((answer, Some(wire.stats())))
            };
            let mut outside = Refereed::new(&world, &params, steers, ask);
            let held = execute_with(&world, planner, 7, 1, &params, None, &mut outside).unwrap();
            let json = |r: &RunRecord| {
                let mut v = serde_json::to_value(r).unwrap();
                v["wall_ms"] = 0.into();
                v.to_string()
            };
            assert!(direct.stats.steps > 20, "{planner}: {:?}", direct.outcome);
            assert_eq!(json(&direct), json(&held), "{} {planner}", world.name);
        }
    }

    /// The referee ends a run whose planner never stops: a client that
    /// drives in a circle times out at the time limit, one that stands still
    /// is stuck after `stuck_time`, one that answers again forever fails.
    #[test]
    fn the_referee_ends_an_outside_planners_run() {
        let world = builtin("easy").unwrap();
        let mut params = Params::default();
        params.sim.time_limit = 20.0;
        params.sim.stuck_time = 8.0;
        let run = |reply: Reply, params: &Params| {
            let ask = |_: &Observation, _: &[Robot]| Ok((Answer::of(reply), None));
            let mut outside = Refereed::new(&world, params, true, ask);
            execute_with(&world, "mine", 1, 0, params, None, &mut outside)
        };
        let circling = run(Reply::Drive(0.1, 1.0), &params).unwrap();
        assert_eq!(circling.outcome, Outcome::Stuck);
        params.sim.stuck_time = 60.0;
        let circling = run(Reply::Drive(0.1, 1.0), &params).unwrap();
        assert_eq!(circling.outcome, Outcome::Timeout);
        assert_eq!(circling.planner, "mine");
        assert!(
            (circling.sim_time_s - 20.0).abs() < 0.2,
            "{}",
            circling.sim_time_s
        );
        let still = run(Reply::Drive(0.0, 0.0), &Params::default()).unwrap();
        assert_eq!(still.outcome, Outcome::Stuck);
        let err = run(Reply::Again, &params).unwrap_err();
        assert!(err.to_string().contains("again"), "{err}");
    }

    /// BARN's robot: the planner steers by the EKF's pose (off the truth by
    /// some centimetres once the wheels have slipped), the referee ends the
    /// run when the true pose is within the goal tolerance, and the clock
    /// starts when the robot is 0.1 m out, which BARN's time counts from; the
    /// kinematic Jackal's run has neither.
    #[test]
    fn barns_robot_is_judged_on_the_truth_and_timed_from_its_first_tenth_of_a_metre() {
        let world = crate::planners::oriented::posts_with_gap(1.2);
        let params = crate::barn::rules(RobotProfile::Jackal.params());
        let r = execute(&world, "astar", 1, 0, &params, None).unwrap();
        assert_eq!(r.outcome, Outcome::Reached);
        let end = r.trajectory.last().unwrap();
        assert!(dist([end[1], end[2]], world.goal) <= 1.0);
        // Ended by the referee at 1 m, not by the planner's 0.25 m.
        assert!(dist([end[1], end[2]], world.goal) > 0.9, "{end:?}");
        assert!(r.stats.pose_error_m > 0.0);
        // The command's 0.1 s latency, then 0.1 m of driving.
        assert!(
            (0.15..1.0).contains(&r.stats.clock_start_s),
            "{}",
            r.stats.clock_start_s
        );
        let report = crate::barn::score_runs(&[], &["astar".into()], std::slice::from_ref(&r));
        assert_eq!(report.runs[0].time_s, r.sim_time_s - r.stats.clock_start_s);
        let kinematic = crate::barn::rules(RobotProfile::JackalKinematic.params());
        let k = execute(&world, "astar", 1, 0, &kinematic, None).unwrap();
        assert_eq!((k.stats.pose_error_m, k.stats.clock_start_s), (0.0, 0.0));
        let json = serde_json::to_value(&k).unwrap();
        assert!(
            json["stats"].get("clock_start_s").is_none(),
            "{}",
            json["stats"]
        );
    }
}
