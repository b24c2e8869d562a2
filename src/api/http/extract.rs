//! The REST edge's extractors: every way a request can fail to parse becomes an
//! [`ApiError`] in this API's error shape, naming the field or parameter.
//!
//! * [`Json`]: a JSON body (Content-Type checked, size limit named, field paths via
//!   `serde_path_to_error`): malformed JSON is 400, JSON of the wrong shape 422.
//! * [`Query`]: query parameters into a struct with `deny_unknown_fields`, so an
//!   unknown or repeated parameter is refused (400) by name.
//! * [`Path`]: path parameters.
//! * [`multipart_parts`]: the named parts of a `multipart/form-data` upload.

use crate::api::{ApiError, ErrorKind, Service};
use axum::body::Bytes;
use axum::extract::{FromRequest, FromRequestParts, Multipart, Request};
use axum::http::request::Parts;
use axum::http::{header, HeaderMap, StatusCode};
use serde::de::DeserializeOwned;
use serde::Deserialize;

/// A JSON request body.
pub(crate) struct Json<T>(pub T);

impl<T: DeserializeOwned> FromRequest<Service> for Json<T> {
    type Rejection = ApiError;

    async fn from_request(req: Request, service: &Service) -> Result<Self, ApiError> {
        let headers = req.headers().clone();
        let bytes = body(req, service).await?;
        require_json(&headers)?;
        Ok(Json(parse_json(&bytes, "body")?))
    }
}

/// The body's bytes, or the limit in the error when it is too large.
pub(crate) async fn body(req: Request, service: &Service) -> Result<Bytes, ApiError> {
    body_within(req, service.limits.body_bytes).await
}

/// The body's bytes under a route's own limit (which its `DefaultBodyLimit` layer
/// sets; `limit` only names it in the error).
pub(crate) async fn body_within(req: Request, limit: usize) -> Result<Bytes, ApiError> {
    Bytes::from_request(req, &()).await.map_err(|r| {
        if r.status() == StatusCode::PAYLOAD_TOO_LARGE {
            ApiError::new(
                ErrorKind::TooLarge,
                format!("the request body is larger than the limit of {limit} bytes"),
            )
        } else {
            ApiError::bad_request(format!("cannot read the body: {r}"))
        }
    })
}

/// Parses JSON, naming the field on a shape error.
pub(crate) fn parse_json<T: DeserializeOwned>(bytes: &[u8], what: &str) -> Result<T, ApiError> {
    let mut de = serde_json::Deserializer::from_slice(bytes);
    let value: T = serde_path_to_error::deserialize(&mut de).map_err(|e| json_error(e, what))?;
    de.end()
        .map_err(|e| ApiError::bad_request(format!("{what}: malformed JSON: {e}")))?;
    Ok(value)
}

/// A value inside an already parsed body (e.g. an inline world), with its path.
pub(crate) fn from_value<T: DeserializeOwned>(
    value: serde_json::Value,
    what: &str,
) -> Result<T, ApiError> {
    serde_path_to_error::deserialize(value).map_err(|e| json_error(e, what))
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
            ApiError::invalid(format!("{what}{at}: {inner}"))
        }
        _ => ApiError::bad_request(format!("{what}: malformed JSON: {inner}")),
    }
}

/// Whether a body of this Content-Type is read as JSON: JSON itself, none, or
/// curl's `-d` default (so that `curl -d '{...}'` works without a header).
pub(crate) fn is_json_type(content_type: Option<&str>) -> bool {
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

/// The request's Content-Type (`?` if it is not text).
pub(crate) fn content_type(headers: &HeaderMap) -> Option<&str> {
    headers
        .get(header::CONTENT_TYPE)
        .map(|v| v.to_str().unwrap_or("?"))
}

fn require_json(headers: &HeaderMap) -> Result<(), ApiError> {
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

/// Query parameters; `T` denies unknown fields, so every parameter is known.
pub(crate) struct Query<T>(pub T);

impl<T: DeserializeOwned, S: Send + Sync> FromRequestParts<S> for Query<T> {
    type Rejection = ApiError;

    async fn from_request_parts(parts: &mut Parts, _: &S) -> Result<Self, ApiError> {
        axum::extract::Query::<T>::try_from_uri(&parts.uri)
            .map(|axum::extract::Query(v)| Query(v))
            .map_err(|e| {
                let text = e.body_text();
                let text = text
                    .strip_prefix("Failed to deserialize query string: ")
                    .unwrap_or(&text);
                ApiError::bad_request(format!("query parameter {text}"))
            })
    }
}

/// The query of a route that takes no parameters: any parameter is refused.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
pub(crate) struct NoParams {}

/// Path parameters.
pub(crate) struct Path<T>(pub T);

impl<T: DeserializeOwned + Send, S: Send + Sync> FromRequestParts<S> for Path<T> {
    type Rejection = ApiError;

    async fn from_request_parts(parts: &mut Parts, state: &S) -> Result<Self, ApiError> {
        axum::extract::Path::<T>::from_request_parts(parts, state)
            .await
            .map(|axum::extract::Path(v)| Path(v))
            .map_err(|e| ApiError::bad_request(format!("path: {}", e.body_text())))
    }
}

/// A world id in a query: it must look like one (the schema's pattern).
pub(crate) fn world_param(value: Option<String>, name: &str) -> Result<Option<String>, ApiError> {
    match value {
        Some(v) if !crate::api::types::is_world_id(&v) => Err(ApiError::bad_request(format!(
            "query parameter {name}: {v:?} is not a world id (1 to 64 letters, digits, '.', \
             '_' or '-', starting with a letter or digit)"
        ))),
        v => Ok(v),
    }
}

/// A planner in a query: one of the registry's, or an external planner's
/// label.
pub(crate) fn planner_param(value: Option<String>, name: &str) -> Result<Option<String>, ApiError> {
    match value {
        Some(v) if !crate::job::is_planner_label(&v) => Err(ApiError::bad_request(format!(
            "query parameter {name}: {v:?} is not a planner (one of {}) or an external \
             planner's label (1 to 64 letters, digits, '.', '_', '+' or '-')",
            pathlab_core::planners::names()
                .collect::<Vec<_>>()
                .join(", ")
        ))),
        v => Ok(v),
    }
}

/// One part of a multipart upload: its bytes, and the file name it came with.
pub(crate) struct Part {
    pub(crate) bytes: Vec<u8>,
    pub(crate) file_name: Option<String>,
}

/// Whether the Content-Type is `multipart/form-data`.
pub(crate) fn is_multipart(content_type: Option<&str>) -> bool {
    content_type.is_some_and(|t| t.starts_with("multipart/form-data"))
}

/// The parts of a `multipart/form-data` request named `names`, in that
/// order, each at most once (a part of another name is refused by name). On
/// a refusal the rest of the body is read first, so that the connection stays
/// usable for the client's next request. `what` ("the map upload") and
/// `limit` name a body over its route's limit.
pub(crate) async fn multipart_parts(
    request: Request,
    service: &Service,
    names: &[&str],
    what: &str,
    limit: usize,
) -> Result<Vec<Option<Part>>, ApiError> {
    let mut multipart = Multipart::from_request(request, service)
        .await
        .map_err(|e| ApiError::bad_request(format!("multipart body: {}", e.body_text())))?;
    let parts = read_parts(&mut multipart, names, what, limit).await;
    if parts.is_err() {
        while let Ok(Some(field)) = multipart.next_field().await {
            if field.bytes().await.is_err() {
                break;
            }
        }
    }
    parts
}

async fn read_parts(
    multipart: &mut Multipart,
    names: &[&str],
    what: &str,
    limit: usize,
) -> Result<Vec<Option<Part>>, ApiError> {
    let part_error = |e: axum::extract::multipart::MultipartError| {
        if e.status() == StatusCode::PAYLOAD_TOO_LARGE {
            ApiError::new(
                ErrorKind::TooLarge,
                format!("{what} is larger than the limit of {limit} bytes"),
            )
        } else {
            ApiError::bad_request(format!("multipart body: {}", e.body_text()))
        }
    };
    let mut parts: Vec<Option<Part>> = names.iter().map(|_| None).collect();
    while let Some(field) = multipart.next_field().await.map_err(part_error)? {
        let name = field.name().unwrap_or("").to_string();
        let Some(i) = names.iter().position(|n| *n == name) else {
            return Err(ApiError::invalid(format!(
                "multipart part {name:?} is not one of {}",
                names.join(", ")
            )));
        };
        if parts[i].is_some() {
            return Err(ApiError::invalid(format!(
                "multipart part {name:?} is given twice"
            )));
        }
        let file_name = field.file_name().map(str::to_string);
        let bytes = field.bytes().await.map_err(part_error)?.to_vec();
        parts[i] = Some(Part { bytes, file_name });
    }
    Ok(parts)
}
