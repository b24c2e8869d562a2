//! What the service's operations take and return: the submitted experiment, the
//! views of worlds and experiments, the paging and filter parameters, and the
//! service's limits. Both transports translate to and from these.

use crate::geometry::Point;
use crate::import::sdf::PoseSource;
use crate::profile::RobotProfile;
use crate::run::{Params, RunRecord};
use crate::store::Status;
use crate::world::World;
use serde::{Deserialize, Serialize};

/// Limits on what one request may ask for.
#[derive(Clone, Debug)]
pub struct Limits {
    /// Largest request body (bytes).
    pub body_bytes: usize,
    /// Largest map upload (bytes): a map of [`crate::occupancy::MAX_CELLS`] cells
    /// as JSON, or its YAML and image.
    pub map_body_bytes: usize,
    /// Most runs one experiment may plan.
    pub runs_per_experiment: u64,
    /// Most runs waiting or running over all experiments.
    pub queued_runs: u64,
    /// Most synchronous plans (`POST /v1/plan`, `Planning/Plan`) computing at once.
    pub concurrent_plans: usize,
    /// How long a path session waits for its client's next message.
    pub session_idle: std::time::Duration,
}

impl Default for Limits {
    fn default() -> Self {
        Limits {
            body_bytes: 2 * 1024 * 1024,
            map_body_bytes: 80 * 1024 * 1024,
            runs_per_experiment: 10_000,
            queued_runs: 1_000_000,
            concurrent_plans: 16,
            session_idle: std::time::Duration::from_secs(300),
        }
    }
}

/// The schema of a planner's name: one of the registry's names.
pub struct PlannerName;

impl utoipa::PartialSchema for PlannerName {
    fn schema() -> utoipa::openapi::RefOr<utoipa::openapi::schema::Schema> {
        use utoipa::openapi::schema::{ObjectBuilder, Type};
        ObjectBuilder::new()
            .schema_type(Type::String)
            .enum_values(Some(crate::planners::names()))
            .description(Some("A planner of the registry"))
            .into()
    }
}

impl utoipa::ToSchema for PlannerName {
    fn name() -> std::borrow::Cow<'static, str> {
        "PlannerName".into()
    }
}

/// The schema of a world id: a world's name (1 to 64 letters, digits, `.`, `_`,
/// `-`, starting with a letter or digit).
pub struct WorldId;

/// The pattern every world name (and so every world id) matches.
pub const WORLD_ID_PATTERN: &str = "^[A-Za-z0-9][A-Za-z0-9._-]{0,63}$";

/// Whether `s` matches [`WORLD_ID_PATTERN`].
pub fn is_world_id(s: &str) -> bool {
    (1..=64).contains(&s.len())
        && s.chars()
            .all(|c| c.is_ascii_alphanumeric() || matches!(c, '.' | '_' | '-'))
        && s.chars().next().is_some_and(|c| c.is_ascii_alphanumeric())
}

impl utoipa::PartialSchema for WorldId {
    fn schema() -> utoipa::openapi::RefOr<utoipa::openapi::schema::Schema> {
        use utoipa::openapi::schema::{ObjectBuilder, Type};
        ObjectBuilder::new()
            .schema_type(Type::String)
            .pattern(Some(WORLD_ID_PATTERN))
            .description(Some("A world's id: its name"))
            .into()
    }
}

impl utoipa::ToSchema for WorldId {
    fn name() -> std::borrow::Cow<'static, str> {
        "WorldId".into()
    }
}

/// An experiment as submitted: what `POST /v1/experiments` takes and what the store
/// keeps as the experiment's spec.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
#[serde(deny_unknown_fields, try_from = "SpecInput")]
pub struct ExperimentSpec {
    /// World ids, each once.
    #[schema(value_type = Vec<WorldId>, min_items = 1)]
    pub worlds: Vec<String>,
    /// Planner names, each once.
    #[schema(value_type = Vec<PlannerName>, min_items = 1)]
    pub planners: Vec<String>,
    /// Runs per (world, planner); worlds x planners x runs may not pass the
    /// server's limit per experiment.
    #[serde(
        default = "default_runs",
        deserialize_with = "crate::integral::unsigned"
    )]
    #[schema(minimum = 1, maximum = 10000, default = 20)]
    pub runs: u32,
    /// The experiment seed.
    #[serde(
        default = "default_seed",
        deserialize_with = "crate::integral::unsigned"
    )]
    #[schema(minimum = 0, maximum = 18446744073709551615_u64, default = 1)]
    pub seed: u64,
    /// Several seeds instead of `seed` (which is then not used): the experiment
    /// is repeated once per seed, `runs` runs per (world, planner) each, numbered
    /// through the seeds in order (run `k * runs + i` is run `i` of `seeds[k]`),
    /// and `/stats` reports how stable each verdict is across the seeds.
    #[serde(
        default,
        skip_serializing_if = "Option::is_none",
        deserialize_with = "crate::integral::optional_u64_list"
    )]
    #[schema(min_items = 1, max_items = 100, nullable = false)]
    pub seeds: Option<Vec<u64>>,
    /// The robot whose figures `params` starts from (SPEC §2, §5): its footprint,
    /// limits, LiDAR and margin; `params` then overrides any of them. Stored with
    /// the parameters it resolved to.
    #[serde(default)]
    pub robot: RobotProfile,
    /// Simulation and planner parameters, each field defaulting to the robot's
    /// (the Burger's are the paper's).
    #[serde(default)]
    pub params: Params,
    /// Scheduling priority, 0 to 100: workers take runs of the open experiment
    /// with the highest priority first, and take turns among experiments of
    /// equal priority (round-robin).
    #[serde(default, deserialize_with = "crate::integral::unsigned")]
    #[schema(minimum = 0, maximum = 100, default = 0)]
    pub priority: u32,
}

/// An [`ExperimentSpec`] as it arrives: `params` still as JSON, since its fields
/// default to the robot's and the robot is only known once the whole body is read.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct SpecInput {
    worlds: Vec<String>,
    planners: Vec<String>,
    #[serde(
        default = "default_runs",
        deserialize_with = "crate::integral::unsigned"
    )]
    runs: u32,
    #[serde(
        default = "default_seed",
        deserialize_with = "crate::integral::unsigned"
    )]
    seed: u64,
    #[serde(default, deserialize_with = "crate::integral::optional_u64_list")]
    seeds: Option<Vec<u64>>,
    #[serde(default)]
    robot: RobotProfile,
    #[serde(default)]
    params: Option<serde_json::Value>,
    #[serde(default, deserialize_with = "crate::integral::unsigned")]
    priority: u32,
}

impl TryFrom<SpecInput> for ExperimentSpec {
    type Error = String;

    fn try_from(s: SpecInput) -> Result<Self, String> {
        let params = match &s.params {
            None => s.robot.params(),
            Some(overrides) => s.robot.params_under(overrides, "params")?,
        };
        Ok(ExperimentSpec {
            worlds: s.worlds,
            planners: s.planners,
            runs: s.runs,
            seed: s.seed,
            seeds: s.seeds,
            robot: s.robot,
            params,
            priority: s.priority,
        })
    }
}

impl ExperimentSpec {
    /// The experiment this spec asks for, over `worlds` (its worlds, resolved).
    pub fn experiment(&self, worlds: Vec<crate::world::World>) -> crate::experiment::Experiment {
        crate::experiment::Experiment {
            worlds,
            planners: self.planners.clone(),
            runs: self.runs,
            seed: self.seed,
            seeds: self.seeds.clone().unwrap_or_default(),
            params: self.params.clone(),
        }
    }
}

/// The highest [`ExperimentSpec::priority`].
pub const MAX_PRIORITY: u32 = 100;

fn default_runs() -> u32 {
    20
}

fn default_seed() -> u64 {
    1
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

/// Planned, finished and failed runs.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, utoipa::ToSchema)]
pub struct Progress {
    /// Runs planned.
    pub planned: u64,
    /// Runs finished with a record.
    pub done: u64,
    /// Runs finished with an error.
    pub failed: u64,
}

/// A failed run and why.
#[derive(Clone, Debug, PartialEq, Serialize, utoipa::ToSchema)]
pub struct RunFailure {
    /// World.
    pub world: String,
    /// Planner.
    pub planner: String,
    /// Run index.
    pub run_index: u32,
    /// The error.
    pub error: String,
}

/// An experiment as the APIs show it.
#[derive(Clone, Debug, PartialEq, Serialize, utoipa::ToSchema)]
pub struct ExperimentView {
    /// Id.
    pub id: String,
    /// Where it is in its life.
    pub status: Status,
    /// Run counts.
    pub progress: Progress,
    /// What was submitted, with the parameters in full.
    pub spec: ExperimentSpec,
    /// Submission time (UTC, RFC 3339).
    pub created_at: String,
    /// When the first run started.
    pub started_at: Option<String>,
    /// When the last run finished.
    pub finished_at: Option<String>,
    /// When it was cancelled.
    pub cancelled_at: Option<String>,
    /// The first failed runs, if any.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub failures: Vec<RunFailure>,
}

impl ExperimentView {
    /// Whether nothing more will happen to it.
    pub fn is_final(&self) -> bool {
        self.status.is_final()
    }
}

/// Options for importing an SDF world.
#[derive(Clone, Debug, Default)]
pub struct SdfImport {
    /// World name (default: the SDF world's).
    pub name: Option<String>,
    /// Start (default: the paper's).
    pub start: Option<Point>,
    /// Goal (default: the paper's).
    pub goal: Option<Point>,
    /// Which poses place the models.
    pub poses: PoseSource,
    /// A benchmark's start, goal, bounds and obstacle rule (`barn`).
    pub preset: Option<crate::import::sdf::Preset>,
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

/// A metric of the box plots.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize, utoipa::ToSchema)]
#[serde(rename_all = "snake_case")]
pub enum PlotMetric {
    /// Path length.
    Length,
    /// Smoothness.
    Smoothness,
    /// Safety (the clearance in the exact set).
    Safety,
}

impl PlotMetric {
    /// The metric's name, as `plots` knows it.
    pub fn name(self) -> &'static str {
        match self {
            PlotMetric::Length => "length",
            PlotMetric::Smoothness => "smoothness",
            PlotMetric::Safety => "safety",
        }
    }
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
        metric: PlotMetric,
    },
}
