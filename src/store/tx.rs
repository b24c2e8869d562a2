//! Transactions: every write runs in one, through [`Store::write`], which begins
//! it (`BEGIN IMMEDIATE` on SQLite), commits if the body succeeded and rolls back
//! otherwise, and closes a connection whose transaction cannot be ended.

use super::{Backend, Result, Store};
use sqlx::pool::PoolConnection;
use sqlx::{Any, AnyConnection};

impl Store {
    /// Runs `body` in one write transaction: committed if it returns Ok, rolled
    /// back if it returns an error; either way the connection goes back to the
    /// pool with no transaction open, and a failure counts against write health.
    pub(super) async fn write<T>(
        &self,
        body: impl AsyncFnOnce(&mut AnyConnection) -> Result<T>,
    ) -> Result<T> {
        let mut conn = self.begin().await?;
        let r = body(&mut conn).await;
        self.end(conn, r).await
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
                    self.write_succeeded();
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
