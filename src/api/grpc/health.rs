//! `grpc.health.v1.Health`, answered from readiness itself: every Check asks
//! [`Service::ready`] as `/readyz` does (the store answers, has room, takes
//! writes; the server is not shutting down), and Watch asks it once a second
//! and sends each change. The server (`""`) and every pathlab service share the
//! one status: they share the store.

use super::service_names;
use crate::api::Service;
use std::pin::Pin;
use std::time::Duration;
use tokio_stream::Stream;
use tonic::{Request, Response, Status};
use tonic_health::pb::health_check_response::ServingStatus;
use tonic_health::pb::health_server::{Health, HealthServer};
use tonic_health::pb::{HealthCheckRequest, HealthCheckResponse};

/// How often a Watch asks again.
const WATCH_EVERY: Duration = Duration::from_secs(1);

/// The health service over `service`.
pub fn health_service(service: Service) -> HealthServer<Readiness> {
    HealthServer::new(Readiness { service })
}

/// Health as readiness.
#[derive(Clone, Debug)]
pub struct Readiness {
    service: Service,
}

impl Readiness {
    async fn status(&self) -> ServingStatus {
        match self.service.ready().await {
            Ok(()) => ServingStatus::Serving,
            Err(e) => {
                tracing::debug!(reason = %e, "gRPC health: not serving");
                ServingStatus::NotServing
            }
        }
    }
}

/// Whether `name` is the server (`""`) or one of its services.
fn known(name: &str) -> bool {
    name.is_empty() || service_names().contains(&name)
}

fn answer(status: ServingStatus) -> HealthCheckResponse {
    HealthCheckResponse {
        status: status as i32,
    }
}

type WatchStream = Pin<Box<dyn Stream<Item = Result<HealthCheckResponse, Status>> + Send>>;

#[tonic::async_trait]
impl Health for Readiness {
    async fn check(
        &self,
        request: Request<HealthCheckRequest>,
    ) -> Result<Response<HealthCheckResponse>, Status> {
        let name = &request.get_ref().service;
        if !known(name) {
            return Err(Status::not_found(format!("no service {name:?} here")));
        }
        Ok(Response::new(answer(self.status().await)))
    }

    type WatchStream = WatchStream;

    /// The status now, then each change; ends once shutdown has started (after
    /// sending NOT_SERVING), so that a watcher does not hold the server open.
    async fn watch(
        &self,
        request: Request<HealthCheckRequest>,
    ) -> Result<Response<WatchStream>, Status> {
        let name = request.into_inner().service;
        let me = self.clone();
        let stream = async_stream::stream! {
            if !known(&name) {
                // As the protocol asks: said, and the call kept open.
                yield Ok(answer(ServingStatus::ServiceUnknown));
                me.service.shutdown_started().await;
                return;
            }
            let mut last = None;
            loop {
                let now = me.status().await;
                if last != Some(now) {
                    last = Some(now);
                    yield Ok(answer(now));
                }
                if me.service.shutting_down() {
                    return;
                }
                tokio::select! {
                    _ = tokio::time::sleep(WATCH_EVERY) => {}
                    _ = me.service.shutdown_started() => {}
                }
            }
        };
        Ok(Response::new(Box::pin(stream)))
    }
}
