//! The store: worlds, experiments and runs, in SQLite (the embedded default, WAL
//! mode) or PostgreSQL (shared by any number of processes), through sqlx's `Any`
//! driver so that every query is written once. Schemas in `migrations/sqlite` and
//! `migrations/postgres`, applied at open; the same text in every column on both.
//!
//! The `runs` table doubles as the job queue. Every planned run is inserted as
//! `pending` with its experiment, in one transaction. A worker claims a small
//! batch ([`Store::claim`]): each claimed run becomes `running` with a lease (the
//! claiming process and an expiry by the database's clock) and its attempt count
//! goes up by one. The attempt is the fencing token: [`Store::finish`] stores a
//! result only while the run is still `running` under that same attempt, so a run
//! is never stored twice, and the late result of a run whose lease expired and was
//! claimed again, or whose experiment was cancelled, is dropped. A lease the owner
//! stops renewing ([`Store::renew`]) expires, and the next claim by anyone takes
//! the run again, until it has had `max_attempts`; then it ends `failed`.
//!
//! Which runs a claim takes (the scheduling rule): first runs whose lease expired;
//! then pending runs of the open experiment with the highest `priority`, among
//! equals the one claimed least recently (`claim_seq`, bumped at every claim),
//! which makes claims round-robin across running experiments; within an
//! experiment, in plan order.
//!
//! Every write is one transaction (`BEGIN IMMEDIATE` on SQLite, so that two
//! writers never deadlock on a lock upgrade; `FOR UPDATE SKIP LOCKED` on
//! PostgreSQL, so that concurrent claimers take different runs). A failed
//! statement or commit rolls the transaction back before the connection returns
//! to the pool, or closes the connection if even that fails: an error never
//! leaves a transaction open (an open one held SQLite's write lock forever).
//! Writes that fail are counted, and [`Store::writable`] says whether the last
//! one succeeded.
//!
//! With SQLite, one process owns the file: the store holds an exclusive `flock`
//! on it and a second process is refused at start.

use crate::occupancy::{MapInfo, OccupancyMap};
use crate::run::RunRecord;
use crate::world::World;
use sqlx::any::{AnyPoolOptions, AnyRow};
use sqlx::pool::PoolConnection;
use sqlx::{Any, AnyConnection, AnyPool, Executor, Row};
use std::str::FromStr;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::Arc;
use std::time::Duration;

/// Why the store failed.
#[derive(Debug, thiserror::Error)]
pub enum StoreError {
    /// The database refused or failed.
    #[error("database error: {0}")]
    Db(#[from] sqlx::Error),
    /// The `--db` value names no database this store can open.
    #[error(
        "{0:?} is not a database: give a SQLite file path, sqlite:PATH, sqlite::memory: \
         or a postgres:// URL"
    )]
    BadUrl(String),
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

/// What inserting a world or a map did.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Insert {
    /// Stored under a new id.
    Created,
    /// The same world or map was already stored under that id.
    Unchanged,
    /// A different one already has that id.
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
    /// Which claim of the run this is (1 for the first): the fencing token.
    pub attempt: i64,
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

/// Which database engine a store runs on.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Backend {
    /// One SQLite file (or memory), owned by one process.
    Sqlite,
    /// A PostgreSQL database, shared by any number of processes.
    Postgres,
}

/// How a worker process claims: its lease length, batch size and attempt limit.
#[derive(Clone, Debug)]
pub struct LeasePolicy {
    /// How long a claim holds a run without a renewal.
    pub ttl: Duration,
    /// Runs taken per claim.
    pub batch: u32,
    /// Claims of one run before it ends `failed` (a panic or a lost lease each
    /// spends one).
    pub max_attempts: u32,
}

impl Default for LeasePolicy {
    fn default() -> Self {
        LeasePolicy {
            ttl: Duration::from_secs(30),
            batch: 2,
            max_attempts: 3,
        }
    }
}

/// What returning a failed attempt to the queue did.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Retry {
    /// Pending again, for another attempt.
    Requeued,
    /// That was its last attempt: the run ended `failed`.
    Failed,
    /// The claim no longer held the run (reclaimed or cancelled).
    Lost,
}

/// The channel PostgreSQL notifies with an experiment id whenever its progress
/// changes (a run stored, the experiment cancelled).
pub const PROGRESS_CHANNEL: &str = "pathlab_progress";
/// The channel PostgreSQL notifies when runs are queued.
pub const QUEUE_CHANNEL: &str = "pathlab_queue";

/// Write failures, shared by every clone of a store.
#[derive(Debug, Default)]
struct WriteHealth {
    failing: AtomicBool,
    failures: AtomicU64,
}

/// The store.
#[derive(Clone, Debug)]
pub struct Store {
    pool: AnyPool,
    backend: Backend,
    /// The PostgreSQL URL, for listeners (None on SQLite).
    url: Option<String>,
    health: Arc<WriteHealth>,
    /// The SQLite file, held with an exclusive advisory lock (`flock`) for the
    /// store's life: one process per SQLite file, because this process's workers
    /// are the only ones that return its dead runs to the queue.
    _owner: Option<Arc<std::fs::File>>,
}

/// Ensures `s` reaches SQLite's URL parser as the file name it is (which
/// percent-decodes it and splits at `?`).
fn sqlite_url_path(path: &std::path::Path) -> String {
    let mut out = String::new();
    for c in path.to_string_lossy().chars() {
        match c {
            '%' => out.push_str("%25"),
            '?' => out.push_str("%3F"),
            '#' => out.push_str("%23"),
            c => out.push(c),
        }
    }
    out
}

impl Store {
    /// Opens (creating if needed) the database `db`: a SQLite file path, a
    /// `sqlite:` URL, `sqlite::memory:` for a throwaway database, or a
    /// `postgres://` URL; applies the migrations.
    pub async fn open(db: &str) -> Result<Store> {
        sqlx::any::install_default_drivers();
        let health = Arc::new(WriteHealth::default());
        if db.starts_with("postgres://") || db.starts_with("postgresql://") {
            let pool = AnyPoolOptions::new()
                .max_connections(16)
                .acquire_timeout(Duration::from_secs(10))
                .connect(db)
                .await?;
            sqlx::migrate!("./migrations/postgres").run(&pool).await?;
            return Ok(Store {
                pool,
                backend: Backend::Postgres,
                url: Some(db.to_string()),
                health,
                _owner: None,
            });
        }
        if db.contains("://") && !db.starts_with("sqlite://") {
            return Err(StoreError::BadUrl(db.to_string()));
        }
        let memory = db == "sqlite::memory:" || db == ":memory:";
        let (url, owner) = if memory {
            ("sqlite::memory:".to_string(), None)
        } else {
            let path = if db.starts_with("sqlite:") {
                sqlx::sqlite::SqliteConnectOptions::from_str(db)?
                    .get_filename()
                    .to_path_buf()
            } else {
                std::path::PathBuf::from(db)
            };
            if path.as_os_str() == ":memory:" || path.as_os_str().is_empty() {
                return Err(StoreError::BadUrl(db.to_string()));
            }
            let file = lock_file(&path)?;
            (
                format!("sqlite://{}?mode=rwc", sqlite_url_path(&path)),
                Some(Arc::new(file)),
            )
        };
        let options = AnyPoolOptions::new().after_connect(|conn, _| {
            Box::pin(async move {
                // WAL with NORMAL keeps every committed transaction across a
                // process crash; only a power loss may drop the last ones.
                conn.execute(
                    "PRAGMA busy_timeout = 10000; PRAGMA foreign_keys = ON; \
                     PRAGMA synchronous = NORMAL",
                )
                .await?;
                Ok(())
            })
        });
        // Each connection to `:memory:` is its own database, so a memory store
        // has exactly one connection, kept open for the pool's life.
        let pool = if memory {
            options
                .max_connections(1)
                .min_connections(1)
                .idle_timeout(None)
                .max_lifetime(None)
                .connect(&url)
                .await?
        } else {
            let pool = options.max_connections(8).connect(&url).await?;
            sqlx::query("PRAGMA journal_mode = WAL")
                .execute(&pool)
                .await?;
            pool
        };
        sqlx::migrate!("./migrations/sqlite").run(&pool).await?;
        Ok(Store {
            pool,
            backend: Backend::Sqlite,
            url: None,
            health,
            _owner: owner,
        })
    }

    /// The engine.
    pub fn backend(&self) -> Backend {
        self.backend
    }

    /// The PostgreSQL URL (for [`sqlx::postgres::PgListener`]), None on SQLite.
    pub fn postgres_url(&self) -> Option<&str> {
        self.url.as_deref()
    }

    /// Closes every connection, after the queries in flight finish.
    pub async fn close(&self) {
        self.pool.close().await;
    }

    /// Whether the last write succeeded.
    pub fn writable(&self) -> bool {
        !self.health.failing.load(Ordering::SeqCst)
    }

    /// Writes that failed since the store opened.
    pub fn write_failures(&self) -> u64 {
        self.health.failures.load(Ordering::SeqCst)
    }

    /// The time now, as the store writes it (`YYYY-MM-DDTHH:MM:SS.mmmZ`, UTC).
    fn now(&self) -> &'static str {
        match self.backend {
            Backend::Sqlite => "strftime('%Y-%m-%dT%H:%M:%fZ', 'now')",
            Backend::Postgres => {
                "to_char(clock_timestamp() AT TIME ZONE 'UTC', 'YYYY-MM-DD\"T\"HH24:MI:SS.MS\"Z\"')"
            }
        }
    }

    /// Milliseconds since the Unix epoch, by the database's clock (so that every
    /// process judges leases by one clock).
    fn now_ms(&self) -> &'static str {
        match self.backend {
            Backend::Sqlite => "CAST((julianday('now') - 2440587.5) * 86400000.0 AS INTEGER)",
            Backend::Postgres => "CAST(extract(epoch FROM clock_timestamp()) * 1000 AS BIGINT)",
        }
    }

    /// `FOR UPDATE SKIP LOCKED` where the engine has row locks.
    fn skip_locked(&self) -> &'static str {
        match self.backend {
            Backend::Sqlite => "",
            Backend::Postgres => "FOR UPDATE SKIP LOCKED",
        }
    }

    /// Starts a write transaction on a connection of its own.
    async fn begin(&self) -> Result<PoolConnection<Any>> {
        let begin = match self.backend {
            // IMMEDIATE takes the write lock now: two deferred transactions that
            // both read and then write would deadlock on the upgrade.
            Backend::Sqlite => "BEGIN IMMEDIATE",
            Backend::Postgres => "BEGIN",
        };
        let mut conn = match self.pool.acquire().await {
            Ok(c) => c,
            Err(e) => return Err(self.write_failed(e.into())),
        };
        if let Err(e) = sqlx::query(begin).execute(&mut *conn).await {
            self.abandon(conn).await;
            return Err(self.write_failed(e.into()));
        }
        Ok(conn)
    }

    /// Commits if `result` is Ok, rolls back otherwise; a transaction that
    /// cannot be ended is closed with its connection.
    async fn end<T>(&self, mut conn: PoolConnection<Any>, result: Result<T>) -> Result<T> {
        match result {
            Ok(value) => match sqlx::query("COMMIT").execute(&mut *conn).await {
                Ok(_) => {
                    self.health.failing.store(false, Ordering::SeqCst);
                    Ok(value)
                }
                Err(e) => {
                    // SQLite keeps a transaction whose COMMIT failed (disk full)
                    // open, with its write lock.
                    self.abandon(conn).await;
                    Err(self.write_failed(e.into()))
                }
            },
            Err(e) => {
                self.abandon(conn).await;
                Err(self.write_failed(e))
            }
        }
    }

    /// Rolls back whatever `conn` has open, or closes it if that fails.
    async fn abandon(&self, mut conn: PoolConnection<Any>) {
        if sqlx::query("ROLLBACK").execute(&mut *conn).await.is_err() {
            let _ = conn.close().await;
        }
    }

    fn write_failed(&self, e: StoreError) -> StoreError {
        // A write that found nothing wrong with the store (a damaged stored
        // value) is not a storage fault.
        if !matches!(e, StoreError::Corrupt(_)) {
            self.health.failing.store(true, Ordering::SeqCst);
            self.health.failures.fetch_add(1, Ordering::SeqCst);
        }
        e
    }

    /// Writes one row: the readiness probe of a store whose writes failed.
    pub async fn probe_write(&self) -> Result<()> {
        let mut conn = self.begin().await?;
        let r = sqlx::query(&format!(
            "INSERT INTO probe (id, at) VALUES (1, {now})
             ON CONFLICT (id) DO UPDATE SET at = {now}",
            now = self.now()
        ))
        .execute(&mut *conn)
        .await
        .map(|_| ())
        .map_err(StoreError::from);
        self.end(conn, r).await
    }

    /// Stores a world under `id` unless that id is taken.
    pub async fn insert_world(&self, id: &str, world: &World) -> Result<Insert> {
        let json = serde_json::to_string(world).expect("worlds serialise");
        let mut conn = self.begin().await?;
        let r = async {
            let existing: Option<String> =
                sqlx::query_scalar("SELECT world_json FROM worlds WHERE id = $1")
                    .bind(id)
                    .fetch_optional(&mut *conn)
                    .await?;
            Ok(match existing {
                Some(old) if old == json => Insert::Unchanged,
                Some(_) => Insert::Conflict,
                None => {
                    sqlx::query(&format!(
                        "INSERT INTO worlds (id, world_json, created_at) VALUES ($1, $2, {})",
                        self.now()
                    ))
                    .bind(id)
                    .bind(&json)
                    .execute(&mut *conn)
                    .await?;
                    Insert::Created
                }
            })
        }
        .await;
        self.end(conn, r).await
    }

    /// The world stored under `id`.
    pub async fn world(&self, id: &str) -> Result<Option<World>> {
        let json: Option<String> =
            sqlx::query_scalar("SELECT world_json FROM worlds WHERE id = $1")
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

    /// Stores a map under its name unless that name is taken by a different map.
    pub async fn insert_map(&self, map: &OccupancyMap) -> Result<Insert> {
        let meta = serde_json::to_string(&map.info()).expect("map info serialises");
        let cells: Vec<u8> = map.data.iter().map(|&v| v as u8).collect();
        let mut conn = self.begin().await?;
        let r = async {
            let existing = sqlx::query("SELECT meta_json, cells FROM maps WHERE id = $1")
                .bind(&map.name)
                .fetch_optional(&mut *conn)
                .await?;
            Ok(match existing {
                Some(row) => {
                    let same = row.get::<String, _>("meta_json") == meta
                        && row.get::<Vec<u8>, _>("cells") == cells;
                    if same {
                        Insert::Unchanged
                    } else {
                        Insert::Conflict
                    }
                }
                None => {
                    sqlx::query(&format!(
                        "INSERT INTO maps (id, meta_json, cells, created_at) VALUES ($1, $2, $3, {})",
                        self.now()
                    ))
                    .bind(&map.name)
                    .bind(&meta)
                    .bind(cells.clone())
                    .execute(&mut *conn)
                    .await?;
                    Insert::Created
                }
            })
        }
        .await;
        self.end(conn, r).await
    }

    /// The map stored under `id`.
    pub async fn map(&self, id: &str) -> Result<Option<OccupancyMap>> {
        let Some(row) = sqlx::query("SELECT meta_json, cells FROM maps WHERE id = $1")
            .bind(id)
            .fetch_optional(&self.pool)
            .await?
        else {
            return Ok(None);
        };
        let info: MapInfo = parse_json(row.get("meta_json"), "map info")?;
        let cells: Vec<u8> = row.get("cells");
        if cells.len() != info.width * info.height {
            return Err(StoreError::Corrupt(format!(
                "map {id:?} holds {} cells, not {} x {}",
                cells.len(),
                info.width,
                info.height
            )));
        }
        Ok(Some(OccupancyMap::from_info(
            id.to_string(),
            info,
            cells.into_iter().map(|b| b as i8).collect(),
        )))
    }

    /// Up to `limit` stored maps by id, from just after `after`: (id, info).
    pub async fn maps(&self, after: &str, limit: u32) -> Result<Vec<(String, MapInfo)>> {
        let rows = sqlx::query("SELECT id, meta_json FROM maps WHERE id > $1 ORDER BY id LIMIT $2")
            .bind(after)
            .bind(i64::from(limit))
            .fetch_all(&self.pool)
            .await?;
        rows.iter()
            .map(|r| Ok((r.get("id"), parse_json(r.get("meta_json"), "map info")?)))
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
        priority: i64,
        runs: &[(String, String, u32)],
        max_queued: u64,
    ) -> Result<std::result::Result<(), u64>> {
        let mut conn = self.begin().await?;
        let r = async {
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
            if queued as u64 + runs.len() as u64 > max_queued {
                return Ok(Err(queued as u64));
            }
            sqlx::query(&format!(
                "INSERT INTO experiments (id, spec_json, worlds_json, planned, priority, created_at)
                 VALUES ($1, $2, $3, $4, $5, {})",
                self.now()
            ))
            .bind(id)
            .bind(spec_json)
            .bind(worlds_json)
            .bind(runs.len() as i64)
            .bind(priority)
            .execute(&mut *conn)
            .await?;
            for chunk in runs.chunks(500) {
                // Numbered placeholders ($1...), which both engines read
                // (sqlx's query builder writes `?` for Any, which PostgreSQL does not).
                let values: Vec<String> = (0..chunk.len())
                    .map(|i| {
                        let n = 4 * i;
                        format!("(${}, ${}, ${}, ${})", n + 1, n + 2, n + 3, n + 4)
                    })
                    .collect();
                let sql = format!(
                    "INSERT INTO runs (experiment_id, world, planner, run_index) VALUES {}",
                    values.join(", ")
                );
                let mut q = sqlx::query(&sql);
                for (world, planner, index) in chunk {
                    q = q
                        .bind(id)
                        .bind(world.as_str())
                        .bind(planner.as_str())
                        .bind(i64::from(*index));
                }
                q.execute(&mut *conn).await?;
            }
            self.notify(&mut conn, QUEUE_CHANNEL, id).await?;
            Ok(Ok(()))
        }
        .await;
        self.end(conn, r).await
    }

    /// Tells other processes (PostgreSQL only; delivered at commit).
    async fn notify(&self, conn: &mut AnyConnection, channel: &str, payload: &str) -> Result<()> {
        if self.backend == Backend::Postgres {
            sqlx::query("SELECT pg_notify($1, $2)")
                .bind(channel)
                .bind(payload)
                .execute(conn)
                .await?;
        }
        Ok(())
    }

    /// One experiment's row.
    pub async fn experiment(&self, id: &str) -> Result<Option<ExperimentRow>> {
        let row = sqlx::query(&format!("{EXPERIMENT_COLUMNS} WHERE id = $1"))
            .bind(id)
            .fetch_optional(&self.pool)
            .await?;
        Ok(row.as_ref().map(experiment_row))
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
        Ok(rows.iter().map(experiment_row).collect())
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

    /// The first few errors of an experiment's failed runs.
    pub async fn run_errors(&self, id: &str, limit: u32) -> Result<Vec<(Claim, String)>> {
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
            .map(|r| {
                (
                    Claim {
                        id: r.get("id"),
                        attempt: r.get("attempts"),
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
        let mut conn = self.begin().await?;
        let r = async {
            // Runs before their experiment, the order every writer locks them in.
            sqlx::query(
                "UPDATE runs SET state = 'cancelled', lease_owner = NULL, lease_expires = NULL
                 WHERE experiment_id = $1 AND state IN ('pending', 'running')",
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
                self.notify(&mut conn, PROGRESS_CHANNEL, id).await?;
                return Ok(CancelOutcome::Cancelled);
            }
            let exists: Option<i64> = sqlx::query_scalar("SELECT 1 FROM experiments WHERE id = $1")
                .bind(id)
                .fetch_optional(&mut *conn)
                .await?;
            Ok(if exists.is_some() {
                CancelOutcome::AlreadyFinal
            } else {
                CancelOutcome::NotFound
            })
        }
        .await;
        // A final experiment has no unfinished runs, so the runs update above
        // changed nothing then, and committing it is harmless.
        self.end(conn, r).await
    }

    /// Returns the runs a previous process left claimed to the queue (without
    /// spending an attempt); SQLite only, whose file only this process can
    /// have open. On PostgreSQL other processes may hold them: their leases
    /// decide.
    pub async fn release_running(&self) -> Result<u64> {
        if self.backend == Backend::Postgres {
            return Ok(0);
        }
        let mut conn = self.begin().await?;
        let r = sqlx::query(
            "UPDATE runs SET state = 'pending', attempts = MAX(attempts - 1, 0),
                 lease_owner = NULL, lease_expires = NULL
             WHERE state = 'running'",
        )
        .execute(&mut *conn)
        .await
        .map(|r| r.rows_affected())
        .map_err(StoreError::from);
        self.end(conn, r).await
    }

    /// Claims up to `policy.batch` runs for `owner`, by the scheduling rule in the
    /// module comment. Runs whose lease expired after their last attempt end
    /// `failed` here instead.
    pub async fn claim(&self, owner: &str, policy: &LeasePolicy) -> Result<Vec<Claim>> {
        let batch = i64::from(policy.batch.max(1));
        let ttl_ms = policy.ttl.as_millis().min(i64::MAX as u128) as i64;
        let mut conn = self.begin().await?;
        let r = async {
            let mut ids: Vec<(i64, String)> = Vec::new();
            // Lost leases first: their runs have waited longest.
            let expired = sqlx::query(&format!(
                "SELECT id, experiment_id, attempts, error FROM runs
                 WHERE state = 'running' AND lease_expires < {now_ms}
                 ORDER BY lease_expires LIMIT $1 {skip}",
                now_ms = self.now_ms(),
                skip = self.skip_locked()
            ))
            .bind(batch)
            .fetch_all(&mut *conn)
            .await?;
            for r in &expired {
                let id: i64 = r.get("id");
                let experiment: String = r.get("experiment_id");
                let attempts: i64 = r.get("attempts");
                if attempts >= i64::from(policy.max_attempts) {
                    let last: Option<String> = r.get("error");
                    let error = format!(
                        "gave up after {attempts} attempts: the worker running it stopped \
                         renewing its lease{}",
                        last.map(|e| format!(" (an earlier attempt: {e})"))
                            .unwrap_or_default()
                    );
                    self.end_failed(&mut conn, id, &experiment, &error).await?;
                } else {
                    ids.push((id, experiment));
                }
            }
            if ids.is_empty() {
                let open: Vec<String> = sqlx::query_scalar(
                    "SELECT id FROM experiments
                     WHERE cancelled_at IS NULL AND finished_at IS NULL
                       AND EXISTS (SELECT 1 FROM runs
                                   WHERE runs.experiment_id = experiments.id
                                     AND runs.state = 'pending')
                     ORDER BY priority DESC, claim_seq, created_at, id LIMIT 16",
                )
                .fetch_all(&mut *conn)
                .await?;
                for experiment in open {
                    let pending: Vec<i64> = sqlx::query_scalar(&format!(
                        "SELECT id FROM runs WHERE experiment_id = $1 AND state = 'pending'
                         ORDER BY id LIMIT $2 {}",
                        self.skip_locked()
                    ))
                    .bind(&experiment)
                    .bind(batch)
                    .fetch_all(&mut *conn)
                    .await?;
                    if !pending.is_empty() {
                        ids.extend(pending.into_iter().map(|id| (id, experiment.clone())));
                        break;
                    }
                }
            }
            let mut claims = Vec::with_capacity(ids.len());
            let mut experiments: Vec<&str> = Vec::new();
            for (id, experiment) in &ids {
                let row = sqlx::query(&format!(
                    "UPDATE runs SET state = 'running', attempts = attempts + 1,
                         lease_owner = $1, lease_expires = {} + $2
                     WHERE id = $3
                     RETURNING id, attempts, experiment_id, world, planner, run_index",
                    self.now_ms()
                ))
                .bind(owner)
                .bind(ttl_ms)
                .bind(*id)
                .fetch_one(&mut *conn)
                .await?;
                claims.push(claim_row(&row));
                if !experiments.contains(&experiment.as_str()) {
                    experiments.push(experiment);
                }
            }
            for experiment in experiments {
                sqlx::query(&format!(
                    "UPDATE experiments SET
                         claim_seq = (SELECT COALESCE(MAX(claim_seq), 0) + 1 FROM experiments),
                         started_at = COALESCE(started_at, {})
                     WHERE id = $1",
                    self.now()
                ))
                .bind(experiment)
                .execute(&mut *conn)
                .await?;
            }
            Ok(claims)
        }
        .await;
        self.end(conn, r).await
    }

    /// Ends a run `failed` with `error` and counts it in its experiment.
    async fn end_failed(
        &self,
        conn: &mut AnyConnection,
        id: i64,
        experiment: &str,
        error: &str,
    ) -> Result<()> {
        sqlx::query(&format!(
            "UPDATE runs SET state = 'failed', error = $1, finished_at = {},
                 lease_owner = NULL, lease_expires = NULL
             WHERE id = $2",
            self.now()
        ))
        .bind(error)
        .bind(id)
        .execute(&mut *conn)
        .await?;
        self.count_finished(conn, experiment, false).await
    }

    /// Adds one finished run to an experiment's counters.
    async fn count_finished(
        &self,
        conn: &mut AnyConnection,
        experiment: &str,
        done: bool,
    ) -> Result<()> {
        let (done, failed) = if done { (1i64, 0i64) } else { (0, 1) };
        sqlx::query(&format!(
            "UPDATE experiments SET done = done + $1, failed = failed + $2,
                 finished_at = CASE WHEN done + failed + 1 >= planned THEN {}
                                    ELSE finished_at END
             WHERE id = $3",
            self.now()
        ))
        .bind(done)
        .bind(failed)
        .bind(experiment)
        .execute(&mut *conn)
        .await?;
        self.notify(conn, PROGRESS_CHANNEL, experiment).await
    }

    /// Extends the lease of every run `owner` holds; returns how many it holds.
    pub async fn renew(&self, owner: &str, ttl: Duration) -> Result<u64> {
        let ttl_ms = ttl.as_millis().min(i64::MAX as u128) as i64;
        let mut conn = self.begin().await?;
        let r = sqlx::query(&format!(
            "UPDATE runs SET lease_expires = {} + $1 WHERE lease_owner = $2 AND state = 'running'",
            self.now_ms()
        ))
        .bind(ttl_ms)
        .bind(owner)
        .execute(&mut *conn)
        .await
        .map(|r| r.rows_affected())
        .map_err(StoreError::from);
        self.end(conn, r).await
    }

    /// Stores a claimed run's result if the claim still holds the run (not
    /// cancelled, not claimed again after its lease expired, not already
    /// stored); returns whether it was stored.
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
        let mut conn = self.begin().await?;
        let r = async {
            let updated = sqlx::query(&format!(
                "UPDATE runs SET state = $1, outcome = $2, record_json = $3,
                     trajectory_json = $4, error = $5, finished_at = {},
                     lease_owner = NULL, lease_expires = NULL
                 WHERE id = $6 AND state = 'running' AND attempts = $7",
                self.now()
            ))
            .bind(state)
            .bind(outcome)
            .bind(record)
            .bind(trajectory)
            .bind(error)
            .bind(claim.id)
            .bind(claim.attempt)
            .execute(&mut *conn)
            .await?;
            if updated.rows_affected() == 0 {
                return Ok(false);
            }
            self.count_finished(&mut conn, &claim.experiment_id, result.is_ok())
                .await?;
            Ok(true)
        }
        .await;
        self.end(conn, r).await
    }

    /// Ends a claimed run's attempt in `error` (a panic): pending again for
    /// another attempt, or `failed` with the error after `max_attempts`.
    pub async fn retry(&self, claim: &Claim, error: &str, max_attempts: u32) -> Result<Retry> {
        let mut conn = self.begin().await?;
        let r = async {
            if claim.attempt >= i64::from(max_attempts) {
                let held: Option<i64> = sqlx::query_scalar(
                    "SELECT id FROM runs WHERE id = $1 AND state = 'running' AND attempts = $2",
                )
                .bind(claim.id)
                .bind(claim.attempt)
                .fetch_optional(&mut *conn)
                .await?;
                if held.is_none() {
                    return Ok(Retry::Lost);
                }
                let error = format!("gave up after {} attempts: {error}", claim.attempt);
                self.end_failed(&mut conn, claim.id, &claim.experiment_id, &error)
                    .await?;
                return Ok(Retry::Failed);
            }
            let updated = sqlx::query(
                "UPDATE runs SET state = 'pending', error = $1,
                     lease_owner = NULL, lease_expires = NULL
                 WHERE id = $2 AND state = 'running' AND attempts = $3",
            )
            .bind(error)
            .bind(claim.id)
            .bind(claim.attempt)
            .execute(&mut *conn)
            .await?;
            Ok(if updated.rows_affected() == 1 {
                Retry::Requeued
            } else {
                Retry::Lost
            })
        }
        .await;
        self.end(conn, r).await
    }

    /// Returns claimed runs that never started to the queue, without spending
    /// their attempt (a worker shutting down with a batch half done).
    pub async fn release(&self, claims: &[Claim]) -> Result<()> {
        if claims.is_empty() {
            return Ok(());
        }
        let mut conn = self.begin().await?;
        let r = async {
            for c in claims {
                sqlx::query(
                    "UPDATE runs SET state = 'pending', attempts = attempts - 1,
                         lease_owner = NULL, lease_expires = NULL
                     WHERE id = $1 AND state = 'running' AND attempts = $2",
                )
                .bind(c.id)
                .bind(c.attempt)
                .execute(&mut *conn)
                .await?;
            }
            Ok(())
        }
        .await;
        self.end(conn, r).await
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
             WHERE experiment_id = $1 AND state = 'done'
               AND ($2 = '' OR world = $2) AND ($3 = '' OR planner = $3) AND id > $4
             ORDER BY id LIMIT $5"
        ))
        .bind(experiment_id)
        .bind(f.world.as_deref().unwrap_or(""))
        .bind(f.planner.as_deref().unwrap_or(""))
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
                Ok((r.get("id"), record))
            })
            .collect()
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

fn claim_row(r: &AnyRow) -> Claim {
    Claim {
        id: r.get("id"),
        attempt: r.get("attempts"),
        experiment_id: r.get("experiment_id"),
        world: r.get("world"),
        planner: r.get("planner"),
        run_index: r.get::<i64, _>("run_index") as u32,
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

fn experiment_row(r: &AnyRow) -> ExperimentRow {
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
            let one = LeasePolicy {
                batch: 1,
                ..LeasePolicy::default()
            };
            let runs: Vec<_> = (0..3).map(|i| ("easy".into(), "astar".into(), i)).collect();
            s.insert_experiment("e1", "{}", "[]", 0, &runs, 10)
                .await
                .unwrap()
                .unwrap();
            // Over the queue limit: nothing stored.
            assert_eq!(
                s.insert_experiment("e2", "{}", "[]", 0, &runs, 5)
                    .await
                    .unwrap(),
                Err(3)
            );
            assert!(s.experiment("e2").await.unwrap().is_none());
            let c0 = s.claim("w", &one).await.unwrap().remove(0);
            assert_eq!((c0.run_index, c0.attempt), (0, 1));
            assert_eq!(
                s.experiment("e1").await.unwrap().unwrap().status(),
                Status::Running
            );
            assert!(s.finish(&c0, &Err("boom".into())).await.unwrap());
            // A second store of the same claim is refused.
            assert!(!s.finish(&c0, &Err("again".into())).await.unwrap());
            let c1 = s.claim("w", &one).await.unwrap().remove(0);
            assert_eq!(c1.run_index, 1);
            // A crash leaves c1 running; the next start returns it to the queue
            // without spending an attempt.
            assert_eq!(s.release_running().await.unwrap(), 1);
            let again = s.claim("w", &one).await.unwrap().remove(0);
            assert_eq!((again.run_index, again.attempt), (1, 1));
            let row = s.experiment("e1").await.unwrap().unwrap();
            assert_eq!((row.planned, row.done, row.failed), (3, 0, 1));
            assert_eq!(s.cancel("e1").await.unwrap(), CancelOutcome::Cancelled);
            assert_eq!(s.cancel("e1").await.unwrap(), CancelOutcome::AlreadyFinal);
            assert_eq!(s.cancel("nope").await.unwrap(), CancelOutcome::NotFound);
            assert!(s.claim("w", &one).await.unwrap().is_empty());
            assert_eq!(s.duplicate_runs("e1").await.unwrap(), 0);
            assert!(s.writable());
            assert_eq!(s.write_failures(), 0);
        });
    }

    #[test]
    fn odd_database_names_are_refused_or_kept_as_file_names() {
        rt().block_on(async {
            let e = Store::open("mysql://localhost/x").await.unwrap_err();
            assert!(matches!(e, StoreError::BadUrl(_)), "{e}");
            let dir = std::env::temp_dir().join(format!("pathlab-store-{}", std::process::id()));
            std::fs::create_dir_all(&dir).unwrap();
            let odd = dir.join("a %20b?c#d.db");
            let s = Store::open(odd.to_str().unwrap()).await.unwrap();
            s.probe_write().await.unwrap();
            s.close().await;
            assert!(odd.exists(), "the file is named as given");
            std::fs::remove_dir_all(&dir).unwrap();
        });
    }

    #[test]
    fn worlds_are_immutable_under_their_id() {
        rt().block_on(async {
            let s = Store::open("sqlite::memory:").await.unwrap();
            let mut w = crate::world::builtin("easy").unwrap();
            w.name = "mine".into();
            assert_eq!(s.insert_world("mine", &w).await.unwrap(), Insert::Created);
            assert_eq!(s.insert_world("mine", &w).await.unwrap(), Insert::Unchanged);
            w.goal = [4.0, 4.0];
            assert_eq!(s.insert_world("mine", &w).await.unwrap(), Insert::Conflict);
            assert_eq!(s.world("mine").await.unwrap().unwrap().goal, [4.5, 4.5]);
        });
    }
}
