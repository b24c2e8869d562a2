//! The stored form of an experiment's spec: its own serde shape, versioned, so
//! that renaming a field of a Rust struct (`ExperimentSpec`, `SimConfig`,
//! `PlannerConfig`) does not break experiments already in a database.
//!
//! Format 1 is what pathlab has stored since experiments were first kept (rows
//! written before the `format` key existed are format 1 too): the spec's keys,
//! the robot by name, and the parameters as two objects of named values, `sim`
//! and `planner`, under the names of [`SIM_NAMES`] and [`PLANNER_NAMES`]. Reading
//! lays the stored parameters over the robot's own (a parameter added since the
//! row was written takes the robot's value), after translating each stored name
//! to today's field; a stored name no table knows is damage, and says which.
//!
//! A Rust field renamed is one line here: `(stored name, new field name)`. The
//! tests read `tests/fixtures/stored-specs-v1.jsonl`, two specs as pathlab
//! stored them before this module existed (every parameter present, resolved),
//! and fail if a rename forgot its line.

use super::{ExperimentSpec, SpecError};
use pathlab_core::profile::RobotProfile;
use serde::{Deserialize, Serialize};
use serde_json::{Map, Value};

/// The stored format this code writes. Format 2 (issue 44) is format 1 with
/// one meaning changed: the robot "jackal" is BARN's robot as BARN runs it, so a
/// format 1 row's "jackal" reads as "jackal_kinematic", the profile it ran with.
pub const FORMAT: u32 = 2;

/// Stored simulation parameter names that differ from today's `SimConfig`
/// fields: (stored, field). Empty while the two agree.
pub const SIM_NAMES: &[(&str, &str)] = &[];

/// Stored planner parameter names that differ from today's `PlannerConfig`
/// fields: (stored, field).
pub const PLANNER_NAMES: &[(&str, &str)] = &[];

#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct StoredSpec {
    #[serde(default = "format_one")]
    format: u32,
    worlds: Vec<String>,
    planners: Vec<String>,
    runs: u32,
    seed: u64,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    seeds: Option<Vec<u64>>,
    #[serde(default = "burger")]
    robot: String,
    params: StoredParams,
    #[serde(default)]
    priority: u32,
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    external: Vec<String>,
}

#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct StoredParams {
    #[serde(default)]
    sim: Map<String, Value>,
    #[serde(default)]
    planner: Map<String, Value>,
}

fn format_one() -> u32 {
    1
}

fn burger() -> String {
    "burger".into()
}

fn robot_name(r: RobotProfile) -> &'static str {
    match r {
        RobotProfile::Burger => "burger",
        RobotProfile::Jackal => "jackal",
        RobotProfile::JackalKinematic => "jackal_kinematic",
    }
}

fn robot_of(name: &str) -> Option<RobotProfile> {
    match name {
        "burger" => Some(RobotProfile::Burger),
        "jackal" => Some(RobotProfile::Jackal),
        "jackal_kinematic" => Some(RobotProfile::JackalKinematic),
        _ => None,
    }
}

/// Renames the keys of `map` by `table`, from column `from` to column `to`.
fn rename(
    map: Map<String, Value>,
    table: &[(&str, &str)],
    stored_to_field: bool,
) -> Map<String, Value> {
    map.into_iter()
        .map(|(k, v)| {
            let renamed = table.iter().find_map(|&(stored, field)| {
                let (from, to) = if stored_to_field {
                    (stored, field)
                } else {
                    (field, stored)
                };
                (from == k).then(|| to.to_string())
            });
            (renamed.unwrap_or(k), v)
        })
        .collect()
}

fn object(v: Value) -> Map<String, Value> {
    match v {
        Value::Object(m) => m,
        _ => Map::new(),
    }
}

/// The spec as the store keeps it (format [`FORMAT`]).
pub fn encode(spec: &ExperimentSpec) -> String {
    // Through text, not `to_value`: an f32 widened to f64 would be written with
    // f64 digits (0.8500000238418579 for 0.85).
    let params: Value =
        serde_json::from_str(&serde_json::to_string(&spec.params).expect("params serialise"))
            .expect("serde_json reads what it writes");
    let mut params = object(params);
    let sim = object(params.remove("sim").unwrap_or_default());
    let planner = object(params.remove("planner").unwrap_or_default());
    let stored = StoredSpec {
        format: FORMAT,
        worlds: spec.worlds.clone(),
        planners: spec.planners.clone(),
        runs: spec.runs,
        seed: spec.seed,
        seeds: spec.seeds.clone(),
        robot: robot_name(spec.robot).into(),
        params: StoredParams {
            sim: rename(sim, SIM_NAMES, false),
            planner: rename(planner, PLANNER_NAMES, false),
        },
        priority: spec.priority,
        external: spec.external.clone(),
    };
    serde_json::to_string(&stored).expect("stored specs serialise")
}

/// A spec the store kept, in any format this code reads.
pub fn decode(text: &str) -> Result<ExperimentSpec, SpecError> {
    let stored: StoredSpec =
        serde_json::from_str(text).map_err(|e| SpecError::Stored(e.to_string()))?;
    if !(1..=FORMAT).contains(&stored.format) {
        return Err(SpecError::Stored(format!(
            "format {} is not one this pathlab reads (it reads formats 1 to {FORMAT})",
            stored.format
        )));
    }
    let robot = match robot_of(&stored.robot) {
        // Before format 2 the Jackal profile was the kinematic one.
        Some(RobotProfile::Jackal) if stored.format == 1 => Some(RobotProfile::JackalKinematic),
        Some(RobotProfile::JackalKinematic) if stored.format == 1 => None,
        r => r,
    }
    .ok_or_else(|| SpecError::Stored(format!("unknown robot {:?}", stored.robot)))?;
    let overrides = serde_json::json!({
        "sim": rename(stored.params.sim, SIM_NAMES, true),
        "planner": rename(stored.params.planner, PLANNER_NAMES, true),
    });
    let params = robot
        .params_under(&overrides, "params")
        .map_err(|e| SpecError::Stored(e.to_string()))?;
    Ok(ExperimentSpec {
        worlds: stored.worlds,
        planners: stored.planners,
        runs: stored.runs,
        seed: stored.seed,
        seeds: stored.seeds,
        robot,
        params,
        priority: stored.priority,
        external: stored.external,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Stored by pathlab at 091de64 (before this module), from
    /// `{"worlds":["easy","hard"],"planners":["psofs","astar"],"runs":3,
    /// "seeds":[4,9],"robot":"jackal","priority":7,"params":{"sim":{"max_speed":0.4,
    /// "safety_margin":0.07},"planner":{"population":25}}}` and
    /// `{"worlds":["medium"],"planners":["psod"],"runs":2,"seed":5}`.
    const OLD: &str = include_str!("../../tests/fixtures/stored-specs-v1.jsonl");

    /// Simulation fields added after the fixture was stored (issue 22).
    const ADDED_SINCE_FIXTURE: &[&str] = &[
        "footprint_length",
        "footprint_width",
        "body_margin",
        "command_latency",
        "command_timeout",
        "velocity_lag",
        "scan_latency",
        "lidar_offset",
        "turn_slip",
        "wheel_noise",
        "traction",
        "mass",
        "yaw_inertia",
        "wheelbase",
        "track",
        "wheel_separation_multiplier",
        "creep_speed",
        "com_offset",
        "friction",
        "pose_estimate",
        "imu_yaw_noise",
        "imu_yaw_drift",
        "imu_rate_noise",
        "imu_rate_drift",
        "clock_start_distance",
        "arrival_tolerance",
        "costmap_footprint_length",
        "costmap_footprint_width",
    ];

    /// Planner fields added after the fixture was stored (issue 23).
    const PLANNER_ADDED_SINCE_FIXTURE: &[&str] = &[
        "fast_corner_speed",
        "fast_crawl_speed",
        "fast_heading_tolerance",
    ];

    #[test]
    fn specs_stored_before_the_format_key_read_back_as_submitted() {
        let mut lines = OLD.lines();
        let jackal = decode(lines.next().unwrap()).unwrap();
        assert_eq!(jackal.worlds, ["easy", "hard"]);
        assert_eq!(jackal.planners, ["psofs", "astar"]);
        assert_eq!((jackal.runs, jackal.priority), (3, 7));
        assert_eq!(jackal.seeds.as_deref(), Some(&[4, 9][..]));
        // Format 1's Jackal is the kinematic profile it ran with (issue 44).
        assert_eq!(jackal.robot, RobotProfile::JackalKinematic);
        // Every stored value as stored (the Jackal's figures of the day), and
        // the parameters added since (its rectangle, latencies...) the
        // kinematic profile's.
        let mut expected = RobotProfile::JackalKinematic.params();
        expected.sim.max_speed = 0.4;
        expected.sim.safety_margin = 0.07;
        expected.planner.population = 25;
        expected.sim.max_turn_rate = 1.57;
        expected.sim.max_accel = 2.0;
        expected.sim.max_turn_accel = 4.0;
        assert_eq!(jackal.params, expected);
        let burger = decode(lines.next().unwrap()).unwrap();
        assert_eq!((burger.seed, burger.runs, burger.priority), (5, 2, 0));
        assert_eq!(burger.robot, RobotProfile::Burger);
        assert_eq!(burger.params, RobotProfile::Burger.params());
    }

    #[test]
    fn every_stored_key_is_what_today_writes_and_round_trips() {
        for line in OLD.lines() {
            let old: Value = serde_json::from_str(line).unwrap();
            let spec = decode(line).unwrap();
            let mut new: Value = serde_json::from_str(&encode(&spec)).unwrap();
            assert_eq!(new["format"], FORMAT);
            new.as_object_mut().unwrap().remove("format");
            // Format 1's "jackal" is written by its name today.
            if new["robot"] == "jackal_kinematic" {
                new["robot"] = "jackal".into();
            }
            // The fields added since the fixture was stored are written now too.
            let sim = new["params"]["sim"].as_object_mut().unwrap();
            for added in ADDED_SINCE_FIXTURE {
                assert!(sim.remove(*added).is_some(), "{added} is not written");
            }
            let planner = new["params"]["planner"].as_object_mut().unwrap();
            for added in PLANNER_ADDED_SINCE_FIXTURE {
                assert!(planner.remove(*added).is_some(), "{added} is not written");
            }
            // Every parameter name stored then is one written now: a field renamed
            // without its line in SIM_NAMES / PLANNER_NAMES fails here.
            assert_eq!(new, old);
            assert_eq!(decode(&encode(&spec)).unwrap(), spec);
        }
    }

    #[test]
    fn damaged_or_future_specs_are_refused_by_name() {
        let line = OLD.lines().next().unwrap();
        let renamed = line.replace("\"max_speed\"", "\"top_speed\"");
        let e = decode(&renamed).unwrap_err().to_string();
        assert!(e.contains("top_speed"), "{e}");
        let future = line.replacen('{', "{\"format\":3,", 1);
        let e = decode(&future).unwrap_err().to_string();
        assert!(e.contains("format 3"), "{e}");
        // "jackal_kinematic" came with format 2: a format 1 row naming it is damage.
        let kinematic = line.replace("\"jackal\"", "\"jackal_kinematic\"");
        let e = decode(&kinematic).unwrap_err().to_string();
        assert!(e.contains("jackal_kinematic"), "{e}");
        // Format 2's "jackal" is BARN's robot, and both Jackals round-trip.
        let two = line.replacen('{', "{\"format\":2,", 1);
        assert_eq!(decode(&two).unwrap().robot, RobotProfile::Jackal);
        let two = kinematic.replacen('{', "{\"format\":2,", 1);
        let spec = decode(&two).unwrap();
        assert_eq!(spec.robot, RobotProfile::JackalKinematic);
        assert_eq!(decode(&encode(&spec)).unwrap(), spec);
        let robot = line.replace("\"jackal\"", "\"husky\"");
        assert!(decode(&robot).unwrap_err().to_string().contains("husky"));
    }
}
