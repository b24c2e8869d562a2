//! Maps and path queries on a real socket (issue 13): a ROS map_server map written
//! by a generator here uploads over REST (multipart) and gRPC, reads back as the
//! library imports it, draws, and answers path queries exactly as the library's
//! `paths::plan` does, with errors that name what was wrong and change nothing.

use crate::common;

use crate::common::Server;
use pathlab::api::grpc::proto;
use pathlab::api::grpc::proto::maps_client::MapsClient;
use pathlab::api::grpc::proto::paths_client::PathsClient;
use pathlab_core::import::rosmap;
use pathlab_core::occupancy::OccupancyMap;
use pathlab_core::paths::{plan, Inflated, Unknown};
use pathlab_core::search::Algorithm;
use reqwest::multipart::{Form, Part};
use reqwest::StatusCode;
use serde_json::{json, Value};
use tonic::transport::Channel;
use tonic::Code;

const YAML: &str = "image: office.pgm\nmode: trinary\nresolution: 0.05\n\
                    origin: [-2.0, -1.5, 0.0]\nnegate: 0\noccupied_thresh: 0.65\n\
                    free_thresh: 0.196\n";

/// An 8 x 6 m office as map_saver writes it (160 x 120 cells of 5 cm, top image
/// row first): outer walls, a wall across x = 4 m with a 0.6 m door, a desk, and
/// an unknown corner no robot has seen.
fn office_pgm() -> Vec<u8> {
    let (w, h) = (160usize, 120usize);
    let cell = |x: usize, y: usize| -> u8 {
        let wall = x < 2 || y < 2 || x >= w - 2 || y >= h - 2;
        let divider = (80..82).contains(&x) && !(60..72).contains(&y);
        let desk = (30..50).contains(&x) && (40..60).contains(&y);
        let unseen = x >= 140 && y >= 100;
        if wall || divider || desk {
            0
        } else if unseen {
            205
        } else {
            254
        }
    };
    let mut pgm = format!("P5\n# CREATOR: map_saver.cpp 0.050 m/pix\n{w} {h}\n255\n").into_bytes();
    for row in 0..h {
        for x in 0..w {
            pgm.push(cell(x, h - 1 - row));
        }
    }
    pgm
}

fn upload(yaml: &str, image: Vec<u8>, file_name: &str) -> Form {
    Form::new()
        .part(
            "yaml",
            Part::bytes(yaml.as_bytes().to_vec()).file_name(file_name.to_string()),
        )
        .part("image", Part::bytes(image).file_name("office.pgm"))
}

async fn error_of(response: reqwest::Response) -> (StatusCode, String) {
    let status = response.status();
    let body: Value = response.json().await.unwrap();
    let message = body["error"]["message"].as_str();
    (
        status,
        message
            .unwrap_or_else(|| panic!("{status}: {body}"))
            .to_string(),
    )
}

/// The library's answer to one query, as the service serialises it.
fn library(map: &OccupancyMap, q: &Value) -> Value {
    let unknown = match q["unknown"].as_str() {
        Some("blocked") => Unknown::Blocked,
        _ => Unknown::Free,
    };
    let inflated = Inflated::new(
        map,
        q["robot_radius"].as_f64().unwrap_or(0.0),
        q["occupied_threshold"].as_i64().unwrap_or(65),
        unknown,
    )
    .unwrap();
    let p = |k: &str| [q[k][0].as_f64().unwrap(), q[k][1].as_f64().unwrap()];
    let algorithm: Algorithm = q["algorithm"].as_str().unwrap_or("jps").parse().unwrap();
    serde_json::to_value(plan(&inflated, p("start"), p("goal"), algorithm).unwrap()).unwrap()
}

fn queries() -> Vec<Value> {
    vec![
        // Through the door, every search.
        json!({"map": "office", "start": [-1.5, -1.0], "goal": [5.5, 4.0], "algorithm": "astar", "robot_radius": 0.2}),
        json!({"map": "office", "start": [-1.5, -1.0], "goal": [5.5, 4.0], "algorithm": "fringe", "robot_radius": 0.2}),
        json!({"map": "office", "start": [-1.5, -1.0], "goal": [5.5, 4.0], "algorithm": "dstar-lite", "robot_radius": 0.2}),
        json!({"map": "office", "start": [-1.5, -1.0], "goal": [5.5, 4.0], "robot_radius": 0.2}),
        // Around the desk; into the unknown corner while it counts as free.
        json!({"map": "office", "start": [-1.0, 0.5], "goal": [1.0, 1.5], "algorithm": "jps"}),
        json!({"map": "office", "start": [3.0, 0.0], "goal": [5.6, 4.2], "unknown": "free", "robot_radius": 0.1}),
        json!({"map": "office", "start": [3.0, 0.0], "goal": [5.0, 3.0], "unknown": "blocked", "occupied_threshold": 50}),
    ]
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn maps_upload_draw_and_answer_paths_as_the_library() {
    maps_upload_draw_and_answer_paths_as_the_library_on("sqlite::memory:").await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn maps_upload_draw_and_answer_paths_as_the_library_on_postgres() {
    let Some(pg) = common::postgres::Postgres::start("maps_upload") else {
        return;
    };
    maps_upload_draw_and_answer_paths_as_the_library_on(&pg.url()).await;
}

async fn maps_upload_draw_and_answer_paths_as_the_library_on(db: &str) {
    let server = Server::start(db, &["--token", "t0k"]);
    let c = reqwest::Client::new();
    let pgm = office_pgm();
    let expected = rosmap::import(YAML, &pgm, "office").unwrap();

    // The token is required; then created (201, Location), then the same again (200).
    let r = c
        .post(server.url("/v1/maps"))
        .multipart(upload(YAML, pgm.clone(), "office.yaml"))
        .send()
        .await
        .unwrap();
    assert_eq!(r.status(), StatusCode::UNAUTHORIZED);
    for status in [StatusCode::CREATED, StatusCode::OK] {
        let r = c
            .post(server.url("/v1/maps"))
            .bearer_auth("t0k")
            .multipart(upload(YAML, pgm.clone(), "office.yaml"))
            .send()
            .await
            .unwrap();
        assert_eq!(r.status(), status);
        assert_eq!(r.headers()["location"], "/v1/maps/office");
        let body: Value = r.json().await.unwrap();
        assert_eq!(
            body,
            json!({"id": "office", "width": 160, "height": 120, "resolution": 0.05,
                   "origin": [-2.0, -1.5, 0.0]})
        );
    }
    // The stored map is the library's import of the same files.
    let stored: OccupancyMap =
        serde_json::from_value(common::get_json(&c, &server.url("/v1/maps/office")).await).unwrap();
    assert_eq!(stored, expected);
    // A JSON map under another name; the list pages by id.
    let mut small = expected.clone();
    small.name = "lobby".into();
    let r = c
        .post(server.url("/v1/maps"))
        .bearer_auth("t0k")
        .json(&small)
        .send()
        .await
        .unwrap();
    assert_eq!(r.status(), StatusCode::CREATED);
    let page: Value = common::get_json(&c, &server.url("/v1/maps?limit=1")).await;
    assert_eq!(page["maps"][0]["id"], "lobby");
    assert_eq!(page["next"], "lobby");
    let page: Value = common::get_json(&c, &server.url("/v1/maps?limit=1&cursor=lobby")).await;
    assert_eq!(page["maps"][0]["id"], "office");
    assert_eq!(page["maps"].as_array().unwrap().len(), 1);
    assert_eq!(page["next"], Value::Null);

    // The PNG is map_saver's picture of it: read back, the same map.
    let r = c
        .get(server.url("/v1/maps/office/map.png"))
        .send()
        .await
        .unwrap();
    assert_eq!(r.headers()["content-type"], "image/png");
    let png = r.bytes().await.unwrap();
    assert_eq!(rosmap::import(YAML, &png, "office").unwrap(), expected);
    // The SVG is well formed, to scale (8 x 6 m), with black (occupied) and grey
    // (unknown) runs.
    let svg = common::get_text(&c, &server.url("/v1/maps/office/map.svg")).await;
    let doc = roxmltree::Document::parse(&svg).unwrap();
    let rects: Vec<_> = doc
        .descendants()
        .filter(|n| n.has_tag_name("rect"))
        .collect();
    let filled = |colour: &str| {
        rects
            .iter()
            .filter(|n| n.attribute("fill") == Some(colour))
            .count()
    };
    assert!(filled("#000000") >= 120, "{} black runs", filled("#000000"));
    // The unseen corner: one run in each of its 18 rows below the top wall.
    assert_eq!(filled("#BEBEBE"), 18);

    // Path queries equal the library's on the same map.
    for q in queries() {
        let r = c
            .post(server.url("/v1/paths"))
            .bearer_auth("t0k")
            .json(&q)
            .send()
            .await
            .unwrap();
        assert_eq!(r.status(), StatusCode::OK, "{q}");
        let mut got: Value = r.json().await.unwrap();
        assert!(got["micros"].as_u64().is_some(), "{got}");
        got.as_object_mut().unwrap().remove("micros");
        assert_eq!(got, library(&expected, &q), "{q}");
    }

    // Errors name what was wrong, and change nothing stored.
    let bad = [
        (
            json!({"map": "office", "start": [-3.0, 0.0], "goal": [1.0, 1.0]}),
            422,
            "start (-3, 0) is off the map",
        ),
        (
            json!({"map": "office", "start": [-1.0, -1.0], "goal": [0.0, 1.0]}),
            422,
            "goal (0, 1) is inside an obstacle",
        ),
        (
            json!({"map": "office", "start": [-1.0, -1.0], "goal": [5.0, 3.0], "robot_radius": 0.4}),
            422,
            "no path from start to goal",
        ),
        (
            json!({"map": "office", "start": [-1.0, -1.0], "goal": [5.0, 3.0], "robot_radius": -1}),
            422,
            "robot_radius must be a finite number >= 0",
        ),
        (
            json!({"map": "office", "start": [-1.0, -1.0], "goal": [5.0, 3.0], "occupied_threshold": 101}),
            422,
            "occupied_threshold must be 1..100",
        ),
        (
            json!({"map": "office", "start": [-1.0, -1.0], "goal": [5.0, 3.0], "algorithm": "bfs"}),
            422,
            "algorithm \"bfs\" is not a grid search",
        ),
        (
            json!({"map": "attic", "start": [-1.0, -1.0], "goal": [5.0, 3.0]}),
            404,
            "no map with id \"attic\"",
        ),
        (
            json!({"map": "office", "start": [-1.0], "goal": [5.0, 3.0]}),
            422,
            "start",
        ),
    ];
    for (q, status, needle) in bad {
        let r = c
            .post(server.url("/v1/paths"))
            .bearer_auth("t0k")
            .json(&q)
            .send()
            .await
            .unwrap();
        let (s, message) = error_of(r).await;
        assert_eq!(s.as_u16(), status, "{q}: {message}");
        assert!(message.contains(needle), "{q}: {message}");
    }
    let mut cut = pgm.clone();
    cut.truncate(pgm.len() - 7);
    let mut other = pgm.clone();
    // Cell (140, 9), free in the original.
    let k = other.len() - 160 * 10 - 20;
    other[k] = 0;
    let bad_uploads = [
        (upload(YAML, cut, "office.yaml"), 422, "PGM at byte"),
        (
            upload(YAML, other, "office.yaml"),
            409,
            "a different map named \"office\"",
        ),
        (
            upload(
                &YAML.replace("resolution: 0.05\n", ""),
                pgm.clone(),
                "office.yaml",
            ),
            422,
            "resolution",
        ),
        (
            upload(YAML, pgm.clone(), "../bad name.yaml"),
            422,
            "name \"bad name\"",
        ),
        (
            Form::new().part(
                "yaml",
                Part::bytes(YAML.as_bytes().to_vec()).file_name("x.yaml"),
            ),
            422,
            "multipart part \"image\" is missing",
        ),
        (upload(YAML, b"P7\n".to_vec(), "office2.yaml"), 422, "image"),
    ];
    for (form, status, needle) in bad_uploads {
        let r = c
            .post(server.url("/v1/maps"))
            .bearer_auth("t0k")
            .multipart(form)
            .send()
            .await
            .unwrap();
        let (s, message) = error_of(r).await;
        assert_eq!(s.as_u16(), status, "{message}");
        assert!(message.contains(needle), "{message}");
    }
    let huge = json!({"name": "huge", "resolution": 0.05, "origin": [0.0, 0.0, 0.0],
                      "width": 5000, "height": 5000, "data": []});
    let r = c
        .post(server.url("/v1/maps"))
        .bearer_auth("t0k")
        .json(&huge)
        .send()
        .await
        .unwrap();
    let (s, message) = error_of(r).await;
    assert_eq!(s, StatusCode::UNPROCESSABLE_ENTITY);
    assert!(message.contains("over the limit of 16777216"), "{message}");
    // Resolutions and origins out of physical bounds are refused by name (a map
    // at 1e308 m a cell was once stored, and its map.svg pinned a core forever).
    for (field, value, needle) in [
        (
            "resolution",
            json!(1e308),
            "resolution: must be a number > 0 and at most 100 m (got 1e308)",
        ),
        (
            "origin",
            json!([1e308, 0.0, 0.0]),
            "origin[0]: must be a number from -1000000 to 1000000 (got 1e308)",
        ),
        (
            "origin",
            json!([0.0, -2e6, 0.0]),
            "origin[1]: must be a number from -1000000 to 1000000 (got -2000000)",
        ),
    ] {
        let mut far = json!({"name": "far", "resolution": 0.1, "origin": [0.0, 0.0, 0.0],
                             "width": 2, "height": 2, "data": [0, 0, 0, 0]});
        far[field] = value;
        let r = c
            .post(server.url("/v1/maps"))
            .bearer_auth("t0k")
            .json(&far)
            .send()
            .await
            .unwrap();
        let (s, message) = error_of(r).await;
        assert_eq!(s, StatusCode::UNPROCESSABLE_ENTITY, "{far}");
        assert!(message.contains(needle), "{message}");
    }
    let r = c
        .get(server.url("/v1/maps/far/map.svg"))
        .send()
        .await
        .unwrap();
    assert_eq!(r.status(), StatusCode::NOT_FOUND, "nothing was stored");
    let r = c
        .post(server.url("/v1/maps?name=x"))
        .bearer_auth("t0k")
        .json(&small)
        .send()
        .await
        .unwrap();
    assert_eq!(r.status(), StatusCode::UNPROCESSABLE_ENTITY);
    let page: Value = common::get_json(&c, &server.url("/v1/maps")).await;
    let ids: Vec<&str> = page["maps"]
        .as_array()
        .unwrap()
        .iter()
        .map(|m| m["id"].as_str().unwrap())
        .collect();
    assert_eq!(ids, ["lobby", "office"]);
    let still: OccupancyMap =
        serde_json::from_value(common::get_json(&c, &server.url("/v1/maps/office")).await).unwrap();
    assert_eq!(still, expected);

    // gRPC: the same maps and the same answers.
    let channel = Channel::from_shared(server.grpc.clone())
        .unwrap()
        .connect()
        .await
        .unwrap();
    let auth = |mut r: tonic::Request<()>| -> Result<tonic::Request<()>, tonic::Status> {
        r.metadata_mut()
            .insert("authorization", "Bearer t0k".parse().unwrap());
        Ok(r)
    };
    let mut maps =
        MapsClient::with_interceptor(channel.clone(), auth).max_decoding_message_size(64 << 20);
    let mut paths = PathsClient::with_interceptor(channel, auth);
    let grid = maps
        .get_map(proto::GetMapRequest {
            id: "office".into(),
        })
        .await
        .unwrap()
        .into_inner();
    assert_eq!(
        grid.data,
        expected.data.iter().map(|&v| v as u8).collect::<Vec<_>>()
    );
    let info = grid.info.unwrap();
    assert_eq!((info.width, info.height, info.resolution), (160, 120, 0.05));
    let created = maps
        .create_map(proto::CreateMapRequest {
            source: Some(proto::create_map_request::Source::Ros(proto::RosMapFiles {
                yaml: YAML.into(),
                image: pgm.clone(),
                name: "office-copy".into(),
            })),
        })
        .await
        .unwrap()
        .into_inner();
    assert!(created.created);
    let again = maps
        .create_map(proto::CreateMapRequest {
            source: Some(proto::create_map_request::Source::Map(grid.clone())),
        })
        .await
        .unwrap()
        .into_inner();
    assert!(!again.created);
    let listed = maps
        .list_maps(proto::ListMapsRequest {
            limit: 2,
            cursor: String::new(),
        })
        .await
        .unwrap()
        .into_inner();
    let ids: Vec<&str> = listed.maps.iter().map(|m| m.id.as_str()).collect();
    assert_eq!(
        (ids, listed.next.as_str()),
        (vec!["lobby", "office"], "office")
    );
    for q in queries() {
        let p = |k: &str| proto::Point {
            x: q[k][0].as_f64().unwrap(),
            y: q[k][1].as_f64().unwrap(),
        };
        let reply = paths
            .plan(proto::PathRequest {
                map: "office-copy".into(),
                start: Some(p("start")),
                goal: Some(p("goal")),
                algorithm: q["algorithm"].as_str().unwrap_or("").into(),
                robot_radius: q["robot_radius"].as_f64().unwrap_or(0.0),
                unknown: match q["unknown"].as_str() {
                    Some("blocked") => proto::UnknownCells::Blocked,
                    Some("free") => proto::UnknownCells::Free,
                    _ => proto::UnknownCells::Unspecified,
                }
                .into(),
                occupied_threshold: q["occupied_threshold"].as_u64().unwrap_or(0) as u32,
            })
            .await
            .unwrap()
            .into_inner();
        let want = library(&expected, &q);
        let path: Vec<Value> = reply.path.iter().map(|p| json!([p.x, p.y])).collect();
        assert_eq!(Value::from(path), want["path"], "{q}");
        assert_eq!(reply.length, want["length"].as_f64().unwrap());
        assert_eq!(reply.grid_length, want["grid_length"].as_f64().unwrap());
        assert_eq!(reply.expanded, want["expanded"].as_u64().unwrap());
    }
    let e = paths
        .plan(proto::PathRequest {
            map: "office".into(),
            start: Some(proto::Point { x: -3.0, y: 0.0 }),
            goal: Some(proto::Point { x: 1.0, y: 1.0 }),
            ..Default::default()
        })
        .await
        .unwrap_err();
    assert_eq!(e.code(), Code::InvalidArgument);
    assert!(
        e.message().starts_with("start (-3, 0) is off the map"),
        "{}",
        e.message()
    );
    let e = paths
        .plan(proto::PathRequest {
            map: "attic".into(),
            start: Some(proto::Point { x: 0.0, y: 0.0 }),
            goal: Some(proto::Point { x: 1.0, y: 1.0 }),
            ..Default::default()
        })
        .await
        .unwrap_err();
    assert_eq!(e.code(), Code::NotFound);
}

/// A server with the office map stored (uploaded as multipart), and a `Paths`
/// client on it.
async fn office_server(extra: &[&str]) -> (Server, PathsClient<Channel>) {
    let server = Server::start("sqlite::memory:", extra);
    let r = reqwest::Client::new()
        .post(server.url("/v1/maps"))
        .multipart(upload(YAML, office_pgm(), "office.yaml"))
        .send()
        .await
        .unwrap();
    assert_eq!(r.status(), StatusCode::CREATED);
    let channel = Channel::from_shared(server.grpc.clone())
        .unwrap()
        .connect()
        .await
        .unwrap();
    (server, PathsClient::new(channel))
}

/// An open session's two ends: the sender of the messages to come and the stream
/// of answers.
type SessionEnds = (
    tokio::sync::mpsc::Sender<proto::SessionRequest>,
    tonic::Streaming<proto::SessionResponse>,
);

/// Opens `Paths/Session` with `first` as its first message.
async fn session_with(
    paths: &mut PathsClient<Channel>,
    first: proto::session_request::Message,
) -> SessionEnds {
    let (tx, rx) = tokio::sync::mpsc::channel(4);
    tx.send(proto::SessionRequest {
        message: Some(first),
        answered: 0,
    })
    .await
    .unwrap();
    let answers = paths
        .session(tokio_stream::wrappers::ReceiverStream::new(rx))
        .await
        .unwrap()
        .into_inner();
    (tx, answers)
}

/// A session's open message on `map`, with the defaults' radius and rules.
fn open_on(map: &str, start: [f64; 2], goal: [f64; 2]) -> proto::session_request::Message {
    proto::session_request::Message::Open(proto::SessionOpen {
        map: map.into(),
        start: Some(proto::Point {
            x: start[0],
            y: start[1],
        }),
        goal: Some(proto::Point {
            x: goal[0],
            y: goal[1],
        }),
        ..Default::default()
    })
}

/// `Paths/Session` over a real socket: a scripted sequence of poses and map
/// updates on the office map; after each message the server's repaired path costs
/// what a fresh A* on the updated map costs, from the robot's pose, and every leg
/// of it is clear on that map's planning grid. Refused steps change nothing.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_session_repairs_its_path_as_the_map_changes_equal_to_fresh_plans() {
    use tokio_stream::StreamExt as _;
    let (_server, mut paths) = office_server(&["--session-idle-seconds", "2"]).await;
    let mut current = rosmap::import(YAML, &office_pgm(), "office").unwrap();
    use proto::session_request::Message;
    let point = |p: [f64; 2]| proto::Point { x: p[0], y: p[1] };
    let cells = |xs: std::ops::Range<u32>, ys: std::ops::Range<u32>, value: i32| {
        let mut out = Vec::new();
        for y in ys {
            for x in xs.clone() {
                out.push(proto::CellChange { x, y, value });
            }
        }
        Message::Update(proto::MapUpdate { cells: out })
    };
    let (mut pose, goal) = ([-1.5, -1.0], [5.5, 4.0]);
    enum Expect {
        Path,
        Error(&'static str),
    }
    let script = vec![
        (
            Message::Open(proto::SessionOpen {
                robot_radius: 0.2,
                ..match open_on("office", pose, goal) {
                    Message::Open(o) => o,
                    _ => unreachable!(),
                }
            }),
            Expect::Path,
        ),
        // A crate in the right-hand room, on the way.
        (cells(100..108, 64..76, 100), Expect::Path),
        (Message::Pose(point([-1.0, -0.5])), Expect::Path),
        // The door closes: no way through.
        (
            cells(80..82, 60..72, 100),
            Expect::Error("no path from start to goal"),
        ),
        // A new door lower down.
        (cells(80..82, 20..34, 0), Expect::Path),
        (Message::Pose(point([0.5, -0.8])), Expect::Path),
        // Refused: off the map, not an occupancy, a pose off the map.
        (
            cells(500..501, 0..1, 100),
            Expect::Error("cells[0]: (500, 0) is off the 160 x 120 map"),
        ),
        (
            cells(10..11, 10..11, 200),
            Expect::Error("cells[0]: 200 is not an occupancy"),
        ),
        (
            Message::Pose(point([-5.0, 0.0])),
            Expect::Error("start (-5, 0) is off the map"),
        ),
        // Nothing changed by those: the same path again.
        (
            Message::Update(proto::MapUpdate { cells: vec![] }),
            Expect::Path,
        ),
        // The crate goes, the unknown corner is seen to be free.
        (cells(100..108, 64..76, 0), Expect::Path),
        (cells(140..158, 100..118, 0), Expect::Path),
    ];
    // The script's first message opens the session.
    let mut session: Option<SessionEnds> = None;
    for (k, (message, expect)) in script.into_iter().enumerate() {
        let refused = matches!(expect, Expect::Error(m) if m.starts_with("cells") || m.starts_with("start ("));
        match &message {
            Message::Pose(p) if !refused => pose = [p.x, p.y],
            Message::Update(u) if !refused => {
                for c in &u.cells {
                    current.data[c.y as usize * 160 + c.x as usize] = c.value as i8;
                }
            }
            _ => {}
        }
        let (tx, answers) = match session.take() {
            None => session_with(&mut paths, message).await,
            Some((tx, answers)) => {
                // Each answer before this message is read.
                tx.send(proto::SessionRequest {
                    message: Some(message),
                    answered: k as u64,
                })
                .await
                .unwrap();
                (tx, answers)
            }
        };
        let answers = &mut session.insert((tx, answers)).1;
        let answer = answers.next().await.unwrap().unwrap();
        assert_eq!(answer.sequence, k as u64 + 1);
        let fresh = Inflated::new(&current, 0.2, 65, Unknown::Free).unwrap();
        let want = plan(&fresh, pose, goal, Algorithm::AStar);
        match (expect, answer.result.unwrap()) {
            (Expect::Path, proto::session_response::Result::Path(p)) => {
                let want = want.unwrap();
                assert!(
                    (p.grid_length - want.grid_length).abs() < 1e-9,
                    "step {k}: {} vs {}",
                    p.grid_length,
                    want.grid_length
                );
                let pts: Vec<[f64; 2]> = p.path.iter().map(|q| [q.x, q.y]).collect();
                assert_eq!((pts[0], *pts.last().unwrap()), (pose, goal), "step {k}");
                assert!(
                    pts.windows(2).all(|w| fresh.visible(w[0], w[1])),
                    "step {k}"
                );
            }
            (Expect::Error(needle), proto::session_response::Result::Error(e)) => {
                assert!(e.starts_with(needle), "step {k}: {e}");
                if needle.starts_with("no path") {
                    assert!(want.is_err(), "step {k}");
                }
            }
            (_, other) => panic!("step {k}: {other:?}"),
        }
    }
    // A second open ends the stream with INVALID_ARGUMENT.
    let (tx, mut answers) = session.expect("the script opened a session");
    tx.send(proto::SessionRequest {
        message: Some(Message::Open(proto::SessionOpen::default())),
        ..Default::default()
    })
    .await
    .unwrap();
    let e = answers.next().await.unwrap().unwrap_err();
    assert_eq!(e.code(), Code::InvalidArgument);
    assert!(e.message().contains("open already"), "{}", e.message());
    // A session that starts with a pose is refused; one on an unknown map too.
    let (_tx, mut s) = session_with(&mut paths, Message::Pose(point(pose))).await;
    let e = s.next().await.unwrap().unwrap_err();
    assert!(
        e.message()
            .contains("first message of a session must be open"),
        "{}",
        e.message()
    );
    let (_tx, mut s) = session_with(&mut paths, open_on("attic", pose, goal)).await;
    assert_eq!(s.next().await.unwrap().unwrap_err().code(), Code::NotFound);
    // A session whose client goes quiet for longer than --session-idle-seconds is
    // closed (and its map cells freed).
    let (_tx, mut s) = session_with(&mut paths, open_on("office", pose, goal)).await;
    assert!(s.next().await.unwrap().is_ok());
    let e = s.next().await.unwrap().unwrap_err();
    assert_eq!(e.code(), Code::DeadlineExceeded);
    assert!(
        e.message().contains("no message for 2 s"),
        "{}",
        e.message()
    );
}

/// SIGTERM ends an open session with UNAVAILABLE rather than waiting for its
/// client, and the server exits cleanly.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn shutdown_ends_open_sessions() {
    use tokio_stream::StreamExt as _;
    let (server, mut paths) = office_server(&[]).await;
    let (_tx, mut s) = session_with(&mut paths, open_on("office", [-1.5, -1.0], [5.5, 4.0])).await;
    assert!(s.next().await.unwrap().is_ok());
    let code = tokio::task::spawn_blocking(move || server.terminate())
        .await
        .unwrap();
    assert_eq!(code, Some(0));
    let e = s.next().await.unwrap().unwrap_err();
    assert_eq!(e.code(), Code::Unavailable, "{e:?}");
    assert!(e.message().contains("shutting down"), "{}", e.message());
}

/// A session whose client stops reading its answers is closed with
/// DEADLINE_EXCEEDED once one has gone unread for the idle time, and its map
/// cells go back to the budget: another client gets a session then. (The
/// answer it could not send once held the session, and its cells, forever;
/// a client flooding it is drive.rs's test, the same code.)
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_session_whose_client_stops_reading_is_closed_and_frees_its_cells() {
    use tokio_stream::StreamExt as _;
    // Room for one session on the office map (160 x 120 cells).
    let (server, mut paths) = office_server(&[
        "--session-idle-seconds",
        "2",
        "--max-session-cells",
        "19200",
    ])
    .await;
    // The client that will not read, on a small HTTP/2 window so that unread
    // answers fill it soon.
    let small_window = Channel::from_shared(server.grpc.clone())
        .unwrap()
        .initial_stream_window_size(Some(16 * 1024))
        .connect()
        .await
        .unwrap();
    let (goal, pose) = ([5.5, 4.0], [-1.5, -1.0]);
    // (Kept alive: dropping the last client of a channel closes its connection.)
    let mut quiet = PathsClient::new(small_window);
    let (tx, mut unread) = session_with(&mut quiet, open_on("office", pose, goal)).await;
    assert!(unread.next().await.unwrap().is_ok());
    // Ten poses (fewer than the 16 a client may send ahead), then nothing:
    // the client neither reads nor sends, and keeps the stream open.
    for i in 0..10u32 {
        let x = if i % 2 == 0 { -1.4 } else { -1.5 };
        let pose = proto::session_request::Message::Pose(proto::Point { x, y: -1.0 });
        tx.send(proto::SessionRequest {
            message: Some(pose),
            answered: 1,
        })
        .await
        .unwrap();
    }
    let start = std::time::Instant::now();
    let mut refused = 0;
    loop {
        let (_tx, mut s) = session_with(&mut paths, open_on("office", pose, goal)).await;
        match s.next().await.unwrap() {
            Ok(_) => break,
            Err(e) => {
                assert_eq!(e.code(), Code::ResourceExhausted, "{e:?}");
                refused += 1;
            }
        }
        assert!(
            start.elapsed() < std::time::Duration::from_secs(60),
            "the unread session still holds its cells after {refused} tries"
        );
        tokio::time::sleep(std::time::Duration::from_millis(200)).await;
    }
    assert!(refused > 0, "the first session held the budget at first");
    // What the quiet client gets when it reads at last: the answers that were
    // sent before the session was closed, then the end.
    let mut answered = 0;
    let end = loop {
        match unread.next().await {
            Some(Ok(_)) => answered += 1,
            Some(Err(e)) => break e,
            None => panic!("the unread session ended in OK"),
        }
    };
    assert_eq!(answered, 10, "one answer a pose, then the end");
    assert_eq!(end.code(), Code::DeadlineExceeded, "{end:?}");
    assert!(
        end.message().contains("read no answer from sequence 2 on"),
        "{}",
        end.message()
    );
    drop(tx);
}

/// Path queries are admitted like plans: under `--max-concurrent-plans 1`,
/// eight first queries of a 4M-cell map with eight radii at once are not all
/// computed side by side; some are refused with 429 and Retry-After, and each
/// radius is answered once the permit is free. (They once had no limit, and
/// each new radius was a fresh distance transform of the whole map.)
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn path_queries_beyond_the_concurrency_limit_get_429() {
    let server = Server::start("sqlite::memory:", &["--max-concurrent-plans", "1"]);
    let c = reqwest::Client::new();
    let mut map = pathlab_core::occupancy::indoor(2000);
    map.name = "big".into();
    let r = c
        .post(server.url("/v1/maps"))
        .header("content-type", "application/json")
        .body(map.to_json())
        .send()
        .await
        .unwrap();
    assert_eq!(r.status(), StatusCode::CREATED);
    let query = |radius: f64| {
        json!({"map": "big", "start": [0.5, 0.5], "goal": [4.5, 4.5],
               "robot_radius": radius, "algorithm": "jps"})
    };
    let sends: Vec<_> = (0..8)
        .map(|i| {
            let body = query(0.1 + 0.01 * i as f64);
            tokio::spawn(c.post(server.url("/v1/paths")).json(&body).send())
        })
        .collect();
    let mut refused = Vec::new();
    let mut answered = 0;
    for (i, send) in sends.into_iter().enumerate() {
        let r = send.await.unwrap().unwrap();
        match r.status().as_u16() {
            // 422: the grid was made, and an endpoint is inside an obstacle.
            200 | 422 => answered += 1,
            429 => {
                assert_eq!(r.headers()["retry-after"], "1");
                let (_, message) = error_of(r).await;
                assert!(message.contains("1 plans and path queries"), "{message}");
                refused.push(i);
            }
            other => panic!("{other}: {}", r.text().await.unwrap()),
        }
    }
    assert!(
        answered >= 1 && !refused.is_empty(),
        "{answered} answered, {refused:?} refused"
    );
    // Later, one at a time, every radius is answered.
    for i in refused {
        let r = c
            .post(server.url("/v1/paths"))
            .json(&query(0.1 + 0.01 * i as f64))
            .send()
            .await
            .unwrap();
        assert!(matches!(r.status().as_u16(), 200 | 422), "{}", r.status());
    }
}

/// A path session shares the drive session's bounds: a client that floods
/// poses without reading ends its own session with RESOURCE_EXHAUSTED (its
/// cells freed) while another session on the same connection goes on
/// answering; and a client claiming to have read an answer not yet sent is
/// refused by name.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_flooding_path_session_ends_alone_and_says_why() {
    use tokio_stream::StreamExt as _;
    let (_server, mut paths) = office_server(&[]).await;
    let (goal, start) = ([5.5, 4.0], [-1.5, -1.0]);
    let (steady_tx, mut steady) = session_with(&mut paths, open_on("office", start, goal)).await;
    assert!(steady.next().await.unwrap().is_ok());
    let (flood_tx, mut flood) = session_with(&mut paths, open_on("office", start, goal)).await;
    assert!(flood.next().await.unwrap().is_ok());
    let mut sent = 0;
    for i in 0..20_000u32 {
        let x = if i % 2 == 0 { -1.4 } else { -1.5 };
        let m = proto::SessionRequest {
            message: Some(proto::session_request::Message::Pose(proto::Point {
                x,
                y: -1.0,
            })),
            answered: 1,
        };
        match tokio::time::timeout(std::time::Duration::from_secs(2), flood_tx.send(m)).await {
            Ok(Ok(())) => sent += 1,
            _ => break,
        }
    }
    let end = loop {
        match flood.next().await {
            Some(Ok(_)) => {}
            Some(Err(e)) => break e,
            None => panic!("the flooded session ended in OK after {sent} poses"),
        }
    };
    assert_eq!(end.code(), Code::ResourceExhausted, "{end:?}");
    assert!(
        end.message()
            .contains("path session was sent more than 16 messages ahead of their answers"),
        "{}",
        end.message()
    );
    // The other session, on the same connection, answers on.
    for (k, x) in [-1.4, -1.5, -1.4].into_iter().enumerate() {
        steady_tx
            .send(proto::SessionRequest {
                message: Some(proto::session_request::Message::Pose(proto::Point {
                    x,
                    y: -1.0,
                })),
                answered: k as u64 + 1,
            })
            .await
            .unwrap();
        let answer = steady.next().await.unwrap().unwrap();
        assert_eq!(answer.sequence, k as u64 + 2);
    }
    // Claiming an answer that was never sent.
    steady_tx
        .send(proto::SessionRequest {
            message: Some(proto::session_request::Message::Pose(proto::Point {
                x: -1.5,
                y: -1.0,
            })),
            answered: 99,
        })
        .await
        .unwrap();
    let e = steady.next().await.unwrap().unwrap_err();
    assert_eq!(e.code(), Code::InvalidArgument, "{e:?}");
    assert!(
        e.message()
            .contains("answered is 99, but the last answer sent is 4"),
        "{}",
        e.message()
    );
}
