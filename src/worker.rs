//! The worker pool: a fixed number of async tasks that claim small batches of runs
//! from the store under one lease owner (this process), execute each on tokio's
//! blocking pool (simulation is CPU work and must not stall the runtime), and
//! store each result as soon as it exists; a thread of its own, with its own
//! runtime and connection, renews the process's leases while its runs execute,
//! so that no load on the main runtime can make them lapse (a lapsed lease lets
//! another worker claim the run again and spend an attempt).
//!
//! Runs are deterministic (docs/experiment.md), so a run claimed twice, after its worker
//! died, gives the same record; the store keeps only the one of the current
//! attempt. A store error never loses a result: the worker keeps it and retries
//! with backoff (100 ms doubling to 5 s) until the store takes it, or says the
//! claim was lost (its lease expired and another worker took the run). A panic
//! spends one attempt and the run goes back to the queue. A run is marked
//! started just before it executes (its attempt is spent from then on, even if
//! the process dies). On shutdown a worker stops claiming, lets its run in
//! flight finish and stores it, returns the runs of its batch that never
//! started, then exits; a run still executing when the grace ends is left
//! `running`, for the next start to count as an attempt.

use crate::signals::Signals;
use crate::store::{Claim, LeasePolicy, Retry, Store, StoreError};
use pathlab_core::experiment::{Experiment, RunSlot};
use pathlab_core::run::{oracle_length, RunError, RunRecord};
use std::collections::HashMap;
use std::sync::{Arc, Mutex, OnceLock};
use std::time::Duration;
use tokio::task::JoinHandle;

/// Why a claimed run produced no record; its text is stored as the run's error.
#[derive(Debug, thiserror::Error)]
pub enum WorkerError {
    /// The store failed while loading the run's experiment.
    #[error(transparent)]
    Store(#[from] StoreError),
    /// The experiment of a claimed run is not stored.
    #[error("experiment {0} is not stored")]
    MissingExperiment(String),
    /// The claimed run names a world the experiment does not have.
    #[error("world {0:?} is not in the experiment")]
    UnknownWorld(String),
    /// The claimed run names a planner the experiment does not have.
    #[error("planner {0:?} is not in the experiment")]
    UnknownPlanner(String),
    /// The run could not start.
    #[error(transparent)]
    Run(#[from] RunError),
    /// The run panicked; the message is the panic's.
    #[error("the run panicked: {0}")]
    Panicked(String),
}

/// One experiment, loaded for execution, with its worlds' oracle lengths computed
/// once, by whichever run needs them first.
struct Job {
    experiment: Experiment,
    oracles: Vec<OnceLock<Option<f64>>>,
}

impl Job {
    fn run(&self, claim: &Claim) -> Result<RunRecord, WorkerError> {
        let e = &self.experiment;
        let world = e
            .worlds
            .iter()
            .position(|w| w.name == claim.world)
            .ok_or_else(|| WorkerError::UnknownWorld(claim.world.clone()))?;
        let planner = e
            .planners
            .iter()
            .position(|p| *p == claim.planner)
            .ok_or_else(|| WorkerError::UnknownPlanner(claim.planner.clone()))?;
        let oracle =
            *self.oracles[world].get_or_init(|| oracle_length(&e.worlds[world], &e.params.planner));
        let slot = RunSlot {
            world,
            planner,
            run_index: claim.run_index,
        };
        Ok(e.run_slot(slot, oracle)?)
    }
}

/// Loaded jobs by experiment id; a small cache, emptied when it grows.
#[derive(Default)]
struct Jobs(Mutex<HashMap<String, Arc<Job>>>);

const JOB_CACHE: usize = 64;

impl Jobs {
    async fn get(&self, store: &Store, id: &str) -> Result<Arc<Job>, WorkerError> {
        if let Some(job) = self.0.lock().expect("job cache").get(id) {
            return Ok(job.clone());
        }
        let row = store
            .experiment(id)
            .await?
            .ok_or_else(|| WorkerError::MissingExperiment(id.to_string()))?;
        let worlds = store.experiment_worlds(id).await?.unwrap_or_default();
        let job = Arc::new(Job {
            oracles: worlds.iter().map(|_| OnceLock::new()).collect(),
            experiment: row.spec.experiment(worlds),
        });
        let mut cache = self.0.lock().expect("job cache");
        if cache.len() >= JOB_CACHE {
            cache.clear();
        }
        cache.insert(id.to_string(), job.clone());
        Ok(job)
    }
}

/// How a process runs its workers.
#[derive(Clone, Debug)]
pub struct WorkerConfig {
    /// Worker tasks (at least one).
    pub workers: usize,
    /// Lease length, batch size, attempt limit.
    pub policy: LeasePolicy,
    /// This process's lease owner id (see [`process_owner`]).
    pub owner: String,
}

/// A lease owner id unique to this process: host, pid and start time.
pub fn process_owner() -> String {
    let host = std::fs::read_to_string("/proc/sys/kernel/hostname")
        .ok()
        .map(|h| h.trim().to_string())
        .filter(|h| !h.is_empty())
        .or_else(|| std::env::var("HOSTNAME").ok())
        .unwrap_or_else(|| "host".into());
    let started = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| d.as_nanos());
    format!("{host}:{}:{started:x}", std::process::id())
}

/// The running workers.
pub struct WorkerPool {
    handles: Vec<JoinHandle<()>>,
    renewer: Renewer,
}

impl WorkerPool {
    /// Starts the workers and their lease renewer.
    pub fn start(store: Store, config: WorkerConfig, signals: Signals) -> WorkerPool {
        let jobs = Arc::new(Jobs::default());
        let config = Arc::new(config);
        let handles: Vec<JoinHandle<()>> = (0..config.workers.max(1))
            .map(|n| {
                let (store, signals, jobs, config) =
                    (store.clone(), signals.clone(), jobs.clone(), config.clone());
                tokio::spawn(async move { work(n, store, signals, jobs, config).await })
            })
            .collect();
        signals.load.set_workers(handles.len());
        let renewer = Renewer::start(store, config);
        WorkerPool { handles, renewer }
    }

    /// Waits for every worker to stop (they stop once shutdown is signalled and
    /// their run in flight is stored), until `deadline`; returns whether all
    /// stopped. Workers still running then are aborted at their next await; the
    /// run each was executing is left `running` in the store.
    pub async fn join(mut self, deadline: tokio::time::Instant) -> bool {
        let aborts: Vec<_> = self.handles.iter().map(|h| h.abort_handle()).collect();
        let all = async {
            for h in self.handles {
                let _ = h.await;
            }
        };
        let stopped = tokio::time::timeout_at(deadline, all).await.is_ok();
        for a in aborts {
            a.abort();
        }
        self.renewer.stop();
        stopped
    }
}

/// The lease renewer, on a thread named `lease-renewer` with a one-thread
/// runtime; it stops when told or when this is dropped.
struct Renewer {
    stop: Option<tokio::sync::oneshot::Sender<()>>,
    /// The fallback when no thread could be started: a task on the main runtime.
    task: Option<JoinHandle<()>>,
}

impl Renewer {
    fn start(store: Store, config: Arc<WorkerConfig>) -> Renewer {
        let (stop, stopped) = tokio::sync::oneshot::channel::<()>();
        let (s, c) = (store.clone(), config.clone());
        let spawned = std::thread::Builder::new()
            .name("lease-renewer".into())
            .spawn(move || renew_on_own_runtime(s, c, stopped));
        match spawned {
            Ok(_) => Renewer {
                stop: Some(stop),
                task: None,
            },
            Err(e) => {
                tracing::error!(error = %e, "no thread for the lease renewer; renewing on the main runtime");
                Renewer {
                    stop: None,
                    task: Some(tokio::spawn(async move { renew(&store, &config).await })),
                }
            }
        }
    }

    fn stop(&mut self) {
        if let Some(stop) = self.stop.take() {
            let _ = stop.send(());
        }
        if let Some(task) = self.task.take() {
            task.abort();
        }
    }
}

impl Drop for Renewer {
    fn drop(&mut self) {
        self.stop();
    }
}

/// The renewer thread's body: its own runtime, its own connection where the
/// engine needs one, until `stopped` fires (or its sender is dropped).
fn renew_on_own_runtime(
    store: Store,
    config: Arc<WorkerConfig>,
    stopped: tokio::sync::oneshot::Receiver<()>,
) {
    let runtime = match tokio::runtime::Builder::new_current_thread()
        .enable_all()
        .build()
    {
        Ok(r) => r,
        Err(e) => {
            tracing::error!(error = %e, "cannot start the lease renewer's runtime; leases are not renewed");
            return;
        }
    };
    runtime.block_on(async move {
        let own = match store.for_own_runtime() {
            Ok(own) => own,
            Err(e) => {
                tracing::error!(error = %e, "cannot open the lease renewer's connection; using the shared pool");
                None
            }
        };
        let store_used = own.as_ref().unwrap_or(&store);
        tokio::select! {
            _ = renew(store_used, &config) => {}
            _ = stopped => {}
        }
        if let Some(own) = own {
            own.close().await;
        }
    });
}

/// Renews this process's leases three times per lease length, for as long as
/// the pool lives.
async fn renew(store: &Store, config: &WorkerConfig) {
    let every = (config.policy.ttl / 3).max(Duration::from_millis(50));
    loop {
        tokio::time::sleep(every).await;
        if let Err(e) = store.renew(&config.owner, config.policy.ttl).await {
            tracing::warn!(error = %e, "cannot renew the leases of this process's runs");
        }
    }
}

/// Backoff between store retries: 100 ms, doubling, at most 5 s.
struct Backoff(Duration);

impl Backoff {
    fn new() -> Self {
        Backoff(Duration::from_millis(100))
    }

    async fn wait(&mut self) {
        tokio::time::sleep(self.0).await;
        self.0 = (self.0 * 2).min(Duration::from_secs(5));
    }
}

/// Repeats a store call until it succeeds, logging the first failure as an
/// error and the rest at debug level.
async fn until_stored<T, F, Fut>(what: &str, mut call: F) -> T
where
    F: FnMut() -> Fut,
    Fut: std::future::Future<Output = Result<T, StoreError>>,
{
    let mut backoff = Backoff::new();
    let mut failures = 0u64;
    loop {
        match call().await {
            Ok(v) => {
                if failures > 0 {
                    tracing::info!(failures, "{what}: the store took it again");
                }
                return v;
            }
            Err(e) => {
                if failures == 0 {
                    tracing::error!(error = %e, "{what} failed; retrying with backoff");
                } else {
                    tracing::debug!(error = %e, failures, "{what} failed again");
                }
                failures += 1;
                backoff.wait().await;
            }
        }
    }
}

async fn work(
    n: usize,
    store: Store,
    signals: Signals,
    jobs: Arc<Jobs>,
    config: Arc<WorkerConfig>,
) {
    tracing::debug!(worker = n, "worker started");
    let mut backoff = Backoff::new();
    'claiming: loop {
        if signals.shutdown.started() {
            break;
        }
        let mut batch = match store.claim(&config.owner, &config.policy).await {
            Ok(c) if !c.is_empty() => {
                backoff = Backoff::new();
                std::collections::VecDeque::from(c)
            }
            Ok(_) => {
                tokio::select! {
                    _ = signals.wake.notified() => {}
                    _ = tokio::time::sleep(Duration::from_millis(500)) => {}
                    _ = signals.shutdown.wait() => {}
                }
                continue;
            }
            Err(e) => {
                tracing::error!(worker = n, error = %e, "cannot claim runs");
                backoff.wait().await;
                continue;
            }
        };
        while let Some(claim) = batch.pop_front() {
            if signals.shutdown.started() {
                batch.push_front(claim);
                let unstarted: Vec<Claim> = batch.into_iter().collect();
                until_stored("returning unstarted runs", || store.release(&unstarted)).await;
                break 'claiming;
            }
            execute(&store, &signals, &jobs, &config, claim).await;
        }
    }
    tracing::debug!(worker = n, "worker stopped");
}

/// Runs one claimed run and stores what became of it.
async fn execute(
    store: &Store,
    signals: &Signals,
    jobs: &Jobs,
    config: &WorkerConfig,
    claim: Claim,
) {
    let result = match jobs.get(store, &claim.experiment_id).await {
        Ok(job) => {
            // From here the attempt is spent, even if this process dies.
            if !until_stored("marking a run started", || store.start(&claim)).await {
                tracing::info!(
                    experiment = %claim.experiment_id, run_index = claim.run_index,
                    attempt = claim.attempt,
                    "not started: the run was cancelled, or claimed again after its lease expired"
                );
                return;
            }
            let busy = signals.load.busy_guard();
            let c = claim.clone();
            let joined = tokio::task::spawn_blocking(move || job.run(&c)).await;
            drop(busy);
            match joined {
                Ok(r) => r,
                Err(e) => Err(WorkerError::Panicked(e.to_string())),
            }
        }
        // The store could not load the experiment: not the run's fault.
        Err(WorkerError::Store(e)) => {
            tracing::error!(error = %e, "cannot load a claimed run's experiment");
            until_stored("returning a run", || {
                store.release(std::slice::from_ref(&claim))
            })
            .await;
            return;
        }
        Err(e) => Err(e),
    };
    let c = &claim;
    if let Err(WorkerError::Panicked(message)) = &result {
        tracing::warn!(
            experiment = %c.experiment_id, world = %c.world, planner = %c.planner,
            run_index = c.run_index, attempt = c.attempt, error = %message, "run panicked"
        );
        let retried = until_stored("returning a panicked run", || {
            store.retry(&claim, message, config.policy.max_attempts)
        })
        .await;
        if retried == Retry::Failed {
            signals
                .telemetry
                .run_finished(&claim.planner, "failed", None);
            signals.progress.publish(&claim.experiment_id);
        }
        return;
    }
    match &result {
        Ok(r) => tracing::info!(
            experiment = %c.experiment_id, world = %c.world, planner = %c.planner,
            run_index = c.run_index, attempt = c.attempt,
            outcome = r.outcome.name(), wall_ms = r.wall_ms, "run finished"
        ),
        Err(e) => tracing::warn!(
            experiment = %c.experiment_id, world = %c.world, planner = %c.planner,
            run_index = c.run_index, attempt = c.attempt, error = %e, "run failed"
        ),
    }
    let result = result.map_err(|e| e.to_string());
    if until_stored("storing a run", || store.finish(&claim, &result)).await {
        match &result {
            Ok(r) => signals.telemetry.run_finished(
                &claim.planner,
                r.outcome.name(),
                Some(r.wall_ms / 1e3),
            ),
            Err(_) => signals
                .telemetry
                .run_finished(&claim.planner, "failed", None),
        }
        signals.progress.publish(&claim.experiment_id);
    } else {
        tracing::info!(
            experiment = %claim.experiment_id, run_index = claim.run_index,
            attempt = claim.attempt,
            "result dropped: the run was cancelled, or claimed again after its lease expired"
        );
    }
}
