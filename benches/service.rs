//! Service benchmarks, each beside the library call it wraps, in one run:
//!
//! * `evaluate`: a cheap call (both metric sets of a 6-point path on Easy) through
//!   the library, REST on loopback, and gRPC on loopback: the transport overhead.
//! * `plan`: one A* run on Easy through the library and through REST and gRPC.
//! * `queue`: claiming and storing one run record in a SQLite file (WAL): the
//!   per-run cost of durability.
//! * `experiment`: the paper's 180 runs through the worker pool and store, against
//!   `Experiment::run` on the same two cores.
//!
//! Run with `cargo bench --bench service`; docs/service-benchmarks.md records the medians.

use criterion::{criterion_group, criterion_main, Criterion};
use pathlab::api::grpc::proto;
use pathlab::api::{grpc, http, Limits, Service};
use pathlab::job::ExperimentSpec;
use pathlab::signals::{Shutdown, Signals};
use pathlab::store::Store;
use pathlab::worker::{WorkerConfig, WorkerPool};
use pathlab_core::experiment::Experiment;
use pathlab_core::run::{execute, oracle_length, Params};
use pathlab_core::world::builtin;
use serde_json::json;
use std::hint::black_box;
use std::time::Duration;

// The binary's allocator (see src/main.rs).
#[global_allocator]
static ALLOCATOR: mimalloc::MiMalloc = mimalloc::MiMalloc;

const PATH: [[f64; 2]; 6] = [
    [-4.5, -4.5],
    [-1.2, -3.3],
    [1.6, 4.0],
    [2.3, 4.4],
    [2.6, 4.5],
    [4.5, 4.5],
];

struct Running {
    rt: tokio::runtime::Runtime,
    service: Service,
    store: Store,
    signals: Signals,
    http: String,
    grpc: String,
}

fn start(db: &str) -> Running {
    let rt = tokio::runtime::Builder::new_multi_thread()
        .worker_threads(2)
        .enable_all()
        .build()
        .unwrap();
    let store = rt.block_on(Store::open(db)).unwrap();
    let signals = Signals::new(Shutdown::channel().1);
    let service = Service::new(store.clone(), signals.clone(), Limits::default(), None);
    let (http_addr, grpc_addr) = rt.block_on(async {
        let h = tokio::net::TcpListener::bind("127.0.0.1:0").await.unwrap();
        let g = tokio::net::TcpListener::bind("127.0.0.1:0").await.unwrap();
        let (ha, ga) = (h.local_addr().unwrap(), g.local_addr().unwrap());
        let router = http::router(service.clone());
        // As `pathlab serve` does (src/server.rs): TCP_NODELAY on both listeners.
        use axum::serve::ListenerExt as _;
        let h = h.tap_io(|tcp| {
            let _ = tcp.set_nodelay(true);
        });
        tokio::spawn(async move { axum::serve(h, router).await.unwrap() });
        tokio::spawn(
            tonic::transport::Server::builder()
                .add_routes(grpc::routes(service.clone()))
                .serve_with_incoming(
                    tonic::transport::server::TcpIncoming::from(g).with_nodelay(Some(true)),
                ),
        );
        (ha, ga)
    });
    Running {
        rt,
        service,
        store,
        signals,
        http: format!("http://{http_addr}"),
        grpc: format!("http://{grpc_addr}"),
    }
}

fn transports(c: &mut Criterion) {
    let s = start("sqlite::memory:");
    let easy = builtin("easy").unwrap();
    let client = reqwest::Client::new();
    let mut planning = s.rt.block_on(async {
        proto::planning_client::PlanningClient::connect(s.grpc.clone())
            .await
            .unwrap()
    });
    let grpc_path: Vec<proto::Point> = PATH
        .iter()
        .map(|p| proto::Point { x: p[0], y: p[1] })
        .collect();

    let mut g = c.benchmark_group("evaluate");
    g.bench_function("library", |b| {
        b.iter(|| black_box(pathlab_core::metrics::evaluate(&easy, &PATH).unwrap()))
    });
    let url = format!("{}/v1/evaluate", s.http);
    let body = json!({"world": "easy", "path": PATH});
    g.bench_function("rest", |b| {
        b.iter(|| {
            s.rt.block_on(async {
                let r = client.post(&url).json(&body).send().await.unwrap();
                assert!(r.status().is_success());
                black_box(r.bytes().await.unwrap())
            })
        })
    });
    g.bench_function("grpc", |b| {
        b.iter(|| {
            s.rt.block_on(async {
                black_box(
                    planning
                        .evaluate(proto::EvaluateRequest {
                            world_ref: Some(proto::evaluate_request::WorldRef::WorldId(
                                "easy".into(),
                            )),
                            path: grpc_path.clone(),
                        })
                        .await
                        .unwrap(),
                )
            })
        })
    });
    g.finish();

    let mut g = c.benchmark_group("plan");
    g.sample_size(30);
    let params = Params::default();
    g.bench_function("library", |b| {
        b.iter(|| {
            let oracle = oracle_length(&easy, &params.planner);
            black_box(execute(&easy, "astar", 1, 0, &params, oracle).unwrap())
        })
    });
    let url = format!("{}/v1/plan", s.http);
    let body = json!({"world": "easy", "planner": "astar", "trajectory": false});
    g.bench_function("rest", |b| {
        b.iter(|| {
            s.rt.block_on(async {
                let r = client.post(&url).json(&body).send().await.unwrap();
                assert!(r.status().is_success());
                black_box(r.bytes().await.unwrap())
            })
        })
    });
    g.bench_function("grpc", |b| {
        b.iter(|| {
            s.rt.block_on(async {
                black_box(
                    planning
                        .plan(proto::PlanRequest {
                            world_ref: Some(proto::plan_request::WorldRef::WorldId("easy".into())),
                            planner: "astar".into(),
                            seed: 1,
                            ..Default::default()
                        })
                        .await
                        .unwrap(),
                )
            })
        })
    });
    g.finish();
    drop(s.service);
}

fn queue(c: &mut Criterion) {
    let dir = std::env::temp_dir().join(format!("pathlab-bench-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let db = dir.join("queue.db").display().to_string();
    let s = start(&db);
    let easy = builtin("easy").unwrap();
    let record = execute(&easy, "astar", 1, 0, &Params::default(), None).unwrap();
    let new = pathlab::store::NewExperiment {
        id: "bench".into(),
        spec: ExperimentSpec::new(vec!["easy".into()], vec!["astar".into()], 200_000),
        worlds: vec![easy.clone()],
    };
    s.rt.block_on(s.store.insert_experiment(&new, u64::MAX))
        .unwrap()
        .unwrap();
    let mut g = c.benchmark_group("queue");
    g.bench_function("claim_and_store_one_run", |b| {
        b.iter(|| {
            s.rt.block_on(async {
                let claim = s
                    .store
                    .claim(
                        "bench",
                        &pathlab::store::LeasePolicy {
                            batch: 1,
                            ..Default::default()
                        },
                    )
                    .await
                    .unwrap()
                    .remove(0);
                assert!(s.store.finish(&claim, &Ok(record.clone())).await.unwrap());
            })
        })
    });
    g.finish();
    drop(s);
    let _ = std::fs::remove_dir_all(dir);
}

fn experiment(c: &mut Criterion) {
    let dir = std::env::temp_dir().join(format!("pathlab-bench-exp-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let db = dir.join("experiment.db").display().to_string();
    let s = start(&db);
    let _pool = s.rt.block_on(async {
        WorkerPool::start(
            s.store.clone(),
            WorkerConfig {
                workers: 2,
                policy: Default::default(),
                owner: "bench".into(),
            },
            s.signals.clone(),
        )
    });
    let names = ["easy", "medium", "hard"];
    let planners = ["psofs", "psoa", "psod"];
    let library = Experiment {
        worlds: names.iter().map(|n| builtin(n).unwrap()).collect(),
        planners: planners.iter().map(|p| p.to_string()).collect(),
        runs: 20,
        seed: 1,
        seeds: Vec::new(),
        params: Params::default(),
    };
    let mut g = c.benchmark_group("experiment_180_runs");
    g.sample_size(10);
    g.measurement_time(Duration::from_secs(40));
    g.bench_function("library_2_threads", |b| {
        b.iter(|| black_box(library.run(2, |_| {}).unwrap()))
    });
    g.bench_function("service_2_workers", |b| {
        b.iter(|| {
            s.rt.block_on(async {
                let mut changes = s.signals.progress.subscribe();
                let v = s
                    .service
                    .submit(ExperimentSpec {
                        worlds: names.iter().map(|n| n.to_string()).collect(),
                        planners: planners.iter().map(|p| p.to_string()).collect(),
                        runs: 20,
                        seed: 1,
                        seeds: None,
                        robot: Default::default(),
                        params: Params::default(),
                        priority: 0,
                        external: Vec::new(),
                    })
                    .await
                    .unwrap();
                loop {
                    let _ = changes.recv().await;
                    if s.service.experiment(&v.id).await.unwrap().is_final() {
                        break;
                    }
                }
            })
        })
    });
    g.finish();
    let _ = std::fs::remove_dir_all(dir);
}

criterion_group!(benches, transports, queue, experiment);
criterion_main!(benches);
