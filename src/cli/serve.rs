//! `pathlab serve`: the REST and gRPC service with its workers.

use super::args::{cores, grace, init_logging, listen_address, LogFormat, QueueArgs};
use super::CliError;

/// Serves the REST API (under /v1) and the gRPC API, with a pool of workers
/// running submitted experiments, on a SQLite file or a shared PostgreSQL.
#[derive(clap::Args, Debug)]
pub(super) struct Args {
    /// HTTP listen address; port 0 (or just "0") picks a free port.
    #[arg(long, default_value = "127.0.0.1:8080")]
    http: String,
    /// gRPC listen address; port 0 (or just "0") picks a free port.
    #[arg(long, default_value = "127.0.0.1:50051")]
    grpc: String,
    /// The store: a SQLite file (or sqlite:PATH), sqlite::memory: for a
    /// throwaway one, or postgres://... shared with other processes.
    #[arg(long, env = "PATHLAB_DB", default_value = "pathlab.db")]
    db: String,
    /// Workers running experiment runs (default: one per core; 0: none,
    /// an API-only process, with `pathlab worker` processes elsewhere).
    #[arg(long)]
    workers: Option<usize>,
    #[command(flatten)]
    queue: QueueArgs,
    /// SQLite: the free space its filesystem must keep. Under it, new
    /// experiments, worlds and maps are refused (507) and /readyz and gRPC
    /// health say not ready, while accepted runs go on being stored. auto:
    /// the smaller of 64 MiB and 5% of the filesystem. Or a size (64MiB, 1GB,
    /// 0 to turn it off) or a percentage (10%).
    #[arg(long, default_value = "auto", value_parser = parse_min_free)]
    min_free_disk: crate::store::MinFree,
    /// Bearer token required on every mutating request (POST; gRPC
    /// CreateWorld, Submit, Cancel, Plan, Evaluate).
    #[arg(long, env = "PATHLAB_TOKEN", hide_env_values = true)]
    token: Option<String>,
    /// Largest request body in bytes.
    #[arg(long, default_value_t = 2 * 1024 * 1024)]
    max_body_bytes: usize,
    /// Largest map upload in bytes (POST /v1/maps, gRPC CreateMap): the
    /// largest map, 16M cells, is about 64 MB as JSON.
    #[arg(long, default_value_t = 80 * 1024 * 1024)]
    max_map_bytes: usize,
    /// Most runs one experiment may plan.
    #[arg(long, default_value_t = 10_000)]
    max_runs: u64,
    /// Most runs waiting or running at once, over all experiments.
    #[arg(long, default_value_t = 1_000_000)]
    max_queued_runs: u64,
    /// Most synchronous plans and path queries computing at once (more get 429
    /// with Retry-After).
    #[arg(long, default_value_t = 16)]
    max_concurrent_plans: usize,
    /// Most reports (Pareto fronts, t-tests, comparison tables, BARN, the
    /// dashboard's pages) computing at once (more get 429 with Retry-After;
    /// identical requests share one computation).
    #[arg(long, default_value_t = 2)]
    max_concurrent_reports: usize,
    /// Seconds a path session (gRPC Paths/Session) may wait for its client's
    /// next message, or for its client to take an answer, before the server
    /// ends it and frees its map cells.
    #[arg(long, default_value_t = 300)]
    session_idle_seconds: u64,
    /// The most map cells all open path sessions may hold together (about 30
    /// bytes a cell); a session that does not fit gets RESOURCE_EXHAUSTED.
    #[arg(long, default_value_t = 64 * 1024 * 1024)]
    max_session_cells: usize,
    /// The most progress streams (SSE events, gRPC Watch) open at once; more
    /// get 429 (RESOURCE_EXHAUSTED) with Retry-After.
    #[arg(long, default_value_t = 256)]
    max_streams: usize,
    /// The most drive sessions (gRPC Drive/Session, the control stream) open
    /// at once; more get RESOURCE_EXHAUSTED with Retry-After.
    #[arg(long, default_value_t = 32)]
    max_drive_sessions: usize,
    /// Seconds a drive session may wait for its robot's next observation, or
    /// for its client to take an answer, before the server ends it.
    #[arg(long, default_value_t = 10, value_parser = clap::value_parser!(u64).range(1..))]
    drive_idle_seconds: u64,
    /// The most simulation episodes (gRPC Simulate/Episode, an outside
    /// planner driving pathlab's simulated robot) open at once; more get
    /// RESOURCE_EXHAUSTED with Retry-After.
    #[arg(long, default_value_t = 32)]
    max_episodes: usize,
    /// Seconds an episode may wait for its planner's next command, or for
    /// its client to take an observation, before the server ends it.
    #[arg(long, default_value_t = 10, value_parser = clap::value_parser!(u64).range(1..))]
    episode_idle_seconds: u64,
    /// Seconds a path or drive session's stream may take to send its open
    /// message before the server ends it (DEADLINE_EXCEEDED); a drive session
    /// counts against --max-drive-sessions from the moment its stream starts.
    #[arg(long, default_value_t = 5.0, value_parser = parse_open_seconds)]
    session_open_seconds: f64,
    /// Seconds the whole shutdown may take: requests in flight drain and runs
    /// finish within it; then both are cut off (the runs are left for the next
    /// start, which counts them as an attempt).
    #[arg(long, default_value_t = 30.0)]
    shutdown_grace: f64,
    /// Log as text lines or as JSON objects (one per line, on stderr).
    #[arg(long, value_enum, default_value = "text")]
    log_format: LogFormat,
}

pub(super) fn exec(a: Args) -> Result<(), CliError> {
    let shutdown_grace = grace(a.shutdown_grace)?;
    let policy = a.queue.policy()?;
    init_logging(a.log_format);
    let config = crate::server::ServeConfig {
        http: listen_address(&a.http),
        grpc: listen_address(&a.grpc),
        db: a.db,
        workers: a.workers.unwrap_or_else(cores),
        policy,
        token: a.token.filter(|t| !t.is_empty()),
        min_free: a.min_free_disk,
        limits: crate::api::Limits {
            body_bytes: a.max_body_bytes,
            map_body_bytes: a.max_map_bytes,
            runs_per_experiment: a.max_runs,
            queued_runs: a.max_queued_runs,
            concurrent_plans: a.max_concurrent_plans,
            concurrent_reports: a.max_concurrent_reports,
            session_idle: std::time::Duration::from_secs(a.session_idle_seconds),
            session_cells: a.max_session_cells,
            streams: a.max_streams,
            drive_sessions: a.max_drive_sessions,
            drive_idle: std::time::Duration::from_secs(a.drive_idle_seconds),
            episodes: a.max_episodes,
            episode_idle: std::time::Duration::from_secs(a.episode_idle_seconds),
            session_open: std::time::Duration::from_secs_f64(a.session_open_seconds),
        },
        shutdown_grace,
    };
    super::run_server(crate::server::serve(config))
}

fn parse_open_seconds(s: &str) -> Result<f64, String> {
    match s.parse::<f64>() {
        Ok(v) if v > 0.0 && v <= 3600.0 => Ok(v),
        Ok(v) => Err(format!("must be above 0 and at most 3600 (got {v})")),
        Err(e) => Err(format!("not a number of seconds: {e}")),
    }
}

fn parse_min_free(s: &str) -> Result<crate::store::MinFree, String> {
    s.parse()
}
