//! The planners: what picks the robot's next turning point from its known map.
//!
//! Every planner implements [`Planner`]: given the robot's pose and its map (what
//! the LiDAR has seen, never the true world, except for the oracle), it returns the
//! next waypoint. The run loop ([`crate::run`]) drives the robot there and asks
//! again when it arrives, or early when the segment ahead turns out to be blocked.
//! A new planner is one file here plus one line in [`REGISTRY`].
//!
//! Shared pieces: the PSO step ([`pso`]), grid search with line-of-sight
//! shortening ([`grid_path`], [`farthest_visible`], [`shorten`]), and
//! [`PlannerConfig`] with the paper's Table 1 values as defaults.

mod baseline;
mod dwa;
mod mppi;
mod oracle;
pub(crate) mod oriented;
pub mod pso;
mod pso_mpc;
mod psoa;
mod psod;
mod psofs;
mod psofs_fast;

use crate::geometry::{dist, Point};
use crate::param::ParamError;
use crate::search::Algorithm;
use crate::seed::RunRng;
use crate::sim::map::KnownMap;
use crate::sim::robot::Robot;
use crate::sim::SimConfig;
use crate::world::World;
use serde::{Deserialize, Serialize};

/// What a planner decided.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Decision {
    /// Drive straight to this point.
    Waypoint(Point),
    /// No way to the goal is known.
    NoPath,
}

/// Counters a planner keeps over a run.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[cfg_attr(feature = "schema", derive(utoipa::ToSchema))]
pub struct PlannerStats {
    /// Decisions taken.
    pub decisions: u32,
    /// PSO iterations run, summed over decisions.
    pub pso_iterations: u32,
    /// Grid searches run.
    pub grid_searches: u32,
    /// Grid nodes expanded, summed over searches.
    pub expansions: u64,
    /// Times the hybrid fell back from PSO to its grid search.
    pub fallbacks: u32,
    /// Times the robot stopped because the way ahead was blocked, or a baseline's
    /// plan was invalidated by the map.
    pub replans: u32,
    /// Trajectories rolled out through a motion model, summed over control
    /// steps (`pso-mpc`; left out of JSON while zero).
    #[serde(default, skip_serializing_if = "is_zero")]
    pub rollouts: u64,
}

fn is_zero(n: &u64) -> bool {
    *n == 0
}

/// What a planner sees when it decides.
pub struct PlanContext<'a> {
    /// The robot now.
    pub robot: Robot,
    /// Where it is going.
    pub goal: Point,
    /// Its map.
    pub map: &'a KnownMap,
    /// Simulation settings (sensor range, footprint...).
    pub sim: &'a SimConfig,
    /// The run's random generator (the only source of randomness).
    pub rng: &'a mut RunRng,
    /// The run's counters.
    pub stats: &'a mut PlannerStats,
}

/// A path planner.
pub trait Planner: Send {
    /// The next turning point.
    fn decide(&mut self, ctx: &mut PlanContext) -> Decision;

    /// Called after each scan that changed the map; a planner that keeps a plan
    /// returns true when the change invalidates it, and is then asked again.
    fn plan_invalidated(&mut self, _map: &KnownMap, _robot: Point) -> bool {
        false
    }

    /// A planner that steers the robot itself at the control rate (a
    /// navigation stack with its own costmaps and local planner, like `dwa`)
    /// returns itself as a [`Controller`]; the run loop then hands it every
    /// scan and asks it for a velocity every step, and never calls `decide`.
    fn controller(&mut self) -> Option<&mut dyn Controller> {
        None
    }
}

/// What a steering planner sees at each control step.
pub struct ControlContext<'a> {
    /// The robot's pose and measured velocity now (its belief).
    pub robot: Robot,
    /// Where it is going.
    pub goal: Point,
    /// Simulated time (s).
    pub t: f64,
    /// Simulation settings.
    pub sim: &'a SimConfig,
    /// The run's counters.
    pub stats: &'a mut PlannerStats,
    /// The planner's own random draws (the run's seeded stream).
    pub rng: &'a mut RunRng,
}

/// A steering planner's answer for one control step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Control {
    /// Command these velocities (m/s, rad/s).
    Velocity(f64, f64),
    /// Send no command this step (the last one holds until the robot's
    /// `command_timeout` drops it).
    Hold,
    /// Give up: the stack aborted its goal (the robot stops where it is).
    Abort,
    /// The planner holds the goal reached by its own tolerance; the run ends
    /// there, judged by the run's (`reached` within `goal_tolerance` of the
    /// true position, else `missed`).
    Arrived,
}

/// A planner that steers at the control rate; see [`Planner::controller`].
pub trait Controller: Send {
    /// A scan, as the robot's belief places it, at time `t` (s).
    fn observe(&mut self, scan: &crate::sim::lidar::Scan, robot: &Robot, t: f64);

    /// The command for this control step.
    fn control(&mut self, ctx: &mut ControlContext) -> Control;

    /// Whether it is running a recovery behaviour (a stack clearing its
    /// costmaps and turning in place) rather than following a plan.
    fn recovering(&self) -> bool {
        false
    }
}

/// Planner parameters; the defaults are the paper's (Table 1) where it gives them.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "schema", derive(utoipa::ToSchema))]
#[serde(default, deny_unknown_fields)]
pub struct PlannerConfig {
    /// PSO swarm size.
    #[cfg_attr(feature = "schema", schema(minimum = 1, maximum = 1000))]
    #[serde(deserialize_with = "crate::integral::unsigned")]
    pub population: usize,
    /// PSO iterations per decision.
    #[cfg_attr(feature = "schema", schema(minimum = 1, maximum = 1000))]
    #[serde(deserialize_with = "crate::integral::unsigned")]
    pub iterations: usize,
    /// PSO inertia weight w.
    #[cfg_attr(feature = "schema", schema(minimum = 0.0, maximum = 1e6))]
    pub inertia: f64,
    /// PSO cognitive coefficient c1.
    #[cfg_attr(feature = "schema", schema(minimum = 0.0, maximum = 1e6))]
    pub cognitive: f64,
    /// PSO social coefficient c2.
    #[cfg_attr(feature = "schema", schema(minimum = 0.0, maximum = 1e6))]
    pub social: f64,
    /// Radius of the disc PSO searches around the robot (m); `None` = sensor range.
    #[cfg_attr(feature = "schema", schema(exclusive_minimum = 0.0, maximum = 1e6))]
    pub search_radius: Option<f64>,
    /// A known obstacle closer than this makes PSOFS and PSOA turn to their grid
    /// search (m).
    #[cfg_attr(feature = "schema", schema(minimum = 0.0, maximum = 1e6))]
    pub obstacle_near: f64,
    /// PSOA: diversity below which the swarm is repelled (attractive-repulsive PSO).
    #[cfg_attr(feature = "schema", schema(minimum = 0.0, maximum = 1e6))]
    pub diversity_low: f64,
    /// PSOA: diversity above which the swarm is attracted.
    #[cfg_attr(feature = "schema", schema(minimum = 0.0, maximum = 1e6))]
    pub diversity_high: f64,
    /// PSOD: via points PSO moves on the D* Lite path.
    #[cfg_attr(feature = "schema", schema(minimum = 1, maximum = 16))]
    #[serde(deserialize_with = "crate::integral::unsigned")]
    pub via_points: usize,
    /// PSOD: initial spread of the particles around each via point (m).
    #[cfg_attr(feature = "schema", schema(minimum = 0.0, maximum = 1e6))]
    pub via_spread: f64,
    /// PSOD: spline samples per path span.
    #[cfg_attr(feature = "schema", schema(minimum = 1, maximum = 64))]
    #[serde(deserialize_with = "crate::integral::unsigned")]
    pub spline_samples: usize,
    /// Oracle: clearance kept from every box (m).
    #[cfg_attr(feature = "schema", schema(exclusive_minimum = 0.0, maximum = 1e6))]
    pub oracle_clearance: f64,
    /// Fringe Search slack (see `search::fringe_search_with_slack`), at most 10:
    /// the work of a pass grows steeply with it (a run took 0.6 s at 10, 39 s at
    /// 100, in a debug build), and past a few cells it buys nothing.
    #[cfg_attr(feature = "schema", schema(minimum = 0.0, maximum = 10.0))]
    pub fringe_slack: f64,
    /// psofs-fast: the speed it brakes to at a turning point where it will
    /// turn in place (m/s).
    #[cfg_attr(feature = "schema", schema(minimum = 0.0, maximum = 1e6))]
    pub fast_corner_speed: f64,
    /// psofs-fast: its slowest speed cap, so that it never stalls where the
    /// way ahead is nearly closed (m/s).
    #[cfg_attr(feature = "schema", schema(exclusive_minimum = 0.0, maximum = 1e6))]
    pub fast_crawl_speed: f64,
    /// psofs-fast: heading within this of the next turning point, the way to it
    /// counts as free distance when all of it is seen and clear (rad, at most 3).
    #[cfg_attr(feature = "schema", schema(minimum = 0.0, maximum = 3.0))]
    pub fast_heading_tolerance: f64,
}

impl Default for PlannerConfig {
    fn default() -> Self {
        PlannerConfig {
            population: 15,
            iterations: 30,
            inertia: 0.5,
            cognitive: 1.0,
            social: 2.0,
            search_radius: None,
            obstacle_near: 1.0,
            diversity_low: 5e-6,
            diversity_high: 0.25,
            via_points: 3,
            via_spread: 0.5,
            spline_samples: 8,
            oracle_clearance: 0.3,
            fringe_slack: crate::search::FRINGE_DEFAULT_SLACK,
            fast_corner_speed: 0.3,
            fast_crawl_speed: 0.1,
            fast_heading_tolerance: 0.1,
        }
    }
}

impl PlannerConfig {
    /// Checks every parameter; the error names the field.
    pub fn validate(&self) -> Result<(), ParamError> {
        if !(1..=1000).contains(&self.population) {
            return Err(ParamError::invalid(format!(
                "planner.population must be in 1..=1000 (got {})",
                self.population
            )));
        }
        if !(1..=1000).contains(&self.iterations) {
            return Err(ParamError::invalid(format!(
                "planner.iterations must be in 1..=1000 (got {})",
                self.iterations
            )));
        }
        for (name, v) in [
            ("inertia", self.inertia),
            ("cognitive", self.cognitive),
            ("social", self.social),
            ("obstacle_near", self.obstacle_near),
            ("diversity_low", self.diversity_low),
            ("diversity_high", self.diversity_high),
            ("via_spread", self.via_spread),
            ("oracle_clearance", self.oracle_clearance),
            ("fringe_slack", self.fringe_slack),
            ("fast_corner_speed", self.fast_corner_speed),
            ("fast_crawl_speed", self.fast_crawl_speed),
            ("fast_heading_tolerance", self.fast_heading_tolerance),
        ] {
            if !(v.is_finite() && (0.0..=crate::sim::MAX_QUANTITY).contains(&v)) {
                return Err(ParamError::invalid(format!(
                    "planner.{name} must be a number >= 0 and at most {} (got {v})",
                    crate::sim::MAX_QUANTITY
                )));
            }
        }
        if self.fringe_slack > 10.0 {
            return Err(ParamError::invalid(format!(
                "planner.fringe_slack must be at most 10 (got {})",
                self.fringe_slack
            )));
        }
        if self.oracle_clearance <= 0.0 {
            return Err(ParamError::invalid(format!(
                "planner.oracle_clearance must be > 0 (got {})",
                self.oracle_clearance
            )));
        }
        if self.fast_crawl_speed <= 0.0 {
            return Err(ParamError::invalid(format!(
                "planner.fast_crawl_speed must be > 0 (got {})",
                self.fast_crawl_speed
            )));
        }
        if self.fast_heading_tolerance > 3.0 {
            return Err(ParamError::invalid(format!(
                "planner.fast_heading_tolerance must be at most 3 (got {})",
                self.fast_heading_tolerance
            )));
        }
        if let Some(r) = self.search_radius {
            if !(r.is_finite() && r > 0.0 && r <= crate::sim::MAX_QUANTITY) {
                return Err(ParamError::invalid(format!(
                    "planner.search_radius must be a number > 0 and at most {} (got {r})",
                    crate::sim::MAX_QUANTITY
                )));
            }
        }
        if self.diversity_low > self.diversity_high {
            return Err(ParamError::invalid(
                "planner.diversity_low must be <= planner.diversity_high",
            ));
        }
        if !(1..=16).contains(&self.via_points) {
            return Err(ParamError::invalid(format!(
                "planner.via_points must be in 1..=16 (got {})",
                self.via_points
            )));
        }
        if !(1..=64).contains(&self.spline_samples) {
            return Err(ParamError::invalid(format!(
                "planner.spline_samples must be in 1..=64 (got {})",
                self.spline_samples
            )));
        }
        Ok(())
    }
}

/// Builds a planner for one run in a world, or says why it cannot.
type Factory = fn(&World, &PlannerConfig) -> Result<Box<dyn Planner>, CreateError>;

/// Every planner by name. Add a line here to add a planner.
pub const REGISTRY: &[(&str, Factory)] = &[
    ("psofs", psofs::new),
    ("psofs+", psofs::new_plus),
    ("psoa", psoa::new),
    ("psod", psod::new),
    ("astar", |_, c| {
        Ok(Box::new(baseline::GridPlanner::new(Algorithm::AStar, c)))
    }),
    ("fringe", |_, c| {
        Ok(Box::new(baseline::GridPlanner::new(Algorithm::Fringe, c)))
    }),
    ("dstar-lite", |_, c| {
        Ok(Box::new(baseline::GridPlanner::new(
            Algorithm::DStarLite,
            c,
        )))
    }),
    ("oracle", oracle::new),
    ("dwa", dwa::new),
    ("mppi", mppi::new),
    ("psofs-fast", psofs_fast::new),
    ("pso-mpc", pso_mpc::new),
];

/// The registered planner names.
pub fn names() -> impl Iterator<Item = &'static str> {
    REGISTRY.iter().map(|(n, _)| *n)
}

/// Builds a planner by name for one run in `world`.
pub fn create(
    name: &str,
    world: &World,
    cfg: &PlannerConfig,
) -> Result<Box<dyn Planner>, CreateError> {
    match REGISTRY.iter().find(|(n, _)| *n == name) {
        Some((_, make)) => make(world, cfg),
        None => Err(CreateError::Unknown {
            name: name.to_string(),
            known: names().collect::<Vec<_>>().join(", "),
        }),
    }
}

/// Why a planner could not be built.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum CreateError {
    /// No planner of that name is registered.
    #[error("unknown planner {name:?}; expected one of {known}")]
    Unknown {
        /// The name asked for.
        name: String,
        /// The registry's names.
        known: String,
    },
    /// The oracle finds no path in the world at its clearance.
    #[error("oracle: the oracle finds no path in world {world:?} with clearance {clearance} m")]
    NoOraclePath {
        /// The world.
        world: String,
        /// `planner.oracle_clearance` (m).
        clearance: f64,
    },
}

/// Cells of an optimal grid path from the robot to the goal on the planning grid,
/// as world points (the last one the goal itself when its cell is free); endpoints
/// inside the inflated zone are moved to the nearest free cell first.
pub fn grid_path(ctx: &mut PlanContext, algo: Algorithm, slack: f64) -> Option<Vec<Point>> {
    let map = ctx.map;
    let grid = map.planning();
    let s = map.nearest_free_cell(ctx.robot.position(), 40)?;
    let t = map.nearest_free_cell(ctx.goal, 40)?;
    let r = match algo {
        Algorithm::Fringe => crate::search::fringe_search_with_slack(grid, s, t, slack),
        other => other.run(grid, s, t),
    }
    .ok()?;
    ctx.stats.grid_searches += 1;
    ctx.stats.expansions += r.expanded as u64;
    Some(cells_to_points(map, &r.path?.cells, ctx.goal))
}

/// Cell centres of a grid path, ending at `goal` when the goal lies in the last cell.
pub fn cells_to_points(map: &KnownMap, cells: &[crate::grid::Cell], goal: Point) -> Vec<Point> {
    let grid = map.planning();
    let mut pts: Vec<Point> = cells.iter().map(|c| grid.center(*c)).collect();
    if let (Some(last), Some(gc)) = (cells.last(), grid.cell_at(goal)) {
        if *last == gc {
            *pts.last_mut().expect("non-empty") = goal;
        }
    }
    pts
}

/// The farthest point along `path` (by position in the path) that `from` can see;
/// the first point if none. Every point is tried, so a plan that staircases along
/// the grid still yields its farthest visible corner.
pub fn farthest_visible(map: &KnownMap, from: Point, path: &[Point]) -> Option<Point> {
    path.iter()
        .rev()
        .find(|p| map.segment_clear(from, **p))
        .or(path.first())
        .copied()
}

/// The next turning point along `path` (a grid plan from near the robot): the
/// farthest point visible from the robot, or, when that is no real step (the robot
/// sits in the inflated zone and sees only the next cell), the farthest point
/// visible from the plan's first cell. Never a point within `min_step` of the robot,
/// which would count as reached at once.
pub fn next_turning_point(
    map: &KnownMap,
    here: Point,
    path: &[Point],
    min_step: f64,
) -> Option<Point> {
    let first = *path.first()?;
    for from in [here, first] {
        if let Some(p) = farthest_visible(map, from, path) {
            if dist(p, here) > min_step {
                return Some(p);
            }
        }
    }
    path.iter().copied().find(|p| dist(*p, here) > min_step)
}

/// Line-of-sight shortening (string pulling) on the known map: see [`shorten_by`].
pub fn shorten(map: &KnownMap, path: &[Point]) -> Vec<Point> {
    shorten_by(path, |a, b| map.segment_clear(a, b))
}

/// Line-of-sight shortening (string pulling): from each kept point, jump to the
/// farthest later point still `visible` from it. `path[0]` is kept as the start.
pub fn shorten_by(path: &[Point], visible: impl Fn(Point, Point) -> bool) -> Vec<Point> {
    let Some(&first) = path.first() else {
        return vec![];
    };
    let mut out = vec![first];
    let mut i = 0;
    while i + 1 < path.len() {
        let mut j = i + 1;
        let mut k = i + 1;
        while k < path.len() {
            if visible(path[i], path[k]) {
                j = k;
            } else if k > j + 4 {
                // A few steps past the last visible point without sight: stop looking.
                break;
            }
            k += 1;
        }
        out.push(path[j]);
        i = j;
    }
    out
}

/// A D* Lite search that lives across decisions: each call feeds it the map's
/// changes since the last one and moves its start to the robot, so it repairs its
/// previous solution instead of searching afresh.
#[derive(Default)]
pub struct IncrementalSearch {
    dstar: Option<crate::search::DStarLite>,
    goal_cell: Option<crate::grid::Cell>,
    cursor: usize,
}

impl IncrementalSearch {
    /// The current optimal grid path from the robot to the goal, as world points.
    pub fn path(&mut self, ctx: &mut PlanContext) -> Option<Vec<Point>> {
        let map = ctx.map;
        let s = map.nearest_free_cell(ctx.robot.position(), 40)?;
        let t = map.nearest_free_cell(ctx.goal, 40)?;
        match &mut self.dstar {
            Some(d) if self.goal_cell == Some(t) => {
                d.update_cells(map.changes_since(self.cursor));
                d.set_start(s).ok()?;
            }
            _ => {
                self.dstar =
                    Some(crate::search::DStarLite::new(map.planning().clone(), s, t).ok()?);
                self.goal_cell = Some(t);
            }
        }
        self.cursor = map.change_count();
        let r = self.dstar.as_mut().expect("set above").compute();
        ctx.stats.grid_searches += 1;
        ctx.stats.expansions += r.expanded as u64;
        Some(cells_to_points(map, &r.path?.cells, ctx.goal))
    }
}
