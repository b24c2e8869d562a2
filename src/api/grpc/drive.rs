//! `pathlab.v1.Drive`: the control stream. Each session runs in a task of its
//! own that hands every command over with the idle deadline, as `Paths`'s
//! sessions do: a client that stops reading loses its own session after the
//! deadline, and the connection it shares with other sessions stays open.

use super::convert::{params_in, params_out, planner_stats_out, point_in, point_out, robot_in};
use super::proto::drive_server::Drive;
use super::{invalid, proto, session, GrpcApi};
use crate::api::{DriveObservation, DriveOpen, DriveSession};
use pathlab_core::drive::{Answer, Failure, LaserScan, Reply};
use pathlab_core::sim::robot::Robot;
use pathlab_core::world::Bounds;
use tonic::{Request, Response, Status};

fn open_in(open: proto::DriveOpen) -> Result<DriveOpen, Status> {
    let robot = robot_in(open.robot)?;
    let bounds = match open.bounds {
        Some(b) => Some(Bounds {
            min: point_in(b.min, "open.bounds.min")?,
            max: point_in(b.max, "open.bounds.max")?,
        }),
        None => None,
    };
    Ok(DriveOpen {
        params: params_in(open.params, robot)?,
        planner: if open.planner.is_empty() {
            // No default: what drives a robot is the client's to say.
            return Err(invalid(format!(
                "open.planner is required: one of {}",
                pathlab_core::planners::names()
                    .collect::<Vec<_>>()
                    .join(", ")
            )));
        } else {
            open.planner
        },
        goal: open.goal.map(|p| [p.x, p.y]),
        goal_tolerance: open.goal_tolerance,
        bounds,
        world_id: (!open.world_id.is_empty()).then_some(open.world_id),
        seed: open.seed,
        run_world: (!open.run_world.is_empty()).then_some(open.run_world),
        run_index: open.run_index,
    })
}

/// An observation message as the service reads it (what a Rust client of the
/// simulation stream reads back): INVALID_ARGUMENT naming a missing pose.
pub fn observation_in(o: proto::Observation) -> Result<DriveObservation, Status> {
    let pose = o
        .pose
        .ok_or_else(|| invalid("observation.pose is required"))?;
    let velocity = o.velocity.unwrap_or_default();
    Ok(DriveObservation {
        t: o.t,
        robot: Robot {
            x: pose.x,
            y: pose.y,
            theta: pose.theta,
            v: velocity.linear,
            w: velocity.angular,
        },
        scans: o
            .scans
            .into_iter()
            .map(|s| {
                let sensor = s.sensor.unwrap_or_default();
                LaserScan {
                    angle_min: s.angle_min,
                    angle_increment: s.angle_increment,
                    range_min: s.range_min,
                    range_max: s.range_max,
                    ranges: s.ranges,
                    sensor: [sensor.x, sensor.y, sensor.theta],
                    taken_at: s.taken_at.map(|p| [p.x, p.y, p.theta]),
                }
            })
            .collect(),
    })
}

fn pose_out(p: [f64; 3]) -> proto::Pose2D {
    proto::Pose2D {
        x: p[0],
        y: p[1],
        theta: p[2],
    }
}

/// The observation message of a robot at `robot` (odometry's pose and
/// velocity) at time `t` with the scans `lasers`: what a Rust client of the
/// control stream sends, the inverse of what the service reads.
pub fn observation_out(t: f64, robot: &Robot, lasers: &[LaserScan]) -> proto::Observation {
    proto::Observation {
        t,
        pose: Some(pose_out([robot.x, robot.y, robot.theta])),
        velocity: Some(proto::Twist2D {
            linear: robot.v,
            angular: robot.w,
        }),
        scans: lasers
            .iter()
            .map(|l| proto::LaserScan {
                angle_min: l.angle_min,
                angle_increment: l.angle_increment,
                range_min: l.range_min,
                range_max: l.range_max,
                ranges: l.ranges.clone(),
                sensor: Some(pose_out(l.sensor)),
                taken_at: l.taken_at.map(pose_out),
            })
            .collect(),
    }
}

/// The command message for `answer` (without counters): what a planner's
/// client sends the simulation stream; `last` is the velocity last
/// commanded, which holds on `hold` and `again`.
pub fn answer_out(answer: &Answer, last: &mut (f64, f64)) -> proto::DriveCommand {
    use proto::{DriveFailure as F, DriveState as S};
    let (mut state, mut failure, mut reason) = (S::Driving, F::Unspecified, "");
    let (mut hold, mut again) = (false, false);
    let velocity = match answer.reply {
        Reply::Drive(v, w) => {
            *last = (v, w);
            (v, w)
        }
        Reply::Hold => {
            hold = true;
            *last
        }
        Reply::Again => {
            again = true;
            *last
        }
        Reply::Arrived => {
            state = S::Arrived;
            (0.0, 0.0)
        }
        Reply::Failed(f) => {
            state = S::Failed;
            (failure, reason) = match f {
                Failure::NoPath => (F::NoPath, "the planner knows no way to the goal"),
                Failure::Stuck => (
                    F::Stuck,
                    "no progress toward the goal for sim.stuck_time, or the planner's decisions ran out",
                ),
                Failure::Timeout => (F::Timeout, "sim.time_limit passed since the first observation"),
            };
            (0.0, 0.0)
        }
    };
    if state == S::Driving && answer.recovering {
        state = S::Recovering;
    }
    proto::DriveCommand {
        velocity: Some(proto::Twist2D {
            linear: velocity.0,
            angular: velocity.1,
        }),
        state: state as i32,
        hold,
        again,
        failure: failure as i32,
        reason: reason.to_string(),
        waypoint: answer.waypoint.map(point_out),
        new_waypoint: answer.new_waypoint,
        stats: None,
    }
}

/// The command for `answer`, with the session's counters.
fn command_out(
    answer: &Answer,
    last: &mut (f64, f64),
    drive: &DriveSession,
) -> proto::DriveCommand {
    proto::DriveCommand {
        stats: Some(proto::RunStats {
            scans: drive.scans,
            steps: drive.steps,
            ..planner_stats_out(&drive.stats())
        }),
        ..answer_out(answer, last)
    }
}

#[tonic::async_trait]
impl Drive for GrpcApi {
    type SessionStream = std::pin::Pin<
        Box<dyn tokio_stream::Stream<Item = Result<proto::DriveResponse, Status>> + Send>,
    >;

    async fn session(
        &self,
        request: Request<tonic::Streaming<proto::DriveRequest>>,
    ) -> Result<Response<Self::SessionStream>, Status> {
        let service = self.service.clone();
        let rules = session::Rules {
            what: "drive session",
            kind: "drive",
            idle: service.limits.drive_idle,
            open: service.limits.session_open,
            shutting_down: "the server is shutting down; stop the robot and open a new session later or elsewhere",
            max_message: service.limits.body_bytes,
        };
        let (mut inbound, ending) =
            session::Inbound::start(request.into_inner(), service.clone(), rules.clone());
        let steps = {
            let service = service.clone();
            async_stream::try_stream! {
                // The place is taken as the stream starts (its task polls
                // this at once): a stream that never opens counts against
                // the cap until its open deadline. A refusal is the
                // stream's end, as every other.
                let permit = service.admit_drive()?;
                let first = inbound.open().await?;
                let open = match first.message {
                    Some(proto::drive_request::Message::Open(open)) => open,
                    _ => Err::<proto::DriveOpen, Status>(invalid(
                        "the first message of a drive session must be open",
                    ))?,
                };
                let (mut drive, start) = service.open_drive(permit, open_in(open)?).await?;
                inbound.sent(1);
                yield proto::DriveResponse {
                    sequence: 1,
                    answer: Some(proto::drive_response::Answer::Opened(proto::DriveOpened {
                        params: Some(params_out(&start.params)),
                        steers: start.steers,
                        goal: Some(point_out(start.goal)),
                    })),
                };
                let mut sequence = 1;
                let mut last = (0.0, 0.0);
                loop {
                    let Some(message) = inbound.next().await? else { break };
                    sequence += 1;
                    inbound.answered(message.answered, "answered")?;
                    let observation = match message.message {
                        Some(proto::drive_request::Message::Observation(o)) => observation_in(o)?,
                        Some(proto::drive_request::Message::Open(_)) => Err::<DriveObservation, Status>(
                            invalid("the drive session is open already: send observations"),
                        )?,
                        None => Err::<DriveObservation, Status>(invalid(
                            "a drive message needs an observation",
                        ))?,
                    };
                    let (back, answer) = service.drive_step(drive, observation).await?;
                    drive = back;
                    let command = command_out(&answer, &mut last, &drive);
                    inbound.sent(sequence);
                    yield proto::DriveResponse {
                        sequence,
                        answer: Some(proto::drive_response::Answer::Command(command)),
                    };
                    if answer.ends() {
                        break;
                    }
                }
            }
        };
        Ok(Response::new(Box::pin(session::respond(
            steps, service, rules, ending,
        ))))
    }
}
