//! Jobs: what the worker pool and the API share, below both transports. An
//! experiment as submitted ([`ExperimentSpec`]), where it is in its life
//! ([`Status`]), and the spec's stored form ([`stored`]), which has a versioned
//! serde shape of its own.

pub mod stored;

use pathlab_core::profile::RobotProfile;
use pathlab_core::run::Params;
use serde::{Deserialize, Serialize};

/// Why a spec is refused or cannot be read back.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum SpecError {
    /// A parameter is wrong.
    #[error(transparent)]
    Params(#[from] pathlab_core::param::ParamError),
    /// A stored spec does not read (the database was edited by hand or damaged).
    #[error("{0}")]
    Stored(String),
}

/// The schema of a planner's name: one of the registry's names.
pub struct PlannerName;

impl utoipa::PartialSchema for PlannerName {
    fn schema() -> utoipa::openapi::RefOr<utoipa::openapi::schema::Schema> {
        use utoipa::openapi::schema::{ObjectBuilder, Type};
        ObjectBuilder::new()
            .schema_type(Type::String)
            .enum_values(Some(pathlab_core::planners::names()))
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

/// The schema of a planner in a query or a result: a registry planner's name,
/// or an external planner's label ([`PLANNER_LABEL_PATTERN`]).
pub struct PlannerLabel;

/// The pattern an external planner's label matches (every registry name
/// does too).
pub const PLANNER_LABEL_PATTERN: &str = "^[A-Za-z0-9][A-Za-z0-9._+-]{0,63}$";

/// Whether `s` matches [`PLANNER_LABEL_PATTERN`].
pub fn is_planner_label(s: &str) -> bool {
    (1..=64).contains(&s.len())
        && s.chars()
            .all(|c| c.is_ascii_alphanumeric() || matches!(c, '.' | '_' | '+' | '-'))
        && s.chars().next().is_some_and(|c| c.is_ascii_alphanumeric())
}

impl utoipa::PartialSchema for PlannerLabel {
    fn schema() -> utoipa::openapi::RefOr<utoipa::openapi::schema::Schema> {
        use utoipa::openapi::schema::{ObjectBuilder, Type};
        ObjectBuilder::new()
            .schema_type(Type::String)
            .pattern(Some(PLANNER_LABEL_PATTERN))
            .description(Some(
                "A planner of the registry, or an external planner's label (ExperimentSpec.external)",
            ))
            .into()
    }
}

impl utoipa::ToSchema for PlannerLabel {
    fn name() -> std::borrow::Cow<'static, str> {
        "PlannerLabel".into()
    }
}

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
    /// (Empty only beside `external`.)
    #[schema(value_type = Vec<PlannerName>)]
    #[serde(default)]
    pub planners: Vec<String>,
    /// Runs per (world, planner); worlds x planners x runs may not pass the
    /// server's limit per experiment.
    #[serde(
        default = "default_runs",
        deserialize_with = "pathlab_core::integral::unsigned"
    )]
    #[schema(minimum = 1, maximum = 10000, default = 20)]
    pub runs: u32,
    /// The experiment seed.
    #[serde(
        default = "default_seed",
        deserialize_with = "pathlab_core::integral::unsigned"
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
        deserialize_with = "pathlab_core::integral::optional_u64_list"
    )]
    #[schema(min_items = 1, max_items = 100, nullable = false)]
    pub seeds: Option<Vec<u64>>,
    /// The robot whose figures `params` starts from (docs/robots.md, docs/barn.md): its footprint,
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
    #[serde(default, deserialize_with = "pathlab_core::integral::unsigned")]
    #[schema(minimum = 0, maximum = 100, default = 0)]
    pub priority: u32,
    /// Planners of `planners` that pathlab does not run: labels of the
    /// client's choosing (not registry names), whose runs wait for simulation
    /// episodes (gRPC `pathlab.v1.Simulate`, docs/simulate-stream.md) to fill
    /// them, each run the one pathlab's own planners' run of that index is
    /// beside. The experiment is done when every run, theirs too, is stored.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    #[schema(value_type = Vec<PlannerLabel>, max_items = 16)]
    pub external: Vec<String>,
}

/// An [`ExperimentSpec`] as it arrives: `params` still as JSON, since its fields
/// default to the robot's and the robot is only known once the whole body is read.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct SpecInput {
    worlds: Vec<String>,
    #[serde(default)]
    planners: Vec<String>,
    #[serde(
        default = "default_runs",
        deserialize_with = "pathlab_core::integral::unsigned"
    )]
    runs: u32,
    #[serde(
        default = "default_seed",
        deserialize_with = "pathlab_core::integral::unsigned"
    )]
    seed: u64,
    #[serde(
        default,
        deserialize_with = "pathlab_core::integral::optional_u64_list"
    )]
    seeds: Option<Vec<u64>>,
    #[serde(default)]
    robot: RobotProfile,
    #[serde(default)]
    params: Option<serde_json::Value>,
    #[serde(default, deserialize_with = "pathlab_core::integral::unsigned")]
    priority: u32,
    #[serde(default)]
    external: Vec<String>,
}

impl TryFrom<SpecInput> for ExperimentSpec {
    type Error = SpecError;

    fn try_from(s: SpecInput) -> Result<Self, SpecError> {
        let params = match &s.params {
            None => s.robot.params(),
            Some(overrides) => s
                .robot
                .params_under(overrides, "params")
                .map_err(SpecError::Params)?,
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
            external: s.external,
        })
    }
}

impl ExperimentSpec {
    /// `runs` runs per (world, planner), every other field at its default (seed
    /// 1, the Burger and its parameters, priority 0).
    pub fn new(worlds: Vec<String>, planners: Vec<String>, runs: u32) -> Self {
        ExperimentSpec {
            worlds,
            planners,
            runs,
            seed: default_seed(),
            seeds: None,
            robot: RobotProfile::default(),
            params: RobotProfile::default().params(),
            priority: 0,
            external: Vec::new(),
        }
    }

    /// Every planner the experiment compares: pathlab's, then the external
    /// ones. The summaries list them in this order.
    pub fn all_planners(&self) -> Vec<String> {
        self.planners
            .iter()
            .chain(&self.external)
            .cloned()
            .collect()
    }

    /// The experiment this spec asks for, over `worlds` (its worlds, resolved;
    /// its planners [`all_planners`](Self::all_planners)).
    pub fn experiment(
        &self,
        worlds: Vec<pathlab_core::world::World>,
    ) -> pathlab_core::experiment::Experiment {
        pathlab_core::experiment::Experiment {
            worlds,
            planners: self.all_planners(),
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

/// An experiment's lifecycle state.
#[derive(
    Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize, utoipa::ToSchema,
)]
#[serde(rename_all = "snake_case")]
pub enum Status {
    /// No run claimed yet.
    Queued,
    /// Some runs claimed, not all finished.
    Running,
    /// Every run finished with a record.
    Done,
    /// Every run finished, and at least one with an error.
    Failed,
    /// Cancelled before it finished.
    Cancelled,
}

impl Status {
    /// The status's name, as in the APIs.
    pub fn name(self) -> &'static str {
        pathlab_core::names::serde_name(&self)
    }

    /// Whether nothing more will happen to the experiment.
    pub fn is_final(self) -> bool {
        matches!(self, Status::Done | Status::Failed | Status::Cancelled)
    }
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

    /// What a progress event says of it.
    pub fn progress_event(&self) -> ProgressEvent {
        ProgressEvent {
            id: self.id.clone(),
            status: self.status,
            progress: self.progress,
        }
    }
}

/// One progress event (SSE `progress`/`end`, gRPC `Watch`): which experiment,
/// where it is, its counts. Small on purpose: a watcher of a 10,000-run
/// experiment gets an event per run, and the spec, which never changes, is
/// read once from the experiment itself.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, utoipa::ToSchema)]
pub struct ProgressEvent {
    /// Experiment id.
    pub id: String,
    /// Where it is in its life.
    pub status: Status,
    /// Run counts.
    pub progress: Progress,
}

impl ProgressEvent {
    /// Whether this is the last event (nothing more will happen).
    pub fn is_final(&self) -> bool {
        self.status.is_final()
    }
}
