//! `/v1/maps` (occupancy maps: create from map JSON or a multipart upload of a
//! ROS map_server YAML and its image, list a page at a time, get, draw) and
//! `/v1/paths` (a path query on a stored map).

use super::extract::{self, Json, NoParams, Path, Query};
use super::{ApiResult, ErrorBody};
use crate::api::{
    ApiError, ErrorKind, MapPage, MapSummary, PathQuery, PathReply, PlanningGrid, Service,
};
use axum::extract::{DefaultBodyLimit, Request, State};
use axum::http::{header, StatusCode};
use axum::response::{IntoResponse, Response};
use axum::routing::{get, post};
use axum::Router;
use pathlab_core::geometry::Point;
use pathlab_core::occupancy::OccupancyMap;
use pathlab_core::paths::Unknown;
use pathlab_core::schema::PointSchema;
use pathlab_core::search::Algorithm;
use serde::Deserialize;

/// The route of map uploads below, whose body limit is the map limit (the
/// routes stay literals, which the OpenAPI test reads; a map under the map
/// limit getting `100 Continue` is tested).
pub(super) const UPLOAD_ROUTE: &str = "/v1/maps";

pub(super) fn router(map_body_bytes: usize) -> Router<Service> {
    Router::new()
        .route(
            "/v1/maps",
            get(list_maps)
                .post(create_map)
                .layer(DefaultBodyLimit::max(map_body_bytes)),
        )
        .route("/v1/maps/{id}", get(get_map))
        .route("/v1/maps/{id}/map.svg", get(map_svg))
        .route("/v1/maps/{id}/map.png", get(map_png))
        .route("/v1/paths", post(plan_path))
}

/// The query of a map upload.
#[derive(Deserialize, utoipa::IntoParams)]
#[serde(deny_unknown_fields)]
#[into_params(parameter_in = Query)]
pub(super) struct MapUploadQuery {
    /// Multipart only: the map's name, its id (default: the `name` part, else the
    /// YAML file's name without its extension).
    #[param(pattern = "^[A-Za-z0-9][A-Za-z0-9._-]{0,63}$")]
    name: Option<String>,
}

/// A ROS map_server map as `multipart/form-data`.
#[derive(utoipa::ToSchema)]
#[allow(dead_code)] // A schema only: the parts are read one by one.
pub(super) struct MapUpload {
    /// The map's YAML file (map_server's keys: image, resolution, origin, negate,
    /// occupied_thresh, free_thresh, mode).
    #[schema(format = Binary, value_type = String)]
    yaml: Vec<u8>,
    /// The image it names: PGM (P5 or P2) or PNG.
    #[schema(format = Binary, value_type = String)]
    image: Vec<u8>,
    /// The map's name (default: the YAML file's name without its extension).
    #[schema(pattern = "^[A-Za-z0-9][A-Za-z0-9._-]{0,63}$")]
    name: Option<String>,
}

#[utoipa::path(post, path = "/v1/maps", tag = "maps",
    request_body(description = "pathlab's map JSON (the OccupancyGrid shape), or a ROS map_server map as multipart/form-data: the parts `yaml` and `image`, and optionally `name`",
        content((OccupancyMap = "application/json"), (MapUpload = "multipart/form-data"))),
    params(MapUploadQuery),
    responses((status = 201, description = "Stored; Location names it", body = MapSummary),
        (status = 507, description = "No room in the store: its filesystem is under --min-free-disk, or its disk is full; nothing stored", body = ErrorBody),
        (status = 200, description = "The same map was already stored", body = MapSummary),
        (status = 400, description = "Malformed JSON, multipart body or query", body = ErrorBody), (status = 409, description = "A different map has that name", body = ErrorBody),
        (status = 413, description = "Body over the map limit", body = ErrorBody), (status = 415, description = "Neither JSON nor multipart", body = ErrorBody),
        (status = 422, description = "Invalid map (sizes, values, name), YAML (the key named) or image (the byte offset named), or a name with a JSON body", body = ErrorBody),
        (status = 429, description = "Too many map uploads decoding (Retry-After)", body = ErrorBody)),
    security(("bearer" = [])))]
pub(super) async fn create_map(
    State(service): State<Service>,
    Query(q): Query<MapUploadQuery>,
    request: Request,
) -> ApiResult<Response> {
    let ct = extract::content_type(request.headers()).map(|t| t.to_ascii_lowercase());
    let map = if extract::is_multipart(ct.as_deref()) {
        let upload = read_upload(request, &service).await?;
        let name =
            match (q.name, upload.name, upload.yaml_stem) {
                (Some(n), _, _) | (None, Some(n), _) | (None, None, Some(n)) => n,
                (None, None, None) => return Err(ApiError::invalid(
                    "name is required: give ?name=, a name part, or a file name on the yaml part",
                )),
            };
        let yaml = String::from_utf8(upload.yaml).map_err(|e| {
            ApiError::invalid(format!(
                "ROS map: the YAML is not UTF-8: {}",
                e.utf8_error()
            ))
        })?;
        service.import_ros_map(yaml, upload.image, name).await?
    } else if extract::is_json_type(ct.as_deref()) {
        // The body is read before any refusal, so that the connection stays usable.
        let bytes = extract::body_within(request, service.limits.map_body_bytes).await?;
        if q.name.is_some() {
            return Err(ApiError::invalid(
                "name is a multipart upload option; map JSON carries its own name",
            ));
        }
        let permit = service.import_permit()?;
        crate::api::blocking("parsing the map", move || {
            let _permit = permit;
            extract::parse_json::<OccupancyMap>(&bytes, "map")
        })
        .await??
    } else {
        extract::body_within(request, service.limits.map_body_bytes).await?;
        return Err(ApiError::new(
            ErrorKind::UnsupportedMediaType,
            format!(
                "Content-Type {:?} is not accepted; send map JSON as application/json or a \
                 ROS map (yaml and image parts) as multipart/form-data",
                ct.unwrap_or_default()
            ),
        ));
    };
    let (created, summary) = service.create_map(map).await?;
    let status = if created {
        StatusCode::CREATED
    } else {
        StatusCode::OK
    };
    let location = format!("/v1/maps/{}", summary.id);
    Ok((status, [(header::LOCATION, location)], axum::Json(summary)).into_response())
}

/// The parts of a map upload.
struct Upload {
    yaml: Vec<u8>,
    image: Vec<u8>,
    name: Option<String>,
    /// The yaml part's file name without its extension.
    yaml_stem: Option<String>,
}

/// Reads the upload's parts.
async fn read_upload(request: Request, service: &Service) -> ApiResult<Upload> {
    let limit = service.limits.map_body_bytes;
    let mut parts = extract::multipart_parts(
        request,
        service,
        &["yaml", "image", "name"],
        "the map upload",
        limit,
    )
    .await?;
    let name = parts[2]
        .take()
        .map(|n| {
            String::from_utf8(n.bytes)
                .map_err(|_| ApiError::invalid("multipart part \"name\" is not UTF-8"))
        })
        .transpose()?;
    let yaml = parts[0]
        .take()
        .ok_or_else(|| ApiError::invalid("multipart part \"yaml\" is missing"))?;
    let image = parts[1]
        .take()
        .ok_or_else(|| ApiError::invalid("multipart part \"image\" is missing"))?;
    let yaml_stem = yaml
        .file_name
        .as_deref()
        .and_then(|f| std::path::Path::new(f).file_stem())
        .map(|s| s.to_string_lossy().into_owned());
    Ok(Upload {
        yaml: yaml.bytes,
        image: image.bytes,
        name,
        yaml_stem,
    })
}

/// The query of the map list.
#[derive(Deserialize, utoipa::IntoParams)]
#[serde(deny_unknown_fields)]
#[into_params(parameter_in = Query)]
pub(super) struct MapListQuery {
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

#[utoipa::path(get, path = "/v1/maps", tag = "maps",
    params(MapListQuery),
    responses((status = 200, description = "Stored maps by id, without their cells", body = MapPage)))]
pub(super) async fn list_maps(
    State(service): State<Service>,
    Query(q): Query<MapListQuery>,
) -> ApiResult<axum::Json<MapPage>> {
    Ok(axum::Json(
        service.maps(q.limit, q.cursor.as_deref()).await?,
    ))
}

#[utoipa::path(get, path = "/v1/maps/{id}", tag = "maps",
    params(("id" = String, Path, description = "Map id")),
    responses((status = 200, description = "The map", body = OccupancyMap), (status = 404, description = "No such map", body = ErrorBody)))]
pub(super) async fn get_map(
    State(service): State<Service>,
    Path(id): Path<String>,
    _: Query<NoParams>,
) -> ApiResult<Response> {
    let map = service.map(&id).await?;
    let json = crate::api::blocking("encoding the map", move || map.to_json()).await?;
    Ok(([(header::CONTENT_TYPE, "application/json")], json).into_response())
}

#[utoipa::path(get, path = "/v1/maps/{id}/map.svg", tag = "maps",
    params(("id" = String, Path, description = "Map id")),
    responses((status = 200, description = "The map to scale: occupied black, unknown grey", content_type = "image/svg+xml", body = String), (status = 404, description = "No such map", body = ErrorBody)))]
pub(super) async fn map_svg(
    State(service): State<Service>,
    Path(id): Path<String>,
    _: Query<NoParams>,
) -> ApiResult<Response> {
    let svg = service.occupancy_svg(&id).await?;
    Ok((
        [(header::CONTENT_TYPE, "image/svg+xml; charset=utf-8")],
        svg,
    )
        .into_response())
}

#[utoipa::path(get, path = "/v1/maps/{id}/map.png", tag = "maps",
    params(("id" = String, Path, description = "Map id")),
    responses((status = 200, description = "The map as map_saver writes it: 8-bit grey, one pixel per cell, 254 free, 0 occupied, 205 unknown, the last row on top", content_type = "image/png", body = Vec<u8>), (status = 404, description = "No such map", body = ErrorBody)))]
pub(super) async fn map_png(
    State(service): State<Service>,
    Path(id): Path<String>,
    _: Query<NoParams>,
) -> ApiResult<Response> {
    let png = service.occupancy_png(&id).await?;
    Ok(([(header::CONTENT_TYPE, "image/png")], png).into_response())
}

/// The schema of a grid search's name.
pub(super) struct AlgorithmName;

impl utoipa::PartialSchema for AlgorithmName {
    fn schema() -> utoipa::openapi::RefOr<utoipa::openapi::schema::Schema> {
        use utoipa::openapi::schema::{ObjectBuilder, Type};
        ObjectBuilder::new()
            .schema_type(Type::String)
            .enum_values(Some(Algorithm::ALL.map(Algorithm::name)))
            .description(Some("A grid search"))
            .into()
    }
}

impl utoipa::ToSchema for AlgorithmName {
    fn name() -> std::borrow::Cow<'static, str> {
        "AlgorithmName".into()
    }
}

/// `POST /v1/paths`: a path query on a stored map.
#[derive(Deserialize, utoipa::ToSchema)]
#[serde(deny_unknown_fields)]
pub struct PathBody {
    /// The stored map's id.
    #[schema(pattern = "^[A-Za-z0-9][A-Za-z0-9._-]{0,63}$")]
    map: String,
    /// From `[x, y]` (m, in the map's frame).
    #[schema(value_type = PointSchema)]
    start: Point,
    /// To `[x, y]` (m).
    #[schema(value_type = PointSchema)]
    goal: Point,
    /// The grid search (default jps); all give optimal octile paths.
    #[serde(default = "default_algorithm")]
    #[schema(value_type = AlgorithmName, default = "jps")]
    algorithm: String,
    /// The robot's radius (m, default 0: a point): cells whose centre is within it
    /// of an obstacle cell's centre are blocked.
    #[serde(default)]
    #[schema(minimum = 0.0)]
    robot_radius: f64,
    /// How unknown cells (-1) count (default free, as Nav2's planners allow unknown).
    #[serde(default = "default_unknown")]
    unknown: Unknown,
    /// Cells at or above this value are obstacles, 1 to 100 (default 65, map_server's
    /// occupied_thresh).
    #[serde(
        default = "default_threshold",
        deserialize_with = "pathlab_core::integral::signed"
    )]
    #[schema(minimum = 1, maximum = 100, default = 65)]
    occupied_threshold: i64,
}

fn default_algorithm() -> String {
    "jps".into()
}

fn default_unknown() -> Unknown {
    Unknown::Free
}

fn default_threshold() -> i64 {
    65
}

impl PathBody {
    fn query(self) -> ApiResult<PathQuery> {
        let algorithm: Algorithm = self.algorithm.parse().map_err(|_| {
            ApiError::invalid(format!(
                "algorithm {:?} is not a grid search; expected one of {}",
                self.algorithm,
                Algorithm::ALL.map(Algorithm::name).join(", ")
            ))
        })?;
        Ok(PathQuery {
            grid: PlanningGrid {
                map: self.map,
                robot_radius: self.robot_radius,
                unknown: self.unknown,
                occupied_threshold: self.occupied_threshold,
            },
            start: self.start,
            goal: self.goal,
            algorithm,
        })
    }
}

#[utoipa::path(post, path = "/v1/paths", tag = "maps",
    request_body(content = PathBody, content_type = "application/json"),
    responses((status = 200, description = "An optimal octile grid path, shortened by line of sight", body = PathReply),
        (status = 400, description = "Malformed JSON", body = ErrorBody), (status = 404, description = "No such map", body = ErrorBody),
        (status = 413, description = "Body over the limit", body = ErrorBody), (status = 415, description = "Not JSON", body = ErrorBody),
        (status = 422, description = "Start or goal off the map or inside an inflated obstacle, no path, or a bad radius, threshold or algorithm; the message names which", body = ErrorBody),
        (status = 429, description = "Too many plans and path queries computing (Retry-After)", body = ErrorBody)),
    security(("bearer" = [])))]
pub(super) async fn plan_path(
    State(service): State<Service>,
    _: Query<NoParams>,
    Json(body): Json<PathBody>,
) -> ApiResult<axum::Json<PathReply>> {
    Ok(axum::Json(service.plan_path(body.query()?).await?))
}
