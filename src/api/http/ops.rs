//! Operations routes: liveness, readiness, Prometheus metrics.

use super::extract::{NoParams, Query};
use super::{ApiResult, ErrorBody};
use crate::api::Service;
use axum::extract::State;
use axum::http::header;
use axum::response::{IntoResponse, Response};
use axum::routing::get;
use axum::{Json, Router};

pub(super) fn router() -> Router<Service> {
    Router::new()
        .route("/healthz", get(healthz))
        .route("/readyz", get(readyz))
        .route("/metrics", get(metrics))
}

/// `{"status": ...}`.
#[derive(serde::Serialize, utoipa::ToSchema)]
pub struct StatusBody {
    /// `ok` (alive) or `ready`.
    status: &'static str,
}

#[utoipa::path(get, path = "/healthz", tag = "operations",
    responses((status = 200, description = "The process is alive", body = StatusBody),
        (status = 400, description = "Unknown query parameter", body = ErrorBody)))]
pub(super) async fn healthz(_: Query<NoParams>) -> Json<StatusBody> {
    Json(StatusBody { status: "ok" })
}

#[utoipa::path(get, path = "/readyz", tag = "operations",
    responses((status = 200, description = "Not shutting down, and the store answers, has room (SQLite: its filesystem keeps --min-free-disk free) and takes writes (no write failed since the last one that added data succeeded, or the probe that adds a row does)", body = StatusBody),
        (status = 400, description = "Unknown query parameter", body = ErrorBody),
        (status = 500, description = "The server failed", body = ErrorBody),
        (status = 503, description = "Shutting down, or the store does not answer, has no room or refuses writes (the message says which)", body = ErrorBody)))]
pub(super) async fn readyz(
    State(service): State<Service>,
    _: Query<NoParams>,
) -> ApiResult<Json<StatusBody>> {
    service.ready().await?;
    Ok(Json(StatusBody { status: "ready" }))
}

#[utoipa::path(get, path = "/metrics", tag = "operations",
    responses((status = 200, description = "Prometheus / OpenMetrics text", content_type = "application/openmetrics-text", body = String),
        (status = 400, description = "Unknown query parameter", body = ErrorBody)))]
pub(super) async fn metrics(
    State(service): State<Service>,
    _: Query<NoParams>,
) -> ApiResult<Response> {
    Ok((
        [(
            header::CONTENT_TYPE,
            "application/openmetrics-text; version=1.0.0; charset=utf-8",
        )],
        service.metrics_text().await?,
    )
        .into_response())
}
