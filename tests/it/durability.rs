//! Durability of the job queue: a server killed with SIGKILL in the middle of an
//! experiment, restarted on the same database, then stopped with SIGTERM and
//! restarted again, finishes with exactly the planned runs, none twice, each equal
//! to the library's run of the same identity.

use crate::common;

use crate::common::Server;
use pathlab_core::experiment::Experiment;
use pathlab_core::run::{Params, RunRecord};
use serde_json::{json, Value};
use std::collections::HashSet;
use std::time::Duration;

async fn progress(c: &reqwest::Client, s: &Server, id: &str) -> Value {
    common::get_json(c, &s.url(&format!("/v1/experiments/{id}"))).await
}

/// Polls until at least `n` runs are done; returns the experiment then.
async fn wait_done(c: &reqwest::Client, s: &Server, id: &str, n: u64) -> Value {
    for _ in 0..6000 {
        let v = progress(c, s, id).await;
        if v["progress"]["done"].as_u64().unwrap() >= n {
            return v;
        }
        tokio::time::sleep(Duration::from_millis(20)).await;
    }
    panic!("experiment {id} never reached {n} runs");
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn sigkill_and_sigterm_lose_and_repeat_nothing_on_sqlite() {
    let dir = common::scratch("durability");
    let db = dir.join("pathlab.db").display().to_string();
    kill_and_restart(&db, &["--workers", "2"]).await;
    let _ = std::fs::remove_dir_all(dir);
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn sigkill_and_sigterm_lose_and_repeat_nothing_on_postgres() {
    let Some(pg) = common::postgres::Postgres::start("durability") else {
        return;
    };
    // The killed server's runs come back when their leases expire.
    kill_and_restart(&pg.url(), &["--workers", "2", "--lease-seconds", "1"]).await;
}

async fn kill_and_restart(db: &str, args: &[&str]) {
    let c = reqwest::Client::new();
    let planned = 2 * 2 * 6;

    let first = Server::start(db, args);
    let id = common::submit(
        &c,
        &first,
        json!({"worlds": ["easy", "medium"], "planners": ["astar", "psofs"], "runs": 6, "seed": 3}),
    )
    .await;
    let at_kill = wait_done(&c, &first, &id, 3).await;
    first.kill();
    let done_at_kill = at_kill["progress"]["done"].as_u64().unwrap();
    assert!(done_at_kill < planned, "killed too late: {at_kill}");

    // Restart on the same file: stored runs are kept, claimed ones run again.
    let second = Server::start(db, args);
    let v = progress(&c, &second, &id).await;
    eprintln!(
        "killed at {done_at_kill}/{planned} runs; restart found {}; in-flight runs requeued: {}",
        v["progress"]["done"],
        second.logged("left unfinished to the queue")
    );
    assert!(v["progress"]["done"].as_u64().unwrap() >= done_at_kill);
    let before_term = wait_done(&c, &second, &id, done_at_kill + 3).await;
    assert!(
        before_term["progress"]["done"].as_u64().unwrap() < planned,
        "terminated too late: {before_term}"
    );
    let log = second.log.clone();
    assert_eq!(second.terminate(), Some(0), "{:?}", log.lock().unwrap());
    assert!(log.lock().unwrap().iter().any(|l| l.contains("stopped")));

    let third = Server::start(db, args);
    let v = wait_done(&c, &third, &id, planned).await;
    assert_eq!(v["status"], "done");
    assert_eq!(
        v["progress"],
        json!({"planned": planned, "done": planned, "failed": 0})
    );

    let mut stored: Vec<RunRecord> = Vec::new();
    let mut cursor = String::new();
    loop {
        // The first page has no cursor (an empty one is refused like any bad value).
        let after = if cursor.is_empty() {
            String::new()
        } else {
            format!("&cursor={cursor}")
        };
        let page: Value = common::get_json(
            &c,
            &third.url(&format!(
                "/v1/experiments/{id}/runs?include=trajectory&limit=7{after}"
            )),
        )
        .await;
        for r in page["runs"].as_array().unwrap() {
            stored.push(serde_json::from_value(r.clone()).unwrap());
        }
        match page["next"].as_str() {
            Some(n) => cursor = n.to_string(),
            None => break,
        }
    }
    assert_eq!(stored.len() as u64, planned);
    let keys: HashSet<_> = stored
        .iter()
        .map(|r| (r.world.clone(), r.planner.clone(), r.run_index))
        .collect();
    assert_eq!(keys.len() as u64, planned, "a run was stored twice");

    // Identical to an uninterrupted run of the same experiment.
    let experiment = Experiment {
        worlds: vec![
            pathlab_core::world::builtin("easy").unwrap(),
            pathlab_core::world::builtin("medium").unwrap(),
        ],
        planners: vec!["astar".into(), "psofs".into()],
        runs: 6,
        seed: 3,
        seeds: Vec::new(),
        params: Params::default(),
    };
    common::assert_same_as_library(stored, &experiment, true);
    drop(third);
}

#[test]
fn a_second_process_on_the_same_sqlite_file_is_refused() {
    let dir = common::scratch("second-process");
    let db = dir.join("pathlab.db");
    let first = Server::start(db.to_str().unwrap(), &[]);
    let second = std::process::Command::new(env!("CARGO_BIN_EXE_pathlab"))
        .args([
            "serve",
            "--http",
            "127.0.0.1:0",
            "--grpc",
            "127.0.0.1:0",
            "--db",
        ])
        .arg(&db)
        .output()
        .unwrap();
    assert!(!second.status.success());
    let err = String::from_utf8_lossy(&second.stderr);
    assert!(
        err.contains("in use by another pathlab process") && err.contains("pathlab.db"),
        "{err}"
    );
    // The first one is unharmed, and once it is gone the file can be opened again.
    assert!(first.logged("listening"));
    assert_eq!(first.terminate(), Some(0));
    let again = Server::start(db.to_str().unwrap(), &[]);
    assert_eq!(again.terminate(), Some(0));
    let _ = std::fs::remove_dir_all(dir);
}

/// The operator's experiment: SQLite on a 3 MB filesystem that the runs fill.
/// Writes fail (rolled back, counted, readiness off), the workers keep their
/// results and retry, and once there is space again the queue resumes by itself
/// and every run is stored once.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_full_disk_pauses_the_queue_and_freeing_space_resumes_it() {
    let Some(mount) = common::Tmpfs::mount("full-disk") else {
        return;
    };
    let c = reqwest::Client::new();
    let server = mount.server("2");
    let id = common::submit(&c, &server, json!({"worlds": ["easy", "medium"], "planners": ["astar", "psofs"], "runs": 15, "seed": 8})).await;
    // The runs' trajectories fill the 3 MB by themselves.
    let start = std::time::Instant::now();
    loop {
        let r = c.get(server.url("/readyz")).send().await.unwrap();
        if r.status() == 503 {
            break;
        }
        let v = progress(&c, &server, &id).await;
        assert!(
            (v["status"] == "running" || v["status"] == "queued")
                && start.elapsed() < Duration::from_secs(120),
            "writes never failed: {v}"
        );
        tokio::time::sleep(Duration::from_millis(100)).await;
    }
    // Not ready from the free-space minimum first; the workers go on storing
    // the runs they hold until the disk itself refuses one.
    let metrics = loop {
        let metrics = common::metrics(&c, &server.http).await;
        if metrics.contains("pathlab_store_writable 0") {
            break metrics;
        }
        assert!(
            start.elapsed() < Duration::from_secs(120),
            "writes never failed: {metrics}"
        );
        tokio::time::sleep(Duration::from_millis(100)).await;
    };
    assert!(
        !metrics.contains("pathlab_store_write_failures_total 0\n"),
        "{metrics}"
    );
    let stalled = progress(&c, &server, &id).await;
    tokio::time::sleep(Duration::from_secs(2)).await;
    // Free space: grow the filesystem (tmpfs resizes in place).
    mount.grow("64m");
    let v = wait_done(&c, &server, &id, 60).await;
    eprintln!(
        "writes failed at {}/60 runs; resumed by itself after space was freed",
        stalled["progress"]["done"]
    );
    assert_eq!(v["status"], "done");
    assert_eq!(
        v["progress"],
        json!({"planned": 60, "done": 60, "failed": 0})
    );
    let start = std::time::Instant::now();
    while c.get(server.url("/readyz")).send().await.unwrap().status() != 200 {
        assert!(
            start.elapsed() < Duration::from_secs(30),
            "never ready again"
        );
        tokio::time::sleep(Duration::from_millis(100)).await;
    }
    assert!(server.logged("the store took it again") || server.logged("takes writes again"));
    let runs: Value = common::get_json(
        &c,
        &server.url(&format!("/v1/experiments/{id}/runs?limit=1000")),
    )
    .await;
    let stored: Vec<RunRecord> = runs["runs"]
        .as_array()
        .unwrap()
        .iter()
        .map(|r| serde_json::from_value(r.clone()).unwrap())
        .collect();
    let experiment = Experiment {
        worlds: vec![
            pathlab_core::world::builtin("easy").unwrap(),
            pathlab_core::world::builtin("medium").unwrap(),
        ],
        planners: vec!["astar".into(), "psofs".into()],
        runs: 15,
        seed: 8,
        seeds: Vec::new(),
        params: Params::default(),
    };
    common::assert_same_as_library(stored, &experiment, false);
    drop(server);
}

/// A full disk with an idle worker: every submission fails, and `/readyz` says
/// so after each, although the idle worker's empty claims still commit (they
/// once made the store look writable again every 500 ms).
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn readiness_follows_writes_that_wrote_not_empty_commits() {
    let Some(mount) = common::Tmpfs::mount("full-disk-idle") else {
        return;
    };
    let c = reqwest::Client::new();
    let server = mount.server("1");
    assert_eq!(
        c.get(server.url("/readyz")).send().await.unwrap().status(),
        200
    );
    // Fill what is left of the 3 MB.
    {
        use std::io::Write;
        let mut filler = std::fs::File::create(mount.0.join("filler")).unwrap();
        let block = vec![0u8; 64 * 1024];
        while filler.write_all(&block).is_ok() {}
        let one = [0u8; 1];
        while filler.write_all(&one).is_ok() {}
    }
    let submission = json!({"worlds": ["easy", "medium", "hard"],
                            "planners": ["astar", "psofs", "psod"], "runs": 100});
    for i in 0..7 {
        let r = c
            .post(server.url("/v1/experiments"))
            .json(&submission)
            .send()
            .await
            .unwrap();
        assert_eq!(
            r.status(),
            507,
            "submission {i}: {}",
            r.text().await.unwrap()
        );
        // Longer than the idle worker's 500 ms between claims.
        tokio::time::sleep(Duration::from_millis(700)).await;
        let ready = c.get(server.url("/readyz")).send().await.unwrap();
        assert_eq!(ready.status(), 503, "after failed submission {i}");
    }
    // Space again: ready again, by the probe alone.
    std::fs::remove_file(mount.0.join("filler")).unwrap();
    let start = std::time::Instant::now();
    while c.get(server.url("/readyz")).send().await.unwrap().status() != 200 {
        assert!(
            start.elapsed() < Duration::from_secs(30),
            "never ready again"
        );
        tokio::time::sleep(Duration::from_millis(100)).await;
    }
    let r = c
        .post(server.url("/v1/experiments"))
        .json(&submission)
        .send()
        .await
        .unwrap();
    assert_eq!(r.status(), 202);
    drop(server);
}

/// Readiness over HTTP and gRPC health, asked together: (HTTP status, gRPC
/// serving status).
async fn readiness(c: &reqwest::Client, s: &Server) -> (u16, i32) {
    use tonic_health::pb::health_client::HealthClient;
    use tonic_health::pb::HealthCheckRequest;
    let http = c
        .get(s.url("/readyz"))
        .send()
        .await
        .unwrap()
        .status()
        .as_u16();
    let channel = tonic::transport::Channel::from_shared(s.grpc.clone())
        .unwrap()
        .connect()
        .await
        .unwrap();
    let grpc = HealthClient::new(channel)
        .check(HealthCheckRequest {
            service: "pathlab.v1.Experiments".into(),
        })
        .await
        .unwrap()
        .into_inner()
        .status;
    (http, grpc)
}

/// The operator's case from the issue: SQLite on a 3 MB filesystem, six of
/// the paper's 180-run experiments submitted at once. While the disk is full
/// (under its free-space minimum, then writes failing), every sample of
/// `/readyz` is 503 and gRPC health NOT_SERVING, and a new experiment is
/// refused 507 with the free space named; once the filesystem grows, the same
/// process is ready again and every accepted run is stored, none failed.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_full_disk_is_not_ready_until_space_returns() {
    use tonic_health::pb::health_check_response::ServingStatus;
    let Some(mount) = common::Tmpfs::mount("full-disk-ready") else {
        return;
    };
    let c = reqwest::Client::new();
    let server = mount.server("2");
    let pid = server.pid();
    assert_eq!(
        readiness(&c, &server).await,
        (200, ServingStatus::Serving as i32)
    );
    let paper = |seed: u64| {
        json!({"worlds": ["easy", "medium", "hard"], "planners": ["psofs", "psoa", "psod"],
               "runs": 20, "seed": seed})
    };
    let mut accepted = Vec::new();
    for seed in 1..=6 {
        let r = c
            .post(server.url("/v1/experiments"))
            .json(&paper(seed))
            .send()
            .await
            .unwrap();
        match r.status().as_u16() {
            202 => accepted.push(
                r.json::<Value>().await.unwrap()["id"]
                    .as_str()
                    .unwrap()
                    .to_string(),
            ),
            507 => break,
            s => panic!("submission {seed}: {s} {}", r.text().await.unwrap()),
        }
    }
    assert!(!accepted.is_empty());
    // The runs fill the 3 MB.
    let start = std::time::Instant::now();
    while readiness(&c, &server).await.0 != 503 {
        assert!(start.elapsed() < Duration::from_secs(300), "never full");
        tokio::time::sleep(Duration::from_millis(100)).await;
    }
    // Full: every sample not ready, by both transports, for 5 s.
    let mut samples = 0;
    let sampling = std::time::Instant::now();
    while sampling.elapsed() < Duration::from_secs(5) {
        assert_eq!(
            readiness(&c, &server).await,
            (503, ServingStatus::NotServing as i32),
            "sample {samples} while full"
        );
        samples += 1;
        tokio::time::sleep(Duration::from_millis(100)).await;
    }
    let r = c
        .post(server.url("/v1/experiments"))
        .json(&paper(7))
        .send()
        .await
        .unwrap();
    assert_eq!(r.status(), 507);
    let refused: Value = r.json().await.unwrap();
    assert_eq!(refused["error"]["code"], "insufficient_storage");
    let message = refused["error"]["message"].as_str().unwrap();
    assert!(
        message.contains("bytes free") && message.contains("--min-free-disk"),
        "{message}"
    );
    let why = c.get(server.url("/readyz")).send().await.unwrap();
    let why: Value = why.json().await.unwrap();
    eprintln!(
        "full after {:.1} s: {samples} samples all not ready; /readyz says {}",
        start.elapsed().as_secs_f64(),
        why["error"]["message"]
    );
    // Space again: ready with no restart, and every accepted run stored.
    mount.grow("256m");
    let again = std::time::Instant::now();
    while readiness(&c, &server).await != (200, ServingStatus::Serving as i32) {
        assert!(
            again.elapsed() < Duration::from_secs(30),
            "never ready again"
        );
        tokio::time::sleep(Duration::from_millis(100)).await;
    }
    for id in &accepted {
        let v = wait_done(&c, &server, id, 180).await;
        assert_eq!(v["status"], "done", "{v}");
        assert_eq!(
            v["progress"],
            json!({"planned": 180, "done": 180, "failed": 0})
        );
    }
    assert_eq!(server.pid(), pid);
    eprintln!(
        "{} experiments of 180 runs, all stored once space returned",
        accepted.len()
    );
    drop(server);
}

/// SIGTERM with a request stuck in flight (its body never arrives) and runs
/// executing: the process is gone soon after `--shutdown-grace`, not held open
/// by the request (it once waited for it forever), and the runs it cut off are
/// run again by the next start, each stored once.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn shutdown_is_bounded_by_the_grace_with_a_request_stuck_in_flight() {
    use std::io::Write;
    let dir = common::scratch("bounded-shutdown");
    let db = dir.join("pathlab.db").display().to_string();
    let c = reqwest::Client::new();
    let server = Server::start(&db, &["--workers", "2", "--shutdown-grace", "1"]);
    let id = common::submit(
        &c,
        &server,
        json!({"worlds": ["easy", "medium"], "planners": ["psofs"], "runs": 20, "seed": 5}),
    )
    .await;
    wait_done(&c, &server, &id, 1).await;
    let addr = server.http.trim_start_matches("http://").to_string();
    let mut stuck = std::net::TcpStream::connect(&addr).unwrap();
    stuck
        .write_all(
            b"POST /v1/worlds HTTP/1.1\r\nHost: pathlab\r\nContent-Type: application/json\r\n\
              Content-Length: 100000\r\n\r\n{\"name\": ",
        )
        .unwrap();
    tokio::time::sleep(Duration::from_millis(300)).await;
    let log = server.log.clone();
    let exited =
        tokio::task::spawn_blocking(move || server.terminate_within(Duration::from_secs(20)))
            .await
            .unwrap();
    let code = exited.unwrap();
    assert_eq!(code, Some(0), "{:?}", log.lock().unwrap());
    assert!(
        log.lock().unwrap().iter().any(|l| l.contains("cut off")),
        "the cut-off is logged: {:?}",
        log.lock().unwrap()
    );
    drop(stuck);
    // The next start runs what was cut off; every run is stored once.
    let server = Server::start(&db, &["--workers", "2"]);
    let v = wait_done(&c, &server, &id, 40).await;
    assert_eq!(
        v["progress"],
        json!({"planned": 40, "done": 40, "failed": 0})
    );
    let _ = std::fs::remove_dir_all(dir);
}

/// A run that takes its process down with it (here: SIGKILL while it executes,
/// as an OOM kill or an abort would) still runs out of attempts on SQLite: each
/// restart counts the attempt it started, and the start after the last one
/// ends it `failed` instead of running it forever.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_run_that_kills_its_process_every_time_ends_failed_after_its_attempts() {
    use sqlx::Connection;
    let dir = common::scratch("crashing-run");
    let file = dir.join("q.db");
    let db = file.to_str().unwrap().to_string();
    let args = ["--workers", "1", "--max-attempts", "3"];
    let c = reqwest::Client::new();
    let mut server = Server::start(&db, &args);
    // One run slow enough to be caught executing (the largest swarm allowed).
    let spec = json!({"worlds": ["hard"], "planners": ["psofs"], "runs": 1, "seed": 1,
                      "params": {"planner": {"population": 1000, "iterations": 1000}}});
    let id = common::submit(&c, &server, spec).await;
    // Read beside the server (WAL lets a reader in; the server's flock is advisory).
    let read = sqlx::sqlite::SqliteConnectOptions::new()
        .filename(&file)
        .read_only(true);
    for attempt in 1..=3i64 {
        let mut seen = None;
        for _ in 0..600 {
            let mut conn = sqlx::SqliteConnection::connect_with(&read).await.unwrap();
            let row: Option<(String, i64, i64)> =
                sqlx::query_as("SELECT state, started, spent FROM runs")
                    .fetch_optional(&mut conn)
                    .await
                    .unwrap();
            conn.close().await.unwrap();
            if row == Some(("running".into(), 1, attempt)) {
                seen = row;
                break;
            }
            tokio::time::sleep(Duration::from_millis(50)).await;
        }
        assert!(seen.is_some(), "attempt {attempt} never started");
        server.kill();
        server = Server::start(&db, &args);
    }
    // The start after the third crash gives up on it.
    let v = wait_finished(&c, &server, &id).await;
    assert_eq!(v["status"], "failed", "{v}");
    assert_eq!(v["progress"], json!({"planned": 1, "done": 0, "failed": 1}));
    assert!(
        v.to_string().contains("gave up after 3 attempts"),
        "the run's error says why: {v}"
    );
}

async fn wait_finished(c: &reqwest::Client, s: &Server, id: &str) -> Value {
    for _ in 0..200 {
        let v = progress(c, s, id).await;
        if v["status"] != "running" && v["status"] != "queued" {
            return v;
        }
        tokio::time::sleep(Duration::from_millis(100)).await;
    }
    panic!("experiment {id} never finished");
}
