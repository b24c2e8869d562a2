//! The binary, run as a user would run it.

use crate::common;

use std::process::Command;

fn pathlab(args: &[&str]) -> (i32, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_pathlab"))
        .args(args)
        .output()
        .unwrap();
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8(out.stdout).unwrap(),
        String::from_utf8(out.stderr).unwrap(),
    )
}

#[test]
fn evaluate_prints_both_metric_sets() {
    let (code, out, err) = pathlab(&[
        "evaluate",
        "--world",
        "easy",
        "--path",
        "[[-4.5,-4.5],[0,-4.5],[4.5,4.5]]",
    ]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(out.trim()).unwrap();
    let len = 4.5 + (4.5f64.powi(2) + 9.0f64.powi(2)).sqrt();
    assert_eq!(v["paper"]["length"].as_f64().unwrap(), len);
    for k in ["length", "smoothness", "max_turn", "clearance", "margin"] {
        assert!(v["exact"][k].is_f64(), "{k} missing in {out}");
    }
    assert!(v["paper"]["safety"].is_f64());
}

#[test]
fn bad_input_exits_non_zero_with_a_message() {
    for (args, needle) in [
        (
            vec!["evaluate", "--world", "easy", "--path", "[[1,1]]"],
            "at least 2 points",
        ),
        (
            vec!["evaluate", "--world", "easy", "--path", "[[1,1],[1,1]]"],
            "all 2 points",
        ),
        (
            vec!["evaluate", "--world", "easy", "--path", "[[1,NaN],[2,2]]"],
            "--path must be",
        ),
        (
            vec!["evaluate", "--world", "nowhere", "--path", "[[1,1],[2,2]]"],
            "neither a built-in",
        ),
        (vec!["import", "/nonexistent.world"], "cannot read"),
    ] {
        let (code, _, err) = pathlab(&args);
        assert_ne!(code, 0, "{args:?}");
        assert!(err.contains(needle), "{args:?}: {err}");
        assert!(!err.contains("panicked"), "{args:?}: {err}");
    }
}

#[test]
fn import_round_trips_and_rejects_bad_sdf() {
    let dir = std::env::temp_dir().join(format!("pathlab-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let bad = dir.join("bad.world");
    std::fs::write(&bad, "<sdf><world name='w'><model name='m'><link name='l'><collision name='c'><geometry><sphere><radius>1</radius></sphere></geometry></collision></link></model></world></sdf>").unwrap();
    let (code, _, err) = pathlab(&["import", bad.to_str().unwrap()]);
    assert_ne!(code, 0);
    assert!(
        err.contains("model 'm'") && err.contains("<sphere>"),
        "{err}"
    );

    let (code, out, err) = pathlab(&["worlds"]);
    assert_eq!(code, 0, "{err}");
    assert!(out.starts_with("easy\t8 obstacles"), "{out}");

    let map = dir.join("tiny.map");
    std::fs::write(&map, "type octile\nheight 2\nwidth 3\nmap\n.@.\n...\n").unwrap();
    let (code, out, err) = pathlab(&["import", map.to_str().unwrap(), "--name", "tiny"]);
    assert_eq!(code, 0, "{err}");
    let json_file = dir.join("tiny.json");
    std::fs::write(&json_file, &out).unwrap();
    let (code, out2, err) = pathlab(&["import", json_file.to_str().unwrap()]);
    assert_eq!(code, 0, "{err}");
    assert_eq!(out, out2);
    std::fs::remove_dir_all(dir).ok();
}

#[test]
fn grid_command_on_the_arena_benchmark() {
    let (Some(map), Some(scen)) = (
        common::shared_data("movingai/arena.map"),
        common::shared_data("movingai/arena.map.scen"),
    ) else {
        return;
    };
    for algo in ["astar", "fringe", "dstar-lite"] {
        let (code, out, err) = pathlab(&[
            "grid",
            "--map",
            map.to_str().unwrap(),
            "--scen",
            scen.to_str().unwrap(),
            "--algo",
            algo,
        ]);
        assert_eq!(code, 0, "{err}");
        let lines: Vec<&str> = out.lines().collect();
        assert_eq!(lines.last(), Some(&"160/160 optimal"), "{algo}");
        let first: serde_json::Value = serde_json::from_str(lines[0]).unwrap();
        assert_eq!(first["start"], serde_json::json!([1, 11]));
        assert!(first["expanded"].as_u64().unwrap() > 0);
    }
}

#[test]
fn reproduce_writes_a_self_contained_html_report() {
    let dir = std::env::temp_dir().join(format!("pathlab-html-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("report.html");
    let (code, stdout, stderr) = pathlab(&[
        "reproduce",
        "--runs",
        "2",
        "--worlds",
        "easy",
        "--planners",
        "astar,fringe",
        "--no-timing",
        "--html",
        file.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{stderr}");
    assert!(stdout.contains("== easy =="));
    let html = std::fs::read_to_string(&file).unwrap();
    assert!(html.starts_with("<!DOCTYPE html>"));
    for needle in [
        "<table class=\"best\" data-metrics=\"paper\"",
        "<table class=\"best\" data-metrics=\"exact\"",
        "<table class=\"ttests\"",
        "<table class=\"stats\"",
        "<table class=\"success-ci\"",
        "<table class=\"success\"",
        "<table id=\"runs\"",
        "<style>",
        "<script>",
        "astar (best: run",
    ] {
        assert!(html.contains(needle), "report lacks {needle}");
    }
    assert!(html.matches("<svg").count() >= 6);
    // Self-contained: nothing to fetch.
    assert!(!html.contains("/assets/") && !html.contains("src=\"http"));
    let _ = std::fs::remove_dir_all(dir);

    let (code, _, stderr) = pathlab(&["reproduce", "--html", "/nonexistent-dir/report.html"]);
    assert_ne!(code, 0);
    assert!(
        stderr.contains("--html /nonexistent-dir/report.html"),
        "{stderr}"
    );
}

#[test]
fn health_answers_for_a_ready_server_and_fails_otherwise() {
    let server = common::Server::start("sqlite::memory:", &[]);
    let (code, out, err) = pathlab(&["health", "--url", &server.http]);
    assert_eq!((code, out.trim()), (0, "ready"), "{err}");
    // Nothing listening: a non-zero exit naming the address.
    let closed = {
        let l = std::net::TcpListener::bind("127.0.0.1:0").unwrap();
        format!("http://{}", l.local_addr().unwrap())
    };
    let (code, _, err) = pathlab(&["health", "--url", &closed, "--timeout", "2"]);
    assert_eq!(code, 1);
    assert!(
        err.contains("not healthy") && err.contains(&closed),
        "{err}"
    );
    // A server that does not answer (stopped by SIGSTOP): the timeout, not ready.
    let pid = server.pid();
    unsafe {
        libc::kill(pid as i32, libc::SIGSTOP);
    }
    let (code, _, err) = pathlab(&["health", "--url", &server.http, "--timeout", "1"]);
    unsafe {
        libc::kill(pid as i32, libc::SIGCONT);
    }
    assert_eq!(code, 1, "a stopped server is not healthy: {err}");
    for (url, needle) in [
        ("localhost:8080", "must look like"),
        ("http://", "must look like"),
    ] {
        let (code, _, err) = pathlab(&["health", "--url", url]);
        assert_eq!(code, 1);
        assert!(err.contains(needle), "{url}: {err}");
    }
    let (code, _, err) = pathlab(&["health", "--timeout", "0"]);
    assert_eq!(code, 1);
    assert!(err.contains("--timeout"), "{err}");
}

#[test]
fn paper_prints_every_published_number_with_its_match() {
    let (code, out, err) = pathlab(&["paper", "--json", "--runs", "3"]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(out.trim()).unwrap();
    let paths = v["paths"].as_array().unwrap();
    assert_eq!(paths.len(), 9);
    for p in paths {
        for key in [
            "table",
            "world",
            "planner",
            "path",
            "published",
            "recomputed",
            "match",
        ] {
            assert!(!p[key].is_null(), "{key} in {p}");
        }
        assert!(p["margin_as_given"].as_f64().unwrap() < 0.0);
        assert!(p["margin_mirrored"].is_number());
    }
    // Table 2, PSOD, Easy: the worked example.
    assert_eq!(
        paths[2]["published"],
        serde_json::json!([14.35, 6.19, 0.58])
    );
    assert_eq!(paths[2]["match"], serde_json::json!([true, true, true]));
    let safety_matches = paths.iter().filter(|p| p["match"][2] == true).count();
    assert_eq!(safety_matches, 9);
    let ttests = v["ttests"].as_array().unwrap();
    assert_eq!(ttests.len(), 6);
    assert_eq!(ttests[3]["published"], 1.5e-11);
    assert_eq!(ttests[0]["ours"].as_array().unwrap().len(), 18);
    let (code, text, err) = pathlab(&["paper", "--runs", "3"]);
    assert_eq!(code, 0, "{err}");
    assert!(text.contains("safety 9/9"), "{text}");
}

#[test]
fn paper_html_draws_every_path_in_both_frames() {
    let dir = std::env::temp_dir().join(format!("pathlab-paper-html-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("paper.html");
    let (code, _, err) = pathlab(&[
        "paper",
        "--runs",
        "3",
        "--seed",
        "2",
        "--html",
        file.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    let html = std::fs::read_to_string(&file).unwrap();
    let (_, json, _) = pathlab(&["paper", "--json", "--runs", "3", "--seed", "2"]);
    let v: serde_json::Value = serde_json::from_str(json.trim()).unwrap();
    // One figure per published path, each with one SVG of two panels (as given,
    // mirrored) carrying that path's margins.
    let figures: Vec<&str> = html.split("<figure data-table=").skip(1).collect();
    assert_eq!(figures.len(), 9);
    for (fig, p) in figures.iter().zip(v["paths"].as_array().unwrap()) {
        let fig = &fig[..fig.find("</figure>").unwrap()];
        assert_eq!(fig.matches("<svg").count(), 1);
        let given = format!(
            "as given, margin {:.2} m",
            p["margin_as_given"].as_f64().unwrap()
        );
        let mirrored = format!(
            "mirrored (x, y swapped), margin {:.2} m",
            p["margin_mirrored"].as_f64().unwrap()
        );
        assert!(
            fig.contains(&given) && fig.contains(&mirrored),
            "{given} / {mirrored}"
        );
        // The path's polyline: one marker per printed point in each panel.
        let points = p["path"].as_array().unwrap().len();
        assert!(fig.matches("<circle").count() >= 2 * points, "markers");
    }
    // Every published value with its match: the Hard PSOD misprint, marked.
    assert!(html.contains("<span class=\"mismatch\">14.41 ≠</span>"));
    assert_eq!(html.matches("class=\"mismatch\"").count(), 2);
    assert_eq!(html.matches("class=\"match\"").count(), 25);
    // The p-values: the published row plus 18 of pathlab's, one closest per column.
    let table = &html[html.find("<table class=\"paper-ttests\">").unwrap()..];
    let table = &table[..table.find("</table>").unwrap()];
    assert_eq!(table.matches("<tr").count(), 1 + 1 + 18);
    assert_eq!(table.matches("class=\"closest\"").count(), 6);
    assert!(table.contains("<td>1.500e-11</td>"));
    // A path that cannot be written is refused before any run.
    let (code, _, err) = pathlab(&["paper", "--html", "/nonexistent-dir/paper.html"]);
    assert_eq!(code, 1);
    assert!(err.contains("--html /nonexistent-dir/paper.html"), "{err}");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn reproduce_over_several_seeds_reports_verdict_stability() {
    let args = [
        "reproduce",
        "--runs",
        "2",
        "--seeds",
        "1..3",
        "--worlds",
        "easy",
        "--planners",
        "psofs,psod",
    ];
    let (code, out, err) = pathlab(&[&args[..], &["--json", "--no-timing"]].concat());
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(out.trim()).unwrap();
    assert_eq!(v["experiment"]["seeds"], serde_json::json!([1, 2, 3]));
    let runs = v["runs"].as_array().unwrap();
    assert_eq!(runs.len(), 12);
    let seeds: Vec<u64> = runs.iter().map(|r| r["seed"].as_u64().unwrap()).collect();
    assert_eq!(seeds.iter().filter(|s| **s == 3).count(), 4);
    for set in ["paper", "exact"] {
        let stability = v["stats"][set]["stability"].as_array().unwrap();
        assert_eq!(stability.len(), 3, "{set}: one per metric");
        for row in stability {
            let shares = row["verdicts"].as_array().unwrap();
            let fractions: f64 = shares.iter().map(|s| s["fraction"].as_f64().unwrap()).sum();
            assert!((fractions - 1.0).abs() < 1e-12, "{row}");
        }
    }
    let (code, text, err) = pathlab(&args);
    assert_eq!(code, 0, "{err}");
    assert!(
        text.contains("verdicts across 3 seeds, paper metrics"),
        "{text}"
    );
    for (bad, needle) in [
        ("3..1", "the range is empty"),
        ("1..200", "200 seeds; the most is 100"),
        ("1,2,1", "seeds[2] 1 is listed twice"),
        ("1,x", "\"x\" is not a seed"),
    ] {
        let (code, _, err) = pathlab(&["reproduce", "--seeds", bad]);
        assert_eq!(code, 2, "{bad}");
        assert!(err.contains(needle), "{bad}: {err}");
    }
    let (code, _, err) = pathlab(&["reproduce", "--seed", "2", "--seeds", "1,2"]);
    assert_eq!(code, 2);
    assert!(err.contains("cannot be used with"), "{err}");
    // A planner listed twice is refused as the API refuses it.
    let (code, _, err) = pathlab(&["reproduce", "--runs", "1", "--planners", "psofs,psofs"]);
    assert_eq!(code, 1, "{err}");
    assert!(
        err.contains("planners[1] \"psofs\" is listed twice"),
        "{err}"
    );
}

/// `pathlab benchmark barn DIR` on two BARN worlds from `../shared/data/barn/`
/// (copied into a temp dir): the JSON is the library's `barn::benchmark` of the
/// same worlds, scores follow BARN's formula, and a bad directory is named.
#[test]
fn benchmark_barn_scores_by_barns_rules() {
    let shared = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../shared/data/barn");
    if !shared.exists() {
        eprintln!(
            "SKIPPED: {} is absent (outside data lives in ../shared/)",
            shared.display()
        );
        return;
    }
    let dir = common::barn_subset(&shared, &[3, 297], "barn");
    let d = dir.to_str().unwrap();
    let (code, out, err) = pathlab(&[
        "benchmark",
        "barn",
        d,
        "--runs",
        "2",
        "--planners",
        "astar,psofs",
        "--json",
    ]);
    assert_eq!(code, 0, "{err}");
    let mut served: serde_json::Value = serde_json::from_str(out.trim()).unwrap();
    let mut overall = Vec::new();
    // Each planner's compute per control step, measured as the runs went (so
    // not compared with the library's run below): p50 <= p99, and the flag
    // says whether p99 is within the 20 Hz budget.
    for s in served["summary"].as_array_mut().unwrap() {
        let s = s.as_object_mut().unwrap();
        let p50 = s.remove("step_p50_ms").unwrap().as_f64().unwrap();
        let p99 = s.remove("step_p99_ms").unwrap().as_f64().unwrap();
        let real_time = s.remove("real_time").unwrap().as_bool().unwrap();
        overall.push((s["planner"].as_str().unwrap().to_string(), p99));
        assert!(0.0 <= p50 && p50 <= p99, "{p50} {p99}");
        assert_eq!(real_time, p99 <= 50.0);
        // The 95% intervals hold their estimates (Wilson's is checked against
        // scipy in core/tests/it/stats_scipy.rs).
        for (value, interval) in [("success", "success_ci95"), ("mean_score", "score_ci95")] {
            let v = s[value].as_f64().unwrap();
            let i: Vec<f64> = serde_json::from_value(s[interval].clone()).unwrap();
            assert!(i[0] <= v + 1e-12 && v <= i[1] + 1e-12, "{value} {v} {i:?}");
        }
    }
    // And per world: the overall p99 is no more than the worst world's.
    let mut worst = std::collections::HashMap::<String, f64>::new();
    for row in served["worlds"].as_array_mut().unwrap() {
        let row = row.as_object_mut().unwrap();
        let p99 = row.remove("step_p99_ms").unwrap().as_f64().unwrap();
        assert!(p99 > 0.0, "{p99}");
        let w = worst
            .entry(row["planner"].as_str().unwrap().to_string())
            .or_insert(0.0);
        *w = w.max(p99);
    }
    for (planner, p99) in &overall {
        assert!(*p99 <= worst[planner], "{planner}: {p99} over {:?}", worst);
    }
    // The library over the same worlds.
    use pathlab_core::import::sdf::{import_sdf, Preset, SdfOptions};
    let worlds: Vec<pathlab_core::barn::BarnWorld> = [3, 297]
        .iter()
        .map(|n| {
            let text =
                std::fs::read_to_string(dir.join(format!("worlds/world_{n}.world"))).unwrap();
            let opts = SdfOptions {
                name: Some(format!("world_{n}")),
                preset: Some(Preset::Barn),
                ..SdfOptions::default()
            };
            let mut world = import_sdf(&text, &opts).unwrap();
            let cells = pathlab_core::barn::read_npy_pairs(
                &std::fs::read(dir.join(format!("path_files/path_{n}.npy"))).unwrap(),
            )
            .unwrap();
            world.reference_path =
                pathlab_core::barn::reference_path(&cells, world.start, world.goal);
            pathlab_core::barn::BarnWorld::new(world).unwrap()
        })
        .collect();
    let planners = vec!["astar".to_string(), "psofs".to_string()];
    let library =
        pathlab_core::barn::benchmark(&worlds, &planners, 2, 1, Default::default(), 1).unwrap();
    let mut library = serde_json::to_value(&library).unwrap();
    for s in library["summary"].as_array_mut().unwrap() {
        for timed in ["step_p50_ms", "step_p99_ms", "real_time"] {
            s.as_object_mut().unwrap().remove(timed);
        }
    }
    for row in library["worlds"].as_array_mut().unwrap() {
        row.as_object_mut().unwrap().remove("step_p99_ms");
    }
    assert_eq!(served, library);
    assert_eq!(served["runs"].as_array().unwrap().len(), 8);
    for r in served["runs"].as_array().unwrap() {
        let w = &worlds[usize::from(r["world"] == "world_297")];
        let t_opt = w.optimal_time();
        let t = r["time_s"].as_f64().unwrap();
        let expect = if r["outcome"] == "reached" {
            t_opt / t.clamp(2.0 * t_opt, 8.0 * t_opt)
        } else {
            0.0
        };
        assert!((r["score"].as_f64().unwrap() - expect).abs() < 1e-12, "{r}");
        assert!(t <= 100.0 + 1e-9);
    }
    // Every failing (planner, ending) once, counting exactly its runs, first run first.
    let runs = served["runs"].as_array().unwrap();
    let mut expected = 0;
    for p in ["astar", "psofs"] {
        for ending in ["collision", "timeout", "stuck", "no_path", "missed"] {
            let of: Vec<&serde_json::Value> = runs
                .iter()
                .filter(|r| r["planner"] == p && r["outcome"] == ending)
                .collect();
            let row = served["failures"]
                .as_array()
                .unwrap()
                .iter()
                .find(|f| f["planner"] == p && f["outcome"] == ending);
            match (of.first(), row) {
                (None, None) => {}
                (Some(first), Some(row)) => {
                    expected += 1;
                    assert_eq!(row["runs"], of.len());
                    assert_eq!(row["first_world"], first["world"]);
                    assert_eq!(row["first_run_index"], first["run_index"]);
                }
                (a, b) => panic!("{p} {ending}: runs {a:?}, row {b:?}"),
            }
        }
    }
    assert_eq!(served["failures"].as_array().unwrap().len(), expected);
    assert_eq!(served["summary"][0]["runs"], 4);
    assert_eq!(served["worlds"].as_array().unwrap().len(), 4);
    let (code, text, _) = pathlab(&["benchmark", "barn", d, "--runs", "1", "--planners", "astar"]);
    assert_eq!(code, 0);
    assert!(
        text.contains("BARN: 2 worlds") && text.contains("world_297"),
        "{text}"
    );

    let html = dir.join("barn.html");
    let (code, _, err) = pathlab(&[
        "benchmark",
        "barn",
        d,
        "--runs",
        "1",
        "--planners",
        "astar,psod",
        "--params",
        // Too slow to cover 10 m in 100 s: every run times out.
        r#"{"sim": {"max_speed": 0.05}}"#,
        "--html",
        html.to_str().unwrap(),
    ]);
    assert_eq!(code, 0, "{err}");
    let page = std::fs::read_to_string(&html).unwrap();
    // The standing and difficulty plots, and one plot per (planner, ending)
    // that failed.
    assert_eq!(page.matches("<svg").count(), 4);
    let failures = &page[page.find("<table class=\"barn-failures\">").unwrap()..];
    let failures = &failures[..failures.find("</table>").unwrap()];
    assert_eq!(
        failures
            .matches("<td>timeout</td><td>2</td><td>2</td><td>world_297 run 0</td>")
            .count()
            + failures
                .matches("<td>timeout</td><td>2</td><td>2</td><td>world_3 run 0</td>")
                .count(),
        2,
        "{failures}"
    );
    assert!(
        page.contains("astar in world_3, run 0: timeout")
            || page.contains("astar in world_297, run 0: timeout")
    );
    assert!(
        page.contains("BARN: success per world by difficulty")
            && page.contains("BARN: mean score per world by difficulty")
    );
    let summary = &page[page.find("<table class=\"barn-summary\">").unwrap()..];
    let summary = &summary[..summary.find("</table>").unwrap()];
    assert_eq!(
        summary.matches("<tr>").count(),
        3,
        "a header and two planners"
    );
    assert_eq!(page.matches("<td>world_297</td>").count(), 2);
    // A missing reference path, then a malformed one, then no worlds at all.
    std::fs::remove_file(dir.join("path_files/path_297.npy")).unwrap();
    let (code, _, err) = pathlab(&["benchmark", "barn", d, "--runs", "1"]);
    assert_eq!(code, 1);
    assert!(err.contains("path_297.npy"), "{err}");
    std::fs::write(
        dir.join("path_files/path_297.npy"),
        b"\x93NUMPY\x02\x00\x00\x00",
    )
    .unwrap();
    let (code, _, err) = pathlab(&["benchmark", "barn", d, "--runs", "1"]);
    assert_eq!(code, 1);
    assert!(
        err.contains("path_297.npy") && err.contains("version 2.0"),
        "{err}"
    );
    let (code, _, err) = pathlab(&["benchmark", "barn", "/nonexistent-barn"]);
    assert_eq!(code, 1);
    assert!(err.contains("/nonexistent-barn/worlds"), "{err}");
    std::fs::remove_dir_all(&dir).ok();
}

/// `--robot jackal` starts from docs/barn.md's figures, and --params overrides them
/// field by field.
#[test]
fn the_jackal_profile_and_overrides() {
    let base = [
        "reproduce",
        "--runs",
        "1",
        "--worlds",
        "easy",
        "--planners",
        "astar",
        "--json",
        "--no-timing",
    ];
    let (code, out, err) = pathlab(
        &[
            &base[..],
            &[
                "--robot",
                "jackal",
                "--params",
                // BARN's robot stops when it believes itself within move_base's
                // 0.25 m and is judged on the truth: the paper's 0.1 m radius
                // is tighter than the EKF's pose, so a referee's 0.5 m here.
                r#"{"sim": {"max_speed": 0.3, "goal_tolerance": 0.5}}"#,
            ],
        ]
        .concat(),
    );
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(out.trim()).unwrap();
    let sim = &v["experiment"]["params"]["sim"];
    // BARN's robot: the disc over the wheels' outline, the UST-10, the EKF.
    assert_eq!(sim["footprint"], 0.31);
    assert_eq!(sim["beams"], 720);
    assert_eq!(sim["max_speed"], 0.3);
    assert_eq!(sim["range_max"], 30.0);
    assert!((sim["lidar_fov_deg"].as_f64().unwrap() - 270.0).abs() < 1e-3);
    assert_eq!(sim["pose_estimate"], "ekf");
    assert_eq!(v["runs"][0]["outcome"], "reached");
    // The Jackal pathlab ran before issue 44, by its own name.
    let (code, out, err) = pathlab(&[&base[..], &["--robot", "jackal-kinematic"]].concat());
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(out.trim()).unwrap();
    let sim = &v["experiment"]["params"]["sim"];
    assert_eq!(sim["footprint"], 0.27);
    assert_eq!(sim["beams"], 1081);
    assert_eq!(sim["range_max"], 10.0);
    assert_eq!(sim["pose_estimate"], "odometry");
    let (code, out, _) = pathlab(&base);
    assert_eq!(code, 0);
    let v: serde_json::Value = serde_json::from_str(out.trim()).unwrap();
    assert_eq!(v["experiment"]["params"]["sim"]["footprint"], 0.105);
    let (code, _, err) = pathlab(&[
        "run",
        "--world",
        "easy",
        "--robot",
        "jackal",
        "--params",
        r#"{"sim": {"lidar_fov_deg": 400}}"#,
    ]);
    assert_eq!(code, 1, "{err}");
    assert!(
        err.contains("sim.lidar_fov_deg must be a number > 0 and at most 360"),
        "{err}"
    );
}

/// `pathlab run` on a BARN world: with `--preset barn` it is the run of the
/// world as `benchmark barn` imports it (the library's record, to the byte);
/// without it the paper's start and goal lie outside the world and the error
/// names the option; `--preset` on a world that is not SDF is refused.
#[test]
fn run_reads_a_barn_world_with_its_preset() {
    let Some(mut world) = common::barn_world("barn", 3) else {
        return;
    };
    // A run does not read the reference path (only BARN's score does).
    world.reference_path.clear();
    let file = common::shared_data("barn/worlds/world_3.world").unwrap();
    let file = file.to_str().unwrap();
    let run = [
        "run",
        "--world",
        file,
        "--robot",
        "jackal",
        "--planner",
        "astar",
    ];
    let (code, out, err) = pathlab(&[&run[..], &["--preset", "barn", "--seed", "4"]].concat());
    assert_eq!(code, 0, "{err}");
    let mut printed: pathlab_core::run::RunRecord = serde_json::from_str(out.trim()).unwrap();
    let params = pathlab_core::profile::RobotProfile::Jackal.params();
    let oracle = pathlab_core::run::oracle_length(&world, &params.planner);
    let mut direct = pathlab_core::run::execute(&world, "astar", 4, 0, &params, oracle).unwrap();
    assert_eq!(printed.world, "world_3");
    printed.wall_ms = 0.0;
    direct.wall_ms = 0.0;
    assert!(
        printed == direct,
        "pathlab run differs from the library's run"
    );

    let (code, _, err) = pathlab(&run);
    assert_eq!(code, 1, "{err}");
    assert!(
        err.contains("start (-4.5, -4.5) must lie inside the bounds")
            && err.contains("--preset barn"),
        "{err}"
    );
    let (code, _, err) = pathlab(&["run", "--world", "easy", "--preset", "barn"]);
    assert_eq!(code, 1, "{err}");
    assert!(
        err.contains("--preset applies to a Gazebo SDF file"),
        "{err}"
    );
}

/// Every file `pathlab run --help` names is in the repository (the help once
/// named `src/sim/mod.rs` after it had moved under `core/`).
#[test]
fn run_help_names_files_that_exist() {
    let (code, out, _) = pathlab(&["run", "--help"]);
    assert_eq!(code, 0);
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let named: Vec<&str> = out
        .split(|c: char| c.is_whitespace() || "(),;'\"".contains(c))
        .filter(|w| w.ends_with(".rs") || w.ends_with(".md"))
        .collect();
    assert!(named.len() >= 3, "{out}");
    for file in named {
        assert!(
            root.join(file).is_file(),
            "`run --help` names {file}, which is not there"
        );
    }
}

/// docs/maps.md: a map_server map written by a small generator here (a 40 x 30 room
/// as map_saver writes it: walls 0, free 254, unknown 205 beyond what a robot in the
/// middle saw, top image row first, with its header comment) imports as the
/// generator's grid, rows flipped so that row 0 is the image's bottom; the same
/// pixels as an RGB PNG import the same. Errors name the file and the key or byte.
#[test]
fn ros_maps_import_as_their_generator_drew_them() {
    let dir = std::env::temp_dir().join(format!("pathlab-rosmap-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let (w, h) = (40usize, 30usize);
    // The generator's grid, in map coordinates (y up from the origin).
    let cell = |x: usize, y: usize| -> i8 {
        let seen = (x as i64 - 20).pow(2) + (y as i64 - 15).pow(2) <= 144;
        if !seen {
            -1
        } else if x == 10 || y == 5 {
            100
        } else {
            0
        }
    };
    let pixel = |v: i8| match v {
        100 => 0u8,
        0 => 254,
        _ => 205,
    };
    let mut pgm = format!("P5\n# CREATOR: map_saver.cpp 0.050 m/pix\n{w} {h}\n255\n").into_bytes();
    let mut rgb = Vec::new();
    for row in 0..h {
        for x in 0..w {
            let p = pixel(cell(x, h - 1 - row));
            pgm.push(p);
            rgb.extend([p, p, p]);
        }
    }
    std::fs::write(dir.join("room.pgm"), &pgm).unwrap();
    {
        let file = std::fs::File::create(dir.join("room.png")).unwrap();
        let mut enc = png::Encoder::new(std::io::BufWriter::new(file), w as u32, h as u32);
        enc.set_color(png::ColorType::Rgb);
        enc.set_depth(png::BitDepth::Eight);
        enc.write_header().unwrap().write_image_data(&rgb).unwrap();
    }
    let yaml = |image: &str| {
        format!(
            "image: {image}\nmode: trinary\nresolution: 0.050000\n\
             origin: [-10.000000, -5.000000, 0.000000]\nnegate: 0\n\
             occupied_thresh: 0.65\nfree_thresh: 0.196\n\n"
        )
    };
    for image in ["room.pgm", "room.png"] {
        let file = dir.join(format!("{image}.yaml"));
        std::fs::write(&file, yaml(image)).unwrap();
        let (code, out, err) = pathlab(&["import", file.to_str().unwrap(), "--name", "room"]);
        assert_eq!(code, 0, "{err}");
        let map: serde_json::Value = serde_json::from_str(out.trim()).unwrap();
        assert_eq!(map["name"], "room");
        assert_eq!(
            (map["width"].as_u64(), map["height"].as_u64()),
            (Some(40), Some(30))
        );
        assert_eq!(map["resolution"], 0.05);
        assert_eq!(map["origin"], serde_json::json!([-10.0, -5.0, 0.0]));
        let data = map["data"].as_array().unwrap();
        for y in 0..h {
            for x in 0..w {
                assert_eq!(data[y * w + x], cell(x, y), "{image}: cell ({x}, {y})");
            }
        }
    }
    // Errors: the image it names is missing; a key is missing; the PGM is cut short.
    let missing = dir.join("missing.yaml");
    std::fs::write(&missing, yaml("nowhere.pgm")).unwrap();
    let (code, _, err) = pathlab(&["import", missing.to_str().unwrap()]);
    assert_ne!(code, 0);
    assert!(
        err.contains("nowhere.pgm") && err.contains("missing.yaml"),
        "{err}"
    );
    let no_res = dir.join("no_res.yaml");
    std::fs::write(
        &no_res,
        yaml("room.pgm").replace("resolution: 0.050000\n", ""),
    )
    .unwrap();
    let (_, _, err) = pathlab(&["import", no_res.to_str().unwrap()]);
    assert!(err.contains("missing field `resolution`"), "{err}");
    std::fs::write(dir.join("short.pgm"), &pgm[..pgm.len() - 10]).unwrap();
    let short = dir.join("short.yaml");
    std::fs::write(&short, yaml("short.pgm")).unwrap();
    let (_, _, err) = pathlab(&["import", short.to_str().unwrap()]);
    assert!(
        err.contains("short.pgm: PGM at byte")
            && err.contains("need 1200 bytes, the file has 1190"),
        "{err}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// `pathlab benchmark barn DIR --compare [PLANNER=]FILE` on two of BARN's
/// calibration worlds (`../shared/data/barn-calibration/`, copied into a temp
/// dir) against the published DWA file: the published side's figures are the
/// file's own lines for those worlds (counted here from the text), its scores
/// recomputed on the 2 t_opt scale, the other 23 worlds named as not run; a
/// malformed file is refused before any run, naming its line.
#[test]
fn benchmark_barn_compares_with_a_published_per_run_file() {
    let shared =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../shared/data/barn-calibration");
    if !shared.exists() {
        eprintln!(
            "SKIPPED: {} is absent (outside data lives in ../shared/)",
            shared.display()
        );
        return;
    }
    let indices = [36, 204];
    let dir = common::barn_subset(&shared, &indices, "barn-compare");
    let published = shared.join("results/dwa.txt");
    let spec = format!("astar={}", published.display());
    let d = dir.to_str().unwrap();
    let args = [
        "benchmark",
        "barn",
        d,
        "--robot",
        "jackal",
        "--runs",
        "1",
        "--planners",
        "astar,mppi,psofs-fast",
    ];
    let (code, out, err) = pathlab(&[&args[..], &["--compare", &spec, "--json"]].concat());
    assert_eq!(code, 0, "{err}");
    let doc: serde_json::Value = serde_json::from_str(&out).unwrap();
    let c = &doc["comparisons"][0];
    assert_eq!(
        (c["planner"].as_str(), c["published"].as_str()),
        (Some("astar"), Some("dwa"))
    );
    // The file's lines for the two worlds, read here without pathlab.
    let text = std::fs::read_to_string(&published).unwrap();
    let lines: Vec<Vec<f64>> = text
        .lines()
        .map(|l| l.split_whitespace().map(|f| f.parse().unwrap()).collect())
        .filter(|f: &Vec<f64>| indices.contains(&(f[0] as i64)))
        .collect();
    let overall = &c["overall"]["published"];
    assert_eq!(overall["runs"].as_u64(), Some(lines.len() as u64));
    let success = lines.iter().filter(|f| f[1] == 1.0).count() as f64 / lines.len() as f64;
    assert!((overall["success"].as_f64().unwrap() - success).abs() < 1e-12);
    // Scores on the 2 t_opt scale from each line's time: t_opt is the
    // reference path (start, cells, goal) at 2 m/s.
    let mut total = 0.0;
    for f in &lines {
        let n = f[0] as i64;
        let bytes = std::fs::read(shared.join(format!("path_files/path_{n}.npy"))).unwrap();
        let cells = pathlab_core::barn::read_npy_pairs(&bytes).unwrap();
        let mut points = vec![[-2.25, 3.0]];
        points.extend(cells.iter().map(|c| {
            [
                c[0] as f64 * 0.15 - 0.075 - 4.5,
                c[1] as f64 * 0.15 + 0.075 + 5.0,
            ]
        }));
        points.push([-2.25, 13.0]);
        let length: f64 = points
            .windows(2)
            .map(|p| (p[1][0] - p[0][0]).hypot(p[1][1] - p[0][1]))
            .sum();
        let t_opt = length / 2.0;
        if f[1] == 1.0 {
            total += t_opt / f[4].clamp(2.0 * t_opt, 8.0 * t_opt);
        }
    }
    let score = overall["mean_score"].as_f64().unwrap();
    assert!((score - total / lines.len() as f64).abs() < 1e-9, "{score}");
    // The file's intervals: Wilson's from its counts (the formula, here), and
    // a bootstrap interval around its mean score.
    let (n, z) = (lines.len() as f64, 1.959_963_984_540_054);
    let centre = (success + z * z / (2.0 * n)) / (1.0 + z * z / n);
    let half =
        z * (success * (1.0 - success) / n + z * z / (4.0 * n * n)).sqrt() / (1.0 + z * z / n);
    let wilson: Vec<f64> = serde_json::from_value(c["published_success_ci95"].clone()).unwrap();
    assert!(
        (wilson[0] - (centre - half)).abs() < 1e-9 && (wilson[1] - (centre + half)).abs() < 1e-9
    );
    let boot: Vec<f64> = serde_json::from_value(c["published_score_ci95"].clone()).unwrap();
    assert!(boot[0] <= score && score <= boot[1], "{boot:?}");
    // The new planners ran beside it, by the same rules.
    let summary = doc["summary"].as_array().unwrap();
    assert_eq!(summary.len(), 3);
    for s in summary {
        assert_eq!(s["runs"], 2, "{s}");
    }
    assert_eq!(c["unmatched_worlds"].as_array().unwrap().len(), 23);
    assert_eq!(c["worlds"].as_array().unwrap().len(), 2);
    assert!(c["success_rank"]["worlds"].as_u64() == Some(2));
    // The text and the page.
    let html = dir.join("compare.html");
    let html_arg = html.to_str().unwrap().to_string();
    let svg = dir.join("standing.svg");
    let svg_arg = svg.to_str().unwrap().to_string();
    let (code, text, err) = pathlab(
        &[
            &args[..],
            &["--compare", &spec, "--html", &html_arg, "--svg", &svg_arg],
        ]
        .concat(),
    );
    assert_eq!(code, 0, "{err}");
    // The standing plot: a row for each planner and for the published file.
    let standing = std::fs::read_to_string(&svg).unwrap();
    let doc = roxmltree::Document::parse(&standing).unwrap();
    let labels: Vec<&str> = doc
        .descendants()
        .filter_map(|n| n.text())
        .map(str::trim)
        .collect();
    for label in ["astar", "mppi", "psofs-fast", "dwa (published)"] {
        assert!(labels.contains(&label), "{label} in {labels:?}");
    }
    assert!(
        text.contains("pathlab astar beside dwa") && text.contains("Spearman of per-world success"),
        "{text}"
    );
    let page = std::fs::read_to_string(&html).unwrap();
    assert!(
        page.contains("<section class=\"barn-compare\">")
            && page.contains("(Gazebo) and pathlab astar")
    );
    // A malformed line, and a planner that did not run.
    let bad = dir.join("bad.txt");
    std::fs::write(&bad, "36 1 0 0 20.0 0.2\n36 yes 0 0 20.0 0.2\n").unwrap();
    let (code, _, err) = pathlab(&[&args[..], &["--compare", bad.to_str().unwrap()]].concat());
    assert_eq!(code, 1);
    assert!(err.contains("line 2") && err.contains("\"yes\""), "{err}");
    let (code, _, err) = pathlab(
        &[
            &args[..],
            &["--compare", &format!("dwa={}", published.display())],
        ]
        .concat(),
    );
    assert_eq!(code, 1);
    assert!(err.contains("\"dwa\" is not among --planners"), "{err}");
    std::fs::remove_dir_all(&dir).ok();
}
