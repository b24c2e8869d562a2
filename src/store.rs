//! The store: worlds, experiments and runs in SQLite (sqlx, WAL mode), schema in
//! `migrations/`, applied at open.
//!
//! The `runs` table doubles as the job queue. Every planned run is inserted as
//! `pending` with the experiment, in one transaction; a worker claims the oldest
//! pending run (`running`) and later stores its record (`done`) or error
//! (`failed`) only if the run is still `running`, so a run is never stored twice,
//! and a cancelled run's late result is dropped. The unique key on (experiment,
//! world, planner, run index) makes double planning impossible too. A process that
//! dies leaves claimed runs `running`; [`Store::release_running`] returns them to
//! the queue at the next start. One server process per database file: the store
//! holds an exclusive lock on it, and a second process is refused at start.

use crate::run::RunRecord;
use crate::world::World;
use sqlx::sqlite::{SqliteConnectOptions, SqliteJournalMode, SqlitePoolOptions, SqliteSynchronous};
use sqlx::{QueryBuilder, Row, SqlitePool};
use std::str::FromStr;
use std::time::Duration;

/// Why the store failed.
#[derive(Debug, thiserror::Error)]
pub enum StoreError {
    /// The database refused or failed.
    #[error("database error: {0}")]
    Db(#[from] sqlx::Error),
    /// The schema could not be brought up to date.
    #[error("database migration failed: {0}")]
    Migrate(#[from] sqlx::migrate::MigrateError),
    /// A stored value does not parse (the file was edited by hand or is damaged).
    #[error("stored data is damaged: {0}")]
    Corrupt(String),
    /// The database file cannot be opened or created.
    #[error("cannot open the database {path}: {source}")]
    Open {
        /// The file.
        path: String,
        /// Why.
        source: std::io::Error,
    },
    /// Another process has the database file open.
    #[error(
        "{path} is in use by another pathlab process; one process serves a SQLite file \
         (stop the other one, or give this one another --db)"
    )]
    InUse {
        /// The file.
        path: String,
    },
}

type Result<T> = std::result::Result<T, StoreError>;

const NOW: &str = "strftime('%Y-%m-%dT%H:%M:%fZ', 'now')";

/// What inserting a world did.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum WorldInsert {
    /// Stored under a new id.
    Created,
    /// The same world was already stored under that id.
    Unchanged,
    /// A different world already has that id.
    Conflict,
}

/// An experiment's stored row and progress.
#[derive(Clone, Debug, PartialEq)]
pub struct ExperimentRow {
    /// Id.
    pub id: String,
    /// The accepted request as JSON.
    pub spec_json: String,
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

/// An experiment's lifecycle state.
#[derive(
    Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize, utoipa::ToSchema,
)]
#[serde(rename_all = "snake_case")]
pub enum Status {
    /// No run claimed yet.
    Queued,
    /// Some runs claimed, not all finished.
    Running,
    /// Every run finished with a record.
    Done,
    /// Every run finished, and at least one with an error.
    Failed,
    /// Cancelled before it finished.
    Cancelled,
}

impl Status {
    /// The status's name, as in the APIs.
    pub fn name(self) -> &'static str {
        match self {
            Status::Queued => "queued",
            Status::Running => "running",
            Status::Done => "done",
            Status::Failed => "failed",
            Status::Cancelled => "cancelled",
        }
    }

    /// Whether nothing more will happen to the experiment.
    pub fn is_final(self) -> bool {
        matches!(self, Status::Done | Status::Failed | Status::Cancelled)
    }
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

/// A run a worker has claimed.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Claim {
    /// The run's row id.
    pub id: i64,
    /// Its experiment.
    pub experiment_id: String,
    /// World id (= name).
    pub world: String,
    /// Planner name.
    pub planner: String,
    /// Run index.
    pub run_index: u32,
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

/// Which runs to list.
#[derive(Clone, Debug, Default)]
pub struct RunFilter {
    /// Only this world.
    pub world: Option<String>,
    /// Only this planner.
    pub planner: Option<String>,
    /// Only rows after this row id (the paging cursor).
    pub after: Option<i64>,
    /// At most this many.
    pub limit: Option<u32>,
    /// Load the trajectories too.
    pub trajectory: bool,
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

/// The SQLite store.
#[derive(Clone, Debug)]
pub struct Store {
    pool: SqlitePool,
    /// The database file, held with an exclusive advisory lock (`flock`) for the
    /// store's life: one process per SQLite file, because this process's workers
    /// are the only ones that return its dead runs to the queue.
    _owner: Option<std::sync::Arc<std::fs::File>>,
}

impl Store {
    /// Opens (creating if needed) the database at `db`: a file path, a `sqlite:` URL,
    /// or `sqlite::memory:` for a throwaway database; applies the migrations.
    pub async fn open(db: &str) -> Result<Store> {
        let memory = db == "sqlite::memory:" || db == ":memory:";
        let options = if memory {
            SqliteConnectOptions::from_str("sqlite::memory:")?
        } else if db.starts_with("sqlite:") {
            SqliteConnectOptions::from_str(db)?.create_if_missing(true)
        } else {
            SqliteConnectOptions::new()
                .filename(db)
                .create_if_missing(true)
        };
        let owner = if memory || options.get_filename() == std::path::Path::new(":memory:") {
            None
        } else {
            Some(std::sync::Arc::new(lock_file(options.get_filename())?))
        };
        let options = options
            .journal_mode(if memory {
                SqliteJournalMode::Memory
            } else {
                SqliteJournalMode::Wal
            })
            // WAL with NORMAL keeps every committed transaction across a process
            // crash; only a power loss may drop the last ones.
            .synchronous(SqliteSynchronous::Normal)
            .busy_timeout(Duration::from_secs(10))
            .foreign_keys(true);
        // Each connection to `:memory:` is its own database, so a memory store
        // has exactly one connection, kept open for the pool's life.
        let pool = if memory {
            SqlitePoolOptions::new()
                .max_connections(1)
                .min_connections(1)
                .idle_timeout(None)
                .max_lifetime(None)
                .connect_with(options)
                .await?
        } else {
            SqlitePoolOptions::new()
                .max_connections(8)
                .connect_with(options)
                .await?
        };
        sqlx::migrate!("./migrations").run(&pool).await?;
        Ok(Store {
            pool,
            _owner: owner,
        })
    }

    /// Closes every connection, after the queries in flight finish.
    pub async fn close(&self) {
        self.pool.close().await;
    }

    /// Stores a world under `id` unless that id is taken.
    pub async fn insert_world(&self, id: &str, world: &World) -> Result<WorldInsert> {
        let json = serde_json::to_string(world).expect("worlds serialise");
        let mut tx = self.pool.begin().await?;
        let existing: Option<String> =
            sqlx::query_scalar("SELECT world_json FROM worlds WHERE id = ?")
                .bind(id)
                .fetch_optional(&mut *tx)
                .await?;
        let outcome = match existing {
            Some(old) if old == json => WorldInsert::Unchanged,
            Some(_) => WorldInsert::Conflict,
            None => {
                sqlx::query("INSERT INTO worlds (id, world_json) VALUES (?, ?)")
                    .bind(id)
                    .bind(&json)
                    .execute(&mut *tx)
                    .await?;
                WorldInsert::Created
            }
        };
        tx.commit().await?;
        Ok(outcome)
    }

    /// The world stored under `id`.
    pub async fn world(&self, id: &str) -> Result<Option<World>> {
        let json: Option<String> = sqlx::query_scalar("SELECT world_json FROM worlds WHERE id = ?")
            .bind(id)
            .fetch_optional(&self.pool)
            .await?;
        json.map(|j| parse_json(&j, "world")).transpose()
    }

    /// Every stored world, oldest first.
    pub async fn worlds(&self) -> Result<Vec<(String, World)>> {
        let rows = sqlx::query("SELECT id, world_json FROM worlds ORDER BY created_at, id")
            .fetch_all(&self.pool)
            .await?;
        rows.iter()
            .map(|r| Ok((r.get("id"), parse_json(r.get("world_json"), "world")?)))
            .collect()
    }

    /// Number of runs waiting or running, over all experiments.
    pub async fn queued_runs(&self) -> Result<u64> {
        let n: i64 =
            sqlx::query_scalar("SELECT COUNT(*) FROM runs WHERE state IN ('pending', 'running')")
                .fetch_one(&self.pool)
                .await?;
        Ok(n as u64)
    }

    /// Stores an experiment and all its runs as pending, in one transaction, unless
    /// that would put more than `max_queued` runs in the queue; then returns the
    /// queue's length instead and stores nothing.
    pub async fn insert_experiment(
        &self,
        id: &str,
        spec_json: &str,
        worlds_json: &str,
        runs: &[(String, String, u32)],
        max_queued: u64,
    ) -> Result<std::result::Result<(), u64>> {
        // BEGIN IMMEDIATE: the queue check and the insert see the same queue.
        let mut conn = self.pool.acquire().await?;
        sqlx::query("BEGIN IMMEDIATE").execute(&mut *conn).await?;
        let result = async {
            let queued: i64 = sqlx::query_scalar(
                "SELECT COUNT(*) FROM runs WHERE state IN ('pending', 'running')",
            )
            .fetch_one(&mut *conn)
            .await?;
            if queued as u64 + runs.len() as u64 > max_queued {
                return Ok(Err(queued as u64));
            }
            sqlx::query(
                "INSERT INTO experiments (id, spec_json, worlds_json, planned) VALUES (?, ?, ?, ?)",
            )
            .bind(id)
            .bind(spec_json)
            .bind(worlds_json)
            .bind(runs.len() as i64)
            .execute(&mut *conn)
            .await?;
            for chunk in runs.chunks(500) {
                let mut q = QueryBuilder::new(
                    "INSERT INTO runs (experiment_id, world, planner, run_index) ",
                );
                q.push_values(chunk, |mut b, (world, planner, index)| {
                    b.push_bind(id)
                        .push_bind(world)
                        .push_bind(planner)
                        .push_bind(i64::from(*index));
                });
                q.build().execute(&mut *conn).await?;
            }
            Ok::<_, sqlx::Error>(Ok(()))
        }
        .await;
        match result {
            Ok(Ok(())) => {
                sqlx::query("COMMIT").execute(&mut *conn).await?;
                Ok(Ok(()))
            }
            Ok(Err(queued)) => {
                sqlx::query("ROLLBACK").execute(&mut *conn).await?;
                Ok(Err(queued))
            }
            Err(e) => {
                // The connection may be mid-transaction; roll back before it returns
                // to the pool, and report the original error.
                let _ = sqlx::query("ROLLBACK").execute(&mut *conn).await;
                Err(e.into())
            }
        }
    }

    /// One experiment's row.
    pub async fn experiment(&self, id: &str) -> Result<Option<ExperimentRow>> {
        let row = sqlx::query(&format!("{EXPERIMENT_COLUMNS} WHERE id = ?"))
            .bind(id)
            .fetch_optional(&self.pool)
            .await?;
        Ok(row.as_ref().map(experiment_row))
    }

    /// A page of experiments, newest first (submission time, then id).
    pub async fn experiments(&self, f: &ExperimentFilter) -> Result<Vec<ExperimentRow>> {
        let status = match f.status {
            None => "1",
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
        let rows = sqlx::query(&format!(
            "{EXPERIMENT_COLUMNS}
             WHERE (?1 IS NULL OR (created_at, id) < (?1, ?2))
               AND (?3 IS NULL OR created_at >= ?3) AND ({status})
             ORDER BY created_at DESC, id DESC LIMIT ?4"
        ))
        .bind(f.before.as_ref().map(|b| &b.0))
        .bind(f.before.as_ref().map(|b| &b.1))
        .bind(&f.since)
        .bind(f.limit.map_or(-1, i64::from))
        .fetch_all(&self.pool)
        .await?;
        Ok(rows.iter().map(experiment_row).collect())
    }

    /// The worlds an experiment was submitted with, as JSON.
    pub async fn experiment_worlds(&self, id: &str) -> Result<Option<Vec<World>>> {
        let json: Option<String> =
            sqlx::query_scalar("SELECT worlds_json FROM experiments WHERE id = ?")
                .bind(id)
                .fetch_optional(&self.pool)
                .await?;
        json.map(|j| parse_json(&j, "experiment worlds"))
            .transpose()
    }

    /// The first few errors of an experiment's failed runs.
    pub async fn run_errors(&self, id: &str, limit: u32) -> Result<Vec<(Claim, String)>> {
        let rows = sqlx::query(
            "SELECT id, world, planner, run_index, error FROM runs
             WHERE experiment_id = ? AND state = 'failed' ORDER BY id LIMIT ?",
        )
        .bind(id)
        .bind(i64::from(limit))
        .fetch_all(&self.pool)
        .await?;
        Ok(rows
            .iter()
            .map(|r| {
                (
                    Claim {
                        id: r.get("id"),
                        experiment_id: id.to_string(),
                        world: r.get("world"),
                        planner: r.get("planner"),
                        run_index: r.get::<i64, _>("run_index") as u32,
                    },
                    r.get("error"),
                )
            })
            .collect())
    }

    /// Cancels an experiment: its unfinished runs will not run, or are dropped when
    /// they finish.
    pub async fn cancel(&self, id: &str) -> Result<CancelOutcome> {
        let mut tx = self.pool.begin().await?;
        let updated = sqlx::query(&format!(
            "UPDATE experiments SET cancelled_at = {NOW}
             WHERE id = ? AND cancelled_at IS NULL AND done + failed < planned"
        ))
        .bind(id)
        .execute(&mut *tx)
        .await?;
        if updated.rows_affected() == 0 {
            let exists: Option<i64> = sqlx::query_scalar("SELECT 1 FROM experiments WHERE id = ?")
                .bind(id)
                .fetch_optional(&mut *tx)
                .await?;
            tx.commit().await?;
            return Ok(if exists.is_some() {
                CancelOutcome::AlreadyFinal
            } else {
                CancelOutcome::NotFound
            });
        }
        sqlx::query(
            "UPDATE runs SET state = 'cancelled'
             WHERE experiment_id = ? AND state IN ('pending', 'running')",
        )
        .bind(id)
        .execute(&mut *tx)
        .await?;
        tx.commit().await?;
        Ok(CancelOutcome::Cancelled)
    }

    /// Returns runs a previous process claimed but never finished to the queue.
    pub async fn release_running(&self) -> Result<u64> {
        let r = sqlx::query("UPDATE runs SET state = 'pending' WHERE state = 'running'")
            .execute(&self.pool)
            .await?;
        Ok(r.rows_affected())
    }

    /// Claims the oldest pending run, if any.
    pub async fn claim(&self) -> Result<Option<Claim>> {
        let mut tx = self.pool.begin().await?;
        let row = sqlx::query(
            "UPDATE runs SET state = 'running'
             WHERE id = (SELECT id FROM runs WHERE state = 'pending' ORDER BY id LIMIT 1)
             RETURNING id, experiment_id, world, planner, run_index",
        )
        .fetch_optional(&mut *tx)
        .await?;
        let Some(row) = row else {
            tx.commit().await?;
            return Ok(None);
        };
        let claim = Claim {
            id: row.get("id"),
            experiment_id: row.get("experiment_id"),
            world: row.get("world"),
            planner: row.get("planner"),
            run_index: row.get::<i64, _>("run_index") as u32,
        };
        sqlx::query(&format!(
            "UPDATE experiments SET started_at = COALESCE(started_at, {NOW}) WHERE id = ?"
        ))
        .bind(&claim.experiment_id)
        .execute(&mut *tx)
        .await?;
        tx.commit().await?;
        Ok(Some(claim))
    }

    /// Stores a claimed run's result, if the run is still claimed (not cancelled or
    /// already stored); returns whether it was stored.
    pub async fn finish(
        &self,
        claim: &Claim,
        result: &std::result::Result<RunRecord, String>,
    ) -> Result<bool> {
        let (state, outcome, record, trajectory, error) = match result {
            Ok(r) => {
                let mut without = r.clone();
                let traj = std::mem::take(&mut without.trajectory);
                (
                    "done",
                    Some(r.outcome.name()),
                    Some(serde_json::to_string(&without).expect("records serialise")),
                    Some(serde_json::to_string(&traj).expect("trajectories serialise")),
                    None,
                )
            }
            Err(e) => ("failed", None, None, None, Some(e.as_str())),
        };
        let mut tx = self.pool.begin().await?;
        let updated = sqlx::query(&format!(
            "UPDATE runs SET state = ?, outcome = ?, record_json = ?, trajectory_json = ?,
                 error = ?, finished_at = {NOW}
             WHERE id = ? AND state = 'running'"
        ))
        .bind(state)
        .bind(outcome)
        .bind(record)
        .bind(trajectory)
        .bind(error)
        .bind(claim.id)
        .execute(&mut *tx)
        .await?;
        if updated.rows_affected() == 0 {
            tx.commit().await?;
            return Ok(false);
        }
        let (done, failed) = if result.is_ok() { (1, 0) } else { (0, 1) };
        sqlx::query(&format!(
            "UPDATE experiments SET done = done + ?, failed = failed + ?,
                 finished_at = CASE WHEN done + failed + 1 >= planned THEN {NOW}
                                    ELSE finished_at END
             WHERE id = ?"
        ))
        .bind(done)
        .bind(failed)
        .bind(&claim.experiment_id)
        .execute(&mut *tx)
        .await?;
        tx.commit().await?;
        Ok(true)
    }

    /// An experiment's stored run records in plan order, with their row ids (the
    /// paging cursor).
    pub async fn runs(&self, experiment_id: &str, f: &RunFilter) -> Result<Vec<(i64, RunRecord)>> {
        let columns = if f.trajectory {
            "id, record_json, trajectory_json"
        } else {
            "id, record_json, NULL AS trajectory_json"
        };
        let rows = sqlx::query(&format!(
            "SELECT {columns} FROM runs
             WHERE experiment_id = ? AND state = 'done'
               AND (?2 IS NULL OR world = ?2) AND (?3 IS NULL OR planner = ?3) AND id > ?4
             ORDER BY id LIMIT ?5"
        ))
        .bind(experiment_id)
        .bind(&f.world)
        .bind(&f.planner)
        .bind(f.after.unwrap_or(0))
        .bind(f.limit.map_or(-1, i64::from))
        .fetch_all(&self.pool)
        .await?;
        rows.iter()
            .map(|r| {
                let mut record: RunRecord = parse_json(r.get("record_json"), "run record")?;
                if let Some(t) = r.get::<Option<&str>, _>("trajectory_json") {
                    record.trajectory = parse_json(t, "trajectory")?;
                }
                Ok((r.get("id"), record))
            })
            .collect()
    }

    /// How many times each (world, planner, run index) of an experiment is stored
    /// as done: a check that no run was stored twice.
    pub async fn duplicate_runs(&self, experiment_id: &str) -> Result<u64> {
        let n: i64 = sqlx::query_scalar(
            "SELECT COUNT(*) FROM (SELECT 1 FROM runs WHERE experiment_id = ?
             GROUP BY world, planner, run_index HAVING COUNT(*) > 1)",
        )
        .bind(experiment_id)
        .fetch_one(&self.pool)
        .await?;
        Ok(n as u64)
    }
}

/// Creates the database file if needed and takes an exclusive lock on it, or says
/// which file another process holds. (SQLite's own locks are POSIX record locks;
/// this `flock` is independent of them, so other readers, e.g. `sqlite3`, still
/// work.)
fn lock_file(path: &std::path::Path) -> Result<std::fs::File> {
    let shown = path.display().to_string();
    let file = std::fs::OpenOptions::new()
        .read(true)
        .write(true)
        .create(true)
        .truncate(false)
        .open(path)
        .map_err(|source| StoreError::Open {
            path: shown.clone(),
            source,
        })?;
    match file.try_lock() {
        Ok(()) => Ok(file),
        Err(std::fs::TryLockError::WouldBlock) => Err(StoreError::InUse { path: shown }),
        Err(std::fs::TryLockError::Error(source)) => Err(StoreError::Open {
            path: shown,
            source,
        }),
    }
}

const EXPERIMENT_COLUMNS: &str = "SELECT id, spec_json, planned, done, failed, created_at,
    started_at, finished_at, cancelled_at FROM experiments";

fn experiment_row(r: &sqlx::sqlite::SqliteRow) -> ExperimentRow {
    ExperimentRow {
        id: r.get("id"),
        spec_json: r.get("spec_json"),
        planned: r.get::<i64, _>("planned") as u64,
        done: r.get::<i64, _>("done") as u64,
        failed: r.get::<i64, _>("failed") as u64,
        created_at: r.get("created_at"),
        started_at: r.get("started_at"),
        finished_at: r.get("finished_at"),
        cancelled_at: r.get("cancelled_at"),
    }
}

fn parse_json<T: serde::de::DeserializeOwned>(text: &str, what: &str) -> Result<T> {
    serde_json::from_str(text).map_err(|e| StoreError::Corrupt(format!("{what}: {e}")))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rt() -> tokio::runtime::Runtime {
        tokio::runtime::Builder::new_current_thread()
            .enable_all()
            .build()
            .unwrap()
    }

    #[test]
    fn queue_claims_in_order_and_stores_each_run_once() {
        rt().block_on(async {
            let s = Store::open("sqlite::memory:").await.unwrap();
            let runs: Vec<_> = (0..3).map(|i| ("easy".into(), "astar".into(), i)).collect();
            s.insert_experiment("e1", "{}", "[]", &runs, 10)
                .await
                .unwrap()
                .unwrap();
            // Over the queue limit: nothing stored.
            assert_eq!(
                s.insert_experiment("e2", "{}", "[]", &runs, 5)
                    .await
                    .unwrap(),
                Err(3)
            );
            assert!(s.experiment("e2").await.unwrap().is_none());
            let c0 = s.claim().await.unwrap().unwrap();
            assert_eq!(c0.run_index, 0);
            assert_eq!(
                s.experiment("e1").await.unwrap().unwrap().status(),
                Status::Running
            );
            assert!(s.finish(&c0, &Err("boom".into())).await.unwrap());
            // A second store of the same claim is refused.
            assert!(!s.finish(&c0, &Err("again".into())).await.unwrap());
            let c1 = s.claim().await.unwrap().unwrap();
            assert_eq!(c1.run_index, 1);
            // A crash leaves c1 running; the next start returns it to the queue.
            assert_eq!(s.release_running().await.unwrap(), 1);
            assert_eq!(s.claim().await.unwrap().unwrap().run_index, 1);
            let row = s.experiment("e1").await.unwrap().unwrap();
            assert_eq!((row.planned, row.done, row.failed), (3, 0, 1));
            assert_eq!(s.cancel("e1").await.unwrap(), CancelOutcome::Cancelled);
            assert_eq!(s.cancel("e1").await.unwrap(), CancelOutcome::AlreadyFinal);
            assert_eq!(s.cancel("nope").await.unwrap(), CancelOutcome::NotFound);
            assert!(s.claim().await.unwrap().is_none());
            assert_eq!(s.duplicate_runs("e1").await.unwrap(), 0);
        });
    }

    #[test]
    fn worlds_are_immutable_under_their_id() {
        rt().block_on(async {
            let s = Store::open("sqlite::memory:").await.unwrap();
            let mut w = crate::world::builtin("easy").unwrap();
            w.name = "mine".into();
            assert_eq!(
                s.insert_world("mine", &w).await.unwrap(),
                WorldInsert::Created
            );
            assert_eq!(
                s.insert_world("mine", &w).await.unwrap(),
                WorldInsert::Unchanged
            );
            w.goal = [4.0, 4.0];
            assert_eq!(
                s.insert_world("mine", &w).await.unwrap(),
                WorldInsert::Conflict
            );
            assert_eq!(s.world("mine").await.unwrap().unwrap().goal, [4.5, 4.5]);
        });
    }
}
