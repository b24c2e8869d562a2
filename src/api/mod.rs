//! The service's operations, shared by both transports: [`http`] (axum, REST under
//! `/v1`) and [`grpc`] (tonic). Each transport only decodes its request, calls one
//! [`Service`] method, and encodes the answer; an [`ApiError`] carries the kind
//! that each transport maps to its own status (HTTP status or gRPC code).
//!
//! Validation lives here, once: world and experiment checks come from the core
//! (`World::validate`, `Experiment::validate`), the service adds its limits.

pub mod dashboard;
pub mod grpc;
pub mod http;

use crate::burger::FOOTPRINT_RADIUS;
use crate::experiment::{pareto_fronts, ttests, Experiment, Front, MetricSet, TTests};
use crate::geometry::Point;
use crate::import::sdf;
use crate::metrics::Metrics;
use crate::run::{Params, RunRecord};
use crate::store::{CancelOutcome, ExperimentRow, RunFilter, Store, StoreError, WorldInsert};
use crate::worker::{ExperimentSpec, Signals};
use crate::world::{self, World};
use serde::Serialize;
use std::sync::atomic::Ordering;

/// What kind of failure an [`ApiError`] is; each transport maps it to a status.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ErrorKind {
    /// The request cannot be parsed (malformed JSON, bad query).
    BadRequest,
    /// A bearer token is required and was missing or wrong.
    Unauthorized,
    /// No such world, experiment or route.
    NotFound,
    /// The request contradicts what is stored.
    Conflict,
    /// The request body is over the size limit.
    TooLarge,
    /// The body's media type is not accepted.
    UnsupportedMediaType,
    /// The request parses but describes an invalid world, job or path.
    Invalid,
    /// The queue cannot take that many more runs now.
    QueueFull,
    /// The server is shutting down.
    Unavailable,
    /// Something failed on the server's side.
    Internal,
}

impl ErrorKind {
    /// The kind's name in error bodies.
    pub fn code(self) -> &'static str {
        match self {
            ErrorKind::BadRequest => "bad_request",
            ErrorKind::Unauthorized => "unauthorized",
            ErrorKind::NotFound => "not_found",
            ErrorKind::Conflict => "conflict",
            ErrorKind::TooLarge => "too_large",
            ErrorKind::UnsupportedMediaType => "unsupported_media_type",
            ErrorKind::Invalid => "invalid",
            ErrorKind::QueueFull => "queue_full",
            ErrorKind::Unavailable => "unavailable",
            ErrorKind::Internal => "internal",
        }
    }
}

/// A failed request: its kind and a message that names what was wrong.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("{message}")]
pub struct ApiError {
    /// The kind.
    pub kind: ErrorKind,
    /// What was wrong.
    pub message: String,
}

impl ApiError {
    /// An error of `kind`.
    pub fn new(kind: ErrorKind, message: impl Into<String>) -> Self {
        ApiError {
            kind,
            message: message.into(),
        }
    }

    fn invalid(message: impl Into<String>) -> Self {
        ApiError::new(ErrorKind::Invalid, message)
    }

    fn not_found(message: impl Into<String>) -> Self {
        ApiError::new(ErrorKind::NotFound, message)
    }

    fn bad_request(message: impl Into<String>) -> Self {
        ApiError::new(ErrorKind::BadRequest, message)
    }
}

impl From<StoreError> for ApiError {
    fn from(e: StoreError) -> Self {
        tracing::error!(error = %e, "store failure");
        ApiError::new(ErrorKind::Internal, format!("the store failed: {e}"))
    }
}

/// Limits on what one request may ask for.
#[derive(Clone, Debug)]
pub struct Limits {
    /// Largest request body (bytes).
    pub body_bytes: usize,
    /// Most runs one experiment may plan.
    pub runs_per_experiment: u64,
    /// Most runs waiting or running over all experiments.
    pub queued_runs: u64,
    /// Most synchronous plans (`POST /v1/plan`, `Planning/Plan`) computing at once.
    pub concurrent_plans: usize,
}

impl Default for Limits {
    fn default() -> Self {
        Limits {
            body_bytes: 2 * 1024 * 1024,
            runs_per_experiment: 10_000,
            queued_runs: 1_000_000,
            concurrent_plans: 16,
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
    /// queued, running, done, failed or cancelled.
    pub status: &'static str,
    /// Run counts.
    pub progress: Progress,
    /// What was submitted, with the parameters in full.
    pub spec: ExperimentSpec,
    /// Submission time (UTC).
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
        matches!(self.status, "done" | "failed" | "cancelled")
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
    /// `state` (default) or `model`.
    pub poses: Option<String>,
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

/// One page of runs.
#[derive(Clone, Debug, PartialEq)]
pub struct RunPage {
    /// The runs, in plan order.
    pub runs: Vec<RunRecord>,
    /// The cursor of the next page.
    pub next: Option<String>,
}

/// The default and largest page of runs.
pub const RUN_PAGE: (u32, u32) = (100, 1000);

/// The service: store, signals and limits.
#[derive(Clone, Debug)]
pub struct Service {
    store: Store,
    signals: Signals,
    plans: std::sync::Arc<tokio::sync::Semaphore>,
    /// Request limits.
    pub limits: Limits,
    /// The bearer token mutating requests must carry, if set.
    pub token: Option<String>,
}

impl Service {
    /// A service over `store`.
    pub fn new(store: Store, signals: Signals, limits: Limits, token: Option<String>) -> Self {
        Service {
            store,
            signals,
            plans: std::sync::Arc::new(tokio::sync::Semaphore::new(limits.concurrent_plans)),
            limits,
            token,
        }
    }

    /// Whether the server is shutting down.
    pub fn shutting_down(&self) -> bool {
        *self.signals.shutdown.borrow()
    }

    /// A receiver that changes when shutdown starts.
    pub fn shutdown_signal(&self) -> tokio::sync::watch::Receiver<bool> {
        self.signals.shutdown.clone()
    }

    /// Workers executing a run now.
    pub fn busy_workers(&self) -> usize {
        self.signals.busy.load(Ordering::SeqCst)
    }

    /// Checks a presented bearer token (`None`: none presented).
    pub fn authorize(&self, presented: Option<&str>) -> Result<(), ApiError> {
        let Some(expected) = &self.token else {
            return Ok(());
        };
        match presented {
            Some(p) if constant_time_eq(p.as_bytes(), expected.as_bytes()) => Ok(()),
            Some(_) => Err(ApiError::new(
                ErrorKind::Unauthorized,
                "the bearer token is wrong",
            )),
            None => Err(ApiError::new(
                ErrorKind::Unauthorized,
                "this server needs a bearer token on every mutating request \
                 (Authorization: Bearer <token>)",
            )),
        }
    }

    /// Refuses new work once shutdown has started.
    pub fn accepting(&self) -> Result<(), ApiError> {
        if self.shutting_down() {
            return Err(ApiError::new(
                ErrorKind::Unavailable,
                "the server is shutting down",
            ));
        }
        Ok(())
    }

    /// The Prometheus text exposition.
    pub async fn metrics_text(&self) -> Result<String, ApiError> {
        let queued = self.store.queued_runs().await?;
        Ok(self.signals.telemetry.render(queued, self.busy_workers()))
    }

    /// The telemetry, for the transports' request counters.
    pub fn telemetry(&self) -> &crate::telemetry::Telemetry {
        &self.signals.telemetry
    }

    /// Whether the store answers.
    pub async fn ready(&self) -> Result<(), ApiError> {
        self.accepting()?;
        self.store.queued_runs().await?;
        Ok(())
    }

    // ---- worlds ----

    /// Validates and stores a world under its name.
    pub async fn create_world(&self, world: World) -> Result<(bool, WorldEntry), ApiError> {
        self.accepting()?;
        check_world(&world)?;
        let id = world.name.clone();
        if let Some(builtin) = world::builtin(&id) {
            return if builtin == world {
                Ok((false, entry(id, world, true)))
            } else {
                Err(ApiError::new(
                    ErrorKind::Conflict,
                    format!("{id:?} is a built-in world's name; give the world another name"),
                ))
            };
        }
        match self.store.insert_world(&id, &world).await? {
            WorldInsert::Created => Ok((true, entry(id, world, false))),
            WorldInsert::Unchanged => Ok((false, entry(id, world, false))),
            WorldInsert::Conflict => Err(ApiError::new(
                ErrorKind::Conflict,
                format!(
                    "a different world named {id:?} is already stored; worlds are immutable, \
                     give this one another name"
                ),
            )),
        }
    }

    /// Parses a Gazebo SDF world.
    pub fn import_sdf(&self, text: &str, o: &SdfImport) -> Result<World, ApiError> {
        let defaults = sdf::SdfOptions::default();
        let poses = match o.poses.as_deref() {
            None | Some("") | Some("state") => sdf::PoseSource::State,
            Some("model") => sdf::PoseSource::Model,
            Some(other) => {
                return Err(ApiError::bad_request(format!(
                    "poses {other:?} must be \"state\" or \"model\""
                )))
            }
        };
        let opts = sdf::SdfOptions {
            name: o.name.clone(),
            start: o.start.unwrap_or(defaults.start),
            goal: o.goal.unwrap_or(defaults.goal),
            poses,
            ..defaults
        };
        sdf::import_sdf(text, &opts).map_err(|e| ApiError::invalid(format!("SDF world: {e}")))
    }

    /// A world by id.
    pub async fn world(&self, id: &str) -> Result<WorldEntry, ApiError> {
        if let Some(w) = world::builtin(id) {
            return Ok(entry(id.to_string(), w, true));
        }
        match self.store.world(id).await? {
            Some(w) => Ok(entry(id.to_string(), w, false)),
            None => Err(ApiError::not_found(format!("no world with id {id:?}"))),
        }
    }

    /// Built-in worlds, then stored ones.
    pub async fn worlds(&self) -> Result<Vec<WorldEntry>, ApiError> {
        let mut out: Vec<WorldEntry> = world::builtin_names()
            .map(|n| entry(n.to_string(), world::builtin(n).expect("built in"), true))
            .collect();
        for (id, w) in self.store.worlds().await? {
            out.push(entry(id, w, false));
        }
        Ok(out)
    }

    async fn resolve(&self, r: WorldRef) -> Result<World, ApiError> {
        match r {
            WorldRef::Id(id) => Ok(self.world(&id).await?.world),
            WorldRef::Inline(w) => {
                check_world(&w)?;
                Ok(*w)
            }
        }
    }

    // ---- experiments ----

    /// Validates an experiment, stores it with all its runs pending, wakes the
    /// workers.
    pub async fn submit(&self, spec: ExperimentSpec) -> Result<ExperimentView, ApiError> {
        self.accepting()?;
        let mut worlds = Vec::with_capacity(spec.worlds.len());
        for (i, id) in spec.worlds.iter().enumerate() {
            if spec.worlds[..i].contains(id) {
                return Err(ApiError::invalid(format!(
                    "worlds[{i}] {id:?} is listed twice"
                )));
            }
            match self.world(id).await {
                Ok(e) => worlds.push(e.world),
                Err(e) if e.kind == ErrorKind::NotFound => {
                    return Err(ApiError::invalid(format!(
                        "worlds[{i}]: no world with id {id:?} (GET /v1/worlds lists them)"
                    )))
                }
                Err(e) => return Err(e),
            }
        }
        for (i, p) in spec.planners.iter().enumerate() {
            if spec.planners[..i].contains(p) {
                return Err(ApiError::invalid(format!(
                    "planners[{i}] {p:?} is listed twice"
                )));
            }
        }
        let total = spec.worlds.len() as u64 * spec.planners.len() as u64 * u64::from(spec.runs);
        if total > self.limits.runs_per_experiment {
            return Err(ApiError::invalid(format!(
                "worlds x planners x runs = {total} runs; the limit per experiment is {}",
                self.limits.runs_per_experiment
            )));
        }
        let experiment = Experiment {
            worlds,
            planners: spec.planners.clone(),
            runs: spec.runs,
            seed: spec.seed,
            params: spec.params.clone(),
        };
        experiment
            .validate()
            .map_err(|e| ApiError::invalid(e.to_string()))?;
        let runs: Vec<(String, String, u32)> = experiment
            .slots()
            .iter()
            .map(|s| {
                (
                    experiment.worlds[s.world].name.clone(),
                    experiment.planners[s.planner].clone(),
                    s.run_index,
                )
            })
            .collect();
        let id = new_id();
        let spec_json = serde_json::to_string(&spec).expect("specs serialise");
        let worlds_json = serde_json::to_string(&experiment.worlds).expect("worlds serialise");
        if let Err(queued) = self
            .store
            .insert_experiment(
                &id,
                &spec_json,
                &worlds_json,
                &runs,
                self.limits.queued_runs,
            )
            .await?
        {
            return Err(ApiError::new(
                ErrorKind::QueueFull,
                format!(
                    "the queue holds {queued} runs; {} more would pass its limit of {}; \
                     try again when some have finished",
                    runs.len(),
                    self.limits.queued_runs
                ),
            ));
        }
        tracing::info!(experiment = %id, runs = runs.len(), "experiment submitted");
        self.signals.wake.notify_waiters();
        self.experiment(&id).await
    }

    /// An experiment's status and progress.
    pub async fn experiment(&self, id: &str) -> Result<ExperimentView, ApiError> {
        let row = self
            .store
            .experiment(id)
            .await?
            .ok_or_else(|| ApiError::not_found(format!("no experiment with id {id:?}")))?;
        let failures = if row.failed > 0 {
            self.store
                .run_errors(id, 10)
                .await?
                .into_iter()
                .map(|(c, error)| RunFailure {
                    world: c.world,
                    planner: c.planner,
                    run_index: c.run_index,
                    error,
                })
                .collect()
        } else {
            Vec::new()
        };
        view(row, failures)
    }

    /// Every experiment, newest first.
    pub async fn experiments(&self) -> Result<Vec<ExperimentView>, ApiError> {
        self.store
            .experiments()
            .await?
            .into_iter()
            .map(|r| view(r, Vec::new()))
            .collect()
    }

    /// Cancels an unfinished experiment.
    pub async fn cancel(&self, id: &str) -> Result<ExperimentView, ApiError> {
        self.accepting()?;
        match self.store.cancel(id).await? {
            CancelOutcome::Cancelled => {
                tracing::info!(experiment = %id, "experiment cancelled");
                let _ = self.signals.progress.send(id.to_string());
                self.experiment(id).await
            }
            CancelOutcome::NotFound => {
                Err(ApiError::not_found(format!("no experiment with id {id:?}")))
            }
            CancelOutcome::AlreadyFinal => {
                let v = self.experiment(id).await?;
                Err(ApiError::new(
                    ErrorKind::Conflict,
                    format!("experiment {id} is already {}", v.status),
                ))
            }
        }
    }

    /// The experiment now, then each time it changes, until it is final or the
    /// server shuts down.
    pub async fn watch(
        &self,
        id: &str,
    ) -> Result<impl futures_core::Stream<Item = ExperimentView> + Send + 'static, ApiError> {
        // Subscribe before the first read, so that no change falls between them.
        let mut changes = self.signals.progress.subscribe();
        let first = self.experiment(id).await?;
        let service = self.clone();
        let id = id.to_string();
        let mut shutdown = self.signals.shutdown.clone();
        Ok(async_stream::stream! {
            let mut last = first.clone();
            yield first;
            while !last.is_final() && !*shutdown.borrow() {
                tokio::select! {
                    msg = changes.recv() => match msg {
                        Ok(changed) if changed != id => continue,
                        Ok(_) | Err(tokio::sync::broadcast::error::RecvError::Lagged(_)) => {}
                        Err(tokio::sync::broadcast::error::RecvError::Closed) => break,
                    },
                    _ = shutdown.changed() => break,
                }
                match service.experiment(&id).await {
                    Ok(now) if now != last => {
                        last = now.clone();
                        yield now;
                    }
                    Ok(_) => {}
                    Err(_) => break,
                }
            }
        })
    }

    /// One page of an experiment's finished runs.
    pub async fn runs(
        &self,
        id: &str,
        world: Option<String>,
        planner: Option<String>,
        limit: Option<u32>,
        cursor: Option<&str>,
        trajectory: bool,
    ) -> Result<RunPage, ApiError> {
        self.experiment(id).await?;
        let limit = limit.unwrap_or(RUN_PAGE.0);
        if limit == 0 || limit > RUN_PAGE.1 {
            return Err(ApiError::bad_request(format!(
                "limit {limit} must be between 1 and {}",
                RUN_PAGE.1
            )));
        }
        let after = match cursor {
            None | Some("") => None,
            Some(c) => Some(c.parse::<i64>().ok().filter(|v| *v >= 0).ok_or_else(|| {
                ApiError::bad_request(format!("cursor {c:?} is not a cursor this server gave out"))
            })?),
        };
        let filter = RunFilter {
            world,
            planner,
            after,
            limit: Some(limit + 1),
            trajectory,
        };
        let mut rows = self.store.runs(id, &filter).await?;
        let next = if rows.len() > limit as usize {
            rows.truncate(limit as usize);
            rows.last().map(|(rowid, _)| rowid.to_string())
        } else {
            None
        };
        Ok(RunPage {
            runs: rows.into_iter().map(|(_, r)| r).collect(),
            next,
        })
    }

    /// Every finished run of an experiment, without trajectories.
    pub async fn all_runs(&self, id: &str) -> Result<Vec<RunRecord>, ApiError> {
        self.experiment(id).await?;
        Ok(self
            .store
            .runs(id, &RunFilter::default())
            .await?
            .into_iter()
            .map(|(_, r)| r)
            .collect())
    }

    /// The worlds an experiment runs in, as they were at submission.
    pub async fn experiment_worlds(&self, id: &str) -> Result<Vec<World>, ApiError> {
        self.store
            .experiment_worlds(id)
            .await?
            .ok_or_else(|| ApiError::not_found(format!("no experiment with id {id:?}")))
    }

    /// Pareto fronts over the finished runs.
    pub async fn pareto(&self, id: &str, metrics: Option<&str>) -> Result<Vec<Front>, ApiError> {
        let set = metric_set(metrics)?;
        Ok(pareto_fronts(&self.all_runs(id).await?, set))
    }

    /// t-tests over the finished runs, `reference` (default: psofs if it ran, else
    /// the first planner) against each other planner.
    pub async fn ttests(
        &self,
        id: &str,
        metrics: Option<&str>,
        reference: Option<&str>,
    ) -> Result<TTests, ApiError> {
        let set = metric_set(metrics)?;
        let spec = self.experiment(id).await?.spec;
        let reference = match reference {
            Some(r) if !r.is_empty() => r.to_string(),
            _ if spec.planners.iter().any(|p| p == "psofs") => "psofs".to_string(),
            _ => spec.planners[0].clone(),
        };
        if !spec.planners.contains(&reference) {
            return Err(ApiError::bad_request(format!(
                "reference {reference:?} is not among the experiment's planners ({})",
                spec.planners.join(", ")
            )));
        }
        Ok(ttests(&self.all_runs(id).await?, set, &reference, 0.05))
    }

    // ---- planning ----

    /// One run, now.
    pub async fn plan(&self, req: PlanRequest) -> Result<RunRecord, ApiError> {
        self.accepting()?;
        let mut world = self.resolve(req.world).await?;
        if let Some(s) = req.start {
            world.start = s;
        }
        if let Some(g) = req.goal {
            world.goal = g;
        }
        check_world(&world)?;
        req.params
            .validate()
            .map_err(|e| ApiError::invalid(format!("params: {e}")))?;
        if !crate::planners::names().any(|n| n == req.planner) {
            return Err(ApiError::invalid(format!(
                "planner {:?} is not a planner; expected one of {}",
                req.planner,
                crate::planners::names().collect::<Vec<_>>().join(", ")
            )));
        }
        // A bounded number of plans compute at once; more are refused, not queued, so
        // that a caller learns at once that the server is saturated.
        let permit = self.plans.clone().try_acquire_owned().map_err(|_| {
            ApiError::new(
                ErrorKind::QueueFull,
                format!(
                    "{} plans are computing, the limit; try again shortly",
                    self.limits.concurrent_plans
                ),
            )
        })?;
        let joined = tokio::task::spawn_blocking(move || {
            let _permit = permit;
            let oracle = crate::run::oracle_length(&world, &req.params.planner);
            crate::run::execute(
                &world,
                &req.planner,
                req.seed,
                req.run_index,
                &req.params,
                oracle,
            )
        })
        .await;
        match joined {
            Ok(Ok(r)) => Ok(r),
            Ok(Err(e)) => Err(ApiError::invalid(e.to_string())),
            Err(e) => Err(ApiError::new(
                ErrorKind::Internal,
                format!("the run failed: {e}"),
            )),
        }
    }

    /// Both metric sets of a path.
    pub async fn evaluate(&self, world: WorldRef, path: Vec<Point>) -> Result<Metrics, ApiError> {
        let world = self.resolve(world).await?;
        if let Some(i) = path
            .iter()
            .position(|p| !p[0].is_finite() || !p[1].is_finite())
        {
            return Err(ApiError::invalid(format!("path[{i}] must be finite")));
        }
        tokio::task::spawn_blocking(move || crate::metrics::evaluate(&world, &path))
            .await
            .map_err(|e| ApiError::new(ErrorKind::Internal, format!("evaluation failed: {e}")))?
            .map_err(|e| ApiError::invalid(format!("path: {e}")))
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
        /// length, smoothness or safety.
        metric: String,
    },
}

impl Service {
    /// A world's map as SVG.
    pub async fn map_svg(&self, id: &str) -> Result<String, ApiError> {
        let world = self.world(id).await?.world;
        blocking(move || crate::plots::map_svg(&world)).await
    }

    /// One of an experiment's plots as SVG, from its stored runs.
    pub async fn plot_svg(
        &self,
        id: &str,
        plot: PlotRequest,
        metrics: Option<&str>,
    ) -> Result<String, ApiError> {
        let set = metric_set(metrics)?;
        let view = self.experiment(id).await?;
        let world_id = match &plot {
            PlotRequest::Paths { world, .. }
            | PlotRequest::Pareto { world, .. }
            | PlotRequest::Metrics { world, .. } => world.clone(),
        };
        if !view.spec.worlds.contains(&world_id) {
            return Err(ApiError::not_found(format!(
                "world {world_id:?} is not in experiment {id} (its worlds: {})",
                view.spec.worlds.join(", ")
            )));
        }
        let planner = match &plot {
            PlotRequest::Paths { planner, .. } => planner.clone(),
            PlotRequest::Pareto { planner, .. } => Some(planner.clone()),
            PlotRequest::Metrics { .. } => None,
        };
        if let Some(p) = &planner {
            if !view.spec.planners.contains(p) {
                return Err(ApiError::not_found(format!(
                    "planner {p:?} is not in experiment {id} (its planners: {})",
                    view.spec.planners.join(", ")
                )));
            }
        }
        let trajectory = matches!(
            plot,
            PlotRequest::Paths {
                trajectory: true,
                ..
            }
        );
        let filter = RunFilter {
            world: Some(world_id.clone()),
            planner: planner.clone(),
            trajectory,
            ..RunFilter::default()
        };
        let runs: Vec<RunRecord> = self
            .store
            .runs(id, &filter)
            .await?
            .into_iter()
            .map(|(_, r)| r)
            .collect();
        let world = self
            .store
            .experiment_worlds(id)
            .await?
            .unwrap_or_default()
            .into_iter()
            .find(|w| w.name == world_id)
            .ok_or_else(|| StoreError::Corrupt(format!("experiment {id} lost world {world_id}")))?;
        blocking(move || match plot {
            PlotRequest::Paths { trajectory, .. } => {
                crate::plots::paths_svg(&world, &runs, set, trajectory)
            }
            PlotRequest::Pareto { world, planner } => {
                crate::plots::pareto_svg(&runs, &world, &planner, set)
            }
            PlotRequest::Metrics { world, metric } => {
                let oracle = runs.iter().find_map(|r| r.oracle_length);
                crate::plots::metrics_svg(&runs, &world, &metric, set, oracle)
            }
        })
        .await
    }
}

/// Renders off the async runtime; a plot's own complaint is a 404 (nothing stored
/// to draw yet) or 400 (a bad metric name).
async fn blocking(
    f: impl FnOnce() -> Result<String, crate::plots::PlotError> + Send + 'static,
) -> Result<String, ApiError> {
    match tokio::task::spawn_blocking(f).await {
        Ok(Ok(svg)) => Ok(svg),
        Ok(Err(crate::plots::PlotError::Invalid(m))) if m.starts_with("metric") => {
            Err(ApiError::bad_request(m))
        }
        Ok(Err(crate::plots::PlotError::Invalid(m))) => Err(ApiError::not_found(m)),
        Ok(Err(e)) => Err(ApiError::new(ErrorKind::Internal, e.to_string())),
        Err(e) => Err(ApiError::new(
            ErrorKind::Internal,
            format!("plotting failed: {e}"),
        )),
    }
}

fn entry(id: String, world: World, builtin: bool) -> WorldEntry {
    WorldEntry { id, world, builtin }
}

fn view(row: ExperimentRow, failures: Vec<RunFailure>) -> Result<ExperimentView, ApiError> {
    let spec: ExperimentSpec = serde_json::from_str(&row.spec_json)
        .map_err(|e| StoreError::Corrupt(format!("experiment {} spec: {e}", row.id)))?;
    Ok(ExperimentView {
        status: row.status().name(),
        progress: Progress {
            planned: row.planned,
            done: row.done,
            failed: row.failed,
        },
        id: row.id,
        spec,
        created_at: row.created_at,
        started_at: row.started_at,
        finished_at: row.finished_at,
        cancelled_at: row.cancelled_at,
        failures,
    })
}

/// World names are ids: in URLs, file names and run identities.
fn check_world(world: &World) -> Result<(), ApiError> {
    let name = &world.name;
    let ok = (1..=64).contains(&name.len())
        && name
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || matches!(c, '.' | '_' | '-'))
        && name
            .chars()
            .next()
            .is_some_and(|c| c.is_ascii_alphanumeric());
    if !ok {
        return Err(ApiError::invalid(format!(
            "name {name:?} must be 1 to 64 letters, digits, '.', '_' or '-', starting with a \
             letter or digit (it is the world's id)"
        )));
    }
    world
        .validate(FOOTPRINT_RADIUS)
        .map_err(|e| ApiError::invalid(format!("world: {e}")))?;
    crate::sim::SimConfig::default()
        .check_map_size(&world.bounds)
        .map_err(|e| ApiError::invalid(format!("world: {e}")))
}

fn metric_set(name: Option<&str>) -> Result<MetricSet, ApiError> {
    match name {
        None | Some("") | Some("paper") => Ok(MetricSet::Paper),
        Some("exact") => Ok(MetricSet::Exact),
        Some(other) => Err(ApiError::bad_request(format!(
            "metrics {other:?} must be \"paper\" or \"exact\""
        ))),
    }
}

/// A new experiment id: 16 random hex digits (ids need no determinism; runs do).
fn new_id() -> String {
    format!("{:016x}", rand::random::<u64>())
}

fn constant_time_eq(a: &[u8], b: &[u8]) -> bool {
    a.len() == b.len() && a.iter().zip(b).fold(0u8, |acc, (x, y)| acc | (x ^ y)) == 0
}
