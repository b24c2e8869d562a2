//! Path queries on occupancy maps (issue 13), from the library: an indoor map of
//! rooms and doors at 0.05 m per cell, 400 x 400 cells (20 m) and 2000 x 2000
//! (100 m), robot radius 0.2 m.
//! - `inflate`: the distance transform and inflation, once per (map, radius);
//! - `query/<algorithm>`: one query across the map, corner room to corner room,
//!   for A* and JPS (and the other searches on the small map);
//! - `search/<algorithm>`: the grid search alone, without the shortening;
//! - `service/<transport>/<algorithm>`: the same query through the service: the
//!   `Service` method itself (`call`, its map and grid caches warm), REST and
//!   gRPC on loopback (one client, one query at a time), so that the ratio to
//!   `query` is what the service adds;
//! - `session/*`: a D* Lite session's repair after a 3 x 3 crate appears on the
//!   path and goes again (two repairs per iteration: `repair_pair/near`, a tenth
//!   of the way from the robot, and `repair_pair/halfway`),
//!   beside what a client without sessions pays for the same two answers: a fresh
//!   JPS query on a cached grid (`fresh_jps_pair`), and inflating the changed map
//!   first (`inflate_and_jps_pair`).
//!
//! Run with `cargo bench --bench paths`; docs/maps.md records the medians.

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};

#[global_allocator]
static ALLOCATOR: mimalloc::MiMalloc = mimalloc::MiMalloc;
use pathlab::api::grpc::proto;
use pathlab::api::{grpc, http, Limits, PathQuery, PlanningGrid, Service};
use pathlab::signals::{Shutdown, Signals};
use pathlab_core::occupancy::OccupancyMap;
use pathlab_core::paths::{plan, Inflated, Unknown};
use pathlab_core::search::Algorithm;
use serde_json::json;
use std::hint::black_box;

/// A service over an in-memory store holding `maps`, serving REST and gRPC on
/// loopback as `pathlab serve` does (TCP_NODELAY on both).
fn serve(rt: &tokio::runtime::Runtime, maps: &[&OccupancyMap]) -> (Service, String, String) {
    rt.block_on(async {
        let store = pathlab::store::Store::open("sqlite::memory:")
            .await
            .unwrap();
        let signals = Signals::new(Shutdown::channel().1);
        let service = Service::new(store, signals, Limits::default(), None);
        for m in maps {
            service.create_map((*m).clone()).await.unwrap();
        }
        let h = tokio::net::TcpListener::bind("127.0.0.1:0").await.unwrap();
        let g = tokio::net::TcpListener::bind("127.0.0.1:0").await.unwrap();
        let (ha, ga) = (h.local_addr().unwrap(), g.local_addr().unwrap());
        use axum::serve::ListenerExt as _;
        let h = h.tap_io(|tcp| {
            let _ = tcp.set_nodelay(true);
        });
        let router = http::router(service.clone());
        tokio::spawn(async move { axum::serve(h, router).await.unwrap() });
        tokio::spawn(
            tonic::transport::Server::builder()
                .add_routes(grpc::routes(service.clone()))
                .serve_with_incoming(
                    tonic::transport::server::TcpIncoming::from(g).with_nodelay(Some(true)),
                ),
        );
        (service, format!("http://{ha}"), format!("http://{ga}"))
    })
}

fn paths(c: &mut Criterion) {
    for cells in [400, 2000] {
        let map = pathlab_core::occupancy::indoor(cells);
        let inflated = Inflated::new(&map, 0.2, 65, Unknown::Free).unwrap();
        let side = cells as f64 * 0.05;
        let (start, goal) = ([0.6, 0.6], [side - 0.6, side - 0.6]);
        let a = plan(&inflated, start, goal, Algorithm::AStar).unwrap();
        let j = plan(&inflated, start, goal, Algorithm::Jps).unwrap();
        eprintln!(
            "{cells}x{cells}: grid length {:.2} m (A*) / {:.2} m (JPS), shortened {:.2} m, expanded {} / {}",
            a.grid_length, j.grid_length, j.length, a.expanded, j.expanded
        );
        let mut g = c.benchmark_group(format!("paths{cells}"));
        g.sample_size(10);
        g.bench_function("inflate", |b| {
            b.iter(|| black_box(Inflated::new(&map, 0.2, 65, Unknown::Free).unwrap()))
        });
        let algorithms: Vec<Algorithm> = if cells <= 400 {
            Algorithm::ALL.to_vec()
        } else {
            vec![Algorithm::AStar, Algorithm::Jps]
        };
        let cell = |p| inflated.grid.cell_at(p).unwrap();
        for algo in algorithms {
            g.bench_function(BenchmarkId::new("query", algo.name()), |b| {
                b.iter(|| black_box(plan(&inflated, start, goal, algo).unwrap()))
            });
            // The search alone, without the shortening.
            g.bench_function(BenchmarkId::new("search", algo.name()), |b| {
                b.iter(|| black_box(algo.run(&inflated.grid, cell(start), cell(goal)).unwrap()))
            });
        }
        g.finish();
    }
    service(c);
    session(c);
}

fn session(c: &mut Criterion) {
    use pathlab_core::paths::{CellChange, PathSession};
    for cells in [400, 2000] {
        let map = pathlab_core::occupancy::indoor(cells);
        let inflated = Inflated::new(&map, 0.2, 65, Unknown::Free).unwrap();
        let side = cells as f64 * 0.05;
        let (start, goal) = ([0.6, 0.6], [side - 0.6, side - 0.6]);
        let (mut s, first) =
            PathSession::open(&map, &inflated, 0.2, 65, Unknown::Free, start, goal).unwrap();
        // A crate on the grid path, halfway.
        let grid_path = Algorithm::AStar
            .run(
                &inflated.grid,
                inflated.grid.cell_at(start).unwrap(),
                inflated.grid.cell_at(goal).unwrap(),
            )
            .unwrap()
            .path
            .unwrap();
        // A crate on the grid path: near the robot (a tenth of the way: what its
        // own LiDAR sees first) and halfway.
        let at =
            |fraction: f64| grid_path.cells[(grid_path.cells.len() as f64 * fraction) as usize];
        let crate_of = |mid: pathlab_core::grid::Cell, value| -> Vec<CellChange> {
            (0..9)
                .map(|k| CellChange {
                    x: mid.x as usize + k % 3 - 1,
                    y: mid.y as usize + k / 3 - 1,
                    value,
                })
                .collect()
        };
        let (near, mid) = (at(0.1), at(0.5));
        let crate_at = |value| crate_of(mid, value);
        for (name, cell) in [("near", near), ("halfway", mid)] {
            let (changed, blocked) = s.update(&crate_of(cell, 100)).unwrap();
            let detour = blocked.unwrap();
            let (_, back) = s.update(&crate_of(cell, 0)).unwrap();
            eprintln!(
                "{cells}x{cells} session, crate {name}: {changed} grid cells change; grid length \
                 {:.3} m -> {:.3} m; the repairs expand {} and {} nodes",
                first.grid_length,
                detour.grid_length,
                detour.expanded,
                back.unwrap().expanded
            );
        }
        let mut changed_map = map.clone();
        for ch in crate_at(100) {
            changed_map.data[ch.y * cells + ch.x] = 100;
        }
        let changed_grid = Inflated::new(&changed_map, 0.2, 65, Unknown::Free).unwrap();
        let mut g = c.benchmark_group(format!("session{cells}"));
        g.sample_size(10);
        for (name, cell) in [("near", near), ("halfway", mid)] {
            g.bench_function(BenchmarkId::new("repair_pair", name), |b| {
                b.iter(|| {
                    let (_, a) = s.update(&crate_of(cell, 100)).unwrap();
                    let (_, b2) = s.update(&crate_of(cell, 0)).unwrap();
                    black_box((a.unwrap(), b2.unwrap()))
                })
            });
        }
        g.bench_function("fresh_jps_pair", |b| {
            b.iter(|| {
                black_box((
                    plan(&changed_grid, start, goal, Algorithm::Jps).unwrap(),
                    plan(&inflated, start, goal, Algorithm::Jps).unwrap(),
                ))
            })
        });
        g.bench_function("inflate_and_jps_pair", |b| {
            b.iter(|| {
                let one = Inflated::new(&changed_map, 0.2, 65, Unknown::Free).unwrap();
                let two = Inflated::new(&map, 0.2, 65, Unknown::Free).unwrap();
                black_box((
                    plan(&one, start, goal, Algorithm::Jps).unwrap(),
                    plan(&two, start, goal, Algorithm::Jps).unwrap(),
                ))
            })
        });
        g.finish();
    }
}

fn service(c: &mut Criterion) {
    let rt = tokio::runtime::Builder::new_multi_thread()
        .worker_threads(2)
        .enable_all()
        .build()
        .unwrap();
    let maps = [
        pathlab_core::occupancy::indoor(400),
        pathlab_core::occupancy::indoor(2000),
    ];
    let (service, rest, grpc_url) = serve(&rt, &[&maps[0], &maps[1]]);
    let client = reqwest::Client::new();
    let mut paths = rt.block_on(async {
        proto::paths_client::PathsClient::connect(grpc_url)
            .await
            .unwrap()
    });
    let url = format!("{rest}/v1/paths");
    for map in &maps {
        let side = map.width as f64 * 0.05;
        let (start, goal) = ([0.6, 0.6], [side - 0.6, side - 0.6]);
        let mut g = c.benchmark_group(format!("paths{}", map.width));
        g.sample_size(10);
        for algo in [Algorithm::AStar, Algorithm::Jps] {
            let query = PathQuery {
                grid: PlanningGrid {
                    map: map.name.clone(),
                    robot_radius: 0.2,
                    unknown: Unknown::Free,
                    occupied_threshold: 65,
                },
                start,
                goal,
                algorithm: algo,
            };
            // Warms the caches (the first query inflates).
            rt.block_on(service.plan_path(query.clone())).unwrap();
            g.bench_function(BenchmarkId::new("service/call", algo.name()), |b| {
                b.iter(|| black_box(rt.block_on(service.plan_path(query.clone())).unwrap()))
            });
            let body = json!({"map": map.name, "start": start, "goal": goal,
                              "algorithm": algo.name(), "robot_radius": 0.2});
            g.bench_function(BenchmarkId::new("service/rest", algo.name()), |b| {
                b.iter(|| {
                    rt.block_on(async {
                        let r = client.post(&url).json(&body).send().await.unwrap();
                        assert!(r.status().is_success());
                        black_box(r.bytes().await.unwrap())
                    })
                })
            });
            let request = proto::PathRequest {
                map: map.name.clone(),
                start: Some(proto::Point {
                    x: start[0],
                    y: start[1],
                }),
                goal: Some(proto::Point {
                    x: goal[0],
                    y: goal[1],
                }),
                algorithm: algo.name().into(),
                robot_radius: 0.2,
                ..Default::default()
            };
            g.bench_function(BenchmarkId::new("service/grpc", algo.name()), |b| {
                b.iter(|| black_box(rt.block_on(paths.plan(request.clone())).unwrap()))
            });
        }
        g.finish();
    }
}

criterion_group!(benches, paths);
criterion_main!(benches);
