//! The dashboard's operations: what its pages show, computed from the same
//! store as the JSON API. An experiment's report (tables, plots, BARN's scores
//! where its worlds and rules allow) is rendered once per count of finished
//! runs, behind the reports gate, and kept.

use super::costly::{Costly, Gate};
use super::{blocking, ApiError, ExperimentView, Service};
use std::sync::Arc;

/// The significance level of the dashboard's summaries (as `reproduce`'s
/// default).
pub const DASHBOARD_ALPHA: f64 = 0.05;

/// How many reports the dashboard keeps (each a few MB at 10,000 runs).
const REPORT_CACHE: usize = 16;

/// Rendered reports by (experiment, finished runs): a report at a given count
/// of finished runs never changes.
pub(crate) type ReportCache = Costly<(String, u64, u64), Arc<String>>;

/// The dashboard's report cache, behind the reports gate.
pub(crate) fn cache(gate: &Gate) -> ReportCache {
    Costly::new(gate.clone(), REPORT_CACHE)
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
        let key = (id.to_string(), view.progress.done, view.progress.failed);
        let report = self
            .reports
            .get(&key, self.render_report(id, &view))
            .await?;
        Ok((view, report))
    }

    /// Renders an experiment's report from its stored runs.
    async fn render_report(
        &self,
        id: &str,
        view: &ExperimentView,
    ) -> Result<Arc<String>, ApiError> {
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
        Ok(report)
    }
}
