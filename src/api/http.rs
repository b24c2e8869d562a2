//! The REST edge (axum): routes under `/v1`, JSON in and out, errors as
//! `{"error": {"code", "message"}}`. Bodies are read as bytes and parsed here, so
//! that every parse failure gets this API's error shape and names the field
//! (`serde_path_to_error`): malformed JSON is 400, JSON of the wrong shape 422.

use super::{ApiError, ErrorKind, PlanRequest, SdfImport, Service, WorldRef};
use crate::geometry::Point;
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
        .route("/v1/experiments/{id}/plots/{plot}", get(plot))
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
        let body = json!({"error": {"code": self.kind.code(), "message": self.message}});
        let mut response = (status, Json(body)).into_response();
        if self.kind == ErrorKind::Unauthorized {
            response
                .headers_mut()
                .insert(header::WWW_AUTHENTICATE, HeaderValue::from_static("Bearer"));
        }
        response
    }
}

type ApiResult<T> = Result<T, ApiError>;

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

async fn healthz() -> Json<serde_json::Value> {
    Json(json!({"status": "ok"}))
}

async fn readyz(State(service): State<Service>) -> ApiResult<Json<serde_json::Value>> {
    service.ready().await?;
    Ok(Json(json!({"status": "ready"})))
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

async fn list_worlds(State(service): State<Service>) -> ApiResult<Json<serde_json::Value>> {
    Ok(Json(json!({"worlds": service.worlds().await?})))
}

async fn get_world(
    State(service): State<Service>,
    Path(id): Path<String>,
) -> ApiResult<Json<super::WorldEntry>> {
    Ok(Json(service.world(&id).await?))
}

// ---- experiments ----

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
        Json(json!({"id": view.id, "status": view.status, "progress": view.progress})),
    )
        .into_response())
}

async fn list_experiments(State(service): State<Service>) -> ApiResult<Json<serde_json::Value>> {
    Ok(Json(json!({"experiments": service.experiments().await?})))
}

async fn get_experiment(
    State(service): State<Service>,
    Path(id): Path<String>,
) -> ApiResult<Json<super::ExperimentView>> {
    Ok(Json(service.experiment(&id).await?))
}

async fn cancel_experiment(
    State(service): State<Service>,
    Path(id): Path<String>,
) -> ApiResult<Json<super::ExperimentView>> {
    Ok(Json(service.cancel(&id).await?))
}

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

async fn list_runs(
    State(service): State<Service>,
    Path(id): Path<String>,
    q: Result<Query<RunsQuery>, QueryRejection>,
) -> ApiResult<Json<serde_json::Value>> {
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
    Ok(Json(json!({"runs": page.runs, "next": page.next})))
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

async fn pareto(
    State(service): State<Service>,
    Path(id): Path<String>,
    q: Result<Query<SummaryQuery>, QueryRejection>,
) -> ApiResult<Json<serde_json::Value>> {
    let q = query(q)?;
    if q.reference.is_some() {
        return Err(ApiError::new(
            ErrorKind::BadRequest,
            "reference is a t-test option; the Pareto front takes only metrics",
        ));
    }
    let fronts = service.pareto(&id, q.metrics.as_deref()).await?;
    let metrics = q.metrics.unwrap_or_else(|| "paper".into());
    Ok(Json(json!({"metrics": metrics, "fronts": fronts})))
}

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

async fn plot(
    State(service): State<Service>,
    Path((id, name)): Path<(String, String)>,
    q: Result<Query<PlotQuery>, QueryRejection>,
) -> ApiResult<Response> {
    let q = query(q)?;
    let need = |v: Option<String>, what: &str| {
        v.filter(|s| !s.is_empty())
            .ok_or_else(|| ApiError::new(ErrorKind::BadRequest, format!("{name} needs ?{what}=")))
    };
    let world = need(q.world, "world")?;
    let request = match name.as_str() {
        "paths.svg" => super::PlotRequest::Paths {
            world,
            planner: q.planner.filter(|p| !p.is_empty()),
            trajectory: match q.trajectory.as_deref() {
                None | Some("") | Some("0") | Some("false") => false,
                Some("1") | Some("true") => true,
                Some(other) => {
                    return Err(ApiError::new(
                        ErrorKind::BadRequest,
                        format!("trajectory {other:?} must be 1 or 0"),
                    ))
                }
            },
        },
        "pareto.svg" => super::PlotRequest::Pareto {
            world,
            planner: need(q.planner, "planner")?,
        },
        "metrics.svg" => super::PlotRequest::Metrics {
            world,
            metric: need(q.metric, "metric")?,
        },
        other => {
            return Err(ApiError::new(
                ErrorKind::NotFound,
                format!("no plot {other:?}; the plots are paths.svg, pareto.svg and metrics.svg"),
            ))
        }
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

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct PlanBody {
    world: serde_json::Value,
    #[serde(default = "default_planner")]
    planner: String,
    #[serde(default = "default_seed")]
    seed: u64,
    #[serde(default)]
    run_index: u32,
    start: Option<Point>,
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

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct EvaluateBody {
    world: serde_json::Value,
    path: Vec<Point>,
}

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
