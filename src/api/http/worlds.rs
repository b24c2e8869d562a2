//! `/v1/worlds`: list, get, and create from a JSON world or a Gazebo SDF world
//! (as XML, or as a multipart upload with BARN's reference path).

use super::extract::{self, NoParams, Path, Query};
use super::{ApiResult, ErrorBody};
use crate::api::{ApiError, ErrorKind, Service, WorldEntry, WorldPage};
use axum::extract::{Request, State};
use axum::http::{header, StatusCode};
use axum::response::{IntoResponse, Response};
use axum::routing::get;
use axum::{Json, Router};
use pathlab_core::geometry::Point;
use pathlab_core::import::sdf::{PoseSource, Preset, SdfOptions};
use pathlab_core::world::World;
use serde::Deserialize;

pub(super) fn router() -> Router<Service> {
    Router::new()
        .route("/v1/worlds", get(list_worlds).post(create_world))
        .route("/v1/worlds/{id}", get(get_world))
}

/// The query of a world listing.
#[derive(Deserialize, utoipa::IntoParams)]
#[serde(deny_unknown_fields)]
#[into_params(parameter_in = Query)]
pub(super) struct WorldListQuery {
    /// Page size, 1 to 1000 (default 100).
    #[param(minimum = 1, maximum = 1000)]
    #[serde(
        default,
        deserialize_with = "pathlab_core::integral::text_unsigned_opt"
    )]
    limit: Option<u32>,
    /// The previous page's `next`.
    #[param(pattern = "^[A-Za-z0-9][A-Za-z0-9._-]{0,63}$")]
    cursor: Option<String>,
}

/// Which poses place an SDF world's models.
#[derive(Clone, Copy, Debug, Deserialize, utoipa::ToSchema)]
#[serde(rename_all = "snake_case")]
pub(super) enum Poses {
    /// The `<state>` block's poses where present (where the boxes really are).
    State,
    /// The models' own `<pose>` elements (what the paper's code read).
    Model,
}

/// The query of an SDF upload.
#[derive(Deserialize, utoipa::IntoParams)]
#[serde(deny_unknown_fields)]
#[into_params(parameter_in = Query)]
pub(super) struct SdfQuery {
    /// SDF only: the world's name, its id (default: the SDF world's name).
    #[param(pattern = "^[A-Za-z0-9][A-Za-z0-9._-]{0,63}$")]
    name: Option<String>,
    /// SDF only: the start as `x,y` (default -4.5,-4.5).
    #[param(pattern = r"^ *-?[0-9]+(\.[0-9]+)? *, *-?[0-9]+(\.[0-9]+)? *$")]
    start: Option<String>,
    /// SDF only: the goal as `x,y` (default 4.5,4.5).
    #[param(pattern = r"^ *-?[0-9]+(\.[0-9]+)? *, *-?[0-9]+(\.[0-9]+)? *$")]
    goal: Option<String>,
    /// SDF only: `state` (default) or `model`.
    poses: Option<Poses>,
    /// SDF only: `barn` sets BARN's start (-2.25, 3), goal (-2.25, 13) and bounds,
    /// and makes every model an obstacle (docs/barn.md); `name` is then required.
    preset: Option<PresetName>,
}

/// An SDF import preset.
#[derive(Clone, Copy, Debug, Deserialize, utoipa::ToSchema)]
#[serde(rename_all = "snake_case")]
pub(super) enum PresetName {
    /// The BARN benchmark's worlds.
    Barn,
}

impl SdfQuery {
    fn is_empty(&self) -> bool {
        self.name.is_none()
            && self.start.is_none()
            && self.goal.is_none()
            && self.poses.is_none()
            && self.preset.is_none()
    }
}

/// A plain decimal (`-?digits(.digits)?` within spaces): exactly what the
/// documented pattern of `start` and `goal` allows.
fn plain_decimal(text: &str) -> Option<f64> {
    let t = text.trim_matches(' ');
    let digits = t.strip_prefix('-').unwrap_or(t);
    let (int, frac) = digits.split_once('.').unwrap_or((digits, "0"));
    let all_digits = |s: &str| !s.is_empty() && s.bytes().all(|b| b.is_ascii_digit());
    if !(all_digits(int) && all_digits(frac)) {
        return None;
    }
    t.parse::<f64>().ok().filter(|v| v.is_finite())
}

fn parse_point(text: &str, what: &str) -> ApiResult<Point> {
    let parts: Vec<&str> = text.split(',').collect();
    let nums: Vec<f64> = parts.iter().filter_map(|p| plain_decimal(p)).collect();
    if parts.len() != 2 || nums.len() != 2 {
        return Err(ApiError::bad_request(format!(
            "{what} {text:?} must be \"x,y\" with two finite numbers"
        )));
    }
    Ok([nums[0], nums[1]])
}

fn is_xml(content_type: Option<&str>) -> bool {
    content_type.is_some_and(|t| t.starts_with("application/xml") || t.starts_with("text/xml"))
}

/// The SDF import options of an upload's query.
fn sdf_options(q: SdfQuery) -> ApiResult<SdfOptions> {
    Ok(SdfOptions {
        name: q.name,
        start: q.start.map(|s| parse_point(&s, "start")).transpose()?,
        goal: q.goal.map(|s| parse_point(&s, "goal")).transpose()?,
        poses: match q.poses {
            None | Some(Poses::State) => PoseSource::State,
            Some(Poses::Model) => PoseSource::Model,
        },
        preset: q.preset.map(|PresetName::Barn| Preset::Barn),
    })
}

/// A Gazebo SDF world as `multipart/form-data`, with BARN's reference path.
#[derive(utoipa::ToSchema)]
#[allow(dead_code)] // A schema only: the parts are read one by one.
pub(super) struct WorldUpload {
    /// The Gazebo SDF world (a BARN `world_N.world`, with `?preset=barn&name=world_N`).
    #[schema(format = Binary, value_type = String)]
    sdf: Vec<u8>,
    /// BARN's `path_N.npy` for the world: the reference path BARN's score takes
    /// t_opt from (`/v1/experiments/{id}/barn` needs it).
    #[schema(format = Binary, value_type = String)]
    reference_npy: Option<Vec<u8>>,
}

#[utoipa::path(post, path = "/v1/worlds", tag = "worlds",
    request_body(description = "A world as JSON, or a Gazebo SDF world as XML, or as multipart/form-data with the parts `sdf` and optionally `reference_npy` (BARN's path_N.npy, the reference path BARN's score needs); with SDF, name, start, goal, poses and preset may be given in the query (with a JSON body they are refused)",
        content((World = "application/json"), (String = "application/xml"), (WorldUpload = "multipart/form-data"))),
    params(SdfQuery),
    responses((status = 201, description = "Stored; Location names it", body = WorldEntry),
        (status = 507, description = "No room in the store: its filesystem is under --min-free-disk, or its disk is full; nothing stored", body = ErrorBody),
        (status = 200, description = "The same world was already stored", body = WorldEntry),
        (status = 400, description = "Malformed JSON, multipart body or query", body = ErrorBody), (status = 409, description = "A different world has that name, or it is a built-in world's", body = ErrorBody),
        (status = 413, description = "Body over the limit", body = ErrorBody), (status = 415, description = "Neither JSON, XML nor multipart", body = ErrorBody), (status = 422, description = "Invalid world (start or goal blocked, too many boxes, too large), SDF or reference_npy, a multipart part missing, unknown or twice, or SDF options with a JSON body", body = ErrorBody)),
    security(("bearer" = [])))]
pub(super) async fn create_world(
    State(service): State<Service>,
    Query(q): Query<SdfQuery>,
    request: Request,
) -> ApiResult<Response> {
    let ct = extract::content_type(request.headers()).map(|t| t.to_ascii_lowercase());
    let world: World = if extract::is_multipart(ct.as_deref()) {
        let limit = service.limits.body_bytes;
        let mut parts = extract::multipart_parts(
            request,
            &service,
            &["sdf", "reference_npy"],
            "the world upload",
            limit,
        )
        .await?;
        let sdf = parts[0]
            .take()
            .ok_or_else(|| ApiError::invalid("multipart part \"sdf\" is missing"))?;
        let text = std::str::from_utf8(&sdf.bytes)
            .map_err(|e| ApiError::invalid(format!("multipart part \"sdf\" is not UTF-8: {e}")))?;
        let npy = parts[1].take().map(|p| p.bytes);
        service.import_sdf_with_reference(text, &sdf_options(q)?, npy.as_deref())?
    } else if is_xml(ct.as_deref()) {
        let bytes = extract::body(request, &service).await?;
        let text = std::str::from_utf8(&bytes)
            .map_err(|e| ApiError::bad_request(format!("the SDF body is not UTF-8: {e}")))?;
        service.import_sdf(text, &sdf_options(q)?)?
    } else if extract::is_json_type(ct.as_deref()) {
        let bytes = extract::body(request, &service).await?;
        // Refused as invalid (422) rather than malformed: the query is well formed,
        // it just does not go with this body, which a schema cannot say.
        if !q.is_empty() {
            return Err(ApiError::invalid(
                "name, start, goal, poses and preset are SDF import options; a JSON world carries its own",
            ));
        }
        extract::parse_json(&bytes, "world")?
    } else {
        // The body is read before the refusal, so that the connection stays usable.
        extract::body(request, &service).await?;
        return Err(ApiError::new(
            ErrorKind::UnsupportedMediaType,
            format!(
                "Content-Type {:?} is not accepted; send a world as application/json, a \
                 Gazebo SDF world as application/xml, or one as multipart/form-data (parts \
                 sdf and, for BARN's score, reference_npy)",
                ct.unwrap_or_default()
            ),
        ));
    };
    let (created, entry) = service.create_world(world).await?;
    let status = if created {
        StatusCode::CREATED
    } else {
        StatusCode::OK
    };
    let location = format!("/v1/worlds/{}", entry.id);
    Ok((status, [(header::LOCATION, location)], Json(entry)).into_response())
}

#[utoipa::path(get, path = "/v1/worlds", tag = "worlds",
    params(WorldListQuery),
    responses((status = 200, description = "One page of worlds: built-in ones, then stored ones by id", body = WorldPage)))]
pub(super) async fn list_worlds(
    State(service): State<Service>,
    Query(q): Query<WorldListQuery>,
) -> ApiResult<Json<WorldPage>> {
    Ok(Json(service.worlds(q.limit, q.cursor.as_deref()).await?))
}

#[utoipa::path(get, path = "/v1/worlds/{id}", tag = "worlds",
    params(("id" = String, Path, description = "World id")),
    responses((status = 200, description = "The world", body = WorldEntry), (status = 404, description = "No such world", body = ErrorBody)))]
pub(super) async fn get_world(
    State(service): State<Service>,
    Path(id): Path<String>,
    _: Query<NoParams>,
) -> ApiResult<Json<WorldEntry>> {
    Ok(Json(service.world(&id).await?))
}
