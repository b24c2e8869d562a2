//! Durability of the job queue: a server killed with SIGKILL in the middle of an
//! experiment, restarted on the same database, then stopped with SIGTERM and
//! restarted again, finishes with exactly the planned runs, none twice, each equal
//! to the library's run of the same identity.

mod common;

use common::Server;
use pathlab::experiment::Experiment;
use pathlab::run::{Params, RunRecord};
use serde_json::{json, Value};
use std::collections::HashSet;
use std::time::Duration;

async fn progress(c: &reqwest::Client, s: &Server, id: &str) -> Value {
    c.get(s.url(&format!("/v1/experiments/{id}")))
        .send()
        .await
        .unwrap()
        .json()
        .await
        .unwrap()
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
async fn sigkill_and_sigterm_lose_and_repeat_nothing() {
    let dir = common::scratch("durability");
    let db = dir.join("pathlab.db").display().to_string();
    let c = reqwest::Client::new();
    let planned = 2 * 2 * 6;

    let first = Server::start(&db, &["--workers", "2"]);
    let r = c
        .post(first.url("/v1/experiments"))
        .json(&json!({"worlds": ["easy", "medium"], "planners": ["astar", "psofs"], "runs": 6, "seed": 3}))
        .send()
        .await
        .unwrap();
    assert_eq!(r.status(), 202);
    let id = r.json::<Value>().await.unwrap()["id"]
        .as_str()
        .unwrap()
        .to_string();
    let at_kill = wait_done(&c, &first, &id, 3).await;
    first.kill();
    let done_at_kill = at_kill["progress"]["done"].as_u64().unwrap();
    assert!(done_at_kill < planned, "killed too late: {at_kill}");

    // Restart on the same file: stored runs are kept, claimed ones run again.
    let second = Server::start(&db, &["--workers", "2"]);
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

    let third = Server::start(&db, &["--workers", "2"]);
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
        let page: Value = c
            .get(third.url(&format!(
                "/v1/experiments/{id}/runs?include=trajectory&limit=7{after}"
            )))
            .send()
            .await
            .unwrap()
            .json()
            .await
            .unwrap();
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
            pathlab::world::builtin("easy").unwrap(),
            pathlab::world::builtin("medium").unwrap(),
        ],
        planners: vec!["astar".into(), "psofs".into()],
        runs: 6,
        seed: 3,
        params: Params::default(),
    };
    let mut library = experiment.run(2, |_| {}).unwrap();
    let key = |r: &RunRecord| (r.world.clone(), r.planner.clone(), r.run_index);
    library.sort_by_key(key);
    stored.sort_by_key(key);
    for r in library.iter_mut().chain(stored.iter_mut()) {
        r.wall_ms = 0.0;
    }
    assert_eq!(stored, library);
    drop(third);
    let _ = std::fs::remove_dir_all(dir);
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
