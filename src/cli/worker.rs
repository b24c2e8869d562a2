//! `pathlab worker`: workers only, on a shared store.

use super::args::{cores, grace, init_logging, listen_address, LogFormat, QueueArgs};
use super::CliError;

/// Runs workers only: claims runs from the store (PostgreSQL, shared with
/// `pathlab serve --workers 0` and other workers) until SIGTERM or Ctrl-C.
#[derive(clap::Args, Debug)]
pub(super) struct Args {
    /// The store (as for serve).
    #[arg(long, env = "PATHLAB_DB")]
    db: String,
    /// Worker tasks (default: one per core).
    #[arg(long)]
    workers: Option<usize>,
    /// Serve /healthz, /readyz and /metrics (Prometheus) on this address.
    #[arg(long)]
    metrics: Option<String>,
    #[command(flatten)]
    queue: QueueArgs,
    /// Seconds shutdown waits for runs in flight before it leaves them to
    /// other workers.
    #[arg(long, default_value_t = 30.0)]
    shutdown_grace: f64,
    /// Log as text lines or as JSON objects (one per line, on stderr).
    #[arg(long, value_enum, default_value = "text")]
    log_format: LogFormat,
}

pub(super) fn exec(a: Args) -> Result<(), CliError> {
    let config = crate::server::WorkerProcessConfig {
        db: a.db,
        workers: a.workers.unwrap_or_else(cores).max(1),
        policy: a.queue.policy()?,
        metrics: a.metrics.as_deref().map(listen_address),
        shutdown_grace: grace(a.shutdown_grace)?,
    };
    init_logging(a.log_format);
    super::run_server(crate::server::work(config))
}
