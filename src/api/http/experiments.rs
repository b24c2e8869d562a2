//! `/v1/experiments`: submit, list a page at a time, get, cancel, and follow
//! progress as server-sent events.

use super::extract::{Json, NoParams, Path, Query};
use super::{ApiResult, ErrorBody};
use crate::api::{ExperimentQuery, ExperimentSpec, ExperimentView, Progress, Service};
use crate::job::Status;
use axum::extract::State;
use axum::http::{header, StatusCode};
use axum::response::sse::{Event, KeepAlive, Sse};
use axum::response::{IntoResponse, Response};
use axum::routing::{get, post};
use axum::Router;
use serde::Deserialize;
use std::convert::Infallible;
use tokio_stream::StreamExt as _;

pub(super) fn router() -> Router<Service> {
    Router::new()
        .route(
            "/v1/experiments",
            get(list_experiments).post(submit_experiment),
        )
        .route("/v1/experiments/{id}", get(get_experiment))
        .route("/v1/experiments/{id}/cancel", post(cancel_experiment))
        .route("/v1/experiments/{id}/events", get(experiment_events))
}

/// One page of experiments.
#[derive(serde::Serialize, utoipa::ToSchema)]
pub struct ExperimentList {
    /// Newest first.
    experiments: Vec<ExperimentView>,
    /// The cursor of the next page, or null on the last.
    next: Option<String>,
}

/// The answer to a submission.
#[derive(serde::Serialize, utoipa::ToSchema)]
pub struct Submitted {
    /// The new experiment's id.
    id: String,
    /// `queued` (or further along, if a worker was quick).
    status: Status,
    /// Run counts.
    progress: Progress,
}

#[utoipa::path(post, path = "/v1/experiments", tag = "experiments",
    request_body(content = ExperimentSpec, content_type = "application/json"),
    responses((status = 202, description = "Stored with all its runs queued; Location names it", body = Submitted),
        (status = 507, description = "No room in the store: its filesystem is under --min-free-disk, or its disk is full; nothing stored", body = ErrorBody),
        (status = 400, description = "Malformed JSON", body = ErrorBody), (status = 413, description = "Body over the limit", body = ErrorBody),
        (status = 415, description = "Not JSON", body = ErrorBody),
        (status = 422, description = "Invalid job: unknown world, too many runs in all, parameters that conflict (e.g. sim.range_min >= sim.range_max)", body = ErrorBody), (status = 429, description = "Queue full", body = ErrorBody)),
    security(("bearer" = [])))]
pub(super) async fn submit_experiment(
    State(service): State<Service>,
    _: Query<NoParams>,
    Json(spec): Json<ExperimentSpec>,
) -> ApiResult<Response> {
    let view = service.submit(spec).await?;
    let location = format!("/v1/experiments/{}", view.id);
    Ok((
        StatusCode::ACCEPTED,
        [(header::LOCATION, location)],
        axum::Json(Submitted {
            id: view.id,
            status: view.status,
            progress: view.progress,
        }),
    )
        .into_response())
}

/// The query of the experiment list.
#[derive(Deserialize, utoipa::IntoParams)]
#[serde(deny_unknown_fields)]
#[into_params(parameter_in = Query)]
pub(super) struct ListQuery {
    /// Page size, 1 to 1000 (default 100).
    #[param(minimum = 1, maximum = 1000)]
    #[serde(
        default,
        deserialize_with = "pathlab_core::integral::text_unsigned_opt"
    )]
    limit: Option<u32>,
    /// The previous page's `next`.
    #[param(
        pattern = r"^[0-9]{4}-[0-9]{2}-[0-9]{2}T[0-9]{2}:[0-9]{2}:[0-9]{2}\.[0-9]{3}Z_[0-9a-f]{16}$"
    )]
    cursor: Option<String>,
    /// Only experiments in this state.
    status: Option<Status>,
    /// Only experiments submitted at or after this time (RFC 3339).
    #[param(format = DateTime)]
    since: Option<String>,
}

#[utoipa::path(get, path = "/v1/experiments", tag = "experiments",
    params(ListQuery),
    responses((status = 200, description = "One page of experiments, newest first", body = ExperimentList),
        (status = 400, description = "Unknown parameter, or a bad limit, cursor, status or time", body = ErrorBody)))]
pub(super) async fn list_experiments(
    State(service): State<Service>,
    Query(q): Query<ListQuery>,
) -> ApiResult<axum::Json<ExperimentList>> {
    let page = service
        .experiments(&ExperimentQuery {
            limit: q.limit,
            cursor: q.cursor,
            status: q.status,
            since: q.since,
        })
        .await?;
    Ok(axum::Json(ExperimentList {
        experiments: page.experiments,
        next: page.next,
    }))
}

#[utoipa::path(get, path = "/v1/experiments/{id}", tag = "experiments", params(("id" = String, Path, description = "Experiment id")),
    responses((status = 200, description = "Status, progress and spec", body = ExperimentView), (status = 404, description = "No such experiment", body = ErrorBody)))]
pub(super) async fn get_experiment(
    State(service): State<Service>,
    Path(id): Path<String>,
    _: Query<NoParams>,
) -> ApiResult<axum::Json<ExperimentView>> {
    Ok(axum::Json(service.experiment(&id).await?))
}

/// Cancelling is an action on the experiment, not its deletion: the experiment and
/// the runs it finished stay readable, so it is `POST .../cancel`, not `DELETE`.
#[utoipa::path(post, path = "/v1/experiments/{id}/cancel", tag = "experiments", params(("id" = String, Path, description = "Experiment id")),
    responses((status = 200, description = "Cancelled: its unfinished runs will not run; it and its finished runs stay", body = ExperimentView),
        (status = 404, description = "No such experiment", body = ErrorBody), (status = 409, description = "Already finished or cancelled", body = ErrorBody)),
    security(("bearer" = [])))]
pub(super) async fn cancel_experiment(
    State(service): State<Service>,
    Path(id): Path<String>,
    _: Query<NoParams>,
) -> ApiResult<axum::Json<ExperimentView>> {
    Ok(axum::Json(service.cancel(&id).await?))
}

#[utoipa::path(get, path = "/v1/experiments/{id}/events", tag = "experiments", params(("id" = String, Path, description = "Experiment id")),
    responses((status = 200, description = "Server-sent events: `progress` with the experiment's id, status and counts (as JSON) each time a run finishes, then `end`", content_type = "text/event-stream", body = String),
        (status = 404, description = "No such experiment", body = ErrorBody),
        (status = 429, description = "Too many progress streams open (Retry-After)", body = ErrorBody)))]
pub(super) async fn experiment_events(
    State(service): State<Service>,
    Path(id): Path<String>,
    _: Query<NoParams>,
) -> ApiResult<Response> {
    let stream = service.watch(&id).await?.map(|p| {
        let event = Event::default()
            .event(if p.is_final() { "end" } else { "progress" })
            .json_data(&p)
            .expect("progress events serialise");
        Ok::<_, Infallible>(event)
    });
    Ok(Sse::new(stream)
        .keep_alive(KeepAlive::default())
        .into_response())
}
