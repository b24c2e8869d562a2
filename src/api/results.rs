//! Results of an experiment: its stored runs a page at a time, and the summaries
//! computed from them (Pareto fronts, t-tests).

use super::experiments::page_limit;
use super::{ApiError, RunPage, RunQuery, Service};
use crate::store::RunFilter;
use pathlab_core::experiment::{pareto_fronts, ttests, Front, MetricSet, TTests};
use pathlab_core::run::RunRecord;
use pathlab_core::world::World;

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
            after,
            limit: Some(limit + 1),
            trajectory: q.trajectory,
        };
        let mut rows = self.store.runs(id, &filter).await?;
        let next = if rows.len() > limit as usize {
            rows.truncate(limit as usize);
            rows.last().map(|r| r.row.to_string())
        } else {
            None
        };
        Ok(RunPage {
            runs: rows.into_iter().map(|r| r.record).collect(),
            next,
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

    /// Pareto fronts over the finished runs.
    pub async fn pareto(&self, id: &str, set: MetricSet) -> Result<Vec<Front>, ApiError> {
        Ok(pareto_fronts(&self.all_runs(id).await?, set))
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
        Ok(ttests(&self.all_runs(id).await?, set, &reference, 0.05))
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
    ) -> Result<pathlab_core::comparison::StatsTable, ApiError> {
        let reference = self.reference(id, reference).await?;
        let runs = self.all_runs(id).await?;
        // The bootstrap intervals are CPU work.
        super::blocking("the comparison table", move || {
            pathlab_core::comparison::stats(&runs, set, &reference)
        })
        .await
    }
}

impl Service {
    /// BARN's report (SPEC §5) over the finished runs: each run's score, per
    /// planner the rates and mean score, per world and planner the same. Every
    /// world needs its reference path, and the experiment must have run by
    /// BARN's rules (goal tolerance 1 m, time limit 100 s); otherwise 422 says
    /// which is missing.
    pub async fn barn(&self, id: &str) -> Result<pathlab_core::barn::BarnReport, ApiError> {
        let spec = self.experiment(id).await?.spec;
        let worlds = pathlab_core::barn::scorable(&self.experiment_worlds(id).await?, &spec.params)
            .map_err(|e| ApiError::invalid(format!("experiment {id}: {e}")))?;
        let runs = self.all_runs(id).await?;
        Ok(pathlab_core::barn::score_runs(
            &worlds,
            &spec.planners,
            &runs,
        ))
    }
}

impl Service {
    /// The comparisons' reference planner: the one asked for, if the experiment
    /// ran it, else the default.
    async fn reference(&self, id: &str, asked: Option<&str>) -> Result<String, ApiError> {
        let spec = self.experiment(id).await?.spec;
        let reference = match asked {
            Some(r) => r.to_string(),
            None => pathlab_core::experiment::default_reference(&spec.planners),
        };
        if !spec.planners.contains(&reference) {
            return Err(ApiError::invalid(format!(
                "reference {reference:?} is not among the experiment's planners ({})",
                spec.planners.join(", ")
            )));
        }
        Ok(reference)
    }
}
