//! The paper checked number by number (`GET /v1/paper`): the same report as
//! `pathlab paper`, computed once per (runs, seed) and kept, since it never
//! changes.

use super::{blocking, ApiError, Service};
use pathlab_core::paper::{PaperReport, MAX_REPORT_RUNS};
use std::collections::HashMap;
use std::sync::{Arc, Mutex};

/// Reports by (runs, seed).
type Reports = HashMap<(u32, u64), Arc<PaperReport>>;

/// Reports by (runs, seed); a small cache, emptied when it fills.
#[derive(Clone, Debug, Default)]
pub(crate) struct PaperCache(Arc<Mutex<Reports>>);

const PAPER_CACHE: usize = 8;

impl Service {
    /// The paper report from `runs` runs per (world, planner) with `seed`.
    pub async fn paper(&self, runs: u32, seed: u64) -> Result<Arc<PaperReport>, ApiError> {
        if !(1..=MAX_REPORT_RUNS).contains(&runs) {
            return Err(ApiError::invalid(format!(
                "runs: {runs} is not from 1 to {MAX_REPORT_RUNS}"
            )));
        }
        if let Some(r) = self
            .paper_reports
            .0
            .lock()
            .expect("paper cache")
            .get(&(runs, seed))
        {
            return Ok(r.clone());
        }
        let report = blocking("the paper report", move || {
            pathlab_core::paper::report(runs, seed, 0)
        })
        .await?
        .map_err(|e| ApiError::internal(format!("the paper report: {e}")))?;
        let report = Arc::new(report);
        let mut cache = self.paper_reports.0.lock().expect("paper cache");
        if cache.len() >= PAPER_CACHE {
            cache.clear();
        }
        cache.insert((runs, seed), report.clone());
        Ok(report)
    }
}
