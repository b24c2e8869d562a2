//! What the service's operations take and return: the submitted experiment, the
//! views of worlds and experiments, the paging and filter parameters, and the
//! service's limits. Both transports translate to and from these.

pub use crate::job::{is_world_id, PlannerLabel, PlannerName, WorldId, WORLD_ID_PATTERN};
use crate::job::{ExperimentView, Status};
use pathlab_core::geometry::Point;
use pathlab_core::run::{Params, RunRecord};
use pathlab_core::world::World;
use serde::Serialize;

/// Limits on what one request may ask for.
#[derive(Clone, Debug)]
pub struct Limits {
    /// Largest request body (bytes).
    pub body_bytes: usize,
    /// Largest map upload (bytes): a map of [`pathlab_core::occupancy::MAX_CELLS`] cells
    /// as JSON, or its YAML and image.
    pub map_body_bytes: usize,
    /// Most runs one experiment may plan.
    pub runs_per_experiment: u64,
    /// Most runs waiting or running over all experiments.
    pub queued_runs: u64,
    /// Most synchronous plans (`POST /v1/plan`, `Planning/Plan`) and path
    /// queries computing at once.
    pub concurrent_plans: usize,
    /// Most reports (Pareto fronts, t-tests, comparison tables, BARN's report,
    /// the dashboard's pages) computing at once.
    pub concurrent_reports: usize,
    /// How long a path session waits for its client's next message, and for
    /// its client to take an answer.
    pub session_idle: std::time::Duration,
    /// The most map cells all open path sessions may hold together: each keeps
    /// its own planning grid and D* Lite state (about 30 bytes a cell).
    pub session_cells: usize,
    /// The most progress streams (SSE, gRPC Watch) open at once.
    pub streams: usize,
    /// The most drive sessions (gRPC Drive/Session) open at once: each keeps
    /// a planner and its map of the robot's region.
    pub drive_sessions: usize,
    /// How long a drive session waits for its robot's next observation, and
    /// for its client to take an answer.
    pub drive_idle: std::time::Duration,
    /// The most simulation episodes (gRPC Simulate/Episode, and each lane's
    /// of Simulate/Episodes) open at once: each keeps a simulated robot and
    /// its world.
    pub episodes: usize,
    /// How long an episode waits for its planner's next command, and for
    /// its client to take an observation.
    pub episode_idle: std::time::Duration,
    /// How long a path or drive session's stream may take to send its open
    /// message (a drive session holds its place under `drive_sessions`
    /// meanwhile).
    pub session_open: std::time::Duration,
}

impl Default for Limits {
    fn default() -> Self {
        Limits {
            body_bytes: 2 * 1024 * 1024,
            map_body_bytes: 80 * 1024 * 1024,
            runs_per_experiment: 10_000,
            queued_runs: 1_000_000,
            concurrent_plans: 16,
            concurrent_reports: 2,
            session_idle: std::time::Duration::from_secs(300),
            // About 2 GB at most.
            session_cells: 64 * 1024 * 1024,
            streams: 256,
            drive_sessions: 32,
            drive_idle: std::time::Duration::from_secs(10),
            episodes: 32,
            episode_idle: std::time::Duration::from_secs(10),
            session_open: std::time::Duration::from_secs(5),
        }
    }
}

/// A world and its id.
#[derive(Clone, Debug, PartialEq, Serialize, utoipa::ToSchema)]
pub struct WorldEntry {
    /// Id (the world's name).
    pub id: String,
    /// The world.
    pub world: World,
    /// Whether it is one of the paper's worlds, compiled in.
    pub builtin: bool,
}

/// One page of worlds: built-in ones first, then stored ones by id.
#[derive(Clone, Debug, PartialEq, Serialize, utoipa::ToSchema)]
pub struct WorldPage {
    /// The worlds.
    pub worlds: Vec<WorldEntry>,
    /// The cursor of the next page (the last id of this one), or null on the last.
    pub next: Option<String>,
}

/// A world named by id or given inline.
#[derive(Clone, Debug)]
pub enum WorldRef {
    /// A stored or built-in world's id.
    Id(String),
    /// A world in the request.
    Inline(Box<World>),
}

/// One synchronous run.
#[derive(Clone, Debug)]
pub struct PlanRequest {
    /// The world.
    pub world: WorldRef,
    /// Planner name.
    pub planner: String,
    /// Seed.
    pub seed: u64,
    /// Run index.
    pub run_index: u32,
    /// Overrides the world's start.
    pub start: Option<Point>,
    /// Overrides the world's goal.
    pub goal: Option<Point>,
    /// Parameters.
    pub params: Params,
}

/// The default and largest page of a listing.
pub const PAGE: (u32, u32) = (100, 1000);

/// Which finished runs of an experiment to list, one page at a time.
#[derive(Clone, Debug, Default)]
pub struct RunQuery {
    /// Only this world.
    pub world: Option<String>,
    /// Only this planner.
    pub planner: Option<String>,
    /// Only runs that ended so.
    pub outcome: Option<pathlab_core::run::Outcome>,
    /// Page size (default 100, at most 1000).
    pub limit: Option<u32>,
    /// The previous page's `next`.
    pub cursor: Option<String>,
    /// Include executed trajectories.
    pub trajectory: bool,
}

/// One page of runs.
#[derive(Clone, Debug, PartialEq)]
pub struct RunPage {
    /// The runs, in plan order.
    pub runs: Vec<RunRecord>,
    /// The cursor of the next page.
    pub next: Option<String>,
    /// How many finished runs pass the filters, on every page together.
    pub matched: u64,
}

/// Which experiments to list, newest first, one page at a time.
#[derive(Clone, Debug, Default)]
pub struct ExperimentQuery {
    /// Page size (default 100, at most 1000).
    pub limit: Option<u32>,
    /// The previous page's `next`.
    pub cursor: Option<String>,
    /// Only experiments in this state.
    pub status: Option<Status>,
    /// Only experiments submitted at or after this time (RFC 3339).
    pub since: Option<String>,
}

/// One page of experiments.
#[derive(Clone, Debug, PartialEq)]
pub struct ExperimentPage {
    /// The experiments, newest first.
    pub experiments: Vec<ExperimentView>,
    /// The cursor of the next page.
    pub next: Option<String>,
}

/// Which plot of an experiment, and of what.
#[derive(Clone, Debug)]
pub enum PlotRequest {
    /// Paths (or trajectories) over the map of `world`, optionally one planner's.
    Paths {
        /// World id.
        world: String,
        /// Only this planner.
        planner: Option<String>,
        /// Executed trajectories instead of turning points.
        trajectory: bool,
    },
    /// The Pareto projections of one (world, planner) group.
    Pareto {
        /// World id.
        world: String,
        /// Planner.
        planner: String,
    },
    /// Box plots of one metric per planner in one world.
    Metrics {
        /// World id.
        world: String,
        /// The metric.
        metric: pathlab_core::experiment::Metric,
    },
}
