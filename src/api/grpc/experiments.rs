//! `pathlab.v1.Experiments`: submit, get, list (paged), cancel, watch, runs and
//! summaries.

use super::convert::{
    experiment_out, front_out, metric_set_in, metric_set_out, outcome_in, params_in, progress_out,
    robot_in, run_out, status_in, ttests_out,
};
use super::proto::experiments_server::Experiments;
use super::{proto, GrpcApi};
use crate::api::{ExperimentQuery, RunQuery};
use crate::job::ExperimentSpec;
use std::pin::Pin;
use tokio_stream::{Stream, StreamExt as _};
use tonic::{Request, Response, Status};

type WatchStream = Pin<Box<dyn Stream<Item = Result<proto::ExperimentProgress, Status>> + Send>>;

fn nonempty(s: String) -> Option<String> {
    (!s.is_empty()).then_some(s)
}

#[tonic::async_trait]
impl Experiments for GrpcApi {
    async fn submit(
        &self,
        request: Request<proto::SubmitRequest>,
    ) -> Result<Response<proto::Experiment>, Status> {
        let r = request.into_inner();
        let robot = robot_in(r.robot)?;
        let spec = ExperimentSpec {
            worlds: r.worlds,
            planners: r.planners,
            runs: r.runs,
            seed: r.seed,
            // An empty list is "just seed", as proto3 cannot tell absent from empty.
            seeds: (!r.seeds.is_empty()).then_some(r.seeds),
            robot,
            params: params_in(r.params, robot)?,
            priority: r.priority,
            external: r.external,
        };
        Ok(Response::new(experiment_out(
            self.service.submit(spec).await?,
        )))
    }

    async fn get(
        &self,
        request: Request<proto::GetExperimentRequest>,
    ) -> Result<Response<proto::Experiment>, Status> {
        let v = self.service.experiment(&request.into_inner().id).await?;
        Ok(Response::new(experiment_out(v)))
    }

    async fn list(
        &self,
        request: Request<proto::ListExperimentsRequest>,
    ) -> Result<Response<proto::ListExperimentsResponse>, Status> {
        let r = request.into_inner();
        let status = status_in(r.status)?;
        let page = self
            .service
            .experiments(&ExperimentQuery {
                limit: (r.page_size > 0).then_some(r.page_size),
                cursor: nonempty(r.page_token),
                status,
                since: nonempty(r.since),
            })
            .await?;
        Ok(Response::new(proto::ListExperimentsResponse {
            experiments: page.experiments.into_iter().map(experiment_out).collect(),
            next_page_token: page.next.unwrap_or_default(),
        }))
    }

    async fn cancel(
        &self,
        request: Request<proto::GetExperimentRequest>,
    ) -> Result<Response<proto::Experiment>, Status> {
        let v = self.service.cancel(&request.into_inner().id).await?;
        Ok(Response::new(experiment_out(v)))
    }

    type WatchStream = WatchStream;

    async fn watch(
        &self,
        request: Request<proto::GetExperimentRequest>,
    ) -> Result<Response<WatchStream>, Status> {
        let stream = self.service.watch(&request.into_inner().id).await?;
        Ok(Response::new(Box::pin(stream.map(|p| Ok(progress_out(p))))))
    }

    async fn list_runs(
        &self,
        request: Request<proto::ListRunsRequest>,
    ) -> Result<Response<proto::ListRunsResponse>, Status> {
        let r = request.into_inner();
        let page = self
            .service
            .runs(
                &r.id,
                RunQuery {
                    world: nonempty(r.world),
                    planner: nonempty(r.planner),
                    outcome: outcome_in(r.outcome)?,
                    limit: (r.limit > 0).then_some(r.limit),
                    cursor: nonempty(r.cursor),
                    trajectory: r.include_trajectory,
                },
            )
            .await?;
        Ok(Response::new(proto::ListRunsResponse {
            runs: page.runs.iter().map(run_out).collect(),
            next: page.next.unwrap_or_default(),
            matched: page.matched,
        }))
    }

    async fn get_pareto_front(
        &self,
        request: Request<proto::ParetoRequest>,
    ) -> Result<Response<proto::ParetoResponse>, Status> {
        let r = request.into_inner();
        let set = metric_set_in(r.metrics)?;
        let fronts = self.service.pareto(&r.id, set).await?;
        Ok(Response::new(proto::ParetoResponse {
            metrics: metric_set_out(set).into(),
            fronts: fronts.into_iter().map(front_out).collect(),
        }))
    }

    async fn get_t_tests(
        &self,
        request: Request<proto::TTestsRequest>,
    ) -> Result<Response<proto::TTestsResponse>, Status> {
        let r = request.into_inner();
        let set = metric_set_in(r.metrics)?;
        let reference = nonempty(r.reference);
        let t = self
            .service
            .ttests(&r.id, set, reference.as_deref())
            .await?;
        Ok(Response::new(ttests_out(t)))
    }

    async fn get_stats(
        &self,
        request: Request<proto::TTestsRequest>,
    ) -> Result<Response<proto::StatsResponse>, Status> {
        let r = request.into_inner();
        let set = metric_set_in(r.metrics)?;
        let reference = nonempty(r.reference);
        let t = self.service.stats(&r.id, set, reference.as_deref()).await?;
        Ok(Response::new(super::convert::stats_out(t)))
    }

    async fn get_barn(
        &self,
        request: Request<proto::GetExperimentRequest>,
    ) -> Result<Response<proto::BarnReport>, Status> {
        let report = self.service.barn(&request.into_inner().id).await?;
        Ok(Response::new(super::convert::barn_out(report)))
    }
}
