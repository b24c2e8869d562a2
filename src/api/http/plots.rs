//! Plots as SVG: a world's map, an experiment's paths, Pareto projections and box
//! plots.

use super::extract::{planner_param, world_param, NoParams, Path, Query};
use super::{ApiResult, ErrorBody};
use crate::api::{PlotRequest, Service};
use axum::extract::State;
use axum::http::header;
use axum::response::{IntoResponse, Response};
use axum::routing::get;
use axum::Router;
use pathlab_core::experiment::MetricSet;
use serde::Deserialize;

pub(super) fn router() -> Router<Service> {
    Router::new()
        .route("/v1/worlds/{id}/map.svg", get(world_map))
        .route("/v1/experiments/{id}/plots/paths.svg", get(paths_plot))
        .route("/v1/experiments/{id}/plots/pareto.svg", get(pareto_plot))
        .route("/v1/experiments/{id}/plots/metrics.svg", get(metrics_plot))
}

fn svg(body: String) -> Response {
    (
        [(header::CONTENT_TYPE, "image/svg+xml; charset=utf-8")],
        body,
    )
        .into_response()
}

#[utoipa::path(get, path = "/v1/worlds/{id}/map.svg", tag = "plots",
    params(("id" = String, Path, description = "World id")),
    responses((status = 200, description = "The world to scale", content_type = "image/svg+xml", body = String), (status = 404, description = "No such world", body = ErrorBody)))]
pub(super) async fn world_map(
    State(service): State<Service>,
    Path(id): Path<String>,
    _: Query<NoParams>,
) -> ApiResult<Response> {
    Ok(svg(service.map_svg(&id).await?))
}

/// Whether to draw trajectories: `1`/`true` or `0`/`false`.
#[derive(Clone, Copy, Debug, Deserialize, utoipa::ToSchema)]
pub(super) enum Flag {
    /// Yes.
    #[serde(rename = "1")]
    One,
    /// No.
    #[serde(rename = "0")]
    Zero,
    /// Yes.
    #[serde(rename = "true")]
    True,
    /// No.
    #[serde(rename = "false")]
    False,
}

/// The query of the paths plot.
#[derive(Deserialize, utoipa::IntoParams)]
#[serde(deny_unknown_fields)]
#[into_params(parameter_in = Query)]
pub(super) struct PathsQuery {
    /// World id.
    #[param(value_type = crate::api::types::WorldId)]
    world: String,
    /// Only this planner.
    #[param(value_type = Option<crate::api::types::PlannerLabel>)]
    planner: Option<String>,
    /// `1`: executed trajectories instead of turning points.
    trajectory: Option<Flag>,
    /// Which set picks the best paths: `paper` (default) or `exact`.
    metrics: Option<MetricSet>,
}

fn world(w: String) -> ApiResult<String> {
    world_param(Some(w), "world").map(|w| w.unwrap_or_default())
}

fn planner(p: String) -> ApiResult<String> {
    planner_param(Some(p), "planner").map(|p| p.unwrap_or_default())
}

#[utoipa::path(get, path = "/v1/experiments/{id}/plots/paths.svg", tag = "plots",
    params(("id" = String, Path, description = "Experiment id"), PathsQuery),
    responses((status = 200, description = "Every run faint, each planner's best bold", content_type = "image/svg+xml", body = String),
        (status = 400, description = "Unknown or missing parameter, or a bad value", body = ErrorBody), (status = 404, description = "No such experiment, world or planner in it, or no runs yet", body = ErrorBody)))]
pub(super) async fn paths_plot(
    State(service): State<Service>,
    Path(id): Path<String>,
    Query(q): Query<PathsQuery>,
) -> ApiResult<Response> {
    let request = PlotRequest::Paths {
        world: world(q.world)?,
        planner: planner_param(q.planner, "planner")?,
        trajectory: matches!(q.trajectory, Some(Flag::One | Flag::True)),
    };
    let set = q.metrics.unwrap_or(MetricSet::Paper);
    Ok(svg(service.plot_svg(&id, request, set).await?))
}

/// The query of the Pareto plot.
#[derive(Deserialize, utoipa::IntoParams)]
#[serde(deny_unknown_fields)]
#[into_params(parameter_in = Query)]
pub(super) struct ParetoPlotQuery {
    /// World id.
    #[param(value_type = crate::api::types::WorldId)]
    world: String,
    /// Planner.
    #[param(value_type = crate::api::types::PlannerLabel)]
    planner: String,
    /// `paper` (default) or `exact`.
    metrics: Option<MetricSet>,
}

#[utoipa::path(get, path = "/v1/experiments/{id}/plots/pareto.svg", tag = "plots",
    params(("id" = String, Path, description = "Experiment id"), ParetoPlotQuery),
    responses((status = 200, description = "Length-smoothness, smoothness-safety and length-safety, runs numbered, front and best marked", content_type = "image/svg+xml", body = String),
        (status = 400, description = "Unknown or missing parameter, or a bad value", body = ErrorBody), (status = 404, description = "No such experiment, world or planner in it, or no successful runs yet", body = ErrorBody)))]
pub(super) async fn pareto_plot(
    State(service): State<Service>,
    Path(id): Path<String>,
    Query(q): Query<ParetoPlotQuery>,
) -> ApiResult<Response> {
    let request = PlotRequest::Pareto {
        world: world(q.world)?,
        planner: planner(q.planner)?,
    };
    let set = q.metrics.unwrap_or(MetricSet::Paper);
    Ok(svg(service.plot_svg(&id, request, set).await?))
}

/// The query of the box plots.
#[derive(Deserialize, utoipa::IntoParams)]
#[serde(deny_unknown_fields)]
#[into_params(parameter_in = Query)]
pub(super) struct MetricsPlotQuery {
    /// World id.
    #[param(value_type = crate::api::types::WorldId)]
    world: String,
    /// The metric.
    metric: pathlab_core::experiment::Metric,
    /// `paper` (default) or `exact`.
    metrics: Option<MetricSet>,
}

#[utoipa::path(get, path = "/v1/experiments/{id}/plots/metrics.svg", tag = "plots",
    params(("id" = String, Path, description = "Experiment id"), MetricsPlotQuery),
    responses((status = 200, description = "Box plots per planner; the oracle length as a line on the length plot", content_type = "image/svg+xml", body = String),
        (status = 400, description = "Unknown or missing parameter, or a bad value", body = ErrorBody), (status = 404, description = "No such experiment or world in it, or no successful runs yet", body = ErrorBody)))]
pub(super) async fn metrics_plot(
    State(service): State<Service>,
    Path(id): Path<String>,
    Query(q): Query<MetricsPlotQuery>,
) -> ApiResult<Response> {
    let request = PlotRequest::Metrics {
        world: world(q.world)?,
        metric: q.metric,
    };
    let set = q.metrics.unwrap_or(MetricSet::Paper);
    Ok(svg(service.plot_svg(&id, request, set).await?))
}
