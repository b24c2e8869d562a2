//! The worker pool: a fixed number of async tasks that claim pending runs from the
//! store, execute each on tokio's blocking pool (simulation is CPU work and must
//! not stall the runtime), and store each result as soon as it exists.
//!
//! Runs are deterministic (SPEC §4), so a run claimed twice, after a crash, gives
//! the same record; the store keeps only the first. On shutdown a worker stops
//! claiming, lets its run in flight finish and stores it, then exits.

use crate::api::ExperimentSpec;
use crate::experiment::{Experiment, RunSlot};
use crate::run::{oracle_length, RunError, RunRecord};
use crate::store::{Claim, Store, StoreError};
use std::collections::HashMap;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{Arc, Mutex, OnceLock};
use std::time::Duration;
use tokio::sync::{broadcast, watch, Notify};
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
    /// The stored spec does not parse.
    #[error("stored spec of experiment {id}: {source}")]
    Spec {
        /// The experiment.
        id: String,
        /// Why it does not parse.
        source: serde_json::Error,
    },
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

/// The state shared between the workers and the API.
#[derive(Clone, Debug)]
pub struct Signals {
    /// Woken when runs are queued.
    pub wake: Arc<Notify>,
    /// The id of every experiment whose progress changed.
    pub progress: broadcast::Sender<String>,
    /// Becomes `true` when the server starts shutting down.
    pub shutdown: watch::Receiver<bool>,
    /// Workers executing a run now.
    pub busy: Arc<AtomicUsize>,
    /// Counters and histograms for `/metrics`.
    pub telemetry: Arc<crate::telemetry::Telemetry>,
}

impl Signals {
    /// Fresh signals that follow `shutdown`.
    pub fn new(shutdown: watch::Receiver<bool>) -> Signals {
        Signals {
            wake: Arc::new(Notify::new()),
            progress: broadcast::channel(1024).0,
            shutdown,
            busy: Arc::new(AtomicUsize::new(0)),
            telemetry: Default::default(),
        }
    }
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
        let spec: ExperimentSpec =
            serde_json::from_str(&row.spec_json).map_err(|source| WorkerError::Spec {
                id: id.to_string(),
                source,
            })?;
        let worlds = store.experiment_worlds(id).await?.unwrap_or_default();
        let job = Arc::new(Job {
            oracles: worlds.iter().map(|_| OnceLock::new()).collect(),
            experiment: Experiment {
                worlds,
                planners: spec.planners,
                runs: spec.runs,
                seed: spec.seed,
                params: spec.params,
            },
        });
        let mut cache = self.0.lock().expect("job cache");
        if cache.len() >= JOB_CACHE {
            cache.clear();
        }
        cache.insert(id.to_string(), job.clone());
        Ok(job)
    }
}

/// The running workers.
pub struct WorkerPool {
    handles: Vec<JoinHandle<()>>,
}

impl WorkerPool {
    /// Starts `workers` workers (at least one).
    pub fn start(store: Store, workers: usize, signals: Signals) -> WorkerPool {
        let jobs = Arc::new(Jobs::default());
        let handles = (0..workers.max(1))
            .map(|n| {
                let (store, signals, jobs) = (store.clone(), signals.clone(), jobs.clone());
                tokio::spawn(async move { work(n, store, signals, jobs).await })
            })
            .collect();
        WorkerPool { handles }
    }

    /// Waits for every worker to stop (they stop once shutdown is signalled and
    /// their run in flight is stored), at most `grace`; returns whether all stopped.
    pub async fn join(self, grace: Duration) -> bool {
        let all = async {
            for h in self.handles {
                let _ = h.await;
            }
        };
        tokio::time::timeout(grace, all).await.is_ok()
    }
}

async fn work(n: usize, store: Store, mut signals: Signals, jobs: Arc<Jobs>) {
    tracing::debug!(worker = n, "worker started");
    loop {
        if *signals.shutdown.borrow() {
            break;
        }
        let claim = match store.claim().await {
            Ok(Some(c)) => c,
            Ok(None) => {
                tokio::select! {
                    _ = signals.wake.notified() => {}
                    _ = tokio::time::sleep(Duration::from_millis(500)) => {}
                    _ = signals.shutdown.changed() => {}
                }
                continue;
            }
            Err(e) => {
                tracing::error!(worker = n, error = %e, "cannot claim a run");
                tokio::time::sleep(Duration::from_secs(1)).await;
                continue;
            }
        };
        let result = match jobs.get(&store, &claim.experiment_id).await {
            Ok(job) => {
                signals.busy.fetch_add(1, Ordering::SeqCst);
                let c = claim.clone();
                let joined = tokio::task::spawn_blocking(move || job.run(&c)).await;
                signals.busy.fetch_sub(1, Ordering::SeqCst);
                match joined {
                    Ok(r) => r,
                    Err(e) => Err(WorkerError::Panicked(e.to_string())),
                }
            }
            Err(e) => Err(e),
        };
        match &result {
            Ok(r) => tracing::info!(
                experiment = %claim.experiment_id, world = %claim.world,
                planner = %claim.planner, run_index = claim.run_index,
                outcome = r.outcome.name(), wall_ms = r.wall_ms, "run finished"
            ),
            Err(e) => tracing::warn!(
                experiment = %claim.experiment_id, world = %claim.world,
                planner = %claim.planner, run_index = claim.run_index,
                error = %e, "run failed"
            ),
        }
        let result = result.map_err(|e| e.to_string());
        match store.finish(&claim, &result).await {
            Ok(true) => {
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
                let _ = signals.progress.send(claim.experiment_id.clone());
            }
            Ok(false) => tracing::info!(
                experiment = %claim.experiment_id, run_index = claim.run_index,
                "result dropped: the run was cancelled"
            ),
            // The run stays claimed; the next start returns it to the queue.
            Err(e) => tracing::error!(error = %e, "cannot store a run"),
        }
    }
    tracing::debug!(worker = n, "worker stopped");
}
