//! The dashboard: HTML pages rendered on the server from the same [`Service`]
//! calls as the JSON API (tables in the page, an experiment's plots as images
//! served beside it and loaded as they scroll into view), plus the stylesheet
//! and script they link. The script adds live progress, cancel, the run
//! table's later pages and filters (from the runs API) and the submit form.

use super::extract::{NoParams, Path, Query};
use crate::api::{ApiError, ExperimentQuery, Service};
use crate::html;
use axum::extract::State;
use axum::http::header;
use axum::response::{Html, IntoResponse, Response};
use axum::routing::get;
use axum::Router;

/// The dashboard's routes.
pub(super) fn router() -> Router<Service> {
    Router::new()
        .route("/", get(index))
        .route("/experiments/{id}", get(experiment_page))
        .route("/experiments/{id}/figures/{n}", get(experiment_figure))
        .route("/worlds/{id}", get(world_page))
        .route("/paper", get(paper_page))
        .route("/assets/style.css", get(style))
        .route("/assets/app.js", get(script))
}

async fn style() -> Response {
    (
        [(header::CONTENT_TYPE, "text/css; charset=utf-8")],
        html::STYLE,
    )
        .into_response()
}

async fn script() -> Response {
    (
        [(header::CONTENT_TYPE, "text/javascript; charset=utf-8")],
        html::SCRIPT,
    )
        .into_response()
}

async fn index(
    State(service): State<Service>,
    _: Query<NoParams>,
) -> Result<Html<String>, ApiError> {
    let experiments = service
        .experiments(&ExperimentQuery::default())
        .await?
        .experiments;
    // The first page's worth (a thousand) is what a form's list can show.
    let worlds = service.worlds(Some(crate::api::PAGE.1), None).await?.worlds;
    let cards: Vec<html::WorldCard<'_>> = worlds
        .iter()
        .map(|w| html::WorldCard {
            id: &w.id,
            world: &w.world,
            builtin: w.builtin,
        })
        .collect();
    Ok(Html(html::index_page(&experiments, &cards)))
}

/// The paper checked number by number: the same report as `pathlab paper --html`
/// (`?runs=N&seed=S` as for `/v1/paper`).
async fn paper_page(
    State(service): State<Service>,
    Query(q): Query<super::paper::PaperQuery>,
) -> Result<axum::response::Response, ApiError> {
    use axum::response::IntoResponse as _;
    let (runs, seed) = (q.runs, q.seed);
    let report = match service.paper(runs, seed).await? {
        crate::api::PaperAnswer::Ready(report) => report,
        crate::api::PaperAnswer::Computing { retry_after } => {
            let page = html::paper_computing_page(runs, seed, retry_after);
            return Ok((
                axum::http::StatusCode::ACCEPTED,
                [(axum::http::header::RETRY_AFTER, retry_after.to_string())],
                Html(page),
            )
                .into_response());
        }
    };
    let page =
        crate::api::blocking("rendering", move || html::paper_page(&report, runs, seed)).await?;
    Ok(Html(page).into_response())
}

async fn world_page(
    State(service): State<Service>,
    Path(id): Path<String>,
    _: Query<NoParams>,
) -> Result<Html<String>, ApiError> {
    let entry = service.world(&id).await?;
    let map = service.map_svg(&id).await?;
    Ok(Html(html::world_page(&entry.id, &entry.world, &map)))
}

async fn experiment_page(
    State(service): State<Service>,
    Path(id): Path<String>,
    _: Query<NoParams>,
) -> Result<Html<String>, ApiError> {
    let (view, report) = service.experiment_report(&id).await?;
    Ok(Html(html::experiment_page(&view, &report.html)))
}

/// `?at=DONE-FAILED`: the count of runs the page was drawn at; it only keeps a
/// browser from taking a cached plot for a newer one (the plot served is the
/// report's as it is now).
#[derive(serde::Deserialize)]
#[serde(deny_unknown_fields)]
struct FigureQuery {
    #[allow(dead_code)]
    at: Option<String>,
}

/// One plot of an experiment's report, as its page names it.
async fn experiment_figure(
    State(service): State<Service>,
    Path((id, n)): Path<(String, String)>,
    Query(_): Query<FigureQuery>,
) -> Result<Response, ApiError> {
    let n: usize = n
        .parse()
        .map_err(|_| ApiError::bad_request(format!("plot {n:?} is not a plot number")))?;
    let svg = service.experiment_figure(&id, n).await?;
    Ok(([(header::CONTENT_TYPE, "image/svg+xml")], svg).into_response())
}
