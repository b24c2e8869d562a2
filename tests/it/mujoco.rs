//! The Jackal in MuJoCo (issue 32): `scripts/mujoco_barn.py` drives BARN's
//! calibration world_36 with pathlab's `dwa` through the control stream of a
//! real server on a real socket, writes BARN's per-run line, and `pathlab
//! benchmark barn --compare` reads that file as it reads Gazebo's. Needs
//! `../shared/` and python3 with scripts/requirements-mujoco.txt (`.ci/run`
//! installs it).

use crate::common;

use crate::common::Server;
use std::process::Command;

/// Whether python3 has MuJoCo and gRPC; without them the test is skipped,
/// or fails where `.ci/run` requires its tools.
fn have_mujoco() -> bool {
    let ok = Command::new("python3")
        .args(["-c", "import mujoco, grpc, grpc_tools, numpy"])
        .output()
        .is_ok_and(|o| o.status.success());
    if !ok {
        assert!(
            std::env::var_os("PATHLAB_REQUIRE_TOOLS").is_none(),
            "python3 with mujoco, grpcio, grpcio-tools and numpy is required: .ci/run installs them"
        );
        eprintln!("SKIPPED: python3 with mujoco and grpcio is absent (.ci/run installs them)");
    }
    ok
}

/// `dwa` at its 0.5 m/s drives BARN's robot (the session's `jackal` profile:
/// the UST-10 at its mount, the laser's mass, the EKF's pose, BARN's clock;
/// MuJoCo's pyramidal cone) through world_36 to the goal without a contact, in
/// a time beside Gazebo's (its ten published runs: all successes, 20.2-21.1 s),
/// and the per-run file it writes is one `pathlab benchmark barn --compare`
/// reads.
#[test]
fn mujoco_drives_a_barn_world_through_the_stream() {
    let Some(shared) = common::shared_data("barn-calibration") else {
        return;
    };
    if !have_mujoco() {
        return;
    }
    let server = Server::start("sqlite::memory:", &["--workers", "0"]);
    let dir = common::scratch("mujoco");
    let out = dir.join("mujoco_dwa.txt");
    let script = concat!(env!("CARGO_MANIFEST_DIR"), "/scripts/mujoco_barn.py");
    let run = Command::new("python3")
        .arg(script)
        .arg(&shared)
        .args([
            "--planners",
            "dwa",
            "--runs",
            "1",
            "--seed",
            "1",
            "--worlds",
            "36",
        ])
        .args(["--server", server.grpc.trim_start_matches("http://")])
        .args(["--pathlab", env!("CARGO_BIN_EXE_pathlab")])
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    let log = String::from_utf8_lossy(&run.stderr);
    assert!(run.status.success(), "{log}");
    let text = std::fs::read_to_string(&out).unwrap();
    let fields: Vec<f64> = text
        .split_whitespace()
        .map(|f| f.parse().unwrap())
        .collect();
    assert_eq!(fields.len(), 6, "{text}");
    let (world, success, collision, timeout, time) =
        (fields[0], fields[1], fields[2], fields[3], fields[4]);
    assert_eq!(
        (world, success, collision, timeout),
        (36.0, 1.0, 0.0, 0.0),
        "{text}\n{log}"
    );
    assert!((17.0..=25.0).contains(&time), "{time} s");
    // The file read as Gazebo's are, beside pathlab's own run of the world.
    let subset = common::barn_subset(&shared, &[36], "mujoco-compare");
    let spec = format!("dwa={}", out.display());
    let subset = subset.to_str().unwrap();
    let compared = common::pathlab_output(&[
        "benchmark",
        "barn",
        subset,
        "--robot",
        "jackal",
        "--runs",
        "1",
        "--planners",
        "dwa",
        "--compare",
        &spec,
        "--json",
    ]);
    let doc: serde_json::Value = serde_json::from_slice(&compared).unwrap();
    let published = &doc["comparisons"][0]["overall"]["published"];
    assert_eq!(published["runs"].as_u64(), Some(1), "{published}");
    assert_eq!(published["success"].as_f64(), Some(1.0), "{published}");
    let _ = std::fs::remove_dir_all(&dir);
    let _ = std::fs::remove_dir_all(subset);
}
