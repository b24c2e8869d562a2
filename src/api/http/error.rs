//! Errors as HTTP responses: `{"error": {"code", "message"}}` with the status of
//! the error's kind. The request id lives here too: every response carries
//! `x-request-id`, every log line of a request carries it, and an internal error
//! is logged in full under it while the client gets a generic message with the id.

use crate::api::error::new_request_id;
use crate::api::{ApiError, ErrorKind};
use axum::extract::Request;
use axum::http::{header, HeaderName, HeaderValue, StatusCode};
use axum::middleware::Next;
use axum::response::{IntoResponse, Response};
use axum::Json;
use tracing::Instrument as _;

/// The request id header.
pub(crate) const REQUEST_ID: HeaderName = HeaderName::from_static("x-request-id");

tokio::task_local! {
    static CURRENT_REQUEST: String;
}

/// `{"error": {"code", "message"}}`.
#[derive(serde::Serialize, utoipa::ToSchema)]
pub struct ErrorBody {
    error: ErrorDetail,
}

/// An error's code and message.
#[derive(serde::Serialize, utoipa::ToSchema)]
pub struct ErrorDetail {
    /// What kind of error.
    #[schema(value_type = ErrorCode)]
    code: String,
    /// What was wrong, naming the field, parameter or limit.
    message: String,
}

/// The schema of the error codes: every [`ErrorKind`]'s code, and the router's
/// own `method_not_allowed`.
struct ErrorCode;

/// The code of a 405, which no [`ErrorKind`] stands for (the router answers it).
pub(super) const METHOD_NOT_ALLOWED: &str = "method_not_allowed";

impl utoipa::PartialSchema for ErrorCode {
    fn schema() -> utoipa::openapi::RefOr<utoipa::openapi::schema::Schema> {
        use utoipa::openapi::schema::{ObjectBuilder, Type};
        let codes = ErrorKind::ALL
            .iter()
            .map(|k| k.code())
            .chain([METHOD_NOT_ALLOWED]);
        ObjectBuilder::new()
            .schema_type(Type::String)
            .enum_values(Some(codes))
            .into()
    }
}

impl utoipa::ToSchema for ErrorCode {
    fn name() -> std::borrow::Cow<'static, str> {
        "ErrorCode".into()
    }
}

/// The HTTP status of an error kind.
pub(crate) fn status(kind: ErrorKind) -> StatusCode {
    match kind {
        ErrorKind::BadRequest => StatusCode::BAD_REQUEST,
        ErrorKind::Unauthorized => StatusCode::UNAUTHORIZED,
        ErrorKind::NotFound => StatusCode::NOT_FOUND,
        ErrorKind::Conflict => StatusCode::CONFLICT,
        ErrorKind::TooLarge => StatusCode::PAYLOAD_TOO_LARGE,
        ErrorKind::UnsupportedMediaType => StatusCode::UNSUPPORTED_MEDIA_TYPE,
        ErrorKind::Invalid => StatusCode::UNPROCESSABLE_ENTITY,
        ErrorKind::QueueFull => StatusCode::TOO_MANY_REQUESTS,
        ErrorKind::InsufficientStorage => StatusCode::INSUFFICIENT_STORAGE,
        ErrorKind::Unavailable => StatusCode::SERVICE_UNAVAILABLE,
        ErrorKind::Internal => StatusCode::INTERNAL_SERVER_ERROR,
    }
}

/// An error body with a code that is not an [`ErrorKind`] (405).
pub(crate) fn error_response(status: StatusCode, code: &str, message: String) -> Response {
    let body = ErrorBody {
        error: ErrorDetail {
            code: code.to_string(),
            message,
        },
    };
    (status, Json(body)).into_response()
}

impl IntoResponse for ApiError {
    fn into_response(self) -> Response {
        let id = CURRENT_REQUEST
            .try_with(Clone::clone)
            .unwrap_or_else(|_| new_request_id());
        if self.kind == ErrorKind::Internal {
            tracing::error!(request_id = %id, detail = %self.message, "internal error");
        }
        let mut response = error_response(
            status(self.kind),
            self.kind.code(),
            self.public_message(&id),
        );
        if self.kind == ErrorKind::TooLarge {
            // The rest of the body is never read, so this connection cannot carry
            // another request; say so, or a client may reuse it and fail.
            response
                .headers_mut()
                .insert(header::CONNECTION, HeaderValue::from_static("close"));
        }
        if let Some(seconds) = self.retry_after {
            response
                .headers_mut()
                .insert(header::RETRY_AFTER, HeaderValue::from(seconds));
        }
        if self.kind == ErrorKind::Unauthorized {
            response
                .headers_mut()
                .insert(header::WWW_AUTHENTICATE, HeaderValue::from_static("Bearer"));
        }
        response
    }
}

/// Gives every request an id (the client's `x-request-id` if it is sane, else a
/// new one), runs the request in a span that carries it, and returns it on the
/// response.
pub(crate) async fn request_id(request: Request, next: Next) -> Response {
    let id = request
        .headers()
        .get(&REQUEST_ID)
        .and_then(|v| v.to_str().ok())
        .filter(|v| {
            (1..=128).contains(&v.len())
                && v.bytes()
                    .all(|b| b.is_ascii_alphanumeric() || b"-_.:".contains(&b))
        })
        .map_or_else(new_request_id, str::to_string);
    let span = tracing::info_span!("request", request_id = %id);
    let mut response = CURRENT_REQUEST
        .scope(id.clone(), next.run(request).instrument(span))
        .await;
    if let Ok(v) = HeaderValue::from_str(&id) {
        response.headers_mut().insert(REQUEST_ID, v);
    }
    response
}
