//! Many processes on one PostgreSQL: an API-only server (`serve --workers 0`)
//! and `pathlab worker` processes, each in its own process, on a throwaway
//! cluster. Chaos (workers killed with SIGKILL every second), a worker frozen
//! with SIGSTOP whose leases expire, fair scheduling, and the database itself
//! stopped and started mid-experiment.

use crate::common;

use crate::common::postgres::Postgres;
use crate::common::{Server, Worker};
use pathlab_core::experiment::Experiment;
use pathlab_core::run::{Params, RunRecord};
use serde_json::{json, Value};
use std::collections::HashSet;
use std::time::{Duration, Instant};

/// Polls until `pred` holds for the experiment (at most `limit`).
async fn wait_for(
    c: &reqwest::Client,
    s: &Server,
    id: &str,
    limit: Duration,
    pred: impl Fn(&Value) -> bool,
) -> Value {
    let start = Instant::now();
    loop {
        let v = common::get_json(c, &s.url(&format!("/v1/experiments/{id}"))).await;
        if pred(&v) {
            return v;
        }
        assert!(start.elapsed() < limit, "experiment {id} stuck at {v}");
        tokio::time::sleep(Duration::from_millis(50)).await;
    }
}

/// Every stored run of an experiment.
async fn stored_runs(c: &reqwest::Client, s: &Server, id: &str) -> Vec<RunRecord> {
    let mut out = Vec::new();
    let mut cursor = String::new();
    loop {
        let page = common::get_json(
            c,
            &s.url(&format!(
                "/v1/experiments/{id}/runs?include=trajectory&limit=500{cursor}"
            )),
        )
        .await;
        for r in page["runs"].as_array().unwrap() {
            out.push(serde_json::from_value(r.clone()).unwrap());
        }
        match page["next"].as_str() {
            Some(n) => cursor = format!("&cursor={n}"),
            None => return out,
        }
    }
}

/// Checks that every planned run is stored once and equals the library's.
fn same_as_library(stored: Vec<RunRecord>, experiment: &Experiment) {
    let planned = experiment.slots().len();
    let keys: HashSet<_> = stored
        .iter()
        .map(|r| (r.world.clone(), r.planner.clone(), r.run_index))
        .collect();
    assert_eq!(stored.len(), planned, "stored runs");
    assert_eq!(keys.len(), planned, "a run was stored twice");
    common::assert_same_as_library(stored, experiment, true);
}

fn experiment(worlds: &[&str], planners: &[&str], runs: u32, seed: u64) -> Experiment {
    Experiment {
        worlds: worlds
            .iter()
            .map(|w| pathlab_core::world::builtin(w).unwrap())
            .collect(),
        planners: planners.iter().map(|p| p.to_string()).collect(),
        runs,
        seed,
        seeds: Vec::new(),
        params: Params::default(),
    }
}

/// Whether the server's gRPC health check (the whole server, "") says SERVING.
async fn grpc_serving(server: &Server) -> bool {
    use tonic_health::pb::health_check_response::ServingStatus;
    use tonic_health::pb::health_client::HealthClient;
    use tonic_health::pb::HealthCheckRequest;
    let ch = tonic::transport::Channel::from_shared(server.grpc.clone())
        .unwrap()
        .connect()
        .await
        .unwrap();
    let r = HealthClient::new(ch)
        .check(HealthCheckRequest {
            service: String::new(),
        })
        .await
        .unwrap()
        .into_inner();
    r.status == ServingStatus::Serving as i32
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn killed_workers_lose_nothing_and_repeat_nothing() {
    let Some(pg) = Postgres::start("chaos") else {
        return;
    };
    let db = pg.url();
    let c = reqwest::Client::new();
    let api = Server::start(&db, &["--workers", "0"]);
    // One worker is killed a second, so a run longer than a second or two
    // (psofs in medium, in a debug build) is often killed three times in a
    // row: the attempt limit is raised out of the way, since this test is
    // about losing and repeating nothing (the limit has its own tests).
    let worker_args = [
        "--workers",
        "1",
        "--lease-seconds",
        "1",
        "--max-attempts",
        "1000",
    ];
    let mut workers: Vec<Worker> = (0..3).map(|_| Worker::start(&db, &worker_args)).collect();
    let id = common::submit(
        &c,
        &api,
        json!({"worlds": ["easy", "medium"], "planners": ["astar", "psofs"], "runs": 75, "seed": 11}),
    )
    .await;
    // The event stream of the API process, which runs nothing itself.
    let events = c
        .get(api.url(&format!("/v1/experiments/{id}/events")))
        .send()
        .await
        .unwrap();
    let reader = tokio::spawn(async move {
        let body = events.text().await.unwrap();
        body.lines()
            .filter_map(|l| l.strip_prefix("event: ").map(str::to_string))
            .collect::<Vec<_>>()
    });
    let start = Instant::now();
    let mut rng = 0x2545_f491_u64;
    let mut kills = 0;
    loop {
        tokio::time::sleep(Duration::from_secs(1)).await;
        let v = common::get_json(&c, &api.url(&format!("/v1/experiments/{id}"))).await;
        if v["status"] != "running" && v["status"] != "queued" {
            break;
        }
        assert!(start.elapsed() < Duration::from_secs(600), "stuck at {v}");
        rng = rng
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        let victim = (rng >> 33) as usize % workers.len();
        workers.remove(victim).kill();
        kills += 1;
        workers.push(Worker::start(&db, &worker_args));
    }
    let v = common::get_json(&c, &api.url(&format!("/v1/experiments/{id}"))).await;
    eprintln!("{kills} workers killed; {v}");
    assert_eq!(v["status"], "done", "{v}");
    assert_eq!(
        v["progress"],
        json!({"planned": 300, "done": 300, "failed": 0})
    );
    assert!(kills >= 3, "the experiment ended before the chaos began");
    let names = tokio::time::timeout(Duration::from_secs(30), reader)
        .await
        .expect("the event stream ends")
        .unwrap();
    assert_eq!(names.last().map(String::as_str), Some("end"), "{names:?}");
    assert!(
        names.len() > 2,
        "progress events came from the workers: {names:?}"
    );
    let stored = stored_runs(&c, &api, &id).await;
    same_as_library(
        stored,
        &experiment(&["easy", "medium"], &["astar", "psofs"], 75, 11),
    );
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_frozen_workers_runs_go_to_the_others_and_its_late_results_are_dropped() {
    let Some(pg) = Postgres::start("frozen") else {
        return;
    };
    let db = pg.url();
    let c = reqwest::Client::new();
    let api = Server::start(&db, &["--workers", "0"]);
    let args = [
        "--workers",
        "1",
        "--lease-seconds",
        "1",
        "--claim-batch",
        "2",
    ];
    let frozen = Worker::start(&db, &args);
    let id = common::submit(
        &c,
        &api,
        json!({"worlds": ["hard"], "planners": ["psofs"], "runs": 12, "seed": 5}),
    )
    .await;
    // Freeze it while it executes a run.
    let start = Instant::now();
    loop {
        let text = common::metrics(&c, &frozen.metrics).await;
        if common::metric(&text, "pathlab_workers_busy") == Some(1.0) {
            break;
        }
        assert!(start.elapsed() < Duration::from_secs(60), "{text}");
        tokio::time::sleep(Duration::from_millis(5)).await;
    }
    frozen.signal(libc::SIGSTOP);
    let other = Worker::start(&db, &args);
    let v = wait_for(&c, &api, &id, Duration::from_secs(300), |v| {
        v["status"] == "done"
    })
    .await;
    assert_eq!(
        v["progress"],
        json!({"planned": 12, "done": 12, "failed": 0})
    );
    frozen.signal(libc::SIGCONT);
    let start = Instant::now();
    while !frozen.logged("result dropped") {
        assert!(
            start.elapsed() < Duration::from_secs(120),
            "{:?}",
            frozen.log.lock().unwrap()
        );
        tokio::time::sleep(Duration::from_millis(50)).await;
    }
    assert!(other.logged("run finished"));
    let v = common::get_json(&c, &api.url(&format!("/v1/experiments/{id}"))).await;
    assert_eq!(
        v["progress"],
        json!({"planned": 12, "done": 12, "failed": 0})
    );
    same_as_library(
        stored_runs(&c, &api, &id).await,
        &experiment(&["hard"], &["psofs"], 12, 5),
    );
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_small_experiment_after_a_large_one_finishes_first() {
    let Some(pg) = Postgres::start("fair") else {
        return;
    };
    let db = pg.url();
    let c = reqwest::Client::new();
    let api = Server::start(&db, &["--workers", "0"]);
    let _workers: Vec<Worker> = (0..2)
        .map(|_| Worker::start(&db, &["--workers", "1"]))
        .collect();
    let large = common::submit(
        &c,
        &api,
        json!({"worlds": ["easy"], "planners": ["astar", "psofs"], "runs": 1000, "seed": 1}),
    )
    .await;
    wait_for(&c, &api, &large, Duration::from_secs(60), |v| {
        v["progress"]["done"].as_u64().unwrap() >= 10
    })
    .await;
    let small = common::submit(
        &c,
        &api,
        json!({"worlds": ["easy"], "planners": ["astar", "psofs"], "runs": 6, "seed": 2}),
    )
    .await;
    wait_for(&c, &api, &small, Duration::from_secs(120), |v| {
        v["status"] == "done"
    })
    .await;
    let v = common::get_json(&c, &api.url(&format!("/v1/experiments/{large}"))).await;
    let done = v["progress"]["done"].as_u64().unwrap();
    eprintln!("the 12-run experiment finished with the 2000-run one at {done}");
    assert!(done < 1000, "the large one was already {done}/2000 done");
    let r = c
        .post(api.url(&format!("/v1/experiments/{large}/cancel")))
        .send()
        .await
        .unwrap();
    assert_eq!(r.status(), 200);
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn the_database_going_away_and_coming_back_loses_nothing() {
    let Some(pg) = Postgres::start("restart") else {
        return;
    };
    let db = pg.url();
    let c = reqwest::Client::new();
    let server = Server::start(&db, &["--workers", "2"]);
    let id = common::submit(
        &c,
        &server,
        json!({"worlds": ["easy", "medium"], "planners": ["astar", "psofs"], "runs": 10, "seed": 4}),
    )
    .await;
    wait_for(&c, &server, &id, Duration::from_secs(120), |v| {
        v["progress"]["done"].as_u64().unwrap() >= 3
    })
    .await;
    pg.stop();
    // Not ready while the database is gone.
    let start = Instant::now();
    loop {
        let r = c.get(server.url("/readyz")).send().await.unwrap();
        if r.status() == 503 {
            break;
        }
        assert!(start.elapsed() < Duration::from_secs(60), "{}", r.status());
        tokio::time::sleep(Duration::from_millis(100)).await;
    }
    // gRPC health says the same within its one-second watch.
    let start = Instant::now();
    while grpc_serving(&server).await {
        assert!(
            start.elapsed() < Duration::from_secs(30),
            "gRPC health still SERVING"
        );
        tokio::time::sleep(Duration::from_millis(100)).await;
    }
    tokio::time::sleep(Duration::from_secs(2)).await;
    pg.start_again();
    let v = wait_for(&c, &server, &id, Duration::from_secs(300), |v| {
        v["status"] == "done"
    })
    .await;
    assert_eq!(
        v["progress"],
        json!({"planned": 40, "done": 40, "failed": 0})
    );
    let r = c.get(server.url("/readyz")).send().await.unwrap();
    assert_eq!(r.status(), 200);
    let start = Instant::now();
    while !grpc_serving(&server).await {
        assert!(
            start.elapsed() < Duration::from_secs(30),
            "gRPC health never SERVING again"
        );
        tokio::time::sleep(Duration::from_millis(100)).await;
    }
    let text = common::metrics(&c, &server.http).await;
    assert!(
        common::metric(&text, "pathlab_store_write_failures_total").unwrap_or(0.0) >= 1.0,
        "{text}"
    );
    assert_eq!(common::metric(&text, "pathlab_store_writable"), Some(1.0));
    same_as_library(
        stored_runs(&c, &server, &id).await,
        &experiment(&["easy", "medium"], &["astar", "psofs"], 10, 4),
    );
}
