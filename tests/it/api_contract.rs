//! What the API promises beyond each route's happy path, on a real socket: the
//! experiment list pages newest first with filters; unknown and invalid query
//! parameters are refused by name on every route; every response carries a
//! request id; a server-side failure answers a generic message with that id and
//! logs the detail under it. gRPC pages the same way.

use crate::common;

use crate::common::Server;
use pathlab::api::grpc::proto;
use pathlab::api::grpc::proto::experiments_client::ExperimentsClient;
use reqwest::StatusCode;
use serde_json::{json, Value};
use tonic::Code;

async fn submit(c: &reqwest::Client, s: &Server, seed: u64) -> String {
    let spec = json!({"worlds": ["easy"], "planners": ["astar"], "runs": 1, "seed": seed});
    common::submit(c, s, spec).await
}

async fn get(c: &reqwest::Client, s: &Server, path: &str) -> (StatusCode, Value) {
    let r = c.get(s.url(path)).send().await.unwrap();
    let status = r.status();
    (status, r.json().await.unwrap_or(Value::Null))
}

fn ids(page: &Value) -> Vec<String> {
    page["experiments"]
        .as_array()
        .unwrap()
        .iter()
        .map(|e| e["id"].as_str().unwrap().to_string())
        .collect()
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn the_experiment_list_pages_newest_first_with_filters() {
    the_experiment_list_pages_newest_first_with_filters_on("sqlite::memory:").await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn the_experiment_list_pages_newest_first_with_filters_on_postgres() {
    let Some(pg) = common::postgres::Postgres::start("the_experiment_list_pages_newest_first_w")
    else {
        return;
    };
    the_experiment_list_pages_newest_first_with_filters_on(&pg.url()).await;
}

async fn the_experiment_list_pages_newest_first_with_filters_on(db: &str) {
    let server = Server::start(db, &["--workers", "1"]);
    let c = reqwest::Client::new();
    let mut submitted = Vec::new();
    for seed in 0..5 {
        submitted.push(submit(&c, &server, seed).await);
        // Distinct submission times (the store keeps milliseconds).
        tokio::time::sleep(std::time::Duration::from_millis(5)).await;
    }
    let newest_first: Vec<String> = submitted.iter().rev().cloned().collect();

    // Pages of 2: 2, 2, 1, in newest-first order, each cursor the previous `next`.
    let mut seen = Vec::new();
    let mut path = "/v1/experiments?limit=2".to_string();
    let mut pages = 0;
    loop {
        let (status, page) = get(&c, &server, &path).await;
        assert_eq!(status, StatusCode::OK, "{page}");
        pages += 1;
        seen.extend(ids(&page));
        match page["next"].as_str() {
            Some(n) => path = format!("/v1/experiments?limit=2&cursor={n}"),
            None => break,
        }
    }
    assert_eq!(pages, 3);
    assert_eq!(seen, newest_first);
    let (_, all) = get(&c, &server, "/v1/experiments").await;
    assert_eq!(ids(&all), newest_first);
    assert!(all["next"].is_null());

    // since: the third one's submission time keeps it and the two after it.
    let third = &all["experiments"][2];
    let since = third["created_at"].as_str().unwrap();
    let (_, recent) = get(&c, &server, &format!("/v1/experiments?since={since}")).await;
    assert_eq!(ids(&recent), newest_first[..3].to_vec());
    let (_, none) = get(
        &c,
        &server,
        "/v1/experiments?since=2999-01-01T00:00:00%2B02:00",
    )
    .await;
    assert_eq!(ids(&none), Vec::<String>::new());

    // status: wait for all to finish, cancel none; then done = all, queued = none.
    for id in &submitted {
        loop {
            let (_, e) = get(&c, &server, &format!("/v1/experiments/{id}")).await;
            if e["status"] == "done" {
                break;
            }
            tokio::time::sleep(std::time::Duration::from_millis(50)).await;
        }
    }
    let (_, done) = get(&c, &server, "/v1/experiments?status=done&limit=3").await;
    assert_eq!(ids(&done), newest_first[..3].to_vec());
    let (_, queued) = get(&c, &server, "/v1/experiments?status=queued").await;
    assert_eq!(ids(&queued), Vec::<String>::new());

    // Bad parameters: 400, naming the parameter.
    for (query, needle) in [
        ("limit=-5", "limit"),
        ("limit=0", "limit"),
        ("limit=1001", "limit"),
        ("limit=ten", "limit"),
        ("cursor=abc", "cursor"),
        ("cursor=", "cursor"),
        ("status=finished", "finished"),
        ("since=yesterday", "since"),
        ("colour=red", "colour"),
        ("limit=1&limit=2", "limit"),
    ] {
        let (status, body) = get(&c, &server, &format!("/v1/experiments?{query}")).await;
        assert_eq!(status, StatusCode::BAD_REQUEST, "{query}: {body}");
        let message = body["error"]["message"].as_str().unwrap();
        assert!(message.contains(needle), "{query}: {message}");
    }
    // Every route refuses a parameter it does not take.
    let id = &submitted[0];
    for path in [
        "/healthz".to_string(),
        "/readyz".to_string(),
        "/metrics".to_string(),
        "/openapi.json".to_string(),
        "/v1/worlds".to_string(),
        "/v1/worlds/easy".to_string(),
        "/v1/worlds/easy/map.svg".to_string(),
        format!("/v1/experiments/{id}"),
        format!("/v1/experiments/{id}/runs.csv"),
        format!("/v1/experiments/{id}/pareto"),
        format!("/v1/experiments/{id}/ttests"),
        format!("/v1/experiments/{id}/runs"),
        format!("/v1/experiments/{id}/plots/metrics.svg?world=easy&metric=length"),
    ] {
        let sep = if path.contains('?') { '&' } else { '?' };
        let (status, body) = get(&c, &server, &format!("{path}{sep}bogus=1")).await;
        assert_eq!(status, StatusCode::BAD_REQUEST, "{path}: {body}");
        assert!(
            body["error"]["message"].as_str().unwrap().contains("bogus"),
            "{path}: {body}"
        );
    }
    for (path, needle) in [
        (format!("/v1/experiments/{id}/runs?world=%20"), "world"),
        // Not a planner's name nor a label an external planner could have
        // (a label that could is a filter like any planner's: no runs match).
        (
            format!("/v1/experiments/{id}/runs?planner=r%2Ft"),
            "planner",
        ),
        (
            format!("/v1/experiments/{id}/runs?include=everything"),
            "everything",
        ),
        (format!("/v1/experiments/{id}/pareto?metrics="), "metrics"),
        (
            format!("/v1/experiments/{id}/plots/paths.svg?world=easy&trajectory=yes"),
            "trajectory",
        ),
        (
            format!("/v1/experiments/{id}/plots/pareto.svg?world=easy"),
            "planner",
        ),
    ] {
        let (status, body) = get(&c, &server, &path).await;
        assert_eq!(status, StatusCode::BAD_REQUEST, "{path}: {body}");
        let message = body["error"]["message"].as_str().unwrap();
        assert!(message.contains(needle), "{path}: {message}");
    }
    // A planner that exists but did not run is a 422, not a 400.
    let (status, _) = get(
        &c,
        &server,
        &format!("/v1/experiments/{id}/ttests?reference=psod"),
    )
    .await;
    assert_eq!(status, StatusCode::UNPROCESSABLE_ENTITY);

    // gRPC pages the same way.
    let channel = tonic::transport::Channel::from_shared(server.grpc.clone())
        .unwrap()
        .connect()
        .await
        .unwrap();
    let mut grpc = ExperimentsClient::new(channel);
    let mut token = String::new();
    let mut grpc_seen = Vec::new();
    loop {
        let page = grpc
            .list(proto::ListExperimentsRequest {
                page_size: 2,
                page_token: token.clone(),
                ..Default::default()
            })
            .await
            .unwrap()
            .into_inner();
        grpc_seen.extend(page.experiments.into_iter().map(|e| e.id));
        if page.next_page_token.is_empty() {
            break;
        }
        token = page.next_page_token;
    }
    assert_eq!(grpc_seen, newest_first);
    for bad in [
        proto::ListExperimentsRequest {
            page_size: 1001,
            ..Default::default()
        },
        proto::ListExperimentsRequest {
            page_token: "nope".into(),
            ..Default::default()
        },
        proto::ListExperimentsRequest {
            status: 99,
            ..Default::default()
        },
        proto::ListExperimentsRequest {
            since: "yesterday".into(),
            ..Default::default()
        },
    ] {
        let e = grpc.list(bad.clone()).await.unwrap_err();
        assert_eq!(e.code(), Code::InvalidArgument, "{bad:?}: {e}");
    }
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn request_ids_on_every_response_and_no_internal_text_in_5xx() {
    let dir = common::scratch("request-ids");
    let db = dir.join("pathlab.db");
    let server = Server::start(db.to_str().unwrap(), &[]);
    let c = reqwest::Client::new();

    // A fresh id on every response, success or error; a sane client id is echoed,
    // an unusable one replaced.
    for path in ["/healthz", "/v1/worlds/atlantis", "/v1/nowhere"] {
        let r = c.get(server.url(path)).send().await.unwrap();
        let id = r.headers()["x-request-id"].to_str().unwrap().to_string();
        assert_eq!(id.len(), 16, "{path}: {id}");
        assert!(id.bytes().all(|b| b.is_ascii_hexdigit()), "{path}: {id}");
    }
    let r = c
        .get(server.url("/healthz"))
        .header("x-request-id", "client-7:a.b_c")
        .send()
        .await
        .unwrap();
    assert_eq!(r.headers()["x-request-id"], "client-7:a.b_c");
    let r = c
        .get(server.url("/healthz"))
        .header("x-request-id", "has spaces and \"quotes\"")
        .send()
        .await
        .unwrap();
    assert_ne!(r.headers()["x-request-id"], "has spaces and \"quotes\"");
    let r = c
        .post(server.url("/v1/worlds"))
        .header("content-type", "text/plain")
        .body("x")
        .send()
        .await
        .unwrap();
    assert_eq!(r.status(), StatusCode::UNSUPPORTED_MEDIA_TYPE);
    assert!(r.headers().contains_key("x-request-id"));

    // Damage a stored world behind the server's back; reading it is a 500 whose
    // body names only the request id, and the log has the detail under that id.
    let world = json!({"name": "room", "bounds": {"min": [0, 0], "max": [4, 4]},
        "start": [1, 1], "goal": [3, 3]});
    let r = c
        .post(server.url("/v1/worlds"))
        .json(&world)
        .send()
        .await
        .unwrap();
    assert_eq!(
        r.status(),
        StatusCode::CREATED,
        "{:?}",
        server.log.lock().unwrap()
    );
    let pool = sqlx::SqlitePool::connect(&format!("sqlite:{}", db.display()))
        .await
        .unwrap();
    sqlx::query("UPDATE worlds SET world_json = '{\"name\": 7' WHERE id = 'room'")
        .execute(&pool)
        .await
        .unwrap();
    pool.close().await;
    let r = c
        .get(server.url("/v1/worlds/room"))
        .header("x-request-id", "trace-me-42")
        .send()
        .await
        .unwrap();
    assert_eq!(r.status(), StatusCode::INTERNAL_SERVER_ERROR);
    assert_eq!(r.headers()["x-request-id"], "trace-me-42");
    let body: Value = r.json().await.unwrap();
    assert_eq!(body["error"]["code"], "internal");
    let message = body["error"]["message"].as_str().unwrap();
    assert!(message.contains("trace-me-42"), "{message}");
    for internal in [
        "damaged", "world", "json", "sqlite", "database", "line", "column",
    ] {
        assert!(
            !message.to_lowercase().contains(internal),
            "{internal:?} in {message:?}"
        );
    }
    // The log line with the detail carries the same id (the log is read from the
    // server's stderr by another thread, so it may lag the response a little).
    let logged = || {
        server
            .log
            .lock()
            .unwrap()
            .iter()
            .find(|l| l.contains("internal error") && l.contains("trace-me-42"))
            .cloned()
    };
    let mut detail = logged();
    for _ in 0..100 {
        if detail.is_some() {
            break;
        }
        tokio::time::sleep(std::time::Duration::from_millis(50)).await;
        detail = logged();
    }
    let detail = detail.unwrap_or_else(|| {
        let log = server.log.lock().unwrap().clone();
        panic!("no logged detail: {log:?}")
    });
    assert!(detail.contains("damaged"), "{detail}");

    // gRPC: the same generic message, the id in the metadata.
    let channel = tonic::transport::Channel::from_shared(server.grpc.clone())
        .unwrap()
        .connect()
        .await
        .unwrap();
    let mut worlds = proto::worlds_client::WorldsClient::new(channel);
    let e = worlds
        .get_world(proto::GetWorldRequest { id: "room".into() })
        .await
        .unwrap_err();
    assert_eq!(e.code(), Code::Internal);
    let id = e.metadata().get("x-request-id").unwrap().to_str().unwrap();
    assert!(e.message().contains(id), "{}", e.message());
    assert!(!e.message().contains("damaged"), "{}", e.message());
    let _ = std::fs::remove_dir_all(dir);
}
