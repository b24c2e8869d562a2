//! Clients generated from the contracts, as a researcher in a notebook would
//! make them: `openapi-python-client` (pinned in `.ci/run`) run on the live
//! server's `/openapi.json`, and `grpcio-tools` run on `proto/`, each driving
//! the whole flow over a real socket (`tests/clients/*_flow.py`). The Python
//! side holds every typed answer to the same request over plain HTTP; this side
//! holds the runs, the plan and the path to the library's.
//!
//! Without the tools the tests say so and pass, unless `PATHLAB_REQUIRE_TOOLS`
//! is set (as `.ci/run` does), when they fail.

use crate::common;

use crate::common::Server;
use pathlab_core::experiment::Experiment;
use pathlab_core::run::{Params, RunRecord};
use serde_json::Value;
use std::path::Path;
use std::process::{Command, Output};

const TOKEN: &str = "t0k";

/// Whether python3 has `module` and, if `program` is given, it runs.
fn have(modules: &str, program: Option<&str>) -> bool {
    let python = Command::new("python3")
        .args(["-c", &format!("import {modules}")])
        .output()
        .is_ok_and(|o| o.status.success());
    let program = program.is_none_or(|p| {
        Command::new(p)
            .arg("--version")
            .output()
            .is_ok_and(|o| o.status.success())
    });
    if python && program {
        return true;
    }
    assert!(
        std::env::var_os("PATHLAB_REQUIRE_TOOLS").is_none(),
        "python3 with {modules} (and {program:?}) is required: .ci/run installs them"
    );
    eprintln!("SKIPPED: python3 with {modules} is absent (.ci/run installs it)");
    false
}

fn ok(what: &str, out: Output) -> String {
    let (stdout, stderr) = (
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr),
    );
    assert!(out.status.success(), "{what} failed:\n{stdout}\n{stderr}");
    stdout
}

fn script(name: &str) -> String {
    format!("{}/tests/clients/{name}", env!("CARGO_MANIFEST_DIR"))
}

/// The world the flows upload: Easy, renamed.
fn py_world() -> pathlab_core::world::World {
    let mut w = pathlab_core::world::builtin("easy").unwrap();
    w.name = "py-world".into();
    w
}

/// The experiment both flows submit, as the library runs it.
fn flow_experiment() -> Experiment {
    let mut params = Params::default();
    params.sim.safety_margin = 0.05;
    params.sim.command_latency = 0.05;
    params.sim.lidar_offset = 0.02;
    params.planner.population = 8;
    params.planner.iterations = 10;
    Experiment {
        worlds: vec![py_world()],
        planners: vec!["astar".into(), "psofs".into()],
        runs: 3,
        seed: 7,
        seeds: Vec::new(),
        params,
    }
}

/// The flow's own figures against the library: the experiment's runs, the
/// plan (A* in Easy, seed 3) and the path on the 20 x 10 room.
fn check_against_library(runs: &Value, plan_path: &Value, path: &Value) {
    let stored: Vec<RunRecord> = serde_json::from_value(runs.clone()).unwrap();
    assert_eq!(stored.len(), 6);
    common::assert_same_as_library(stored, &flow_experiment(), false);

    let easy = pathlab_core::world::builtin("easy").unwrap();
    let oracle = pathlab_core::run::oracle_length(&easy, &Params::default().planner);
    let expected =
        pathlab_core::run::execute(&easy, "astar", 3, 0, &Params::default(), oracle).unwrap();
    let got: Vec<[f64; 2]> = serde_json::from_value(plan_path.clone()).unwrap();
    assert_eq!(got, expected.path);

    let room = common::py_room();
    let inflated =
        pathlab_core::paths::Inflated::new(&room, 0.0, 30, pathlab_core::paths::Unknown::Free)
            .unwrap();
    let want = pathlab_core::paths::plan(
        &inflated,
        [-0.5, 0.0],
        [0.5, 0.0],
        pathlab_core::search::Algorithm::Jps,
    )
    .unwrap();
    let got: Vec<[f64; 2]> = serde_json::from_value(path.clone()).unwrap();
    assert_eq!(got, want.path);
    assert!(
        want.length > 1.0,
        "the wall is gone around: {}",
        want.length
    );
}

/// What openapi-python-client printed that drops something. Left out: the
/// responses and bodies of media types it does not parse (images, text, XML
/// and OpenMetrics text), which the generated functions still return as bytes.
fn dropped(generator_output: &str) -> Vec<String> {
    let tolerated = [
        "image/",
        "text/",
        "application/xml",
        "application/openmetrics-text",
    ];
    let mut out = Vec::new();
    let blocks: Vec<&str> = generator_output.split("\n\n").collect();
    for (i, block) in blocks.iter().enumerate() {
        let line = block.trim();
        // A warning's block names what; the next block says why.
        if !(line.starts_with("WARNING") || line.starts_with("Unable to")) {
            continue;
        }
        let detail = format!("{line} {}", blocks.get(i + 1).unwrap_or(&""));
        let first = detail.lines().take(3).collect::<Vec<_>>().join(" ");
        if line.contains("will not be generated")
            || line.starts_with("Unable to")
            || !tolerated.iter().any(|t| first.contains(t))
        {
            out.push(first);
        }
    }
    out
}

/// What the generator printed for a document with a one-element `oneOf`
/// beside an object default (trimmed): the drops are found, the image and
/// OpenMetrics responses are not counted.
#[test]
fn generator_drops_are_told_from_tolerated_media_types() {
    let printed = "Generating /tmp/x\nWarning(s) encountered while generating. Client was \
        generated, but some pieces may be missing\n\nWARNING parsing GET /metrics within \
        operations.\n\nCannot parse response for status code <object> (Unsupported \
        content_type application/openmetrics-text), response will be omitted from generated \
        client\n\n{\n  \"x\": 1\n}\n\nWARNING parsing GET /v1/experiments within \
        experiments.\n\nCannot parse response for status code <object> (Could not find \
        reference in parsed models or enums), response will be omitted from generated \
        client\n\n{\n}\n\nWARNING parsing POST /v1/experiments within experiments. Endpoint \
        will not be generated.\n\nCould not find reference in parsed models or enums\n\n\n\
        WARNING parsing GET /v1/maps/{id}/map.png within maps.\n\nCannot parse response for \
        status code <object> (Unsupported content_type image/png), response will be omitted \
        from generated client\n\nUnable to process schema /components/schemas/Params:\n\n\
        ModelProperty cannot have a default value\n";
    let found = dropped(printed);
    let joined = found.join(" | ");
    for what in [
        "GET /v1/experiments within",
        "POST /v1/experiments within",
        "Unable to process schema",
    ] {
        assert!(joined.contains(what), "{what} not found in {found:#?}");
    }
    assert!(
        !joined.contains("/metrics") && !joined.contains("map.png"),
        "{found:#?}"
    );
}

#[test]
fn the_generated_openapi_client_runs_the_whole_flow() {
    if !have("httpx, attrs, dateutil", Some("openapi-python-client")) {
        return;
    }
    let server = Server::start("sqlite::memory:", &["--token", TOKEN, "--workers", "2"]);
    let dir = common::scratch("openapi-client");
    let package = dir.join("pathlab_client");
    let generated = Command::new("openapi-python-client")
        .args(["generate", "--meta", "none", "--url"])
        .arg(server.url("/openapi.json"))
        .arg("--output-path")
        .arg(&package)
        .output()
        .unwrap();
    let printed = format!(
        "{}\n{}",
        String::from_utf8_lossy(&generated.stdout),
        String::from_utf8_lossy(&generated.stderr)
    );
    assert!(generated.status.success(), "{printed}");
    let dropped = dropped(&printed);
    assert!(dropped.is_empty(), "the generator dropped: {dropped:#?}");
    // Every JSON operation is there as a module of its tag.
    for (tag, op) in [
        ("experiments", "submit_experiment"),
        ("experiments", "cancel_experiment"),
        ("planning", "plan"),
        ("planning", "evaluate"),
        ("maps", "plan_path"),
        ("results", "list_runs"),
    ] {
        let file = package.join("api").join(tag).join(format!("{op}.py"));
        assert!(file.exists(), "{} was not generated", file.display());
    }

    let world = dir.join("py-world.json");
    std::fs::write(&world, serde_json::to_string(&py_world()).unwrap()).unwrap();
    let out = Command::new("python3")
        .arg(script("openapi_client_flow.py"))
        .arg(server.url(""))
        .arg(TOKEN)
        .arg(&world)
        .env("PYTHONPATH", &dir)
        .output()
        .unwrap();
    let v: Value = serde_json::from_str(&ok("the OpenAPI client's flow", out)).unwrap();
    check_against_library(
        &v["experiment"]["runs"],
        &v["plan"]["path"],
        &v["path"]["path"],
    );
    assert_eq!(v["reached"], 6);
    let _ = std::fs::remove_dir_all(&dir);
}

/// The Python modules `grpcio-tools` writes for `proto/` into `dir`.
fn generate_grpc_stubs(dir: &Path) {
    let proto = concat!(env!("CARGO_MANIFEST_DIR"), "/proto");
    let out = Command::new("python3")
        .args(["-m", "grpc_tools.protoc", "-I", proto])
        .arg(format!("--python_out={}", dir.display()))
        .arg(format!("--grpc_python_out={}", dir.display()))
        .arg(format!("{proto}/pathlab/v1/pathlab.proto"))
        .output()
        .unwrap();
    ok("grpc_tools.protoc", out);
}

#[test]
fn the_generated_grpc_stubs_run_the_whole_flow() {
    if !have("grpc, grpc_tools", None) {
        return;
    }
    let server = Server::start("sqlite::memory:", &["--token", TOKEN, "--workers", "2"]);
    let dir = common::scratch("grpc-stubs");
    generate_grpc_stubs(&dir);
    let world = dir.join("py-world.json");
    std::fs::write(&world, serde_json::to_string(&py_world()).unwrap()).unwrap();
    let out = Command::new("python3")
        .arg(script("grpc_stubs_flow.py"))
        .arg(server.grpc.trim_start_matches("http://"))
        .arg(server.url(""))
        .arg(TOKEN)
        .arg(&world)
        .env("PYTHONPATH", &dir)
        .output()
        .unwrap();
    let v: Value = serde_json::from_str(&ok("the gRPC stubs' flow", out)).unwrap();
    check_against_library(
        &v["experiment"]["runs"],
        &v["plan"]["path"],
        &v["path"]["path"],
    );
    assert_eq!(v["reached"], 6);
    let _ = std::fs::remove_dir_all(&dir);
}

/// The `python` blocks of the book's "From Python" page (docs/python.md), in order.
fn python_page_examples() -> Vec<String> {
    let page = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/docs/python.md"))
        .expect("docs/python.md, the book's From Python page");
    page.split("```python\n")
        .skip(1)
        .map(|block| block[..block.find("```").expect("a closed block")].to_string())
        .collect()
}

#[test]
fn the_python_page_examples_run_as_written() {
    if !have(
        "httpx, attrs, dateutil, grpc, grpc_tools",
        Some("openapi-python-client"),
    ) {
        return;
    }
    let examples = python_page_examples();
    assert_eq!(examples.len(), 2, "REST and gRPC");
    let server = Server::start("sqlite::memory:", &["--workers", "2"]);
    let dir = common::scratch("readme-python");
    let generated = Command::new("openapi-python-client")
        .args(["generate", "--meta", "none", "--url"])
        .arg(server.url("/openapi.json"))
        .arg("--output-path")
        .arg(dir.join("pathlab_client"))
        .output()
        .unwrap();
    ok("openapi-python-client", generated);
    generate_grpc_stubs(&dir);
    let run = |code: &str| {
        let out = Command::new("python3")
            .args(["-c", code])
            .env("PYTHONPATH", &dir)
            .env("PATHLAB_URL", server.url(""))
            .env("PATHLAB_GRPC", server.grpc.trim_start_matches("http://"))
            .output()
            .unwrap();
        ok("a From Python example", out)
    };
    let rest = run(&examples[0]);
    assert!(
        rest.contains("'reference': 'psofs'") && rest.contains("'rows'"),
        "{rest}"
    );
    let grpc = run(&examples[1]);
    assert!(grpc.contains("10 of 10\n"), "{grpc}");
    assert!(grpc.contains("reference: \"psofs\""), "{grpc}");
    let _ = std::fs::remove_dir_all(&dir);
}

/// The book's control-stream client (docs/control-stream.md), run as written: a
/// unicycle in Python driven by `astar` over `Drive/Session` arrives within
/// the Burger's goal tolerance.
#[test]
fn the_drive_client_on_its_page_arrives() {
    if !have("grpc, grpc_tools", None) {
        return;
    }
    let page = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/docs/control-stream.md"
    ))
    .expect("docs/control-stream.md, the book's control-stream page");
    let block = &page[page.find("```python\n").expect("a python block") + 10..];
    let code = &block[..block.find("```").expect("a closed block")];
    assert!(code.lines().count() <= 16, "{} lines", code.lines().count());
    let server = Server::start("sqlite::memory:", &["--workers", "0"]);
    let dir = common::scratch("readme-drive");
    generate_grpc_stubs(&dir);
    let out = Command::new("python3")
        .args(["-c", code])
        .env("PYTHONPATH", &dir)
        .env("PATHLAB_GRPC", server.grpc.trim_start_matches("http://"))
        .output()
        .unwrap();
    let printed = ok("the book's drive client", out);
    let words: Vec<&str> = printed.split_whitespace().collect();
    assert_eq!(words.first(), Some(&"DRIVE_STATE_ARRIVED"), "{printed}");
    let (x, y): (f64, f64) = (words[1].parse().unwrap(), words[2].parse().unwrap());
    assert!((x - 4.0).hypot(y - 3.0) <= 0.1 + 0.01, "{printed}");
    let _ = std::fs::remove_dir_all(&dir);
}

/// Issue 43's hostile clients as grpcio makes them, with its own default
/// windows (which absorbed about 1,900 answers before the server saw a stall
/// and kept the session's place 95 s and more): on one channel, a client that
/// stops reading but sends at 20 Hz ends with DEADLINE_EXCEEDED within the
/// idle deadline's reach, a flooder as soon as it meets either bound, and three
/// sessions keeping to the protocol on the same channel end as they chose, in
/// OK (`tests/clients/hostile_drive.py`).
#[test]
fn grpcio_clients_that_stop_reading_or_flood_end_alone() {
    if !have("grpc, grpc_tools", None) {
        return;
    }
    let server = Server::start(
        "sqlite::memory:",
        &["--workers", "0", "--drive-idle-seconds", "1"],
    );
    let dir = common::scratch("hostile-drive");
    generate_grpc_stubs(&dir);
    let out = Command::new("python3")
        .arg(script("hostile_drive.py"))
        .env("PYTHONPATH", &dir)
        .env("PATHLAB_GRPC", server.grpc.trim_start_matches("http://"))
        .output()
        .unwrap();
    let printed = ok("the hostile grpcio clients", out);
    let results: Value = serde_json::from_str(printed.trim()).unwrap();
    for k in 0..3 {
        let steady = &results[format!("steady{k}")];
        assert_eq!(steady["code"], "OK", "{results}");
        assert!(steady["read"].as_u64().unwrap() > 20, "{results}");
    }
    assert_eq!(results["unread"]["code"], "DEADLINE_EXCEEDED", "{results}");
    // About 20 answers in the deadline's second, of the 80 it was sent.
    assert!(
        results["unread"]["read"].as_u64().unwrap() < 40,
        "{results}"
    );
    let says = |what: &str, needle: &str| {
        results[what]["message"]
            .as_str()
            .is_some_and(|m| m.contains(needle))
    };
    assert!(
        says("unread", "read no answer from sequence 2 on"),
        "{results}"
    );
    // Whichever bound the flood meets first: more than 16 messages ahead of
    // their answers (when the server falls behind), or answers unread for the
    // idle deadline (when it keeps up with grpcio's sending, as here).
    let flood = &results["flood"];
    assert!(
        (flood["code"] == "RESOURCE_EXHAUSTED" && says("flood", "ahead of their answers"))
            || (flood["code"] == "DEADLINE_EXCEEDED"
                && says("flood", "read no answer from sequence 2 on")),
        "{results}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// The `pathlab` Python package (`python/`, issue 46; `.ci/run` installs it
/// with `pip install ./python[test]`): its pytest suite, against `pathlab
/// serve` of this build: the generated code against `proto/`, the client's
/// t-tests against SciPy's, episodes, Gymnasium's checker on both
/// environments, the vector environment, a service started on its own, and
/// the book's example as written.
#[test]
fn the_python_package_passes_its_tests() {
    if !have("pathlab, gymnasium, pytest, grpc_tools", None) {
        return;
    }
    let out = Command::new("python3")
        .args([
            "-m",
            "pytest",
            "-q",
            "-p",
            "no:cacheprovider",
            "python/tests",
        ])
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .env("PATHLAB_BIN", env!("CARGO_BIN_EXE_pathlab"))
        .output()
        .unwrap();
    let stdout = ok("pytest python/tests", out);
    eprintln!("{stdout}");
}
