//! Service telemetry in the Prometheus text format (`GET /metrics`), with the
//! official `prometheus-client`: runs finished by planner and outcome, run wall
//! time, queue depth, busy workers, HTTP requests by route and status with
//! their latency, gRPC calls by method and code, and path and drive sessions
//! (open, ended by reason).

use prometheus_client::encoding::EncodeLabelSet;
use prometheus_client::metrics::counter::Counter;
use prometheus_client::metrics::family::Family;
use prometheus_client::metrics::gauge::Gauge;
use prometheus_client::metrics::histogram::{exponential_buckets, Histogram};
use prometheus_client::registry::Registry;

#[derive(Clone, Debug, Hash, PartialEq, Eq, EncodeLabelSet)]
struct RunLabels {
    planner: String,
    outcome: String,
}

#[derive(Clone, Debug, Hash, PartialEq, Eq, EncodeLabelSet)]
struct RequestLabels {
    route: String,
    method: String,
    status: u16,
}

#[derive(Clone, Debug, Hash, PartialEq, Eq, EncodeLabelSet)]
struct GrpcLabels {
    method: String,
    code: String,
}

#[derive(Clone, Debug, Hash, PartialEq, Eq, EncodeLabelSet)]
struct SessionLabels {
    kind: String,
    reason: String,
}

#[derive(Clone, Debug, Hash, PartialEq, Eq, EncodeLabelSet)]
struct RouteLabels {
    route: String,
    method: String,
}

/// The values read at exposition time.
#[derive(Clone, Copy, Debug)]
pub struct Snapshot {
    /// Runs waiting or running, from the database (all processes).
    pub queue_depth: u64,
    /// This process's workers executing a run now.
    pub workers_busy: usize,
    /// This process's workers.
    pub workers: usize,
    /// This process's failed writes to the store.
    pub store_write_failures: u64,
    /// Whether no write failed since the last write that added data succeeded.
    pub store_writable: bool,
    /// Drive sessions open now (from their stream's start).
    pub drive_sessions: usize,
}

/// The registry and its metrics.
pub struct Telemetry {
    registry: Registry,
    runs: Family<RunLabels, Counter>,
    run_seconds: Histogram,
    queue_depth: Gauge,
    workers_busy: Gauge,
    workers: Gauge,
    store_write_failures: Counter,
    store_writable: Gauge,
    requests: Family<RequestLabels, Counter>,
    request_seconds: Family<RouteLabels, Histogram>,
    grpc_requests: Family<GrpcLabels, Counter>,
    sessions_ended: Family<SessionLabels, Counter>,
    drive_sessions: Gauge,
}

impl std::fmt::Debug for Telemetry {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("Telemetry")
    }
}

impl Default for Telemetry {
    fn default() -> Self {
        let mut registry = Registry::with_prefix("pathlab");
        let runs = Family::<RunLabels, Counter>::default();
        registry.register(
            "runs_finished",
            "Runs finished, by planner and outcome (failed: the run errored)",
            runs.clone(),
        );
        let run_seconds = Histogram::new(exponential_buckets(0.005, 2.0, 14));
        registry.register(
            "run_wall_seconds",
            "Wall-clock time of one run",
            run_seconds.clone(),
        );
        let queue_depth = Gauge::default();
        registry.register(
            "queue_depth",
            "Runs waiting or running, over all experiments",
            queue_depth.clone(),
        );
        let workers_busy = Gauge::default();
        registry.register(
            "workers_busy",
            "Workers executing a run now",
            workers_busy.clone(),
        );
        let workers = Gauge::default();
        registry.register(
            "workers",
            "Workers in this process (0: an API-only process)",
            workers.clone(),
        );
        let store_write_failures = Counter::default();
        registry.register(
            "store_write_failures",
            "Writes to the store that failed (rolled back; retried with backoff)",
            store_write_failures.clone(),
        );
        let store_writable = Gauge::default();
        registry.register(
            "store_writable",
            "Whether the store takes writes: 0 from a failed write until a write that adds data (or the probe) succeeds, else 1",
            store_writable.clone(),
        );
        let requests = Family::<RequestLabels, Counter>::default();
        registry.register(
            "http_requests",
            "HTTP requests, by route, method and status",
            requests.clone(),
        );
        let request_seconds = Family::<RouteLabels, Histogram>::new_with_constructor(|| {
            Histogram::new(exponential_buckets(0.0005, 2.0, 16))
        });
        registry.register(
            "http_request_duration_seconds",
            "HTTP request latency, by route and method",
            request_seconds.clone(),
        );
        let grpc_requests = Family::<GrpcLabels, Counter>::default();
        registry.register(
            "grpc_requests",
            "gRPC calls of pathlab's services, by method (other: a path naming none) and status code, counted when the status is sent",
            grpc_requests.clone(),
        );
        let sessions_ended = Family::<SessionLabels, Counter>::default();
        registry.register(
            "sessions_ended",
            "Path and drive sessions ended, by kind (path, drive) and reason (completed, refused, no_open, idle, unread, flooded, too_large, invalid, shutdown, gone)",
            sessions_ended.clone(),
        );
        let drive_sessions = Gauge::default();
        registry.register(
            "drive_sessions_open",
            "Drive sessions open now, counted from their stream's start (the cap is --max-drive-sessions)",
            drive_sessions.clone(),
        );
        Telemetry {
            registry,
            grpc_requests,
            sessions_ended,
            drive_sessions,
            runs,
            run_seconds,
            queue_depth,
            workers_busy,
            workers,
            store_write_failures,
            store_writable,
            requests,
            request_seconds,
        }
    }
}

impl Telemetry {
    /// Counts a finished run; `outcome` is its ending, or `failed`.
    pub fn run_finished(&self, planner: &str, outcome: &str, wall_seconds: Option<f64>) {
        self.runs
            .get_or_create(&RunLabels {
                planner: planner.to_string(),
                outcome: outcome.to_string(),
            })
            .inc();
        if let Some(s) = wall_seconds {
            self.run_seconds.observe(s);
        }
    }

    /// Counts one HTTP request; `route` is the matched route pattern, never the raw
    /// path (so ids do not multiply the series).
    pub fn request(&self, route: &str, method: &str, status: u16, seconds: f64) {
        self.requests
            .get_or_create(&RequestLabels {
                route: route.to_string(),
                method: method.to_string(),
                status,
            })
            .inc();
        self.request_seconds
            .get_or_create(&RouteLabels {
                route: route.to_string(),
                method: method.to_string(),
            })
            .observe(seconds);
    }

    /// Counts one gRPC call that ended with `code`; `method` is a method of
    /// the proto or `other`.
    pub fn grpc_request(&self, method: &str, code: tonic::Code) {
        self.grpc_requests
            .get_or_create(&GrpcLabels {
                method: method.to_string(),
                code: format!("{code:?}"),
            })
            .inc();
    }

    /// Counts a path or drive session's end (`reason` from a fixed set).
    pub fn session_ended(&self, kind: &str, reason: &str) {
        self.sessions_ended
            .get_or_create(&SessionLabels {
                kind: kind.to_string(),
                reason: reason.to_string(),
            })
            .inc();
    }

    /// The text exposition, with the gauges read now.
    pub fn render(&self, now: &Snapshot) -> String {
        self.queue_depth.set(now.queue_depth as i64);
        self.workers_busy.set(now.workers_busy as i64);
        self.workers.set(now.workers as i64);
        self.drive_sessions.set(now.drive_sessions as i64);
        // The counter only goes up; the store's count is the truth.
        let seen = self.store_write_failures.get();
        self.store_write_failures
            .inc_by(now.store_write_failures.saturating_sub(seen));
        self.store_writable.set(i64::from(now.store_writable));
        let mut out = String::new();
        prometheus_client::encoding::text::encode(&mut out, &self.registry)
            .expect("writing to a String cannot fail");
        out
    }
}
