//! The paper checked number by number (`GET /v1/paper`): the same report as
//! `pathlab paper`, computed once per (runs, seed) and kept, since it never
//! changes. One is computed at a time (it simulates up to 891 runs on every
//! core): a request for another while one computes is refused with 429, and
//! identical requests in flight share the one computation.
//!
//! A GET never waits long for it: a report not ready within [`WAIT`] goes on
//! computing in the background while the request is answered "computing"
//! (HTTP 202 with Retry-After), and the same request asked again gets it once
//! it is done (20 runs take about 2.5 s of the 2-core machine's time, 99
//! about 11 s).

use super::costly::{Costly, Gate};
use super::{blocking, ApiError, Service};
use pathlab_core::paper::{PaperReport, MAX_REPORT_RUNS};
use std::sync::Arc;

/// Reports by (runs, seed).
pub(crate) type PaperCache = Costly<(u32, u64), Arc<PaperReport>>;

/// How many reports are kept.
const PAPER_CACHE: usize = 8;

/// The longest a request waits for a report before it is answered
/// "computing": under the 2 s any synchronous answer may take.
pub(crate) const WAIT: std::time::Duration = std::time::Duration::from_millis(1500);

/// A paper report, or how long until it may be.
#[derive(Clone, Debug)]
pub enum PaperAnswer {
    /// Computed.
    Ready(Arc<PaperReport>),
    /// Computing in the background: ask again in `retry_after` seconds.
    Computing {
        /// Seconds until it may be ready.
        retry_after: u64,
    },
}

/// The cache of paper reports, computed one at a time.
pub(crate) fn cache() -> PaperCache {
    Costly::new(Gate::new("paper reports", 1), PAPER_CACHE)
}

impl Service {
    /// The paper report from `runs` runs per (world, planner) with `seed`,
    /// if it is ready within [`WAIT`]; it goes on computing otherwise.
    pub async fn paper(&self, runs: u32, seed: u64) -> Result<PaperAnswer, ApiError> {
        if !(1..=MAX_REPORT_RUNS).contains(&runs) {
            return Err(ApiError::invalid(format!(
                "runs: {runs} is not from 1 to {MAX_REPORT_RUNS}"
            )));
        }
        let reports = self.paper_reports.clone();
        let computing = tokio::spawn(async move {
            reports
                .get(&(runs, seed), async {
                    let report = blocking("the paper report", move || {
                        pathlab_core::paper::report(runs, seed, 0)
                    })
                    .await?
                    .map_err(|e| ApiError::internal(format!("the paper report: {e}")))?;
                    Ok(Arc::new(report))
                })
                .await
        });
        match tokio::time::timeout(WAIT, computing).await {
            Ok(Ok(report)) => report.map(PaperAnswer::Ready),
            Ok(Err(e)) => Err(ApiError::internal(format!("the paper report's task: {e}"))),
            // About 12 ms of a core a run, nine (world, planner) pairs.
            Err(_) => Ok(PaperAnswer::Computing {
                retry_after: (u64::from(runs) * 9 * 12 / 1000 / cores()).max(1),
            }),
        }
    }
}

fn cores() -> u64 {
    std::thread::available_parallelism().map_or(1, |n| n.get() as u64)
}
