//! Experiments: the stored spec and worlds, the run counters and times, their
//! pages newest first, and cancellation.

use super::tx::{retry_conflicts, WriteKind};
use super::{parse_json, Backend, Result, Store, StoreError, PROGRESS_CHANNEL, QUEUE_CHANNEL};
use crate::job::{stored, ExperimentSpec, Status};
use pathlab_core::world::World;
use sqlx::any::AnyRow;
use sqlx::Row;

/// An experiment to store: its id, its spec, and the worlds it names, resolved
/// (kept with it, so that a world changed or removed later does not change it).
/// Its runs are the spec's plan over those worlds.
#[derive(Clone, Debug, PartialEq)]
pub struct NewExperiment {
    /// Id.
    pub id: String,
    /// What was submitted, parameters resolved.
    pub spec: ExperimentSpec,
    /// The worlds of `spec.worlds`, in that order.
    pub worlds: Vec<World>,
}

/// An experiment's stored row and progress.
#[derive(Clone, Debug, PartialEq)]
pub struct ExperimentRow {
    /// Id.
    pub id: String,
    /// The accepted request, parameters resolved.
    pub spec: ExperimentSpec,
    /// Runs planned.
    pub planned: u64,
    /// Runs stored with a record.
    pub done: u64,
    /// Runs that ended in an error.
    pub failed: u64,
    /// When it was submitted (UTC, RFC 3339).
    pub created_at: String,
    /// When a worker first claimed one of its runs.
    pub started_at: Option<String>,
    /// When its last run finished.
    pub finished_at: Option<String>,
    /// When it was cancelled.
    pub cancelled_at: Option<String>,
}

impl ExperimentRow {
    /// The experiment's state.
    pub fn status(&self) -> Status {
        if self.cancelled_at.is_some() {
            Status::Cancelled
        } else if self.done + self.failed >= self.planned {
            if self.failed > 0 {
                Status::Failed
            } else {
                Status::Done
            }
        } else if self.started_at.is_some() {
            Status::Running
        } else {
            Status::Queued
        }
    }
}

/// What cancelling did.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum CancelOutcome {
    /// Cancelled now.
    Cancelled,
    /// No such experiment.
    NotFound,
    /// It had already finished or been cancelled.
    AlreadyFinal,
}

/// Which experiments to list.
#[derive(Clone, Debug, Default)]
pub struct ExperimentFilter {
    /// Only experiments before this (created_at, id) in the newest-first order
    /// (the paging cursor).
    pub before: Option<(String, String)>,
    /// Only experiments in this state.
    pub status: Option<Status>,
    /// Only experiments submitted at or after this time, in the store's form
    /// (`YYYY-MM-DDTHH:MM:SS.mmmZ`).
    pub since: Option<String>,
    /// At most this many.
    pub limit: Option<u32>,
}

impl Store {
    /// Stores an experiment and all its runs as pending, in one transaction, unless
    /// that would put more than `max_queued` runs in the queue; then returns the
    /// queue's length instead and stores nothing.
    pub async fn insert_experiment(
        &self,
        new: &NewExperiment,
        max_queued: u64,
    ) -> Result<std::result::Result<(), u64>> {
        self.room_for_new_data()?;
        let id = new.id.as_str();
        let spec_json = stored::encode(&new.spec);
        let worlds_json = serde_json::to_string(&new.worlds).expect("worlds serialise");
        let experiment = new.spec.experiment(new.worlds.clone());
        // An external planner's runs wait for their episodes, never for a
        // worker, and take no place in the queue.
        let runs: Vec<(&str, &str, u32, &str)> = experiment
            .slots()
            .iter()
            .map(|s| {
                let planner = experiment.planners[s.planner].as_str();
                let external = new.spec.external.iter().any(|e| e == planner);
                (
                    experiment.worlds[s.world].name.as_str(),
                    planner,
                    s.run_index,
                    if external { EXTERNAL } else { "pending" },
                )
            })
            .collect();
        let queueing = runs.iter().filter(|r| r.3 == "pending").count() as u64;
        let priority = i64::from(new.spec.priority);
        retry_conflicts(|| {
            self.write(WriteKind::Adds, async |conn| {
                if self.backend == Backend::Postgres {
                    // Submissions one at a time, so that the queue check and the
                    // insert see the same queue (claims only shorten it).
                    sqlx::query("SELECT pg_advisory_xact_lock(7010)")
                        .execute(&mut *conn)
                        .await?;
                }
                let queued: i64 = sqlx::query_scalar(
                    "SELECT COUNT(*) FROM runs WHERE state IN ('pending', 'running')",
                )
                .fetch_one(&mut *conn)
                .await?;
                if queueing > 0 && queued as u64 + queueing > max_queued {
                    return Ok(Err(queued as u64));
                }
                sqlx::query(&format!(
                "INSERT INTO experiments (id, spec_json, worlds_json, planned, priority, created_at)
                 VALUES ($1, $2, $3, $4, $5, {})",
                self.now()
            ))
                .bind(id)
                .bind(&spec_json)
                .bind(&worlds_json)
                .bind(runs.len() as i64)
                .bind(priority)
                .execute(&mut *conn)
                .await?;
                for chunk in runs.chunks(500) {
                    // Numbered placeholders ($1...), which both engines read
                    // (sqlx's query builder writes `?` for Any, which PostgreSQL does not).
                    let values: Vec<String> = (0..chunk.len())
                        .map(|i| {
                            let n = 5 * i;
                            format!(
                                "(${}, ${}, ${}, ${}, ${})",
                                n + 1,
                                n + 2,
                                n + 3,
                                n + 4,
                                n + 5
                            )
                        })
                        .collect();
                    let sql = format!(
                        "INSERT INTO runs (experiment_id, world, planner, run_index, state) VALUES {}",
                        values.join(", ")
                    );
                    let mut q = sqlx::query(&sql);
                    for &(world, planner, index, state) in chunk {
                        q = q
                            .bind(id)
                            .bind(world)
                            .bind(planner)
                            .bind(i64::from(index))
                            .bind(state);
                    }
                    q.execute(&mut *conn).await?;
                }
                self.notify(conn, QUEUE_CHANNEL, id).await?;
                Ok(Ok(()))
            })
        })
        .await
    }

    /// One experiment's row.
    pub async fn experiment(&self, id: &str) -> Result<Option<ExperimentRow>> {
        let row = sqlx::query(&format!("{EXPERIMENT_COLUMNS} WHERE id = $1"))
            .bind(id)
            .fetch_optional(&self.pool)
            .await?;
        row.as_ref().map(experiment_row).transpose()
    }

    /// A page of experiments, newest first (submission time, then id).
    pub async fn experiments(&self, f: &ExperimentFilter) -> Result<Vec<ExperimentRow>> {
        let status = match f.status {
            None => "TRUE",
            Some(Status::Cancelled) => "cancelled_at IS NOT NULL",
            Some(Status::Done) => {
                "cancelled_at IS NULL AND done + failed >= planned AND failed = 0"
            }
            Some(Status::Failed) => {
                "cancelled_at IS NULL AND done + failed >= planned AND failed > 0"
            }
            Some(Status::Running) => {
                "cancelled_at IS NULL AND done + failed < planned AND started_at IS NOT NULL"
            }
            Some(Status::Queued) => {
                "cancelled_at IS NULL AND done + failed < planned AND started_at IS NULL"
            }
        };
        let (before, after) = match &f.before {
            Some((at, id)) => ("(created_at, id) < ($1, $2)", (at.as_str(), id.as_str())),
            None => ("$1 = $2", ("", "")),
        };
        let rows = sqlx::query(&format!(
            "{EXPERIMENT_COLUMNS}
             WHERE {before} AND created_at >= $3 AND ({status})
             ORDER BY created_at DESC, id DESC LIMIT $4"
        ))
        .bind(after.0)
        .bind(after.1)
        .bind(f.since.as_deref().unwrap_or(""))
        .bind(f.limit.map_or(i64::MAX, i64::from))
        .fetch_all(&self.pool)
        .await?;
        rows.iter().map(experiment_row).collect()
    }

    /// The worlds an experiment was submitted with.
    pub async fn experiment_worlds(&self, id: &str) -> Result<Option<Vec<World>>> {
        let json: Option<String> =
            sqlx::query_scalar("SELECT worlds_json FROM experiments WHERE id = $1")
                .bind(id)
                .fetch_optional(&self.pool)
                .await?;
        json.map(|j| parse_json(&j, "experiment worlds"))
            .transpose()
    }

    /// Cancels an experiment: its unfinished runs will not run, or are dropped when
    /// they finish.
    pub async fn cancel(&self, id: &str) -> Result<CancelOutcome> {
        // A final experiment has no unfinished runs, so the runs update above
        // changed nothing then, and committing it is harmless.
        retry_conflicts(|| {
            self.write(WriteKind::InPlace, async |conn| {
                // Runs before their experiment, the order every writer locks them in.
                sqlx::query(
                    "UPDATE runs SET state = 'cancelled', lease_owner = NULL, lease_expires = NULL
                 WHERE experiment_id = $1 AND state IN ('pending', 'running', 'external')",
                )
                .bind(id)
                .execute(&mut *conn)
                .await?;
                let updated = sqlx::query(&format!(
                    "UPDATE experiments SET cancelled_at = {}
                 WHERE id = $1 AND cancelled_at IS NULL AND done + failed < planned",
                    self.now()
                ))
                .bind(id)
                .execute(&mut *conn)
                .await?;
                if updated.rows_affected() == 1 {
                    self.notify(conn, PROGRESS_CHANNEL, id).await?;
                    return Ok(CancelOutcome::Cancelled);
                }
                let exists: Option<i64> =
                    sqlx::query_scalar("SELECT 1 FROM experiments WHERE id = $1")
                        .bind(id)
                        .fetch_optional(&mut *conn)
                        .await?;
                Ok(if exists.is_some() {
                    CancelOutcome::AlreadyFinal
                } else {
                    CancelOutcome::NotFound
                })
            })
        })
        .await
    }
}

/// The state of an external planner's run until its episode stores it.
pub(crate) const EXTERNAL: &str = "external";

const EXPERIMENT_COLUMNS: &str = "SELECT id, spec_json, planned, done, failed, created_at,
    started_at, finished_at, cancelled_at FROM experiments";

fn experiment_row(r: &AnyRow) -> Result<ExperimentRow> {
    let id: String = r.get("id");
    let spec = stored::decode(r.get("spec_json"))
        .map_err(|e| StoreError::Corrupt(format!("experiment {id} spec: {e}")))?;
    Ok(ExperimentRow {
        id,
        spec,
        planned: r.get::<i64, _>("planned") as u64,
        done: r.get::<i64, _>("done") as u64,
        failed: r.get::<i64, _>("failed") as u64,
        created_at: r.get("created_at"),
        started_at: r.get("started_at"),
        finished_at: r.get("finished_at"),
        cancelled_at: r.get("cancelled_at"),
    })
}
