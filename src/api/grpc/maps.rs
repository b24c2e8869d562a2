//! `pathlab.v1.Maps` and `pathlab.v1.Paths`: occupancy maps and path queries, the
//! operations of `/v1/maps` and `/v1/paths`.

use super::convert::{point_in, point_out};
use super::proto::maps_server::Maps;
use super::proto::paths_server::Paths;
use super::{invalid, proto, session, GrpcApi};
use crate::api::{MapSummary, PathQuery, PathReply, PlanningGrid, SessionStep};
use pathlab_core::occupancy::{MapInfo, OccupancyMap};
use pathlab_core::paths::CellChange;
use pathlab_core::search::Algorithm;
use tonic::{Request, Response, Status};

fn info_in(info: Option<proto::MapMetaData>) -> Result<MapInfo, Status> {
    let i = info.ok_or_else(|| invalid("map.info is required"))?;
    let origin = point_in(i.origin, "map.info.origin")?;
    Ok(MapInfo {
        resolution: i.resolution,
        origin: [origin[0], origin[1], i.origin_yaw],
        width: i.width as usize,
        height: i.height as usize,
    })
}

fn info_out(i: MapInfo) -> proto::MapMetaData {
    proto::MapMetaData {
        resolution: i.resolution,
        // Validated maps have at most MAX_CELLS cells, so each side fits.
        width: i.width as u32,
        height: i.height as u32,
        origin: Some(point_out([i.origin[0], i.origin[1]])),
        origin_yaw: i.origin[2],
    }
}

/// The map a message carries (checked by the service, which names the field).
fn map_in(m: proto::OccupancyGrid) -> Result<OccupancyMap, Status> {
    let info = info_in(m.info)?;
    let data = m.data.iter().map(|&b| b as i8).collect();
    Ok(OccupancyMap::from_info(m.name, info, data))
}

fn map_out(m: &OccupancyMap) -> proto::OccupancyGrid {
    proto::OccupancyGrid {
        name: m.name.clone(),
        info: Some(info_out(m.info())),
        data: m.data.iter().map(|&v| v as u8).collect(),
    }
}

fn summary_out(s: MapSummary) -> proto::MapSummary {
    proto::MapSummary {
        id: s.id,
        info: Some(info_out(MapInfo {
            resolution: s.resolution,
            origin: s.origin,
            width: s.width,
            height: s.height,
        })),
    }
}

#[tonic::async_trait]
impl Maps for GrpcApi {
    async fn create_map(
        &self,
        request: Request<proto::CreateMapRequest>,
    ) -> Result<Response<proto::CreateMapResponse>, Status> {
        let map = match request.into_inner().source {
            Some(proto::create_map_request::Source::Map(m)) => map_in(m)?,
            Some(proto::create_map_request::Source::Ros(r)) => {
                if r.name.is_empty() {
                    return Err(invalid("ros.name is required"));
                }
                self.service.import_ros_map(r.yaml, r.image, r.name).await?
            }
            None => return Err(invalid("map or ros is required")),
        };
        let (created, summary) = self.service.create_map(map).await?;
        Ok(Response::new(proto::CreateMapResponse {
            map: Some(summary_out(summary)),
            created,
        }))
    }

    async fn get_map(
        &self,
        request: Request<proto::GetMapRequest>,
    ) -> Result<Response<proto::OccupancyGrid>, Status> {
        let map = self.service.map(&request.into_inner().id).await?;
        Ok(Response::new(map_out(&map)))
    }

    async fn list_maps(
        &self,
        request: Request<proto::ListMapsRequest>,
    ) -> Result<Response<proto::ListMapsResponse>, Status> {
        let r = request.into_inner();
        let page = self
            .service
            .maps(
                (r.limit != 0).then_some(r.limit),
                (!r.cursor.is_empty()).then_some(r.cursor.as_str()),
            )
            .await?;
        Ok(Response::new(proto::ListMapsResponse {
            maps: page.maps.into_iter().map(summary_out).collect(),
            next: page.next.unwrap_or_default(),
        }))
    }
}

/// A path query from its message; empty strings and zeros take the defaults.
fn query_in(r: proto::PathRequest) -> Result<PathQuery, Status> {
    let algorithm = match r.algorithm.as_str() {
        "" => Algorithm::Jps,
        name => name.parse().map_err(|_| {
            invalid(format!(
                "algorithm {name:?} is not a grid search; expected one of {}",
                Algorithm::ALL.map(Algorithm::name).join(", ")
            ))
        })?,
    };
    Ok(PathQuery {
        start: point_in(r.start, "start")?,
        goal: point_in(r.goal, "goal")?,
        grid: grid_in(r.map, r.robot_radius, r.unknown, r.occupied_threshold)?,
        algorithm,
    })
}

/// The planning grid a request names; empty strings and zeros take the defaults.
fn grid_in(
    map: String,
    robot_radius: f64,
    unknown: i32,
    occupied_threshold: u32,
) -> Result<PlanningGrid, Status> {
    let unknown = super::convert::unknown_in(unknown)?;
    Ok(PlanningGrid {
        map,
        robot_radius,
        unknown,
        occupied_threshold: match occupied_threshold {
            0 => 65,
            t => i64::from(t),
        },
    })
}

fn path_out(reply: PathReply) -> proto::PathResponse {
    let a = reply.answer;
    proto::PathResponse {
        path: a.path.into_iter().map(point_out).collect(),
        length: a.length,
        grid_length: a.grid_length,
        expanded: a.expanded as u64,
        micros: reply.micros,
    }
}

/// A session message after the first, as a step.
fn step_in(m: proto::SessionRequest) -> Result<SessionStep, Status> {
    use proto::session_request::Message;
    match m.message {
        Some(Message::Pose(p)) => Ok(SessionStep::Pose([p.x, p.y])),
        Some(Message::Update(u)) => Ok(SessionStep::Update(
            u.cells
                .iter()
                .map(|c| CellChange {
                    x: c.x as usize,
                    y: c.y as usize,
                    value: c.value,
                })
                .collect(),
        )),
        Some(Message::Open(_)) => Err(invalid("the session is open already: send pose or update")),
        None => Err(invalid("a session message needs pose or update")),
    }
}

#[tonic::async_trait]
impl Paths for GrpcApi {
    type SessionStream = std::pin::Pin<
        Box<dyn tokio_stream::Stream<Item = Result<proto::SessionResponse, Status>> + Send>,
    >;

    async fn session(
        &self,
        request: Request<tonic::Streaming<proto::SessionRequest>>,
    ) -> Result<Response<Self::SessionStream>, Status> {
        let service = self.service.clone();
        let rules = session::Rules {
            what: "path session",
            kind: "path",
            idle: service.limits.session_idle,
            open: service.limits.session_open,
            shutting_down: "the server is shutting down; open a new session later or elsewhere",
            max_message: service.limits.body_bytes,
        };
        let (mut inbound, ending) =
            session::Inbound::start(request.into_inner(), service.clone(), rules.clone());
        let steps = {
            let service = service.clone();
            async_stream::try_stream! {
                let first = inbound.open().await?;
                let open = match first.message {
                    Some(proto::session_request::Message::Open(open)) => open,
                    _ => Err::<proto::SessionOpen, Status>(invalid(
                        "the first message of a session must be open",
                    ))?,
                };
                let grid = grid_in(open.map, open.robot_radius, open.unknown, open.occupied_threshold)?;
                let start = point_in(open.start, "open.start")?;
                let goal = point_in(open.goal, "open.goal")?;
                let (mut session, first) = service.open_session(&grid, start, goal).await?;
                inbound.sent(1);
                yield proto::SessionResponse {
                    sequence: 1,
                    result: Some(proto::session_response::Result::Path(path_out(first))),
                    changed_cells: 0,
                };
                let mut sequence = 1;
                loop {
                    let Some(message) = inbound.next().await? else { break };
                    sequence += 1;
                    inbound.answered(message.answered, "answered")?;
                    let step = step_in(message)?;
                    let (back, answer) = service.session_step(session, step).await?;
                    session = back;
                    inbound.sent(sequence);
                    yield proto::SessionResponse {
                        sequence,
                        result: Some(match answer.result {
                            Ok(reply) => proto::session_response::Result::Path(path_out(reply)),
                            Err(message) => proto::session_response::Result::Error(message),
                        }),
                        changed_cells: answer.changed_cells as u64,
                    };
                }
            }
        };
        Ok(Response::new(Box::pin(session::respond(
            steps, service, rules, ending,
        ))))
    }

    async fn plan(
        &self,
        request: Request<proto::PathRequest>,
    ) -> Result<Response<proto::PathResponse>, Status> {
        let reply = self
            .service
            .plan_path(query_in(request.into_inner())?)
            .await?;
        Ok(Response::new(path_out(reply)))
    }
}
