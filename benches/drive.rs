//! The control stream's round trip (`pathlab.v1.Drive/Session`, issue 32):
//! the observations of whole runs, recorded from pathlab's simulator, replayed
//! one at a time through a session in process (the robot side's own compute)
//! and through the gRPC stream on loopback (the same compute, plus protobuf,
//! HTTP/2 and the blocking pool), each observation timed; medians and p99s
//! side by side, and the transport's share as their difference. Then whole
//! runs through the simulation stream (`pathlab.v1.Simulate`, issue 46), the
//! planner on the client's side, beside the same runs inside pathlab.
//!
//! Run with `cargo bench --bench drive`; docs/service-benchmarks.md records the figures.

use pathlab::api::grpc::proto;
use pathlab::api::{grpc, Limits, Service};
use pathlab::signals::{Shutdown, Signals};
use pathlab::store::Store;
use pathlab_core::drive::{Answer, LaserScan, Observation, Session};
use pathlab_core::planners::PlannerStats;
use pathlab_core::run::{execute_with, Params, Pilot, RunError};
use pathlab_core::sim::robot::Robot;
use pathlab_core::world::{builtin, World};
use std::time::{Duration, Instant};

// The binary's allocator (see src/main.rs).
#[global_allocator]
static ALLOCATOR: mimalloc::MiMalloc = mimalloc::MiMalloc;

/// A session that keeps every observation it is handed, as LaserScans.
struct Recorder {
    session: Session,
    seen: Vec<(Observation, Vec<LaserScan>)>,
}

impl Pilot for Recorder {
    fn step(
        &mut self,
        obs: &Observation,
        taken_at: &[Robot],
        truth: [f64; 2],
    ) -> Result<Answer, RunError> {
        let sim = self.session.sim().clone();
        let lasers = obs
            .scans
            .iter()
            .zip(taken_at)
            .map(|(s, at)| LaserScan::of(s, &sim, at))
            .collect();
        self.seen.push((obs.clone(), lasers));
        Pilot::step(&mut self.session, obs, taken_at, truth)
    }

    fn steers(&self) -> bool {
        self.session.steers()
    }

    fn stats(&self) -> PlannerStats {
        self.session.stats()
    }
}

fn record(world: &World, planner: &str, params: &Params) -> Vec<(Observation, Vec<LaserScan>)> {
    let session = Session::new(world, planner, planner, 1, 0, params).unwrap();
    let mut r = Recorder {
        session,
        seen: Vec::new(),
    };
    execute_with(world, planner, 1, 0, params, None, &mut r).unwrap();
    r.seen
}

/// The observation after `answered` answers were read.
fn message(obs: &Observation, lasers: &[LaserScan], answered: u64) -> proto::DriveRequest {
    let o = grpc::observation_out(obs.t, &obs.robot, lasers);
    proto::DriveRequest {
        message: Some(proto::drive_request::Message::Observation(o)),
        answered,
    }
}

fn quantile(times: &mut [Duration], q: f64) -> Duration {
    times.sort();
    times[((q * times.len() as f64).ceil() as usize).clamp(1, times.len()) - 1]
}

fn main() {
    // `cargo bench` passes --bench; a filter argument is not supported.
    let rt = tokio::runtime::Builder::new_multi_thread()
        .worker_threads(2)
        .enable_all()
        .build()
        .unwrap();
    let store = rt.block_on(Store::open("sqlite::memory:")).unwrap();
    // Kept: with its sender gone, shutdown counts as started.
    let (_shutdown, signal) = Shutdown::channel();
    let signals = Signals::new(signal);
    let service = Service::new(store, signals, Limits::default(), None);
    let addr = rt.block_on(async {
        let g = tokio::net::TcpListener::bind("127.0.0.1:0").await.unwrap();
        let addr = g.local_addr().unwrap();
        tokio::spawn(
            tonic::transport::Server::builder()
                .add_routes(grpc::routes(service.clone()))
                .serve_with_incoming(
                    tonic::transport::server::TcpIncoming::from(g).with_nodelay(Some(true)),
                ),
        );
        addr
    });
    let mut client = rt.block_on(async {
        proto::drive_client::DriveClient::connect(format!("http://{addr}"))
            .await
            .unwrap()
    });
    let jackal = {
        let mut p = pathlab_core::profile::RobotProfile::Jackal.params();
        p.sim.goal_tolerance = 0.3;
        p
    };
    let cases = [
        ("easy", "astar", "burger", Params::default()),
        ("easy", "dwa", "burger", Params::default()),
        ("medium", "psofs-fast", "jackal", jackal),
    ];
    println!("| run | observations | library p50 | library p99 | gRPC p50 | gRPC p99 | transport p50 | transport p99 |");
    println!("|---|---|---|---|---|---|---|---|");
    for (world_name, planner, robot, params) in cases {
        let world = builtin(world_name).unwrap();
        let seen = record(&world, planner, &params);
        let (mut library, mut remote, mut transport) = (Vec::new(), Vec::new(), Vec::new());
        for _ in 0..3 {
            let mut session = Session::new(&world, planner, planner, 1, 0, &params).unwrap();
            let (tx, rx) = tokio::sync::mpsc::channel(1);
            let point = |p: [f64; 2]| proto::Point { x: p[0], y: p[1] };
            let open = proto::DriveOpen {
                robot: if robot == "jackal" {
                    proto::Robot::Jackal as i32
                } else {
                    proto::Robot::Burger as i32
                },
                planner: planner.into(),
                goal: Some(point(world.goal)),
                goal_tolerance: Some(params.sim.goal_tolerance),
                bounds: Some(proto::Bounds {
                    min: Some(point(world.bounds.min)),
                    max: Some(point(world.bounds.max)),
                }),
                seed: 1,
                run_world: world.name.clone(),
                ..Default::default()
            };
            rt.block_on(tx.send(proto::DriveRequest {
                message: Some(proto::drive_request::Message::Open(open)),
                answered: 0,
            }))
            .unwrap();
            let mut answers = rt
                .block_on(client.session(tokio_stream::wrappers::ReceiverStream::new(rx)))
                .unwrap()
                .into_inner();
            rt.block_on(answers.message()).unwrap().unwrap();
            for (i, (obs, lasers)) in seen.iter().enumerate() {
                let m = message(obs, lasers, i as u64 + 1);
                let started = Instant::now();
                let scans = lasers
                    .iter()
                    .map(|l| session.scan_of(l, &obs.robot, "s").unwrap())
                    .collect();
                let local = Observation {
                    scans,
                    ..obs.clone()
                };
                std::hint::black_box(session.step(&local).unwrap());
                let lib = started.elapsed();
                let started = Instant::now();
                let answer = rt.block_on(async {
                    let sent = tx.send(m).await;
                    (sent.is_ok(), answers.message().await)
                });
                if !matches!(answer, (true, Ok(Some(_)))) {
                    panic!("observation {i} of {}: {answer:?}", seen.len());
                }
                let net = started.elapsed();
                library.push(lib);
                remote.push(net);
                transport.push(net.saturating_sub(lib));
            }
        }
        let ms = |d: Duration| format!("{:.3} ms", d.as_secs_f64() * 1e3);
        println!(
            "| {world_name} {planner} ({robot}) | {} | {} | {} | {} | {} | {} | {} |",
            seen.len(),
            ms(quantile(&mut library, 0.5)),
            ms(quantile(&mut library, 0.99)),
            ms(quantile(&mut remote, 0.5)),
            ms(quantile(&mut remote, 0.99)),
            ms(quantile(&mut transport, 0.5)),
            ms(quantile(&mut transport, 0.99)),
        );
    }
    whole_runs(&rt, &service, addr);
}

/// BARN's calibration world_36 with its reference path, when `../shared/` is there.
fn barn_world_36() -> Option<World> {
    use pathlab_core::import::sdf::{import_sdf, Preset, SdfOptions};
    let dir =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../shared/data/barn-calibration");
    let text = std::fs::read_to_string(dir.join("worlds/world_36.world")).ok()?;
    let options = SdfOptions {
        name: Some("world_36".into()),
        preset: Some(Preset::Barn),
        ..Default::default()
    };
    let mut world = import_sdf(&text, &options).ok()?;
    let npy = std::fs::read(dir.join("path_files/path_36.npy")).ok()?;
    let cells = pathlab_core::barn::read_npy_pairs(&npy).ok()?;
    world.reference_path = pathlab_core::barn::reference_path(&cells, world.start, world.goal);
    Some(world)
}

/// Whole runs through the simulation stream (`pathlab.v1.Simulate`, issue
/// 46): the planner in this process, as a client's would be (pathlab's own,
/// through `Session`), the robot and the world in the service, one round trip
/// a control period; beside the same run inside pathlab (`execute`). Medians
/// of 5 and their ratio.
fn whole_runs(rt: &tokio::runtime::Runtime, service: &Service, addr: std::net::SocketAddr) {
    let mut client = rt.block_on(async {
        proto::simulate_client::SimulateClient::connect(format!("http://{addr}"))
            .await
            .unwrap()
    });
    let barn = pathlab_core::barn::rules(pathlab_core::profile::RobotProfile::Jackal.params());
    let mut cases = vec![
        (
            builtin("easy").unwrap(),
            "astar",
            proto::Robot::Burger,
            Params::default(),
        ),
        (
            builtin("easy").unwrap(),
            "dwa",
            proto::Robot::Burger,
            Params::default(),
        ),
    ];
    match barn_world_36() {
        Some(world) => {
            rt.block_on(service.create_world(world.clone())).unwrap();
            for planner in ["dwa", "psofs-fast"] {
                cases.push((world.clone(), planner, proto::Robot::Jackal, barn.clone()));
            }
        }
        None => eprintln!("SKIPPED: BARN's world_36 (../shared/data/barn-calibration) is absent"),
    }
    println!();
    println!("| run | steps | oracle p50 | in pathlab p50 | through Simulate p50 | ratio |");
    println!("|---|---|---|---|---|---|");
    for (world, planner, robot, params) in cases {
        let (mut inside, mut outside, mut oracles) = (Vec::new(), Vec::new(), Vec::new());
        let mut steps = 0;
        for _ in 0..5 {
            // As `pathlab run` makes a run (and an episode does): the world's
            // oracle length, then the run.
            let started = Instant::now();
            let oracle = pathlab_core::run::oracle_length(&world, &params.planner);
            oracles.push(started.elapsed());
            let direct =
                pathlab_core::run::execute(&world, planner, 1, 0, &params, oracle).unwrap();
            inside.push(started.elapsed());
            let started = Instant::now();
            let end = rt.block_on(episode(&mut client, &world, planner, robot, &params));
            outside.push(started.elapsed());
            let run = grpc::run_in(end.run.unwrap()).unwrap();
            assert_eq!(run.outcome, direct.outcome, "{planner} in {}", world.name);
            steps = run.stats.steps;
        }
        let (a, b) = (quantile(&mut inside, 0.5), quantile(&mut outside, 0.5));
        println!(
            "| {} {planner} ({robot:?}) | {steps} | {:.1} ms | {:.1} ms | {:.1} ms | {:.2}x |",
            world.name,
            quantile(&mut oracles, 0.5).as_secs_f64() * 1e3,
            a.as_secs_f64() * 1e3,
            b.as_secs_f64() * 1e3,
            b.as_secs_f64() / a.as_secs_f64()
        );
    }
}

/// One episode of `planner` (run here) in `world`, to its end.
async fn episode(
    client: &mut proto::simulate_client::SimulateClient<tonic::transport::Channel>,
    world: &World,
    planner: &str,
    robot: proto::Robot,
    params: &Params,
) -> proto::SimulateEnd {
    let mut session = Session::new(world, planner, planner, 1, 0, params).unwrap();
    let open = proto::SimulateOpen {
        world_id: world.name.clone(),
        robot: robot as i32,
        params: Some(grpc::params_out(params)),
        seed: Some(1),
        run_index: 0,
        planner: planner.into(),
        experiment_id: String::new(),
        waypoints: !session.steers(),
    };
    let (tx, rx) = tokio::sync::mpsc::channel(2);
    tx.send(proto::SimulateRequest {
        message: Some(proto::simulate_request::Message::Open(open)),
        answered: 0,
    })
    .await
    .unwrap();
    let mut answers = client
        .episode(tokio_stream::wrappers::ReceiverStream::new(rx))
        .await
        .unwrap()
        .into_inner();
    let first = answers.message().await.unwrap().unwrap();
    let Some(proto::simulate_response::Answer::Opened(opened)) = first.answer else {
        panic!("not opened: {first:?}");
    };
    let (mut observation, mut read, mut last) = (opened.observation.unwrap(), 1, (0.0, 0.0));
    loop {
        let o = grpc::observation_in(observation).unwrap();
        let scans = o
            .scans
            .iter()
            .map(|l| session.scan_of(l, &o.robot, "s").unwrap())
            .collect();
        let answer = session
            .step(&Observation {
                t: o.t,
                robot: o.robot,
                scans,
            })
            .unwrap();
        let mut command = grpc::answer_out(&answer, &mut last);
        command.stats = Some(grpc::planner_stats_out(&session.stats()));
        tx.send(proto::SimulateRequest {
            message: Some(proto::simulate_request::Message::Command(command)),
            answered: read,
        })
        .await
        .unwrap();
        let r = answers.message().await.unwrap().unwrap();
        read = r.sequence;
        match r.answer {
            Some(proto::simulate_response::Answer::Observation(o)) => observation = o,
            Some(proto::simulate_response::Answer::End(end)) => return end,
            other => panic!("{other:?}"),
        }
    }
}
