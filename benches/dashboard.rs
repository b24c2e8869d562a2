//! The dashboard's experiment page at 10,000 stored runs: the paper's three worlds
//! x three planners x 1,112 runs (36 real runs, each stored 278 times under new run
//! indices with its metrics jittered by under 1%, so the records and paths are real,
//! the fronts have few members, and the sizes are those of a 10,008-run
//! experiment).
//!
//! * `report`: the library's `html::experiment_report` over the 10,008 records
//!   (what the first request for the page renders).
//! * `page`: `GET /experiments/{id}` through the REST router on loopback, as a
//!   browser asks for it (after the first request, from the server's cache of
//!   finished experiments' reports).
//!
//! Run with `cargo bench --bench dashboard`; docs/service-benchmarks.md records the medians.

use criterion::{criterion_group, criterion_main, Criterion};
use pathlab::api::{http, Limits, Service};
use pathlab::job::ExperimentSpec;
use pathlab::signals::{Shutdown, Signals};
use pathlab::store::Store;
use pathlab_core::experiment::Experiment;
use pathlab_core::run::{oracle_length, Params};
use pathlab_core::world::builtin;
use std::hint::black_box;
use std::time::Duration;

#[global_allocator]
static ALLOCATOR: mimalloc::MiMalloc = mimalloc::MiMalloc;

const COPIES: u32 = 278;
const REAL: u32 = 4;

fn experiment_page(c: &mut Criterion) {
    let worlds: Vec<_> = ["easy", "medium", "hard"]
        .iter()
        .map(|n| builtin(n).unwrap())
        .collect();
    let planners: Vec<String> = ["psofs", "psoa", "psod"].map(String::from).to_vec();
    let base = Experiment {
        worlds: worlds.clone(),
        planners: planners.clone(),
        runs: REAL,
        seed: 1,
        seeds: Vec::new(),
        params: Params::default(),
    };
    let real = base.run(0, |_| {}).expect("the real runs");
    let runs_per_group = REAL * COPIES;
    let mut records = Vec::new();
    for w in &worlds {
        for p in &planners {
            let group: Vec<_> = real
                .iter()
                .filter(|r| r.world == w.name && r.planner == *p)
                .collect();
            for i in 0..runs_per_group {
                let mut r = group[(i % REAL) as usize].clone();
                r.run_index = i;
                // Distinct copies, as distinct runs are: each metric off by a
                // deterministic fraction of a percent, so that the Pareto fronts
                // have the few members real fronts have, not every copy of one.
                let jitter =
                    |k: u32| 1.0 + 0.01 * f64::from((i * 7919 + k * 104_729) % 1000) / 1000.0;
                if let Some(m) = r.paper.as_mut() {
                    m.length *= jitter(1);
                    m.smoothness *= jitter(2);
                    m.safety = m.safety.map(|v| v * jitter(3));
                }
                if let Some(m) = r.exact.as_mut() {
                    m.length *= jitter(1);
                    m.smoothness *= jitter(2);
                    m.clearance *= jitter(3);
                }
                records.push(r);
            }
        }
    }
    let oracles: Vec<Option<f64>> = worlds
        .iter()
        .map(|w| oracle_length(w, &base.params.planner))
        .collect();

    let rt = tokio::runtime::Builder::new_multi_thread()
        .worker_threads(2)
        .enable_all()
        .build()
        .unwrap();
    let store = rt.block_on(Store::open("sqlite::memory:")).unwrap();
    let spec = ExperimentSpec {
        worlds: worlds.iter().map(|w| w.name.clone()).collect(),
        planners: planners.clone(),
        runs: runs_per_group,
        seed: 1,
        seeds: None,
        robot: Default::default(),
        params: Params::default(),
        priority: 0,
        external: Vec::new(),
    };
    let id = "00000000000010k0";
    rt.block_on(async {
        let new = pathlab::store::NewExperiment {
            id: id.into(),
            spec,
            worlds: worlds.clone(),
        };
        store
            .insert_experiment(&new, 1_000_000)
            .await
            .unwrap()
            .unwrap();
        // Claims come in plan order, the order the records were made in.
        for r in &records {
            let claim = store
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
            assert_eq!(
                (claim.planner.as_str(), claim.run_index),
                (r.planner.as_str(), r.run_index)
            );
            assert!(store.finish(&claim, &Ok(r.clone())).await.unwrap());
        }
    });
    eprintln!("{} runs stored", records.len());

    let signals = Signals::new(Shutdown::channel().1);
    let service = Service::new(store, signals, Limits::default(), None);
    let url = rt.block_on(async {
        let listener = tokio::net::TcpListener::bind("127.0.0.1:0").await.unwrap();
        let addr = listener.local_addr().unwrap();
        let router = http::router(service.clone());
        tokio::spawn(async move { axum::serve(listener, router).await.unwrap() });
        format!("http://{addr}/experiments/{id}")
    });
    let client = reqwest::Client::new();
    let fetch = || {
        rt.block_on(async {
            let r = client.get(&url).send().await.unwrap();
            assert!(r.status().is_success());
            r.text().await.unwrap()
        })
    };
    let first = std::time::Instant::now();
    let html = fetch();
    if let Some(path) = std::env::var_os("PATHLAB_BENCH_PAGE") {
        std::fs::write(path, &html).unwrap();
    }
    eprintln!(
        "first request: {:.0} ms, {} bytes",
        first.elapsed().as_secs_f64() * 1e3,
        html.len()
    );

    let mut g = c.benchmark_group("experiment_page_10k");
    g.sample_size(10).measurement_time(Duration::from_secs(20));
    g.bench_function("report", |b| {
        b.iter(|| {
            black_box(pathlab::html::experiment_report(
                &worlds,
                &planners,
                &records,
                &oracles,
                base.params.planner.oracle_clearance,
                "psofs",
                0.05,
            ))
        })
    });
    g.bench_function("page", |b| b.iter(|| black_box(fetch())));
    g.finish();
}

criterion_group!(benches, experiment_page);
criterion_main!(benches);
