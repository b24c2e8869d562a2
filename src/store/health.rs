//! Write health: every write that fails is counted and turns the store
//! unwritable until one succeeds (the readiness that `/readyz` and gRPC health
//! report), and the probe write that tries again.

use super::{Result, Store, StoreError};
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};

/// Write failures, shared by every clone of a store.
#[derive(Debug, Default)]
pub(super) struct WriteHealth {
    failing: AtomicBool,
    failures: AtomicU64,
}

impl Store {
    /// Whether the last write succeeded.
    pub fn writable(&self) -> bool {
        !self.health.failing.load(Ordering::SeqCst)
    }

    /// Writes that failed since the store opened.
    pub fn write_failures(&self) -> u64 {
        self.health.failures.load(Ordering::SeqCst)
    }

    /// Records a committed write: the store is writable again.
    pub(super) fn write_succeeded(&self) {
        self.health.failing.store(false, Ordering::SeqCst);
    }

    pub(super) fn write_failed(&self, e: StoreError) -> StoreError {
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
        .await
    }
}
