//! Maps and path queries (issue 13): occupancy maps stored under their names,
//! and optimal shortened paths on them for fleet software.
//!
//! A stored map never changes under its id, so what is derived from it is cached
//! without invalidation, in memory, weighed by cells: the decoded maps, and each
//! distance transform per (map, occupied threshold, unknown rule) (the costly
//! part of a first query, shared by every radius), and each planning grid per
//! (map, radius class, threshold, unknown rule). A radius class is what the
//! grid depends on (`Clearance::radius_class`), so radii that give the same
//! grid share one entry and a client cannot grow the cache by varying the
//! radius's last digits. Concurrent first queries of one key compute it once
//! (`quick_cache`'s `get_or_insert_async` makes the others wait for it). Path
//! queries take a permit of the synchronous-planning limit (shared with
//! `/v1/plan`): past it they are refused, not queued.

use super::{blocking, ApiError, ErrorKind, Service};
use crate::store::Insert;
use pathlab_core::geometry::Point;
use pathlab_core::import::rosmap;
use pathlab_core::occupancy::{MapInfo, OccupancyMap};
use pathlab_core::paths::{
    CellChange, Clearance, Inflated, PathAnswer, PathSession, QueryError, Unknown,
};
use pathlab_core::search::Algorithm;
use serde::Serialize;
use std::sync::Arc;

/// The most each cache holds, in cells (decoded maps, a byte a cell) or bytes
/// (planning grids: the mask and the bit lines JPS reads, about 1.3 bytes a cell;
/// distance transforms, 8): a few of the largest maps, or many fleet-sized ones.
const CACHED_CELLS: u64 = 64 * 1024 * 1024;

/// Weighs a cached value by its cells.
#[derive(Clone, Copy, Debug)]
struct Cells;

impl quick_cache::Weighter<String, Arc<OccupancyMap>> for Cells {
    fn weight(&self, _: &String, map: &Arc<OccupancyMap>) -> u64 {
        map.data.len() as u64
    }
}

impl quick_cache::Weighter<InflateKey, Arc<Inflated>> for Cells {
    fn weight(&self, _: &InflateKey, grid: &Arc<Inflated>) -> u64 {
        // A byte a cell, and the bit lines JPS adds (a quarter byte a cell).
        grid.grid.cell_bytes() as u64
    }
}

impl quick_cache::Weighter<ClearanceKey, Arc<Clearance>> for Cells {
    fn weight(&self, _: &ClearanceKey, c: &Arc<Clearance>) -> u64 {
        // Eight bytes a cell: weighed as eight cells.
        c.bytes() as u64
    }
}

/// What a distance transform depends on besides its map.
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
struct ClearanceKey {
    map: String,
    threshold: i64,
    unknown: Unknown,
}

/// What a planning grid depends on besides its map: the radius by its class.
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
struct InflateKey {
    clearance: ClearanceKey,
    radius_class: u64,
}

/// The service's caches of maps and their planning grids.
#[derive(Clone)]
pub(crate) struct MapCache {
    maps: Arc<quick_cache::sync::Cache<String, Arc<OccupancyMap>, Cells>>,
    grids: Arc<quick_cache::sync::Cache<InflateKey, Arc<Inflated>, Cells>>,
    clearances: Arc<quick_cache::sync::Cache<ClearanceKey, Arc<Clearance>, Cells>>,
}

impl Default for MapCache {
    fn default() -> Self {
        MapCache {
            maps: Arc::new(quick_cache::sync::Cache::with_weighter(
                64,
                CACHED_CELLS,
                Cells,
            )),
            grids: Arc::new(quick_cache::sync::Cache::with_weighter(
                64,
                CACHED_CELLS,
                Cells,
            )),
            clearances: Arc::new(quick_cache::sync::Cache::with_weighter(
                16,
                CACHED_CELLS,
                Cells,
            )),
        }
    }
}

impl std::fmt::Debug for MapCache {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("MapCache")
            .field("maps", &self.maps.len())
            .field("grids", &self.grids.len())
            .field("clearances", &self.clearances.len())
            .finish()
    }
}

/// A stored map without its cells.
#[derive(Clone, Debug, PartialEq, Serialize, utoipa::ToSchema)]
pub struct MapSummary {
    /// Id (the map's name).
    pub id: String,
    /// Columns.
    pub width: usize,
    /// Rows.
    pub height: usize,
    /// Cell size (m).
    pub resolution: f64,
    /// Pose of cell (0, 0)'s lower-left corner: x (m), y (m), yaw (rad).
    #[schema(value_type = Vec<f64>, min_items = 3, max_items = 3)]
    pub origin: [f64; 3],
}

impl MapSummary {
    fn new(id: String, info: MapInfo) -> MapSummary {
        MapSummary {
            id,
            width: info.width,
            height: info.height,
            resolution: info.resolution,
            origin: info.origin,
        }
    }
}

/// One page of stored maps, by id.
#[derive(Clone, Debug, PartialEq, Serialize, utoipa::ToSchema)]
pub struct MapPage {
    /// The maps.
    pub maps: Vec<MapSummary>,
    /// The cursor of the next page (the last id of this one), or null on the last.
    pub next: Option<String>,
}

/// Which planning grid: a stored map and the rules that turn it into one.
#[derive(Clone, Debug, PartialEq)]
pub struct PlanningGrid {
    /// The stored map's id.
    pub map: String,
    /// The robot's radius (m): obstacles are grown by it.
    pub robot_radius: f64,
    /// How unknown cells count.
    pub unknown: Unknown,
    /// Cells at or above this value (1..100) are obstacles.
    pub occupied_threshold: i64,
}

/// A path query.
#[derive(Clone, Debug, PartialEq)]
pub struct PathQuery {
    /// The planning grid.
    pub grid: PlanningGrid,
    /// From (m, in the map's frame).
    pub start: Point,
    /// To (m).
    pub goal: Point,
    /// The grid search.
    pub algorithm: Algorithm,
}

/// A path query's answer, with the time the service spent on it.
#[derive(Clone, Debug, PartialEq, Serialize, utoipa::ToSchema)]
pub struct PathReply {
    /// The path and its lengths.
    #[serde(flatten)]
    pub answer: PathAnswer,
    /// Microseconds from the query's arrival at the service to its answer (map
    /// lookup, planning grid, search, shortening; not the transport).
    pub micros: u64,
}

impl Service {
    /// Validates and stores a map under its name; returns whether it was new.
    pub async fn create_map(&self, map: OccupancyMap) -> Result<(bool, MapSummary), ApiError> {
        self.accepting()?;
        let map = blocking("checking the map", move || map.validate().map(|()| map))
            .await?
            .map_err(|e| ApiError::invalid(format!("map: {e}")))?;
        let summary = MapSummary::new(map.name.clone(), map.info());
        let map = Arc::new(map);
        let stored = map.clone();
        let insert = self.store.insert_map(&stored).await?;
        match insert {
            Insert::Created | Insert::Unchanged => {
                self.map_cache.maps.insert(summary.id.clone(), map);
                Ok((insert == Insert::Created, summary))
            }
            Insert::Conflict => Err(ApiError::new(
                ErrorKind::Conflict,
                format!(
                    "a different map named {:?} is already stored; maps are immutable, \
                     give this one another name",
                    summary.id
                ),
            )),
        }
    }

    /// A permit to decode an uploaded map (a ROS import, an 80 MB JSON body):
    /// CPU work, done off the async threads, a bounded number at once.
    pub(crate) fn import_permit(&self) -> Result<tokio::sync::OwnedSemaphorePermit, ApiError> {
        self.imports.enter()
    }

    /// Reads a ROS map_server map: its YAML text and the bytes of its image.
    pub async fn import_ros_map(
        &self,
        yaml: String,
        image: Vec<u8>,
        name: String,
    ) -> Result<OccupancyMap, ApiError> {
        if !super::types::is_world_id(&name) {
            return Err(ApiError::invalid(format!(
                "name {name:?} must be 1 to 64 letters, digits, '.', '_' or '-', starting \
                 with a letter or digit (it is the map's id)"
            )));
        }
        let permit = self.import_permit()?;
        blocking("importing the ROS map", move || {
            let _permit = permit;
            rosmap::import(&yaml, &image, &name)
        })
        .await?
        .map_err(|e| ApiError::invalid(format!("ROS map: {e}")))
    }

    /// A stored map by id.
    pub async fn map(&self, id: &str) -> Result<Arc<OccupancyMap>, ApiError> {
        if let Some(m) = self.map_cache.maps.get(id) {
            return Ok(m);
        }
        let map = self
            .store
            .map(id)
            .await?
            .ok_or_else(|| ApiError::not_found(format!("no map with id {id:?}")))?;
        let map = Arc::new(map);
        self.map_cache.maps.insert(id.to_string(), map.clone());
        Ok(map)
    }

    /// One page of stored maps by id, after `cursor` (a previous page's `next`).
    pub async fn maps(
        &self,
        limit: Option<u32>,
        cursor: Option<&str>,
    ) -> Result<MapPage, ApiError> {
        let limit = super::experiments::page_limit(limit)?;
        if let Some(c) = cursor.filter(|c| !super::types::is_world_id(c)) {
            return Err(ApiError::bad_request(format!(
                "cursor {c:?} is not a map id; give a previous page's next"
            )));
        }
        let rows = self.store.maps(cursor.unwrap_or(""), limit + 1).await?;
        let more = rows.len() > limit as usize;
        let maps: Vec<MapSummary> = rows
            .into_iter()
            .take(limit as usize)
            .map(|m| MapSummary::new(m.id, m.info))
            .collect();
        let next = more.then(|| maps.last().map(|m| m.id.clone())).flatten();
        Ok(MapPage { maps, next })
    }

    /// A stored map drawn as SVG.
    pub async fn occupancy_svg(&self, id: &str) -> Result<String, ApiError> {
        let map = self.map(id).await?;
        blocking("drawing the map", move || crate::plots::occupancy_svg(&map))
            .await?
            .map_err(|e| ApiError::internal(format!("drawing the map: {e}")))
    }

    /// A stored map as a PNG image in map_saver's convention.
    pub async fn occupancy_png(&self, id: &str) -> Result<Vec<u8>, ApiError> {
        let map = self.map(id).await?;
        blocking("encoding the map", move || rosmap::png(&map)).await
    }

    /// The planning grid of a map for one radius, threshold and unknown rule,
    /// from the cache or computed once.
    pub(crate) async fn inflated(&self, g: &PlanningGrid) -> Result<Arc<Inflated>, ApiError> {
        let PlanningGrid {
            map,
            robot_radius,
            unknown,
            occupied_threshold,
        } = g.clone();
        // Checked before the cache so that a bad value never becomes a key.
        if !(robot_radius.is_finite() && robot_radius >= 0.0) {
            return Err(query_error(QueryError::Radius(robot_radius)));
        }
        if !(1..=100).contains(&occupied_threshold) {
            return Err(query_error(QueryError::Threshold(occupied_threshold)));
        }
        let clearance_key = ClearanceKey {
            map: map.clone(),
            threshold: occupied_threshold,
            unknown,
        };
        let clearances = self.map_cache.clearances.clone();
        let clearance = clearances
            .get_or_insert_async(&clearance_key, async {
                let m = self.map(&map).await?;
                blocking("the map's distance transform", move || {
                    Clearance::new(&m, occupied_threshold, unknown)
                })
                .await?
                .map(Arc::new)
                .map_err(query_error)
            })
            .await?;
        let key = InflateKey {
            clearance: clearance_key,
            radius_class: clearance.radius_class(robot_radius).map_err(query_error)?,
        };
        let grids = self.map_cache.grids.clone();
        grids
            .get_or_insert_async(&key, async {
                blocking("inflating the map", move || clearance.inflate(robot_radius))
                    .await?
                    .map(Arc::new)
                    .map_err(query_error)
            })
            .await
    }

    /// An optimal grid path on a stored map, shortened by line of sight.
    pub async fn plan_path(&self, q: PathQuery) -> Result<PathReply, ApiError> {
        let started = std::time::Instant::now();
        let permit = self.plan_permit()?;
        let grid = self.inflated(&q.grid).await?;
        let answer = blocking("planning the path", move || {
            let _permit = permit;
            pathlab_core::paths::plan(&grid, q.start, q.goal, q.algorithm)
        })
        .await?
        .map_err(query_error)?;
        Ok(reply(answer, started))
    }
}

/// The service's budget of session cells ([`super::Limits::session_cells`]).
#[derive(Clone, Debug)]
pub(crate) struct SessionBudget {
    cells: Arc<tokio::sync::Semaphore>,
    total: usize,
}

impl SessionBudget {
    pub(crate) fn new(total: usize) -> Self {
        let total = total.min(tokio::sync::Semaphore::MAX_PERMITS);
        SessionBudget {
            cells: Arc::new(tokio::sync::Semaphore::new(total)),
            total,
        }
    }
}

/// An open path session: its planner, and its share of the session budget
/// (returned when it is dropped).
#[derive(Debug)]
pub struct Session {
    planner: PathSession,
    _cells: tokio::sync::OwnedSemaphorePermit,
}

/// What a session's client sent after opening it.
#[derive(Clone, Debug, PartialEq)]
pub enum SessionStep {
    /// The robot is now here.
    Pose(Point),
    /// These cells of the map changed.
    Update(Vec<CellChange>),
}

/// A session's answer to one step.
#[derive(Clone, Debug, PartialEq)]
pub struct SessionAnswer {
    /// The repaired path, or why there is none now (the session goes on).
    pub result: Result<PathReply, String>,
    /// Planning-grid cells whose blocked state the step changed.
    pub changed_cells: usize,
}

impl Service {
    /// Opens an incremental session on a stored map: the first answer is the path
    /// from `start` to `goal`. A session holds its map's cells out of a budget
    /// shared by all sessions; past it, `QueueFull`.
    pub async fn open_session(
        &self,
        grid: &PlanningGrid,
        start: Point,
        goal: Point,
    ) -> Result<(Session, PathReply), ApiError> {
        self.accepting()?;
        let started = std::time::Instant::now();
        let inflated = self.inflated(grid).await?;
        let map = self.map(&grid.map).await?;
        let cells = u32::try_from(map.data.len()).unwrap_or(u32::MAX);
        let budget = &self.sessions;
        let permit = budget
            .cells
            .clone()
            .try_acquire_many_owned(cells)
            .map_err(|_| {
                ApiError::new(
                    ErrorKind::QueueFull,
                    format!(
                        "open sessions hold {} of {} map cells; this map's {} do not fit now \
                         (close a session, or retry later)",
                        budget.total - budget.cells.available_permits(),
                        budget.total,
                        map.data.len()
                    ),
                )
            })?;
        let g = grid.clone();
        let (planner, first) = blocking("opening the session", move || {
            PathSession::open(
                &map,
                &inflated,
                g.robot_radius,
                g.occupied_threshold,
                g.unknown,
                start,
                goal,
            )
        })
        .await?
        .map_err(query_error)?;
        let session = Session {
            planner,
            _cells: permit,
        };
        Ok((session, reply(first, started)))
    }

    /// One step of a session: the robot moved, or the map changed; the path
    /// repaired. The session comes back with the answer.
    pub async fn session_step(
        &self,
        mut session: Session,
        step: SessionStep,
    ) -> Result<(Session, SessionAnswer), ApiError> {
        blocking("repairing the session's path", move || {
            let started = std::time::Instant::now();
            let answer = match step {
                SessionStep::Pose(p) => SessionAnswer {
                    result: session
                        .planner
                        .move_to(p)
                        .map(|a| reply(a, started))
                        .map_err(|e| e.to_string()),
                    changed_cells: 0,
                },
                SessionStep::Update(changes) => match session.planner.update(&changes) {
                    Ok((changed, result)) => SessionAnswer {
                        result: result.map(|a| reply(a, started)).map_err(|e| e.to_string()),
                        changed_cells: changed,
                    },
                    Err(refused) => SessionAnswer {
                        result: Err(refused.to_string()),
                        changed_cells: 0,
                    },
                },
            };
            (session, answer)
        })
        .await
    }
}

fn reply(answer: PathAnswer, started: std::time::Instant) -> PathReply {
    PathReply {
        answer,
        micros: started.elapsed().as_micros() as u64,
    }
}

/// A query that has no answer is a valid request about an impossible path (422).
fn query_error(e: QueryError) -> ApiError {
    ApiError::invalid(e.to_string())
}
