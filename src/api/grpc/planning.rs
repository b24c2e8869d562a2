//! `pathlab.v1.Planning`: one run now, and scoring a path.

use super::convert::{evaluate_world_in, exact_out, params_in, robot_in, run_out, world_ref_in};
use super::proto::planning_server::Planning;
use super::{proto, GrpcApi};
use crate::api::PlanRequest;
use tonic::{Request, Response, Status};

#[tonic::async_trait]
impl Planning for GrpcApi {
    async fn plan(
        &self,
        request: Request<proto::PlanRequest>,
    ) -> Result<Response<proto::Run>, Status> {
        let r = request.into_inner();
        let robot = robot_in(r.robot)?;
        let mut record = self
            .service
            .plan(PlanRequest {
                world: world_ref_in(r.world_ref)?,
                planner: if r.planner.is_empty() {
                    "psofs".into()
                } else {
                    r.planner
                },
                seed: r.seed,
                run_index: r.run_index,
                start: r.start.map(|p| [p.x, p.y]),
                goal: r.goal.map(|p| [p.x, p.y]),
                params: params_in(r.params, robot)?,
            })
            .await?;
        if !r.include_trajectory {
            record.trajectory.clear();
        }
        Ok(Response::new(run_out(&record)))
    }

    async fn evaluate(
        &self,
        request: Request<proto::EvaluateRequest>,
    ) -> Result<Response<proto::EvaluateResponse>, Status> {
        let r = request.into_inner();
        let world = evaluate_world_in(r.world_ref)?;
        let path = r.path.iter().map(|p| [p.x, p.y]).collect();
        let m = self.service.evaluate(world, path).await?;
        Ok(Response::new(proto::EvaluateResponse {
            paper: Some(proto::PaperMetrics {
                length: m.paper.length,
                smoothness: m.paper.smoothness,
                safety: m.paper.safety,
            }),
            exact: Some(exact_out(m.exact)),
        }))
    }
}
