//! The control stream (`pathlab.v1.Drive`, issue 32) on a real socket: the
//! run loop's world side (pathlab's own simulator) drives a planner it reaches
//! only through the stream, and the run is the one `pathlab run` makes, to the
//! byte; sessions share one connection, a stalled one ends alone on its
//! deadline, the cap refuses with RESOURCE_EXHAUSTED, malformed observations
//! are refused naming the field, and the token is required.

use crate::common;

use crate::common::Server;
use pathlab::api::grpc::proto;
use pathlab::api::grpc::proto::drive_client::DriveClient;
use pathlab_core::drive::{Answer, LaserScan, Observation};
use pathlab_core::planners::PlannerStats;
use pathlab_core::profile::RobotProfile;
use pathlab_core::run::{execute, execute_with, Params, Pilot, RunError, RunRecord};
use pathlab_core::sim::robot::Robot;
use pathlab_core::world::{builtin, World};
use std::time::{Duration, Instant};
use tonic::transport::Channel;
use tonic::Code;

async fn channel(server: &Server, window: Option<u32>) -> Channel {
    Channel::from_shared(server.grpc.clone())
        .unwrap()
        .initial_stream_window_size(window)
        .connect()
        .await
        .unwrap()
}

/// A drive session's two ends: the sender of observations and the commands.
struct Ends {
    tx: tokio::sync::mpsc::Sender<proto::DriveRequest>,
    rx: tonic::Streaming<proto::DriveResponse>,
}

/// Opens `Drive/Session`; the first answer (opened, or the refusal) is the
/// caller's to read.
async fn open(client: &mut DriveClient<Channel>, open: proto::DriveOpen) -> Ends {
    let (tx, rx) = tokio::sync::mpsc::channel(8);
    tx.send(proto::DriveRequest {
        message: Some(proto::drive_request::Message::Open(open)),
        answered: 0,
    })
    .await
    .unwrap();
    let rx = client
        .session(tokio_stream::wrappers::ReceiverStream::new(rx))
        .await
        .unwrap()
        .into_inner();
    Ends { tx, rx }
}

/// The open message for a run of `planner` in a world the client describes
/// by its bounds and goal (as a robot pathlab does not simulate would), with
/// the run's identity.
fn open_in(world: &World, planner: &str, robot: proto::Robot, params: &Params) -> proto::DriveOpen {
    let point = |p: [f64; 2]| proto::Point { x: p[0], y: p[1] };
    proto::DriveOpen {
        robot: robot as i32,
        params: Some(proto::Params {
            sim: Some(proto::SimParams {
                time_limit: Some(params.sim.time_limit),
                ..Default::default()
            }),
            planner: None,
        }),
        planner: planner.into(),
        goal: Some(point(world.goal)),
        goal_tolerance: Some(params.sim.goal_tolerance),
        bounds: Some(proto::Bounds {
            min: Some(point(world.bounds.min)),
            max: Some(point(world.bounds.max)),
        }),
        world_id: String::new(),
        seed: 7,
        run_world: world.name.clone(),
        run_index: 1,
    }
}

fn pose(x: f64, y: f64, theta: f64) -> proto::Pose2D {
    proto::Pose2D { x, y, theta }
}

/// The observation message of what the simulator's robot senses, each scan
/// placed where the robot believed it was when it was taken.
fn observation_out(
    obs: &Observation,
    taken_at: &[Robot],
    sim: &pathlab_core::sim::SimConfig,
) -> proto::Observation {
    let lasers: Vec<LaserScan> = obs
        .scans
        .iter()
        .zip(taken_at)
        .map(|(scan, at)| LaserScan::of(scan, sim, at))
        .collect();
    pathlab::api::grpc::observation_out(obs.t, &obs.robot, &lasers)
}

/// The robot side of a run, reached over the stream: each observation goes
/// out as a message and the command that comes back is the answer, `pace`
/// apart at least (a robot's control period, where a test needs one).
struct StreamPilot {
    ends: Ends,
    handle: tokio::runtime::Handle,
    sim: pathlab_core::sim::SimConfig,
    steers: bool,
    stats: PlannerStats,
    round_trips: Vec<Duration>,
    pace: Duration,
    /// The velocity last commanded.
    commanded: (f64, f64),
}

impl StreamPilot {
    /// Reads the session's opened answer.
    async fn start(mut ends: Ends, sim: pathlab_core::sim::SimConfig) -> StreamPilot {
        let first = ends.rx.message().await.unwrap().unwrap();
        assert_eq!(first.sequence, 1);
        let Some(proto::drive_response::Answer::Opened(opened)) = first.answer else {
            panic!("not opened: {first:?}");
        };
        StreamPilot {
            ends,
            handle: tokio::runtime::Handle::current(),
            sim,
            steers: opened.steers,
            stats: PlannerStats::default(),
            round_trips: Vec::new(),
            pace: Duration::ZERO,
            commanded: (0.0, 0.0),
        }
    }
}

impl Pilot for StreamPilot {
    fn step(
        &mut self,
        obs: &Observation,
        taken_at: &[Robot],
        _truth: [f64; 2],
    ) -> Result<Answer, RunError> {
        std::thread::sleep(self.pace);
        // Every answer so far is read: the open's and one a round trip.
        let message = proto::DriveRequest {
            message: Some(proto::drive_request::Message::Observation(observation_out(
                obs, taken_at, &self.sim,
            ))),
            answered: self.round_trips.len() as u64 + 1,
        };
        let started = Instant::now();
        let ends = &mut self.ends;
        let response = self.handle.block_on(async {
            ends.tx
                .send(message)
                .await
                .map_err(|e| RunError::Pilot(e.to_string()))?;
            ends.rx
                .message()
                .await
                .map_err(|e| RunError::Pilot(e.to_string()))?
                .ok_or_else(|| RunError::Pilot("the stream ended".into()))
        })?;
        self.round_trips.push(started.elapsed());
        assert_eq!(response.sequence, self.round_trips.len() as u64 + 1);
        let Some(proto::drive_response::Answer::Command(command)) = response.answer else {
            panic!("not a command: {response:?}");
        };
        self.stats = pathlab::api::grpc::planner_stats_in(&command.stats.unwrap());
        // Every command within the robot's limits, whatever the planner: its
        // speed and turn rate, and a period's acceleration from the last.
        let velocity = command.velocity.unwrap_or_default();
        let (v, w) = (velocity.linear, velocity.angular);
        let sim = &self.sim;
        assert!(
            v.abs() <= sim.max_speed && w.abs() <= sim.max_turn_rate,
            "{velocity:?} is outside the robot's {} m/s and {} rad/s",
            sim.max_speed,
            sim.max_turn_rate
        );
        let driving = matches!(
            command.state(),
            proto::DriveState::Driving | proto::DriveState::Recovering
        );
        if driving {
            let (dv, dw) = (v - self.commanded.0, w - self.commanded.1);
            assert!(
                dv.abs() <= sim.max_accel * sim.dt + 1e-9
                    && dw.abs() <= sim.max_turn_accel * sim.dt + 1e-9,
                "{velocity:?} after {:?}: beyond a period's acceleration",
                self.commanded
            );
            self.commanded = (v, w);
        }
        Ok(pathlab::api::grpc::answer_in(&command).unwrap())
    }

    fn steers(&self) -> bool {
        self.steers
    }

    fn stats(&self) -> PlannerStats {
        self.stats
    }
}

/// `planner`'s run in `world` with the robot side reached over the stream,
/// and its round trips.
async fn through_the_stream(
    channel: Channel,
    world: &World,
    planner: &str,
    robot: proto::Robot,
    params: &Params,
    oracle: Option<f64>,
    pace: Duration,
) -> (RunRecord, Vec<Duration>) {
    let mut client = DriveClient::new(channel);
    let ends = open(&mut client, open_in(world, planner, robot, params)).await;
    let mut pilot = StreamPilot::start(ends, params.sim.clone()).await;
    pilot.pace = pace;
    let (world, planner, params) = (world.clone(), planner.to_string(), params.clone());
    tokio::task::spawn_blocking(move || {
        let record = execute_with(&world, &planner, 7, 1, &params, oracle, &mut pilot).unwrap();
        (record, pilot.round_trips)
    })
    .await
    .unwrap()
}

/// BARN's calibration world_36 (the Jackal's world) under BARN's rules, or
/// `None` (said) without `../shared/`.
fn barn_world_36() -> Option<(World, Params)> {
    let world = common::barn_world("barn-calibration", 36)?;
    Some((
        world,
        pathlab_core::barn::rules(RobotProfile::Jackal.params()),
    ))
}

/// The round trips' nearest-rank quantile.
fn quantile(times: &[Duration], q: f64) -> Duration {
    let mut t = times.to_vec();
    t.sort();
    t[((q * t.len() as f64).ceil() as usize).clamp(1, t.len()) - 1]
}

/// `pathlab run`'s record, and the same run with its robot side over the
/// stream, are one record to the byte: the Burger's waypoint planners in the
/// paper's worlds (their world given to the session only by bounds and goal),
/// and the Jackal's DWA stack and `psofs-fast` in a BARN world by BARN's rules
/// (BARN's robot: the UST-10's 720 beams over 270°, the dynamics, the EKF's
/// pose, the scans and commands 0.1 s late) when
/// `../shared/` is there. The round trip is printed (the bench measures it).
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_run_driven_through_the_stream_is_the_run() {
    let server = Server::start("sqlite::memory:", &["--workers", "0"]);
    let ch = channel(&server, None).await;
    let mut cases: Vec<(World, &str, proto::Robot, Params)> = vec![
        (
            builtin("easy").unwrap(),
            "psofs",
            proto::Robot::Burger,
            Params::default(),
        ),
        (
            builtin("hard").unwrap(),
            "astar",
            proto::Robot::Burger,
            Params::default(),
        ),
        (
            builtin("medium").unwrap(),
            "dwa",
            proto::Robot::Burger,
            Params::default(),
        ),
        // Nav2's MPPI at the Burger's limits (its stack's recoveries too).
        (
            builtin("easy").unwrap(),
            "mppi",
            proto::Robot::Burger,
            Params::default(),
        ),
    ];
    if let Some((world, params)) = barn_world_36() {
        cases.push((world.clone(), "dwa", proto::Robot::Jackal, params.clone()));
        cases.push((world, "psofs-fast", proto::Robot::Jackal, params));
    }
    let mut all = Vec::new();
    for (world, planner, robot, params) in cases {
        // The oracle's length, as `pathlab run` computes it.
        let oracle = pathlab_core::run::oracle_length(&world, &params.planner);
        let direct = execute(&world, planner, 7, 1, &params, oracle).unwrap();
        // What `pathlab run` prints is that record.
        if robot == proto::Robot::Burger {
            let out = common::pathlab_output(&[
                "run",
                "--world",
                &world.name,
                "--planner",
                planner,
                "--seed",
                "7",
                "--run-index",
                "1",
            ]);
            let printed: RunRecord = serde_json::from_slice(&out).unwrap();
            common::assert_same_record(&printed, &direct, &format!("{planner}: pathlab run"));
        }
        let (streamed, round_trips) = through_the_stream(
            ch.clone(),
            &world,
            planner,
            robot,
            &params,
            oracle,
            Duration::ZERO,
        )
        .await;
        assert!(direct.stats.steps > 50, "{planner}: {:?}", direct.outcome);
        common::assert_same_record(&streamed, &direct, &format!("{} {planner}", world.name));
        eprintln!(
            "{} {planner}: {:?} in {} steps; round trip median {:?}, p99 {:?}",
            world.name,
            direct.outcome,
            direct.stats.steps,
            quantile(&round_trips, 0.5),
            quantile(&round_trips, 0.99)
        );
        all.extend(round_trips);
    }
    eprintln!(
        "all: {} round trips, median {:?}, p99 {:?}",
        all.len(),
        quantile(&all, 0.5),
        quantile(&all, 0.99)
    );
}

/// Two sessions on one connection; the client of one sends ten observations
/// at once, then neither reads nor sends, while the other drives. The
/// stalled one ends alone with DEADLINE_EXCEEDED once its answers have gone
/// unread for --drive-idle-seconds, and frees its place
/// under --max-drive-sessions (a third session, refused with
/// RESOURCE_EXHAUSTED while both were open, is admitted then); the other,
/// driving on over the same connection after that, arrives, its run the
/// same to the byte.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_stalled_session_ends_alone_and_the_other_arrives() {
    use tokio_stream::StreamExt as _;
    let server = std::sync::Arc::new(Server::start(
        "sqlite::memory:",
        &[
            "--workers",
            "0",
            "--max-drive-sessions",
            "2",
            "--drive-idle-seconds",
            "1",
        ],
    ));
    let shared = channel(&server, Some(16 * 1024)).await;
    let world = builtin("easy").unwrap();
    let params = Params::default();
    // The stalled session: observations whose answers it never reads, sent
    // at one instant (so that no time passes for the referee), then nothing.
    let mut quiet_client = DriveClient::new(shared.clone());
    let mut quiet = open(
        &mut quiet_client,
        open_in(&world, "astar", proto::Robot::Burger, &params),
    )
    .await;
    assert!(quiet.rx.next().await.unwrap().is_ok());
    let tx = quiet.tx.clone();
    let start = world.start;
    let burst = tokio::spawn(async move {
        // Fewer than the 16 a client may send ahead: stalled, not flooding.
        for _ in 0..10 {
            let o = proto::Observation {
                t: 0.0,
                pose: Some(pose(start[0], start[1], 0.0)),
                ..Default::default()
            };
            let m = proto::DriveRequest {
                message: Some(proto::drive_request::Message::Observation(o)),
                answered: 1,
            };
            if tx.send(m).await.is_err() {
                break;
            }
        }
    });
    // The cap: with the quiet session and the driving one open, a third is
    // refused at once, and admitted once the quiet one is gone.
    let third = {
        let server = server.clone();
        let world = world.clone();
        let params = params.clone();
        move || {
            let handle = tokio::runtime::Handle::current();
            let ch = handle.block_on(channel(&server, None));
            let mut client = DriveClient::new(ch);
            let mut refused = 0;
            let started = Instant::now();
            loop {
                let mut ends = handle.block_on(open(
                    &mut client,
                    open_in(&world, "astar", proto::Robot::Burger, &params),
                ));
                match handle.block_on(ends.rx.next()).unwrap() {
                    Ok(_) => break,
                    Err(e) => {
                        assert_eq!(e.code(), Code::ResourceExhausted, "{e:?}");
                        assert!(
                            e.message().contains("2 drive sessions are open"),
                            "{}",
                            e.message()
                        );
                        refused += 1;
                    }
                }
                assert!(
                    started.elapsed() < Duration::from_secs(30),
                    "the stalled session still holds its place after {refused} tries"
                );
                std::thread::sleep(Duration::from_millis(100));
            }
            assert!(
                refused > 0,
                "the third session was admitted beside two open ones"
            );
            assert!(
                server.logged("read no answer from sequence 2 on"),
                "admitted before the stalled session was closed"
            );
        }
    };
    let third = tokio::task::spawn_blocking(move || {
        // Until the driving session is open.
        std::thread::sleep(Duration::from_millis(300));
        third();
        Instant::now()
    });
    // The driving session, at 5 ms a period: longer than the idle deadline.
    let (record, _) = through_the_stream(
        shared.clone(),
        &world,
        "psofs",
        proto::Robot::Burger,
        &params,
        None,
        Duration::from_millis(5),
    )
    .await;
    let arrived = Instant::now();
    let admitted = third.await.unwrap();
    assert!(
        admitted < arrived,
        "the driving session arrived before the stalled one was closed"
    );
    let direct = execute(&world, "psofs", 7, 1, &params, None).unwrap();
    common::assert_same_record(&record, &direct, "the driving session");
    assert_eq!(record.outcome, pathlab_core::run::Outcome::Reached);
    // The quiet client, reading at last: the commands sent before its session
    // was closed, then the end.
    let mut answered = 0;
    let end = loop {
        match quiet.rx.next().await {
            Some(Ok(_)) => answered += 1,
            Some(Err(e)) => break e,
            None => panic!("the stalled session ended in OK"),
        }
    };
    assert_eq!(answered, 10, "one answer an observation, then the end");
    assert_eq!(end.code(), Code::DeadlineExceeded, "{end:?}");
    burst.abort();
}

/// Malformed observations end the stream with INVALID_ARGUMENT naming the
/// field, and opens that cannot start name what is wrong; without the token
/// a session is refused.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn malformed_messages_are_refused_by_name() {
    let server = Server::start("sqlite::memory:", &["--workers", "0", "--token", "t0k"]);
    let ch = channel(&server, None).await;
    let world = builtin("easy").unwrap();
    let params = Params::default();
    let good = open_in(&world, "astar", proto::Robot::Burger, &params);
    let mut anonymous = DriveClient::new(ch.clone());
    let (tx, rx) = tokio::sync::mpsc::channel(1);
    tx.send(proto::DriveRequest {
        message: Some(proto::drive_request::Message::Open(good.clone())),
        answered: 0,
    })
    .await
    .unwrap();
    let refused = anonymous
        .session(tokio_stream::wrappers::ReceiverStream::new(rx))
        .await
        .unwrap_err();
    assert_eq!(refused.code(), Code::Unauthenticated);
    let token = |mut r: tonic::Request<()>| {
        r.metadata_mut()
            .insert("authorization", "Bearer t0k".parse().unwrap());
        Ok(r)
    };
    let mut client = DriveClient::with_interceptor(ch, token);
    // Opens that cannot start.
    let cases: Vec<(proto::DriveOpen, &str)> = vec![
        (
            proto::DriveOpen {
                planner: String::new(),
                ..good.clone()
            },
            "open.planner is required: one of",
        ),
        (
            proto::DriveOpen {
                planner: "warp".into(),
                ..good.clone()
            },
            "open.planner \"warp\" is not a planner",
        ),
        (
            proto::DriveOpen {
                planner: "oracle".into(),
                ..good.clone()
            },
            "oracle reads the true world",
        ),
        (
            proto::DriveOpen {
                bounds: None,
                ..good.clone()
            },
            "open.bounds is required",
        ),
        (
            proto::DriveOpen {
                goal: Some(proto::Point { x: 99.0, y: 0.0 }),
                ..good.clone()
            },
            "open.goal [99.0, 0.0] is outside the bounds",
        ),
        (
            proto::DriveOpen {
                goal_tolerance: Some(-1.0),
                ..good.clone()
            },
            "open.goal_tolerance must be above 0",
        ),
        (
            proto::DriveOpen {
                world_id: "atlantis".into(),
                ..good.clone()
            },
            "atlantis",
        ),
    ];
    for (open_message, expected) in cases {
        let (tx, rx) = tokio::sync::mpsc::channel(1);
        tx.send(proto::DriveRequest {
            message: Some(proto::drive_request::Message::Open(open_message)),
            answered: 0,
        })
        .await
        .unwrap();
        let mut answers = client
            .session(tokio_stream::wrappers::ReceiverStream::new(rx))
            .await
            .unwrap()
            .into_inner();
        let e = answers.message().await.unwrap_err();
        assert!(
            matches!(e.code(), Code::InvalidArgument | Code::NotFound),
            "{expected}: {e:?}"
        );
        assert!(
            e.message().contains(expected),
            "{expected}: {}",
            e.message()
        );
    }
    // Observations that cannot be used, each after a good one.
    let at = |x: f64| Some(pose(x, world.start[1], 0.0));
    let scan = |f: &dyn Fn(&mut proto::LaserScan)| {
        let mut s = proto::LaserScan {
            angle_min: 0.0,
            angle_increment: std::f64::consts::TAU / 360.0,
            range_min: 0.12,
            range_max: 3.5,
            ranges: vec![f64::INFINITY; 360],
            sensor: None,
            taken_at: None,
        };
        f(&mut s);
        s
    };
    let bad: Vec<(proto::Observation, &str)> = vec![
        (
            proto::Observation {
                t: 0.05,
                pose: None,
                ..Default::default()
            },
            "observation.pose is required",
        ),
        (
            proto::Observation {
                t: 0.05,
                pose: at(f64::NAN),
                ..Default::default()
            },
            "observation.pose.x",
        ),
        (
            proto::Observation {
                t: -1.0,
                pose: at(world.start[0]),
                ..Default::default()
            },
            "observation.t: went back",
        ),
        (
            proto::Observation {
                t: 0.05,
                pose: at(world.start[0]),
                scans: vec![scan(&|_| {}), scan(&|s| s.ranges.clear())],
                ..Default::default()
            },
            "observation.scans[1].ranges",
        ),
        // REP 117: -inf and NaN are beams, a negative finite range is not.
        (
            proto::Observation {
                t: 0.05,
                pose: at(world.start[0]),
                scans: vec![scan(&|s| {
                    s.ranges[0] = f64::NEG_INFINITY;
                    s.ranges[1] = f64::NAN;
                    s.ranges[3] = -0.25;
                })],
                ..Default::default()
            },
            "observation.scans[0].ranges[3]: is -0.25: a range is at least 0",
        ),
        (
            proto::Observation {
                t: 0.05,
                pose: at(world.start[0]),
                scans: vec![scan(&|s| s.range_max = 0.0)],
                ..Default::default()
            },
            "observation.scans[0].range_max",
        ),
        (
            proto::Observation {
                t: 0.05,
                pose: at(world.start[0]),
                scans: vec![scan(&|s| s.angle_increment = f64::NAN)],
                ..Default::default()
            },
            "observation.scans[0].angle_increment",
        ),
    ];
    for (observation, expected) in bad {
        let (tx, rx) = tokio::sync::mpsc::channel(4);
        let mut answers = client
            .session(tokio_stream::wrappers::ReceiverStream::new(rx))
            .await
            .unwrap()
            .into_inner();
        let send = |m: proto::drive_request::Message, answered: u64| proto::DriveRequest {
            message: Some(m),
            answered,
        };
        tx.send(send(proto::drive_request::Message::Open(good.clone()), 0))
            .await
            .unwrap();
        assert!(answers.message().await.unwrap().is_some());
        let first = proto::Observation {
            t: 0.0,
            pose: at(world.start[0]),
            scans: vec![scan(&|_| {})],
            ..Default::default()
        };
        tx.send(send(proto::drive_request::Message::Observation(first), 1))
            .await
            .unwrap();
        let c = answers.message().await.unwrap().unwrap();
        let Some(proto::drive_response::Answer::Command(c)) = c.answer else {
            panic!("{c:?}");
        };
        assert_eq!(c.state(), proto::DriveState::Driving, "{c:?}");
        tx.send(send(
            proto::drive_request::Message::Observation(observation),
            2,
        ))
        .await
        .unwrap();
        let e = answers.message().await.unwrap_err();
        assert_eq!(e.code(), Code::InvalidArgument, "{expected}: {e:?}");
        assert!(
            e.message().contains(expected),
            "{expected}: {}",
            e.message()
        );
    }
}

/// SIGTERM ends an open drive session with UNAVAILABLE (the robot should
/// stop) rather than waiting for its next observation, and the server exits
/// cleanly.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn shutdown_ends_open_drive_sessions() {
    let server = Server::start("sqlite::memory:", &["--workers", "0"]);
    let mut client = DriveClient::new(channel(&server, None).await);
    let world = builtin("easy").unwrap();
    let mut ends = open(
        &mut client,
        open_in(&world, "dwa", proto::Robot::Burger, &Params::default()),
    )
    .await;
    assert!(ends.rx.message().await.unwrap().is_some());
    let code = tokio::task::spawn_blocking(move || server.terminate())
        .await
        .unwrap();
    assert_eq!(code, Some(0));
    let e = ends.rx.message().await.unwrap_err();
    assert_eq!(e.code(), Code::Unavailable, "{e:?}");
    assert!(e.message().contains("shutting down"), "{}", e.message());
}

/// A client that keeps to the protocol: open, then one observation at a
/// time (the robot standing at `at`, the clock advancing), each sent after
/// reading the last answer, until `stop`; the answers it read, or the status
/// its session ended with.
async fn steady(
    channel: Channel,
    open_message: proto::DriveOpen,
    at: [f64; 2],
    stop: std::sync::Arc<std::sync::atomic::AtomicBool>,
) -> Result<u64, tonic::Status> {
    let mut client = DriveClient::new(channel);
    let mut ends = open(&mut client, open_message).await;
    ends.rx.message().await?.expect("opened");
    let mut read = 1;
    let mut t = 0.0;
    while !stop.load(std::sync::atomic::Ordering::SeqCst) {
        // (Slowly, so that the referee's stuck time never comes.)
        t += 0.001;
        ends.tx
            .send(standing(at, t, read))
            .await
            .map_err(|_| tonic::Status::unknown("the request stream closed"))?;
        let answer = ends.rx.message().await?.expect("a command");
        read = answer.sequence;
        tokio::time::sleep(Duration::from_millis(5)).await;
    }
    Ok(read)
}

/// An observation of a robot standing at `at` at time `t`, after reading
/// `answered` answers: small, with no scan.
fn standing(at: [f64; 2], t: f64, answered: u64) -> proto::DriveRequest {
    proto::DriveRequest {
        message: Some(proto::drive_request::Message::Observation(
            proto::Observation {
                t,
                pose: Some(pose(at[0], at[1], 0.0)),
                ..Default::default()
            },
        )),
        answered,
    }
}

/// Issue 43's hostile clients on one connection: a session whose client
/// stops reading and floods small observations ends alone with
/// RESOURCE_EXHAUSTED saying so, while three sessions keeping to the
/// protocol on the same connection carry on and a whole run driven over it
/// afterwards is `pathlab run`'s; a client with a window large enough to
/// absorb every answer, sending at 20 Hz without reading, ends with
/// DEADLINE_EXCEEDED once an answer is unread for the idle deadline (not
/// OK); `/metrics` counts both ends and the calls.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_client_that_floods_or_stops_reading_ends_alone_and_says_why() {
    use std::sync::atomic::{AtomicBool, Ordering};
    use std::sync::Arc;
    let server = Server::start(
        "sqlite::memory:",
        &["--workers", "0", "--drive-idle-seconds", "1"],
    );
    // A small window, as the client had: once h2 buffered its
    // unread frames, the whole connection went within a second.
    let shared = channel(&server, Some(16 * 1024)).await;
    let world = builtin("easy").unwrap();
    let params = Params::default();
    let open_message = open_in(&world, "astar", proto::Robot::Burger, &params);
    let stop = Arc::new(AtomicBool::new(false));
    let steadies: Vec<_> = (0..3)
        .map(|_| {
            tokio::spawn(steady(
                shared.clone(),
                open_message.clone(),
                world.start,
                stop.clone(),
            ))
        })
        .collect();
    tokio::time::sleep(Duration::from_millis(300)).await;
    // The flooder, on the same connection: reads the open's answer, then
    // sends 50,000 observations as fast as it can and reads nothing.
    let mut flooder = DriveClient::new(shared.clone());
    let mut flood = open(&mut flooder, open_message.clone()).await;
    flood.rx.message().await.unwrap().unwrap();
    let mut sent = 0u32;
    for k in 0..50_000u32 {
        let m = standing(world.start, f64::from(k) * 1e-3, 1);
        match tokio::time::timeout(Duration::from_secs(2), flood.tx.send(m)).await {
            Ok(Ok(())) => sent += 1,
            _ => break,
        }
    }
    // Read at last: the answers made before the end, then why it ended.
    let mut answered = 0;
    let end = loop {
        match flood.rx.message().await {
            Ok(Some(_)) => answered += 1,
            Ok(None) => panic!("the flooded session ended in OK after {answered} answers"),
            Err(e) => break e,
        }
    };
    assert_eq!(end.code(), Code::ResourceExhausted, "{end:?}");
    assert!(
        end.message()
            .contains("more than 16 messages ahead of their answers"),
        "{}",
        end.message()
    );
    assert!(answered < 50_000, "{answered} answers to {sent} messages");
    // The others on the connection never noticed.
    stop.store(true, Ordering::SeqCst);
    for s in steadies {
        let read = s.await.unwrap().expect("a steady session ended");
        assert!(read > 5, "a steady session read {read} answers");
    }
    let (record, _) = through_the_stream(
        shared.clone(),
        &world,
        "psofs",
        proto::Robot::Burger,
        &params,
        None,
        Duration::ZERO,
    )
    .await;
    common::assert_same_record(
        &record,
        &execute(&world, "psofs", 7, 1, &params, None).unwrap(),
        "a run after the flood, on its connection",
    );
    // A large window (64 MB: every answer fits) and a client sending at
    // 20 Hz without reading: DEADLINE_EXCEEDED after the idle deadline.
    let roomy = Channel::from_shared(server.grpc.clone())
        .unwrap()
        .initial_stream_window_size(Some(64 * 1024 * 1024))
        .initial_connection_window_size(Some(64 * 1024 * 1024))
        .connect()
        .await
        .unwrap();
    let mut unread = DriveClient::new(roomy);
    let mut ends = open(&mut unread, open_message.clone()).await;
    ends.rx.message().await.unwrap().unwrap();
    let started = Instant::now();
    let mut k = 0;
    while matches!(
        tokio::time::timeout(
            Duration::from_secs(2),
            ends.tx.send(standing(world.start, f64::from(k) * 0.05, 1))
        )
        .await,
        Ok(Ok(()))
    ) && started.elapsed() < Duration::from_secs(20)
    {
        k += 1;
        tokio::time::sleep(Duration::from_millis(50)).await;
    }
    let end = loop {
        match ends.rx.message().await {
            Ok(Some(_)) => {}
            Ok(None) => panic!("the unread session ended in OK"),
            Err(e) => break e,
        }
    };
    assert_eq!(end.code(), Code::DeadlineExceeded, "{end:?}");
    assert!(
        end.message().contains("read no answer from sequence 2 on"),
        "{}",
        end.message()
    );
    assert!(k < 200, "the unread session took {k} observations");
    let c = reqwest::Client::new();
    let text = common::metrics(&c, &server.url("")).await;
    for (name, at_least) in [
        ("pathlab_sessions_ended_total{kind=\"drive\",reason=\"flooded\"}", 1.0),
        ("pathlab_sessions_ended_total{kind=\"drive\",reason=\"unread\"}", 1.0),
        ("pathlab_sessions_ended_total{kind=\"drive\",reason=\"completed\"}", 4.0),
        (
            "pathlab_grpc_requests_total{method=\"/pathlab.v1.Drive/Session\",code=\"ResourceExhausted\"}",
            1.0,
        ),
        (
            "pathlab_grpc_requests_total{method=\"/pathlab.v1.Drive/Session\",code=\"DeadlineExceeded\"}",
            1.0,
        ),
    ] {
        let v = common::metric(&text, name).unwrap_or_else(|| panic!("{name} in\n{text}"));
        assert!(v >= at_least, "{name} = {v}");
    }
    assert_eq!(
        common::metric(&text, "pathlab_drive_sessions_open"),
        Some(0.0),
        "{text}"
    );
}

/// A stream that never sends its open holds a place under the cap from its
/// start (another is refused with RESOURCE_EXHAUSTED) and ends on its own
/// deadline with DEADLINE_EXCEEDED saying so; then the place is free. A path
/// session that never opens ends the same way.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_stream_that_never_opens_counts_and_ends_on_its_deadline() {
    let server = Server::start(
        "sqlite::memory:",
        &[
            "--workers",
            "0",
            "--max-drive-sessions",
            "1",
            "--session-open-seconds",
            "1",
        ],
    );
    let ch = channel(&server, None).await;
    let world = builtin("easy").unwrap();
    let open_message = open_in(&world, "astar", proto::Robot::Burger, &Params::default());
    let (_silent_tx, rx) = tokio::sync::mpsc::channel::<proto::DriveRequest>(1);
    let mut silent = DriveClient::new(ch.clone())
        .session(tokio_stream::wrappers::ReceiverStream::new(rx))
        .await
        .unwrap()
        .into_inner();
    let mut client = DriveClient::new(ch.clone());
    let mut second = open(&mut client, open_message.clone()).await;
    let refused = second.rx.message().await.unwrap_err();
    assert_eq!(refused.code(), Code::ResourceExhausted, "{refused:?}");
    assert!(
        refused.message().contains("1 drive sessions are open"),
        "{}",
        refused.message()
    );
    let end = silent.message().await.unwrap_err();
    assert_eq!(end.code(), Code::DeadlineExceeded, "{end:?}");
    assert!(
        end.message().contains("sent no open message within 1 s"),
        "{}",
        end.message()
    );
    let mut third = open(&mut client, open_message).await;
    assert!(third.rx.message().await.unwrap().is_some());
    drop(third);
    // The path session's stream: the same deadline.
    let (_tx, rx) = tokio::sync::mpsc::channel::<proto::SessionRequest>(1);
    let mut paths = proto::paths_client::PathsClient::new(ch);
    let mut silent = paths
        .session(tokio_stream::wrappers::ReceiverStream::new(rx))
        .await
        .unwrap()
        .into_inner();
    let end = silent.message().await.unwrap_err();
    assert_eq!(end.code(), Code::DeadlineExceeded, "{end:?}");
    assert!(
        end.message().contains("path session sent no open message"),
        "{}",
        end.message()
    );
    let c = reqwest::Client::new();
    let text = common::metrics(&c, &server.url("")).await;
    for name in [
        "pathlab_sessions_ended_total{kind=\"drive\",reason=\"no_open\"}",
        "pathlab_sessions_ended_total{kind=\"drive\",reason=\"refused\"}",
        "pathlab_sessions_ended_total{kind=\"path\",reason=\"no_open\"}",
    ] {
        assert_eq!(common::metric(&text, name), Some(1.0), "{name} in\n{text}");
    }
}

/// A message over the size limit is RESOURCE_EXHAUSTED naming the limit,
/// on the stream (the session ends) as on a unary call (tonic's decoder
/// alone would say OUT_OF_RANGE, naming nothing).
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_message_over_the_limit_is_resource_exhausted_naming_it() {
    let server = Server::start(
        "sqlite::memory:",
        &["--workers", "0", "--max-body-bytes", "20000"],
    );
    let ch = channel(&server, None).await;
    let world = builtin("easy").unwrap();
    let mut client = DriveClient::new(ch.clone());
    let mut ends = open(
        &mut client,
        open_in(&world, "astar", proto::Robot::Burger, &Params::default()),
    )
    .await;
    ends.rx.message().await.unwrap().unwrap();
    // 4,096 beams: about 33 kB.
    let o = proto::Observation {
        t: 0.0,
        pose: Some(pose(world.start[0], world.start[1], 0.0)),
        scans: vec![proto::LaserScan {
            angle_min: -3.0,
            angle_increment: 6.0 / 4095.0,
            range_min: 0.1,
            range_max: 3.5,
            ranges: vec![1.0; 4096],
            ..Default::default()
        }],
        ..Default::default()
    };
    ends.tx
        .send(proto::DriveRequest {
            message: Some(proto::drive_request::Message::Observation(o)),
            answered: 1,
        })
        .await
        .unwrap();
    let e = ends.rx.message().await.unwrap_err();
    assert_eq!(e.code(), Code::ResourceExhausted, "{e:?}");
    assert!(
        e.message()
            .contains("bytes is over the drive session's limit of 20000 bytes (--max-body-bytes)"),
        "{}",
        e.message()
    );
    let mut worlds = proto::worlds_client::WorldsClient::new(ch);
    let e = worlds
        .create_world(proto::CreateWorldRequest {
            source: Some(proto::create_world_request::Source::Sdf("x".repeat(30_000))),
            ..Default::default()
        })
        .await
        .unwrap_err();
    assert_eq!(e.code(), Code::ResourceExhausted, "{e:?}");
    assert!(
        e.message()
            .contains("is over this method's limit of 20000 bytes"),
        "{}",
        e.message()
    );
}
