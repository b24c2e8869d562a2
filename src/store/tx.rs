//! Transactions: every write runs in one, through [`Store::write`], which begins
//! it (`BEGIN IMMEDIATE` on SQLite), commits if the body succeeded and rolls back
//! otherwise, and closes a connection whose transaction cannot be ended. Only a
//! commit of a write that adds data ([`WriteKind::Adds`]) and wrote something
//! counts as proof that the store takes writes: an empty one (an idle claim, a
//! renewal of no lease) and an update in place (a renewal, a cancel) commit
//! even on a full disk.
//!
//! A transaction PostgreSQL aborts for a deadlock or a serialization failure
//! left nothing behind, so the store's public writes run it again
//! ([`retry_conflicts`]) a few times before the error reaches their caller.

use super::{Backend, Result, Store, StoreError};
use sqlx::pool::PoolConnection;
use sqlx::{Any, AnyConnection};
use std::time::Duration;

/// How many times one write is tried when PostgreSQL keeps aborting it for a
/// conflict; the waits between (10 ms doubling) add up to 150 ms.
const CONFLICT_TRIES: u32 = 5;

/// Runs `transaction` (one whole [`Store::write`]) again while it fails with a
/// deadlock or a serialization failure (PostgreSQL rolled it back, so trying
/// again is safe), at most [`CONFLICT_TRIES`] times in all.
pub(super) async fn retry_conflicts<T, F>(mut transaction: impl FnMut() -> F) -> Result<T>
where
    F: std::future::Future<Output = Result<T>>,
{
    let mut wait = Duration::from_millis(10);
    let mut tries = 1;
    loop {
        match transaction().await {
            Err(StoreError::Db(e)) if is_conflict(&e) && tries < CONFLICT_TRIES => {
                tracing::debug!(error = %e, tries, "write aborted by a conflict; trying again");
                tokio::time::sleep(wait).await;
                wait *= 2;
                tries += 1;
            }
            other => return other,
        }
    }
}

/// What a write does to the store's size.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum WriteKind {
    /// Adds data (an experiment, a world, a map, a claim, a run's result, the
    /// probe's row): needs new space, so its success says the store can take
    /// the writes the service needs.
    Adds,
    /// Changes rows in place (a renewal, a start, a cancel, a release): fits
    /// in pages the store has, so it proves nothing about room.
    InPlace,
}

impl Store {
    /// Runs `body` in one write transaction: committed if it returns Ok, rolled
    /// back if it returns an error; either way the connection goes back to the
    /// pool with no transaction open, and a failure counts against write health
    /// (which only a committed write of `kind` [`WriteKind::Adds`] restores).
    pub(super) async fn write<T>(
        &self,
        kind: WriteKind,
        body: impl AsyncFnOnce(&mut AnyConnection) -> Result<T>,
    ) -> Result<T> {
        let (mut conn, before) = self.begin().await?;
        let r = body(&mut conn).await;
        self.end(conn, before, r, kind).await
    }

    /// A mark of what the connection has written so far: SQLite's
    /// `total_changes()` (rows changed since the connection opened); nothing on
    /// PostgreSQL, which says by itself whether a transaction wrote.
    async fn changes(&self, conn: &mut AnyConnection) -> Result<i64> {
        Ok(match self.backend {
            Backend::Sqlite => {
                sqlx::query_scalar("SELECT total_changes()")
                    .fetch_one(conn)
                    .await?
            }
            Backend::Postgres => 0,
        })
    }

    /// Whether the open transaction changed any row since `before`: on
    /// PostgreSQL a transaction gets an id at its first write.
    async fn wrote(&self, conn: &mut AnyConnection, before: i64) -> Result<bool> {
        Ok(match self.backend {
            Backend::Sqlite => self.changes(conn).await? != before,
            Backend::Postgres => {
                sqlx::query_scalar("SELECT txid_current_if_assigned() IS NOT NULL")
                    .fetch_one(conn)
                    .await?
            }
        })
    }

    /// Starts a write transaction on a connection of its own, with the mark
    /// [`Store::wrote`] compares against.
    async fn begin(&self) -> Result<(PoolConnection<Any>, i64)> {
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
        match self.changes(&mut conn).await {
            Ok(before) => Ok((conn, before)),
            Err(e) => {
                self.abandon(conn).await;
                Err(self.write_failed(e))
            }
        }
    }

    /// Commits if `result` is Ok, rolls back otherwise; a transaction that
    /// cannot be ended is closed with its connection. A commit restores write
    /// health only if the transaction added data and wrote.
    async fn end<T>(
        &self,
        mut conn: PoolConnection<Any>,
        before: i64,
        result: Result<T>,
        kind: WriteKind,
    ) -> Result<T> {
        let result = match result {
            Ok(value) => match self.wrote(&mut conn, before).await {
                Ok(wrote) => Ok((value, wrote)),
                Err(e) => Err(e),
            },
            Err(e) => Err(e),
        };
        match result {
            Ok((value, wrote)) => match sqlx::query("COMMIT").execute(&mut *conn).await {
                Ok(_) => {
                    if wrote && kind == WriteKind::Adds {
                        self.write_succeeded();
                    }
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

    /// Tells other processes (PostgreSQL only; delivered at commit).
    pub(super) async fn notify(
        &self,
        conn: &mut AnyConnection,
        channel: &str,
        payload: &str,
    ) -> Result<()> {
        if self.backend == Backend::Postgres {
            sqlx::query("SELECT pg_notify($1, $2)")
                .bind(channel)
                .bind(payload)
                .execute(conn)
                .await?;
        }
        Ok(())
    }
}

/// PostgreSQL's `deadlock_detected` (40P01) or `serialization_failure` (40001).
pub(crate) fn is_conflict(e: &sqlx::Error) -> bool {
    e.as_database_error()
        .and_then(|d| d.code())
        .is_some_and(|code| code == "40P01" || code == "40001")
}
