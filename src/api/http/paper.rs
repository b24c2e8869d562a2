//! `GET /v1/paper`: the paper checked number by number.

use super::extract::Query;
use super::{ApiResult, ErrorBody};
use crate::api::{PaperAnswer, Service};
use axum::extract::State;
use axum::routing::get;
use axum::{Json, Router};
use pathlab_core::paper::PaperReport;
use serde::Deserialize;

pub(super) fn router() -> Router<Service> {
    Router::new().route("/v1/paper", get(paper))
}

/// The query of the paper report.
#[derive(Deserialize, utoipa::IntoParams)]
#[serde(deny_unknown_fields)]
#[into_params(parameter_in = Query)]
pub(super) struct PaperQuery {
    /// Runs per (world, planner) of PSOFS, PSOA and PSOD for the t-tests.
    #[serde(
        default = "default_runs",
        deserialize_with = "pathlab_core::integral::text_unsigned"
    )]
    #[param(minimum = 1, maximum = 100, default = 20)]
    pub(super) runs: u32,
    /// The experiment seed.
    #[serde(
        default = "default_seed",
        deserialize_with = "pathlab_core::integral::text_unsigned"
    )]
    #[param(minimum = 0, maximum = 18446744073709551615_u64, default = 1)]
    pub(super) seed: u64,
}

fn default_runs() -> u32 {
    20
}

fn default_seed() -> u64 {
    1
}

/// A paper report still computing (202).
#[derive(serde::Serialize, utoipa::ToSchema)]
pub(super) struct PaperComputing {
    /// Always `computing`.
    status: &'static str,
    /// Runs per (world, planner), as asked.
    runs: u32,
    /// The seed, as asked.
    seed: u64,
    /// Seconds until it may be ready (also the Retry-After header).
    retry_after_s: u64,
}

#[utoipa::path(get, path = "/v1/paper", tag = "paper", params(PaperQuery),
    responses((status = 200, description = "The nine published best paths recomputed with the \
        paper's code's metrics (match per value at 2 decimals), their exact margins as printed \
        and mirrored across the diagonal, and the paper's six t-test p-values beside pathlab's \
        for every metric set, metric and test kind (the same as `pathlab paper --json`)",
        body = PaperReport),
        (status = 202, description = "Not computed within 1.5 s: it goes on computing; the same \
        request after Retry-After seconds gets it", body = PaperComputing,
        headers(("Retry-After" = u64, description = "Seconds until it may be ready"))),
        (status = 400, description = "Unknown or invalid query parameter", body = ErrorBody),
        (status = 422, description = "runs out of range", body = ErrorBody),
        (status = 429, description = "Another paper report is computing (Retry-After)", body = ErrorBody)))]
pub(super) async fn paper(
    State(service): State<Service>,
    Query(q): Query<PaperQuery>,
) -> ApiResult<axum::response::Response> {
    use axum::response::IntoResponse as _;
    Ok(match service.paper(q.runs, q.seed).await? {
        PaperAnswer::Ready(report) => Json((*report).clone()).into_response(),
        PaperAnswer::Computing { retry_after } => computing(q.runs, q.seed, retry_after),
    })
}

/// The 202 of a report still computing.
pub(super) fn computing(runs: u32, seed: u64, retry_after: u64) -> axum::response::Response {
    use axum::response::IntoResponse as _;
    (
        axum::http::StatusCode::ACCEPTED,
        [(axum::http::header::RETRY_AFTER, retry_after.to_string())],
        Json(PaperComputing {
            status: "computing",
            runs,
            seed,
            retry_after_s: retry_after,
        }),
    )
        .into_response()
}
