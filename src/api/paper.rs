//! The paper checked number by number (`GET /v1/paper`): the same report as
//! `pathlab paper`, computed once per (runs, seed) and kept, since it never
//! changes. One is computed at a time (it simulates up to 891 runs on every
//! core): a request for another while one computes is refused with 429, and
//! identical requests in flight share the one computation.

use super::costly::{Costly, Gate};
use super::{blocking, ApiError, Service};
use pathlab_core::paper::{PaperReport, MAX_REPORT_RUNS};
use std::sync::Arc;

/// Reports by (runs, seed).
pub(crate) type PaperCache = Costly<(u32, u64), Arc<PaperReport>>;

/// How many reports are kept.
const PAPER_CACHE: usize = 8;

/// The cache of paper reports, computed one at a time.
pub(crate) fn cache() -> PaperCache {
    Costly::new(Gate::new("paper reports", 1), PAPER_CACHE)
}

impl Service {
    /// The paper report from `runs` runs per (world, planner) with `seed`.
    pub async fn paper(&self, runs: u32, seed: u64) -> Result<Arc<PaperReport>, ApiError> {
        if !(1..=MAX_REPORT_RUNS).contains(&runs) {
            return Err(ApiError::invalid(format!(
                "runs: {runs} is not from 1 to {MAX_REPORT_RUNS}"
            )));
        }
        self.paper_reports
            .get(&(runs, seed), async {
                let report = blocking("the paper report", move || {
                    pathlab_core::paper::report(runs, seed, 0)
                })
                .await?
                .map_err(|e| ApiError::internal(format!("the paper report: {e}")))?;
                Ok(Arc::new(report))
            })
            .await
    }
}
