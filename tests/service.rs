//! The REST API on a real socket: the `pathlab serve` binary driven with reqwest.
//! Results read back over HTTP are checked against the library's own computation.

mod common;

use common::Server;
use pathlab::experiment::{pareto_fronts, ttests, Experiment, MetricSet};
use pathlab::import::sdf::{import_sdf, SdfOptions};
use pathlab::run::{Params, RunRecord};
use pathlab::world::World;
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
        let page: Value = c.get(url).send().await.unwrap().json().await.unwrap();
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
    let server = Server::start("sqlite::memory:", &["--workers", "2"]);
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
            start: [-2.0, -2.0],
            goal: [2.0, 2.0],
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
    let listed: Value = c
        .get(server.url("/v1/worlds"))
        .send()
        .await
        .unwrap()
        .json()
        .await
        .unwrap();
    let ids: Vec<&str> = listed["worlds"]
        .as_array()
        .unwrap()
        .iter()
        .map(|w| w["id"].as_str().unwrap())
        .collect();
    assert_eq!(ids, ["easy", "medium", "hard", "lab"]);

    // A small experiment, watched to the end over server-sent events.
    let spec = json!({"worlds": ["lab", "easy"], "planners": ["psofs", "astar"], "runs": 3, "seed": 7});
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
    assert_eq!(last["progress"], json!({"planned": 12, "done": 12, "failed": 0}));
    let done: Vec<u64> = events
        .iter()
        .map(|(_, e)| e["progress"]["done"].as_u64().unwrap())
        .collect();
    assert!(done.windows(2).all(|w| w[0] < w[1]), "progress only grows: {done:?}");
    let status: Value = c
        .get(server.url(&location))
        .send()
        .await
        .unwrap()
        .json()
        .await
        .unwrap();
    assert_eq!(status["spec"]["worlds"], json!(["lab", "easy"]));
    assert_eq!(status["spec"]["runs"], 3);
    assert!(status["created_at"].as_str().unwrap().ends_with('Z'));

    // The stored runs are the library's runs.
    let stored = without_timing(all_runs(&c, &server, &id, "").await);
    assert_eq!(stored.len(), 12);
    let experiment = Experiment {
        worlds: vec![lab.clone(), pathlab::world::builtin("easy").unwrap()],
        planners: vec!["psofs".into(), "astar".into()],
        runs: 3,
        seed: 7,
        params: Params::default(),
    };
    let mut library = without_timing(experiment.run(2, |_| {}).unwrap());
    library.iter_mut().for_each(|r| r.trajectory.clear());
    assert_eq!(stored, library);
    let filtered = all_runs(&c, &server, &id, "&world=lab&planner=astar").await;
    assert_eq!(filtered.len(), 3);
    assert!(filtered.iter().all(|r| r.world == "lab" && r.planner == "astar"));
    let with_trajectory = all_runs(&c, &server, &id, "&include=trajectory").await;
    assert!(with_trajectory.iter().all(|r| !r.trajectory.is_empty()));

    // Pareto fronts and t-tests equal the library's on the stored runs.
    for (set, name) in [(MetricSet::Paper, "paper"), (MetricSet::Exact, "exact")] {
        let p: Value = c
            .get(server.url(&format!("/v1/experiments/{id}/pareto?metrics={name}")))
            .send()
            .await
            .unwrap()
            .json()
            .await
            .unwrap();
        assert_eq!(p["metrics"], name);
        assert_eq!(p["fronts"], serde_json::to_value(pareto_fronts(&stored, set)).unwrap());
        assert_eq!(p["fronts"].as_array().unwrap().len(), 4);
        let t: Value = c
            .get(server.url(&format!(
                "/v1/experiments/{id}/ttests?metrics={name}&reference=astar"
            )))
            .send()
            .await
            .unwrap()
            .json()
            .await
            .unwrap();
        assert_eq!(t, serde_json::to_value(ttests(&stored, set, "astar", 0.05)).unwrap());
        assert_eq!(t["rows"].as_array().unwrap().len(), 2 * 3);
    }
    let t: Value = c
        .get(server.url(&format!("/v1/experiments/{id}/ttests")))
        .send()
        .await
        .unwrap()
        .json()
        .await
        .unwrap();
    assert_eq!(t["reference"], "psofs");
    assert_eq!(t["metrics"], "paper");

    // CSV: a header and one line per run.
    let csv = c
        .get(server.url(&format!("/v1/experiments/{id}/runs.csv")))
        .send()
        .await
        .unwrap()
        .text()
        .await
        .unwrap();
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
    let expected = pathlab::metrics::evaluate(&lab, &planned.path).unwrap();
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
