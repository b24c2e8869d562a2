//! `pathlab serve`: opens the store, returns runs a dead process left claimed to
//! the queue, starts the workers, the HTTP and the gRPC servers, and shuts all of
//! it down in one place on SIGTERM or Ctrl-C: stop accepting work, let in-flight
//! requests and runs finish (runs are stored), end event streams, close the store.

use crate::api::{grpc, http, Limits, Service};
use crate::store::{Store, StoreError};
use crate::worker::{Signals, WorkerPool};
use std::net::SocketAddr;
use std::time::Duration;
use tokio::net::TcpListener;
use tokio::sync::watch;

/// How to serve.
#[derive(Clone, Debug)]
pub struct ServeConfig {
    /// HTTP listen address (`:0` picks a free port).
    pub http: String,
    /// gRPC listen address (`:0` picks a free port).
    pub grpc: String,
    /// Database path or URL (`sqlite::memory:` for a throwaway one).
    pub db: String,
    /// Worker count (0: one per core).
    pub workers: usize,
    /// Bearer token for mutating requests.
    pub token: Option<String>,
    /// Request limits.
    pub limits: Limits,
    /// How long shutdown waits for runs in flight.
    pub shutdown_grace: Duration,
}

/// Why the server could not start or stopped badly.
#[derive(Debug, thiserror::Error)]
pub enum ServeError {
    /// The store failed.
    #[error(transparent)]
    Store(#[from] StoreError),
    /// A listen address could not be bound.
    #[error("cannot listen on {addr}: {source}")]
    Bind {
        /// The address.
        addr: String,
        /// Why.
        source: std::io::Error,
    },
    /// A server failed while running.
    #[error("{0}")]
    Server(String),
}

/// Resolves when SIGTERM or Ctrl-C arrives. The SIGTERM handler is installed
/// when this is called, not when it is first polled, so that a SIGTERM sent as
/// soon as the server says it is listening still shuts it down gracefully.
fn termination() -> impl std::future::Future<Output = ()> {
    #[cfg(unix)]
    let term = tokio::signal::unix::signal(tokio::signal::unix::SignalKind::terminate()).ok();
    async move {
        let ctrl_c = async {
            let _ = tokio::signal::ctrl_c().await;
        };
        #[cfg(unix)]
        let term = async move {
            match term {
                Some(mut s) => {
                    s.recv().await;
                }
                None => std::future::pending::<()>().await,
            }
        };
        #[cfg(not(unix))]
        let term = std::future::pending::<()>();
        tokio::select! {
            _ = ctrl_c => {}
            _ = term => {}
        }
    }
}

async fn bind(addr: &str) -> Result<(TcpListener, SocketAddr), ServeError> {
    let wrap = |source| ServeError::Bind {
        addr: addr.to_string(),
        source,
    };
    let listener = TcpListener::bind(addr).await.map_err(wrap)?;
    let local = listener.local_addr().map_err(wrap)?;
    Ok((listener, local))
}

/// Runs the service until SIGTERM or Ctrl-C.
pub async fn serve(config: ServeConfig) -> Result<(), ServeError> {
    let store = Store::open(&config.db).await?;
    let released = store.release_running().await?;
    if released > 0 {
        tracing::warn!(
            runs = released,
            "returned runs a previous process left unfinished to the queue"
        );
    }
    let (shutdown_tx, shutdown_rx) = watch::channel(false);
    let signals = Signals::new(shutdown_rx);
    let workers = if config.workers == 0 {
        std::thread::available_parallelism().map_or(1, |n| n.get())
    } else {
        config.workers
    };
    let service = Service::new(
        store.clone(),
        signals.clone(),
        config.limits.clone(),
        config.token.clone(),
    );

    let (http_listener, http_addr) = bind(&config.http).await?;
    let (grpc_listener, grpc_addr) = bind(&config.grpc).await?;

    let (health, health_service) = tonic_health::server::health_reporter();
    let (worlds, experiments, planning) = grpc::services(service.clone());
    health
        .set_serving::<grpc::proto::worlds_server::WorldsServer<grpc::GrpcApi>>()
        .await;
    health
        .set_serving::<grpc::proto::experiments_server::ExperimentsServer<grpc::GrpcApi>>()
        .await;
    health
        .set_serving::<grpc::proto::planning_server::PlanningServer<grpc::GrpcApi>>()
        .await;
    // Both reflection versions describe every service, themselves included, so a
    // client of either version sees the whole server.
    fn reflection() -> tonic_reflection::server::Builder<'static> {
        tonic_reflection::server::Builder::configure()
            .include_reflection_service(false)
            .register_encoded_file_descriptor_set(grpc::FILE_DESCRIPTOR_SET)
            .register_encoded_file_descriptor_set(tonic_health::pb::FILE_DESCRIPTOR_SET)
            .register_encoded_file_descriptor_set(tonic_reflection::pb::v1::FILE_DESCRIPTOR_SET)
            .register_encoded_file_descriptor_set(
                tonic_reflection::pb::v1alpha::FILE_DESCRIPTOR_SET,
            )
    }
    let reflection_v1 = reflection()
        .build_v1()
        .map_err(|e| ServeError::Server(format!("reflection: {e}")))?;
    let reflection_v1alpha = reflection()
        .build_v1alpha()
        .map_err(|e| ServeError::Server(format!("reflection: {e}")))?;

    let pool = WorkerPool::start(store.clone(), workers, signals.clone());
    let terminated = termination();
    tracing::info!(
        http = %http_addr, grpc = %grpc_addr, db = %config.db, workers,
        auth = config.token.is_some(), "listening"
    );

    let mut http_shutdown = signals.shutdown.clone();
    // TCP_NODELAY on both: a response written in several pieces must not wait for
    // the client's delayed ACK (40 ms per plan over gRPC before this).
    use axum::serve::ListenerExt as _;
    let http_listener = http_listener.tap_io(|tcp| {
        let _ = tcp.set_nodelay(true);
    });
    let http_server = axum::serve(http_listener, http::router(service.clone()))
        .with_graceful_shutdown(async move {
            let _ = http_shutdown.wait_for(|s| *s).await;
        });
    let mut grpc_shutdown = signals.shutdown.clone();
    let grpc_server = tonic::transport::Server::builder()
        .add_service(health_service)
        .add_service(reflection_v1)
        .add_service(reflection_v1alpha)
        .add_service(worlds)
        .add_service(experiments)
        .add_service(planning)
        .serve_with_incoming_shutdown(
            tonic::transport::server::TcpIncoming::from(grpc_listener).with_nodelay(Some(true)),
            async move {
                let _ = grpc_shutdown.wait_for(|s| *s).await;
            },
        );
    let http_task = tokio::spawn(async move { http_server.await });
    let grpc_task = tokio::spawn(grpc_server);

    terminated.await;
    tracing::info!("shutting down: no new work; finishing runs in flight");
    health
        .set_not_serving::<grpc::proto::worlds_server::WorldsServer<grpc::GrpcApi>>()
        .await;
    let _ = shutdown_tx.send(true);
    signals.wake.notify_waiters();

    let mut failure = None;
    match http_task.await {
        Ok(Err(e)) => failure = Some(format!("HTTP server: {e}")),
        Err(e) => failure = Some(format!("HTTP server: {e}")),
        Ok(Ok(())) => {}
    }
    match grpc_task.await {
        Ok(Err(e)) => failure = Some(format!("gRPC server: {e}")),
        Err(e) => failure = Some(format!("gRPC server: {e}")),
        Ok(Ok(())) => {}
    }
    if !pool.join(config.shutdown_grace).await {
        tracing::warn!("runs still in flight after the grace period; they will run again");
    }
    let released = store.release_running().await?;
    if released > 0 {
        tracing::info!(runs = released, "returned unfinished runs to the queue");
    }
    store.close().await;
    tracing::info!("stopped");
    match failure {
        Some(f) => Err(ServeError::Server(f)),
        None => Ok(()),
    }
}
