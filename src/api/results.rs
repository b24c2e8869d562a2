//! Results of an experiment: its stored runs a page at a time, and the summaries
//! computed from them (Pareto fronts, t-tests, comparison tables, BARN's
//! report). Summaries are CPU work over every finished run: they are computed
//! off the async threads behind the reports gate, once per experiment,
//! progress and query (finished runs never change, so a summary at a given
//! count of finished runs is what it was), and the last few are kept.

use super::costly::{Costly, Gate};
use super::experiments::page_limit;
use super::{blocking, ApiError, RunPage, RunQuery, Service};
use crate::store::RunFilter;
use pathlab_core::barn::BarnReport;
use pathlab_core::comparison::StatsTable;
use pathlab_core::experiment::{pareto_fronts, ttests, Front, MetricSet, TTests};
use pathlab_core::run::RunRecord;
use pathlab_core::world::World;
use std::sync::Arc;

/// What a summary depends on: the experiment at a count of finished runs, the
/// metric set and the reference planner (where they apply).
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub(crate) struct SummaryKey {
    id: String,
    done: u64,
    failed: u64,
    set: Option<MetricSet>,
    reference: Option<String>,
}

/// How many of each summary are kept.
const SUMMARIES_KEPT: usize = 32;

/// The summaries computed so far, behind one gate.
#[derive(Clone, Debug)]
pub(crate) struct Summaries {
    pareto: Costly<SummaryKey, Arc<Vec<Front>>>,
    ttests: Costly<SummaryKey, Arc<TTests>>,
    stats: Costly<SummaryKey, Arc<StatsTable>>,
    barn: Costly<SummaryKey, Arc<BarnReport>>,
}

impl Summaries {
    pub(crate) fn new(gate: &Gate) -> Summaries {
        Summaries {
            pareto: Costly::new(gate.clone(), SUMMARIES_KEPT),
            ttests: Costly::new(gate.clone(), SUMMARIES_KEPT),
            stats: Costly::new(gate.clone(), SUMMARIES_KEPT),
            barn: Costly::new(gate.clone(), SUMMARIES_KEPT),
        }
    }
}

impl Service {
    /// One page of an experiment's finished runs.
    pub async fn runs(&self, id: &str, q: RunQuery) -> Result<RunPage, ApiError> {
        self.experiment(id).await?;
        let limit = page_limit(q.limit)?;
        let after = match q.cursor.as_deref() {
            None => None,
            Some(c) => Some(
                Some(c)
                    .filter(|c| {
                        (1..=18).contains(&c.len()) && c.bytes().all(|b| b.is_ascii_digit())
                    })
                    .and_then(|c| c.parse::<i64>().ok())
                    .ok_or_else(|| {
                        ApiError::bad_request(format!(
                            "cursor {c:?} is not a cursor this server gave out"
                        ))
                    })?,
            ),
        };
        let filter = RunFilter {
            world: q.world,
            planner: q.planner,
            outcome: q.outcome.map(|o| o.name()),
            after,
            limit: Some(limit + 1),
            trajectory: q.trajectory,
        };
        let mut rows = self.store.runs(id, &filter).await?;
        let matched = self.store.count_runs(id, &filter).await?;
        let next = if rows.len() > limit as usize {
            rows.truncate(limit as usize);
            rows.last().map(|r| r.row.to_string())
        } else {
            None
        };
        Ok(RunPage {
            runs: rows.into_iter().map(|r| r.record).collect(),
            next,
            matched,
        })
    }

    /// Every finished run of an experiment, without trajectories.
    pub async fn all_runs(&self, id: &str) -> Result<Vec<RunRecord>, ApiError> {
        self.experiment(id).await?;
        Ok(self
            .store
            .runs(id, &RunFilter::default())
            .await?
            .into_iter()
            .map(|r| r.record)
            .collect())
    }

    /// The worlds an experiment runs in, as they were at submission.
    pub async fn experiment_worlds(&self, id: &str) -> Result<Vec<World>, ApiError> {
        self.store
            .experiment_worlds(id)
            .await?
            .ok_or_else(|| ApiError::not_found(format!("no experiment with id {id:?}")))
    }

    /// The key of a summary of `id` as it is now.
    async fn summary_key(
        &self,
        id: &str,
        set: Option<MetricSet>,
        reference: Option<String>,
    ) -> Result<SummaryKey, ApiError> {
        let progress = self.experiment(id).await?.progress;
        Ok(SummaryKey {
            id: id.to_string(),
            done: progress.done,
            failed: progress.failed,
            set,
            reference,
        })
    }

    /// A summary of the finished runs: cached under `key`, or computed by `f`
    /// over them on the blocking pool behind the reports gate.
    async fn summarise<T: Send + Sync + 'static>(
        &self,
        cache: &Costly<SummaryKey, Arc<T>>,
        key: &SummaryKey,
        what: &'static str,
        f: impl FnOnce(Vec<RunRecord>) -> T + Send + 'static,
    ) -> Result<Arc<T>, ApiError> {
        cache
            .get(key, async {
                let runs = self.all_runs(&key.id).await?;
                blocking(what, move || Arc::new(f(runs))).await
            })
            .await
    }

    /// Pareto fronts over the finished runs.
    pub async fn pareto(&self, id: &str, set: MetricSet) -> Result<Vec<Front>, ApiError> {
        let key = self.summary_key(id, Some(set), None).await?;
        let fronts = self
            .summarise(
                &self.summaries.pareto,
                &key,
                "the Pareto fronts",
                move |runs| pareto_fronts(&runs, set),
            )
            .await?;
        Ok((*fronts).clone())
    }

    /// t-tests over the finished runs, `reference` (default: psofs if it ran, else
    /// the first planner) against each other planner.
    pub async fn ttests(
        &self,
        id: &str,
        set: MetricSet,
        reference: Option<&str>,
    ) -> Result<TTests, ApiError> {
        let reference = self.reference(id, reference).await?;
        let key = self
            .summary_key(id, Some(set), Some(reference.clone()))
            .await?;
        let t = self
            .summarise(&self.summaries.ttests, &key, "the t-tests", move |runs| {
                ttests(&runs, set, &reference, 0.05)
            })
            .await?;
        Ok((*t).clone())
    }
}

impl Service {
    /// The comparison tables (rank tests, effect sizes, intervals, Holm,
    /// success rates) over the finished runs, `reference` (default as for the
    /// t-tests) against each other planner.
    pub async fn stats(
        &self,
        id: &str,
        set: MetricSet,
        reference: Option<&str>,
    ) -> Result<StatsTable, ApiError> {
        let reference = self.reference(id, reference).await?;
        let key = self
            .summary_key(id, Some(set), Some(reference.clone()))
            .await?;
        let table = self
            .summarise(
                &self.summaries.stats,
                &key,
                "the comparison table",
                move |runs| pathlab_core::comparison::stats(&runs, set, &reference),
            )
            .await?;
        Ok((*table).clone())
    }
}

impl Service {
    /// BARN's report (docs/barn.md) over the finished runs: each run's score, per
    /// planner the rates and mean score, per world and planner the same. Every
    /// world needs its reference path, and the experiment must have run by
    /// BARN's rules (goal tolerance 1 m, time limit 100 s); otherwise 422 says
    /// which is missing.
    pub async fn barn(&self, id: &str) -> Result<BarnReport, ApiError> {
        let spec = self.experiment(id).await?.spec;
        let worlds = pathlab_core::barn::scorable(&self.experiment_worlds(id).await?, &spec.params)
            .map_err(|e| ApiError::invalid(format!("experiment {id}: {e}")))?;
        let key = self.summary_key(id, None, None).await?;
        let report = self
            .summarise(&self.summaries.barn, &key, "BARN's report", move |runs| {
                pathlab_core::barn::score_runs(&worlds, &spec.all_planners(), &runs)
            })
            .await?;
        Ok((*report).clone())
    }
}

impl Service {
    /// The comparisons' reference planner: the one asked for, if the experiment
    /// ran it, else the default.
    async fn reference(&self, id: &str, asked: Option<&str>) -> Result<String, ApiError> {
        let planners = self.experiment(id).await?.spec.all_planners();
        let reference = match asked {
            Some(r) => r.to_string(),
            None => pathlab_core::experiment::default_reference(&planners),
        };
        if !planners.contains(&reference) {
            return Err(ApiError::invalid(format!(
                "reference {reference:?} is not among the experiment's planners ({})",
                planners.join(", ")
            )));
        }
        Ok(reference)
    }
}
