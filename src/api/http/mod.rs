//! The REST edge (axum): routes under `/v1`, JSON in and out, errors as
//! `{"error": {"code", "message"}}`. Each resource's file owns its routes and
//! handlers; a handler only extracts, calls one [`Service`] method and encodes.
//!
//! * `error`: the error body, `ErrorKind` → HTTP status, request ids.
//! * `extract`: the JSON body, query and path extractors (field paths named).
//! * [`openapi`]: `GET /openapi.json`, the exact contract of every route.
//! * `ops`, `worlds`, `experiments`, `results`, `plots`, `planning`, `maps` (maps
//!   and path queries), `paper`: the routes of each resource; `csv` the run table as CSV; `dashboard` the HTML pages.

pub(crate) mod dashboard;
pub mod error;
pub(crate) mod extract;
pub mod openapi;

mod csv;
mod experiments;
mod maps;
mod ops;
mod paper;
mod planning;
mod plots;
mod results;
mod worlds;

use crate::api::{ApiError, ErrorKind, Service};
use axum::extract::{DefaultBodyLimit, Request, State};
use axum::http::{header, Method, StatusCode};
use axum::middleware::{self, Next};
use axum::response::{IntoResponse, Response};
use axum::Router;

pub use error::{ErrorBody, ErrorDetail};

/// What a handler returns.
type ApiResult<T> = Result<T, ApiError>;

/// Every route, with the service as state.
pub fn router(service: Service) -> Router {
    let limit = service.limits.body_bytes;
    Router::new()
        .merge(ops::router())
        .merge(worlds::router())
        .merge(experiments::router())
        .merge(results::router())
        .merge(plots::router())
        .merge(planning::router())
        .merge(maps::router(service.limits.map_body_bytes))
        .merge(paper::router())
        .merge(openapi::router())
        .merge(dashboard::router())
        .fallback(no_route)
        .method_not_allowed_fallback(no_method)
        .layer(middleware::from_fn_with_state(service.clone(), guard))
        .layer(middleware::from_fn_with_state(
            service.clone(),
            refuse_declared_oversize,
        ))
        .layer(middleware::from_fn_with_state(service.clone(), count))
        .layer(DefaultBodyLimit::max(limit))
        .layer(middleware::from_fn(error::request_id))
        .with_state(service)
}

/// The operations routes alone (`/healthz`, `/readyz`, `/metrics`): what a
/// worker process serves.
pub fn ops_router(service: Service) -> Router {
    Router::new()
        .merge(ops::router())
        .fallback(no_route)
        .method_not_allowed_fallback(no_method)
        .layer(middleware::from_fn(error::request_id))
        .with_state(service)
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

/// A body whose `Content-Length` is over its route's limit is refused at once,
/// before a byte of it is read: hyper sends `100 Continue` only when a handler
/// first reads the body, so a client that asked (`Expect: 100-continue`) gets
/// the 413 instead and never sends it. The connection is closed after the
/// answer (a client that sent without asking may still be writing). A body
/// without a length is held to the same limit as it streams in
/// (`DefaultBodyLimit`).
async fn refuse_declared_oversize(
    State(service): State<Service>,
    request: Request,
    next: Next,
) -> Response {
    let limit = match request.extensions().get::<axum::extract::MatchedPath>() {
        Some(route) if route.as_str() == maps::UPLOAD_ROUTE => service.limits.map_body_bytes,
        _ => service.limits.body_bytes,
    };
    let declared = request
        .headers()
        .get(header::CONTENT_LENGTH)
        .and_then(|v| v.to_str().ok())
        .and_then(|v| v.trim().parse::<u64>().ok());
    match declared {
        Some(length) if length > limit as u64 => {
            let mut response = ApiError::new(
                ErrorKind::TooLarge,
                format!(
                    "the request body (Content-Length {length}) is larger than the limit of \
                     {limit} bytes"
                ),
            )
            .into_response();
            response.headers_mut().insert(
                header::CONNECTION,
                header::HeaderValue::from_static("close"),
            );
            response
        }
        _ => next.run(request).await,
    }
}

/// A request's method as a metrics label: the standard methods by name, any
/// other as `other`, so that a client sending made-up methods cannot add series
/// without bound.
fn method_label(method: &Method) -> &'static str {
    static STANDARD: [Method; 9] = [
        Method::GET,
        Method::HEAD,
        Method::POST,
        Method::PUT,
        Method::DELETE,
        Method::CONNECT,
        Method::OPTIONS,
        Method::TRACE,
        Method::PATCH,
    ];
    STANDARD
        .iter()
        .find(|m| *m == method)
        .map_or("other", |m| m.as_str())
}

/// Counts every request by its matched route (or `unmatched`) and status.
async fn count(State(service): State<Service>, request: Request, next: Next) -> Response {
    let started = std::time::Instant::now();
    let route = request
        .extensions()
        .get::<axum::extract::MatchedPath>()
        .map_or("unmatched", |m| m.as_str())
        .to_string();
    let method = method_label(request.method());
    let response = next.run(request).await;
    service.telemetry().request(
        &route,
        method,
        response.status().as_u16(),
        started.elapsed().as_secs_f64(),
    );
    response
}

async fn no_route(method: Method, uri: axum::http::Uri) -> ApiError {
    ApiError::new(
        ErrorKind::NotFound,
        format!("no route {method} {}", uri.path()),
    )
}

async fn no_method(method: Method, uri: axum::http::Uri) -> Response {
    error::error_response(
        StatusCode::METHOD_NOT_ALLOWED,
        error::METHOD_NOT_ALLOWED,
        format!("{} does not take {method}", uri.path()),
    )
}
