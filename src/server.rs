//! `pathlab serve` and `pathlab worker`: open the store, return runs a dead
//! process left claimed to the queue (SQLite), start the workers, the HTTP and
//! the gRPC servers (serve) or the metrics listener (worker), follow the other
//! processes (PostgreSQL), watch the store's writes for readiness, and shut all
//! of it down in one place on SIGTERM or Ctrl-C: stop accepting work, let
//! in-flight requests and runs finish (runs are stored), end event streams,
//! close the store.

use crate::api::{grpc, http, Limits, Service};
use crate::signals::{Shutdown, Signals};
use crate::store::{LeasePolicy, MinFree, Store, StoreError};
use crate::worker::{process_owner, WorkerConfig, WorkerPool};
use std::net::SocketAddr;
use std::time::Duration;
use tokio::net::TcpListener;

/// How to serve.
#[derive(Clone, Debug)]
pub struct ServeConfig {
    /// HTTP listen address (`:0` picks a free port).
    pub http: String,
    /// gRPC listen address (`:0` picks a free port).
    pub grpc: String,
    /// Database path or URL (`sqlite::memory:` for a throwaway one,
    /// `postgres://...` for a shared one).
    pub db: String,
    /// Worker count (0: an API-only process).
    pub workers: usize,
    /// Leases, batches and attempts.
    pub policy: LeasePolicy,
    /// Bearer token for mutating requests.
    pub token: Option<String>,
    /// The free space a SQLite store's filesystem must keep: under it, new
    /// data is refused (507) and the process is not ready.
    pub min_free: MinFree,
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

/// Opens the store and returns what a dead process left claimed (SQLite).
async fn open_store(
    db: &str,
    policy: &LeasePolicy,
    min_free: MinFree,
) -> Result<Store, ServeError> {
    let store = Store::open(db).await?.with_min_free(min_free);
    let released = store.release_running(policy.max_attempts).await?;
    if released.requeued > 0 {
        tracing::warn!(
            runs = released.requeued,
            "returned runs a previous process left unfinished to the queue"
        );
    }
    if released.failed > 0 {
        tracing::warn!(
            runs = released.failed,
            "runs a previous process was executing on their last attempt ended failed"
        );
    }
    Ok(store)
}

/// Waits for `task` (a server draining its requests) until `deadline`, then
/// aborts it; a failure or a cut-off is described.
async fn drain<E: std::fmt::Display>(
    what: &str,
    task: tokio::task::JoinHandle<Result<(), E>>,
    deadline: tokio::time::Instant,
) -> Option<String> {
    let abort = task.abort_handle();
    match tokio::time::timeout_at(deadline, task).await {
        Ok(Ok(Ok(()))) => None,
        Ok(Ok(Err(e))) => Some(format!("{what}: {e}")),
        Ok(Err(e)) => Some(format!("{what}: {e}")),
        Err(_) => {
            abort.abort();
            tracing::warn!("{what}: requests still in flight when the grace ended; cut off");
            None
        }
    }
}

/// Closes the store, waiting for connections in use until `deadline` at most
/// (a request cut off at shutdown may still hold one).
async fn close_store(store: &Store, deadline: tokio::time::Instant) {
    let until = deadline.max(tokio::time::Instant::now() + Duration::from_millis(200));
    if tokio::time::timeout_at(until, store.close()).await.is_err() {
        tracing::warn!("the store did not close in time; its connections are dropped");
    }
}

/// Every second: the store's readiness (after a failed write, a probe write),
/// logged when it changes, so that the store recovers and says so with no one
/// asking. `/readyz` and gRPC health ask by themselves.
fn watch_store(store: Store, shutdown: Shutdown) -> tokio::task::JoinHandle<()> {
    tokio::spawn(async move {
        let mut ready = true;
        loop {
            tokio::select! {
                _ = tokio::time::sleep(Duration::from_secs(1)) => {}
                _ = shutdown.wait() => return,
            }
            let now = store.readiness().await;
            if now.is_ok() != ready {
                ready = now.is_ok();
                match now {
                    Ok(()) => tracing::info!("the store takes writes again"),
                    Err(e) => {
                        tracing::error!(reason = %e, "the store cannot take the writes it must; reporting not ready")
                    }
                }
            }
        }
    })
}

/// Runs the service until SIGTERM or Ctrl-C.
pub async fn serve(config: ServeConfig) -> Result<(), ServeError> {
    let store = open_store(&config.db, &config.policy, config.min_free).await?;
    let (shutdown_tx, shutdown) = Shutdown::channel();
    let signals = Signals::new(shutdown);
    let workers = config.workers;
    if workers == 0 && store.backend() == crate::store::Backend::Sqlite {
        tracing::warn!(
            "--workers 0 on SQLite: no process can run the queue (a SQLite file has one \
             process; share a PostgreSQL database with `pathlab worker` processes instead)"
        );
    }
    let service = Service::new(
        store.clone(),
        signals.clone(),
        config.limits.clone(),
        config.token.clone(),
    );

    let (http_listener, http_addr) = bind(&config.http).await?;
    let (grpc_listener, grpc_addr) = bind(&config.grpc).await?;

    let health_service = grpc::health_service(service.clone());
    let routes = grpc::routes(service.clone());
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

    let pool = (workers > 0).then(|| {
        WorkerPool::start(
            store.clone(),
            WorkerConfig {
                workers,
                policy: config.policy.clone(),
                owner: process_owner(),
            },
            signals.clone(),
        )
    });
    let listener = crate::listen::follow(&store, &signals);
    let watcher = watch_store(store.clone(), signals.shutdown.clone());
    let terminated = termination();
    tracing::info!(
        http = %http_addr, grpc = %grpc_addr, db = %config.db, workers,
        auth = config.token.is_some(), "listening"
    );

    let http_shutdown = signals.shutdown.clone();
    // TCP_NODELAY on both: a response written in several pieces must not wait for
    // the client's delayed ACK (40 ms per plan over gRPC before this).
    use axum::serve::ListenerExt as _;
    let http_listener = http_listener.tap_io(|tcp| {
        let _ = tcp.set_nodelay(true);
    });
    let http_server = axum::serve(http_listener, http::router(service.clone()))
        .with_graceful_shutdown(async move {
            http_shutdown.wait().await;
        });
    let grpc_shutdown = signals.shutdown.clone();
    let grpc_server = tonic::transport::Server::builder()
        // Pings find peers that vanished without closing (a dead network, a
        // killed VM); their streams and sessions end instead of waiting.
        .http2_keepalive_interval(Some(Duration::from_secs(30)))
        .http2_keepalive_timeout(Some(Duration::from_secs(10)))
        .tcp_keepalive(Some(Duration::from_secs(60)))
        .add_routes(routes)
        .add_service(health_service)
        .add_service(reflection_v1)
        .add_service(reflection_v1alpha)
        .serve_with_incoming_shutdown(
            tonic::transport::server::TcpIncoming::from(grpc_listener).with_nodelay(Some(true)),
            async move {
                grpc_shutdown.wait().await;
            },
        );
    let http_task = tokio::spawn(async move { http_server.await });
    let grpc_task = tokio::spawn(grpc_server);

    terminated.await;
    // The grace bounds the whole shutdown: draining requests, finishing runs,
    // closing the store.
    let deadline = tokio::time::Instant::now() + config.shutdown_grace;
    tracing::info!("shutting down: no new work; finishing runs in flight");
    let _ = shutdown_tx.send(true);
    signals.wake.notify_waiters();

    // Requests and runs finish side by side, against one deadline.
    let servers = async {
        let http = drain("HTTP server", http_task, deadline).await;
        let grpc = drain("gRPC server", grpc_task, deadline).await;
        http.or(grpc)
    };
    let runs = async {
        match pool {
            Some(pool) => pool.join(deadline).await,
            None => true,
        }
    };
    let (failure, stopped) = tokio::join!(servers, runs);
    if !stopped {
        tracing::warn!(
            "runs still in flight when the grace ended; left running, for the next start \
             to count as an attempt and run again"
        );
    }
    let _ = tokio::time::timeout_at(deadline, watcher).await;
    if let Some(l) = listener {
        let _ = tokio::time::timeout_at(deadline, l).await;
    }
    close_store(&store, deadline).await;
    tracing::info!("stopped");
    match failure {
        Some(f) => Err(ServeError::Server(f)),
        None => Ok(()),
    }
}

/// How to run a worker process.
#[derive(Clone, Debug)]
pub struct WorkerProcessConfig {
    /// Database URL (PostgreSQL to share it with other processes).
    pub db: String,
    /// Worker tasks (at least one).
    pub workers: usize,
    /// Leases, batches and attempts.
    pub policy: LeasePolicy,
    /// Where to serve `/healthz`, `/readyz` and `/metrics`, if anywhere.
    pub metrics: Option<String>,
    /// How long shutdown waits for runs in flight.
    pub shutdown_grace: Duration,
}

/// `pathlab worker`: workers only, until SIGTERM or Ctrl-C.
pub async fn work(config: WorkerProcessConfig) -> Result<(), ServeError> {
    let store = open_store(&config.db, &config.policy, MinFree::Auto).await?;
    let (shutdown_tx, shutdown) = Shutdown::channel();
    let signals = Signals::new(shutdown);
    let owner = process_owner();
    let metrics = match &config.metrics {
        Some(addr) => {
            let (listener, local) = bind(addr).await?;
            let service = Service::new(store.clone(), signals.clone(), Limits::default(), None);
            let stop = signals.shutdown.clone();
            let server = axum::serve(listener, http::ops_router(service)).with_graceful_shutdown(
                async move {
                    stop.wait().await;
                },
            );
            Some((local, tokio::spawn(async move { server.await })))
        }
        None => None,
    };
    let workers = config.workers.max(1);
    let pool = WorkerPool::start(
        store.clone(),
        WorkerConfig {
            workers,
            policy: config.policy.clone(),
            owner: owner.clone(),
        },
        signals.clone(),
    );
    let listener = crate::listen::follow(&store, &signals);
    let watcher = watch_store(store.clone(), signals.shutdown.clone());
    let terminated = termination();
    tracing::info!(
        db = %config.db, workers, owner = %owner,
        metrics = %metrics.as_ref().map_or("-".to_string(), |m| m.0.to_string()),
        "working"
    );
    terminated.await;
    let deadline = tokio::time::Instant::now() + config.shutdown_grace;
    tracing::info!("shutting down: no new claims; finishing runs in flight");
    let _ = shutdown_tx.send(true);
    signals.wake.notify_waiters();
    if !pool.join(deadline).await {
        tracing::warn!("runs still in flight after the grace period; their leases will expire");
    }
    let _ = tokio::time::timeout_at(deadline, watcher).await;
    if let Some(l) = listener {
        let _ = tokio::time::timeout_at(deadline, l).await;
    }
    let failure = match metrics {
        Some((_, task)) => drain("metrics server", task, deadline).await,
        None => None,
    };
    close_store(&store, deadline).await;
    tracing::info!("stopped");
    match failure {
        Some(f) => Err(ServeError::Server(f)),
        None => Ok(()),
    }
}
