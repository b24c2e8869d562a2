//! Write health: every write that fails is counted and turns the store
//! unwritable until a write that adds data succeeds; the probe write that
//! tries again; and readiness (what `/readyz` and gRPC health report): the
//! store answers, has room, and is writable.

use super::tx::{is_conflict, retry_conflicts, WriteKind};
use super::{Result, Store, StoreError};
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};

/// Write failures, shared by every clone of a store.
#[derive(Debug, Default)]
pub(super) struct WriteHealth {
    failing: AtomicBool,
    failures: AtomicU64,
}

impl Store {
    /// Whether no write failed since the last write that added data and
    /// succeeded (a run's result, a claim, a submission, the probe).
    pub fn writable(&self) -> bool {
        !self.health.failing.load(Ordering::SeqCst)
    }

    /// Writes that failed since the store opened.
    pub fn write_failures(&self) -> u64 {
        self.health.failures.load(Ordering::SeqCst)
    }

    /// Records a committed write that added data: the store is writable again.
    pub(super) fn write_succeeded(&self) {
        self.health.failing.store(false, Ordering::SeqCst);
    }

    pub(super) fn write_failed(&self, e: StoreError) -> StoreError {
        if is_storage_fault(&e, self.pool_saturated()) {
            self.health.failing.store(true, Ordering::SeqCst);
            self.health.failures.fetch_add(1, Ordering::SeqCst);
        }
        e
    }

    /// Whether every connection the pool may open is open and in use.
    pub(crate) fn pool_saturated(&self) -> bool {
        self.pool.size() >= self.pool.options().get_max_connections() && self.pool.num_idle() == 0
    }

    /// Whether the database answers: one round trip, no table read (the
    /// readiness check of a healthy store, called on every `/readyz`).
    pub async fn ping(&self) -> Result<()> {
        sqlx::query("SELECT 1").execute(&self.pool).await?;
        Ok(())
    }

    /// Adds one row of [`PROBE_BYTES`] (and drops the previous one): the
    /// readiness probe of a store whose writes failed. It adds data as a run's
    /// result does, so it fails where they fail (an update in place would fit
    /// in pages the store has, and succeed on a full disk).
    pub async fn probe_write(&self) -> Result<()> {
        retry_conflicts(|| {
            self.write(WriteKind::Adds, async |conn| {
                let next: i64 = sqlx::query_scalar("SELECT COALESCE(MAX(id), 0) + 1 FROM probe")
                    .fetch_one(&mut *conn)
                    .await?;
                sqlx::query(&format!(
                    "INSERT INTO probe (id, at, payload) VALUES ($1, {now}, $2)",
                    now = self.now()
                ))
                .bind(next)
                .bind(probe_payload(next))
                .execute(&mut *conn)
                .await?;
                sqlx::query("DELETE FROM probe WHERE id < $1")
                    .bind(next)
                    .execute(&mut *conn)
                    .await?;
                Ok(())
            })
        })
        .await
    }

    /// Whether the store can take the writes the service needs: it answers,
    /// its filesystem (SQLite) keeps the free space it must, and after a failed
    /// write a probe that adds data goes through. What `/readyz` and gRPC
    /// health report, asked anew each time.
    pub async fn readiness(&self) -> std::result::Result<(), NotReady> {
        self.ping().await.map_err(NotReady::NoAnswer)?;
        self.room_for_new_data().map_err(NotReady::NoRoom)?;
        if !self.writable() {
            self.probe_write().await.map_err(NotReady::Refuses)?;
        }
        Ok(())
    }
}

/// The size of the probe's row: about a run's result with its trajectory.
const PROBE_BYTES: usize = 32 * 1024;

/// The probe's row: bytes that do not compress (PostgreSQL compresses large
/// values), the same for the same row id.
fn probe_payload(id: i64) -> Vec<u8> {
    use rand::{RngCore, SeedableRng};
    let mut bytes = vec![0u8; PROBE_BYTES];
    rand::rngs::StdRng::seed_from_u64(id as u64).fill_bytes(&mut bytes);
    bytes
}

/// Why the store is not ready.
#[derive(Debug, thiserror::Error)]
pub enum NotReady {
    /// The database does not answer.
    #[error("the store does not answer ({0})")]
    NoAnswer(StoreError),
    /// The filesystem is under its free-space minimum.
    #[error("{0}")]
    NoRoom(StoreError),
    /// A write failed and the probe write fails too.
    #[error("the store refuses writes ({0})")]
    Refuses(StoreError),
}

/// Whether a failed write says the store cannot take writes. Not so: a damaged
/// stored value (the store is fine), a wait for a connection while every one
/// the pool may open is open and busy (`saturated`: load, not a fault; with
/// fewer open, the wait means no new one could be made: the database is gone),
/// and PostgreSQL's deadlock and serialization aborts (two writers in each
/// other's way; the next try goes through).
pub(crate) fn is_storage_fault(e: &StoreError, saturated: bool) -> bool {
    match e {
        StoreError::Corrupt(_) => false,
        StoreError::Db(sqlx::Error::PoolTimedOut) => !saturated,
        StoreError::Db(db) => !is_conflict(db),
        _ => true,
    }
}
