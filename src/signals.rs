//! What the edges tell each other inside one process: that shutdown began, that
//! an experiment's progress changed, that runs were queued, and how busy the
//! workers are. Each is a small type over a tokio primitive; [`Signals`] bundles
//! them for the server, the worker pool, the listener and the API.

use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Arc;
use tokio::sync::{broadcast, watch, Notify};

/// Whether the process has begun shutting down (set once, never cleared).
#[derive(Clone, Debug)]
pub struct Shutdown(watch::Receiver<bool>);

impl Shutdown {
    /// Follows `rx`, whose sender turns it `true` to start shutdown.
    pub fn new(rx: watch::Receiver<bool>) -> Shutdown {
        Shutdown(rx)
    }

    /// A shutdown signal and the sender that starts it.
    pub fn channel() -> (watch::Sender<bool>, Shutdown) {
        let (tx, rx) = watch::channel(false);
        (tx, Shutdown(rx))
    }

    /// Whether shutdown has begun.
    pub fn started(&self) -> bool {
        *self.0.borrow()
    }

    /// Resolves once shutdown has begun (at once if it has, or if the sender is
    /// gone).
    pub async fn wait(&self) {
        let mut rx = self.0.clone();
        let _ = rx.wait_for(|s| *s).await;
    }
}

/// The ids of experiments whose progress changed, for watchers (SSE, gRPC
/// `Watch`). Lossy by design: a watcher that lags re-reads the experiment.
#[derive(Clone, Debug)]
pub struct ProgressFeed(broadcast::Sender<String>);

impl Default for ProgressFeed {
    fn default() -> Self {
        ProgressFeed(broadcast::channel(1024).0)
    }
}

impl ProgressFeed {
    /// Tells the watchers that experiment `id` changed.
    pub fn publish(&self, id: &str) {
        // No watcher is not an error.
        let _ = self.0.send(id.to_string());
    }

    /// A receiver of every change from now on.
    pub fn subscribe(&self) -> broadcast::Receiver<String> {
        self.0.subscribe()
    }
}

/// How many workers this process runs, and how many are executing a run now.
#[derive(Clone, Debug, Default)]
pub struct WorkerLoad {
    busy: Arc<AtomicUsize>,
    workers: Arc<AtomicUsize>,
}

impl WorkerLoad {
    /// Workers executing a run now.
    pub fn busy(&self) -> usize {
        self.busy.load(Ordering::SeqCst)
    }

    /// Workers in this process.
    pub fn workers(&self) -> usize {
        self.workers.load(Ordering::SeqCst)
    }

    /// Records that the pool runs `n` workers.
    pub fn set_workers(&self, n: usize) {
        self.workers.store(n, Ordering::SeqCst);
    }

    /// Counts a worker busy until the guard drops (a panicking run included).
    pub fn busy_guard(&self) -> BusyGuard {
        self.busy.fetch_add(1, Ordering::SeqCst);
        BusyGuard(self.busy.clone())
    }
}

/// One busy worker, counted while it lives.
pub struct BusyGuard(Arc<AtomicUsize>);

impl Drop for BusyGuard {
    fn drop(&mut self) {
        self.0.fetch_sub(1, Ordering::SeqCst);
    }
}

/// The signals shared by the server, the worker pool, the listener and the API.
#[derive(Clone, Debug)]
pub struct Signals {
    /// Woken when runs are queued.
    pub wake: Arc<Notify>,
    /// Experiments whose progress changed.
    pub progress: ProgressFeed,
    /// Shutdown.
    pub shutdown: Shutdown,
    /// The workers' load.
    pub load: WorkerLoad,
    /// Counters and histograms for `/metrics`.
    pub telemetry: Arc<crate::telemetry::Telemetry>,
}

impl Signals {
    /// Fresh signals that follow `shutdown`.
    pub fn new(shutdown: Shutdown) -> Signals {
        Signals {
            wake: Arc::new(Notify::new()),
            progress: ProgressFeed::default(),
            shutdown,
            load: WorkerLoad::default(),
            telemetry: Default::default(),
        }
    }
}
