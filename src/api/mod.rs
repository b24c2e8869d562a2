//! The service's operations, shared by both transports: [`http`] (axum, REST under
//! `/v1`) and [`grpc`] (tonic). Each transport only decodes its request, calls one
//! [`Service`] method, and encodes the answer; an [`ApiError`] carries the kind
//! that each transport maps to its own status (HTTP status or gRPC code).
//!
//! Validation lives here, once: world and experiment checks come from the core
//! (`World::validate`, `Experiment::validate`), the service adds its limits.
//! The operations are split by resource, one file each:
//!
//! * [`error`]: [`ApiError`] and its [`ErrorKind`].
//! * [`types`]: what the operations take and return ([`ExperimentView`], the paging queries, [`Limits`]).
//! * `worlds`, `experiments`, `results`, `planning`, `plots`, `maps` (maps and
//!   path queries), `drive` (control-stream sessions), `simulate` (simulation
//!   episodes, an outside planner driving pathlab's robot): the [`Service`]
//!   methods of each resource.

pub mod error;
pub mod grpc;
pub mod http;
pub mod types;

mod costly;
mod dashboard;
mod drive;
mod experiments;
mod maps;
mod paper;
mod planning;
mod plots;
pub(crate) mod results;
mod simulate;
mod worlds;

pub use drive::{DriveObservation, DriveOpen, DrivePermit, DriveSession, DriveStart};
pub use error::{ApiError, ErrorKind};
pub use maps::{
    MapPage, MapSummary, PathQuery, PathReply, PlanningGrid, Session, SessionAnswer, SessionStep,
};
pub use paper::PaperAnswer;
pub use simulate::{
    Episode, EpisodeCommand, EpisodeObservation, EpisodeOpen, EpisodePermit, EpisodeStart,
    EpisodeStep,
};
pub use types::{
    ExperimentPage, ExperimentQuery, Limits, PlanRequest, PlotRequest, RunPage, RunQuery,
    WorldEntry, WorldPage, WorldRef, PAGE,
};

use crate::job::{ExperimentSpec, ExperimentView, Progress, RunFailure};
use crate::signals::Signals;
use crate::store::Store;

/// The service: store, signals and limits.
#[derive(Clone, Debug)]
pub struct Service {
    store: Store,
    signals: Signals,
    /// Synchronous plans and path queries computing now.
    plans: costly::Gate,
    /// Map uploads decoding now.
    imports: costly::Gate,
    /// Open progress streams (SSE and gRPC Watch).
    streams: costly::Gate,
    /// Open drive sessions (gRPC Drive/Session).
    drives: costly::Gate,
    /// Open simulation episodes (gRPC Simulate/Episode).
    episodes: costly::Gate,
    /// The dashboard's rendered reports.
    pub(crate) reports: dashboard::ReportCache,
    /// Pareto fronts, t-tests, comparison tables and BARN reports.
    summaries: results::Summaries,
    /// `GET /v1/paper` reports by (runs, seed): deterministic, so computed once.
    pub(crate) paper_reports: paper::PaperCache,
    /// Decoded maps and their planning grids.
    map_cache: maps::MapCache,
    /// Episodes' oracle lengths and worlds.
    episode_cache: simulate::EpisodeCache,
    /// Map cells held by open path sessions.
    sessions: maps::SessionBudget,
    /// Request limits.
    pub limits: Limits,
    /// The bearer token mutating requests must carry, if set.
    pub token: Option<String>,
}

impl Service {
    /// A service over `store`.
    pub fn new(store: Store, signals: Signals, limits: Limits, token: Option<String>) -> Self {
        let reports = costly::Gate::new("reports", limits.concurrent_reports);
        Service {
            store,
            signals,
            plans: costly::Gate::new("plans and path queries", limits.concurrent_plans),
            imports: costly::Gate::new("map uploads", limits.concurrent_reports),
            streams: costly::Gate::new("progress streams", limits.streams),
            drives: costly::Gate::open_ones("drive sessions", limits.drive_sessions),
            episodes: costly::Gate::open_ones("simulation episodes", limits.episodes),
            reports: dashboard::cache(&reports),
            summaries: results::Summaries::new(&reports),
            paper_reports: paper::cache(),
            map_cache: Default::default(),
            episode_cache: Default::default(),
            sessions: maps::SessionBudget::new(limits.session_cells),
            limits,
            token,
        }
    }

    /// Whether the server is shutting down.
    pub(crate) fn shutting_down(&self) -> bool {
        self.signals.shutdown.started()
    }

    /// Resolves once shutdown has started (at once if it has).
    pub(crate) async fn shutdown_started(&self) {
        self.signals.shutdown.wait().await;
    }

    /// Workers executing a run now.
    pub(crate) fn busy_workers(&self) -> usize {
        self.signals.load.busy()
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
        let queue_depth = self.store.queued_runs().await?;
        Ok(self.signals.telemetry.render(&crate::telemetry::Snapshot {
            queue_depth,
            workers_busy: self.busy_workers(),
            workers: self.signals.load.workers(),
            store_write_failures: self.store.write_failures(),
            store_writable: self.store.writable(),
            drive_sessions: self.drive_sessions_open(),
        }))
    }

    /// The telemetry, for the transports' request counters.
    pub(crate) fn telemetry(&self) -> &crate::telemetry::Telemetry {
        &self.signals.telemetry
    }

    /// Whether this process can do its work: not shutting down, and the store
    /// answers, has room and takes writes ([`crate::store::Store::readiness`]).
    pub async fn ready(&self) -> Result<(), ApiError> {
        self.accepting()?;
        self.store
            .readiness()
            .await
            .map_err(|e| ApiError::new(ErrorKind::Unavailable, format!("not ready: {e}; retrying")))
    }
}

fn constant_time_eq(a: &[u8], b: &[u8]) -> bool {
    a.len() == b.len() && a.iter().zip(b).fold(0u8, |acc, (x, y)| acc | (x ^ y)) == 0
}

/// Runs CPU work off the async runtime; a panic becomes an internal error.
pub(crate) async fn blocking<T: Send + 'static>(
    what: &str,
    f: impl FnOnce() -> T + Send + 'static,
) -> Result<T, ApiError> {
    tokio::task::spawn_blocking(f)
        .await
        .map_err(|e| ApiError::internal(format!("{what} failed: {e}")))
}
