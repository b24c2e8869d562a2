//! The gRPC API on a real socket: the `pathlab serve` binary driven by tonic
//! clients generated from the same proto, the standard health client, and the
//! reflection clients of both protocol versions.

use crate::common;

use crate::common::Server;
use pathlab::api::grpc::proto;
use pathlab::api::grpc::proto::experiments_client::ExperimentsClient;
use pathlab::api::grpc::proto::planning_client::PlanningClient;
use pathlab::api::grpc::proto::worlds_client::WorldsClient;
use pathlab_core::experiment::{pareto_fronts, ttests, MetricSet};
use pathlab_core::run::{Params, RunRecord};
use prost::Message as _;
use tokio_stream::StreamExt;
use tonic::service::interceptor::InterceptedService;
use tonic::transport::Channel;
use tonic::{Code, Request, Status};

type Auth = fn(Request<()>) -> Result<Request<()>, Status>;

fn with_token(mut r: Request<()>) -> Result<Request<()>, Status> {
    r.metadata_mut()
        .insert("authorization", "Bearer t0k".parse().unwrap());
    Ok(r)
}

async fn channel(s: &Server) -> Channel {
    Channel::from_shared(s.grpc.clone())
        .unwrap()
        .connect()
        .await
        .unwrap()
}

fn point(p: [f64; 2]) -> proto::Point {
    proto::Point { x: p[0], y: p[1] }
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn grpc_mirrors_rest_and_the_library() {
    grpc_mirrors_rest_and_the_library_on("sqlite::memory:").await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn grpc_mirrors_rest_and_the_library_on_postgres() {
    let Some(pg) = common::postgres::Postgres::start("grpc_mirrors_rest_and_the_library") else {
        return;
    };
    grpc_mirrors_rest_and_the_library_on(&pg.url()).await;
}

async fn grpc_mirrors_rest_and_the_library_on(db: &str) {
    let server = Server::start(db, &["--token", "t0k", "--workers", "2"]);
    let ch = channel(&server).await;
    let mut worlds = WorldsClient::with_interceptor(ch.clone(), with_token as Auth);
    let mut planning = PlanningClient::with_interceptor(ch.clone(), with_token as Auth);
    let mut experiments: ExperimentsClient<InterceptedService<Channel, Auth>> =
        ExperimentsClient::with_interceptor(ch.clone(), with_token as Auth);

    // Worlds: the built-ins, an inline world, errors.
    let list = worlds
        .list_worlds(proto::ListWorldsRequest::default())
        .await
        .unwrap()
        .into_inner();
    let easy = list.worlds.iter().find(|w| w.id == "easy").unwrap();
    assert!(easy.builtin);
    assert!(list.next.is_empty(), "one page holds the built-ins");
    // Paged: two at a time, the cursor the last id.
    let first = worlds
        .list_worlds(proto::ListWorldsRequest {
            limit: 2,
            cursor: String::new(),
        })
        .await
        .unwrap()
        .into_inner();
    let ids: Vec<&str> = first.worlds.iter().map(|w| w.id.as_str()).collect();
    assert_eq!(
        (ids.as_slice(), first.next.as_str()),
        (["easy", "medium"].as_slice(), "medium")
    );
    let rest = worlds
        .list_worlds(proto::ListWorldsRequest {
            limit: 2,
            cursor: first.next,
        })
        .await
        .unwrap()
        .into_inner();
    assert_eq!(rest.worlds[0].id, "hard");
    let bad = worlds
        .list_worlds(proto::ListWorldsRequest {
            limit: 5000,
            cursor: String::new(),
        })
        .await
        .unwrap_err();
    assert_eq!(bad.code(), tonic::Code::InvalidArgument, "{bad:?}");
    let easy_world = pathlab_core::world::builtin("easy").unwrap();
    assert_eq!(
        easy.world.as_ref().unwrap(),
        &pathlab::api::grpc::world_out(&easy_world)
    );
    let mut room = easy_world.clone();
    room.name = "room".into();
    room.goal = [4.5, -4.5];
    let created = worlds
        .create_world(proto::CreateWorldRequest {
            source: Some(proto::create_world_request::Source::World(
                pathlab::api::grpc::world_out(&room),
            )),
            ..Default::default()
        })
        .await
        .unwrap()
        .into_inner();
    assert_eq!(created.id, "room");
    let fetched = worlds
        .get_world(proto::GetWorldRequest { id: "room".into() })
        .await
        .unwrap()
        .into_inner();
    assert_eq!(fetched.world, created.world);
    // Circles travel in their own lists (a world read back holds its boxes first).
    let mut round = room.clone();
    round.name = "round".into();
    round.obstacles.push(
        pathlab_core::geometry::Circle {
            center: [0.5, -2.5],
            radius: 0.3,
        }
        .into(),
    );
    round.walls.push(
        pathlab_core::geometry::Circle {
            center: [4.9, 4.9],
            radius: 0.05,
        }
        .into(),
    );
    let message = pathlab::api::grpc::world_out(&round);
    assert_eq!(
        (message.circle_obstacles.len(), message.circle_walls.len()),
        (1, 1)
    );
    let created = worlds
        .create_world(proto::CreateWorldRequest {
            source: Some(proto::create_world_request::Source::World(message.clone())),
            ..Default::default()
        })
        .await
        .unwrap()
        .into_inner();
    assert_eq!(created.world.unwrap(), message);
    let served: pathlab_core::world::World = reqwest::get(server.url("/v1/worlds/round"))
        .await
        .unwrap()
        .json::<serde_json::Value>()
        .await
        .map(|v| serde_json::from_value(v["world"].clone()).unwrap())
        .unwrap();
    assert_eq!(served, round);
    // BARN's preset over gRPC: cylinders become obstacles, a name is required.
    let barn_sdf = "<sdf version='1.6'><world name='default'>\
        <model name='unit_cylinder_0'><static>1</static><pose>-1.5 7 0 0 0 0</pose>\
        <link name='link'><collision name='c'><geometry><cylinder><radius>0.075</radius>\
        <length>1</length></cylinder></geometry></collision></link></model></world></sdf>";
    let barn = worlds
        .create_world(proto::CreateWorldRequest {
            source: Some(proto::create_world_request::Source::Sdf(barn_sdf.into())),
            name: "barn-tiny".into(),
            preset: "barn".into(),
            ..Default::default()
        })
        .await
        .unwrap()
        .into_inner()
        .world
        .unwrap();
    assert_eq!(barn.circle_obstacles.len(), 1);
    assert_eq!(barn.start.unwrap(), proto::Point { x: -2.25, y: 3.0 });
    for (name, preset, needle) in [
        ("", "barn", "name is required"),
        ("x", "moon", "preset \"moon\""),
    ] {
        let e = worlds
            .create_world(proto::CreateWorldRequest {
                source: Some(proto::create_world_request::Source::Sdf(barn_sdf.into())),
                name: name.into(),
                preset: preset.into(),
                ..Default::default()
            })
            .await
            .unwrap_err();
        assert_eq!(e.code(), Code::InvalidArgument);
        assert!(e.message().contains(needle), "{}", e.message());
    }
    let missing = worlds
        .get_world(proto::GetWorldRequest {
            id: "atlantis".into(),
        })
        .await
        .unwrap_err();
    assert_eq!(missing.code(), Code::NotFound);
    let bad_sdf = worlds
        .create_world(proto::CreateWorldRequest {
            source: Some(proto::create_world_request::Source::Sdf("<sdf>".into())),
            ..Default::default()
        })
        .await
        .unwrap_err();
    assert_eq!(bad_sdf.code(), Code::InvalidArgument);
    assert!(bad_sdf.message().contains("SDF"), "{}", bad_sdf.message());

    // Planning: the library's run and metrics.
    let run = planning
        .plan(proto::PlanRequest {
            world_ref: Some(proto::plan_request::WorldRef::WorldId("room".into())),
            planner: "astar".into(),
            seed: 4,
            run_index: 2,
            ..Default::default()
        })
        .await
        .unwrap()
        .into_inner();
    let oracle = pathlab_core::run::oracle_length(&room, &Params::default().planner);
    let mut expected =
        pathlab_core::run::execute(&room, "astar", 4, 2, &Params::default(), oracle).unwrap();
    expected.trajectory.clear();
    let mut got: RunRecord = pathlab::api::grpc::run_in(run.clone()).unwrap();
    got.wall_ms = 0.0;
    expected.wall_ms = 0.0;
    assert_eq!(got, expected);
    assert_eq!(run.outcome(), proto::Outcome::Reached);
    assert_eq!(
        run.stats.unwrap().decisions,
        expected.stats.planner.decisions
    );
    assert_eq!(
        run.path,
        expected.path.iter().map(|p| point(*p)).collect::<Vec<_>>()
    );
    assert_eq!(run.exact.unwrap().margin, expected.exact.unwrap().margin);
    let metrics = planning
        .evaluate(proto::EvaluateRequest {
            world_ref: Some(proto::evaluate_request::WorldRef::WorldId("room".into())),
            path: run.path.clone(),
        })
        .await
        .unwrap()
        .into_inner();
    let m = pathlab_core::metrics::evaluate(&room, &expected.path).unwrap();
    assert_eq!(metrics.paper.unwrap().safety, m.paper.safety);
    assert_eq!(metrics.exact.unwrap().clearance, m.exact.clearance);
    let short = planning
        .evaluate(proto::EvaluateRequest {
            world_ref: Some(proto::evaluate_request::WorldRef::WorldId("room".into())),
            path: vec![point([0.0, 0.0])],
        })
        .await
        .unwrap_err();
    assert_eq!(short.code(), Code::InvalidArgument);

    // Experiments: submit, watch to the end, read runs, fronts and t-tests.
    let submitted = experiments
        .submit(proto::SubmitRequest {
            worlds: vec!["room".into()],
            planners: vec!["astar".into(), "fringe".into()],
            runs: 3,
            seed: 5,
            params: None,
            priority: 0,
            seeds: vec![5, 6],
            robot: 0,
            external: vec![],
        })
        .await
        .unwrap()
        .into_inner();
    assert_eq!(submitted.progress.unwrap().planned, 12);
    let mut watch = experiments
        .watch(proto::GetExperimentRequest {
            id: submitted.id.clone(),
        })
        .await
        .unwrap()
        .into_inner();
    let mut seen = Vec::new();
    while let Some(update) = watch.next().await {
        seen.push(update.unwrap());
    }
    let last = seen.last().unwrap();
    assert_eq!(last.status(), proto::ExperimentStatus::Done);
    assert_eq!(last.progress.unwrap().done, 12);
    let done: Vec<u64> = seen.iter().map(|e| e.progress.unwrap().done).collect();
    assert!(done.windows(2).all(|w| w[0] < w[1]), "{done:?}");
    assert!(seen.iter().all(|e| e.id == submitted.id));

    let mut runs = Vec::new();
    let mut cursor = String::new();
    loop {
        let page = experiments
            .list_runs(proto::ListRunsRequest {
                id: submitted.id.clone(),
                limit: 4,
                cursor: cursor.clone(),
                ..Default::default()
            })
            .await
            .unwrap()
            .into_inner();
        runs.extend(page.runs);
        if page.next.is_empty() {
            break;
        }
        cursor = page.next;
    }
    assert_eq!(runs.len(), 12);
    let records: Vec<RunRecord> = runs
        .iter()
        .map(|r| pathlab::api::grpc::run_in(r.clone()).unwrap())
        .collect();
    let fronts = experiments
        .get_pareto_front(proto::ParetoRequest {
            id: submitted.id.clone(),
            metrics: proto::MetricSet::Exact.into(),
        })
        .await
        .unwrap()
        .into_inner();
    assert_eq!(fronts.metrics(), proto::MetricSet::Exact);
    let library = pareto_fronts(&records, MetricSet::Exact);
    assert_eq!(fronts.fronts.len(), library.len());
    for (g, l) in fronts.fronts.iter().zip(&library) {
        assert_eq!(
            (g.world.as_str(), g.planner.as_str()),
            (l.world.as_str(), l.planner.as_str())
        );
        assert_eq!(g.front, l.front);
        assert_eq!(g.best, l.best);
        assert_eq!(g.solution, l.solution.unwrap().to_vec());
        assert_eq!(g.path.len(), l.path.as_ref().unwrap().len());
    }
    let t = experiments
        .get_t_tests(proto::TTestsRequest {
            id: submitted.id.clone(),
            metrics: proto::MetricSet::Paper.into(),
            reference: "astar".into(),
        })
        .await
        .unwrap()
        .into_inner();
    let library = ttests(&records, MetricSet::Paper, "astar", 0.05);
    assert_eq!(t.rows.len(), library.rows.len());
    for (g, l) in t.rows.iter().zip(&library.rows) {
        assert_eq!(
            g.metric().as_str_name(),
            format!("METRIC_{}", l.metric.name().to_uppercase())
        );
        assert_eq!(g.opponent, l.opponent);
        assert_eq!(g.reference_mean, l.reference_mean);
        assert_eq!(g.welch.as_ref().unwrap().t, l.welch.t);
        assert_eq!(g.paired.as_ref().unwrap().p, l.paired.p);
    }
    assert_eq!(t.summary.unwrap().text, library.summary.text);
    let s = experiments
        .get_stats(proto::TTestsRequest {
            id: submitted.id.clone(),
            metrics: proto::MetricSet::Exact.into(),
            reference: "astar".into(),
        })
        .await
        .unwrap()
        .into_inner();
    let library = pathlab_core::comparison::stats(&records, MetricSet::Exact, "astar");
    assert_eq!(s.rows.len(), library.rows.len());
    for (g, l) in s.rows.iter().zip(&library.rows) {
        assert_eq!(
            (g.metric().as_str_name(), g.opponent.as_str()),
            (
                format!("METRIC_{}", l.metric.name().to_uppercase()).as_str(),
                l.opponent.as_str()
            )
        );
        assert_eq!(g.mann_whitney.map(|m| m.p), l.mann_whitney.map(|m| m.p));
        assert_eq!(g.a12, l.a12);
        assert_eq!(g.p_holm_mann_whitney, l.p_holm.mann_whitney);
        assert_eq!(g.mean_diff_ci95.map(|i| [i.low, i.high]), l.mean_diff_ci95);
        assert_eq!(g.verdict, l.verdict);
    }
    assert_eq!(s.success.len(), library.success.len());
    assert_eq!(s.success[0].fisher_p, library.success[0].fisher_p);
    // Two seeds: how stable each verdict is, as the library tallies it.
    assert_eq!(s.stability.len(), library.stability.len());
    assert_eq!(s.stability.len(), library.rows.len());
    for (g, l) in s.stability.iter().zip(&library.stability) {
        assert_eq!(
            (g.pooled.as_str(), g.pooled_fraction),
            (l.pooled.as_str(), l.pooled_fraction)
        );
        let shares: Vec<(&str, &[u64])> = g
            .verdicts
            .iter()
            .map(|v| (v.verdict.as_str(), &v.seeds[..]))
            .collect();
        let expected: Vec<(&str, &[u64])> = l
            .verdicts
            .iter()
            .map(|v| (v.verdict.as_str(), &v.seeds[..]))
            .collect();
        assert_eq!(shares, expected);
    }

    // Errors map to the right codes.
    let unknown = experiments
        .get(proto::GetExperimentRequest { id: "nope".into() })
        .await
        .unwrap_err();
    assert_eq!(unknown.code(), Code::NotFound);
    let bad = experiments
        .submit(proto::SubmitRequest {
            worlds: vec!["room".into()],
            planners: vec!["rrt".into()],
            runs: 1,
            seed: 1,
            ..Default::default()
        })
        .await
        .unwrap_err();
    assert_eq!(bad.code(), Code::InvalidArgument);
    assert!(bad.message().contains("rrt"));
    let bad_params = experiments
        .submit(proto::SubmitRequest {
            worlds: vec!["room".into()],
            planners: vec!["astar".into()],
            runs: 1,
            seed: 1,
            params: Some(proto::Params {
                sim: Some(proto::SimParams {
                    dt: Some(-1.0),
                    ..Default::default()
                }),
                planner: None,
            }),
            ..Default::default()
        })
        .await
        .unwrap_err();
    assert_eq!(bad_params.code(), Code::InvalidArgument);
    let bad_seeds = experiments
        .submit(proto::SubmitRequest {
            worlds: vec!["room".into()],
            planners: vec!["astar".into()],
            runs: 1,
            seeds: vec![3, 4, 3],
            ..Default::default()
        })
        .await
        .unwrap_err();
    assert_eq!(bad_seeds.code(), Code::InvalidArgument);
    assert!(
        bad_seeds.message().contains("seeds[2] 3 is listed twice"),
        "{}",
        bad_seeds.message()
    );
    assert!(
        bad_params.message().contains("sim.dt must be a number > 0"),
        "{}",
        bad_params.message()
    );
    // The robot: an unknown one is refused; the Jackal's figures are stored,
    // with the parameters laid over them.
    let bad_robot = experiments
        .submit(proto::SubmitRequest {
            worlds: vec!["room".into()],
            planners: vec!["astar".into()],
            runs: 1,
            robot: 7,
            ..Default::default()
        })
        .await
        .unwrap_err();
    assert_eq!(bad_robot.code(), Code::InvalidArgument);
    assert!(
        bad_robot.message().contains("robot 7 is not a Robot"),
        "{}",
        bad_robot.message()
    );
    let jackal = experiments
        .submit(proto::SubmitRequest {
            worlds: vec!["room".into()],
            planners: vec!["astar".into()],
            runs: 1,
            robot: proto::Robot::Jackal.into(),
            params: Some(proto::Params {
                sim: Some(proto::SimParams {
                    max_speed: Some(0.4),
                    ..Default::default()
                }),
                planner: None,
            }),
            ..Default::default()
        })
        .await
        .unwrap()
        .into_inner();
    let spec = jackal.spec.unwrap();
    assert_eq!(spec.robot(), proto::Robot::Jackal);
    let expect = pathlab_core::profile::RobotProfile::Jackal
        .params_with(&serde_json::json!({"sim": {"max_speed": 0.4}}))
        .unwrap();
    // Every parameter comes back set, each the stored spec's.
    let params = spec.params.unwrap();
    let stored: Params = serde_json::from_value(serde_json::json!({
        "sim": serde_json::to_value(params.sim.unwrap()).unwrap(),
        "planner": serde_json::to_value(params.planner.unwrap()).unwrap(),
    }))
    .unwrap();
    assert_eq!(stored, expect);
    let too_many = experiments
        .submit(proto::SubmitRequest {
            worlds: vec!["room".into()],
            planners: vec!["astar".into()],
            runs: 20_000,
            seed: 1,
            ..Default::default()
        })
        .await
        .unwrap_err();
    assert_eq!(too_many.code(), Code::InvalidArgument);
    assert!(too_many.message().contains("10000"));
    let finished = experiments
        .cancel(proto::GetExperimentRequest {
            id: submitted.id.clone(),
        })
        .await
        .unwrap_err();
    assert_eq!(finished.code(), Code::FailedPrecondition);
    // No token: refused on mutating calls, reads still work.
    let mut anonymous = PlanningClient::new(ch.clone());
    let refused = anonymous
        .plan(proto::PlanRequest {
            world_ref: Some(proto::plan_request::WorldRef::WorldId("easy".into())),
            ..Default::default()
        })
        .await
        .unwrap_err();
    assert_eq!(refused.code(), Code::Unauthenticated);
    let mut reader = ExperimentsClient::new(ch.clone());
    assert_eq!(
        reader
            .list(proto::ListExperimentsRequest::default())
            .await
            .unwrap()
            .into_inner()
            .experiments
            .len(),
        2,
        "the first experiment and the Jackal's; the refused ones left nothing"
    );
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn queue_full_is_resource_exhausted() {
    let server = Server::start("sqlite::memory:", &["--max-queued-runs", "3"]);
    let mut experiments = ExperimentsClient::new(channel(&server).await);
    let full = experiments
        .submit(proto::SubmitRequest {
            worlds: vec!["easy".into()],
            planners: vec!["astar".into()],
            runs: 4,
            seed: 1,
            ..Default::default()
        })
        .await
        .unwrap_err();
    assert_eq!(full.code(), Code::ResourceExhausted);
    assert!(full.message().contains("limit of 3"), "{}", full.message());
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn health_and_both_reflection_versions_describe_every_service() {
    use tonic_health::pb::health_check_response::ServingStatus;
    use tonic_health::pb::health_client::HealthClient;
    use tonic_health::pb::HealthCheckRequest;
    let server = Server::start("sqlite::memory:", &[]);
    let ch = channel(&server).await;
    let mut health = HealthClient::new(ch.clone());
    for service in [
        "",
        "pathlab.v1.Worlds",
        "pathlab.v1.Experiments",
        "pathlab.v1.Maps",
        "pathlab.v1.Paths",
        "pathlab.v1.Planning",
        "pathlab.v1.Maps",
        "pathlab.v1.Paths",
        "pathlab.v1.Drive",
        "pathlab.v1.Simulate",
    ] {
        let r = health
            .check(HealthCheckRequest {
                service: service.into(),
            })
            .await
            .unwrap()
            .into_inner();
        assert_eq!(r.status, ServingStatus::Serving as i32, "{service:?}");
    }
    let unknown = health
        .check(HealthCheckRequest {
            service: "pathlab.v1.Teleport".into(),
        })
        .await
        .unwrap_err();
    assert_eq!(unknown.code(), Code::NotFound);
    assert!(
        unknown.message().contains("pathlab.v1.Teleport"),
        "{unknown:?}"
    );
    // Watch: the status now, at once.
    let mut watch = health
        .watch(HealthCheckRequest {
            service: "pathlab.v1.Planning".into(),
        })
        .await
        .unwrap()
        .into_inner();
    let first = watch.next().await.unwrap().unwrap();
    assert_eq!(first.status, ServingStatus::Serving as i32);
    drop(watch);

    let expected = [
        "grpc.health.v1.Health",
        "grpc.reflection.v1.ServerReflection",
        "grpc.reflection.v1alpha.ServerReflection",
        "pathlab.v1.Drive",
        "pathlab.v1.Experiments",
        "pathlab.v1.Maps",
        "pathlab.v1.Paths",
        "pathlab.v1.Planning",
        "pathlab.v1.Simulate",
        "pathlab.v1.Worlds",
    ];
    macro_rules! check_reflection {
        ($pb:path) => {{
            use pb::server_reflection_request::MessageRequest;
            use pb::server_reflection_response::MessageResponse;
            use $pb as pb;
            let mut client = pb::server_reflection_client::ServerReflectionClient::new(ch.clone());
            let ask = |m: MessageRequest| pb::ServerReflectionRequest {
                host: String::new(),
                message_request: Some(m),
            };
            let requests = vec![
                ask(MessageRequest::ListServices(String::new())),
                ask(MessageRequest::FileContainingSymbol(
                    "pathlab.v1.Planning".into(),
                )),
                ask(MessageRequest::FileContainingSymbol(
                    "grpc.health.v1.Health".into(),
                )),
            ];
            let mut responses = client
                .server_reflection_info(tokio_stream::iter(requests))
                .await
                .unwrap()
                .into_inner();
            let mut answers = Vec::new();
            while let Some(r) = responses.next().await {
                answers.push(r.unwrap().message_response.unwrap());
            }
            assert_eq!(answers.len(), 3);
            let MessageResponse::ListServicesResponse(list) = &answers[0] else {
                panic!("{:?}", answers[0]);
            };
            let mut names: Vec<&str> = list.service.iter().map(|s| s.name.as_str()).collect();
            names.sort();
            assert_eq!(names, expected);
            for (answer, file, service) in [
                (&answers[1], "pathlab/v1/pathlab.proto", "Planning"),
                (&answers[2], "health.proto", "Health"),
            ] {
                let MessageResponse::FileDescriptorResponse(files) = answer else {
                    panic!("{answer:?}");
                };
                let protos: Vec<prost_types::FileDescriptorProto> = files
                    .file_descriptor_proto
                    .iter()
                    .map(|b| prost_types::FileDescriptorProto::decode(b.as_slice()).unwrap())
                    .collect();
                let f = protos
                    .iter()
                    .find(|p| p.service.iter().any(|s| s.name() == service))
                    .unwrap_or_else(|| panic!("{service} not described"));
                assert!(f.name().ends_with(file), "{}", f.name());
            }
        }};
    }
    check_reflection!(tonic_reflection::pb::v1);
    check_reflection!(tonic_reflection::pb::v1alpha);
}

/// With a token set, every method the server's reflection lists is called once
/// without it, over the socket, with an empty message: exactly the methods that
/// change something (all but `READ_ONLY_METHODS`) answer UNAUTHENTICATED, one
/// layer deciding for every service, streams included.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn every_mutating_rpc_and_only_those_need_the_token() {
    use pb::server_reflection_request::MessageRequest;
    use pb::server_reflection_response::MessageResponse;
    use tonic_reflection::pb::v1 as pb;
    let server = Server::start("sqlite::memory:", &["--token", "t0k", "--workers", "0"]);
    let ch = channel(&server).await;
    let mut reflection = pb::server_reflection_client::ServerReflectionClient::new(ch.clone());
    let ask = |m: MessageRequest| pb::ServerReflectionRequest {
        host: String::new(),
        message_request: Some(m),
    };
    let mut answers = reflection
        .server_reflection_info(tokio_stream::iter(vec![
            ask(MessageRequest::ListServices(String::new())),
            ask(MessageRequest::FileContainingSymbol(
                "pathlab.v1.Worlds".into(),
            )),
        ]))
        .await
        .unwrap()
        .into_inner();
    let Some(Ok(pb::ServerReflectionResponse {
        message_response: Some(MessageResponse::ListServicesResponse(list)),
        ..
    })) = answers.next().await
    else {
        panic!("no service list");
    };
    let Some(Ok(pb::ServerReflectionResponse {
        message_response: Some(MessageResponse::FileDescriptorResponse(files)),
        ..
    })) = answers.next().await
    else {
        panic!("no descriptor");
    };
    let file = files
        .file_descriptor_proto
        .iter()
        .map(|b| prost_types::FileDescriptorProto::decode(b.as_slice()).unwrap())
        .find(|f| f.package() == "pathlab.v1")
        .unwrap();
    let listed: Vec<&str> = list.service.iter().map(|s| s.name.as_str()).collect();
    let mut called = 0;
    for service in &file.service {
        let full = format!("pathlab.v1.{}", service.name());
        assert!(listed.contains(&full.as_str()), "{full} is not listed");
        for method in &service.method {
            let path = format!("/{full}/{}", method.name());
            let mut grpc = tonic::client::Grpc::new(ch.clone());
            grpc.ready().await.unwrap();
            let codec = tonic_prost::ProstCodec::<(), ()>::default();
            let route = tonic::codegen::http::uri::PathAndQuery::try_from(path.as_str()).unwrap();
            // An empty message of any type is a valid (all-default) one.
            let code = match (method.client_streaming(), method.server_streaming()) {
                (false, false) => grpc
                    .unary(Request::new(()), route, codec)
                    .await
                    .err()
                    .map(|s| s.code()),
                (false, true) => {
                    match grpc.server_streaming(Request::new(()), route, codec).await {
                        Err(s) => Some(s.code()),
                        Ok(mut stream) => stream.get_mut().message().await.err().map(|s| s.code()),
                    }
                }
                (true, _) => match grpc
                    .streaming(Request::new(tokio_stream::iter(vec![()])), route, codec)
                    .await
                {
                    Err(s) => Some(s.code()),
                    Ok(mut stream) => stream.get_mut().message().await.err().map(|s| s.code()),
                },
            };
            let guarded = !pathlab::api::grpc::READ_ONLY_METHODS.contains(&path.as_str());
            assert_eq!(
                code == Some(Code::Unauthenticated),
                guarded,
                "{path}: {code:?} without a token"
            );
            called += 1;
        }
    }
    // Every read-only method exists, so the list cannot name a method that was
    // renamed away.
    for m in pathlab::api::grpc::READ_ONLY_METHODS {
        let (service, method) = m[1..].split_once('/').unwrap();
        assert!(
            file.service
                .iter()
                .any(|s| format!("pathlab.v1.{}", s.name()) == service
                    && s.method.iter().any(|x| x.name() == method)),
            "{m} is not a method"
        );
    }
    assert!(called >= 20, "{called} methods");
}

#[test]
fn python_grpcio_works_from_reflection_alone() {
    use std::process::Command;
    let script = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/clients/reflection_client.py"
    );
    let has_grpcio = Command::new("python3")
        .args(["-c", "import grpc, grpc_reflection.v1alpha"])
        .output()
        .is_ok_and(|o| o.status.success());
    if !has_grpcio {
        eprintln!(
            "SKIPPED: python3 with grpcio and grpcio-reflection is absent (.ci/run installs them)"
        );
        return;
    }
    let server = Server::start("sqlite::memory:", &[]);
    let out = common::output_of(
        Command::new("python3")
            .arg(script)
            .arg(server.grpc.trim_start_matches("http://")),
    );
    let v: serde_json::Value = serde_json::from_slice(&out).unwrap();
    assert_eq!(
        v["services"],
        serde_json::json!([
            "grpc.health.v1.Health",
            "grpc.reflection.v1.ServerReflection",
            "grpc.reflection.v1alpha.ServerReflection",
            "pathlab.v1.Drive",
            "pathlab.v1.Experiments",
            "pathlab.v1.Maps",
            "pathlab.v1.Paths",
            "pathlab.v1.Planning",
            "pathlab.v1.Simulate",
            "pathlab.v1.Worlds"
        ])
    );
    assert_eq!(v["health"]["status"], "SERVING");
    let easy = pathlab_core::world::builtin("easy").unwrap();
    let oracle = pathlab_core::run::oracle_length(&easy, &Params::default().planner);
    let expected =
        pathlab_core::run::execute(&easy, "astar", 3, 0, &Params::default(), oracle).unwrap();
    assert_eq!(v["plan"]["outcome"], "OUTCOME_REACHED");
    let path: Vec<[f64; 2]> = v["plan"]["path"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| [p["x"].as_f64().unwrap(), p["y"].as_f64().unwrap()])
        .collect();
    assert_eq!(path, expected.path);
    // The map it stored and the path it asked for, as the library plans them.
    assert_eq!(v["create_map"]["created"], true);
    let room = common::py_room();
    let inflated =
        pathlab_core::paths::Inflated::new(&room, 0.1, 65, pathlab_core::paths::Unknown::Free)
            .unwrap();
    let want = pathlab_core::paths::plan(
        &inflated,
        [-0.75, -0.35],
        [0.75, -0.35],
        pathlab_core::search::Algorithm::Jps,
    )
    .unwrap();
    let got: Vec<[f64; 2]> = v["path"]["path"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| [p["x"].as_f64().unwrap(), p["y"].as_f64().unwrap()])
        .collect();
    assert_eq!(got, want.path);
    assert_eq!(v["path"]["length"].as_f64().unwrap(), want.length);
    // JSON carries uint64 as text.
    assert_eq!(v["path"]["expanded"], want.expanded.to_string());
    // The experiment it submitted with typed parameters: stored over the
    // Jackal's figures, every parameter set in the spec it reads back, and runs
    // that are the library's.
    let e = &v["experiment"];
    assert_eq!(e["status"], "EXPERIMENT_STATUS_DONE", "{e}");
    assert_eq!(e["spec"]["robot"], "ROBOT_JACKAL");
    let params = pathlab_core::profile::RobotProfile::Jackal
        .params_with(&serde_json::json!({"sim": {"max_speed": 0.4}, "planner": {"population": 12}}))
        .unwrap();
    let sim = &e["spec"]["params"]["sim"];
    assert_eq!(sim["max_speed"], 0.4);
    assert_eq!(sim["footprint"].as_f64(), Some(params.sim.footprint));
    assert_eq!(e["spec"]["params"]["planner"]["population"], 12);
    let runs = v["runs"]["runs"].as_array().unwrap();
    assert_eq!(runs.len(), 2);
    for (i, r) in runs.iter().enumerate() {
        let oracle = pathlab_core::run::oracle_length(&easy, &params.planner);
        let want =
            pathlab_core::run::execute(&easy, "astar", 3, i as u32, &params, oracle).unwrap();
        assert_eq!(
            r["outcome"],
            format!("OUTCOME_{}", want.outcome.name().to_uppercase())
        );
        let path: Vec<[f64; 2]> = r["path"]
            .as_array()
            .unwrap()
            .iter()
            .map(|p| [p["x"].as_f64().unwrap(), p["y"].as_f64().unwrap()])
            .collect();
        assert_eq!(path, want.path);
        assert_eq!(r["stats"]["decisions"], want.stats.planner.decisions);
        assert_eq!(r["sim_time_s"].as_f64(), Some(want.sim_time_s));
    }
}

/// BARN over gRPC: world_3 with its reference path as a World message (the path
/// travels in `reference_path`), an experiment with the Jackal by BARN's rules, and
/// `GetBarn` equal to the library's `barn::benchmark`; without BARN's rules,
/// INVALID_ARGUMENT. Reads `../shared/data/barn/`.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn barn_report_over_grpc_equals_the_library() {
    let Some(world) = common::barn_world("barn", 3) else {
        return;
    };
    let server = Server::start("sqlite::memory:", &["--workers", "2"]);
    let ch = channel(&server).await;
    let created = WorldsClient::new(ch.clone())
        .create_world(proto::CreateWorldRequest {
            source: Some(proto::create_world_request::Source::World(
                pathlab::api::grpc::world_out(&world),
            )),
            ..Default::default()
        })
        .await
        .unwrap()
        .into_inner();
    assert_eq!(
        created.world.unwrap().reference_path.len(),
        world.reference_path.len()
    );
    let mut experiments = ExperimentsClient::new(ch);
    let submit = |sim: proto::SimParams| proto::SubmitRequest {
        worlds: vec!["world_3".into()],
        planners: vec!["astar".into(), "psofs".into()],
        runs: 2,
        seed: 1,
        robot: proto::Robot::Jackal.into(),
        params: Some(proto::Params {
            sim: Some(sim),
            planner: None,
        }),
        ..Default::default()
    };
    let id = experiments
        .submit(submit(proto::SimParams {
            goal_tolerance: Some(1.0),
            time_limit: Some(100.0),
            ..Default::default()
        }))
        .await
        .unwrap()
        .into_inner()
        .id;
    let mut watch = experiments
        .watch(proto::GetExperimentRequest { id: id.clone() })
        .await
        .unwrap()
        .into_inner();
    while let Some(e) = watch.next().await {
        if e.unwrap().status() == proto::ExperimentStatus::Done {
            break;
        }
    }
    let served = experiments
        .get_barn(proto::GetExperimentRequest { id })
        .await
        .unwrap()
        .into_inner();
    let planners = vec!["astar".to_string(), "psofs".to_string()];
    let library = pathlab_core::barn::benchmark(
        &[pathlab_core::barn::BarnWorld::new(world).unwrap()],
        &planners,
        2,
        1,
        pathlab_core::profile::RobotProfile::Jackal.params(),
        1,
    )
    .unwrap();
    assert_eq!(served.runs.len(), 4);
    for (s, l) in served.runs.iter().zip(&library.runs) {
        assert_eq!(
            (&s.world, &s.planner, s.run_index, s.outcome().as_str_name()),
            (
                &l.world,
                &l.planner,
                l.run_index,
                format!("OUTCOME_{}", l.outcome.name().to_uppercase()).as_str()
            )
        );
        assert_eq!((s.time_s, s.score, s.length), (l.time_s, l.score, l.length));
    }
    for (s, l) in served.summary.iter().zip(&library.summary) {
        assert_eq!(
            (&s.planner, s.runs, s.success, s.mean_time_s, s.mean_score),
            (
                &l.planner,
                l.runs as u64,
                l.success,
                l.mean_time_s,
                l.mean_score
            )
        );
    }
    assert_eq!(served.worlds.len(), library.worlds.len());
    assert_eq!(served.failures.len(), library.failures.len());
    let loose = experiments
        .submit(submit(proto::SimParams::default()))
        .await
        .unwrap()
        .into_inner()
        .id;
    let refused = experiments
        .get_barn(proto::GetExperimentRequest { id: loose })
        .await
        .unwrap_err();
    assert_eq!(refused.code(), Code::InvalidArgument);
    assert!(
        refused.message().contains("params.sim.goal_tolerance"),
        "{}",
        refused.message()
    );
}
