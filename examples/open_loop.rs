//! pathlab's simulated robot driven open loop: a command sequence in, the
//! poses out, through the same velocity controller (`sim::base`) and
//! kinematics (`sim::robot`) a run uses. `scripts/open_loop.py` sets these
//! beside MuJoCo's Jackal (issue 32, part 3).
//!
//! ```sh
//! echo '{"robot": "jackal", "dt": 0.05, "commands": [[0.5, 0.0], [0.5, 0.1]]}' \
//!     | cargo run --release --example open_loop
//! ```
//!
//! Reads `{"robot": "burger"|"jackal", "dt": s, "sim": {overrides},
//! "commands": [[v, w], ...]}` (one command a control period) and prints
//! `[[t, x, y, θ], ...]` after each period, from (0, 0) facing +x.

use pathlab_core::profile::RobotProfile;
use pathlab_core::seed::wheel_rng;
use pathlab_core::sim::base::Base;
use pathlab_core::sim::robot::Robot;
use std::io::Read;

#[derive(serde::Deserialize)]
struct Sequence {
    robot: RobotProfile,
    dt: f64,
    #[serde(default)]
    sim: serde_json::Value,
    commands: Vec<[f64; 2]>,
}

fn main() -> Result<(), String> {
    let mut text = String::new();
    std::io::stdin()
        .read_to_string(&mut text)
        .map_err(|e| format!("reading stdin: {e}"))?;
    let seq: Sequence = serde_json::from_str(&text).map_err(|e| format!("the sequence: {e}"))?;
    let mut overrides = match seq.sim {
        serde_json::Value::Null => serde_json::json!({}),
        v => v,
    };
    overrides["dt"] = seq.dt.into();
    let params = seq
        .robot
        .params_with(&serde_json::json!({ "sim": overrides }))
        .map_err(|e| e.to_string())?;
    let cfg = &params.sim;
    let mut robot = Robot::at([0.0, 0.0], 0.0);
    let mut base = Base::new();
    let mut noise = wheel_rng(1, "open-loop", 0);
    let mut poses = Vec::with_capacity(seq.commands.len());
    for (k, [v, w]) in seq.commands.iter().enumerate() {
        let step = k as u64;
        base.command(step, *v, *w, cfg);
        base.step(&mut robot, step, cfg, &mut noise);
        poses.push([(k + 1) as f64 * cfg.dt, robot.x, robot.y, robot.theta]);
    }
    println!(
        "{}",
        serde_json::to_string(&poses).expect("numbers serialise")
    );
    Ok(())
}
