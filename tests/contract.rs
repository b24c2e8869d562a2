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

mod common;

use common::Server;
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
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/schemathesis");
    let reports = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("schemathesis");
    let _ = std::fs::remove_dir_all(&reports);
    let out = Command::new("python3")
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
    assert!(
        out.status.success(),
        "schemathesis found problems (see above)"
    );
    // It really ran every phase and operation, and walked the links.
    assert!(stdout.contains("21 selected / 21 total"), "operations");
    for phase in ["Coverage", "Fuzzing", "Stateful"] {
        assert!(
            stdout.contains(&format!("✅  {phase}")),
            "{phase} did not pass"
        );
    }
    assert!(!server.logged("panicked"), "the server panicked");
}
