//! The gRPC edge (tonic): `pathlab.v1.Worlds`, `Experiments` and `Planning`, the
//! same operations as REST through the same [`Service`], plus the conversions
//! between the protobuf messages and the core's types. [`ApiError`] kinds map to
//! gRPC codes here.

use super::{ApiError, ErrorKind, ExperimentView, PlanRequest, SdfImport, Service, WorldRef};
use crate::experiment::{Front, TTests, TestResult};
use crate::geometry::OrientedBox;
use crate::run::{Params, RunRecord};
use crate::worker::ExperimentSpec;
use crate::world::{Bounds, World};
use std::pin::Pin;
use tokio_stream::{Stream, StreamExt as _};
use tonic::{Request, Response, Status};

/// The code generated from `proto/pathlab/v1/pathlab.proto`.
#[allow(missing_docs, clippy::all)]
pub mod proto {
    tonic::include_proto!("pathlab.v1");
}

/// The encoded descriptor set of pathlab's proto, for server reflection.
pub const FILE_DESCRIPTOR_SET: &[u8] =
    include_bytes!(concat!(env!("OUT_DIR"), "/pathlab_descriptor.bin"));

use proto::experiments_server::{Experiments, ExperimentsServer};
use proto::planning_server::{Planning, PlanningServer};
use proto::worlds_server::{Worlds, WorldsServer};

impl From<ApiError> for Status {
    fn from(e: ApiError) -> Status {
        let code = match e.kind {
            ErrorKind::BadRequest | ErrorKind::Invalid | ErrorKind::UnsupportedMediaType => {
                tonic::Code::InvalidArgument
            }
            ErrorKind::Unauthorized => tonic::Code::Unauthenticated,
            ErrorKind::NotFound => tonic::Code::NotFound,
            ErrorKind::Conflict => tonic::Code::FailedPrecondition,
            ErrorKind::TooLarge | ErrorKind::QueueFull => tonic::Code::ResourceExhausted,
            ErrorKind::Unavailable => tonic::Code::Unavailable,
            ErrorKind::Internal => tonic::Code::Internal,
        };
        Status::new(code, e.message)
    }
}

/// The three services over one [`Service`], each accepting messages up to the
/// body limit.
pub fn services(
    service: Service,
) -> (
    WorldsServer<GrpcApi>,
    ExperimentsServer<GrpcApi>,
    PlanningServer<GrpcApi>,
) {
    let limit = service.limits.body_bytes;
    let api = GrpcApi { service };
    (
        WorldsServer::new(api.clone()).max_decoding_message_size(limit),
        ExperimentsServer::new(api.clone()).max_decoding_message_size(limit),
        PlanningServer::new(api).max_decoding_message_size(limit),
    )
}

/// The tonic service implementations.
#[derive(Clone, Debug)]
pub struct GrpcApi {
    service: Service,
}

impl GrpcApi {
    fn authorize<T>(&self, request: &Request<T>) -> Result<(), Status> {
        let presented = request
            .metadata()
            .get("authorization")
            .and_then(|v| v.to_str().ok())
            .map(|v| v.strip_prefix("Bearer ").unwrap_or("").trim());
        self.service.authorize(presented)?;
        Ok(())
    }
}

fn invalid(message: impl Into<String>) -> Status {
    Status::invalid_argument(message)
}

// ---- conversions ----

fn point_in(p: Option<proto::Point>, field: &str) -> Result<[f64; 2], Status> {
    let p = p.ok_or_else(|| invalid(format!("{field} is required")))?;
    Ok([p.x, p.y])
}

fn point_out(p: [f64; 2]) -> proto::Point {
    proto::Point { x: p[0], y: p[1] }
}

fn box_in(b: proto::OrientedBox, field: &str) -> Result<OrientedBox, Status> {
    Ok(OrientedBox {
        center: point_in(b.center, &format!("{field}.center"))?,
        size: [b.width, b.height],
        yaw: b.yaw,
    })
}

fn box_out(b: &OrientedBox) -> proto::OrientedBox {
    proto::OrientedBox {
        center: Some(point_out(b.center)),
        width: b.size[0],
        height: b.size[1],
        yaw: b.yaw,
    }
}

fn world_in(w: proto::World) -> Result<World, Status> {
    let bounds = w
        .bounds
        .ok_or_else(|| invalid("world.bounds is required"))?;
    let boxes = |list: Vec<proto::OrientedBox>, field: &str| {
        list.into_iter()
            .enumerate()
            .map(|(i, b)| box_in(b, &format!("world.{field}[{i}]")))
            .collect::<Result<Vec<_>, _>>()
    };
    Ok(World {
        name: w.name,
        bounds: Bounds {
            min: point_in(bounds.min, "world.bounds.min")?,
            max: point_in(bounds.max, "world.bounds.max")?,
        },
        start: point_in(w.start, "world.start")?,
        goal: point_in(w.goal, "world.goal")?,
        obstacles: boxes(w.obstacles, "obstacles")?,
        walls: boxes(w.walls, "walls")?,
    })
}

/// A world as a protobuf message.
pub fn world_out(w: &World) -> proto::World {
    proto::World {
        name: w.name.clone(),
        bounds: Some(proto::Bounds {
            min: Some(point_out(w.bounds.min)),
            max: Some(point_out(w.bounds.max)),
        }),
        start: Some(point_out(w.start)),
        goal: Some(point_out(w.goal)),
        obstacles: w.obstacles.iter().map(box_out).collect(),
        walls: w.walls.iter().map(box_out).collect(),
    }
}

fn entry_out(e: super::WorldEntry) -> proto::WorldEntry {
    proto::WorldEntry {
        world: Some(world_out(&e.world)),
        id: e.id,
        builtin: e.builtin,
    }
}

fn params_in(json: &str) -> Result<Params, Status> {
    if json.trim().is_empty() {
        return Ok(Params::default());
    }
    let mut de = serde_json::Deserializer::from_str(json);
    serde_path_to_error::deserialize(&mut de).map_err(|e| {
        let path = e.path().to_string();
        invalid(format!("params_json at {path}: {}", e.into_inner()))
    })
}

fn experiment_out(v: ExperimentView) -> proto::Experiment {
    proto::Experiment {
        status: v.status.to_string(),
        progress: Some(proto::Progress {
            planned: v.progress.planned,
            done: v.progress.done,
            failed: v.progress.failed,
        }),
        worlds: v.spec.worlds.clone(),
        planners: v.spec.planners.clone(),
        runs: v.spec.runs,
        seed: v.spec.seed,
        spec_json: serde_json::to_string(&v.spec).expect("specs serialise"),
        created_at: v.created_at,
        id: v.id,
    }
}

/// A run record as a protobuf message.
pub fn run_out(r: &RunRecord) -> proto::Run {
    proto::Run {
        world: r.world.clone(),
        planner: r.planner.clone(),
        run_index: r.run_index,
        seed: r.seed,
        outcome: r.outcome.name().to_string(),
        path: r.path.iter().map(|p| point_out(*p)).collect(),
        paper: r.paper.map(|m| proto::PaperMetrics {
            length: m.length,
            smoothness: m.smoothness,
            safety: m.safety,
        }),
        exact: r.exact.map(exact_out),
        oracle_length: r.oracle_length,
        length_ratio: r.length_ratio,
        sim_time_s: r.sim_time_s,
        wall_ms: r.wall_ms,
        record_json: serde_json::to_string(r).expect("records serialise"),
    }
}

fn exact_out(m: crate::metrics::ExactMetrics) -> proto::ExactMetrics {
    proto::ExactMetrics {
        length: m.length,
        smoothness: m.smoothness,
        max_turn: m.max_turn,
        clearance: m.clearance,
        margin: m.margin,
    }
}

fn front_out(f: Front) -> proto::Front {
    proto::Front {
        world: f.world,
        planner: f.planner,
        front: f.front,
        best: f.best,
        solution: f.solution.map(|s| s.to_vec()).unwrap_or_default(),
        path: f
            .path
            .unwrap_or_default()
            .into_iter()
            .map(point_out)
            .collect(),
    }
}

fn test_out(t: TestResult) -> proto::TestResult {
    proto::TestResult {
        t: t.t,
        df: t.df,
        p: t.p,
        error: t.error.unwrap_or_default(),
    }
}

fn counts_out(c: crate::experiment::KindCounts) -> proto::KindCounts {
    proto::KindCounts {
        student: c.student as u64,
        welch: c.welch as u64,
        paired: c.paired as u64,
    }
}

fn ttests_out(t: TTests) -> proto::TTestsResponse {
    proto::TTestsResponse {
        metrics: t.metrics.name().to_string(),
        reference: t.reference,
        rows: t
            .rows
            .into_iter()
            .map(|r| proto::TTestRow {
                world: r.world,
                metric: r.metric.to_string(),
                opponent: r.opponent,
                reference_mean: r.reference_mean,
                reference_sd: r.reference_sd,
                opponent_mean: r.opponent_mean,
                opponent_sd: r.opponent_sd,
                student: Some(test_out(r.student)),
                welch: Some(test_out(r.welch)),
                paired: Some(test_out(r.paired)),
            })
            .collect(),
        summary: Some(proto::TTestSummary {
            reference: t.summary.reference,
            alpha: t.summary.alpha,
            tests: t.summary.tests as u64,
            better: Some(counts_out(t.summary.better)),
            worse: Some(counts_out(t.summary.worse)),
            text: t.summary.text,
        }),
    }
}

fn world_ref_in(r: Option<proto::plan_request::WorldRef>) -> Result<WorldRef, Status> {
    match r {
        Some(proto::plan_request::WorldRef::WorldId(id)) => Ok(WorldRef::Id(id)),
        Some(proto::plan_request::WorldRef::World(w)) => {
            Ok(WorldRef::Inline(Box::new(world_in(w)?)))
        }
        None => Err(invalid("world_id or world is required")),
    }
}

// ---- services ----

#[tonic::async_trait]
impl Worlds for GrpcApi {
    async fn create_world(
        &self,
        request: Request<proto::CreateWorldRequest>,
    ) -> Result<Response<proto::WorldEntry>, Status> {
        self.authorize(&request)?;
        let r = request.into_inner();
        let world = match r.source {
            Some(proto::create_world_request::Source::World(w)) => {
                if !r.name.is_empty()
                    || r.start.is_some()
                    || r.goal.is_some()
                    || !r.poses.is_empty()
                {
                    return Err(invalid(
                        "name, start, goal and poses are SDF import options; a world carries its own",
                    ));
                }
                world_in(w)?
            }
            Some(proto::create_world_request::Source::Sdf(text)) => {
                let options = SdfImport {
                    name: (!r.name.is_empty()).then_some(r.name),
                    start: r.start.map(|p| [p.x, p.y]),
                    goal: r.goal.map(|p| [p.x, p.y]),
                    poses: (!r.poses.is_empty()).then_some(r.poses),
                };
                self.service.import_sdf(&text, &options)?
            }
            None => return Err(invalid("world or sdf is required")),
        };
        let (_, entry) = self.service.create_world(world).await?;
        Ok(Response::new(entry_out(entry)))
    }

    async fn get_world(
        &self,
        request: Request<proto::GetWorldRequest>,
    ) -> Result<Response<proto::WorldEntry>, Status> {
        let entry = self.service.world(&request.into_inner().id).await?;
        Ok(Response::new(entry_out(entry)))
    }

    async fn list_worlds(
        &self,
        _request: Request<proto::ListWorldsRequest>,
    ) -> Result<Response<proto::ListWorldsResponse>, Status> {
        let worlds = self.service.worlds().await?;
        Ok(Response::new(proto::ListWorldsResponse {
            worlds: worlds.into_iter().map(entry_out).collect(),
        }))
    }
}

type WatchStream = Pin<Box<dyn Stream<Item = Result<proto::Experiment, Status>> + Send>>;

#[tonic::async_trait]
impl Experiments for GrpcApi {
    async fn submit(
        &self,
        request: Request<proto::SubmitRequest>,
    ) -> Result<Response<proto::Experiment>, Status> {
        self.authorize(&request)?;
        let r = request.into_inner();
        let spec = ExperimentSpec {
            worlds: r.worlds,
            planners: r.planners,
            runs: r.runs,
            seed: r.seed,
            params: params_in(&r.params_json)?,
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
        _request: Request<proto::ListExperimentsRequest>,
    ) -> Result<Response<proto::ListExperimentsResponse>, Status> {
        let all = self.service.experiments().await?;
        Ok(Response::new(proto::ListExperimentsResponse {
            experiments: all.into_iter().map(experiment_out).collect(),
        }))
    }

    async fn cancel(
        &self,
        request: Request<proto::GetExperimentRequest>,
    ) -> Result<Response<proto::Experiment>, Status> {
        self.authorize(&request)?;
        let v = self.service.cancel(&request.into_inner().id).await?;
        Ok(Response::new(experiment_out(v)))
    }

    type WatchStream = WatchStream;

    async fn watch(
        &self,
        request: Request<proto::GetExperimentRequest>,
    ) -> Result<Response<WatchStream>, Status> {
        let stream = self.service.watch(&request.into_inner().id).await?;
        Ok(Response::new(Box::pin(
            stream.map(|v| Ok(experiment_out(v))),
        )))
    }

    async fn list_runs(
        &self,
        request: Request<proto::ListRunsRequest>,
    ) -> Result<Response<proto::ListRunsResponse>, Status> {
        let r = request.into_inner();
        let nonempty = |s: String| (!s.is_empty()).then_some(s);
        let page = self
            .service
            .runs(
                &r.id,
                nonempty(r.world),
                nonempty(r.planner),
                (r.limit > 0).then_some(r.limit),
                Some(&r.cursor),
                r.include_trajectory,
            )
            .await?;
        Ok(Response::new(proto::ListRunsResponse {
            runs: page.runs.iter().map(run_out).collect(),
            next: page.next.unwrap_or_default(),
        }))
    }

    async fn get_pareto_front(
        &self,
        request: Request<proto::ParetoRequest>,
    ) -> Result<Response<proto::ParetoResponse>, Status> {
        let r = request.into_inner();
        let metrics = if r.metrics.is_empty() {
            "paper".to_string()
        } else {
            r.metrics
        };
        let fronts = self.service.pareto(&r.id, Some(&metrics)).await?;
        Ok(Response::new(proto::ParetoResponse {
            metrics,
            fronts: fronts.into_iter().map(front_out).collect(),
        }))
    }

    async fn get_t_tests(
        &self,
        request: Request<proto::TTestsRequest>,
    ) -> Result<Response<proto::TTestsResponse>, Status> {
        let r = request.into_inner();
        let t = self
            .service
            .ttests(&r.id, Some(&r.metrics), Some(&r.reference))
            .await?;
        Ok(Response::new(ttests_out(t)))
    }
}

#[tonic::async_trait]
impl Planning for GrpcApi {
    async fn plan(
        &self,
        request: Request<proto::PlanRequest>,
    ) -> Result<Response<proto::Run>, Status> {
        self.authorize(&request)?;
        let r = request.into_inner();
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
                params: params_in(&r.params_json)?,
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
        self.authorize(&request)?;
        let r = request.into_inner();
        let world = match r.world_ref {
            Some(proto::evaluate_request::WorldRef::WorldId(id)) => WorldRef::Id(id),
            Some(proto::evaluate_request::WorldRef::World(w)) => {
                WorldRef::Inline(Box::new(world_in(w)?))
            }
            None => return Err(invalid("world_id or world is required")),
        };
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
