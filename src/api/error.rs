//! The service's error: a kind, which each transport maps to its own status, and a
//! message that names what was wrong. An [`ErrorKind::Internal`] message is for the
//! log only: the transports answer a generic message with a request id instead.

use crate::store::StoreError;

/// What kind of failure an [`ApiError`] is; each transport maps it to a status.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ErrorKind {
    /// The request cannot be parsed (malformed JSON, bad query).
    BadRequest,
    /// A bearer token is required and was missing or wrong.
    Unauthorized,
    /// No such world, experiment or route.
    NotFound,
    /// The request contradicts what is stored.
    Conflict,
    /// The request body is over the size limit.
    TooLarge,
    /// The body's media type is not accepted.
    UnsupportedMediaType,
    /// The request parses but describes an invalid world, job or path.
    Invalid,
    /// The queue (or the synchronous planner) cannot take more work now.
    QueueFull,
    /// The store has no room for new data (its filesystem is under the
    /// free-space minimum, or the database's disk is full).
    InsufficientStorage,
    /// The server is shutting down, or the store is busy.
    Unavailable,
    /// Something failed on the server's side; the message is internal.
    Internal,
}

impl ErrorKind {
    /// The kind's name in error bodies.
    pub fn code(self) -> &'static str {
        match self {
            ErrorKind::BadRequest => "bad_request",
            ErrorKind::Unauthorized => "unauthorized",
            ErrorKind::NotFound => "not_found",
            ErrorKind::Conflict => "conflict",
            ErrorKind::TooLarge => "too_large",
            ErrorKind::UnsupportedMediaType => "unsupported_media_type",
            ErrorKind::Invalid => "invalid",
            ErrorKind::QueueFull => "queue_full",
            ErrorKind::InsufficientStorage => "insufficient_storage",
            ErrorKind::Unavailable => "unavailable",
            ErrorKind::Internal => "internal",
        }
    }

    /// Every kind, for documentation and tests.
    pub const ALL: [ErrorKind; 11] = [
        ErrorKind::BadRequest,
        ErrorKind::Unauthorized,
        ErrorKind::NotFound,
        ErrorKind::Conflict,
        ErrorKind::TooLarge,
        ErrorKind::UnsupportedMediaType,
        ErrorKind::Invalid,
        ErrorKind::QueueFull,
        ErrorKind::InsufficientStorage,
        ErrorKind::Unavailable,
        ErrorKind::Internal,
    ];
}

/// A failed request: its kind and a message that names what was wrong.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("{message}")]
pub struct ApiError {
    /// The kind.
    pub kind: ErrorKind,
    /// What was wrong (for `Internal`: the detail that goes to the log only).
    pub message: String,
    /// For `QueueFull`: seconds after which a retry may succeed (HTTP's
    /// `Retry-After`, gRPC's `retry-after` metadata).
    pub retry_after: Option<u32>,
}

impl ApiError {
    /// An error of `kind`.
    pub fn new(kind: ErrorKind, message: impl Into<String>) -> Self {
        ApiError {
            kind,
            message: message.into(),
            // Refused for load: a moment later is worth a try.
            retry_after: (kind == ErrorKind::QueueFull).then_some(1),
        }
    }

    /// The same error with another retry hint (seconds).
    pub(crate) fn retry_after(mut self, seconds: u32) -> Self {
        self.retry_after = Some(seconds);
        self
    }

    pub(crate) fn invalid(message: impl Into<String>) -> Self {
        ApiError::new(ErrorKind::Invalid, message)
    }

    pub(crate) fn not_found(message: impl Into<String>) -> Self {
        ApiError::new(ErrorKind::NotFound, message)
    }

    pub(crate) fn bad_request(message: impl Into<String>) -> Self {
        ApiError::new(ErrorKind::BadRequest, message)
    }

    pub(crate) fn internal(message: impl Into<String>) -> Self {
        ApiError::new(ErrorKind::Internal, message)
    }

    /// The message a client may see: the message itself, or for an internal error
    /// a generic one that carries only the request id (the detail is logged).
    pub fn public_message(&self, request_id: &str) -> String {
        if self.kind == ErrorKind::Internal {
            format!(
                "the server failed to answer this request; its log has the detail under \
                 request id {request_id}"
            )
        } else {
            self.message.clone()
        }
    }
}

impl From<StoreError> for ApiError {
    fn from(e: StoreError) -> Self {
        if e.is_transient() {
            tracing::warn!(error = %e, "a request met a busy or conflicting store");
            return ApiError::new(
                ErrorKind::Unavailable,
                "the store is busy (a lock conflict or every connection in use); try again",
            )
            .retry_after(1);
        }
        if e.is_full() {
            tracing::warn!(error = %e, "a request met a store without room");
            return match e {
                StoreError::Full { .. } => {
                    ApiError::new(ErrorKind::InsufficientStorage, e.to_string())
                }
                _ => ApiError::new(
                    ErrorKind::InsufficientStorage,
                    "the store's disk is full; nothing was stored: free some space and try again",
                ),
            };
        }
        ApiError::internal(format!("the store failed: {e}"))
    }
}

/// A fresh request id: 16 random hex digits.
pub fn new_request_id() -> String {
    format!("{:016x}", rand::random::<u64>())
}
