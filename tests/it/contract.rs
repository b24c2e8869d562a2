//! The API's contract, checked by an outside fuzzer: schemathesis (PyPI) reads
//! `/openapi.json` from a server this test starts and sends it thousands of
//! requests, valid and invalid, with `--checks all` over every operation in the
//! examples, coverage, fuzzing and stateful phases (the stateful phase walks the
//! document's links: submit -> get -> runs -> pareto -> t-tests -> plots ->
//! cancel). Any finding fails the test. The seed and the number of examples are
//! fixed; `tests/schemathesis/` holds the configuration and the hooks (which keep
//! every generated run cheap without changing whether a request is valid).
//!
//! `.ci/run` installs schemathesis and sets `PATHLAB_REQUIRE_TOOLS=1`, so that in CI
//! a missing fuzzer is a failure, not a skip.

use crate::common::Server;
use std::path::PathBuf;
use std::process::Command;

const MAX_RUNS: &str = "12";

/// schemathesis's command line through the interpreter (its console script may
/// not be on PATH; the package has no `__main__`).
const CLI: &str = "import sys; from schemathesis.cli import schemathesis; sys.argv[0] = 'schemathesis'; schemathesis()";

fn schemathesis() -> bool {
    Command::new("python3")
        .args(["-c", CLI, "--version"])
        .output()
        .is_ok_and(|o| o.status.success())
}

/// Whether `GET /healthz` answers 200 within 5 s (plain HTTP/1.0 on a socket).
fn answers_health(http: &str) -> bool {
    use std::io::{Read, Write};
    let addr = http.trim_start_matches("http://");
    let Ok(mut s) = std::net::TcpStream::connect(addr) else {
        return false;
    };
    let _ = s.set_read_timeout(Some(std::time::Duration::from_secs(5)));
    if s.write_all(b"GET /healthz HTTP/1.0\r\n\r\n").is_err() {
        return false;
    }
    let mut reply = String::new();
    let _ = s.read_to_string(&mut reply);
    reply.starts_with("HTTP/1.0 200") || reply.starts_with("HTTP/1.1 200")
}

/// `POST path` with a JSON body and the token (plain HTTP/1.0 on a socket); the
/// status line.
fn post_json(http: &str, path: &str, token: &str, body: &str) -> String {
    use std::io::{Read, Write};
    let mut s = std::net::TcpStream::connect(http.trim_start_matches("http://")).unwrap();
    write!(
        s,
        "POST {path} HTTP/1.0\r\nAuthorization: Bearer {token}\r\n\
         Content-Type: application/json\r\nContent-Length: {}\r\n\r\n{body}",
        body.len()
    )
    .unwrap();
    let mut reply = String::new();
    s.read_to_string(&mut reply).unwrap();
    reply.lines().next().unwrap_or("").to_string()
}

#[test]
fn schemathesis_finds_nothing() {
    if !schemathesis() {
        assert!(
            std::env::var_os("PATHLAB_REQUIRE_TOOLS").is_none(),
            "schemathesis is required here (pip install schemathesis)"
        );
        eprintln!("SKIPPED: schemathesis is not installed (.ci/run installs it)");
        return;
    }
    let server = Server::start(
        "sqlite::memory:",
        &[
            "--token",
            "fuzz-token",
            "--workers",
            "2",
            "--max-runs",
            MAX_RUNS,
            "--max-queued-runs",
            "48",
        ],
    );
    // The map that path queries the fuzzer sends name (see hooks.py).
    let mut map = pathlab_core::occupancy::indoor(100);
    map.name = "fuzz-map".into();
    let status = post_json(&server.http, "/v1/maps", "fuzz-token", &map.to_json());
    assert!(status.contains(" 201 "), "{status}");
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/schemathesis");
    let reports = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("schemathesis");
    let _ = std::fs::remove_dir_all(&reports);
    std::fs::create_dir_all(&reports).unwrap();
    // Run from the reports directory: schemathesis keeps a cache (.schemathesis/)
    // in its working directory, which must not land in the checkout, nor carry
    // findings from one run into the next.
    let out = Command::new("python3")
        .current_dir(&reports)
        .args(["-c", CLI, "--config-file"])
        .arg(dir.join("schemathesis.toml"))
        .arg("run")
        .arg(server.url("/openapi.json"))
        .args(["--checks", "all"])
        .args(["--phases", "examples,coverage,fuzzing,stateful"])
        .args(["--seed", "1", "--max-examples", "30", "--workers", "1"])
        .args(["--request-timeout", "60", "--no-color"])
        .args(["-H", "Authorization: Bearer fuzz-token"])
        .args(["--report", "junit,har", "--report-dir"])
        .arg(&reports)
        .env("SCHEMATHESIS_HOOKS", "hooks")
        .env("PYTHONPATH", &dir)
        .env("PATHLAB_MAX_RUNS", MAX_RUNS)
        .output()
        .expect("schemathesis runs");
    let stdout = String::from_utf8_lossy(&out.stdout);
    eprintln!("{stdout}{}", String::from_utf8_lossy(&out.stderr));
    eprintln!("reports: {}", reports.display());
    let alive = answers_health(&server.http);
    if !out.status.success() || !alive {
        let log = server.log.lock().unwrap();
        let tail: Vec<&String> = log.iter().rev().take(60).collect();
        for line in tail.into_iter().rev() {
            eprintln!("server: {line}");
        }
    }
    assert!(alive, "the server stopped answering");
    assert!(
        out.status.success(),
        "schemathesis found problems (see above)"
    );
    // It really ran every phase and operation, and walked the links.
    assert!(stdout.contains("30 selected / 30 total"), "operations");
    for phase in ["Coverage", "Fuzzing", "Stateful"] {
        assert!(
            stdout.contains(&format!("✅  {phase}")),
            "{phase} did not pass"
        );
    }
    let panics: Vec<String> = server
        .log
        .lock()
        .unwrap()
        .iter()
        .filter(|l| l.contains("panicked"))
        .cloned()
        .collect();
    assert!(panics.is_empty(), "the server panicked: {panics:#?}");
}
