//! The gRPC edge (tonic): `pathlab.v1.Worlds`, `Experiments`, `Planning`, `Maps`,
//! `Paths`, `Drive` and `Simulate`, the
//! same operations as REST through the same [`Service`]. [`ApiError`] kinds map
//! to gRPC codes here; an internal error's detail is logged under a request id and
//! the client gets a generic message with that id (also in the `x-request-id`
//! metadata).
//!
//! * `convert`: protobuf messages to and from the core's types.
//! * `worlds`, `experiments`, `planning`, `drive`, `simulate`: one service
//!   each; `maps` holds `Maps` and `Paths`.
//! * `session`: what the three bidirectional sessions share against a broken
//!   or hostile client (their inbound reader, deadlines, hand-over, ends).
//!
//! Every call through [`routes`] is counted in `/metrics` by method and code
//! (`observe`), and a request over the size limit is RESOURCE_EXHAUSTED
//! naming the limit (tonic's decoder says OUT_OF_RANGE).

mod convert;
mod drive;
mod experiments;
mod health;
mod maps;
mod planning;
mod session;
mod simulate;
mod worlds;

pub use convert::{params_out, planner_stats_in, planner_stats_out, run_in, run_out, world_out};
pub use drive::{answer_out, observation_in, observation_out};
pub use health::{health_service, Readiness};
pub use simulate::answer_in;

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
use proto::simulate_server::SimulateServer;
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
    .add_service(DriveServer::new(api.clone()).max_decoding_message_size(limit))
    .add_service(SimulateServer::new(api).max_decoding_message_size(limit));
    let guarded = routes
        .into_axum_router()
        .layer(axum::middleware::from_fn_with_state(
            service.clone(),
            authorize,
        ))
        .layer(axum::middleware::from_fn_with_state(service, observe));
    tonic::service::Routes::from(guarded)
}

/// The names of every pathlab service, for health reporting.
pub fn service_names() -> [&'static str; 7] {
    use tonic::server::NamedService;
    [
        <WorldsServer<GrpcApi> as NamedService>::NAME,
        <ExperimentsServer<GrpcApi> as NamedService>::NAME,
        <PlanningServer<GrpcApi> as NamedService>::NAME,
        <MapsServer<GrpcApi> as NamedService>::NAME,
        <PathsServer<GrpcApi> as NamedService>::NAME,
        <DriveServer<GrpcApi> as NamedService>::NAME,
        <SimulateServer<GrpcApi> as NamedService>::NAME,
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

/// Every pathlab method, `/package.Service/Method`, from the proto's
/// descriptor: the bounded set of `/metrics`' method label.
fn methods() -> &'static std::collections::BTreeSet<String> {
    static METHODS: std::sync::OnceLock<std::collections::BTreeSet<String>> =
        std::sync::OnceLock::new();
    METHODS.get_or_init(|| {
        use prost::Message as _;
        let set = prost_types::FileDescriptorSet::decode(FILE_DESCRIPTOR_SET)
            .expect("the build wrote a valid descriptor set");
        set.file
            .iter()
            .flat_map(|f| {
                let package = f.package().to_string();
                f.service.iter().flat_map(move |s| {
                    let service = format!("{package}.{}", s.name());
                    s.method
                        .iter()
                        .map(move |m| format!("/{service}/{}", m.name()))
                })
            })
            .collect()
    })
}

/// The method label of a request path: the method, or `other` for a path
/// that names none (so a client cannot multiply the series).
fn method_label(path: &str) -> &str {
    if methods().contains(path) {
        path
    } else {
        "other"
    }
}

/// Counts every call by method and code once its status is known (in the
/// response's headers for an answer without a body, else in its trailers;
/// `CANCELLED` when the client went away first), and rewrites tonic's
/// OUT_OF_RANGE for a request over the size limit into RESOURCE_EXHAUSTED
/// naming the limit.
async fn observe(
    axum::extract::State(service): axum::extract::State<Service>,
    request: axum::extract::Request,
    next: axum::middleware::Next,
) -> axum::response::Response {
    let method = method_label(request.uri().path()).to_string();
    let limit = if method.starts_with("/pathlab.v1.Maps/") {
        service.limits.map_body_bytes
    } else {
        service.limits.body_bytes
    };
    let mut response = next.run(request).await;
    // An answer without a body carries its status in its headers.
    if let Some(status) = Status::from_header_map(response.headers()) {
        let status = match session::oversize(&status) {
            Some(found) => {
                let exhausted = Status::resource_exhausted(format!(
                    "a message of {found} bytes is over this method's limit of {limit} bytes \
                     (--max-body-bytes, --max-map-bytes for Maps)"
                ));
                let headers = response.headers_mut();
                headers.remove("grpc-message");
                let _ = exhausted.add_header(headers);
                exhausted
            }
            None => status,
        };
        service.telemetry().grpc_request(&method, status.code());
        return response;
    }
    response.map(|body| {
        axum::body::Body::new(Counted {
            body,
            method,
            service,
            counted: false,
        })
    })
}

/// A response body that counts its call when its trailers pass (or when it
/// is dropped before: the client went away).
struct Counted {
    body: axum::body::Body,
    method: String,
    service: Service,
    counted: bool,
}

impl http_body::Body for Counted {
    type Data = axum::body::Bytes;
    type Error = axum::Error;

    fn poll_frame(
        mut self: std::pin::Pin<&mut Self>,
        cx: &mut std::task::Context<'_>,
    ) -> std::task::Poll<Option<Result<http_body::Frame<Self::Data>, Self::Error>>> {
        let polled = std::pin::Pin::new(&mut self.body).poll_frame(cx);
        if let std::task::Poll::Ready(Some(Ok(frame))) = &polled {
            if let Some(status) = frame.trailers_ref().and_then(Status::from_header_map) {
                if !self.counted {
                    self.counted = true;
                    self.service
                        .telemetry()
                        .grpc_request(&self.method, status.code());
                }
            }
        }
        polled
    }

    fn is_end_stream(&self) -> bool {
        self.body.is_end_stream()
    }

    fn size_hint(&self) -> http_body::SizeHint {
        self.body.size_hint()
    }
}

impl Drop for Counted {
    fn drop(&mut self) {
        if !self.counted {
            self.service
                .telemetry()
                .grpc_request(&self.method, tonic::Code::Cancelled);
        }
    }
}

fn invalid(message: impl Into<String>) -> Status {
    Status::invalid_argument(message)
}
