//! The dashboard in a real browser: headless Chromium loads the experiment page
//! of a finished experiment; the rendered DOM must hold the tables and the SVG
//! plots, and the page's script must have run. A screenshot is saved beside the
//! test's target directory. `.ci/run` installs Debian's chromium.

mod common;

use common::Server;
use serde_json::{json, Value};
use std::path::PathBuf;
use std::process::Command;
use tokio_stream::StreamExt;

fn chromium() -> Option<&'static str> {
    ["chromium", "chromium-browser", "google-chrome"]
        .into_iter()
        .find(|c| {
            Command::new(c)
                .arg("--version")
                .output()
                .is_ok_and(|o| o.status.success())
        })
}

/// Runs headless Chromium with a fresh profile and the flags this closed network
/// needs; returns stdout.
fn headless(browser: &str, args: &[&str], url: &str) -> String {
    let profile = common::scratch("chromium-profile");
    let out = Command::new(browser)
        .args([
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--disable-background-networking",
            "--disable-component-update",
            "--disable-sync",
            "--no-first-run",
            "--virtual-time-budget=10000",
        ])
        .arg(format!("--user-data-dir={}", profile.display()))
        .args(args)
        .arg(url)
        .output()
        .expect("chromium runs");
    assert!(
        out.status.success(),
        "chromium failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let _ = std::fs::remove_dir_all(profile);
    String::from_utf8_lossy(&out.stdout).into_owned()
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn the_experiment_page_renders_tables_and_plots_in_chromium() {
    let Some(browser) = chromium() else {
        eprintln!("SKIPPED: no chromium on this machine (.ci/run installs Debian's chromium)");
        return;
    };
    let server = Server::start("sqlite::memory:", &[]);
    let c = reqwest::Client::new();
    let id = c
        .post(server.url("/v1/experiments"))
        .json(&json!({"worlds": ["easy"], "planners": ["psofs", "astar"], "runs": 2}))
        .send()
        .await
        .unwrap()
        .json::<Value>()
        .await
        .unwrap()["id"]
        .as_str()
        .unwrap()
        .to_string();
    let mut events = c
        .get(server.url(&format!("/v1/experiments/{id}/events")))
        .send()
        .await
        .unwrap()
        .bytes_stream();
    let mut seen = String::new();
    while let Some(chunk) = events.next().await {
        seen.push_str(&String::from_utf8_lossy(&chunk.unwrap()));
        if seen.contains("event: end") {
            break;
        }
    }

    let url = server.url(&format!("/experiments/{id}"));
    let dom = headless(browser, &["--dump-dom"], &url);
    for needle in [
        "<table class=\"success\"",
        "<table class=\"best\" data-metrics=\"paper\"",
        "<table class=\"best\" data-metrics=\"exact\"",
        "<table class=\"ttests\" data-metrics=\"paper\"",
        "<table class=\"ttests\" data-metrics=\"exact\"",
        "<table id=\"runs\"",
        "Oracle length <b>13.037 m</b>",
        "runs.csv",
    ] {
        assert!(dom.contains(needle), "the rendered page lacks {needle}");
    }
    // Paths, three box plots, one Pareto figure per planner.
    assert!(
        dom.matches("<svg").count() >= 6,
        "{} SVG plots",
        dom.matches("<svg").count()
    );
    assert!(dom.contains("psofs (best: run") && dom.contains("astar (best: run"));
    // The script ran: it counted the run table's rows.
    assert!(dom.contains("4 of 4 runs"), "the page's script did not run");

    let index = headless(browser, &["--dump-dom"], &server.url("/"));
    assert!(index.contains("id=\"submit-form\""));
    assert!(index.contains(&format!("href=\"/experiments/{id}\"")));
    assert!(index.contains("src=\"/v1/worlds/hard/map.svg\""));

    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR"));
    let shot = dir.join("experiment-page.png");
    let _ = std::fs::remove_file(&shot);
    headless(
        browser,
        &[
            &format!("--screenshot={}", shot.display()),
            "--window-size=1400,3000",
            "--hide-scrollbars",
        ],
        &url,
    );
    let png = std::fs::read(&shot).expect("a screenshot");
    assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n");
    assert!(png.len() > 50_000, "screenshot of {} bytes", png.len());
    eprintln!("screenshot: {}", shot.display());
}
