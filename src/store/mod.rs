//! The store: worlds, experiments and runs, in SQLite (the embedded default, WAL
//! mode) or PostgreSQL (shared by any number of processes), through sqlx's `Any`
//! driver so that every query is written once. Schemas in `migrations/sqlite` and
//! `migrations/postgres`, applied at open; the same text in every column on both.
//!
//! The `runs` table doubles as the job queue. Every planned run is inserted as
//! `pending` with its experiment, in one transaction. A worker claims a small
//! batch ([`Store::claim`]): each claimed run becomes `running` with a lease (the
//! claiming process and an expiry by the database's clock) and its claim count
//! (`attempts`) goes up by one. The attempt is the fencing token: [`Store::finish`] stores a
//! result only while the run is still `running` under that same attempt, so a run
//! is never stored twice, and the late result of a run whose lease expired and was
//! claimed again, or whose experiment was cancelled, is dropped. A lease the owner
//! stops renewing ([`Store::renew`]) expires, and the next claim by anyone takes
//! the run again. An attempt is spent when the run starts: a worker marks each
//! claimed run `started` ([`Store::start`]) just before it executes, which
//! counts one in `spent`; a run that has spent `max_attempts` and fails again
//! (a panic, a lost lease, a dead process) ends `failed`. A claim that lapses
//! before its run started spends nothing. A SQLite process that dies leaves its
//! runs `running`; the next start ([`Store::release_running`]) returns them,
//! those that started still spent, so a run that kills its process still runs
//! out of attempts.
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
//! one that had something to write succeeded (an empty commit proves nothing:
//! it goes through on a full disk). Deadlock and serialization aborts and pool
//! timeouts are not storage faults; a write PostgreSQL aborted for a conflict
//! is run again, a few times, before its caller sees the error.
//!
//! With SQLite, one process owns the file: the store holds an exclusive `flock`
//! on it and a second process is refused at start.

mod disk;
mod episodes;
mod experiments;
mod health;
mod maps;
mod migrations;
mod queue;
mod runs;
mod tx;
mod worlds;

pub use disk::{FreeSpace, MinFree};
pub use episodes::SlotState;
pub use experiments::{CancelOutcome, ExperimentFilter, ExperimentRow, NewExperiment};
pub use health::NotReady;
pub use maps::MapEntry;
pub use queue::{Claim, LeasePolicy, Released, Retry};
pub use runs::{FailedRun, RunFilter, RunState, StoredRun};

use health::WriteHealth;
use sqlx::any::AnyPoolOptions;
use sqlx::{AnyPool, Executor};
use std::str::FromStr;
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
    /// The SQLite store's filesystem has less free space than it must keep:
    /// new data is refused before SQLite's own writes fail.
    #[error(
        "the store's filesystem ({dir}) has {free} bytes free, under the {min_free} it must \
         keep (--min-free-disk); nothing was stored: free some space and try again"
    )]
    Full {
        /// The database file's directory.
        dir: String,
        /// Bytes free.
        free: u64,
        /// Bytes to keep free.
        min_free: u64,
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

impl StoreError {
    /// Whether trying again soon may succeed with nothing repaired: a wait for
    /// a connection that timed out, or a transaction PostgreSQL aborted for a
    /// deadlock or a serialization failure that kept recurring after the
    /// store's own tries (the queue's writes go on retrying with backoff; a
    /// request is answered 503 with Retry-After).
    pub fn is_transient(&self) -> bool {
        match self {
            StoreError::Db(sqlx::Error::PoolTimedOut) => true,
            StoreError::Db(e) => tx::is_conflict(e),
            _ => false,
        }
    }
}

impl StoreError {
    /// Whether the store is out of space: under its free-space minimum, or the
    /// database said its disk is full (SQLite's `SQLITE_FULL`, PostgreSQL's
    /// `disk_full`, 53100).
    pub fn is_full(&self) -> bool {
        match self {
            StoreError::Full { .. } => true,
            StoreError::Db(e) => e
                .as_database_error()
                .and_then(|d| d.code())
                .is_some_and(|code| code == "13" || code == "53100"),
            _ => false,
        }
    }
}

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

/// Which database engine a store runs on.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Backend {
    /// One SQLite file (or memory), owned by one process.
    Sqlite,
    /// A PostgreSQL database, shared by any number of processes.
    Postgres,
}

/// How long a PostgreSQL query waits for a connection of its pool.
const PG_ACQUIRE_TIMEOUT: Duration = Duration::from_secs(10);

/// The channel PostgreSQL notifies with an experiment id whenever its progress
/// changes (a run stored, the experiment cancelled).
pub const PROGRESS_CHANNEL: &str = "pathlab_progress";
/// The channel PostgreSQL notifies when runs are queued.
pub const QUEUE_CHANNEL: &str = "pathlab_queue";

/// The store.
#[derive(Clone, Debug)]
pub struct Store {
    pool: AnyPool,
    backend: Backend,
    /// The PostgreSQL URL, for listeners (None on SQLite).
    url: Option<String>,
    health: Arc<WriteHealth>,
    /// A SQLite file store's filesystem and the space it must keep free.
    room: Option<Arc<disk::Room>>,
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
                .acquire_timeout(PG_ACQUIRE_TIMEOUT)
                .connect(db)
                .await?;
            migrations::postgres().run(&pool).await?;
            return Ok(Store {
                pool,
                backend: Backend::Postgres,
                url: Some(db.to_string()),
                health,
                room: None,
                _owner: None,
            });
        }
        if db.contains("://") && !db.starts_with("sqlite://") {
            return Err(StoreError::BadUrl(db.to_string()));
        }
        let memory = db == "sqlite::memory:" || db == ":memory:";
        let (url, owner, room) = if memory {
            ("sqlite::memory:".to_string(), None, None)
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
            let dir = match path.parent() {
                Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
                _ => std::path::PathBuf::from("."),
            };
            (
                format!("sqlite://{}?mode=rwc", sqlite_url_path(&path)),
                Some(Arc::new(file)),
                Some(Arc::new(disk::Room {
                    dir,
                    min_free: MinFree::Auto,
                })),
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
        migrations::sqlite().run(&pool).await?;
        Ok(Store {
            pool,
            backend: Backend::Sqlite,
            url: None,
            health,
            room,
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

    /// A handle on the same database for a thread with a runtime of its own
    /// (the lease renewer), or None when this one serves it as well. On
    /// PostgreSQL a pool of one connection, opened on first use from the
    /// calling runtime: a socket is driven by the runtime that opened it, so a
    /// connection of the main pool stalls whenever that runtime is starved.
    /// SQLite's connections run on threads of their own and are shared.
    pub(crate) fn for_own_runtime(&self) -> Result<Option<Store>> {
        match (self.backend, &self.url) {
            (Backend::Postgres, Some(url)) => {
                let pool = AnyPoolOptions::new()
                    .max_connections(1)
                    .acquire_timeout(PG_ACQUIRE_TIMEOUT)
                    .connect_lazy(url)?;
                Ok(Some(Store {
                    pool,
                    ..self.clone()
                }))
            }
            _ => Ok(None),
        }
    }

    /// Closes every connection, after the queries in flight finish.
    pub async fn close(&self) {
        self.pool.close().await;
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

fn parse_json<T: serde::de::DeserializeOwned>(text: &str, what: &str) -> Result<T> {
    serde_json::from_str(text).map_err(|e| StoreError::Corrupt(format!("{what}: {e}")))
}

#[cfg(test)]
mod tests {
    use super::*;

    pub(super) fn rt() -> tokio::runtime::Runtime {
        tokio::runtime::Builder::new_current_thread()
            .enable_all()
            .build()
            .unwrap()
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
}
