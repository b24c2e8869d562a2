//! `pathlab.v1.Simulate`: the simulation stream, `Drive` turned round. pathlab
//! is the robot and the world; the client is the planner. The episode's run
//! is the run loop's own, stepped by the stream's task ([`crate::api::Episode`]);
//! this file reads the client's commands and answers each with the next
//! observation, under the same session rules as `Drive` (`session`): the
//! token, admission, the open and idle deadlines, `answered`, and a stalled
//! episode ending alone. `Episodes` steps many episodes in lanes of one
//! stream, one message a step for all of them (a vectorised environment's):
//! each message costs the loopback round trip once, not once an episode.

use super::convert::{params_in, params_out, planner_stats_in, point_out, robot_in, run_out};
use super::drive::observation_out;
use super::proto::simulate_server::Simulate;
use super::{invalid, proto, session, GrpcApi};
use crate::api::{
    Episode, EpisodeCommand, EpisodeOpen, EpisodePermit, EpisodeStart, EpisodeStep, Service,
};
use pathlab_core::drive::{Answer, Failure, Reply};
use tonic::{Request, Response, Status};

fn open_in(open: proto::SimulateOpen) -> Result<EpisodeOpen, Status> {
    // Unset robot and params stay unset: an experiment's episode takes the
    // experiment's, and says so when the client sets them.
    let robot = (open.robot != 0)
        .then(|| robot_in(open.robot))
        .transpose()?;
    let params = match open.params {
        Some(p) => Some(params_in(Some(p), robot.unwrap_or_default())?),
        None => None,
    };
    Ok(EpisodeOpen {
        world_id: open.world_id,
        robot,
        params,
        seed: open.seed,
        run_index: open.run_index,
        planner: open.planner,
        experiment_id: (!open.experiment_id.is_empty()).then_some(open.experiment_id),
        waypoints: open.waypoints,
    })
}

/// The answer a command message stands for: what `Drive` sends for
/// pathlab's planners, read back. A velocity must be finite; a failure must
/// say which.
pub fn answer_in(c: &proto::DriveCommand) -> Result<Answer, Status> {
    use proto::{DriveFailure as F, DriveState as S};
    let state = S::try_from(c.state)
        .map_err(|_| invalid(format!("command.state {} is not a DriveState", c.state)))?;
    let reply = match state {
        S::Arrived => Reply::Arrived,
        S::Failed => Reply::Failed(match F::try_from(c.failure) {
            Ok(F::NoPath) => Failure::NoPath,
            Ok(F::Stuck) => Failure::Stuck,
            Ok(F::Timeout) => Failure::Timeout,
            Ok(F::Unspecified) => {
                return Err(invalid(
                    "command.failure is required with state FAILED: no_path, stuck or timeout",
                ))
            }
            Err(_) => {
                return Err(invalid(format!(
                    "command.failure {} is not a DriveFailure",
                    c.failure
                )))
            }
        }),
        _ if c.hold => Reply::Hold,
        _ if c.again => Reply::Again,
        S::Unspecified | S::Driving | S::Recovering => {
            let v = c.velocity.ok_or_else(|| {
                invalid("command.velocity is required (or hold, again, or state ARRIVED or FAILED)")
            })?;
            for (field, x) in [("linear", v.linear), ("angular", v.angular)] {
                if !x.is_finite() {
                    return Err(invalid(format!(
                        "command.velocity.{field} must be a finite number, not {x}"
                    )));
                }
            }
            Reply::Drive(v.linear, v.angular)
        }
    };
    Ok(Answer {
        reply,
        new_waypoint: c.new_waypoint,
        waypoint: c.waypoint.map(|p| [p.x, p.y]),
        recovering: state == S::Recovering,
    })
}

fn command_in(c: proto::DriveCommand) -> Result<EpisodeCommand, Status> {
    Ok(EpisodeCommand {
        answer: answer_in(&c)?,
        stats: c.stats.as_ref().map(planner_stats_in),
    })
}

fn end_out(record: &pathlab_core::run::RunRecord, stored_in: Option<String>) -> proto::SimulateEnd {
    proto::SimulateEnd {
        run: Some(run_out(record)),
        experiment_id: stored_in.unwrap_or_default(),
    }
}

/// The session rules of both streams: the episodes' idle deadline.
fn episode_rules(
    service: &Service,
    what: &'static str,
    kind: &'static str,
    shutting_down: &'static str,
) -> session::Rules {
    session::Rules {
        what,
        kind,
        idle: service.limits.episode_idle,
        open: service.limits.session_open,
        shutting_down,
        max_message: service.limits.body_bytes,
    }
}

/// The lanes of an `Episodes` stream: 0 to `LANES - 1`.
pub const LANES: usize = 64;

fn opened_out(
    start: &EpisodeStart,
    observation: Option<proto::Observation>,
) -> proto::SimulateOpened {
    proto::SimulateOpened {
        params: Some(params_out(&start.params)),
        goal: Some(point_out(start.world.goal)),
        start: Some(point_out(start.world.start)),
        bounds: Some(proto::Bounds {
            min: Some(point_out(start.world.bounds.min)),
            max: Some(point_out(start.world.bounds.max)),
        }),
        world: start.world.name.clone(),
        seed: start.seed,
        observation,
        run_index: start.index,
    }
}

/// `status` with its message said of `field` (its code and metadata kept).
fn of_field(field: &str, status: Status) -> Status {
    Status::with_metadata(
        status.code(),
        format!("{field}: {}", status.message()),
        status.metadata().clone(),
    )
}

/// A lane's answer: the episode it keeps, the answer, and with an open
/// whose run was over at once, that run's end.
type LaneStep = (
    Option<Episode>,
    proto::simulate_lane_response::Answer,
    Option<proto::SimulateEnd>,
);

/// One lane's request, with the run the lane has.
async fn step_lane(
    service: &Service,
    held: Hold,
    message: Option<proto::simulate_lane_request::Message>,
) -> Result<LaneStep, Status> {
    use proto::simulate_lane_request::Message;
    use proto::simulate_lane_response::Answer;
    match (message, held) {
        (Some(Message::Open(open)), Hold::Place(permit)) => {
            let (mut episode, start) = service.open_episode(permit, open_in(open)?).await?;
            Ok(match service.episode_step(&mut episode, None).await? {
                EpisodeStep::Observation(o) => {
                    let o = observation_out(o.t, &o.robot, &o.scans);
                    (
                        Some(episode),
                        Answer::Opened(opened_out(&start, Some(o))),
                        None,
                    )
                }
                EpisodeStep::End { record, stored_in } => (
                    None,
                    Answer::Opened(opened_out(&start, None)),
                    Some(end_out(&record, stored_in)),
                ),
            })
        }
        (Some(Message::Command(c)), Hold::Run(episode)) => {
            let mut episode = episode.ok_or_else(|| {
                invalid("the lane has no run: open one first (a lane's run ends with its end)")
            })?;
            let command = command_in(c)?;
            Ok(
                match service.episode_step(&mut episode, Some(command)).await? {
                    EpisodeStep::Observation(o) => (
                        Some(episode),
                        Answer::Observation(observation_out(o.t, &o.robot, &o.scans)),
                        None,
                    ),
                    EpisodeStep::End { record, stored_in } => {
                        (None, Answer::End(end_out(&record, stored_in)), None)
                    }
                },
            )
        }
        (None, _) => Err(invalid("a lane's request needs open or command")),
        // `step_lanes` takes a place for each open and the run for the rest.
        (Some(_), _) => Err(Status::internal("a lane's request without what it needs")),
    }
}

/// What a lane's request is stepped with: the lane's run (a command's), or
/// the place taken for a new one (an open's).
enum Hold {
    Run(Option<Episode>),
    Place(EpisodePermit),
}

/// The runtime's threads (tokio's default: one a core), read once: the
/// count is read from the cgroup's files, tens of microseconds a time.
fn runtime_threads() -> usize {
    static THREADS: std::sync::OnceLock<usize> = std::sync::OnceLock::new();
    *THREADS.get_or_init(|| std::thread::available_parallelism().map_or(1, |n| n.get()))
}

/// A share of a message's lanes: (index in the message, lane, its run, its
/// request).
type Share = Vec<(
    usize,
    u32,
    Hold,
    Option<proto::simulate_lane_request::Message>,
)>;

/// Steps a share's lanes in turn: each lane's step, its error naming it.
async fn step_share(service: Service, share: Share) -> Vec<(u32, Result<LaneStep, Status>)> {
    let mut done = Vec::with_capacity(share.len());
    for (i, lane, held, message) in share {
        let step = step_lane(&service, held, message)
            .await
            .map_err(|e| of_field(&format!("lanes[{i}] (lane {lane})"), e));
        done.push((lane, step));
    }
    done
}

/// One message of an `Episodes` stream: each lane's request answered, in
/// order, the lanes stepped at once on the runtime's threads. A lane's error
/// is the stream's, naming the lane.
async fn step_lanes(
    service: &Service,
    lanes: &mut [Option<Episode>],
    requests: Vec<proto::SimulateLaneRequest>,
) -> Result<Vec<proto::SimulateLaneResponse>, Status> {
    if requests.is_empty() {
        return Err(invalid(
            "lanes is empty: a message needs a request (open or command) for at least one lane",
        ));
    }
    let mut seen = [false; LANES];
    for (i, r) in requests.iter().enumerate() {
        let lane = r.lane as usize;
        if lane >= LANES {
            return Err(invalid(format!(
                "lanes[{i}].lane {lane} is past the last lane, {}",
                LANES - 1
            )));
        }
        if std::mem::replace(&mut seen[lane], true) {
            return Err(invalid(format!(
                "lanes[{i}].lane {lane} is in the message twice: one request a lane a message"
            )));
        }
    }
    // The lanes in a share for each of the runtime's threads, each share
    // stepped in turn by a task of its own (a task a lane would cost a
    // wake-up a lane).
    let threads = runtime_threads();
    let share = requests.len().div_ceil(threads);
    // In the message's order: each open's place (a run the lane still has is
    // dropped first, never stored, its place given back), so that which
    // opens --max-episodes admits does not depend on the threads.
    let mut held = Vec::with_capacity(requests.len());
    for (i, r) in requests.into_iter().enumerate() {
        let lane = r.lane as usize;
        let hold = match &r.message {
            Some(proto::simulate_lane_request::Message::Open(_)) => {
                lanes[lane] = None;
                let permit = service
                    .admit_episode()
                    .map_err(|e| of_field(&format!("lanes[{i}] (lane {lane})"), e.into()))?;
                Hold::Place(permit)
            }
            _ => Hold::Run(lanes[lane].take()),
        };
        held.push((i, r.lane, hold, r.message));
    }
    let mut requests = held.into_iter().peekable();
    let mut shares = Vec::with_capacity(threads);
    while requests.peek().is_some() {
        shares.push(requests.by_ref().take(share).collect::<Share>());
    }
    let tasks: Vec<_> = shares
        .into_iter()
        .map(|share| tokio::spawn(step_share(service.clone(), share)))
        .collect();
    let mut done = Vec::with_capacity(lanes.len());
    for task in tasks {
        done.extend(task.await.map_err(|e| {
            tracing::error!("a simulation batch's lanes failed: {e}");
            Status::internal("the lanes' step failed")
        })?);
    }
    let mut out = Vec::with_capacity(done.len());
    for (lane, step) in done {
        let (episode, answer, opened_end) = step?;
        lanes[lane as usize] = episode;
        out.push(proto::SimulateLaneResponse {
            lane,
            answer: Some(answer),
            opened_end,
        });
    }
    Ok(out)
}

#[tonic::async_trait]
impl Simulate for GrpcApi {
    type EpisodeStream = std::pin::Pin<
        Box<dyn tokio_stream::Stream<Item = Result<proto::SimulateResponse, Status>> + Send>,
    >;

    async fn episode(
        &self,
        request: Request<tonic::Streaming<proto::SimulateRequest>>,
    ) -> Result<Response<Self::EpisodeStream>, Status> {
        let service = self.service.clone();
        let rules = episode_rules(
            &service,
            "simulation episode",
            "episode",
            "the server is shutting down; open the episode again later or elsewhere",
        );
        let (mut inbound, ending) =
            session::Inbound::start(request.into_inner(), service.clone(), rules.clone());
        let steps = {
            let service = service.clone();
            async_stream::try_stream! {
                // The place is taken as the stream starts, as Drive's.
                let permit = service.admit_episode()?;
                let first = inbound.open().await?;
                let open = match first.message {
                    Some(proto::simulate_request::Message::Open(open)) => open,
                    _ => Err::<proto::SimulateOpen, Status>(invalid(
                        "the first message of a simulation episode must be open",
                    ))?,
                };
                let (mut episode, start) = service.open_episode(permit, open_in(open)?).await?;
                let first = service.episode_step(&mut episode, None).await?;
                let (observation, end) = match first {
                    EpisodeStep::Observation(o) => (Some(observation_out(o.t, &o.robot, &o.scans)), None),
                    // Over before the planner was asked (it started at the goal).
                    EpisodeStep::End { record, stored_in } => (None, Some(end_out(&record, stored_in))),
                };
                inbound.sent(1);
                yield proto::SimulateResponse {
                    sequence: 1,
                    answer: Some(proto::simulate_response::Answer::Opened(opened_out(&start, observation))),
                };
                let mut sequence = 1;
                if let Some(end) = end {
                    sequence += 1;
                    inbound.sent(sequence);
                    yield proto::SimulateResponse {
                        sequence,
                        answer: Some(proto::simulate_response::Answer::End(end)),
                    };
                } else {
                    loop {
                        let Some(message) = inbound.next().await? else { break };
                        sequence += 1;
                        inbound.answered(message.answered, "answered")?;
                        let command = match message.message {
                            Some(proto::simulate_request::Message::Command(c)) => command_in(c)?,
                            Some(proto::simulate_request::Message::Open(_)) => Err::<EpisodeCommand, Status>(
                                invalid("the episode is open already: send commands"),
                            )?,
                            None => Err::<EpisodeCommand, Status>(invalid(
                                "an episode's message needs a command",
                            ))?,
                        };
                        let answer = match service.episode_step(&mut episode, Some(command)).await? {
                            EpisodeStep::Observation(o) => proto::simulate_response::Answer::Observation(
                                observation_out(o.t, &o.robot, &o.scans),
                            ),
                            EpisodeStep::End { record, stored_in } => {
                                proto::simulate_response::Answer::End(end_out(&record, stored_in))
                            }
                        };
                        let over = matches!(answer, proto::simulate_response::Answer::End(_));
                        inbound.sent(sequence);
                        yield proto::SimulateResponse { sequence, answer: Some(answer) };
                        if over {
                            break;
                        }
                    }
                }
            }
        };
        Ok(Response::new(Box::pin(session::respond(
            steps, service, rules, ending,
        ))))
    }

    type EpisodesStream = std::pin::Pin<
        Box<dyn tokio_stream::Stream<Item = Result<proto::SimulateBatchResponse, Status>> + Send>,
    >;

    async fn episodes(
        &self,
        request: Request<tonic::Streaming<proto::SimulateBatchRequest>>,
    ) -> Result<Response<Self::EpisodesStream>, Status> {
        let service = self.service.clone();
        let rules = episode_rules(
            &service,
            "simulation batch",
            "episodes",
            "the server is shutting down; open the episodes again later or elsewhere",
        );
        let (mut inbound, ending) =
            session::Inbound::start(request.into_inner(), service.clone(), rules.clone());
        let steps = {
            let service = service.clone();
            async_stream::try_stream! {
                let mut lanes: Vec<Option<Episode>> = (0..LANES).map(|_| None).collect();
                let mut message = Some(inbound.open().await?);
                let mut sequence = 0;
                while let Some(m) = message {
                    inbound.answered(m.answered, "answered")?;
                    let answers = match step_lanes(&service, &mut lanes, m.lanes).await {
                        Ok(answers) => answers,
                        Err(status) => {
                            // Every lane's place is given back before the
                            // status goes out.
                            lanes.clear();
                            Err(status)?
                        }
                    };
                    sequence += 1;
                    inbound.sent(sequence);
                    yield proto::SimulateBatchResponse { sequence, lanes: answers };
                    message = inbound.next().await?;
                }
            }
        };
        Ok(Response::new(Box::pin(session::respond(
            steps, service, rules, ending,
        ))))
    }
}
