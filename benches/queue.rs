//! The queue on both backends (`cargo bench --bench queue`).
//!
//! 1. Criterion: claim + store of one run (a stored record, no simulation), on a
//!    SQLite file and on PostgreSQL: the queue's overhead per run.
//! 2. Claims per second with 8 concurrent claimers on one PostgreSQL (batches
//!    of 1 and 8, no simulation): what one database sustains.
//! 3. End to end: runs per second of one experiment (easy world, A* and PSOFS,
//!    200 runs) with one SQLite `serve` process, and on PostgreSQL with an
//!    API-only process and 1 or 2 `pathlab worker` processes (2 workers each);
//!    median of 3.
//!
//! PostgreSQL parts need Debian's postgresql (a throwaway cluster per run);
//! without it they say SKIPPED.

#[path = "../tests/common/postgres.rs"]
#[allow(dead_code)]
mod postgres;

use criterion::{criterion_group, criterion_main, Criterion};
use pathlab::job::ExperimentSpec;
use pathlab::store::{LeasePolicy, NewExperiment, Store};
use pathlab_core::run::{execute, Params, RunRecord};
use pathlab_core::world::builtin;
use std::io::BufRead;
use std::time::{Duration, Instant};

fn one_run() -> RunRecord {
    execute(
        &builtin("easy").unwrap(),
        "astar",
        1,
        0,
        &Params::default(),
        None,
    )
    .unwrap()
}

/// An experiment of `n` A* runs in the built-in easy world.
fn experiment(id: &str, priority: u32, n: u32) -> NewExperiment {
    let mut spec = ExperimentSpec::new(vec!["easy".into()], vec!["astar".into()], n);
    spec.priority = priority;
    NewExperiment {
        id: id.into(),
        spec,
        worlds: vec![pathlab_core::world::builtin("easy").unwrap()],
    }
}

fn claim_and_store(c: &mut Criterion, name: &str, store: &Store, rt: &tokio::runtime::Runtime) {
    let record = one_run();
    rt.block_on(store.insert_experiment(&experiment(name, 0, 200_000), u64::MAX))
        .unwrap()
        .unwrap();
    let one = LeasePolicy {
        batch: 1,
        ..LeasePolicy::default()
    };
    c.bench_function(&format!("queue/claim_and_store_one_run/{name}"), |b| {
        b.iter(|| {
            rt.block_on(async {
                let claim = store.claim("bench", &one).await.unwrap().remove(0);
                assert!(store.finish(&claim, &Ok(record.clone())).await.unwrap());
            })
        })
    });
    // The rest of the queue is not for the parts that follow.
    rt.block_on(store.cancel(name)).unwrap();
}

/// Claims per second (and runs stored) with `clients` concurrent claimers.
fn claims_per_second(rt: &tokio::runtime::Runtime, db: &str, clients: usize, batch: u32) -> f64 {
    rt.block_on(async {
        let store = Store::open(db).await.unwrap();
        let id = format!("rate-{clients}-{batch}");
        let total = 4000;
        store
            .insert_experiment(&experiment(&id, 0, total), u64::MAX)
            .await
            .unwrap()
            .unwrap();
        let start = Instant::now();
        let tasks: Vec<_> = (0..clients)
            .map(|w| {
                let store = store.clone();
                tokio::spawn(async move {
                    let p = LeasePolicy {
                        batch,
                        ..LeasePolicy::default()
                    };
                    let owner = format!("w{w}");
                    let mut n = 0u64;
                    loop {
                        let claims = store.claim(&owner, &p).await.unwrap();
                        if claims.is_empty() {
                            return n;
                        }
                        for c in claims {
                            store.finish(&c, &Err("no-op".into())).await.unwrap();
                            n += 1;
                        }
                    }
                })
            })
            .collect();
        let mut stored = 0;
        for t in tasks {
            stored += t.await.unwrap();
        }
        assert_eq!(stored, u64::from(total));
        stored as f64 / start.elapsed().as_secs_f64()
    })
}

/// Starts `pathlab <args>` and waits for a log line with `ready`; returns the
/// child and that line.
fn spawn(args: &[&str], ready: &str) -> (std::process::Child, String) {
    let mut child = std::process::Command::new(env!("CARGO_BIN_EXE_pathlab"))
        .args(args)
        .env("RUST_LOG", "warn,pathlab::server=info")
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let stderr = child.stderr.take().unwrap();
    let (tx, rx) = std::sync::mpsc::channel();
    let ready = ready.to_string();
    std::thread::spawn(move || {
        for line in std::io::BufReader::new(stderr)
            .lines()
            .map_while(Result::ok)
        {
            if line.contains(&ready) {
                let _ = tx.send(line);
            }
        }
    });
    let line = rx.recv_timeout(Duration::from_secs(60)).expect("started");
    (child, line)
}

fn http_of(line: &str) -> String {
    let start = line.find("http=").unwrap() + 5;
    let rest = &line[start..];
    format!("http://{}", &rest[..rest.find(' ').unwrap_or(rest.len())])
}

/// Runs per second of one 200-run experiment through the service at `http`.
fn through_service(rt: &tokio::runtime::Runtime, http: &str, seed: u64) -> f64 {
    rt.block_on(async {
        let c = reqwest::Client::new();
        let body = serde_json::json!({
            "worlds": ["easy"], "planners": ["astar", "psofs"], "runs": 100, "seed": seed
        });
        let start = Instant::now();
        let v: serde_json::Value = c
            .post(format!("{http}/v1/experiments"))
            .json(&body)
            .send()
            .await
            .unwrap()
            .json()
            .await
            .unwrap();
        let id = v["id"].as_str().unwrap().to_string();
        loop {
            let v: serde_json::Value = c
                .get(format!("{http}/v1/experiments/{id}"))
                .send()
                .await
                .unwrap()
                .json()
                .await
                .unwrap();
            if v["status"] == "done" {
                return 200.0 / start.elapsed().as_secs_f64();
            }
            tokio::time::sleep(Duration::from_millis(20)).await;
        }
    })
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn bench(c: &mut Criterion) {
    let rt = tokio::runtime::Builder::new_multi_thread()
        .worker_threads(2)
        .enable_all()
        .build()
        .unwrap();
    let dir = std::env::temp_dir().join(format!("pathlab-bench-queue-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let sqlite = dir.join("queue.db");
    let store = rt.block_on(Store::open(sqlite.to_str().unwrap())).unwrap();
    claim_and_store(c, "sqlite", &store, &rt);
    rt.block_on(store.close());
    drop(store);

    let pg = postgres::Postgres::start("bench-queue");
    if let Some(pg) = &pg {
        let store = rt.block_on(Store::open(&pg.url())).unwrap();
        claim_and_store(c, "postgres", &store, &rt);
        rt.block_on(store.close());
    } else {
        eprintln!("SKIPPED: the PostgreSQL parts (no initdb)");
    }

    let mut table = Vec::new();
    if let Some(pg) = &pg {
        for batch in [1, 8] {
            let rate = claims_per_second(&rt, &pg.url(), 8, batch);
            table.push(format!(
                "| PostgreSQL, 8 concurrent claimers, batch {batch}, no simulation | {rate:.0} runs/s |"
            ));
        }
    }
    let rate = claims_per_second(&rt, &format!("{}", dir.join("rate.db").display()), 8, 1);
    table.push(format!(
        "| SQLite file, 8 concurrent claimers, batch 1, no simulation | {rate:.0} runs/s |"
    ));

    // End to end, one SQLite process with 2 workers.
    let db = dir.join("e2e.db").display().to_string();
    let (mut server, line) = spawn(
        &[
            "serve",
            "--http",
            "127.0.0.1:0",
            "--grpc",
            "127.0.0.1:0",
            "--db",
            &db,
            "--workers",
            "2",
        ],
        "listening",
    );
    let http = http_of(&line);
    let sqlite_rate = median(
        (0..3)
            .map(|i| through_service(&rt, &http, 100 + i))
            .collect(),
    );
    let _ = server.kill();
    let _ = server.wait();
    table.push(format!(
        "| one SQLite `serve` process, 2 workers | {sqlite_rate:.1} runs/s (1.00x) |"
    ));
    if let Some(pg) = &pg {
        let url = pg.url();
        let (mut api, line) = spawn(
            &[
                "serve",
                "--http",
                "127.0.0.1:0",
                "--grpc",
                "127.0.0.1:0",
                "--db",
                &url,
                "--workers",
                "0",
            ],
            "listening",
        );
        let http = http_of(&line);
        let mut workers = Vec::new();
        for n in 1..=2 {
            workers.push(spawn(&["worker", "--db", &url, "--workers", "2"], "working").0);
            let rate = median(
                (0..3)
                    .map(|i| through_service(&rt, &http, 200 + 10 * n + i))
                    .collect(),
            );
            table.push(format!(
                "| PostgreSQL: API process + {n} worker process(es), 2 workers each | {rate:.1} runs/s ({:.2}x) |",
                rate / sqlite_rate
            ));
        }
        for mut w in workers {
            let _ = w.kill();
            let _ = w.wait();
        }
        let _ = api.kill();
        let _ = api.wait();
    }
    println!("\n| setting | median |\n|---|---|");
    for row in table {
        println!("{row}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(30).measurement_time(Duration::from_secs(5));
    targets = bench
}
criterion_main!(benches);
