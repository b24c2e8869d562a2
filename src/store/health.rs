//! Write health: every write that fails is counted and turns the store
//! unwritable until one succeeds (the readiness that `/readyz` and gRPC health
//! report), and the probe write that tries again.

use super::tx::retry_conflicts;
use super::{Result, Store, StoreError};
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};

/// Write failures, shared by every clone of a store.
#[derive(Debug, Default)]
pub(super) struct WriteHealth {
    failing: AtomicBool,
    failures: AtomicU64,
}

impl Store {
    /// Whether the last write that had something to write succeeded (or the
    /// probe after it did).
    pub fn writable(&self) -> bool {
        !self.health.failing.load(Ordering::SeqCst)
    }

    /// Writes that failed since the store opened.
    pub fn write_failures(&self) -> u64 {
        self.health.failures.load(Ordering::SeqCst)
    }

    /// Records a committed write that changed rows: the store is writable again.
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

    /// Writes one row: the readiness probe of a store whose writes failed.
    pub async fn probe_write(&self) -> Result<()> {
        retry_conflicts(|| {
            self.write(async |conn| {
                Ok(sqlx::query(&format!(
                    "INSERT INTO probe (id, at) VALUES (1, {now})
                 ON CONFLICT (id) DO UPDATE SET at = {now}",
                    now = self.now()
                ))
                .execute(&mut *conn)
                .await
                .map(|_| ())?)
            })
        })
        .await
    }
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

/// PostgreSQL's `deadlock_detected` (40P01) or `serialization_failure` (40001).
pub(crate) fn is_conflict(e: &sqlx::Error) -> bool {
    e.as_database_error()
        .and_then(|d| d.code())
        .is_some_and(|code| code == "40P01" || code == "40001")
}
