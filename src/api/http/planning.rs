//! Synchronous planning: `POST /v1/plan` (one run now) and `POST /v1/evaluate`
//! (both metric sets of a given path).

use super::extract::{from_value, Json, NoParams, Query};
use super::{ApiResult, ErrorBody};
use crate::api::{ApiError, PlanRequest, Service, WorldRef};
use axum::extract::State;
use axum::routing::post;
use axum::Router;
use pathlab_core::geometry::Point;
use pathlab_core::metrics::Metrics;
use pathlab_core::profile::RobotProfile;
use pathlab_core::run::{Params, RunRecord};
use pathlab_core::schema::PointSchema;
use pathlab_core::world::World;
use serde::Deserialize;

pub(super) fn router() -> Router<Service> {
    Router::new()
        .route("/v1/plan", post(plan))
        .route("/v1/evaluate", post(evaluate))
}

/// The schema of `world` in plan and evaluate bodies: a world's id or a world.
pub(super) struct WorldOrId;

impl utoipa::PartialSchema for WorldOrId {
    fn schema() -> utoipa::openapi::RefOr<utoipa::openapi::schema::Schema> {
        use utoipa::openapi::schema::OneOfBuilder;
        use utoipa::openapi::Ref;
        OneOfBuilder::new()
            .item(Ref::from_schema_name("WorldId"))
            .item(Ref::from_schema_name("World"))
            .description(Some("A stored or built-in world's id, or a world"))
            .into()
    }
}

impl utoipa::ToSchema for WorldOrId {
    fn name() -> std::borrow::Cow<'static, str> {
        "WorldOrId".into()
    }

    fn schemas(
        schemas: &mut Vec<(
            String,
            utoipa::openapi::RefOr<utoipa::openapi::schema::Schema>,
        )>,
    ) {
        use utoipa::PartialSchema as _;
        schemas.push(("WorldId".into(), crate::api::types::WorldId::schema()));
        schemas.push(("World".into(), World::schema()));
        <World as utoipa::ToSchema>::schemas(schemas);
    }
}

fn world_ref(value: serde_json::Value) -> ApiResult<WorldRef> {
    match value {
        serde_json::Value::String(id) => Ok(WorldRef::Id(id)),
        v @ serde_json::Value::Object(_) => Ok(WorldRef::Inline(Box::new(from_value(v, "world")?))),
        _ => Err(ApiError::invalid(
            "world must be a world id (a string) or a world object",
        )),
    }
}

/// `POST /v1/plan`: one run now.
#[derive(Deserialize, utoipa::ToSchema)]
#[serde(deny_unknown_fields)]
pub struct PlanBody {
    /// A world id, or a world object.
    #[schema(value_type = WorldOrId)]
    world: serde_json::Value,
    /// The planner (default psofs).
    #[serde(default = "default_planner")]
    #[schema(value_type = crate::api::types::PlannerName, default = "psofs")]
    planner: String,
    /// The seed (default 1).
    #[serde(
        default = "default_seed",
        deserialize_with = "pathlab_core::integral::unsigned"
    )]
    #[schema(minimum = 0, maximum = 18446744073709551615_u64, default = 1)]
    seed: u64,
    /// The run index (default 0), which with the seed picks the random draws.
    #[serde(default, deserialize_with = "pathlab_core::integral::unsigned")]
    #[schema(minimum = 0, maximum = 4294967295_u64, default = 0)]
    run_index: u32,
    /// Overrides the world's start.
    #[schema(value_type = Option<PointSchema>)]
    start: Option<Point>,
    /// Overrides the world's goal.
    #[schema(value_type = Option<PointSchema>)]
    goal: Option<Point>,
    /// The robot whose figures `params` starts from (default burger).
    #[serde(default)]
    robot: RobotProfile,
    /// Simulation and planner parameters, each field defaulting to the robot's.
    #[serde(default)]
    #[schema(value_type = Option<Params>)]
    params: Option<serde_json::Value>,
    /// Include the executed trajectory (default true).
    #[serde(default = "default_true")]
    #[schema(default = true)]
    trajectory: bool,
}

fn default_planner() -> String {
    "psofs".into()
}

fn default_seed() -> u64 {
    1
}

fn default_true() -> bool {
    true
}

#[utoipa::path(post, path = "/v1/plan", tag = "planning",
    request_body(content = PlanBody, content_type = "application/json"),
    responses((status = 200, description = "One run, as pathlab run prints it", body = RunRecord),
        (status = 400, description = "Malformed JSON", body = ErrorBody), (status = 404, description = "No such world", body = ErrorBody),
        (status = 413, description = "Body over the limit", body = ErrorBody), (status = 415, description = "Not JSON", body = ErrorBody),
        (status = 422, description = "Invalid world, start or goal, or parameters that conflict", body = ErrorBody),
        (status = 429, description = "Too many plans computing", body = ErrorBody)),
    security(("bearer" = [])))]
pub(super) async fn plan(
    State(service): State<Service>,
    _: Query<NoParams>,
    Json(b): Json<PlanBody>,
) -> ApiResult<axum::Json<RunRecord>> {
    let params = match &b.params {
        None => b.robot.params(),
        Some(overrides) => b
            .robot
            .params_under(overrides, "params")
            .map_err(|e| ApiError::invalid(format!("plan request at {e}")))?,
    };
    let mut record = service
        .plan(PlanRequest {
            world: world_ref(b.world)?,
            planner: b.planner,
            seed: b.seed,
            run_index: b.run_index,
            start: b.start,
            goal: b.goal,
            params,
        })
        .await?;
    if !b.trajectory {
        record.trajectory.clear();
    }
    Ok(axum::Json(record))
}

/// `POST /v1/evaluate`: score a path.
#[derive(Deserialize, utoipa::ToSchema)]
#[serde(deny_unknown_fields)]
pub struct EvaluateBody {
    /// A world id, or a world object.
    #[schema(value_type = WorldOrId)]
    world: serde_json::Value,
    /// The turning points, at least two.
    #[schema(value_type = Vec<PointSchema>, min_items = 2)]
    path: Vec<Point>,
}

#[utoipa::path(post, path = "/v1/evaluate", tag = "planning",
    request_body(content = EvaluateBody, content_type = "application/json"),
    responses((status = 200, description = "Both metric sets", body = Metrics),
        (status = 400, description = "Malformed JSON", body = ErrorBody), (status = 404, description = "No such world", body = ErrorBody),
        (status = 413, description = "Body over the limit", body = ErrorBody), (status = 415, description = "Not JSON", body = ErrorBody),
        (status = 422, description = "Invalid path or world", body = ErrorBody)),
    security(("bearer" = [])))]
pub(super) async fn evaluate(
    State(service): State<Service>,
    _: Query<NoParams>,
    Json(b): Json<EvaluateBody>,
) -> ApiResult<axum::Json<Metrics>> {
    Ok(axum::Json(
        service.evaluate(world_ref(b.world)?, b.path).await?,
    ))
}
