//! An experiment's results: stored runs (JSON pages, CSV), Pareto fronts, t-tests.

use super::extract::{planner_param, world_param, NoParams, Path, Query};
use super::{ApiResult, ErrorBody};
use crate::api::{ApiError, RunQuery, Service};
use axum::extract::State;
use axum::http::header;
use axum::response::{IntoResponse, Response};
use axum::routing::get;
use axum::{Json, Router};
use pathlab_core::experiment::{Front, MetricSet, TTests};
use pathlab_core::run::RunRecord;
use serde::Deserialize;

pub(super) fn router() -> Router<Service> {
    Router::new()
        .route("/v1/experiments/{id}/runs", get(list_runs))
        .route("/v1/experiments/{id}/runs.csv", get(runs_csv))
        .route("/v1/experiments/{id}/pareto", get(pareto))
        .route("/v1/experiments/{id}/ttests", get(ttests))
        .route("/v1/experiments/{id}/stats", get(stats))
        .route("/v1/experiments/{id}/barn", get(barn))
}

/// One page of runs.
#[derive(serde::Serialize, utoipa::ToSchema)]
pub struct RunPageBody {
    /// In plan order.
    runs: Vec<RunRecord>,
    /// The cursor of the next page, or null on the last.
    next: Option<String>,
    /// How many finished runs pass the filters, on every page together.
    matched: u64,
}

/// The Pareto fronts.
#[derive(serde::Serialize, utoipa::ToSchema)]
pub struct ParetoBody {
    /// The metric set the fronts are in.
    metrics: MetricSet,
    /// One per (world, planner).
    fronts: Vec<Front>,
}

/// What to include beyond the record.
#[derive(Clone, Copy, Debug, Deserialize, utoipa::ToSchema)]
#[serde(rename_all = "snake_case")]
pub(super) enum Include {
    /// The executed trajectories.
    Trajectory,
}

/// The query of the run list.
#[derive(Deserialize, utoipa::IntoParams)]
#[serde(deny_unknown_fields)]
#[into_params(parameter_in = Query)]
pub(super) struct RunsQuery {
    /// Only this world.
    #[param(value_type = Option<crate::api::types::WorldId>)]
    world: Option<String>,
    /// Only this planner.
    #[param(value_type = Option<crate::api::types::PlannerLabel>)]
    planner: Option<String>,
    /// Only runs that ended so.
    outcome: Option<pathlab_core::run::Outcome>,
    /// Page size, 1 to 1000 (default 100).
    #[param(minimum = 1, maximum = 1000)]
    #[serde(
        default,
        deserialize_with = "pathlab_core::integral::text_unsigned_opt"
    )]
    limit: Option<u32>,
    /// The previous page's `next`.
    #[param(pattern = "^[0-9]{1,18}$")]
    cursor: Option<String>,
    /// `trajectory`: include the executed trajectories.
    include: Option<Include>,
}

#[utoipa::path(get, path = "/v1/experiments/{id}/runs", tag = "results",
    params(("id" = String, Path, description = "Experiment id"), RunsQuery),
    responses((status = 200, description = "One page of finished runs in plan order", body = RunPageBody),
        (status = 400, description = "Unknown parameter, or a bad limit, cursor, world, planner or outcome", body = ErrorBody), (status = 404, description = "No such experiment", body = ErrorBody)))]
pub(super) async fn list_runs(
    State(service): State<Service>,
    Path(id): Path<String>,
    Query(q): Query<RunsQuery>,
) -> ApiResult<Json<RunPageBody>> {
    let page = service
        .runs(
            &id,
            RunQuery {
                world: world_param(q.world, "world")?,
                planner: planner_param(q.planner, "planner")?,
                outcome: q.outcome,
                limit: q.limit,
                cursor: q.cursor,
                trajectory: matches!(q.include, Some(Include::Trajectory)),
            },
        )
        .await?;
    Ok(Json(RunPageBody {
        runs: page.runs,
        next: page.next,
        matched: page.matched,
    }))
}

#[utoipa::path(get, path = "/v1/experiments/{id}/runs.csv", tag = "results", params(("id" = String, Path, description = "Experiment id")),
    responses((status = 200, description = "Every finished run, one CSV row each", content_type = "text/csv", body = String),
        (status = 404, description = "No such experiment", body = ErrorBody)))]
pub(super) async fn runs_csv(
    State(service): State<Service>,
    Path(id): Path<String>,
    _: Query<NoParams>,
) -> ApiResult<Response> {
    let runs = service.all_runs(&id).await?;
    let bytes = super::csv::runs_csv(&runs).map_err(|e| ApiError::internal(format!("CSV: {e}")))?;
    Ok((
        [
            (header::CONTENT_TYPE, "text/csv; charset=utf-8".to_string()),
            (
                header::CONTENT_DISPOSITION,
                format!("attachment; filename=\"{id}-runs.csv\""),
            ),
        ],
        bytes,
    )
        .into_response())
}

/// The query of the Pareto fronts.
#[derive(Deserialize, utoipa::IntoParams)]
#[serde(deny_unknown_fields)]
#[into_params(parameter_in = Query)]
pub(super) struct ParetoQuery {
    /// `paper` (default) or `exact`.
    metrics: Option<MetricSet>,
}

#[utoipa::path(get, path = "/v1/experiments/{id}/pareto", tag = "results",
    params(("id" = String, Path, description = "Experiment id"), ParetoQuery),
    responses((status = 200, description = "Per (world, planner): front, best run, its solution and path", body = ParetoBody),
        (status = 400, description = "Unknown parameter or bad metrics", body = ErrorBody), (status = 404, description = "No such experiment", body = ErrorBody),
        (status = 429, description = "Too many reports computing (Retry-After)", body = ErrorBody)))]
pub(super) async fn pareto(
    State(service): State<Service>,
    Path(id): Path<String>,
    Query(q): Query<ParetoQuery>,
) -> ApiResult<Json<ParetoBody>> {
    let metrics = q.metrics.unwrap_or(MetricSet::Paper);
    let fronts = service.pareto(&id, metrics).await?;
    Ok(Json(ParetoBody { metrics, fronts }))
}

/// The query of the t-tests.
#[derive(Deserialize, utoipa::IntoParams)]
#[serde(deny_unknown_fields)]
#[into_params(parameter_in = Query)]
pub(super) struct TTestsQuery {
    /// `paper` (default) or `exact`.
    metrics: Option<MetricSet>,
    /// The reference planner (default psofs if it ran, else the first).
    #[param(value_type = Option<crate::api::types::PlannerLabel>)]
    reference: Option<String>,
}

#[utoipa::path(get, path = "/v1/experiments/{id}/ttests", tag = "results",
    params(("id" = String, Path, description = "Experiment id"), TTestsQuery),
    responses((status = 200, description = "Student, Welch and paired t-tests per world, metric and opponent", body = TTests),
        (status = 400, description = "Unknown parameter, bad metrics or not a planner", body = ErrorBody), (status = 404, description = "No such experiment", body = ErrorBody),
        (status = 422, description = "The reference planner is not in the experiment", body = ErrorBody),
        (status = 429, description = "Too many reports computing (Retry-After)", body = ErrorBody)))]
pub(super) async fn ttests(
    State(service): State<Service>,
    Path(id): Path<String>,
    Query(q): Query<TTestsQuery>,
) -> ApiResult<Json<TTests>> {
    let reference = planner_param(q.reference, "reference")?;
    Ok(Json(
        service
            .ttests(
                &id,
                q.metrics.unwrap_or(MetricSet::Paper),
                reference.as_deref(),
            )
            .await?,
    ))
}

#[utoipa::path(get, path = "/v1/experiments/{id}/stats", tag = "results",
    params(("id" = String, Path, description = "Experiment id"), TTestsQuery),
    responses((status = 200, description = "Per world, metric and opponent: the three t-tests, \
        Mann-Whitney U, Wilcoxon signed-rank, A12, Cliff's delta, Hedges' g, bootstrap 95% \
        intervals of the mean difference and the medians, Holm-adjusted p over the world's \
        table and a verdict; per world and planner the success rate with Wilson's interval and \
        Fisher's p against the reference", body = pathlab_core::comparison::StatsTable),
        (status = 400, description = "Unknown parameter, bad metrics or not a planner", body = ErrorBody), (status = 404, description = "No such experiment", body = ErrorBody),
        (status = 422, description = "The reference planner is not in the experiment", body = ErrorBody),
        (status = 429, description = "Too many reports computing (Retry-After)", body = ErrorBody)))]
pub(super) async fn stats(
    State(service): State<Service>,
    Path(id): Path<String>,
    Query(q): Query<TTestsQuery>,
) -> ApiResult<Json<pathlab_core::comparison::StatsTable>> {
    let reference = planner_param(q.reference, "reference")?;
    Ok(Json(
        service
            .stats(
                &id,
                q.metrics.unwrap_or(MetricSet::Paper),
                reference.as_deref(),
            )
            .await?,
    ))
}

#[utoipa::path(get, path = "/v1/experiments/{id}/barn", tag = "results",
    params(("id" = String, Path, description = "Experiment id")),
    responses((status = 200, description = "BARN's report over the finished runs (docs/barn.md): \
        per run the outcome, time and score = success x t_opt / clip(t, 2 t_opt, 8 t_opt); \
        per planner the success, collision and timeout rates, mean time of successes and \
        mean score; per world and planner the same", body = pathlab_core::barn::BarnReport),
        (status = 400, description = "Unknown parameter", body = ErrorBody), (status = 404, description = "No such experiment", body = ErrorBody),
        (status = 422, description = "A world has no reference_path, or the experiment did not \
        run by BARN's rules (params.sim.goal_tolerance 1, params.sim.time_limit 100)", body = ErrorBody),
        (status = 429, description = "Too many reports computing (Retry-After)", body = ErrorBody)))]
pub(super) async fn barn(
    State(service): State<Service>,
    Path(id): Path<String>,
    _: Query<NoParams>,
) -> ApiResult<Json<pathlab_core::barn::BarnReport>> {
    Ok(Json(service.barn(&id).await?))
}
