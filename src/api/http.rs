//! The REST edge (axum): routes under `/v1`, JSON in and out, errors as
//! `{"error": {"code", "message"}}`. Bodies are read as bytes and parsed here, so
//! that every parse failure gets this API's error shape and names the field
//! (`serde_path_to_error`): malformed JSON is 400, JSON of the wrong shape 422.

use super::{ApiError, ErrorKind, PlanRequest, SdfImport, Service, WorldRef};
use crate::experiment::TTests;
use crate::geometry::Point;
use crate::metrics::Metrics;
use crate::run::{Params, RunRecord};
use crate::worker::ExperimentSpec;
use crate::world::World;
use axum::body::Bytes;
use axum::extract::rejection::{BytesRejection, QueryRejection};
use axum::extract::{DefaultBodyLimit, Path, Query, Request, State};
use axum::http::{header, HeaderMap, HeaderValue, Method, StatusCode};
use axum::middleware::{self, Next};
use axum::response::sse::{Event, KeepAlive, Sse};
use axum::response::{IntoResponse, Response};
use axum::routing::get;
use axum::{Json, Router};
use serde::de::DeserializeOwned;
use serde::Deserialize;
use serde_json::json;
use std::convert::Infallible;
use tokio_stream::StreamExt as _;

/// Every route, with the service as state.
pub fn router(service: Service) -> Router {
    let limit = service.limits.body_bytes;
    Router::new()
        .route("/healthz", get(healthz))
        .route("/readyz", get(readyz))
        .route("/metrics", get(metrics))
        .route("/v1/worlds", get(list_worlds).post(create_world))
        .route("/v1/worlds/{id}", get(get_world))
        .route("/v1/worlds/{id}/map.svg", get(world_map))
        .route(
            "/v1/experiments",
            get(list_experiments).post(submit_experiment),
        )
        .route(
            "/v1/experiments/{id}",
            get(get_experiment).delete(cancel_experiment),
        )
        .route("/v1/experiments/{id}/events", get(experiment_events))
        .route("/v1/experiments/{id}/runs", get(list_runs))
        .route("/v1/experiments/{id}/runs.csv", get(runs_csv))
        .route("/v1/experiments/{id}/pareto", get(pareto))
        .route("/v1/experiments/{id}/ttests", get(ttests))
        .route("/v1/experiments/{id}/plots/paths.svg", get(paths_plot))
        .route("/v1/experiments/{id}/plots/pareto.svg", get(pareto_plot))
        .route("/v1/experiments/{id}/plots/metrics.svg", get(metrics_plot))
        .route("/openapi.json", get(openapi_json))
        .route("/v1/plan", axum::routing::post(plan))
        .route("/v1/evaluate", axum::routing::post(evaluate))
        .merge(super::dashboard::routes())
        .fallback(no_route)
        .method_not_allowed_fallback(no_method)
        .layer(middleware::from_fn_with_state(service.clone(), guard))
        .layer(middleware::from_fn_with_state(service.clone(), count))
        .layer(DefaultBodyLimit::max(limit))
        .with_state(service)
}

impl IntoResponse for ApiError {
    fn into_response(self) -> Response {
        let status = match self.kind {
            ErrorKind::BadRequest => StatusCode::BAD_REQUEST,
            ErrorKind::Unauthorized => StatusCode::UNAUTHORIZED,
            ErrorKind::NotFound => StatusCode::NOT_FOUND,
            ErrorKind::Conflict => StatusCode::CONFLICT,
            ErrorKind::TooLarge => StatusCode::PAYLOAD_TOO_LARGE,
            ErrorKind::UnsupportedMediaType => StatusCode::UNSUPPORTED_MEDIA_TYPE,
            ErrorKind::Invalid => StatusCode::UNPROCESSABLE_ENTITY,
            ErrorKind::QueueFull => StatusCode::TOO_MANY_REQUESTS,
            ErrorKind::Unavailable => StatusCode::SERVICE_UNAVAILABLE,
            ErrorKind::Internal => StatusCode::INTERNAL_SERVER_ERROR,
        };
        let body = ErrorBody {
            error: ErrorDetail {
                code: self.kind.code().to_string(),
                message: self.message,
            },
        };
        let mut response = (status, Json(body)).into_response();
        if self.kind == ErrorKind::TooLarge {
            // The rest of the body is never read, so this connection cannot carry
            // another request; say so, or a client may reuse it and fail.
            response
                .headers_mut()
                .insert(header::CONNECTION, HeaderValue::from_static("close"));
        }
        if self.kind == ErrorKind::Unauthorized {
            response
                .headers_mut()
                .insert(header::WWW_AUTHENTICATE, HeaderValue::from_static("Bearer"));
        }
        response
    }
}

type ApiResult<T> = Result<T, ApiError>;

// ---- response bodies (their shapes are what clients rely on; see the README) ----

/// `{"error": {"code", "message"}}`.
#[derive(serde::Serialize, utoipa::ToSchema)]
pub struct ErrorBody {
    error: ErrorDetail,
}

/// An error's code and message.
#[derive(serde::Serialize, utoipa::ToSchema)]
pub struct ErrorDetail {
    /// bad_request, unauthorized, not_found, conflict, too_large,
    /// unsupported_media_type, invalid, queue_full, unavailable, internal.
    code: String,
    /// What was wrong, naming the field or limit.
    message: String,
}

/// `{"status": ...}`.
#[derive(serde::Serialize, utoipa::ToSchema)]
pub struct StatusBody {
    status: &'static str,
}

/// Every world.
#[derive(serde::Serialize, utoipa::ToSchema)]
pub struct WorldList {
    worlds: Vec<super::WorldEntry>,
}

/// Every experiment.
#[derive(serde::Serialize, utoipa::ToSchema)]
pub struct ExperimentList {
    experiments: Vec<super::ExperimentView>,
}

/// The answer to a submission.
#[derive(serde::Serialize, utoipa::ToSchema)]
pub struct Submitted {
    id: String,
    status: &'static str,
    progress: super::Progress,
}

/// One page of runs.
#[derive(serde::Serialize, utoipa::ToSchema)]
pub struct RunPageBody {
    runs: Vec<RunRecord>,
    /// The cursor of the next page, or null on the last.
    next: Option<String>,
}

/// The Pareto fronts.
#[derive(serde::Serialize, utoipa::ToSchema)]
pub struct ParetoBody {
    metrics: String,
    fronts: Vec<crate::experiment::Front>,
}

/// The OpenAPI 3.1 document of every REST route (the dashboard's HTML pages and
/// assets are not part of the API).
#[derive(utoipa::OpenApi)]
#[openapi(
    info(title = "pathlab", description = "Path-planning experiments for mobile robots: worlds, \
        experiment jobs, stored runs, Pareto fronts, t-tests, plots. Mutating routes need \
        `Authorization: Bearer <token>` when the server has a token."),
    paths(healthz, readyz, metrics, openapi_json, list_worlds, create_world, get_world, world_map,
        list_experiments, submit_experiment, get_experiment, cancel_experiment, experiment_events,
        list_runs, runs_csv, pareto, ttests, paths_plot, pareto_plot, metrics_plot, plan, evaluate),
    modifiers(&BearerAuth)
)]
pub struct ApiDoc;

struct BearerAuth;

impl utoipa::Modify for BearerAuth {
    fn modify(&self, openapi: &mut utoipa::openapi::OpenApi) {
        use utoipa::openapi::security::{HttpAuthScheme, HttpBuilder, SecurityScheme};
        let components = openapi.components.get_or_insert_with(Default::default);
        components.add_security_scheme(
            "bearer",
            SecurityScheme::Http(HttpBuilder::new().scheme(HttpAuthScheme::Bearer).build()),
        );
    }
}

#[utoipa::path(get, path = "/openapi.json", tag = "operations",
    responses((status = 200, description = "This document", content_type = "application/json", body = Object)))]
async fn openapi_json() -> Response {
    use utoipa::OpenApi as _;
    (
        [(header::CONTENT_TYPE, "application/json")],
        ApiDoc::openapi()
            .to_json()
            .expect("the document serialises"),
    )
        .into_response()
}

/// Bearer token on every mutating request when one is set; no new work once
/// shutdown has started.
async fn guard(State(service): State<Service>, request: Request, next: Next) -> Response {
    let mutating = !matches!(
        *request.method(),
        Method::GET | Method::HEAD | Method::OPTIONS
    );
    if mutating {
        let presented = request
            .headers()
            .get(header::AUTHORIZATION)
            .and_then(|v| v.to_str().ok())
            .map(|v| v.strip_prefix("Bearer ").unwrap_or("").trim());
        if let Err(e) = service.authorize(presented) {
            return e.into_response();
        }
        if let Err(e) = service.accepting() {
            return e.into_response();
        }
    }
    next.run(request).await
}

/// Counts every request by its matched route (or `unmatched`) and status.
async fn count(State(service): State<Service>, request: Request, next: Next) -> Response {
    let started = std::time::Instant::now();
    let route = request
        .extensions()
        .get::<axum::extract::MatchedPath>()
        .map_or("unmatched", |m| m.as_str())
        .to_string();
    let method = request.method().to_string();
    let response = next.run(request).await;
    service.telemetry().request(
        &route,
        &method,
        response.status().as_u16(),
        started.elapsed().as_secs_f64(),
    );
    response
}

#[utoipa::path(get, path = "/metrics", tag = "operations",
    responses((status = 200, description = "Prometheus / OpenMetrics text", content_type = "application/openmetrics-text", body = String)))]
async fn metrics(State(service): State<Service>) -> ApiResult<Response> {
    Ok((
        [(
            header::CONTENT_TYPE,
            "application/openmetrics-text; version=1.0.0; charset=utf-8",
        )],
        service.metrics_text().await?,
    )
        .into_response())
}

async fn no_route(method: Method, uri: axum::http::Uri) -> ApiError {
    ApiError::new(
        ErrorKind::NotFound,
        format!("no route {method} {}", uri.path()),
    )
}

async fn no_method(method: Method, uri: axum::http::Uri) -> Response {
    let body = json!({"error": {"code": "method_not_allowed",
        "message": format!("{} does not take {method}", uri.path())}});
    (StatusCode::METHOD_NOT_ALLOWED, Json(body)).into_response()
}

/// The body's bytes, or the limit in the error when it is too large.
fn body(bytes: Result<Bytes, BytesRejection>, service: &Service) -> ApiResult<Bytes> {
    bytes.map_err(|r| {
        if r.status() == StatusCode::PAYLOAD_TOO_LARGE {
            ApiError::new(
                ErrorKind::TooLarge,
                format!(
                    "the request body is larger than the limit of {} bytes",
                    service.limits.body_bytes
                ),
            )
        } else {
            ApiError::new(ErrorKind::BadRequest, format!("cannot read the body: {r}"))
        }
    })
}

/// Parses JSON, naming the field on a shape error.
fn parse_json<T: DeserializeOwned>(bytes: &[u8], what: &str) -> ApiResult<T> {
    let mut de = serde_json::Deserializer::from_slice(bytes);
    let value: T = serde_path_to_error::deserialize(&mut de).map_err(|e| json_error(e, what))?;
    de.end().map_err(|e| {
        ApiError::new(
            ErrorKind::BadRequest,
            format!("{what}: malformed JSON: {e}"),
        )
    })?;
    Ok(value)
}

fn json_error(e: serde_path_to_error::Error<serde_json::Error>, what: &str) -> ApiError {
    use serde_json::error::Category;
    let path = e.path().to_string();
    let inner = e.into_inner();
    match inner.classify() {
        Category::Data => {
            let at = if path == "." {
                String::new()
            } else {
                format!(" at {path}")
            };
            ApiError::new(ErrorKind::Invalid, format!("{what}{at}: {inner}"))
        }
        _ => ApiError::new(
            ErrorKind::BadRequest,
            format!("{what}: malformed JSON: {inner}"),
        ),
    }
}

fn from_value<T: DeserializeOwned>(value: serde_json::Value, what: &str) -> ApiResult<T> {
    serde_path_to_error::deserialize(value).map_err(|e| json_error(e, what))
}

fn query<T>(q: Result<Query<T>, QueryRejection>) -> ApiResult<T> {
    q.map(|Query(v)| v)
        .map_err(|e| ApiError::new(ErrorKind::BadRequest, format!("query: {}", e.body_text())))
}

/// Whether a body of this Content-Type is read as JSON: JSON itself, none, or
/// curl's `-d` default (so that `curl -d '{...}'` works without a header).
fn is_json_type(content_type: Option<&str>) -> bool {
    match content_type {
        None => true,
        Some(t) => {
            let t = t
                .split(';')
                .next()
                .unwrap_or("")
                .trim()
                .to_ascii_lowercase();
            t == "application/json"
                || (t.starts_with("application/") && t.ends_with("+json"))
                || t == "application/x-www-form-urlencoded"
        }
    }
}

fn content_type(headers: &HeaderMap) -> Option<&str> {
    headers
        .get(header::CONTENT_TYPE)
        .map(|v| v.to_str().unwrap_or("?"))
}

fn require_json(headers: &HeaderMap) -> ApiResult<()> {
    let t = content_type(headers);
    if is_json_type(t) {
        return Ok(());
    }
    Err(ApiError::new(
        ErrorKind::UnsupportedMediaType,
        format!(
            "Content-Type {:?} is not accepted here; send application/json",
            t.unwrap_or("")
        ),
    ))
}

#[utoipa::path(get, path = "/healthz", tag = "operations",
    responses((status = 200, description = "The process is alive", body = StatusBody)))]
async fn healthz() -> Json<StatusBody> {
    Json(StatusBody { status: "ok" })
}

#[utoipa::path(get, path = "/readyz", tag = "operations",
    responses((status = 200, description = "The store answers and the server takes work", body = StatusBody),
        (status = 503, description = "Shutting down", body = ErrorBody)))]
async fn readyz(State(service): State<Service>) -> ApiResult<Json<StatusBody>> {
    service.ready().await?;
    Ok(Json(StatusBody { status: "ready" }))
}

// ---- worlds ----

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct SdfQuery {
    name: Option<String>,
    start: Option<String>,
    goal: Option<String>,
    poses: Option<String>,
}

fn parse_point(text: &str, what: &str) -> ApiResult<Point> {
    let parts: Vec<&str> = text.split(',').collect();
    let nums: Vec<f64> = parts
        .iter()
        .filter_map(|p| p.trim().parse::<f64>().ok())
        .filter(|v| v.is_finite())
        .collect();
    if parts.len() != 2 || nums.len() != 2 {
        return Err(ApiError::new(
            ErrorKind::BadRequest,
            format!("{what} {text:?} must be \"x,y\" with two finite numbers"),
        ));
    }
    Ok([nums[0], nums[1]])
}

#[utoipa::path(post, path = "/v1/worlds", tag = "worlds",
    request_body(description = "A world as JSON, or a Gazebo SDF world as XML (then name, start, goal and poses may be given in the query)",
        content((World = "application/json"), (String = "application/xml"))),
    params(("name" = Option<String>, Query, description = "SDF only: the world's name (its id)"),
        ("start" = Option<String>, Query, description = "SDF only: start as x,y"),
        ("goal" = Option<String>, Query, description = "SDF only: goal as x,y"),
        ("poses" = Option<String>, Query, description = "SDF only: state (default) or model")),
    responses((status = 201, description = "Stored", body = super::WorldEntry),
        (status = 200, description = "The same world was already stored", body = super::WorldEntry),
        (status = 400, description = "Malformed JSON or query", body = ErrorBody), (status = 401, description = "Token missing or wrong", body = ErrorBody), (status = 409, description = "A different world has that name", body = ErrorBody),
        (status = 413, description = "Body over the limit", body = ErrorBody), (status = 415, description = "Neither JSON nor XML", body = ErrorBody), (status = 422, description = "Invalid world or SDF", body = ErrorBody)),
    security((), ("bearer" = [])))]
async fn create_world(
    State(service): State<Service>,
    headers: HeaderMap,
    q: Result<Query<SdfQuery>, QueryRejection>,
    bytes: Result<Bytes, BytesRejection>,
) -> ApiResult<Response> {
    let bytes = body(bytes, &service)?;
    let q = query(q)?;
    let ct = content_type(&headers).map(|t| t.to_ascii_lowercase());
    let is_xml = ct
        .as_deref()
        .is_some_and(|t| t.starts_with("application/xml") || t.starts_with("text/xml"));
    let world: World = if is_xml {
        let text = std::str::from_utf8(&bytes).map_err(|e| {
            ApiError::new(
                ErrorKind::BadRequest,
                format!("the SDF body is not UTF-8: {e}"),
            )
        })?;
        let options = SdfImport {
            name: q.name,
            start: q.start.map(|s| parse_point(&s, "start")).transpose()?,
            goal: q.goal.map(|s| parse_point(&s, "goal")).transpose()?,
            poses: q.poses,
        };
        service.import_sdf(text, &options)?
    } else if is_json_type(ct.as_deref()) {
        if q.name.is_some() || q.start.is_some() || q.goal.is_some() || q.poses.is_some() {
            return Err(ApiError::new(
                ErrorKind::BadRequest,
                "name, start, goal and poses are SDF import options; a JSON world carries its own",
            ));
        }
        parse_json(&bytes, "world")?
    } else {
        return Err(ApiError::new(
            ErrorKind::UnsupportedMediaType,
            format!(
                "Content-Type {:?} is not accepted; send a world as application/json or a \
                 Gazebo SDF world as application/xml",
                ct.unwrap_or_default()
            ),
        ));
    };
    let (created, entry) = service.create_world(world).await?;
    let status = if created {
        StatusCode::CREATED
    } else {
        StatusCode::OK
    };
    let location = format!("/v1/worlds/{}", entry.id);
    Ok((status, [(header::LOCATION, location)], Json(entry)).into_response())
}

#[utoipa::path(get, path = "/v1/worlds", tag = "worlds",
    responses((status = 200, description = "Built-in worlds, then stored ones", body = WorldList)))]
async fn list_worlds(State(service): State<Service>) -> ApiResult<Json<WorldList>> {
    Ok(Json(WorldList {
        worlds: service.worlds().await?,
    }))
}

#[utoipa::path(get, path = "/v1/worlds/{id}", tag = "worlds",
    params(("id" = String, Path, description = "World id")),
    responses((status = 200, description = "The world", body = super::WorldEntry), (status = 404, description = "No such world", body = ErrorBody)))]
async fn get_world(
    State(service): State<Service>,
    Path(id): Path<String>,
) -> ApiResult<Json<super::WorldEntry>> {
    Ok(Json(service.world(&id).await?))
}

// ---- experiments ----

#[utoipa::path(post, path = "/v1/experiments", tag = "experiments",
    request_body(content = ExperimentSpec, content_type = "application/json"),
    responses((status = 202, description = "Stored with all its runs queued; Location names it", body = Submitted),
        (status = 400, description = "Malformed JSON", body = ErrorBody), (status = 401, description = "Token missing or wrong", body = ErrorBody), (status = 413, description = "Body over the limit", body = ErrorBody),
        (status = 422, description = "Invalid job: unknown world or planner, bad parameter, too many runs", body = ErrorBody), (status = 429, description = "Queue full", body = ErrorBody), (status = 503, description = "Shutting down", body = ErrorBody)),
    security((), ("bearer" = [])))]
async fn submit_experiment(
    State(service): State<Service>,
    headers: HeaderMap,
    bytes: Result<Bytes, BytesRejection>,
) -> ApiResult<Response> {
    let bytes = body(bytes, &service)?;
    require_json(&headers)?;
    let spec: ExperimentSpec = parse_json(&bytes, "experiment")?;
    let view = service.submit(spec).await?;
    let location = format!("/v1/experiments/{}", view.id);
    Ok((
        StatusCode::ACCEPTED,
        [(header::LOCATION, location)],
        Json(Submitted {
            id: view.id,
            status: view.status,
            progress: view.progress,
        }),
    )
        .into_response())
}

#[utoipa::path(get, path = "/v1/experiments", tag = "experiments",
    responses((status = 200, description = "Every experiment, newest first", body = ExperimentList)))]
async fn list_experiments(State(service): State<Service>) -> ApiResult<Json<ExperimentList>> {
    Ok(Json(ExperimentList {
        experiments: service.experiments().await?,
    }))
}

#[utoipa::path(get, path = "/v1/experiments/{id}", tag = "experiments", params(("id" = String, Path, description = "Experiment id")),
    responses((status = 200, description = "Status, progress and spec", body = super::ExperimentView), (status = 404, description = "No such experiment", body = ErrorBody)))]
async fn get_experiment(
    State(service): State<Service>,
    Path(id): Path<String>,
) -> ApiResult<Json<super::ExperimentView>> {
    Ok(Json(service.experiment(&id).await?))
}

#[utoipa::path(delete, path = "/v1/experiments/{id}", tag = "experiments", params(("id" = String, Path, description = "Experiment id")),
    responses((status = 200, description = "Cancelled", body = super::ExperimentView), (status = 401, description = "Token missing or wrong", body = ErrorBody),
        (status = 404, description = "No such experiment", body = ErrorBody), (status = 409, description = "Already finished or cancelled", body = ErrorBody)),
    security((), ("bearer" = [])))]
async fn cancel_experiment(
    State(service): State<Service>,
    Path(id): Path<String>,
) -> ApiResult<Json<super::ExperimentView>> {
    Ok(Json(service.cancel(&id).await?))
}

#[utoipa::path(get, path = "/v1/experiments/{id}/events", tag = "experiments", params(("id" = String, Path, description = "Experiment id")),
    responses((status = 200, description = "Server-sent events: `progress` with the experiment each time a run finishes, then `end`", content_type = "text/event-stream", body = super::ExperimentView),
        (status = 404, description = "No such experiment", body = ErrorBody)))]
async fn experiment_events(
    State(service): State<Service>,
    Path(id): Path<String>,
) -> ApiResult<Response> {
    let stream = service.watch(&id).await?.map(|view| {
        let event = Event::default()
            .event(if view.is_final() { "end" } else { "progress" })
            .json_data(&view)
            .expect("views serialise");
        Ok::<_, Infallible>(event)
    });
    Ok(Sse::new(stream)
        .keep_alive(KeepAlive::default())
        .into_response())
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RunsQuery {
    world: Option<String>,
    planner: Option<String>,
    limit: Option<u32>,
    cursor: Option<String>,
    include: Option<String>,
}

#[utoipa::path(get, path = "/v1/experiments/{id}/runs", tag = "results",
    params(("id" = String, Path, description = "Experiment id"), ("world" = Option<String>, Query, description = "Only this world"),
        ("planner" = Option<String>, Query, description = "Only this planner"),
        ("limit" = Option<u32>, Query, description = "Page size, 1 to 1000 (default 100)"),
        ("cursor" = Option<String>, Query, description = "The previous page's next"),
        ("include" = Option<String>, Query, description = "trajectory: include executed trajectories")),
    responses((status = 200, description = "One page of finished runs in plan order", body = RunPageBody),
        (status = 400, description = "Bad query", body = ErrorBody), (status = 404, description = "No such experiment", body = ErrorBody)))]
async fn list_runs(
    State(service): State<Service>,
    Path(id): Path<String>,
    q: Result<Query<RunsQuery>, QueryRejection>,
) -> ApiResult<Json<RunPageBody>> {
    let q = query(q)?;
    let trajectory = match q.include.as_deref() {
        None | Some("") => false,
        Some("trajectory") => true,
        Some(other) => {
            return Err(ApiError::new(
                ErrorKind::BadRequest,
                format!("include {other:?} must be \"trajectory\""),
            ))
        }
    };
    let page = service
        .runs(
            &id,
            q.world,
            q.planner,
            q.limit,
            q.cursor.as_deref(),
            trajectory,
        )
        .await?;
    Ok(Json(RunPageBody {
        runs: page.runs,
        next: page.next,
    }))
}

/// The CSV columns of one run.
const CSV_HEADER: [&str; 22] = [
    "world",
    "planner",
    "run_index",
    "seed",
    "outcome",
    "paper_length",
    "paper_smoothness",
    "paper_safety",
    "exact_length",
    "exact_smoothness",
    "exact_max_turn",
    "exact_clearance",
    "exact_margin",
    "trajectory_length",
    "trajectory_clearance",
    "oracle_length",
    "length_ratio",
    "sim_time_s",
    "wall_ms",
    "decisions",
    "replans",
    "turning_points",
];

fn csv_row(r: &RunRecord) -> Vec<String> {
    let f = |v: Option<f64>| v.map(|x| x.to_string()).unwrap_or_default();
    vec![
        r.world.clone(),
        r.planner.clone(),
        r.run_index.to_string(),
        r.seed.to_string(),
        r.outcome.name().to_string(),
        f(r.paper.map(|m| m.length)),
        f(r.paper.map(|m| m.smoothness)),
        f(r.paper.and_then(|m| m.safety)),
        f(r.exact.map(|m| m.length)),
        f(r.exact.map(|m| m.smoothness)),
        f(r.exact.map(|m| m.max_turn)),
        f(r.exact.map(|m| m.clearance)),
        f(r.exact.map(|m| m.margin)),
        f(r.trajectory_exact.map(|m| m.length)),
        f(r.trajectory_exact.map(|m| m.clearance)),
        f(r.oracle_length),
        f(r.length_ratio),
        r.sim_time_s.to_string(),
        r.wall_ms.to_string(),
        r.stats.planner.decisions.to_string(),
        r.stats.planner.replans.to_string(),
        r.path.len().to_string(),
    ]
}

#[utoipa::path(get, path = "/v1/experiments/{id}/runs.csv", tag = "results", params(("id" = String, Path, description = "Experiment id")),
    responses((status = 200, description = "Every finished run, one CSV row each", content_type = "text/csv", body = String),
        (status = 404, description = "No such experiment", body = ErrorBody)))]
async fn runs_csv(State(service): State<Service>, Path(id): Path<String>) -> ApiResult<Response> {
    let runs = service.all_runs(&id).await?;
    let mut w = csv::Writer::from_writer(Vec::new());
    let write = |w: &mut csv::Writer<Vec<u8>>| -> Result<(), csv::Error> {
        w.write_record(CSV_HEADER)?;
        for r in &runs {
            w.write_record(csv_row(r))?;
        }
        w.flush()?;
        Ok(())
    };
    write(&mut w).map_err(|e| ApiError::new(ErrorKind::Internal, format!("CSV: {e}")))?;
    let bytes = w
        .into_inner()
        .map_err(|e| ApiError::new(ErrorKind::Internal, format!("CSV: {e}")))?;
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

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct SummaryQuery {
    metrics: Option<String>,
    reference: Option<String>,
}

#[utoipa::path(get, path = "/v1/experiments/{id}/pareto", tag = "results",
    params(("id" = String, Path, description = "Experiment id"), ("metrics" = Option<String>, Query, description = "paper (default) or exact")),
    responses((status = 200, description = "Per (world, planner): front, best run, its solution and path", body = ParetoBody),
        (status = 400, description = "Bad query", body = ErrorBody), (status = 404, description = "No such experiment", body = ErrorBody)))]
async fn pareto(
    State(service): State<Service>,
    Path(id): Path<String>,
    q: Result<Query<SummaryQuery>, QueryRejection>,
) -> ApiResult<Json<ParetoBody>> {
    let q = query(q)?;
    if q.reference.is_some() {
        return Err(ApiError::new(
            ErrorKind::BadRequest,
            "reference is a t-test option; the Pareto front takes only metrics",
        ));
    }
    let fronts = service.pareto(&id, q.metrics.as_deref()).await?;
    let metrics = q.metrics.unwrap_or_else(|| "paper".into());
    Ok(Json(ParetoBody { metrics, fronts }))
}

#[utoipa::path(get, path = "/v1/experiments/{id}/ttests", tag = "results",
    params(("id" = String, Path, description = "Experiment id"), ("metrics" = Option<String>, Query, description = "paper (default) or exact"),
        ("reference" = Option<String>, Query, description = "The reference planner (default psofs if it ran, else the first)")),
    responses((status = 200, description = "Student, Welch and paired t-tests per world, metric and opponent", body = TTests),
        (status = 400, description = "Bad query", body = ErrorBody), (status = 404, description = "No such experiment", body = ErrorBody)))]
async fn ttests(
    State(service): State<Service>,
    Path(id): Path<String>,
    q: Result<Query<SummaryQuery>, QueryRejection>,
) -> ApiResult<Json<crate::experiment::TTests>> {
    let q = query(q)?;
    Ok(Json(
        service
            .ttests(&id, q.metrics.as_deref(), q.reference.as_deref())
            .await?,
    ))
}

// ---- plots ----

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
async fn world_map(State(service): State<Service>, Path(id): Path<String>) -> ApiResult<Response> {
    Ok(svg(service.map_svg(&id).await?))
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct PlotQuery {
    world: Option<String>,
    planner: Option<String>,
    metric: Option<String>,
    metrics: Option<String>,
    trajectory: Option<String>,
}

fn need(v: Option<String>, plot: &str, what: &str) -> ApiResult<String> {
    v.filter(|s| !s.is_empty())
        .ok_or_else(|| ApiError::new(ErrorKind::BadRequest, format!("{plot} needs ?{what}=")))
}

#[utoipa::path(get, path = "/v1/experiments/{id}/plots/paths.svg", tag = "plots",
    params(("id" = String, Path, description = "Experiment id"),
        ("world" = String, Query, description = "World id"),
        ("planner" = Option<String>, Query, description = "Only this planner"),
        ("trajectory" = Option<String>, Query, description = "1: executed trajectories instead of turning points"),
        ("metrics" = Option<String>, Query, description = "Which set picks the best paths: paper (default) or exact")),
    responses((status = 200, description = "Every run faint, each planner's best bold", content_type = "image/svg+xml", body = String),
        (status = 400, description = "Bad query", body = ErrorBody), (status = 404, description = "No such experiment, world or planner, or no runs yet", body = ErrorBody)))]
async fn paths_plot(
    State(service): State<Service>,
    Path(id): Path<String>,
    q: Result<Query<PlotQuery>, QueryRejection>,
) -> ApiResult<Response> {
    let q = query(q)?;
    let trajectory = match q.trajectory.as_deref() {
        None | Some("") | Some("0") | Some("false") => false,
        Some("1") | Some("true") => true,
        Some(other) => {
            return Err(ApiError::new(
                ErrorKind::BadRequest,
                format!("trajectory {other:?} must be 1 or 0"),
            ))
        }
    };
    let request = super::PlotRequest::Paths {
        world: need(q.world, "paths.svg", "world")?,
        planner: q.planner.filter(|p| !p.is_empty()),
        trajectory,
    };
    Ok(svg(service
        .plot_svg(&id, request, q.metrics.as_deref())
        .await?))
}

#[utoipa::path(get, path = "/v1/experiments/{id}/plots/pareto.svg", tag = "plots",
    params(("id" = String, Path, description = "Experiment id"),
        ("world" = String, Query, description = "World id"),
        ("planner" = String, Query, description = "Planner"),
        ("metrics" = Option<String>, Query, description = "paper (default) or exact")),
    responses((status = 200, description = "Length-smoothness, smoothness-safety and length-safety, runs numbered, front and best marked", content_type = "image/svg+xml", body = String),
        (status = 400, description = "Bad query", body = ErrorBody), (status = 404, description = "No such experiment, world or planner, or no runs yet", body = ErrorBody)))]
async fn pareto_plot(
    State(service): State<Service>,
    Path(id): Path<String>,
    q: Result<Query<PlotQuery>, QueryRejection>,
) -> ApiResult<Response> {
    let q = query(q)?;
    let request = super::PlotRequest::Pareto {
        world: need(q.world, "pareto.svg", "world")?,
        planner: need(q.planner, "pareto.svg", "planner")?,
    };
    Ok(svg(service
        .plot_svg(&id, request, q.metrics.as_deref())
        .await?))
}

#[utoipa::path(get, path = "/v1/experiments/{id}/plots/metrics.svg", tag = "plots",
    params(("id" = String, Path, description = "Experiment id"),
        ("world" = String, Query, description = "World id"),
        ("metric" = String, Query, description = "length, smoothness or safety"),
        ("metrics" = Option<String>, Query, description = "paper (default) or exact")),
    responses((status = 200, description = "Box plots per planner; the oracle length as a line on the length plot", content_type = "image/svg+xml", body = String),
        (status = 400, description = "Bad query", body = ErrorBody), (status = 404, description = "No such experiment or world, or no runs yet", body = ErrorBody)))]
async fn metrics_plot(
    State(service): State<Service>,
    Path(id): Path<String>,
    q: Result<Query<PlotQuery>, QueryRejection>,
) -> ApiResult<Response> {
    let q = query(q)?;
    let request = super::PlotRequest::Metrics {
        world: need(q.world, "metrics.svg", "world")?,
        metric: need(q.metric, "metrics.svg", "metric")?,
    };
    Ok(svg(service
        .plot_svg(&id, request, q.metrics.as_deref())
        .await?))
}

// ---- planning ----

fn world_ref(value: serde_json::Value) -> ApiResult<WorldRef> {
    match value {
        serde_json::Value::String(id) => Ok(WorldRef::Id(id)),
        v @ serde_json::Value::Object(_) => Ok(WorldRef::Inline(Box::new(from_value(v, "world")?))),
        _ => Err(ApiError::new(
            ErrorKind::Invalid,
            "world must be a world id (a string) or a world object",
        )),
    }
}

/// `POST /v1/plan`: one run now.
#[derive(Deserialize, utoipa::ToSchema)]
#[serde(deny_unknown_fields)]
pub struct PlanBody {
    /// A world id, or a world object.
    world: serde_json::Value,
    #[serde(default = "default_planner")]
    planner: String,
    #[serde(default = "default_seed")]
    seed: u64,
    #[serde(default)]
    run_index: u32,
    #[schema(value_type = Option<[f64; 2]>)]
    start: Option<Point>,
    #[schema(value_type = Option<[f64; 2]>)]
    goal: Option<Point>,
    #[serde(default)]
    params: Params,
    #[serde(default = "default_true")]
    trajectory: bool,
}

fn default_planner() -> String {
    "psofs".into()
}

fn default_seed() -> u64 {
    1
}

fn default_true() -> bool {
    true
}

#[utoipa::path(post, path = "/v1/plan", tag = "planning",
    request_body(content = PlanBody, content_type = "application/json"),
    responses((status = 200, description = "One run, as pathlab run prints it", body = RunRecord),
        (status = 400, description = "Malformed JSON", body = ErrorBody), (status = 401, description = "Token missing or wrong", body = ErrorBody), (status = 404, description = "No such world", body = ErrorBody), (status = 422, description = "Invalid world, planner or parameter", body = ErrorBody),
        (status = 429, description = "Too many plans computing", body = ErrorBody)),
    security((), ("bearer" = [])))]
async fn plan(
    State(service): State<Service>,
    headers: HeaderMap,
    bytes: Result<Bytes, BytesRejection>,
) -> ApiResult<Json<RunRecord>> {
    let bytes = body(bytes, &service)?;
    require_json(&headers)?;
    let b: PlanBody = parse_json(&bytes, "plan")?;
    let mut record = service
        .plan(PlanRequest {
            world: world_ref(b.world)?,
            planner: b.planner,
            seed: b.seed,
            run_index: b.run_index,
            start: b.start,
            goal: b.goal,
            params: b.params,
        })
        .await?;
    if !b.trajectory {
        record.trajectory.clear();
    }
    Ok(Json(record))
}

/// `POST /v1/evaluate`: score a path.
#[derive(Deserialize, utoipa::ToSchema)]
#[serde(deny_unknown_fields)]
pub struct EvaluateBody {
    /// A world id, or a world object.
    world: serde_json::Value,
    #[schema(value_type = Vec<[f64; 2]>)]
    path: Vec<Point>,
}

#[utoipa::path(post, path = "/v1/evaluate", tag = "planning",
    request_body(content = EvaluateBody, content_type = "application/json"),
    responses((status = 200, description = "Both metric sets", body = Metrics),
        (status = 400, description = "Malformed JSON", body = ErrorBody), (status = 404, description = "No such world", body = ErrorBody), (status = 422, description = "Invalid path or world", body = ErrorBody)),
    security((), ("bearer" = [])))]
async fn evaluate(
    State(service): State<Service>,
    headers: HeaderMap,
    bytes: Result<Bytes, BytesRejection>,
) -> ApiResult<Json<crate::metrics::Metrics>> {
    let bytes = body(bytes, &service)?;
    require_json(&headers)?;
    let b: EvaluateBody = parse_json(&bytes, "evaluate")?;
    Ok(Json(service.evaluate(world_ref(b.world)?, b.path).await?))
}
