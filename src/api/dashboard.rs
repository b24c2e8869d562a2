//! The dashboard's operations: what its pages show, computed from the same
//! store as the JSON API. An experiment's report (tables, plots, BARN's scores
//! where its worlds and rules allow) is rendered once per count of finished
//! runs, behind the reports gate, and kept. Its plots are kept beside it and
//! served one by one, so that the page itself stays small and a browser loads
//! a plot only when it scrolls into view; its run table holds the first page of
//! runs, and the page's script reads the rest from the runs API.

use super::costly::{Costly, Gate};
use super::{blocking, ApiError, ExperimentView, RunQuery, Service};
use std::sync::Arc;

/// Runs on the first page of the dashboard's run table.
const FIRST_RUNS: u32 = 100;

/// An experiment's rendered report: the HTML of the page's body below its
/// head, and the SVG plots it shows as images (`/experiments/{id}/figures/{n}`).
#[derive(Debug)]
pub struct RenderedReport {
    /// The report's HTML.
    pub html: String,
    /// Its plots, in the order the HTML names them.
    pub figures: Vec<String>,
}

/// The significance level of the dashboard's summaries (as `reproduce`'s
/// default).
pub const DASHBOARD_ALPHA: f64 = 0.05;

/// How many reports the dashboard keeps (each a few MB at 10,000 runs).
const REPORT_CACHE: usize = 16;

/// Rendered reports by (experiment, finished runs): a report at a given count
/// of finished runs never changes.
pub(crate) type ReportCache = Costly<(String, u64, u64), Arc<RenderedReport>>;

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
    ) -> Result<(ExperimentView, Arc<RenderedReport>), ApiError> {
        let view = self.experiment(id).await?;
        let key = (id.to_string(), view.progress.done, view.progress.failed);
        let report = self
            .reports
            .get(&key, self.render_report(id, &view))
            .await?;
        Ok((view, report))
    }

    /// Plot `n` of an experiment's report as it is now (SVG).
    pub async fn experiment_figure(&self, id: &str, n: usize) -> Result<String, ApiError> {
        let (_, report) = self.experiment_report(id).await?;
        report.figures.get(n).cloned().ok_or_else(|| {
            ApiError::not_found(format!(
                "experiment {id}'s report has {} plots; there is no plot {n}",
                report.figures.len()
            ))
        })
    }

    /// Renders an experiment's report from its stored runs.
    async fn render_report(
        &self,
        id: &str,
        view: &ExperimentView,
    ) -> Result<Arc<RenderedReport>, ApiError> {
        let runs = self.all_runs(id).await?;
        let worlds = self.experiment_worlds(id).await?;
        let first = self
            .runs(
                id,
                RunQuery {
                    limit: Some(FIRST_RUNS),
                    ..RunQuery::default()
                },
            )
            .await?;
        let spec = view.spec.clone();
        let (id, at) = (
            id.to_string(),
            format!("{}-{}", view.progress.done, view.progress.failed),
        );
        let report = blocking("rendering", move || {
            let planners = spec.all_planners();
            let barn = pathlab_core::barn::scorable(&worlds, &spec.params)
                .map(|barn_worlds| pathlab_core::barn::score_runs(&barn_worlds, &planners, &runs));
            // Every run of a world carries the same oracle length.
            let oracles: Vec<Option<f64>> = worlds
                .iter()
                .map(|w| {
                    runs.iter()
                        .find(|r| r.world == w.name)
                        .and_then(|r| r.oracle_length)
                })
                .collect();
            let reference = pathlab_core::experiment::default_reference(&planners);
            let named: Vec<(String, Option<f64>)> = worlds
                .iter()
                .zip(&oracles)
                .map(|(w, o)| (w.name.clone(), *o))
                .collect();
            let figures = std::cell::RefCell::new(Vec::new());
            // `at` names the report's count of runs, so that a browser's cached
            // plot is not taken for a newer one.
            let plot = |kind: crate::html::PlotKind<'_>| {
                let svg = crate::html::draw_plot(&runs, &named, kind)?;
                let mut figures = figures.borrow_mut();
                let src = format!("/experiments/{id}/figures/{}?at={at}", figures.len());
                let tag = crate::html::lazy_figure(&src, &svg);
                figures.push(svg);
                Some(tag)
            };
            let sections = crate::html::report(&crate::html::Report {
                worlds: &worlds,
                planners: &planners,
                runs: &runs,
                oracles: &oracles,
                clearance: spec.params.planner.oracle_clearance,
                reference: &reference,
                alpha: DASHBOARD_ALPHA,
                plot: &plot,
            });
            let world_names: Vec<String> = worlds.iter().map(|w| w.name.clone()).collect();
            let table = crate::html::runs_page_table(
                &id,
                &world_names,
                &planners,
                &first.runs,
                first.next.as_deref(),
                runs.len() as u64,
            );
            let barn = barn
                .map(|b| crate::html::barn_section(&b))
                .unwrap_or_default();
            RenderedReport {
                html: format!("{sections}{table}{barn}"),
                figures: figures.into_inner(),
            }
        })
        .await?;
        Ok(Arc::new(report))
    }
}
