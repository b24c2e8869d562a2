//! The gRPC edge (tonic): `pathlab.v1.Worlds`, `Experiments`, `Planning`, `Maps`,
//! `Paths` and `Drive`, the
//! same operations as REST through the same [`Service`]. [`ApiError`] kinds map
//! to gRPC codes here; an internal error's detail is logged under a request id and
//! the client gets a generic message with that id (also in the `x-request-id`
//! metadata).
//!
//! * `convert`: protobuf messages to and from the core's types.
//! * `worlds`, `experiments`, `planning`, `drive`: one service each; `maps`
//!   holds `Maps` and `Paths`.

mod convert;
mod drive;
mod experiments;
mod health;
mod maps;
mod planning;
mod worlds;

pub use convert::{planner_stats_in, run_in, run_out, world_out};
pub use drive::observation_out;
pub use health::{health_service, Readiness};

use crate::api::error::new_request_id;
use crate::api::{ApiError, ErrorKind, Service};
use tonic::Status;

/// The code generated from `proto/pathlab/v1/pathlab.proto`.
#[allow(missing_docs, clippy::all)]
pub mod proto {
    tonic::include_proto!("pathlab.v1");
}

/// The encoded descriptor set of pathlab's proto, for server reflection.
pub const FILE_DESCRIPTOR_SET: &[u8] =
    include_bytes!(concat!(env!("OUT_DIR"), "/pathlab_descriptor.bin"));

use proto::drive_server::DriveServer;
use proto::experiments_server::ExperimentsServer;
use proto::maps_server::MapsServer;
use proto::paths_server::PathsServer;
use proto::planning_server::PlanningServer;
use proto::worlds_server::WorldsServer;

impl From<ApiError> for Status {
    fn from(e: ApiError) -> Status {
        let code = match e.kind {
            ErrorKind::BadRequest | ErrorKind::Invalid | ErrorKind::UnsupportedMediaType => {
                tonic::Code::InvalidArgument
            }
            ErrorKind::Unauthorized => tonic::Code::Unauthenticated,
            ErrorKind::NotFound => tonic::Code::NotFound,
            ErrorKind::Conflict => tonic::Code::FailedPrecondition,
            ErrorKind::TooLarge | ErrorKind::QueueFull | ErrorKind::InsufficientStorage => {
                tonic::Code::ResourceExhausted
            }
            ErrorKind::Unavailable => tonic::Code::Unavailable,
            ErrorKind::Internal => tonic::Code::Internal,
        };
        if e.kind != ErrorKind::Internal {
            let mut status = Status::new(code, e.message);
            if let Some(seconds) = e.retry_after {
                status
                    .metadata_mut()
                    .insert("retry-after", seconds.to_string().parse().expect("digits"));
            }
            return status;
        }
        let id = new_request_id();
        tracing::error!(request_id = %id, detail = %e.message, "internal error");
        let mut status = Status::new(code, e.public_message(&id));
        if let Ok(v) = id.parse() {
            status.metadata_mut().insert("x-request-id", v);
        }
        status
    }
}

/// Every pathlab service over one [`Service`], each accepting messages up to the
/// body limit (`Maps` up to the map upload limit).
pub fn routes(service: Service) -> tonic::service::Routes {
    let limit = service.limits.body_bytes;
    let map_limit = service.limits.map_body_bytes;
    let api = GrpcApi {
        service: service.clone(),
    };
    let routes = tonic::service::Routes::new(
        WorldsServer::new(api.clone()).max_decoding_message_size(limit),
    )
    .add_service(ExperimentsServer::new(api.clone()).max_decoding_message_size(limit))
    .add_service(PlanningServer::new(api.clone()).max_decoding_message_size(limit))
    // A 16M-cell map is 16 MB as bytes; GetMap's answer is as large.
    .add_service(
        MapsServer::new(api.clone())
            .max_decoding_message_size(map_limit)
            .max_encoding_message_size(map_limit),
    )
    .add_service(PathsServer::new(api.clone()).max_decoding_message_size(limit))
    .add_service(DriveServer::new(api).max_decoding_message_size(limit));
    let guarded = routes
        .into_axum_router()
        .layer(axum::middleware::from_fn_with_state(service, authorize));
    tonic::service::Routes::from(guarded)
}

/// The names of every pathlab service, for health reporting.
pub fn service_names() -> [&'static str; 6] {
    use tonic::server::NamedService;
    [
        <WorldsServer<GrpcApi> as NamedService>::NAME,
        <ExperimentsServer<GrpcApi> as NamedService>::NAME,
        <PlanningServer<GrpcApi> as NamedService>::NAME,
        <MapsServer<GrpcApi> as NamedService>::NAME,
        <PathsServer<GrpcApi> as NamedService>::NAME,
        <DriveServer<GrpcApi> as NamedService>::NAME,
    ]
}

/// The tonic service implementations.
#[derive(Clone, Debug)]
pub struct GrpcApi {
    service: Service,
}

/// The pathlab methods anyone may call: they only read. Every other method of
/// a `pathlab.v1` service needs the token (when the server has one), as every
/// REST request but GET does; health and reflection are open. A new RPC is
/// guarded until it is listed here.
pub const READ_ONLY_METHODS: &[&str] = &[
    "/pathlab.v1.Worlds/GetWorld",
    "/pathlab.v1.Worlds/ListWorlds",
    "/pathlab.v1.Experiments/Get",
    "/pathlab.v1.Experiments/List",
    "/pathlab.v1.Experiments/Watch",
    "/pathlab.v1.Experiments/ListRuns",
    "/pathlab.v1.Experiments/GetParetoFront",
    "/pathlab.v1.Experiments/GetTTests",
    "/pathlab.v1.Experiments/GetStats",
    "/pathlab.v1.Experiments/GetBarn",
    "/pathlab.v1.Maps/GetMap",
    "/pathlab.v1.Maps/ListMaps",
];

/// Whether calling `path` (`/package.Service/Method`) needs the token.
pub fn needs_token(path: &str) -> bool {
    path.starts_with("/pathlab.v1.") && !READ_ONLY_METHODS.contains(&path)
}

/// The token check of every gRPC call, in one place: a layer over all of
/// pathlab's services that refuses a guarded method without the bearer token
/// (`authorization: Bearer T`) before the method runs.
async fn authorize(
    axum::extract::State(service): axum::extract::State<Service>,
    request: axum::extract::Request,
    next: axum::middleware::Next,
) -> axum::response::Response {
    if needs_token(request.uri().path()) {
        let presented = request
            .headers()
            .get("authorization")
            .and_then(|v| v.to_str().ok())
            .map(|v| v.strip_prefix("Bearer ").unwrap_or("").trim());
        if let Err(e) = service.authorize(presented) {
            return Status::from(e).into_http();
        }
    }
    next.run(request).await
}

/// A bidirectional session's next message from its client: `None` once the
/// client has closed its side; UNAVAILABLE when shutdown starts first;
/// DEADLINE_EXCEEDED after `idle` without one (`silent` says what was
/// missing: "the session had no message").
async fn next_message<T>(
    inbound: &mut tonic::Streaming<T>,
    idle: std::time::Duration,
    service: &Service,
    shutting_down: &str,
    silent: &str,
) -> Result<Option<T>, Status> {
    tokio::select! {
        next = tokio::time::timeout(idle, inbound.message()) => match next {
            Ok(next) => next,
            Err(_) => Err(Status::deadline_exceeded(format!(
                "{silent} for {} s and was closed; open a new one",
                idle.as_secs()
            ))),
        },
        _ = service.shutdown_started() => Err(Status::unavailable(shutting_down)),
    }
}

/// The answers of a bidirectional session (`Paths/Session`, `Drive/Session`),
/// run in a task of their own that hands each one over with the idle
/// deadline: a client that stops reading (its HTTP/2 window full, so the
/// answer cannot be sent) loses its session after `idle`, alone, and shutdown
/// ends it, instead of both waiting on the client forever with what the
/// session holds. The error that ends a session is handed over too, if the
/// client takes it within a second of shutdown.
fn hand_over<T: Send + 'static>(
    answers: impl tokio_stream::Stream<Item = Result<T, Status>> + Send + 'static,
    idle: std::time::Duration,
    service: Service,
    what: &'static str,
) -> tokio_stream::wrappers::ReceiverStream<Result<T, Status>> {
    let (tx, rx) = tokio::sync::mpsc::channel(1);
    tokio::spawn(async move {
        let mut answers = std::pin::pin!(answers);
        while let Some(item) = tokio_stream::StreamExt::next(&mut answers).await {
            if item.is_err() {
                let wait = if service.shutting_down() {
                    idle.min(std::time::Duration::from_secs(1))
                } else {
                    idle
                };
                let _ = tokio::time::timeout(wait, tx.send(item)).await;
                break;
            }
            let handed = tokio::select! {
                // An answer the client can take now goes first.
                biased;
                sent = tokio::time::timeout(idle, tx.send(item)) => match sent {
                    Ok(Ok(())) => true,
                    Ok(Err(_)) => false,
                    Err(_) => {
                        tracing::info!(idle_s = idle.as_secs(), "{what} closed: its client took no answer");
                        false
                    }
                },
                _ = service.shutdown_started() => false,
            };
            if !handed {
                break;
            }
        }
    });
    tokio_stream::wrappers::ReceiverStream::new(rx)
}

fn invalid(message: impl Into<String>) -> Status {
    Status::invalid_argument(message)
}
