//! The REST API on a real socket: the `pathlab serve` binary driven with reqwest.
//! Results read back over HTTP are checked against the library's own computation.

use crate::common;

use crate::common::Server;
use pathlab_core::experiment::{pareto_fronts, ttests, Experiment, MetricSet};
use pathlab_core::import::sdf::{import_sdf, SdfOptions};
use pathlab_core::run::{Params, RunRecord};
use pathlab_core::world::World;
use reqwest::StatusCode;
use serde_json::{json, Value};
use tokio_stream::StreamExt;

/// A small Gazebo world written for these tests: a 6 m room, two wooden crates.
pub const LAB_SDF: &str = r#"<?xml version="1.0"?>
<sdf version="1.6">
  <world name="lab">
    <model name="ground_plane"><link name="link"><collision name="c">
      <geometry><plane><normal>0 0 1</normal><size>100 100</size></plane></geometry>
    </collision></link></model>
    <model name="wall_north"><pose>0 3 0.25 0 0 0</pose><link name="link">
      <collision name="c"><geometry><box><size>6.2 0.1 0.5</size></box></geometry></collision>
    </link></model>
    <model name="wall_south"><pose>0 -3 0.25 0 0 0</pose><link name="link">
      <collision name="c"><geometry><box><size>6.2 0.1 0.5</size></box></geometry></collision>
    </link></model>
    <model name="wall_east"><pose>3 0 0.25 0 0 1.5707963267948966</pose><link name="link">
      <collision name="c"><geometry><box><size>6.2 0.1 0.5</size></box></geometry></collision>
    </link></model>
    <model name="wall_west"><pose>-3 0 0.25 0 0 1.5707963267948966</pose><link name="link">
      <collision name="c"><geometry><box><size>6.2 0.1 0.5</size></box></geometry></collision>
    </link></model>
    <model name="crate_1"><pose>-0.6 0.5 0.25 0 0 0.3</pose><link name="link">
      <collision name="c"><geometry><box><size>0.8 0.5 0.5</size></box></geometry></collision>
      <visual name="v"><geometry><box><size>0.8 0.5 0.5</size></box></geometry>
        <material><script><name>Gazebo/Wood</name></script></material></visual>
    </link></model>
    <model name="crate_2"><pose>0.9 -0.6 0.25 0 0 -0.4</pose><link name="link">
      <collision name="c"><geometry><box><size>0.6 0.6 0.5</size></box></geometry></collision>
      <visual name="v"><geometry><box><size>0.6 0.6 0.5</size></box></geometry>
        <material><script><name>Gazebo/Wood</name></script></material></visual>
    </link></model>
  </world>
</sdf>
"#;

/// Submits `spec` and follows its event stream to the end; returns its id.
async fn submit_and_finish(c: &reqwest::Client, server: &Server, spec: Value) -> String {
    let id = common::submit(c, server, spec).await;
    read_events(
        c.get(server.url(&format!("/v1/experiments/{id}/events")))
            .send()
            .await
            .unwrap(),
    )
    .await;
    id
}

/// Reads a server-sent-events stream to its `end` event; returns every event's data.
async fn read_events(response: reqwest::Response) -> Vec<(String, Value)> {
    let mut stream = response.bytes_stream();
    let mut buffer = String::new();
    let mut events = Vec::new();
    while let Some(chunk) = stream.next().await {
        buffer.push_str(std::str::from_utf8(&chunk.unwrap()).unwrap());
        while let Some(end) = buffer.find("\n\n") {
            let block: String = buffer.drain(..end + 2).collect();
            let mut name = String::from("message");
            let mut data = String::new();
            for line in block.lines() {
                if let Some(v) = line.strip_prefix("event:") {
                    name = v.trim().to_string();
                } else if let Some(v) = line.strip_prefix("data:") {
                    data.push_str(v.trim());
                }
            }
            if data.is_empty() {
                continue; // keep-alive comment
            }
            let done = name == "end";
            events.push((name, serde_json::from_str(&data).unwrap()));
            if done {
                return events;
            }
        }
    }
    events
}

/// Every stored run of an experiment, through the paged listing.
async fn all_runs(c: &reqwest::Client, s: &Server, id: &str, extra: &str) -> Vec<RunRecord> {
    let mut out = Vec::new();
    let mut cursor: Option<String> = None;
    loop {
        let mut url = s.url(&format!("/v1/experiments/{id}/runs?limit=5{extra}"));
        if let Some(c) = &cursor {
            url.push_str(&format!("&cursor={c}"));
        }
        let page: Value = common::get_json(c, &url).await;
        for r in page["runs"].as_array().unwrap() {
            out.push(serde_json::from_value(r.clone()).unwrap());
        }
        match page["next"].as_str() {
            Some(n) => cursor = Some(n.to_string()),
            None => break,
        }
    }
    out
}

fn without_timing(mut runs: Vec<RunRecord>) -> Vec<RunRecord> {
    runs.iter_mut().for_each(|r| r.wall_ms = 0.0);
    runs
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn sdf_world_experiment_and_summaries_match_the_library() {
    sdf_world_experiment_and_summaries_match_the_library_on("sqlite::memory:").await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn sdf_world_experiment_and_summaries_match_the_library_on_postgres() {
    let Some(pg) = common::postgres::Postgres::start("sdf_world_experiment_and_summaries_match")
    else {
        return;
    };
    sdf_world_experiment_and_summaries_match_the_library_on(&pg.url()).await;
}

async fn sdf_world_experiment_and_summaries_match_the_library_on(db: &str) {
    let server = Server::start(db, &["--workers", "2"]);
    let c = reqwest::Client::new();

    // An SDF world, imported by the server exactly as by the library.
    let r = c
        .post(server.url("/v1/worlds?start=-2,-2&goal=2,2"))
        .header("content-type", "application/xml")
        .body(LAB_SDF)
        .send()
        .await
        .unwrap();
    assert_eq!(r.status(), StatusCode::CREATED);
    assert_eq!(r.headers()["location"], "/v1/worlds/lab");
    let body: Value = r.json().await.unwrap();
    assert_eq!(body["id"], "lab");
    let lab: World = serde_json::from_value(body["world"].clone()).unwrap();
    let expected = import_sdf(
        LAB_SDF,
        &SdfOptions {
            start: Some([-2.0, -2.0]),
            goal: Some([2.0, 2.0]),
            ..SdfOptions::default()
        },
    )
    .unwrap();
    assert_eq!(lab, expected);
    assert_eq!((lab.obstacles.len(), lab.walls.len()), (2, 4));
    // Posting the same world again changes nothing.
    let again = c
        .post(server.url("/v1/worlds?start=-2,-2&goal=2,2"))
        .header("content-type", "application/xml")
        .body(LAB_SDF)
        .send()
        .await
        .unwrap();
    assert_eq!(again.status(), StatusCode::OK);
    let listed: Value = common::get_json(&c, &server.url("/v1/worlds")).await;
    let ids: Vec<&str> = listed["worlds"]
        .as_array()
        .unwrap()
        .iter()
        .map(|w| w["id"].as_str().unwrap())
        .collect();
    assert_eq!(ids, ["easy", "medium", "hard", "lab"]);
    // Paged like the other listings: built-in worlds first, then stored ones.
    let mut pages = Vec::new();
    let mut cursor: Option<String> = None;
    loop {
        let mut url = server.url("/v1/worlds?limit=2");
        if let Some(c) = &cursor {
            url.push_str(&format!("&cursor={c}"));
        }
        let page: Value = common::get_json(&c, &url).await;
        let ids: Vec<String> = page["worlds"]
            .as_array()
            .unwrap()
            .iter()
            .map(|w| w["id"].as_str().unwrap().to_string())
            .collect();
        pages.push(ids);
        match page["next"].as_str() {
            Some(n) => cursor = Some(n.to_string()),
            None => break,
        }
    }
    assert_eq!(pages, [vec!["easy", "medium"], vec!["hard", "lab"]]);
    let r = c
        .get(server.url("/v1/worlds?limit=0"))
        .send()
        .await
        .unwrap();
    assert_eq!(r.status(), StatusCode::BAD_REQUEST);

    // A small experiment, watched to the end over server-sent events.
    let spec =
        json!({"worlds": ["lab", "easy"], "planners": ["psofs", "astar"], "runs": 3, "seed": 7});
    let r = c
        .post(server.url("/v1/experiments"))
        .json(&spec)
        .send()
        .await
        .unwrap();
    assert_eq!(r.status(), StatusCode::ACCEPTED);
    let location = r.headers()["location"].to_str().unwrap().to_string();
    let body: Value = r.json().await.unwrap();
    let id = body["id"].as_str().unwrap().to_string();
    assert_eq!(location, format!("/v1/experiments/{id}"));
    assert!(["queued", "running"].contains(&body["status"].as_str().unwrap()));
    let events = read_events(
        c.get(server.url(&format!("/v1/experiments/{id}/events")))
            .send()
            .await
            .unwrap(),
    )
    .await;
    let (last_name, last) = events.last().unwrap();
    assert_eq!(last_name, "end");
    assert_eq!(last["status"], "done");
    assert_eq!(
        last["progress"],
        json!({"planned": 12, "done": 12, "failed": 0})
    );
    let done: Vec<u64> = events
        .iter()
        .map(|(_, e)| e["progress"]["done"].as_u64().unwrap())
        .collect();
    assert!(
        done.windows(2).all(|w| w[0] < w[1]),
        "progress only grows: {done:?}"
    );
    // Each event is the id, status and counts, not the whole experiment.
    for (_, e) in &events {
        let keys: Vec<&str> = e.as_object().unwrap().keys().map(|k| k.as_str()).collect();
        assert_eq!(keys, ["id", "progress", "status"], "{e}");
        assert_eq!(e["id"], id.as_str());
        assert!(
            e.to_string().len() < 120,
            "{} bytes: {e}",
            e.to_string().len()
        );
    }
    let status: Value = common::get_json(&c, &server.url(&location)).await;
    assert_eq!(status["spec"]["worlds"], json!(["lab", "easy"]));
    assert_eq!(status["spec"]["runs"], 3);
    assert!(status["created_at"].as_str().unwrap().ends_with('Z'));

    // The stored runs are the library's runs.
    let stored = without_timing(all_runs(&c, &server, &id, "").await);
    assert_eq!(stored.len(), 12);
    let experiment = Experiment {
        worlds: vec![lab.clone(), pathlab_core::world::builtin("easy").unwrap()],
        planners: vec!["psofs".into(), "astar".into()],
        runs: 3,
        seed: 7,
        seeds: Vec::new(),
        params: Params::default(),
    };
    let mut library = without_timing(experiment.run(2, |_| {}).unwrap());
    library.iter_mut().for_each(|r| r.trajectory.clear());
    assert_eq!(stored, library);
    let filtered = all_runs(&c, &server, &id, "&world=lab&planner=astar").await;
    assert_eq!(filtered.len(), 3);
    assert!(filtered
        .iter()
        .all(|r| r.world == "lab" && r.planner == "astar"));
    let with_trajectory = all_runs(&c, &server, &id, "&include=trajectory").await;
    assert!(with_trajectory.iter().all(|r| !r.trajectory.is_empty()));

    // Pareto fronts and t-tests equal the library's on the stored runs.
    for (set, name) in [(MetricSet::Paper, "paper"), (MetricSet::Exact, "exact")] {
        let p: Value = common::get_json(
            &c,
            &server.url(&format!("/v1/experiments/{id}/pareto?metrics={name}")),
        )
        .await;
        assert_eq!(p["metrics"], name);
        assert_eq!(
            p["fronts"],
            serde_json::to_value(pareto_fronts(&stored, set)).unwrap()
        );
        assert_eq!(p["fronts"].as_array().unwrap().len(), 4);
        let t: Value = common::get_json(
            &c,
            &server.url(&format!(
                "/v1/experiments/{id}/ttests?metrics={name}&reference=astar"
            )),
        )
        .await;
        assert_eq!(
            t,
            serde_json::to_value(ttests(&stored, set, "astar", 0.05)).unwrap()
        );
        assert_eq!(t["rows"].as_array().unwrap().len(), 2 * 3);
    }
    let t: Value = common::get_json(&c, &server.url(&format!("/v1/experiments/{id}/ttests"))).await;
    assert_eq!(t["reference"], "psofs");
    assert_eq!(t["metrics"], "paper");

    // CSV: a header and one line per run.
    let csv = common::get_text(&c, &server.url(&format!("/v1/experiments/{id}/runs.csv"))).await;
    let lines: Vec<&str> = csv.lines().collect();
    assert_eq!(lines.len(), 13);
    assert!(lines[0].starts_with("world,planner,run_index,seed,outcome,"));
    assert!(lines[1].starts_with("lab,psofs,0,7,"));

    // One synchronous run is the same run as the experiment's.
    let planned: RunRecord = c
        .post(server.url("/v1/plan"))
        .json(&json!({"world": "lab", "planner": "astar", "seed": 7, "run_index": 1, "trajectory": false}))
        .send()
        .await
        .unwrap()
        .json()
        .await
        .unwrap();
    let stored_run = stored
        .iter()
        .find(|r| r.world == "lab" && r.planner == "astar" && r.run_index == 1)
        .unwrap();
    assert_eq!(&without_timing(vec![planned.clone()])[0], stored_run);
    // An inline world with another goal.
    let inline: RunRecord = c
        .post(server.url("/v1/plan"))
        .json(&json!({"world": lab, "planner": "fringe", "goal": [2.0, -2.0]}))
        .send()
        .await
        .unwrap()
        .json()
        .await
        .unwrap();
    assert_eq!(inline.outcome.name(), "reached");
    assert!(!inline.trajectory.is_empty());
    let end = *inline.path.last().unwrap();
    assert!((end[0] - 2.0).abs() < 0.2 && (end[1] + 2.0).abs() < 0.2);

    // Evaluate scores a path with both metric sets, as the library does.
    let m: Value = c
        .post(server.url("/v1/evaluate"))
        .json(&json!({"world": "lab", "path": planned.path}))
        .send()
        .await
        .unwrap()
        .json()
        .await
        .unwrap();
    let expected = pathlab_core::metrics::evaluate(&lab, &planned.path).unwrap();
    assert_eq!(m, serde_json::to_value(expected).unwrap());

    let health = c.get(server.url("/healthz")).send().await.unwrap();
    assert_eq!(health.status(), StatusCode::OK);
    let ready = c.get(server.url("/readyz")).send().await.unwrap();
    assert_eq!(ready.status(), StatusCode::OK);
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn the_real_gazebo_world_uploads_as_the_importer_reads_it() {
    let Some(path) = common::shared_data("gazebo/hard_10x10_wall_world.world") else {
        return;
    };
    let text = std::fs::read_to_string(path).unwrap();
    let server = Server::start("sqlite::memory:", &[]);
    let r = reqwest::Client::new()
        .post(server.url("/v1/worlds?name=hard-sdf"))
        .header("content-type", "application/xml")
        .body(text.clone())
        .send()
        .await
        .unwrap();
    assert_eq!(r.status(), StatusCode::CREATED);
    let body: Value = r.json().await.unwrap();
    let expected = import_sdf(
        &text,
        &SdfOptions {
            name: Some("hard-sdf".into()),
            ..SdfOptions::default()
        },
    )
    .unwrap();
    assert_eq!(body["world"], serde_json::to_value(expected).unwrap());
    assert_eq!(body["world"]["obstacles"].as_array().unwrap().len(), 14);
}

/// One bad request and what the server must answer.
struct Bad {
    method: &'static str,
    path: String,
    content_type: Option<&'static str>,
    body: String,
    token: Option<&'static str>,
    status: u16,
    code: &'static str,
    needle: &'static str,
}

fn bad(method: &'static str, path: &str, body: &str, status: u16, needle: &'static str) -> Bad {
    let code = match status {
        400 => "bad_request",
        401 => "unauthorized",
        404 => "not_found",
        405 => "method_not_allowed",
        409 => "conflict",
        413 => "too_large",
        415 => "unsupported_media_type",
        422 => "invalid",
        429 => "queue_full",
        _ => panic!("no code for {status}"),
    };
    Bad {
        method,
        path: path.to_string(),
        content_type: Some("application/json"),
        body: body.to_string(),
        token: Some("s3cret"),
        status,
        code,
        needle,
    }
}

fn world_json(start: [f64; 2], obstacles: usize) -> String {
    let boxes: Vec<Value> = (0..obstacles)
        .map(|i| json!({"center": [-4.0 + (i % 80) as f64 * 0.1, -4.0 + (i / 80) as f64 * 0.05], "size": [0.01, 0.01]}))
        .collect();
    json!({"name": "room", "bounds": {"min": [-5, -5], "max": [5, 5]}, "start": start,
           "goal": [4, 4], "obstacles": boxes, "walls": [{"center": [0, 0], "size": [1, 1]}]})
    .to_string()
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn bad_requests_get_clear_errors_and_change_nothing() {
    bad_requests_get_clear_errors_and_change_nothing_on("sqlite::memory:").await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn bad_requests_get_clear_errors_and_change_nothing_on_postgres() {
    let Some(pg) = common::postgres::Postgres::start("bad-requests") else {
        return;
    };
    bad_requests_get_clear_errors_and_change_nothing_on(&pg.url()).await;
}

async fn bad_requests_get_clear_errors_and_change_nothing_on(db: &str) {
    let server = Server::start(db, &["--token", "s3cret", "--max-queued-runs", "50"]);
    let c = reqwest::Client::new();
    let auth = |rb: reqwest::RequestBuilder| rb.bearer_auth("s3cret");
    // One finished experiment to aim at.
    let r = auth(c.post(server.url("/v1/experiments")))
        .json(&json!({"worlds": ["easy"], "planners": ["astar"], "runs": 1}))
        .send()
        .await
        .unwrap();
    assert_eq!(r.status(), StatusCode::ACCEPTED);
    let id = r.json::<Value>().await.unwrap()["id"]
        .as_str()
        .unwrap()
        .to_string();
    read_events(
        c.get(server.url(&format!("/v1/experiments/{id}/events")))
            .send()
            .await
            .unwrap(),
    )
    .await;
    let before = snapshot(c.clone(), server.http.clone()).await;

    let exp = |body: &str| bad("POST", "/v1/experiments", body, 422, "");
    let mut cases = vec![
        Bad {
            token: None,
            ..bad(
                "POST",
                "/v1/experiments",
                r#"{"worlds":["easy"],"planners":["astar"]}"#,
                401,
                "bearer token",
            )
        },
        Bad {
            token: Some("wrong"),
            ..bad(
                "POST",
                "/v1/worlds",
                &world_json([0.0, 0.0], 1),
                401,
                "token is wrong",
            )
        },
        Bad {
            token: None,
            ..bad(
                "POST",
                &format!("/v1/experiments/{id}/cancel"),
                "",
                401,
                "bearer token",
            )
        },
        bad(
            "POST",
            "/v1/experiments",
            r#"{"worlds": ["easy"], "planners": ["#,
            400,
            "malformed JSON",
        ),
        bad(
            "POST",
            "/v1/experiments",
            r#"{"worlds":["easy"],"planners":["astar"],"runs":NaN}"#,
            400,
            "malformed JSON",
        ),
        bad(
            "POST",
            "/v1/experiments",
            r#"{"worlds":["easy"],"planners":["astar"]} trailing"#,
            400,
            "malformed JSON",
        ),
        Bad {
            needle: "runs",
            ..exp(r#"{"worlds":["easy"],"planners":["astar"],"runs":"three"}"#)
        },
        Bad {
            needle: "runs",
            ..exp(r#"{"worlds":["easy"],"planners":["astar"],"runs":-1}"#)
        },
        Bad {
            needle: "colour",
            ..exp(r#"{"worlds":["easy"],"planners":["astar"],"colour":"red"}"#)
        },
        Bad {
            needle: "planners",
            ..exp(r#"{"worlds":["easy"]}"#)
        },
        Bad {
            needle: "\"rrt\" is not a planner",
            ..exp(r#"{"worlds":["easy"],"planners":["rrt"]}"#)
        },
        Bad {
            needle: "atlantis",
            ..exp(r#"{"worlds":["atlantis"],"planners":["astar"]}"#)
        },
        Bad {
            needle: "runs must be > 0",
            ..exp(r#"{"worlds":["easy"],"planners":["astar"],"runs":0}"#)
        },
        Bad {
            needle: "the limit per experiment is 10000",
            ..exp(r#"{"worlds":["easy"],"planners":["astar"],"runs":10001}"#)
        },
        Bad {
            needle: "listed twice",
            ..exp(r#"{"worlds":["easy","easy"],"planners":["astar"]}"#)
        },
        Bad {
            needle: "sim.dt",
            ..exp(r#"{"worlds":["easy"],"planners":["astar"],"params":{"sim":{"dt":-1}}}"#)
        },
        Bad {
            needle: "params.sim.warp",
            ..exp(r#"{"worlds":["easy"],"planners":["astar"],"params":{"sim":{"warp":9}}}"#)
        },
        bad(
            "POST",
            "/v1/experiments",
            r#"{"worlds":["easy","medium"],"planners":["astar"],"runs":30}"#,
            429,
            "limit of 50",
        ),
        bad(
            "POST",
            "/v1/worlds",
            &world_json([-4.0, -4.0], 3),
            422,
            "start",
        ),
        bad(
            "POST",
            "/v1/worlds",
            &world_json([0.0, 3.0], 10_001),
            422,
            "10000",
        ),
        bad(
            "POST",
            "/v1/worlds",
            r#"{"name":"w","bounds":{"min":[0,0],"max":[1e999,1]},"start":[0.5,0.5],"goal":[0.6,0.6]}"#,
            400,
            "malformed JSON",
        ),
        bad(
            "POST",
            "/v1/worlds",
            r#"{"name":"w","bounds":{"min":[0,0],"max":[5000,5000]},"start":[1,1],"goal":[2,2]}"#,
            422,
            "the limit is",
        ),
        bad(
            "POST",
            "/v1/worlds",
            r#"{"name":"../etc","bounds":{"min":[0,0],"max":[5,5]},"start":[1,1],"goal":[2,2]}"#,
            422,
            "name",
        ),
        bad(
            "POST",
            "/v1/worlds",
            &world_json([0.0, 3.0], 1).replace("room", "easy"),
            409,
            "built-in",
        ),
        Bad {
            content_type: Some("application/xml"),
            ..bad("POST", "/v1/worlds", "<sdf><world name='w'>", 422, "SDF")
        },
        Bad {
            content_type: Some("application/xml"),
            ..bad("POST", "/v1/worlds?start=1", LAB_SDF, 400, "start")
        },
        Bad {
            content_type: Some("text/plain"),
            ..bad("POST", "/v1/worlds", "hello", 415, "application/json")
        },
        bad(
            "POST",
            "/v1/experiments",
            &format!("{{\"worlds\":[\"{}\"]}}", "x".repeat(3 * 1024 * 1024)),
            413,
            "2097152 bytes",
        ),
        bad(
            "GET",
            "/v1/experiments/0000000000000000",
            "",
            404,
            "no experiment",
        ),
        bad("GET", "/v1/worlds/atlantis", "", 404, "no world"),
        bad("GET", "/v1/nowhere", "", 404, "no route GET /v1/nowhere"),
        bad("PUT", "/v1/worlds", "{}", 405, "PUT"),
        bad(
            "GET",
            &format!("/v1/experiments/{id}/pareto?metrics=fancy"),
            "",
            400,
            "fancy",
        ),
        // A label an external planner could have, but none in this
        // experiment: 422, as a planner that did not run; one no planner
        // could have: 400.
        bad(
            "GET",
            &format!("/v1/experiments/{id}/ttests?reference=rrt"),
            "",
            422,
            "rrt",
        ),
        bad(
            "GET",
            &format!("/v1/experiments/{id}/ttests?reference=r%2Ft"),
            "",
            400,
            "r/t",
        ),
        bad(
            "GET",
            &format!("/v1/experiments/{id}/runs?limit=0"),
            "",
            400,
            "limit",
        ),
        bad(
            "GET",
            &format!("/v1/experiments/{id}/runs?cursor=abc"),
            "",
            400,
            "cursor",
        ),
        bad(
            "GET",
            &format!("/v1/experiments/{id}/runs?color=red"),
            "",
            400,
            "color",
        ),
        bad(
            "POST",
            &format!("/v1/experiments/{id}/cancel"),
            "",
            409,
            "already done",
        ),
        bad(
            "POST",
            "/v1/experiments/nope/cancel",
            "",
            404,
            "no experiment",
        ),
        bad(
            "POST",
            "/v1/plan",
            r#"{"world":"easy","planner":"teleport"}"#,
            422,
            "teleport",
        ),
        bad(
            "POST",
            "/v1/plan",
            r#"{"world":"easy","start":[-5.5,0.5]}"#,
            422,
            "start",
        ),
        bad("POST", "/v1/plan", r#"{"world":42}"#, 422, "world must be"),
        bad(
            "POST",
            "/v1/plan",
            r#"{"world":{"name":"w"}}"#,
            422,
            "bounds",
        ),
        bad(
            "POST",
            "/v1/evaluate",
            r#"{"world":"easy","path":[[0,0]]}"#,
            422,
            "path",
        ),
        bad(
            "POST",
            "/v1/evaluate",
            r#"{"world":"easy","path":[[0,"a"]]}"#,
            422,
            "path[0][1]",
        ),
    ];
    assert!(cases.len() >= 20);
    for case in cases.drain(..) {
        let method = reqwest::Method::from_bytes(case.method.as_bytes()).unwrap();
        let what = format!(
            "{} {} {}",
            case.method,
            case.path,
            &case.body[..case.body.len().min(80)]
        );
        let mut attempts = 0;
        let r = loop {
            let mut rb = c.request(method.clone(), server.url(&case.path));
            if let Some(t) = case.content_type {
                rb = rb.header("content-type", t);
            }
            if let Some(t) = case.token {
                rb = rb.bearer_auth(t);
            }
            match rb.body(case.body.clone()).send().await {
                Ok(r) => break r,
                // An oversized body sent without `Expect: 100-continue`: the
                // server answers 413 from its length at once and closes, and a
                // client still writing may see its pipe break before it reads
                // the answer (a race on the socket, not the server's error; a
                // client that asks first never writes, see
                // bodies_declared_over_the_limit_are_refused_before_they_are_read).
                // Sent again, it gets through.
                Err(e) if case.status == 413 && attempts < 10 => {
                    attempts += 1;
                    eprintln!("{what}: {e}; sending again");
                }
                Err(e) => panic!("{what}: {e}"),
            }
        };
        assert_eq!(r.status().as_u16(), case.status, "{what}");
        let body: Value = r.json().await.unwrap_or_else(|e| panic!("{what}: {e}"));
        assert_eq!(body["error"]["code"], case.code, "{what}: {body}");
        let message = body["error"]["message"].as_str().unwrap();
        eprintln!("{} -> {message}", case.status);
        assert!(
            message.contains(case.needle),
            "{what}: {message:?} lacks {:?}",
            case.needle
        );
    }
    // Nothing changed, and the server is well.
    assert_eq!(snapshot(c.clone(), server.http.clone()).await, before);
    assert_eq!(
        c.get(server.url("/healthz")).send().await.unwrap().status(),
        StatusCode::OK
    );
    let r = auth(c.post(server.url("/v1/evaluate")))
        .json(&json!({"world": "easy", "path": [[-4.5, -4.5], [4.5, 4.5]]}))
        .send()
        .await
        .unwrap();
    assert_eq!(r.status(), StatusCode::OK);
}

/// What is stored: the worlds and experiments lists.
async fn snapshot(c: reqwest::Client, s: String) -> (Value, Value) {
    (
        common::get_json(&c, &format!("{s}/v1/worlds")).await,
        common::get_json(&c, &format!("{s}/v1/experiments")).await,
    )
}

/// Writes `head` on a fresh connection to `server`, then `body` (from another
/// thread, its errors ignored: the server may close while it writes), and
/// reads until the server closes or `until` is in what it sent.
fn raw_exchange(server: &Server, head: &str, body: Vec<u8>, until: &str) -> String {
    use std::io::{Read, Write};
    let addr = server.http.trim_start_matches("http://").to_string();
    let mut stream = std::net::TcpStream::connect(&addr).unwrap();
    stream
        .set_read_timeout(Some(std::time::Duration::from_secs(20)))
        .unwrap();
    stream.write_all(head.as_bytes()).unwrap();
    let mut writer = stream.try_clone().unwrap();
    let sender = std::thread::spawn(move || {
        for chunk in body.chunks(64 * 1024) {
            if writer.write_all(chunk).is_err() {
                return;
            }
        }
    });
    let mut seen = Vec::new();
    let mut buf = [0u8; 8192];
    loop {
        match stream.read(&mut buf) {
            Ok(0) | Err(_) => break,
            Ok(n) => seen.extend_from_slice(&buf[..n]),
        }
        if String::from_utf8_lossy(&seen).contains(until) {
            break;
        }
    }
    let _ = stream.shutdown(std::net::Shutdown::Both);
    let _ = sender.join();
    String::from_utf8_lossy(&seen).into_owned()
}

/// A body declared over the limit is answered 413 before it is read: a client
/// that asks `Expect: 100-continue` gets the 413 and no `100 Continue`, so it
/// never sends the body; a map upload's larger limit still lets one through
/// to `100 Continue`; a chunked body (no length) over the limit is cut off as
/// it streams, with the same 413. Nothing is stored.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn bodies_declared_over_the_limit_are_refused_before_they_are_read() {
    let server = Server::start("sqlite::memory:", &[]);
    let c = reqwest::Client::new();
    let before = snapshot(c.clone(), server.http.clone()).await;
    let three_mib = 3 * 1024 * 1024;
    let expect = |path: &str| {
        format!(
            "POST {path} HTTP/1.1\r\nHost: pathlab\r\nContent-Type: application/json\r\n\
             Content-Length: {three_mib}\r\nExpect: 100-continue\r\n\r\n"
        )
    };
    for path in ["/v1/experiments", "/v1/worlds", "/v1/plan"] {
        // No body sent: the client waits for 100 Continue as curl does.
        let answer = raw_exchange(&server, &expect(path), Vec::new(), "\"}}");
        assert!(
            answer.starts_with("HTTP/1.1 413"),
            "{path}: {}",
            &answer[..answer.len().min(300)]
        );
        assert!(!answer.contains("100 Continue"), "{path}: {answer}");
        assert!(
            answer.contains("Content-Length 3145728")
                && answer.contains("limit of 2097152 bytes")
                && answer.contains("\"too_large\""),
            "{path}: {answer}"
        );
        assert!(
            answer.to_ascii_lowercase().contains("connection: close"),
            "{answer}"
        );
    }
    // Under the map limit (80 MiB): the server asks for the body.
    let answer = raw_exchange(&server, &expect("/v1/maps"), Vec::new(), "100 Continue\r\n");
    assert!(answer.starts_with("HTTP/1.1 100 Continue"), "{answer}");
    // No length: read up to the limit, then the same 413.
    let mut chunked = Vec::new();
    let chunk = vec![b' '; 64 * 1024];
    for _ in 0..48 {
        chunked.extend_from_slice(format!("{:x}\r\n", chunk.len()).as_bytes());
        chunked.extend_from_slice(&chunk);
        chunked.extend_from_slice(b"\r\n");
    }
    chunked.extend_from_slice(b"0\r\n\r\n");
    let answer = raw_exchange(
        &server,
        "POST /v1/experiments HTTP/1.1\r\nHost: pathlab\r\nContent-Type: application/json\r\n\
         Transfer-Encoding: chunked\r\n\r\n",
        chunked,
        "\"}}",
    );
    assert!(answer.starts_with("HTTP/1.1 413"), "{answer}");
    assert!(answer.contains("limit of 2097152 bytes"), "{answer}");
    assert_eq!(snapshot(c.clone(), server.http.clone()).await, before);
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn cancelling_stops_an_experiment() {
    cancelling_stops_an_experiment_on("sqlite::memory:").await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn cancelling_stops_an_experiment_on_postgres() {
    let Some(pg) = common::postgres::Postgres::start("cancelling_stops_an_experiment") else {
        return;
    };
    cancelling_stops_an_experiment_on(&pg.url()).await;
}

async fn cancelling_stops_an_experiment_on(db: &str) {
    let server = Server::start(db, &["--workers", "1"]);
    let c = reqwest::Client::new();
    let r = c
        .post(server.url("/v1/experiments"))
        .json(&json!({"worlds": ["hard"], "planners": ["psod"], "runs": 40}))
        .send()
        .await
        .unwrap();
    let id = r.json::<Value>().await.unwrap()["id"]
        .as_str()
        .unwrap()
        .to_string();
    let r = c
        .post(server.url(&format!("/v1/experiments/{id}/cancel")))
        .send()
        .await
        .unwrap();
    assert_eq!(r.status(), StatusCode::OK);
    let v: Value = r.json().await.unwrap();
    assert_eq!(v["status"], "cancelled");
    // The stream of a cancelled experiment ends at once.
    let events = read_events(
        c.get(server.url(&format!("/v1/experiments/{id}/events")))
            .send()
            .await
            .unwrap(),
    )
    .await;
    assert_eq!(events.len(), 1);
    assert_eq!(events[0].1["status"], "cancelled");
    tokio::time::sleep(std::time::Duration::from_millis(1500)).await;
    let v: Value = common::get_json(&c, &server.url(&format!("/v1/experiments/{id}"))).await;
    assert_eq!(v["status"], "cancelled");
    let done = v["progress"]["done"].as_u64().unwrap();
    assert!(done < 40, "{v}");
    assert_eq!(all_runs(&c, &server, &id, "").await.len() as u64, done);
    let again = c
        .post(server.url(&format!("/v1/experiments/{id}/cancel")))
        .send()
        .await
        .unwrap();
    assert_eq!(again.status(), StatusCode::CONFLICT);
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_server_shutting_down_refuses_new_work() {
    use pathlab::api::{Limits, Service};
    use pathlab::signals::{Shutdown, Signals};
    use pathlab::store::Store;
    let store = Store::open("sqlite::memory:").await.unwrap();
    let (tx, shutdown) = Shutdown::channel();
    let signals = Signals::new(shutdown);
    let service = Service::new(store, signals, Limits::default(), None);
    let listener = tokio::net::TcpListener::bind("127.0.0.1:0").await.unwrap();
    let addr = listener.local_addr().unwrap();
    tokio::spawn(async move {
        axum::serve(listener, pathlab::api::http::router(service))
            .await
            .unwrap()
    });
    let c = reqwest::Client::new();
    let url = |p: &str| format!("http://{addr}{p}");
    assert_eq!(
        c.get(url("/readyz")).send().await.unwrap().status(),
        StatusCode::OK
    );
    tx.send(true).unwrap();
    let r = c
        .post(url("/v1/experiments"))
        .json(&json!({"worlds": ["easy"], "planners": ["astar"]}))
        .send()
        .await
        .unwrap();
    assert_eq!(r.status(), StatusCode::SERVICE_UNAVAILABLE);
    let body: Value = r.json().await.unwrap();
    assert_eq!(body["error"]["code"], "unavailable");
    assert!(body["error"]["message"]
        .as_str()
        .unwrap()
        .contains("shutting down"));
    let ready = c.get(url("/readyz")).send().await.unwrap();
    assert_eq!(ready.status(), StatusCode::SERVICE_UNAVAILABLE);
    assert_eq!(
        c.get(url("/healthz")).send().await.unwrap().status(),
        StatusCode::OK
    );
    assert_eq!(
        c.get(url("/v1/worlds")).send().await.unwrap().status(),
        StatusCode::OK
    );
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn plans_beyond_the_concurrency_limit_get_429() {
    let server = Server::start("sqlite::memory:", &["--max-concurrent-plans", "1"]);
    let c = reqwest::Client::new();
    let body = json!({"world": "hard", "planner": "psod", "trajectory": false});
    // All four in flight at once.
    let sends: Vec<_> = (0..4)
        .map(|_| tokio::spawn(c.post(server.url("/v1/plan")).json(&body).send()))
        .collect();
    let mut statuses = Vec::new();
    for send in sends {
        let r = send.await.unwrap().unwrap();
        let status = r.status().as_u16();
        let retry_after = r.headers().get("retry-after").cloned();
        let v: Value = r.json().await.unwrap();
        if status == 429 {
            assert_eq!(retry_after.unwrap(), "1", "a 429 says when to retry");
            assert_eq!(v["error"]["code"], "queue_full");
            assert!(v["error"]["message"].as_str().unwrap().contains("1 plans"));
        }
        statuses.push(status);
    }
    assert!(
        statuses.contains(&200) && statuses.contains(&429),
        "{statuses:?}"
    );
}

/// Costly anonymous GETs are admitted a bounded number at a time: a paper
/// report computes one at a time (another seed meanwhile gets 429 with
/// Retry-After), identical requests in flight share one computation, and a
/// finished experiment's tables are computed once and then served from the
/// cache. (Every new seed once simulated 891 runs, any number at once.)
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn costly_reads_are_admitted_shared_and_cached() {
    let server = Server::start("sqlite::memory:", &["--workers", "1"]);
    let c = reqwest::Client::new();
    let get = |q: &str| tokio::spawn(c.get(server.url(&format!("/v1/paper?{q}"))).send());
    let (a, b, other) = (
        get("runs=3&seed=11"),
        get("runs=3&seed=11"),
        get("runs=3&seed=12"),
    );
    let (a, b, other) = (
        a.await.unwrap().unwrap(),
        b.await.unwrap().unwrap(),
        other.await.unwrap().unwrap(),
    );
    let statuses = [
        a.status().as_u16(),
        b.status().as_u16(),
        other.status().as_u16(),
    ];
    // Whichever seed went first, the other waited for no permit: 429.
    assert!(statuses.contains(&429), "{statuses:?}");
    let refused = [&a, &b, &other]
        .into_iter()
        .find(|r| r.status() == 429)
        .unwrap();
    assert_eq!(refused.headers()["retry-after"], "1");
    if other.status() == 429 {
        // The two identical ones shared the computation: both answered.
        assert_eq!((statuses[0], statuses[1]), (200, 200));
        let (a, b): (Value, Value) = (a.json().await.unwrap(), b.json().await.unwrap());
        assert_eq!(a, b);
    }
    // Later, both seeds are answered.
    for seed in [11, 12] {
        let r = c
            .get(server.url(&format!("/v1/paper?runs=3&seed={seed}")))
            .send()
            .await
            .unwrap();
        assert_eq!(r.status(), 200, "seed {seed}");
    }
    // A finished experiment's comparison table: computed once, then kept (the
    // same bytes, however many ask at once).
    let id = submit_and_finish(
        &c,
        &server,
        json!({"worlds": ["easy"], "planners": ["astar", "psofs"], "runs": 4}),
    )
    .await;
    let stats_url = server.url(&format!("/v1/experiments/{id}/stats"));
    let asks: Vec<_> = (0..6)
        .map(|_| tokio::spawn(c.get(&stats_url).send()))
        .collect();
    let mut bodies = Vec::new();
    for ask in asks {
        let r = ask.await.unwrap().unwrap();
        assert_eq!(r.status(), 200, "identical requests share one computation");
        bodies.push(r.text().await.unwrap());
    }
    assert!(bodies.windows(2).all(|w| w[0] == w[1]));
}

/// Progress streams are capped per process (`--max-streams`): past the cap a
/// new one gets 429 with Retry-After, and once one closes another opens.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn progress_streams_past_the_cap_get_429() {
    let server = Server::start("sqlite::memory:", &["--workers", "0", "--max-streams", "1"]);
    let c = reqwest::Client::new();
    // No workers: the experiment stays queued, so its stream stays open.
    let id = common::submit(
        &c,
        &server,
        json!({"worlds": ["easy"], "planners": ["astar"], "runs": 2}),
    )
    .await;
    let events = server.url(&format!("/v1/experiments/{id}/events"));
    let first = c.get(&events).send().await.unwrap();
    assert_eq!(first.status(), StatusCode::OK);
    let second = c.get(&events).send().await.unwrap();
    assert_eq!(second.status(), StatusCode::TOO_MANY_REQUESTS);
    assert_eq!(second.headers()["retry-after"], "1");
    let body: Value = second.json().await.unwrap();
    assert!(
        body["error"]["message"]
            .as_str()
            .unwrap()
            .contains("1 progress streams"),
        "{body}"
    );
    drop(first);
    let start = std::time::Instant::now();
    loop {
        let again = c.get(&events).send().await.unwrap();
        if again.status() == StatusCode::OK {
            break;
        }
        assert!(
            start.elapsed() < std::time::Duration::from_secs(30),
            "the cap was never freed"
        );
        tokio::time::sleep(std::time::Duration::from_millis(100)).await;
    }
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn plots_are_svg_drawn_to_scale_from_the_stored_runs() {
    let server = Server::start("sqlite::memory:", &[]);
    let c = reqwest::Client::new();
    let r = c
        .post(server.url("/v1/worlds?start=-2,-2&goal=2,2"))
        .header("content-type", "application/xml")
        .body(LAB_SDF)
        .send()
        .await
        .unwrap();
    assert_eq!(r.status(), StatusCode::CREATED);
    let id = submit_and_finish(
        &c,
        &server,
        json!({"worlds": ["lab"], "planners": ["astar", "psofs"], "runs": 3}),
    )
    .await;
    let get_svg = |path: String| {
        let c = c.clone();
        let url = server.url(&path);
        async move {
            let r = c.get(url).send().await.unwrap();
            assert_eq!(r.status(), StatusCode::OK, "{path}");
            assert_eq!(r.headers()["content-type"], "image/svg+xml; charset=utf-8");
            r.text().await.unwrap()
        }
    };
    let size = |svg: &str| -> (f64, f64) {
        let doc = roxmltree::Document::parse(svg).expect("well-formed SVG");
        let root = doc.root_element();
        assert_eq!(root.tag_name().name(), "svg");
        (
            root.attribute("width").unwrap().parse().unwrap(),
            root.attribute("height").unwrap().parse().unwrap(),
        )
    };
    let texts = |svg: &str| -> Vec<String> {
        roxmltree::Document::parse(svg)
            .unwrap()
            .descendants()
            .filter_map(|n| n.text())
            .map(|t| t.trim().to_string())
            .filter(|t| !t.is_empty())
            .collect()
    };
    // Maps scale with the bounds: the 6.1 m room is about half the 12 m easy world.
    let (lab_w, _) = size(&get_svg("/v1/worlds/lab/map.svg".into()).await);
    let (easy_w, _) = size(&get_svg("/v1/worlds/easy/map.svg".into()).await);
    let ratio = (lab_w - 70.0) / (easy_w - 70.0);
    assert!((ratio - 6.1 / 12.03).abs() < 0.02, "{lab_w} / {easy_w}");

    let paths = get_svg(format!("/v1/experiments/{id}/plots/paths.svg?world=lab")).await;
    size(&paths);
    let t = texts(&paths);
    assert!(t.iter().any(|s| s.starts_with("astar (best: run")), "{t:?}");
    assert!(t.iter().any(|s| s.starts_with("psofs (best: run")));
    let one = get_svg(format!(
        "/v1/experiments/{id}/plots/paths.svg?world=lab&planner=psofs&trajectory=1"
    ))
    .await;
    let t = texts(&one);
    assert!(
        t.iter().any(|s| s.starts_with("psofs (best")) && !t.iter().any(|s| s.starts_with("astar"))
    );
    let pareto = get_svg(format!(
        "/v1/experiments/{id}/plots/pareto.svg?world=lab&planner=astar&metrics=exact"
    ))
    .await;
    let t = texts(&pareto);
    assert!(t.iter().any(|s| s.contains("Pareto front (exact metrics)")));
    for i in ["0", "1", "2"] {
        assert!(t.iter().any(|s| s == i), "run {i} numbered");
    }
    let boxes = get_svg(format!(
        "/v1/experiments/{id}/plots/metrics.svg?world=lab&metric=length"
    ))
    .await;
    let t = texts(&boxes);
    assert!(t.iter().any(|s| s.starts_with("oracle ")), "{t:?}");
    assert!(t.iter().any(|s| s == "astar") && t.iter().any(|s| s == "psofs"));
    for (path, status) in [
        (format!("/v1/experiments/{id}/plots/paths.svg"), 400),
        (
            format!("/v1/experiments/{id}/plots/paths.svg?world=hard"),
            404,
        ),
        (
            format!("/v1/experiments/{id}/plots/pareto.svg?world=lab"),
            400,
        ),
        (
            format!("/v1/experiments/{id}/plots/pareto.svg?world=lab&planner=psod"),
            404,
        ),
        (
            format!("/v1/experiments/{id}/plots/metrics.svg?world=lab&metric=speed"),
            400,
        ),
        (format!("/v1/experiments/{id}/plots/pie.svg?world=lab"), 404),
        ("/v1/worlds/atlantis/map.svg".to_string(), 404),
    ] {
        let r = c.get(server.url(&path)).send().await.unwrap();
        assert_eq!(r.status().as_u16(), status, "{path}");
        let v: Value = r.json().await.unwrap();
        assert!(v["error"]["message"].as_str().unwrap().len() > 10);
    }
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn metrics_count_runs_requests_and_the_queue() {
    metrics_count_runs_requests_and_the_queue_on("sqlite::memory:").await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn metrics_count_runs_requests_and_the_queue_on_postgres() {
    let Some(pg) = common::postgres::Postgres::start("metrics_count_runs_requests_and_the_queu")
    else {
        return;
    };
    metrics_count_runs_requests_and_the_queue_on(&pg.url()).await;
}

async fn metrics_count_runs_requests_and_the_queue_on(db: &str) {
    let server = Server::start(db, &[]);
    let c = reqwest::Client::new();
    let id = submit_and_finish(
        &c,
        &server,
        json!({"worlds": ["easy"], "planners": ["astar", "fringe"], "runs": 2}),
    )
    .await;
    for _ in 0..3 {
        c.get(server.url(&format!("/v1/experiments/{id}")))
            .send()
            .await
            .unwrap();
    }
    c.get(server.url("/v1/experiments/nope"))
        .send()
        .await
        .unwrap();
    // Made-up methods are counted under one label, not one series each.
    for made_up in ["QQQ1", "QQQ2"] {
        let method = reqwest::Method::from_bytes(made_up.as_bytes()).unwrap();
        c.request(method, server.url("/v1/worlds"))
            .send()
            .await
            .unwrap();
    }
    let r = c.get(server.url("/metrics")).send().await.unwrap();
    assert_eq!(r.status(), StatusCode::OK);
    assert!(r.headers()["content-type"]
        .to_str()
        .unwrap()
        .starts_with("application/openmetrics-text"));
    let text = r.text().await.unwrap();
    assert!(text.trim_end().ends_with("# EOF"));
    // Every sample line is `name{labels} value` with a number for the value.
    let mut samples = std::collections::HashMap::new();
    for line in text.lines().filter(|l| !l.starts_with('#')) {
        let (key, value) = line.rsplit_once(' ').unwrap();
        let v: f64 = value.parse().unwrap_or_else(|_| panic!("{line}"));
        samples.insert(key.to_string(), v);
    }
    let get = |k: &str| {
        samples
            .get(k)
            .copied()
            .unwrap_or_else(|| panic!("no {k} in\n{text}"))
    };
    assert_eq!(
        get(r#"pathlab_runs_finished_total{planner="astar",outcome="reached"}"#),
        2.0
    );
    assert_eq!(
        get(r#"pathlab_runs_finished_total{planner="fringe",outcome="reached"}"#),
        2.0
    );
    assert_eq!(get("pathlab_run_wall_seconds_count"), 4.0);
    assert_eq!(get("pathlab_queue_depth"), 0.0);
    assert_eq!(get("pathlab_workers_busy"), 0.0);
    assert_eq!(
        get(
            r#"pathlab_http_requests_total{route="/v1/experiments/{id}",method="GET",status="200"}"#
        ),
        3.0
    );
    assert_eq!(
        get(
            r#"pathlab_http_requests_total{route="/v1/experiments/{id}",method="GET",status="404"}"#
        ),
        1.0
    );
    assert_eq!(
        get(r#"pathlab_http_requests_total{route="/v1/experiments",method="POST",status="202"}"#),
        1.0
    );
    assert_eq!(
        get(
            r#"pathlab_http_request_duration_seconds_count{route="/v1/experiments/{id}",method="GET"}"#
        ),
        4.0
    );
    assert!(!text.contains("QQQ"), "{text}");
    let other: f64 = samples
        .iter()
        .filter(|(k, _)| {
            k.starts_with("pathlab_http_requests_total{") && k.contains(r#"method="other""#)
        })
        .map(|(_, v)| v)
        .sum();
    assert_eq!(other, 2.0, "{text}");
}

/// The (path, methods) of every `.route(...)` in the REST routers' sources: each
/// resource file under `src/api/http/` has its own `fn router()` (the dashboard's
/// HTML pages are not part of the API).
fn router_routes() -> Vec<(String, Vec<String>)> {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("src/api/http");
    let mut out = Vec::new();
    let mut files = 0;
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.file_name().unwrap() == "dashboard.rs" {
            continue;
        }
        let src = std::fs::read_to_string(&path).unwrap();
        let Some(start) = src.find("fn router(") else {
            continue;
        };
        files += 1;
        let end = start + src[start..].find("\n}\n").unwrap();
        let body = &src[start..end];
        for chunk in body.split(".route(").skip(1) {
            let path = chunk.split('"').nth(1).unwrap().to_string();
            let call = chunk.split("\n        .").next().unwrap();
            let methods: Vec<String> = ["get", "post", "delete", "put", "patch"]
                .iter()
                .filter(|m| call.contains(&format!("{m}(")))
                .map(|m| m.to_string())
                .collect();
            out.push((path, methods));
        }
    }
    assert!(files >= 6, "{files} router files");
    out
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn openapi_documents_every_route_of_the_router() {
    let server = Server::start("sqlite::memory:", &[]);
    let doc: Value = reqwest::get(server.url("/openapi.json"))
        .await
        .unwrap()
        .json()
        .await
        .unwrap();
    assert!(
        doc["openapi"].as_str().unwrap().starts_with("3.1"),
        "{}",
        doc["openapi"]
    );
    let paths = doc["paths"].as_object().unwrap();
    let routes = router_routes();
    let operations: usize = routes.iter().map(|(_, m)| m.len()).sum();
    assert!(operations >= 20, "{routes:?}");
    for (path, methods) in &routes {
        let documented = paths
            .get(path)
            .unwrap_or_else(|| panic!("{path} is routed but not documented"));
        for m in methods {
            assert!(
                documented.get(m).is_some(),
                "{m} {path} is routed but not documented"
            );
        }
    }
    // And nothing is documented that is not routed.
    for (path, item) in paths {
        let routed = routes
            .iter()
            .find(|(p, _)| p == path)
            .unwrap_or_else(|| panic!("{path} is documented but not routed"));
        for m in item.as_object().unwrap().keys() {
            assert!(routed.1.contains(m), "{m} {path} documented but not routed");
        }
    }
    // Request and response schemas are there.
    let schemas = doc["components"]["schemas"].as_object().unwrap();
    for name in [
        "World",
        "ExperimentSpec",
        "ExperimentView",
        "RunRecord",
        "TTests",
        "Front",
        "ErrorBody",
        "Params",
        "SimConfig",
    ] {
        assert!(schemas.contains_key(name), "no schema {name}");
    }
    let submit = &paths["/v1/experiments"]["post"];
    assert_eq!(
        submit["requestBody"]["content"]["application/json"]["schema"]["$ref"],
        "#/components/schemas/ExperimentSpec"
    );
    assert!(submit["responses"]["422"].is_object());
    assert_eq!(
        doc["components"]["securitySchemes"]["bearer"]["scheme"],
        "bearer"
    );
    // The World schema knows the fields the server accepts.
    let world = &schemas["World"]["properties"];
    for f in ["name", "bounds", "start", "goal", "obstacles", "walls"] {
        assert!(world.get(f).is_some(), "World.{f}");
    }
    // What client generators need: every reference resolves, no `oneOf` of
    // one element, no default on an object-typed field (tests/it/python_clients.rs
    // runs a generator on this document).
    fn walk(node: &Value, at: &str, doc: &Value, refs: &mut usize) {
        match node {
            Value::Object(map) => {
                if let Some(r) = map.get("$ref").and_then(Value::as_str) {
                    let target = r.strip_prefix('#').and_then(|p| doc.pointer(p));
                    assert!(target.is_some(), "{at}: {r} does not resolve");
                    *refs += 1;
                }
                if let Some(values) = map.get("enum").and_then(Value::as_array) {
                    if values.iter().all(Value::is_string) {
                        let names = map["x-enum-varnames"].as_array();
                        let names = names.unwrap_or_else(|| panic!("{at}: no x-enum-varnames"));
                        let mut unique: Vec<_> = names.iter().filter_map(Value::as_str).collect();
                        unique.sort_unstable();
                        unique.dedup();
                        assert_eq!(unique.len(), values.len(), "{at}: {names:?}");
                    }
                }
                if let Some(one) = map.get("oneOf").and_then(Value::as_array) {
                    assert!(one.len() > 1, "{at}: a oneOf of one element");
                }
                if map.contains_key("default") {
                    let typed = map
                        .get("$ref")
                        .or_else(|| map.get("allOf").and_then(|a| a.get(0)?.get("$ref")))
                        .and_then(Value::as_str)
                        .and_then(|r| doc.pointer(r.strip_prefix('#')?));
                    if let Some(target) = typed {
                        assert_ne!(
                            target["type"], "object",
                            "{at}: a default on an object field"
                        );
                    }
                }
                for (k, v) in map {
                    walk(v, &format!("{at}/{k}"), doc, refs);
                }
            }
            Value::Array(items) => {
                for (i, v) in items.iter().enumerate() {
                    walk(v, &format!("{at}/{i}"), doc, refs);
                }
            }
            _ => {}
        }
    }
    let mut refs = 0;
    walk(&doc, "", &doc, &mut refs);
    assert!(refs > 100, "{refs} references");
    let sim = &schemas["Params"]["properties"]["sim"];
    assert_eq!(sim["allOf"][0]["$ref"], "#/components/schemas/SimConfig");
    assert!(
        sim["description"].as_str().unwrap().contains("default"),
        "{sim}"
    );
    let planner = &schemas["PlanBody"]["properties"]["planner"];
    assert_eq!(
        (&planner["$ref"], &planner["default"]),
        (&json!("#/components/schemas/PlannerName"), &json!("psofs"))
    );
}

/// Circles over REST: a JSON world with circles as it was sent, and an SDF of
/// cylinders with BARN's preset (its start, goal, bounds; every model an
/// obstacle; a name required).
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn round_obstacles_and_the_barn_preset_over_http() {
    let server = Server::start("sqlite::memory:", &["--workers", "1"]);
    let c = reqwest::Client::new();
    let mut round = pathlab_core::world::builtin("easy").unwrap();
    round.name = "round".into();
    round.obstacles.insert(
        1,
        pathlab_core::geometry::Circle {
            center: [0.5, -2.5],
            radius: 0.3,
        }
        .into(),
    );
    let r = c
        .post(server.url("/v1/worlds"))
        .json(&round)
        .send()
        .await
        .unwrap();
    assert_eq!(r.status(), StatusCode::CREATED);
    let entry: Value = r.json().await.unwrap();
    assert_eq!(
        entry["world"]["obstacles"][1],
        json!({"center": [0.5, -2.5], "radius": 0.3})
    );
    let served: World = serde_json::from_value(entry["world"].clone()).unwrap();
    assert_eq!(served, round);
    let svg = c
        .get(server.url("/v1/worlds/round/map.svg"))
        .send()
        .await
        .unwrap();
    assert_eq!(svg.status(), StatusCode::OK);
    // A circle is named by its field when it is wrong.
    let mut bad = serde_json::to_value(&round).unwrap();
    bad["name"] = json!("bad-round");
    bad["obstacles"][1]["radius"] = json!(-1.0);
    let r = c
        .post(server.url("/v1/worlds"))
        .json(&bad)
        .send()
        .await
        .unwrap();
    assert_eq!(r.status().as_u16(), 422);
    let body = r.text().await.unwrap();
    assert!(
        body.contains("obstacles[1].radius must be a finite number > 0"),
        "{body}"
    );
    let sdf = "<sdf version='1.6'><world name='default'>\
        <model name='unit_cylinder_0'><static>1</static><pose>-1.5 7 0 0 0 0</pose>\
        <link name='link'><collision name='c'><geometry><cylinder><radius>0.075</radius>\
        <length>1</length></cylinder></geometry></collision></link></model>\
        <model name='unit_cylinder_1'><static>1</static><pose>-3 8 0 0 0 0</pose>\
        <link name='link'><collision name='c'><geometry><sphere><radius>0.2</radius>\
        </sphere></geometry></collision></link></model></world></sdf>";
    for (query, status, needle) in [
        ("?preset=barn", 422, "name is required with preset barn"),
        ("?preset=moon&name=m", 400, "preset"),
    ] {
        let r = c
            .post(server.url(&format!("/v1/worlds{query}")))
            .header("content-type", "application/xml")
            .body(sdf)
            .send()
            .await
            .unwrap();
        assert_eq!(r.status().as_u16(), status, "{query}");
        let body = r.text().await.unwrap();
        assert!(body.contains(needle), "{query}: {body}");
    }
    let r = c
        .post(server.url("/v1/worlds?preset=barn&name=barn-tiny"))
        .header("content-type", "application/xml")
        .body(sdf)
        .send()
        .await
        .unwrap();
    assert_eq!(r.status(), StatusCode::CREATED);
    let w: World =
        serde_json::from_value(r.json::<Value>().await.unwrap()["world"].clone()).unwrap();
    assert_eq!((w.start, w.goal), ([-2.25, 3.0], [-2.25, 13.0]));
    assert_eq!((w.bounds.min, w.bounds.max), ([-4.5, 0.0], [0.0, 14.0]));
    assert_eq!(w.obstacles.len(), 2);
    assert_eq!(w.obstacles[1].as_circle().unwrap().radius, 0.2);
    // A JSON world with the preset is refused as before for SDF options.
    let r = c
        .post(server.url("/v1/worlds?preset=barn"))
        .json(&round)
        .send()
        .await
        .unwrap();
    assert_eq!(r.status().as_u16(), 422);
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn the_paper_report_is_the_clis_over_http() {
    let server = Server::start("sqlite::memory:", &["--workers", "1"]);
    let c = reqwest::Client::new();
    let r = c
        .get(server.url("/v1/paper?runs=2&seed=3"))
        .send()
        .await
        .unwrap();
    assert_eq!(r.status(), StatusCode::OK);
    let served: Value = r.json().await.unwrap();
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_pathlab"))
        .args(["paper", "--json", "--runs", "2", "--seed", "3"])
        .output()
        .unwrap();
    assert!(out.status.success());
    let printed: Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(served, printed);
    assert_eq!(served["paths"].as_array().unwrap().len(), 9);
    // Kept: the second answer is the same.
    let again: Value = common::get_json(&c, &server.url("/v1/paper?seed=3&runs=2")).await;
    assert_eq!(again, served);
    // The dashboard's page: the CLI's --html report, section for section.
    let page = c
        .get(server.url("/paper?runs=2&seed=3"))
        .send()
        .await
        .unwrap();
    assert_eq!(page.status(), StatusCode::OK);
    let page = page.text().await.unwrap();
    let file = std::env::temp_dir().join(format!("pathlab-paper-{}.html", std::process::id()));
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_pathlab"))
        .args(["paper", "--runs", "2", "--seed", "3", "--html"])
        .arg(&file)
        .output()
        .unwrap();
    assert!(out.status.success());
    let written = std::fs::read_to_string(&file).unwrap();
    std::fs::remove_file(&file).ok();
    let sections = |html: &str| {
        let start = html
            .find("<section class=\"paper\">")
            .expect("a paper section");
        html[start..html.rfind("</section>").unwrap()].to_string()
    };
    assert_eq!(sections(&page), sections(&written));
    assert!(page.contains("/assets/style.css") && page.contains("href=\"/paper\""));
    let r = c.get(server.url("/paper?runs=0")).send().await.unwrap();
    assert_eq!(r.status().as_u16(), 422);
    // A report that takes longer than a GET may wait (360 runs: about 4 s
    // of this 2-core machine) is "computing" (202, Retry-After) while it
    // computes in the background, the dashboard's page too (reloading
    // itself); then the same request gets it.
    let big = server.url("/v1/paper?runs=40&seed=4");
    let started = std::time::Instant::now();
    let mut computing = 0;
    let report: Value = loop {
        let r = c.get(&big).send().await.unwrap();
        if r.status() == StatusCode::OK {
            break r.json().await.unwrap();
        }
        assert_eq!(r.status(), StatusCode::ACCEPTED);
        let wait: u64 = r.headers()["retry-after"]
            .to_str()
            .unwrap()
            .parse()
            .unwrap();
        assert!(wait >= 1);
        let body: Value = r.json().await.unwrap();
        assert_eq!(
            body,
            json!({"status": "computing", "runs": 40, "seed": 4, "retry_after_s": wait})
        );
        if computing == 0 {
            let page = c
                .get(server.url("/paper?runs=40&seed=4"))
                .send()
                .await
                .unwrap();
            assert_eq!(page.status(), StatusCode::ACCEPTED);
            let page = page.text().await.unwrap();
            assert!(page.contains("http-equiv=\"refresh\""), "{page}");
        }
        computing += 1;
        assert!(started.elapsed() < std::time::Duration::from_secs(120));
        tokio::time::sleep(std::time::Duration::from_millis(500)).await;
    };
    assert!(computing > 0, "360 runs computed within one GET's wait");
    assert_eq!(report["paths"].as_array().unwrap().len(), 9);
    for (query, status, needle) in [
        ("runs=0", 422, "runs: 0 is not from 1 to 100"),
        ("runs=101", 422, "runs"),
        ("runs=two", 400, "runs"),
        ("colour=red", 400, "colour"),
    ] {
        let r = c
            .get(server.url(&format!("/v1/paper?{query}")))
            .send()
            .await
            .unwrap();
        assert_eq!(r.status().as_u16(), status, "{query}");
        let body = r.text().await.unwrap();
        assert!(body.contains(needle), "{query}: {body}");
    }
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn an_experiment_over_several_seeds_stores_each_seeds_runs_and_their_stability() {
    let server = Server::start("sqlite::memory:", &["--workers", "2"]);
    let c = reqwest::Client::new();
    // Refused seed lists leave nothing behind.
    for (seeds, status, needle) in [
        (json!([]), 422, "seeds must not be empty"),
        (json!([2, 7, 2]), 422, "seeds[2] 2 is listed twice"),
        (
            json!((0..101).collect::<Vec<u64>>()),
            422,
            "101 seeds; the most is 100",
        ),
        (json!(null), 422, "seeds"),
        (json!([1.5]), 422, "seeds"),
        (json!(3), 422, "seeds"),
    ] {
        let r = c
            .post(server.url("/v1/experiments"))
            .json(&json!({"worlds": ["easy"], "planners": ["psofs"], "runs": 1, "seeds": seeds}))
            .send()
            .await
            .unwrap();
        assert_eq!(r.status().as_u16(), status, "{seeds}");
        let body = r.text().await.unwrap();
        assert!(body.contains(needle), "{seeds}: {body}");
    }
    let listed: Value = common::get_json(&c, &server.url("/v1/experiments")).await;
    assert_eq!(listed["experiments"].as_array().unwrap().len(), 0);
    let r = c
        .post(server.url("/v1/experiments"))
        .json(&json!({"worlds": ["easy"], "planners": ["psofs", "psod"], "runs": 2, "seeds": [4, 11, 6]}))
        .send()
        .await
        .unwrap();
    assert_eq!(r.status(), StatusCode::ACCEPTED);
    let submitted: Value = r.json().await.unwrap();
    assert_eq!(submitted["progress"]["planned"], 12);
    let id = submitted["id"].as_str().unwrap().to_string();
    let view: Value = common::get_json(&c, &server.url(&format!("/v1/experiments/{id}"))).await;
    assert_eq!(view["spec"]["seeds"], json!([4, 11, 6]));
    let events = read_events(
        c.get(server.url(&format!("/v1/experiments/{id}/events")))
            .send()
            .await
            .unwrap(),
    )
    .await;
    assert_eq!(events.last().unwrap().0, "end");
    let experiment = Experiment {
        worlds: vec![pathlab_core::world::builtin("easy").unwrap()],
        planners: vec!["psofs".into(), "psod".into()],
        runs: 2,
        seed: 1,
        seeds: vec![4, 11, 6],
        params: Default::default(),
    };
    common::assert_same_as_library(all_runs(&c, &server, &id, "").await, &experiment, false);
    let library = experiment.run(2, |_| {}).unwrap();
    let served: Value =
        common::get_json(&c, &server.url(&format!("/v1/experiments/{id}/stats"))).await;
    let expected = serde_json::to_value(pathlab_core::comparison::stats(
        &library,
        MetricSet::Paper,
        "psofs",
    ))
    .unwrap();
    assert_eq!(served, expected);
    assert_eq!(served["stability"].as_array().unwrap().len(), 3);
    // The experiment page shows the stability table.
    let page = common::get_text(&c, &server.url(&format!("/experiments/{id}"))).await;
    assert!(
        page.contains("seeds 4, 11, 6 (runs per seed)"),
        "seeds in the header"
    );
    assert!(
        page.contains("<table class=\"stability\""),
        "a stability table"
    );
    assert!(page.contains("verdicts across 3 seeds"));
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn the_comparison_table_is_the_librarys_over_the_stored_runs() {
    use pathlab_core::experiment::{Experiment, MetricSet};
    let server = Server::start("sqlite::memory:", &["--workers", "2"]);
    let c = reqwest::Client::new();
    let r = c
        .post(server.url("/v1/experiments"))
        .json(&json!({"worlds": ["easy"], "planners": ["psofs", "astar", "psod"], "runs": 5, "seed": 9}))
        .send()
        .await
        .unwrap();
    assert_eq!(r.status(), StatusCode::ACCEPTED);
    let id = r.json::<Value>().await.unwrap()["id"]
        .as_str()
        .unwrap()
        .to_string();
    let events = read_events(
        c.get(server.url(&format!("/v1/experiments/{id}/events")))
            .send()
            .await
            .unwrap(),
    )
    .await;
    assert_eq!(events.last().unwrap().0, "end");
    let experiment = Experiment {
        worlds: vec![pathlab_core::world::builtin("easy").unwrap()],
        planners: vec!["psofs".into(), "astar".into(), "psod".into()],
        runs: 5,
        seed: 9,
        seeds: Vec::new(),
        params: Default::default(),
    };
    let library = experiment.run(2, |_| {}).unwrap();
    for (query, set, reference) in [
        ("", MetricSet::Paper, "psofs"),
        ("?metrics=exact&reference=astar", MetricSet::Exact, "astar"),
    ] {
        let served: Value = common::get_json(
            &c,
            &server.url(&format!("/v1/experiments/{id}/stats{query}")),
        )
        .await;
        let expected =
            serde_json::to_value(pathlab_core::comparison::stats(&library, set, reference))
                .unwrap();
        assert_eq!(served, expected, "{query}");
        assert_eq!(served["rows"].as_array().unwrap().len(), 6);
        assert_eq!(served["success"].as_array().unwrap().len(), 3);
        assert!(served["rows"][0]["verdict"].as_str().unwrap().len() > 10);
    }
    let r = c
        .get(server.url(&format!("/v1/experiments/{id}/stats?reference=psoa")))
        .send()
        .await
        .unwrap();
    assert_eq!(r.status(), StatusCode::UNPROCESSABLE_ENTITY);
}

/// docs/barn.md through the service: BARN worlds imported by the CLI with their
/// reference paths and uploaded as JSON (docs/barn.md's loop), one experiment with
/// the Jackal profile under BARN's rules, and `/barn` equal to the library's
/// `barn::benchmark` over the same worlds. Reads `../shared/data/barn/`.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn barn_worlds_upload_and_score_with_the_jackal_as_the_library_does() {
    let Some(dir) = common::shared_data("barn") else {
        return;
    };
    let server = Server::start("sqlite::memory:", &["--workers", "2"]);
    let c = reqwest::Client::new();
    let mut worlds = Vec::new();
    for n in [3, 9] {
        let out = common::output_of(
            std::process::Command::new(env!("CARGO_BIN_EXE_pathlab"))
                .arg("import")
                .arg(dir.join(format!("worlds/world_{n}.world")))
                .args(["--preset", "barn", "--reference"])
                .arg(dir.join(format!("path_files/path_{n}.npy"))),
        );
        let r = c
            .post(server.url("/v1/worlds"))
            .header("content-type", "application/json")
            .body(out.clone())
            .send()
            .await
            .unwrap();
        assert_eq!(r.status(), StatusCode::CREATED);
        let world = World::from_json(std::str::from_utf8(&out).unwrap()).unwrap();
        assert!(world.reference_path.len() > 2);
        worlds.push(pathlab_core::barn::BarnWorld::new(world).unwrap());
    }
    let rules = json!({"sim": {"goal_tolerance": 1.0, "time_limit": 100.0}});
    // Refused: an unknown robot, a mistyped override. Nothing is stored.
    for (body, needle) in [
        (
            json!({"worlds": ["world_3"], "planners": ["astar"], "robot": "husky"}),
            "husky",
        ),
        (
            json!({"worlds": ["world_3"], "planners": ["astar"], "robot": "jackal",
                   "params": {"sim": {"max_speed": "fast"}}}),
            "params.sim.max_speed",
        ),
    ] {
        let r = c
            .post(server.url("/v1/experiments"))
            .json(&body)
            .send()
            .await
            .unwrap();
        assert_eq!(r.status(), StatusCode::UNPROCESSABLE_ENTITY);
        let text = r.text().await.unwrap();
        assert!(text.contains(needle), "{text}");
    }
    // Nav2's MPPI and psofs-fast run through the service like the others.
    let planners = ["astar", "oracle", "mppi", "psofs-fast"];
    let submit = |body: Value| common::submit(&c, &server, body);
    let id = submit(
        json!({"worlds": ["world_3", "world_9"], "planners": planners,
        "runs": 2, "robot": "jackal", "params": rules}),
    )
    .await;
    read_events(
        c.get(server.url(&format!("/v1/experiments/{id}/events")))
            .send()
            .await
            .unwrap(),
    )
    .await;
    let view: Value = common::get_json(&c, &server.url(&format!("/v1/experiments/{id}"))).await;
    // Stored with the parameters the robot and the overrides resolved to.
    assert_eq!(view["spec"]["robot"], "jackal");
    assert_eq!(view["spec"]["params"]["sim"]["beams"], 720);
    assert_eq!(view["spec"]["params"]["sim"]["goal_tolerance"], 1.0);
    let served: Value =
        common::get_json(&c, &server.url(&format!("/v1/experiments/{id}/barn"))).await;
    let planners: Vec<String> = planners.iter().map(|p| p.to_string()).collect();
    let params = pathlab_core::profile::RobotProfile::Jackal.params();
    let library = pathlab_core::barn::benchmark(&worlds, &planners, 2, 1, params, 1).unwrap();
    // Stored runs carry no step times (measured only where runs run in-process).
    let mut library_json = serde_json::to_value(&library).unwrap();
    for s in library_json["summary"].as_array_mut().unwrap() {
        for timed in ["step_p50_ms", "step_p99_ms", "real_time"] {
            assert!(s.as_object_mut().unwrap().remove(timed).is_some());
        }
    }
    for row in library_json["worlds"].as_array_mut().unwrap() {
        assert!(row.as_object_mut().unwrap().remove("step_p99_ms").is_some());
    }
    assert_eq!(served, library_json);
    assert_eq!(served["runs"].as_array().unwrap().len(), 16);
    // The dashboard's page carries BARN's tables for such an experiment only.
    let page = common::get_text(&c, &server.url(&format!("/experiments/{id}"))).await;
    let summary = &page[page
        .find("<table class=\"barn-summary\">")
        .expect("BARN summary")..];
    let summary = &summary[..summary.find("</table>").unwrap()];
    for s in library.summary.iter() {
        assert!(
            summary.contains(&format!(
                "<td>{}</td><td>4</td><td>{:.3}</td>",
                s.planner, s.success
            )),
            "{summary}"
        );
    }
    // And its standing plot, a row per planner.
    assert!(page.contains("every planner's success and mean score with their 95% intervals"));
    // Without a reference path, or not by BARN's rules: 422 naming which.
    let easy =
        submit(json!({"worlds": ["easy"], "planners": ["astar"], "runs": 1, "params": rules}))
            .await;
    let loose =
        submit(json!({"worlds": ["world_3"], "planners": ["astar"], "runs": 1, "robot": "jackal"}))
            .await;
    for (id, needle) in [
        (easy.clone(), "has no reference_path"),
        (loose, "params.sim.goal_tolerance 0.1 m"),
    ] {
        let r = c
            .get(server.url(&format!("/v1/experiments/{id}/barn")))
            .send()
            .await
            .unwrap();
        assert_eq!(r.status(), StatusCode::UNPROCESSABLE_ENTITY);
        let text = r.text().await.unwrap();
        assert!(text.contains(needle), "{text}");
    }
    read_events(
        c.get(server.url(&format!("/v1/experiments/{easy}/events")))
            .send()
            .await
            .unwrap(),
    )
    .await;
    let page = common::get_text(&c, &server.url(&format!("/experiments/{easy}"))).await;
    assert!(page.contains("<table class=\"success\"") && !page.contains("barn-summary"));
}
