//! Admission for costly operations: a [`Gate`] lets a bounded number compute at
//! once and refuses the rest at once (429 with `Retry-After`, gRPC
//! RESOURCE_EXHAUSTED), so that load is turned away instead of queued without
//! bound; a [`Costly`] adds single flight and a small cache for results whose
//! inputs never change (a paper report by runs and seed; an experiment's
//! tables at a given progress): identical requests in flight share one
//! computation, and only the one that computes takes a permit.

use super::{ApiError, ErrorKind};
use std::hash::Hash;
use std::sync::Arc;
use tokio::sync::{OwnedSemaphorePermit, Semaphore};

/// At most `limit` computations of one kind at once.
#[derive(Clone, Debug)]
pub(crate) struct Gate {
    what: &'static str,
    /// What the holders are doing, for the refusal ("computing", "open").
    doing: &'static str,
    limit: usize,
    permits: Arc<Semaphore>,
}

impl Gate {
    /// A gate for `what` (plural, as in "{limit} {what} are computing").
    pub(crate) fn new(what: &'static str, limit: usize) -> Gate {
        Gate {
            what,
            doing: "are computing",
            limit,
            permits: Arc::new(Semaphore::new(limit)),
        }
    }

    /// A gate for `what` that are held open (as in "{limit} {what} are
    /// open").
    pub(crate) fn open_ones(what: &'static str, limit: usize) -> Gate {
        Gate {
            doing: "are open",
            ..Gate::new(what, limit)
        }
    }

    /// Permits held now.
    pub(crate) fn held(&self) -> usize {
        self.limit.saturating_sub(self.permits.available_permits())
    }

    /// A permit, held while computing; `QueueFull` if all are taken.
    pub(crate) fn enter(&self) -> Result<OwnedSemaphorePermit, ApiError> {
        self.permits.clone().try_acquire_owned().map_err(|_| {
            ApiError::new(
                ErrorKind::QueueFull,
                format!(
                    "{} {} {}, the limit; try again shortly",
                    self.limit, self.what, self.doing
                ),
            )
        })
    }
}

/// Results by key, each computed once behind a [`Gate`], the last `capacity`
/// kept.
pub(crate) struct Costly<K, V> {
    gate: Gate,
    cache: Arc<quick_cache::sync::Cache<K, V>>,
}

impl<K, V> Clone for Costly<K, V> {
    fn clone(&self) -> Self {
        Costly {
            gate: self.gate.clone(),
            cache: self.cache.clone(),
        }
    }
}

impl<K, V> std::fmt::Debug for Costly<K, V> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Costly").field("gate", &self.gate).finish()
    }
}

impl<K: Eq + Hash + Clone, V: Clone> Costly<K, V> {
    /// A cache of `capacity` results behind `gate` (gates may be shared).
    pub(crate) fn new(gate: Gate, capacity: usize) -> Self {
        Costly {
            gate,
            cache: Arc::new(quick_cache::sync::Cache::new(capacity.max(1))),
        }
    }

    /// The result for `key`: cached, or awaited from the request computing it,
    /// or computed by `compute` under a permit of the gate. Errors are not
    /// cached (a waiter then tries itself).
    pub(crate) async fn get(
        &self,
        key: &K,
        compute: impl std::future::Future<Output = Result<V, ApiError>>,
    ) -> Result<V, ApiError> {
        self.cache
            .get_or_insert_async(key, async {
                let _permit = self.gate.enter()?;
                compute.await
            })
            .await
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::sync::atomic::{AtomicUsize, Ordering};

    #[tokio::test(flavor = "multi_thread", worker_threads = 2)]
    async fn identical_requests_compute_once_and_others_are_refused_past_the_gate() {
        let costly: Costly<u32, u32> = Costly::new(Gate::new("sums", 1), 4);
        let computed = Arc::new(AtomicUsize::new(0));
        let (release, hold) = tokio::sync::watch::channel(false);
        let slow = |n: u32| {
            let computed = computed.clone();
            let mut hold = hold.clone();
            async move {
                computed.fetch_add(1, Ordering::SeqCst);
                let _ = hold.wait_for(|go| *go).await;
                Ok::<_, ApiError>(n * 2)
            }
        };
        // Four requests for key 1 while it computes: one computation.
        let waiters: Vec<_> = (0..4)
            .map(|_| {
                let c = costly.clone();
                let f = slow(1);
                tokio::spawn(async move { c.get(&1, f).await })
            })
            .collect();
        tokio::time::sleep(std::time::Duration::from_millis(100)).await;
        // Another key needs a permit, and the only one is taken.
        let refused = costly.get(&2, slow(2)).await.unwrap_err();
        assert_eq!(refused.kind, ErrorKind::QueueFull);
        assert_eq!(refused.retry_after, Some(1));
        assert!(
            refused.message.starts_with("1 sums are computing"),
            "{refused}"
        );
        release.send(true).unwrap();
        for w in waiters {
            assert_eq!(w.await.unwrap().unwrap(), 2);
        }
        assert_eq!(computed.load(Ordering::SeqCst), 1);
        // Cached now; the refused key computes once the permit is back.
        assert_eq!(costly.get(&1, slow(1)).await.unwrap(), 2);
        assert_eq!(costly.get(&2, slow(2)).await.unwrap(), 4);
        assert_eq!(computed.load(Ordering::SeqCst), 2);
    }
}
