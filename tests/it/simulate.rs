//! The simulation stream (`pathlab.v1.Simulate`, issue 46) on a real socket:
//! pathlab is the robot and the world, the client the planner. Held to the
//! truth back to back: pathlab's own planner, reached through a `Drive`
//! session, drives a `Simulate` episode (observations from one to the other,
//! commands back), and the episode's record is `pathlab run`'s to the byte.
//! An experiment's external planner fills its runs through episodes and is
//! summarised beside pathlab's; the session rules are `Drive`'s.

use crate::common::{self, Server};
use pathlab::api::grpc::proto;
use pathlab::api::grpc::proto::drive_client::DriveClient;
use pathlab::api::grpc::proto::simulate_client::SimulateClient;
use pathlab_core::profile::RobotProfile;
use pathlab_core::run::{execute, oracle_length, Params, RunRecord};
use pathlab_core::world::{builtin, World};
use serde_json::{json, Value};
use std::time::Duration;
use tonic::transport::Channel;
use tonic::{Code, Status};

async fn channel(server: &Server) -> Channel {
    Channel::from_shared(server.grpc.clone())
        .unwrap()
        .connect()
        .await
        .unwrap()
}

/// A bidirectional stream's two ends, and how many answers were read.
struct Ends<Q, A> {
    tx: tokio::sync::mpsc::Sender<Q>,
    rx: tonic::Streaming<A>,
    read: u64,
}

impl<Q, A> Ends<Q, A> {
    async fn send(&mut self, q: Q) {
        // A send to a stream the server has ended fails; its status comes
        // with the next read.
        let _ = self.tx.send(q).await;
    }

    /// The next answer, or the stream's end status (OK: ended without one).
    async fn read(&mut self) -> Result<A, Status> {
        let a = self
            .rx
            .message()
            .await?
            .ok_or_else(|| Status::ok("the stream ended"))?;
        self.read += 1;
        Ok(a)
    }
}

type Episode = Ends<proto::SimulateRequest, proto::SimulateResponse>;
type DriveEnds = Ends<proto::DriveRequest, proto::DriveResponse>;

async fn open_episode<T>(client: &mut SimulateClient<T>, open: proto::SimulateOpen) -> Episode
where
    T: tonic::client::GrpcService<tonic::body::Body>,
    T::Error: Into<tonic::codegen::StdError>,
    T::ResponseBody: tonic::codegen::Body<Data = tonic::codegen::Bytes> + Send + 'static,
    <T::ResponseBody as tonic::codegen::Body>::Error: Into<tonic::codegen::StdError> + Send,
{
    let (tx, rx) = tokio::sync::mpsc::channel(8);
    tx.send(proto::SimulateRequest {
        message: Some(proto::simulate_request::Message::Open(open)),
        answered: 0,
    })
    .await
    .unwrap();
    let rx = client
        .episode(tokio_stream::wrappers::ReceiverStream::new(rx))
        .await
        .unwrap()
        .into_inner();
    Ends { tx, rx, read: 0 }
}

async fn open_drive(client: &mut DriveClient<Channel>, open: proto::DriveOpen) -> DriveEnds {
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
    Ends { tx, rx, read: 0 }
}

fn command(c: proto::DriveCommand, answered: u64) -> proto::SimulateRequest {
    proto::SimulateRequest {
        message: Some(proto::simulate_request::Message::Command(c)),
        answered,
    }
}

fn drive_at(linear: f64, angular: f64) -> proto::DriveCommand {
    proto::DriveCommand {
        velocity: Some(proto::Twist2D { linear, angular }),
        state: proto::DriveState::Driving as i32,
        ..Default::default()
    }
}

fn opened(first: proto::SimulateResponse) -> proto::SimulateOpened {
    assert_eq!(first.sequence, 1);
    match first.answer {
        Some(proto::simulate_response::Answer::Opened(o)) => o,
        other => panic!("not opened: {other:?}"),
    }
}

/// Episode `open` driven by pathlab's `planner` through a `Drive` session on
/// the same channel, back to back: the episode's observations go to the
/// session as they are, its commands back as they are. The episode's end.
async fn back_to_back(
    ch: &Channel,
    open: proto::SimulateOpen,
    planner: &str,
    robot: proto::Robot,
    params: &Params,
) -> proto::SimulateEnd {
    let mut episode = open_episode(&mut SimulateClient::new(ch.clone()), open.clone()).await;
    let start = opened(episode.read().await.unwrap());
    let mut drive = open_drive(
        &mut DriveClient::new(ch.clone()),
        proto::DriveOpen {
            robot: robot as i32,
            params: Some(pathlab::api::grpc::params_out(params)),
            planner: planner.into(),
            goal: start.goal,
            goal_tolerance: Some(params.sim.goal_tolerance),
            bounds: start.bounds,
            world_id: String::new(),
            seed: start.seed,
            run_world: start.world.clone(),
            run_index: start.run_index,
        },
    )
    .await;
    let d = drive.read().await.unwrap();
    let Some(proto::drive_response::Answer::Opened(d)) = d.answer else {
        panic!("drive session not opened: {d:?}");
    };
    assert_eq!(d.steers, !open.waypoints, "{planner} steers: {}", d.steers);
    let mut observation = start.observation.expect("a first observation");
    loop {
        let answered = drive.read;
        drive
            .send(proto::DriveRequest {
                message: Some(proto::drive_request::Message::Observation(observation)),
                answered,
            })
            .await;
        let c = drive.read().await.unwrap();
        let Some(proto::drive_response::Answer::Command(c)) = c.answer else {
            panic!("not a command: {c:?}");
        };
        let answered = episode.read;
        episode.send(command(c, answered)).await;
        let r = episode.read().await.unwrap();
        assert_eq!(r.sequence, episode.read);
        match r.answer {
            Some(proto::simulate_response::Answer::Observation(o)) => observation = o,
            Some(proto::simulate_response::Answer::End(end)) => return end,
            other => panic!("{other:?}"),
        }
    }
}

/// Uploads `world` as JSON (REST), under its name.
async fn upload(c: &reqwest::Client, server: &Server, world: &World) {
    let r = c
        .post(server.url("/v1/worlds"))
        .json(world)
        .send()
        .await
        .unwrap();
    assert!(r.status().is_success(), "{}", r.text().await.unwrap());
}

/// pathlab's planners, driven from outside through the stream, make the
/// run `pathlab run` makes, to the byte: the Burger's astar (turning points),
/// dwa and psofs-fast (steering) in the paper's worlds, and the Jackal's dwa
/// and psofs-fast in BARN's world_36 by BARN's rules when `../shared/` is
/// there (its 720 beams, its dynamics and EKF pose, the latencies).
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_planner_driving_the_episode_from_outside_makes_pathlab_runs_record() {
    let server = Server::start("sqlite::memory:", &["--workers", "0"]);
    let ch = channel(&server).await;
    let c = reqwest::Client::new();
    let burger = Params::default();
    let mut cases: Vec<(World, &str, bool, proto::Robot, Params)> = vec![
        (
            builtin("hard").unwrap(),
            "astar",
            true,
            proto::Robot::Burger,
            burger.clone(),
        ),
        (
            builtin("medium").unwrap(),
            "dwa",
            false,
            proto::Robot::Burger,
            burger.clone(),
        ),
        (
            builtin("easy").unwrap(),
            "psofs-fast",
            false,
            proto::Robot::Burger,
            burger.clone(),
        ),
    ];
    if let Some(world) = common::barn_world("barn-calibration", 36) {
        upload(&c, &server, &world).await;
        let rules = pathlab_core::barn::rules(RobotProfile::Jackal.params());
        for planner in ["dwa", "psofs-fast", "astar"] {
            cases.push((
                world.clone(),
                planner,
                planner == "astar",
                proto::Robot::Jackal,
                rules.clone(),
            ));
        }
    }
    for (world, planner, waypoints, robot, params) in cases {
        let open = proto::SimulateOpen {
            world_id: world.name.clone(),
            robot: robot as i32,
            params: Some(pathlab::api::grpc::params_out(&params)),
            seed: Some(7),
            run_index: 1,
            planner: planner.into(),
            experiment_id: String::new(),
            waypoints,
        };
        let end = back_to_back(&ch, open, planner, robot, &params).await;
        assert_eq!(end.experiment_id, "", "not stored");
        let record = pathlab::api::grpc::run_in(end.run.unwrap()).unwrap();
        let oracle = oracle_length(&world, &params.planner);
        let direct = execute(&world, planner, 7, 1, &params, oracle).unwrap();
        let what = format!("{planner} in {} ({robot:?})", world.name);
        common::assert_same_record(&record, &direct, &what);
        assert!(
            !record.trajectory.is_empty(),
            "{what}: the trajectory comes too"
        );
        eprintln!("{what}: {:?} in {:.1} s", record.outcome, record.sim_time_s);
    }
}

/// Submits `spec` and waits until the experiment's progress reaches `done`.
async fn wait_done(c: &reqwest::Client, server: &Server, id: &str, done: u64) -> Value {
    for _ in 0..1200 {
        let v = common::get_json(c, &server.url(&format!("/v1/experiments/{id}"))).await;
        if v["progress"]["done"].as_u64() == Some(done) {
            return v;
        }
        tokio::time::sleep(Duration::from_millis(100)).await;
    }
    panic!("experiment {id} never reached {done} runs done");
}

/// Every summary the service serves of an experiment, by name.
async fn summaries(
    c: &reqwest::Client,
    server: &Server,
    id: &str,
    barn: bool,
) -> Vec<(String, String)> {
    let mut paths = vec![
        "pareto".to_string(),
        // The reference named: pathlab's default is psofs where it runs.
        "ttests?reference=dwa".to_string(),
        "stats?reference=dwa".to_string(),
    ];
    if barn {
        paths.push("barn".into());
    }
    let mut out = Vec::new();
    for p in paths {
        let r = c
            .get(server.url(&format!("/v1/experiments/{id}/{p}")))
            .send()
            .await
            .unwrap();
        let status = r.status();
        let text = r.text().await.unwrap();
        assert_eq!(status, 200, "{p}: {text}");
        out.push((p, text));
    }
    out
}

/// An experiment of an external planner beside pathlab's dwa: its runs wait
/// in the experiment until episodes fill them (the experiment is running
/// until then), each episode takes the experiment's world, robot, rules and
/// seed, and every summary the service has (runs, the Pareto fronts, t-tests,
/// rank tests, `runs.csv`, BARN's report, the dashboard) is the one of an
/// experiment where pathlab ran the same planner itself, relabelled. Episodes
/// that name a run the experiment does not keep, or one stored already, are
/// refused by name and store nothing.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn an_external_planners_runs_sit_in_the_experiment_beside_pathlabs() {
    let server = Server::start("sqlite::memory:", &["--workers", "2"]);
    let ch = channel(&server).await;
    let c = reqwest::Client::new();
    let mut cases = vec![(
        vec!["easy".to_string(), "medium".to_string()],
        json!({}),
        proto::Robot::Burger,
        Params::default(),
        "psofs",
        true,
        false,
    )];
    if let Some(world) = common::barn_world("barn-calibration", 36) {
        upload(&c, &server, &world).await;
        let rules = pathlab_core::barn::rules(RobotProfile::Jackal.params());
        cases.push((
            vec![world.name.clone()],
            json!({"sim": {"goal_tolerance": 1.0, "time_limit": 100.0}}),
            proto::Robot::Jackal,
            rules,
            "psofs-fast",
            false,
            true,
        ));
    }
    for (worlds, overrides, drive_robot, params, inner, waypoints, barn) in cases {
        let robot_name = if barn { "jackal" } else { "burger" };
        let spec = |planners: Value, external: Value| {
            json!({"worlds": worlds, "planners": planners, "external": external, "runs": 3,
                   "seed": 11, "robot": robot_name, "params": overrides})
        };
        let id = common::submit(&c, &server, spec(json!(["dwa"]), json!(["mine"]))).await;
        let pathlabs = common::submit(&c, &server, spec(json!(["dwa", inner]), json!([]))).await;
        let per_planner = 3 * worlds.len() as u64;
        // pathlab's runs are done; the external planner's wait.
        let view = wait_done(&c, &server, &id, per_planner).await;
        assert_eq!(view["progress"]["planned"], 2 * per_planner);
        assert_eq!(view["status"], "running", "{view}");
        assert_eq!(view["spec"]["external"], json!(["mine"]));
        let open = |world: &str, run_index: u32| proto::SimulateOpen {
            world_id: world.into(),
            robot: 0,
            params: None,
            seed: None,
            run_index,
            planner: "mine".into(),
            experiment_id: id.clone(),
            waypoints,
        };
        for world in &worlds {
            for run_index in 0..3 {
                let end =
                    back_to_back(&ch, open(world, run_index), inner, drive_robot, &params).await;
                assert_eq!(end.experiment_id, id);
                let run = end.run.unwrap();
                assert_eq!((run.planner.as_str(), run.run_index), ("mine", run_index));
            }
        }
        wait_done(&c, &server, &id, 2 * per_planner).await;
        wait_done(&c, &server, &pathlabs, 2 * per_planner).await;
        let view = common::get_json(&c, &server.url(&format!("/v1/experiments/{id}"))).await;
        assert_eq!(view["status"], "done", "{view}");
        // Every summary is pathlab's own planner's, relabelled.
        let relabel = |text: &str| text.replace(inner, "mine");
        let ours = summaries(&c, &server, &id, barn).await;
        let theirs = summaries(&c, &server, &pathlabs, barn).await;
        for ((what, a), (_, b)) in ours.iter().zip(&theirs) {
            let (a, b): (Value, Value) = (
                serde_json::from_str(a).unwrap(),
                serde_json::from_str(&relabel(b)).unwrap(),
            );
            // The bootstrap's draws come from the opponent's name (a
            // comparison's identity), so its interval alone moves.
            let unseeded = |mut v: Value| {
                for row in v["rows"].as_array_mut().into_iter().flatten() {
                    row.as_object_mut().unwrap().remove("mean_diff_ci95");
                }
                v
            };
            assert_eq!(
                unseeded(a),
                unseeded(b),
                "{what} of {robot_name}'s experiment"
            );
            assert!(
                ours.iter().any(|(_, t)| t.contains("\"mine\"")),
                "{what}: no line for mine"
            );
        }
        // The runs, through the listing, one to the byte (their wall time aside).
        let runs = |id: String| {
            let c = c.clone();
            let url = server.url(&format!("/v1/experiments/{id}/runs?limit=100"));
            async move {
                let page = common::get_json(&c, &url).await;
                let mut runs: Vec<RunRecord> =
                    serde_json::from_value(page["runs"].clone()).unwrap();
                for r in &mut runs {
                    r.wall_ms = 0.0;
                    if r.planner != "dwa" {
                        r.planner = "mine".into();
                    }
                }
                runs.sort_by(|a, b| {
                    (&a.world, &a.planner, a.run_index).cmp(&(&b.world, &b.planner, b.run_index))
                });
                runs
            }
        };
        let (a, b) = (runs(id.clone()).await, runs(pathlabs.clone()).await);
        assert_eq!(a.len() as u64, 2 * per_planner);
        for (a, b) in a.iter().zip(&b) {
            common::assert_same_record(
                a,
                b,
                &format!("{}'s run {} in {}", a.planner, a.run_index, a.world),
            );
        }
        // runs.csv has the planner's rows.
        let csv =
            common::get_text(&c, &server.url(&format!("/v1/experiments/{id}/runs.csv"))).await;
        assert_eq!(
            csv.lines().filter(|l| l.contains(",mine,")).count() as u64,
            per_planner,
            "{csv}"
        );
        // The dashboard's page names it beside dwa.
        let page = common::get_text(&c, &server.url(&format!("/experiments/{id}"))).await;
        assert!(page.contains("mine") && page.contains("dwa"));
        if barn {
            assert!(page.contains("<td>mine</td>"), "BARN's table has its row");
        }

        // Refusals, by name; nothing is stored.
        let refused = |open: proto::SimulateOpen| {
            let ch = ch.clone();
            async move {
                let mut e = open_episode(&mut SimulateClient::new(ch), open).await;
                e.read().await.unwrap_err()
            }
        };
        let w = worlds[0].as_str();
        for (open, code, needle) in [
            (open(w, 0), Code::FailedPrecondition, "is stored already"),
            (
                proto::SimulateOpen {
                    seed: Some(3),
                    ..open(w, 0)
                },
                Code::InvalidArgument,
                "open.seed",
            ),
            (
                proto::SimulateOpen {
                    params: Some(pathlab::api::grpc::params_out(&params)),
                    ..open(w, 0)
                },
                Code::InvalidArgument,
                "open.params",
            ),
            (
                proto::SimulateOpen {
                    planner: "yours".into(),
                    ..open(w, 0)
                },
                Code::InvalidArgument,
                "open.planner \"yours\" is not one of",
            ),
            (
                proto::SimulateOpen {
                    planner: "dwa".into(),
                    ..open(w, 0)
                },
                Code::InvalidArgument,
                "open.planner \"dwa\" is not one of",
            ),
            (
                open("hard", 0),
                Code::InvalidArgument,
                "open.world_id \"hard\" is not one of",
            ),
            (
                open(w, 3),
                Code::InvalidArgument,
                "open.run_index 3 is past",
            ),
            (
                proto::SimulateOpen {
                    experiment_id: "nope".into(),
                    ..open(w, 0)
                },
                Code::NotFound,
                "no experiment with id \"nope\"",
            ),
            (
                proto::SimulateOpen {
                    experiment_id: pathlabs.clone(),
                    ..open(w, 0)
                },
                Code::InvalidArgument,
                "it has none",
            ),
        ] {
            let e = refused(open.clone()).await;
            assert_eq!(e.code(), code, "{open:?}: {e:?}");
            assert!(e.message().contains(needle), "{needle:?}: {}", e.message());
        }
        let a2 = runs(id.clone()).await;
        assert_eq!(
            a.iter().map(common::record_bytes).collect::<Vec<_>>(),
            a2.iter().map(common::record_bytes).collect::<Vec<_>>(),
            "the refusals stored nothing"
        );
    }
}

/// Submitting external planners: labels checked by name, nothing stored.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn external_planners_are_checked_at_submission() {
    let server = Server::start("sqlite::memory:", &["--workers", "0"]);
    let c = reqwest::Client::new();
    for (external, needle) in [
        (json!(["dwa"]), "dwa"),
        (json!(["mine", "mine"]), "mine"),
        (json!(["my planner"]), "my planner"),
        (json!(["astar"]), "astar"),
        (
            json!((0..17).map(|i| format!("p{i}")).collect::<Vec<_>>()),
            "16",
        ),
    ] {
        let r = c
            .post(server.url("/v1/experiments"))
            .json(&json!({"worlds": ["easy"], "planners": ["astar"], "external": external}))
            .send()
            .await
            .unwrap();
        let status = r.status();
        let text = r.text().await.unwrap();
        assert_eq!(status, 422, "{external}: {text}");
        assert!(text.contains(needle), "{needle}: {text}");
    }
    // An experiment of external planners alone.
    let id = common::submit(
        &c,
        &server,
        json!({"worlds": ["easy"], "external": ["mine"], "runs": 2}),
    )
    .await;
    let list = common::get_json(&c, &server.url("/v1/experiments")).await;
    assert_eq!(list["experiments"].as_array().unwrap().len(), 1, "{list}");
    let view = common::get_json(&c, &server.url(&format!("/v1/experiments/{id}"))).await;
    assert_eq!(view["progress"]["planned"], 2);
    assert_eq!(view["spec"]["planners"], json!([]));
}

/// The session rules are Drive's: the token; RESOURCE_EXHAUSTED past
/// --max-episodes, naming it; INVALID_ARGUMENT naming the field; and two
/// episodes on one channel, one of which stops sending, that one ending alone
/// with DEADLINE_EXCEEDED after --episode-idle-seconds while the other runs
/// on to its end and frees its place.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn episodes_keep_the_session_rules() {
    let server = Server::start(
        "sqlite::memory:",
        &[
            "--workers",
            "0",
            "--token",
            "t0k",
            "--max-episodes",
            "2",
            "--episode-idle-seconds",
            "1",
        ],
    );
    let ch = channel(&server).await;
    let good = proto::SimulateOpen {
        world_id: "easy".into(),
        planner: "mine".into(),
        ..Default::default()
    };
    // Without the token.
    let (tx, rx) = tokio::sync::mpsc::channel(1);
    tx.send(proto::SimulateRequest {
        message: Some(proto::simulate_request::Message::Open(good.clone())),
        answered: 0,
    })
    .await
    .unwrap();
    let refused = SimulateClient::new(ch.clone())
        .episode(tokio_stream::wrappers::ReceiverStream::new(rx))
        .await
        .unwrap_err();
    assert_eq!(refused.code(), Code::Unauthenticated);
    let token = |mut r: tonic::Request<()>| {
        r.metadata_mut()
            .insert("authorization", "Bearer t0k".parse().unwrap());
        Ok(r)
    };
    let mut client = SimulateClient::with_interceptor(ch.clone(), token);

    // Opens that cannot start.
    for (open, code, needle) in [
        (
            proto::SimulateOpen {
                planner: String::new(),
                ..good.clone()
            },
            Code::InvalidArgument,
            "open.planner",
        ),
        (
            proto::SimulateOpen {
                planner: "a b".into(),
                ..good.clone()
            },
            Code::InvalidArgument,
            "open.planner \"a b\"",
        ),
        (
            proto::SimulateOpen {
                world_id: String::new(),
                ..good.clone()
            },
            Code::InvalidArgument,
            "open.world_id is required",
        ),
        (
            proto::SimulateOpen {
                world_id: "atlantis".into(),
                ..good.clone()
            },
            Code::NotFound,
            "atlantis",
        ),
        (
            proto::SimulateOpen {
                robot: 99,
                ..good.clone()
            },
            Code::InvalidArgument,
            "robot 99",
        ),
        (
            proto::SimulateOpen {
                params: Some(proto::Params {
                    sim: Some(proto::SimParams {
                        dt: Some(-1.0),
                        ..Default::default()
                    }),
                    planner: None,
                }),
                ..good.clone()
            },
            Code::InvalidArgument,
            "dt",
        ),
    ] {
        let mut e = open_episode(&mut client, open.clone()).await;
        let status = e.read().await.unwrap_err();
        assert_eq!(status.code(), code, "{open:?}: {status:?}");
        assert!(
            status.message().contains(needle),
            "{needle:?}: {}",
            status.message()
        );
    }
    // Malformed commands end the episode naming the field.
    let nan = proto::DriveCommand {
        velocity: Some(proto::Twist2D {
            linear: f64::NAN,
            angular: 0.0,
        }),
        ..Default::default()
    };
    let failed_bare = proto::DriveCommand {
        state: proto::DriveState::Failed as i32,
        ..Default::default()
    };
    let bad_state = proto::DriveCommand {
        state: 42,
        ..drive_at(0.1, 0.0)
    };
    let no_velocity = proto::DriveCommand::default();
    for (message, needle) in [
        (command(nan, 1), "command.velocity.linear"),
        (command(failed_bare, 1), "command.failure"),
        (command(bad_state, 1), "command.state 42"),
        (command(no_velocity, 1), "command.velocity is required"),
        (command(drive_at(0.1, 0.0), 5), "answered is 5"),
        (
            proto::SimulateRequest {
                message: Some(proto::simulate_request::Message::Open(good.clone())),
                answered: 1,
            },
            "open already",
        ),
        (
            proto::SimulateRequest {
                message: None,
                answered: 1,
            },
            "needs a command",
        ),
    ] {
        let mut e = open_episode(&mut client, good.clone()).await;
        let o = opened(e.read().await.unwrap());
        assert!(o.observation.is_some());
        e.send(message).await;
        let status = e.read().await.unwrap_err();
        assert_eq!(status.code(), Code::InvalidArgument, "{needle}: {status:?}");
        assert!(
            status.message().contains(needle),
            "{needle:?}: {}",
            status.message()
        );
    }

    // Two episodes on one channel: the quiet one opens and says nothing.
    let mut quiet = open_episode(&mut client, good.clone()).await;
    opened(quiet.read().await.unwrap());
    let patient = proto::SimulateOpen {
        params: Some(proto::Params {
            sim: Some(proto::SimParams {
                stuck_time: Some(1000.0),
                time_limit: Some(1000.0),
                ..Default::default()
            }),
            planner: None,
        }),
        ..good.clone()
    };
    let mut busy = open_episode(&mut client, patient).await;
    let start = opened(busy.read().await.unwrap());
    assert_eq!(start.world, "easy");
    assert_eq!(start.seed, 1, "the default seed");
    // Past the cap while both are open.
    let mut third = open_episode(&mut client, good.clone()).await;
    let full = third.read().await.unwrap_err();
    assert_eq!(full.code(), Code::ResourceExhausted, "{full:?}");
    assert!(
        full.message().contains("2 simulation episodes are open"),
        "{}",
        full.message()
    );
    // The busy one commands for longer than the idle deadline, every 10 ms
    // (standing still), then gives up. Meanwhile the quiet one is closed on
    // its deadline, and its place is free for another.
    let mut t = 0.0;
    let mut admitted = None;
    let began = std::time::Instant::now();
    let end = loop {
        let answered = busy.read;
        if admitted.is_none() && began.elapsed() > Duration::from_millis(1400) {
            let mut next = open_episode(&mut client, good.clone()).await;
            opened(next.read().await.unwrap());
            admitted = Some(next);
        }
        let c = if began.elapsed() < Duration::from_millis(1500) {
            tokio::time::sleep(Duration::from_millis(10)).await;
            drive_at(0.0, 0.0)
        } else {
            proto::DriveCommand {
                state: proto::DriveState::Failed as i32,
                failure: proto::DriveFailure::NoPath as i32,
                ..Default::default()
            }
        };
        busy.send(command(c, answered)).await;
        match busy.read().await.unwrap().answer {
            Some(proto::simulate_response::Answer::Observation(o)) => {
                assert!(o.t > t || t == 0.0, "the clock runs");
                t = o.t;
            }
            Some(proto::simulate_response::Answer::End(end)) => break end,
            other => panic!("{other:?}"),
        }
    };
    let run = end.run.unwrap();
    assert_eq!(
        run.outcome,
        proto::Outcome::NoPath as i32,
        "the planner's own end"
    );
    assert!(run.sim_time_s > 1.0, "{}", run.sim_time_s);
    assert!(admitted.is_some());
    // The quiet one ended alone on its deadline.
    let status = quiet.read().await.unwrap_err();
    assert_eq!(status.code(), Code::DeadlineExceeded, "{status:?}");
    assert!(
        status.message().contains("simulation episode"),
        "{}",
        status.message()
    );
    // And the busy one's place is free again.
    let mut again = open_episode(&mut client, good).await;
    opened(again.read().await.unwrap());
}

/// A BARN world as `pathlab import --preset barn --reference` makes it, over
/// REST as a multipart upload (`sdf` and `reference_npy`, what curl sends)
/// and over gRPC (what the Python package's `pathlab/Barn-v0` uploads); a
/// reference that is not NumPy's, and parts missing, unknown or twice, are
/// refused by name and store nothing.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_barn_world_uploads_with_its_reference_path() {
    use reqwest::multipart::{Form, Part};
    let Some(dir) = common::shared_data("barn-calibration") else {
        return;
    };
    let server = Server::start("sqlite::memory:", &["--workers", "0"]);
    let mut worlds = proto::worlds_client::WorldsClient::new(channel(&server).await);
    let sdf = std::fs::read_to_string(dir.join("worlds/world_36.world")).unwrap();
    let npy = std::fs::read(dir.join("path_files/path_36.npy")).unwrap();
    let expected = common::barn_world("barn-calibration", 36).unwrap();
    let http = reqwest::Client::new();
    let upload = |form: Form| {
        http.post(server.url("/v1/worlds?preset=barn&name=world_36"))
            .multipart(form)
            .send()
    };
    let part = |bytes: &[u8], file: &str| Part::bytes(bytes.to_vec()).file_name(file.to_string());
    let sdf_part = || part(sdf.as_bytes(), "world_36.world");
    for (form, needle) in [
        (
            Form::new()
                .part("sdf", sdf_part())
                .part("reference_npy", part(b"not numpy", "path_36.npy")),
            "reference_npy: ",
        ),
        (
            Form::new().part("reference_npy", part(&npy, "path_36.npy")),
            "multipart part \"sdf\" is missing",
        ),
        (
            Form::new()
                .part("sdf", sdf_part())
                .part("path", part(&npy, "p.npy")),
            "multipart part \"path\" is not one of sdf, reference_npy",
        ),
        (
            Form::new().part("sdf", sdf_part()).part("sdf", sdf_part()),
            "multipart part \"sdf\" is given twice",
        ),
    ] {
        let r = upload(form).await.unwrap();
        assert_eq!(r.status().as_u16(), 422, "{needle}");
        let body: Value = r.json().await.unwrap();
        let message = body["error"]["message"].as_str().unwrap_or_default();
        assert!(message.contains(needle), "{needle}: {body}");
    }
    let none = http
        .get(server.url("/v1/worlds/world_36"))
        .send()
        .await
        .unwrap();
    assert_eq!(
        none.status().as_u16(),
        404,
        "a refused upload stored nothing"
    );
    let r = upload(
        Form::new()
            .part("sdf", sdf_part())
            .part("reference_npy", part(&npy, "path_36.npy")),
    )
    .await
    .unwrap();
    assert_eq!(r.status().as_u16(), 201);
    let stored: World =
        serde_json::from_value(r.json::<Value>().await.unwrap()["world"].clone()).unwrap();
    assert_eq!(stored, expected);
    let request = |reference_npy: Vec<u8>| proto::CreateWorldRequest {
        source: Some(proto::create_world_request::Source::Sdf(sdf.clone())),
        name: "world_36".into(),
        preset: "barn".into(),
        reference_npy,
        ..Default::default()
    };
    let bad = worlds
        .create_world(request(b"not numpy".to_vec()))
        .await
        .unwrap_err();
    assert_eq!(bad.code(), Code::InvalidArgument);
    assert!(bad.message().contains("reference_npy"), "{}", bad.message());
    // The same world again over gRPC: the one stored.
    let made = worlds
        .create_world(request(npy))
        .await
        .unwrap()
        .into_inner();
    assert_eq!(
        made.world.unwrap(),
        pathlab::api::grpc::world_out(&expected)
    );
}

type Batch = Ends<proto::SimulateBatchRequest, proto::SimulateBatchResponse>;

/// A `Simulate.Episodes` stream whose first message is `lanes`.
async fn open_batch(ch: &Channel, lanes: Vec<proto::SimulateLaneRequest>) -> Batch {
    let (tx, rx) = tokio::sync::mpsc::channel(8);
    tx.send(proto::SimulateBatchRequest { lanes, answered: 0 })
        .await
        .unwrap();
    let rx = SimulateClient::new(ch.clone())
        .episodes(tokio_stream::wrappers::ReceiverStream::new(rx))
        .await
        .unwrap()
        .into_inner();
    Ends { tx, rx, read: 0 }
}

fn lane_open(lane: u32, open: proto::SimulateOpen) -> proto::SimulateLaneRequest {
    proto::SimulateLaneRequest {
        lane,
        message: Some(proto::simulate_lane_request::Message::Open(open)),
    }
}

fn lane_command(lane: u32, c: proto::DriveCommand) -> proto::SimulateLaneRequest {
    proto::SimulateLaneRequest {
        lane,
        message: Some(proto::simulate_lane_request::Message::Command(c)),
    }
}

/// A lane's run and its planner, pathlab's own, in this process.
struct LaneRun {
    world: World,
    planner: &'static str,
    seed: u64,
    params: Params,
    session: pathlab_core::drive::Session,
    last: (f64, f64),
}

impl LaneRun {
    fn new(world: World, planner: &'static str, seed: u64, params: Params) -> LaneRun {
        let session =
            pathlab_core::drive::Session::new(&world, planner, planner, seed, 0, &params).unwrap();
        LaneRun {
            world,
            planner,
            seed,
            params,
            session,
            last: (0.0, 0.0),
        }
    }

    fn open(&self, robot: proto::Robot) -> proto::SimulateOpen {
        proto::SimulateOpen {
            world_id: self.world.name.clone(),
            robot: robot as i32,
            params: Some(pathlab::api::grpc::params_out(&self.params)),
            seed: Some(self.seed),
            run_index: 0,
            planner: self.planner.into(),
            experiment_id: String::new(),
            waypoints: !self.session.steers(),
        }
    }

    /// The planner's command for observation `o`.
    fn command(&mut self, o: proto::Observation) -> proto::DriveCommand {
        let o = pathlab::api::grpc::observation_in(o).unwrap();
        let scans = o
            .scans
            .iter()
            .map(|l| self.session.scan_of(l, &o.robot, "scans").unwrap())
            .collect();
        let answer = self
            .session
            .step(&pathlab_core::drive::Observation {
                t: o.t,
                robot: o.robot,
                scans,
            })
            .unwrap();
        let mut c = pathlab::api::grpc::answer_out(&answer, &mut self.last);
        c.stats = Some(pathlab::api::grpc::planner_stats_out(&self.session.stats()));
        c
    }

    /// Asserts `end` is `pathlab run`'s record of this run, to the byte.
    fn check(&self, end: proto::SimulateEnd) {
        let record = pathlab::api::grpc::run_in(end.run.unwrap()).unwrap();
        let oracle = oracle_length(&self.world, &self.params.planner);
        let direct = execute(
            &self.world,
            self.planner,
            self.seed,
            0,
            &self.params,
            oracle,
        )
        .unwrap();
        let what = format!("{} in {} (lane)", self.planner, self.world.name);
        common::assert_same_record(&record, &direct, &what);
        eprintln!("{what}: {:?} in {:.1} s", record.outcome, record.sim_time_s);
    }
}

/// Many episodes in the lanes of one `Episodes` stream, stepped by one
/// message a step, each make `pathlab run`'s record to the byte, as each
/// alone does: lanes anywhere in 0 to 63, a lane opened again after its end,
/// and a lane whose run is dropped by a new open (its new run is the one
/// recorded). With the Jackal in BARN's world_36 when `../shared/` is there.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn lanes_of_one_stream_make_each_runs_record() {
    use proto::simulate_lane_response::Answer;
    // The planners run in this test's task between messages, under the whole
    // suite's load: more time than the default idle deadline.
    let server = Server::start(
        "sqlite::memory:",
        &["--workers", "0", "--episode-idle-seconds", "120"],
    );
    let ch = channel(&server).await;
    let burger = Params::default();
    let mut runs: Vec<(u32, LaneRun, proto::Robot)> = vec![
        (
            0,
            LaneRun::new(builtin("easy").unwrap(), "astar", 3, burger.clone()),
            proto::Robot::Burger,
        ),
        (
            5,
            LaneRun::new(builtin("medium").unwrap(), "dwa", 4, burger.clone()),
            proto::Robot::Burger,
        ),
        (
            63,
            LaneRun::new(builtin("hard").unwrap(), "psofs-fast", 5, burger.clone()),
            proto::Robot::Burger,
        ),
        // Dropped after a few steps by the open of `later` below.
        (
            9,
            LaneRun::new(builtin("hard").unwrap(), "dwa", 6, burger.clone()),
            proto::Robot::Burger,
        ),
    ];
    if let Some(world) = common::barn_world("barn-calibration", 36) {
        upload(&reqwest::Client::new(), &server, &world).await;
        let rules = pathlab_core::barn::rules(RobotProfile::Jackal.params());
        runs.push((
            2,
            LaneRun::new(world, "psofs-fast", 7, rules),
            proto::Robot::Jackal,
        ));
    }
    // Lane 0 runs again after its end; lane 9 is opened anew mid-run.
    let mut again = Some(LaneRun::new(
        builtin("medium").unwrap(),
        "astar",
        8,
        burger.clone(),
    ));
    let mut later = Some(LaneRun::new(
        builtin("easy").unwrap(),
        "psofs-fast",
        9,
        burger.clone(),
    ));
    let first = runs
        .iter()
        .map(|(lane, r, robot)| lane_open(*lane, r.open(*robot)))
        .collect();
    let mut batch = open_batch(&ch, first).await;
    let mut live: std::collections::BTreeMap<u32, (LaneRun, Option<proto::Observation>)> = runs
        .into_iter()
        .map(|(lane, r, _)| (lane, (r, None)))
        .collect();
    let mut ended = Vec::new();
    let mut step = 0;
    loop {
        let r = batch.read().await.unwrap();
        assert_eq!(r.sequence, batch.read);
        let mut next = Vec::new();
        for a in r.lanes {
            let lane = a.lane;
            match a.answer.unwrap() {
                Answer::Opened(o) => {
                    assert!(a.opened_end.is_none(), "lane {lane} over at its open");
                    live.get_mut(&lane).unwrap().1 = o.observation;
                }
                Answer::Observation(o) => live.get_mut(&lane).unwrap().1 = Some(o),
                Answer::End(end) => {
                    let (run, _) = live.remove(&lane).unwrap();
                    // Checked once the stream is over: `pathlab run` takes long.
                    ended.push((run, end));
                    if let Some(r) = again.take_if(|_| lane == 0) {
                        next.push(lane_open(0, r.open(proto::Robot::Burger)));
                        live.insert(0, (r, None));
                    }
                }
            }
        }
        step += 1;
        if step == 5 {
            let r = later.take().unwrap();
            next.push(lane_open(9, r.open(proto::Robot::Burger)));
            live.insert(9, (r, None));
        }
        if live.is_empty() {
            break;
        }
        let reopened: Vec<u32> = next.iter().map(|r| r.lane).collect();
        for (lane, (run, observation)) in live.iter_mut() {
            if !reopened.contains(lane) {
                next.push(lane_command(
                    *lane,
                    run.command(observation.take().unwrap()),
                ));
            }
        }
        let answered = batch.read;
        batch
            .send(proto::SimulateBatchRequest {
                lanes: next,
                answered,
            })
            .await;
    }
    assert!(again.is_none() && later.is_none());
    assert!(ended.len() >= 5, "{} runs ended", ended.len());
    for (run, end) in ended {
        run.check(end);
    }
}

/// A lane's error ends the stream, naming the lane's field: an empty
/// message, a lane past 63 or twice in a message, a command to a lane
/// without a run, a bad command, a world not there; every open counts
/// against --max-episodes.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_lanes_error_ends_the_stream_naming_the_lane() {
    let server = Server::start(
        "sqlite::memory:",
        &["--workers", "0", "--max-episodes", "2"],
    );
    let ch = channel(&server).await;
    let easy = proto::SimulateOpen {
        world_id: "easy".into(),
        planner: "mine".into(),
        ..Default::default()
    };
    let nowhere = proto::SimulateOpen {
        world_id: "nowhere".into(),
        ..easy.clone()
    };
    let mut bad = drive_at(0.1, 0.0);
    bad.velocity.as_mut().unwrap().linear = f64::NAN;
    let cases: Vec<(
        Vec<proto::SimulateLaneRequest>,
        Option<proto::SimulateLaneRequest>,
        Code,
        &str,
    )> = vec![
        (vec![], None, Code::InvalidArgument, "lanes is empty"),
        (
            vec![lane_open(64, easy.clone())],
            None,
            Code::InvalidArgument,
            "lanes[0].lane 64 is past the last lane, 63",
        ),
        (
            vec![lane_open(1, easy.clone()), lane_open(1, easy.clone())],
            None,
            Code::InvalidArgument,
            "lanes[1].lane 1 is in the message twice",
        ),
        (
            vec![
                lane_open(0, easy.clone()),
                lane_command(3, drive_at(0.1, 0.0)),
            ],
            None,
            Code::InvalidArgument,
            "lanes[1] (lane 3): the lane has no run",
        ),
        (
            vec![lane_open(0, easy.clone()), lane_open(1, easy.clone())],
            Some(lane_command(1, bad)),
            Code::InvalidArgument,
            "lanes[0] (lane 1): command.velocity.linear must be a finite number",
        ),
        (
            vec![lane_open(4, nowhere)],
            None,
            Code::NotFound,
            "lanes[0] (lane 4): ",
        ),
        (
            vec![
                lane_open(0, easy.clone()),
                lane_open(1, easy.clone()),
                lane_open(2, easy.clone()),
            ],
            None,
            Code::ResourceExhausted,
            "lanes[2] (lane 2): ",
        ),
    ];
    for (first, then, code, says) in cases {
        let mut batch = open_batch(&ch, first.clone()).await;
        let status = match then {
            None => batch.read().await.unwrap_err(),
            Some(then) => {
                let r = batch.read().await.unwrap();
                assert_eq!(r.lanes.len(), first.len());
                batch
                    .send(proto::SimulateBatchRequest {
                        lanes: vec![then],
                        answered: 1,
                    })
                    .await;
                batch.read().await.unwrap_err()
            }
        };
        assert_eq!(status.code(), code, "{}", status.message());
        assert!(
            status.message().contains(says),
            "{} (wanted {says:?})",
            status.message()
        );
    }
    // Every lane's place was given back with its stream's end.
    let mut batch = open_batch(&ch, vec![lane_open(0, easy.clone()), lane_open(1, easy)]).await;
    assert_eq!(batch.read().await.unwrap().lanes.len(), 2);
}
