//! The dashboard in a real browser. Headless Chromium loads the experiment page of
//! a finished experiment: the rendered DOM must hold the tables and the SVG plots,
//! and the page's script must have run. And a user's clicks, through chromedriver
//! and Selenium (`tests/clients/dashboard_clicks.py`): submit with the form, watch
//! the progress bar reach done over SSE, filter the run table, cancel a running
//! experiment, filter a thousand-run experiment's table (the server counts every
//! run) and scroll to its next page. Screenshots are saved under the test's
//! target directory.
//! `.ci/run` installs Debian's chromium and chromium-driver and Python's selenium,
//! and sets `PATHLAB_REQUIRE_TOOLS=1` so that a missing one fails the test there.

use crate::common;

use crate::common::Server;
use serde_json::{json, Value};
use std::path::PathBuf;
use std::process::Command;
use tokio_stream::StreamExt;

/// Skips the test, unless the tools are required (CI), where it fails instead.
fn skip(why: &str) {
    assert!(
        std::env::var_os("PATHLAB_REQUIRE_TOOLS").is_none(),
        "required here: {why}"
    );
    eprintln!("SKIPPED: {why}");
}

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
        skip("no chromium on this machine (.ci/run installs Debian's chromium)");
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
    let easy = pathlab_core::world::builtin("easy").unwrap();
    let oracle =
        pathlab_core::run::oracle_length(&easy, &pathlab_core::run::Params::default().planner)
            .expect("easy has an oracle path");
    let oracle_line = format!("Oracle length <b>{oracle:.3} m</b>");
    for needle in [
        "<table class=\"success\"",
        "<table class=\"best\" data-metrics=\"paper\"",
        "<table class=\"best\" data-metrics=\"exact\"",
        "<table class=\"ttests\" data-metrics=\"paper\"",
        "<table class=\"ttests\" data-metrics=\"exact\"",
        "<table class=\"stats\" data-metrics=\"paper\"",
        "<table class=\"stats\" data-metrics=\"exact\"",
        "<table class=\"success-ci\"",
        "<table id=\"runs\"",
        oracle_line.as_str(),
        "runs.csv",
    ] {
        assert!(dom.contains(needle), "the rendered page lacks {needle}");
    }
    // Paths, three box plots, one Pareto figure per planner: images loaded as
    // they scroll into view, each at the size its SVG was drawn.
    let figures = lazy_figures(&dom);
    assert!(figures.len() >= 6, "{} plots: {figures:?}", figures.len());
    let mut legends = String::new();
    for (src, width, height) in &figures {
        assert!(
            src.starts_with(&format!("/experiments/{id}/figures/")),
            "{src}"
        );
        let r = c.get(server.url(src)).send().await.unwrap();
        assert_eq!(r.status(), 200, "{src}");
        assert_eq!(r.headers()["content-type"], "image/svg+xml");
        let svg = r.text().await.unwrap();
        let root = &svg[svg.find("<svg").unwrap()..];
        let root = &root[..root.find('>').unwrap()];
        assert!(
            root.contains(&format!("width=\"{width}\""))
                && root.contains(&format!("height=\"{height}\"")),
            "{src} is drawn at another size than the page says ({width} x {height}): {root}"
        );
        legends.push_str(&svg);
    }
    assert!(legends.contains("psofs (best: run") && legends.contains("astar (best: run"));
    assert!(!dom.contains("<svg"), "the page inlines no plot");
    // The script ran: it wrote the run table's count.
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

/// Every lazily loaded image of a page: (src, width, height).
fn lazy_figures(dom: &str) -> Vec<(String, String, String)> {
    let attr = |tag: &str, name: &str| -> String {
        let at = tag.find(&format!(" {name}=\"")).map(|i| i + name.len() + 3);
        at.map(|i| tag[i..i + tag[i..].find('"').unwrap()].replace("&amp;", "&"))
            .unwrap_or_default()
    };
    dom.split("<img ")
        .skip(1)
        .map(|rest| &rest[..rest.find('>').unwrap()])
        .filter(|tag| tag.contains("loading=\"lazy\""))
        .map(|tag| (attr(tag, "src"), attr(tag, "width"), attr(tag, "height")))
        .collect()
}

fn selenium_and_driver() -> bool {
    let selenium = Command::new("python3")
        .args(["-c", "import selenium"])
        .output()
        .is_ok_and(|o| o.status.success());
    let driver = Command::new("chromedriver")
        .arg("--version")
        .output()
        .is_ok_and(|o| o.status.success());
    selenium && driver
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_user_submits_watches_filters_and_cancels_in_chromium() {
    if chromium().is_none() || !selenium_and_driver() {
        skip("chromium, chromedriver or selenium missing (.ci/run installs them)");
        return;
    }
    // One worker, so that the second experiment is still running when cancelled.
    let server = Server::start("sqlite::memory:", &["--token", "click", "--workers", "1"]);
    let shots = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("dashboard-clicks");
    let _ = std::fs::remove_dir_all(&shots);
    let script =
        PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/clients/dashboard_clicks.py");
    // The server is another process, so blocking this thread while Python clicks
    // holds nothing up.
    let out = Command::new("python3")
        .arg(&script)
        .arg(&server.http)
        .arg("click")
        .arg(&shots)
        .output()
        .expect("python3 runs");
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "the clicks failed: {stdout}\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let seen: Value = serde_json::from_str(stdout.trim()).unwrap();
    eprintln!("seen: {seen}\nscreenshots: {}", shots.display());
    // The report opens with its pictures: on a 900-pixel screen the paths plot
    // starts on the first screen, loaded, and every Pareto front sits above the
    // world's first table; the box plots follow the tables.
    let first = &seen["first_screen"];
    let screen = first["screen"].as_f64().unwrap();
    let table = first["first_table"].as_f64().unwrap();
    let figures: Vec<(&str, f64)> = first["figures"]
        .as_array()
        .unwrap()
        .iter()
        .map(|f| (f[0].as_str().unwrap(), f[1].as_f64().unwrap()))
        .collect();
    let at = |caption: &str| {
        figures
            .iter()
            .find(|(c, _)| c.starts_with(caption))
            .unwrap_or_else(|| panic!("no figure {caption:?} in {figures:?}"))
            .1
    };
    assert!(
        at("paths") < screen,
        "paths plot below the first screen: {first}"
    );
    for planner in ["astar", "fringe"] {
        let pareto = at(&format!("{planner}: Pareto front"));
        assert!(
            pareto < table,
            "{planner}'s Pareto front below the tables: {first}"
        );
    }
    assert!(at("length per planner") > table, "{first}");
    // The form's experiment: 1 world x 2 planners x 2 runs, all done, and the bar full.
    assert_eq!(seen["progress"], json!(["4", "4"]));
    assert_eq!(seen["count"], "4/4");
    assert_eq!(seen["runs_before"], "4 of 4 runs");
    assert_eq!(seen["runs_filtered"], "2 of 4 runs");
    assert_eq!(seen["visible_planners"], json!(["fringe"]));
    assert_eq!(seen["second_status"], "cancelled");
    assert_eq!(seen["cancel_buttons_left"], 0);
    // The API agrees: the form sent what was filled in, with the token.
    let c = reqwest::Client::new();
    let experiment =
        |key: &str| server.url(&format!("/v1/experiments/{}", seen[key].as_str().unwrap()));
    let first = common::get_json(&c, &experiment("submitted")).await;
    assert_eq!(first["status"], "done");
    assert_eq!(first["spec"]["worlds"], json!(["easy"]));
    assert_eq!(first["spec"]["planners"], json!(["astar", "fringe"]));
    assert_eq!(first["spec"]["seed"], 7);
    let second = common::get_json(&c, &experiment("second")).await;
    assert_eq!(second["status"], "cancelled");
    assert!(second["progress"]["done"].as_u64().unwrap() < 200);
    // The thousand-run page: 100 rows came with the page; the filter's count is
    // the server's over every run, as counted here from every page of the API.
    assert_eq!(seen["big_before"], "1000 of 1000 runs (100 shown)");
    assert_eq!(seen["big_rows_before"], 100);
    let big = seen["big"].as_str().unwrap();
    let mut reached = 0u64;
    let mut cursor = String::new();
    loop {
        let page = common::get_json(
            &c,
            &server.url(&format!("/v1/experiments/{big}/runs?limit=1000{cursor}")),
        )
        .await;
        for r in page["runs"].as_array().unwrap() {
            if r["planner"] == "fringe" && r["outcome"] == "reached" {
                reached += 1;
            }
        }
        match page["next"].as_str() {
            Some(n) => cursor = format!("&cursor={n}"),
            None => break,
        }
    }
    assert!(reached > 200, "{reached} fringe runs reached the goal");
    assert_eq!(
        seen["big_filtered"],
        format!("{reached} of 1000 runs (200 shown)")
    );
    assert_eq!(seen["big_planners"], json!(["fringe"]));
    assert_eq!(seen["big_outcomes"], json!(["reached"]));
    let after = reached.min(400);
    assert_eq!(seen["big_rows_after_scroll"], after);
    assert_eq!(
        seen["big_count_after_scroll"],
        if after < reached {
            format!("{reached} of 1000 runs ({after} shown)")
        } else {
            format!("{reached} of 1000 runs")
        }
    );
    let pngs = std::fs::read_dir(&shots)
        .unwrap()
        .filter(|e| {
            e.as_ref()
                .unwrap()
                .path()
                .extension()
                .is_some_and(|x| x == "png")
        })
        .count();
    assert_eq!(pngs, 8, "screenshots in {}", shots.display());
}
