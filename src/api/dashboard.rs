//! The dashboard's operations: what its pages show, computed from the same
//! store as the JSON API. An experiment's report (tables, plots, BARN's scores
//! where its worlds and rules allow) is rendered once a finished experiment is
//! first shown, since its runs never change.

use super::{blocking, ApiError, ExperimentView, Service};
use std::collections::HashMap;
use std::sync::{Arc, Mutex};

/// The significance level of the dashboard's summaries (as `reproduce`'s
/// default).
pub const DASHBOARD_ALPHA: f64 = 0.05;

/// How many finished experiments' reports the dashboard keeps (each a few MB at
/// 10,000 runs).
const REPORT_CACHE: usize = 16;

/// Rendered reports of finished experiments, by id; a small cache, emptied when
/// it fills.
#[derive(Clone, Debug, Default)]
pub(crate) struct ReportCache(Arc<Mutex<HashMap<String, Arc<String>>>>);

impl ReportCache {
    fn get(&self, id: &str) -> Option<Arc<String>> {
        self.0.lock().expect("report cache").get(id).cloned()
    }

    fn insert(&self, id: &str, report: Arc<String>) {
        let mut map = self.0.lock().expect("report cache");
        if map.len() >= REPORT_CACHE {
            map.clear();
        }
        map.insert(id.to_string(), report);
    }
}

impl Service {
    /// An experiment and its report as HTML: the tables and plots of
    /// [`crate::html::experiment_report`], and BARN's where the experiment's
    /// worlds and rules allow it.
    pub async fn experiment_report(
        &self,
        id: &str,
    ) -> Result<(ExperimentView, Arc<String>), ApiError> {
        let view = self.experiment(id).await?;
        if let Some(cached) = self.reports.get(id).filter(|_| view.is_final()) {
            return Ok((view, cached));
        }
        let runs = self.all_runs(id).await?;
        let worlds = self.experiment_worlds(id).await?;
        let spec = view.spec.clone();
        let report = blocking("rendering", move || {
            let barn = pathlab_core::barn::scorable(&worlds, &spec.params).map(|barn_worlds| {
                pathlab_core::barn::score_runs(&barn_worlds, &spec.planners, &runs)
            });
            // Every run of a world carries the same oracle length.
            let oracles: Vec<Option<f64>> = worlds
                .iter()
                .map(|w| {
                    runs.iter()
                        .find(|r| r.world == w.name)
                        .and_then(|r| r.oracle_length)
                })
                .collect();
            let reference = pathlab_core::experiment::default_reference(&spec.planners);
            let tables = crate::html::experiment_report(
                &worlds,
                &spec.planners,
                &runs,
                &oracles,
                spec.params.planner.oracle_clearance,
                &reference,
                DASHBOARD_ALPHA,
            );
            let barn = barn
                .map(|b| crate::html::barn_section(&b))
                .unwrap_or_default();
            Arc::new(format!("{tables}{barn}"))
        })
        .await?;
        if view.is_final() {
            self.reports.insert(id, report.clone());
        }
        Ok((view, report))
    }
}
