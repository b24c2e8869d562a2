//! Stored runs: an experiment's records a page at a time, its failed runs'
//! errors, and the queue state of each run.

use super::{parse_json, Claim, Result, Store};
use pathlab_core::run::RunRecord;
use sqlx::Row;

/// Which runs to list.
#[derive(Clone, Debug, Default)]
pub struct RunFilter {
    /// Only this world.
    pub world: Option<String>,
    /// Only this planner.
    pub planner: Option<String>,
    /// Only runs that ended so (an [`Outcome`](pathlab_core::run::Outcome) name).
    pub outcome: Option<&'static str>,
    /// Only rows after this row id (the paging cursor).
    pub after: Option<i64>,
    /// At most this many.
    pub limit: Option<u32>,
    /// Load the trajectories too.
    pub trajectory: bool,
}

/// A failed run: its last claim and the error it ended with.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct FailedRun {
    /// The run and its last attempt.
    pub claim: Claim,
    /// The error stored with it.
    pub error: String,
}

/// A stored run record and its row id (the paging cursor).
#[derive(Clone, Debug, PartialEq)]
pub struct StoredRun {
    /// Row id, increasing in plan order.
    pub row: i64,
    /// The record.
    pub record: RunRecord,
}

/// The stored records of experiment $1 with world $2, planner $3 and outcome
/// $4, each filter off when empty.
const RUNS_MATCHING: &str = "WHERE experiment_id = $1 AND state = 'done'
    AND ($2 = '' OR world = $2) AND ($3 = '' OR planner = $3) AND ($4 = '' OR outcome = $4)";

impl Store {
    /// The first few errors of an experiment's failed runs.
    pub async fn run_errors(&self, id: &str, limit: u32) -> Result<Vec<FailedRun>> {
        let rows = sqlx::query(
            "SELECT id, attempts, world, planner, run_index, error FROM runs
             WHERE experiment_id = $1 AND state = 'failed' ORDER BY id LIMIT $2",
        )
        .bind(id)
        .bind(i64::from(limit))
        .fetch_all(&self.pool)
        .await?;
        Ok(rows
            .iter()
            .map(|r| FailedRun {
                claim: Claim {
                    id: r.get("id"),
                    attempt: r.get("attempts"),
                    experiment_id: id.to_string(),
                    world: r.get("world"),
                    planner: r.get("planner"),
                    run_index: r.get::<i64, _>("run_index") as u32,
                },
                error: r.get("error"),
            })
            .collect())
    }

    /// An experiment's stored run records in plan order, with their row ids (the
    /// paging cursor).
    pub async fn runs(&self, experiment_id: &str, f: &RunFilter) -> Result<Vec<StoredRun>> {
        let columns = if f.trajectory {
            "id, record_json, trajectory_json"
        } else {
            "id, record_json, NULL AS trajectory_json"
        };
        let rows = sqlx::query(&format!(
            "SELECT {columns} FROM runs {RUNS_MATCHING} AND id > $5 ORDER BY id LIMIT $6"
        ))
        .bind(experiment_id)
        .bind(f.world.as_deref().unwrap_or(""))
        .bind(f.planner.as_deref().unwrap_or(""))
        .bind(f.outcome.unwrap_or(""))
        .bind(f.after.unwrap_or(0))
        .bind(f.limit.map_or(i64::MAX, i64::from))
        .fetch_all(&self.pool)
        .await?;
        rows.iter()
            .map(|r| {
                let mut record: RunRecord = parse_json(r.get("record_json"), "run record")?;
                if let Some(t) = r.get::<Option<String>, _>("trajectory_json") {
                    record.trajectory = parse_json(&t, "trajectory")?;
                }
                Ok(StoredRun {
                    row: r.get("id"),
                    record,
                })
            })
            .collect()
    }

    /// How many stored run records of an experiment pass `f`'s world, planner
    /// and outcome filters (its cursor and limit aside).
    pub async fn count_runs(&self, experiment_id: &str, f: &RunFilter) -> Result<u64> {
        let n: i64 = sqlx::query_scalar(&format!("SELECT COUNT(*) FROM runs {RUNS_MATCHING}"))
            .bind(experiment_id)
            .bind(f.world.as_deref().unwrap_or(""))
            .bind(f.planner.as_deref().unwrap_or(""))
            .bind(f.outcome.unwrap_or(""))
            .fetch_one(&self.pool)
            .await?;
        Ok(n as u64)
    }

    /// How many (world, planner, run index) of an experiment have more than one
    /// row: a check that no run was planned twice.
    pub async fn duplicate_runs(&self, experiment_id: &str) -> Result<u64> {
        let n: i64 = sqlx::query_scalar(
            "SELECT COUNT(*) FROM (SELECT 1 FROM runs WHERE experiment_id = $1
             GROUP BY world, planner, run_index HAVING COUNT(*) > 1) AS twice",
        )
        .bind(experiment_id)
        .fetch_one(&self.pool)
        .await?;
        Ok(n as u64)
    }

    /// Each run of an experiment: (world, planner, run index, state, attempts),
    /// in plan order; for tests and operators.
    pub async fn run_states(&self, experiment_id: &str) -> Result<Vec<RunState>> {
        let rows = sqlx::query(
            "SELECT world, planner, run_index, state, attempts FROM runs
             WHERE experiment_id = $1 ORDER BY id",
        )
        .bind(experiment_id)
        .fetch_all(&self.pool)
        .await?;
        Ok(rows
            .iter()
            .map(|r| RunState {
                world: r.get("world"),
                planner: r.get("planner"),
                run_index: r.get::<i64, _>("run_index") as u32,
                state: r.get("state"),
                attempts: r.get::<i64, _>("attempts") as u32,
            })
            .collect())
    }
}

/// One run's place in the queue.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct RunState {
    /// World id.
    pub world: String,
    /// Planner name.
    pub planner: String,
    /// Run index.
    pub run_index: u32,
    /// pending, running, done, failed or cancelled.
    pub state: String,
    /// Claims so far.
    pub attempts: u32,
}
