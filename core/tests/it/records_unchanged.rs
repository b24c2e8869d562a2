//! Every run's record, to the byte: the 180 runs of the paper's experiment as
//! main made them before the speed work of issue 33 (commit 238733f), and two
//! runs of every registered planner in each of BARN's 25 calibration worlds
//! (`../shared/data/barn-calibration/`, BARN's Jackal under BARN's rules) as
//! issue 44 made them when the `jackal` profile became BARN's robot (the
//! kinematic Jackal's references are in the file's history before then).
//! A faster NavFn, costmap or simulation loop must not move one of them.
//!
//! Each record is serialised whole (outcome, path, trajectory, both metric
//! sets, counters) with its wall time set to zero, and its SHA-256 compared
//! with `fixtures/record-digests.tsv`. `PATHLAB_WRITE_RECORD_DIGESTS=1`
//! rewrites that file from the code as it is (only ever from a commit whose
//! records are the reference).

use crate::common;

use pathlab_core::experiment::Experiment;
use pathlab_core::run::RunRecord;
use sha2::{Digest, Sha256};
use std::collections::BTreeMap;
use std::path::PathBuf;

fn fixture() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/record-digests.tsv")
}

fn digest(record: &RunRecord) -> String {
    let mut record = record.clone();
    record.wall_ms = 0.0;
    let bytes = serde_json::to_vec(&record).expect("a record serialises");
    Sha256::digest(&bytes)
        .iter()
        .map(|b| format!("{b:02x}"))
        .collect()
}

fn key(suite: &str, r: &RunRecord) -> String {
    format!("{suite}\t{}\t{}\t{}", r.world, r.planner, r.run_index)
}

/// The paper's experiment as `pathlab reproduce` runs it by default.
fn paper_runs() -> Vec<RunRecord> {
    let experiment = Experiment {
        worlds: ["easy", "medium", "hard"]
            .iter()
            .map(|w| pathlab_core::world::builtin(w).expect("a built-in world"))
            .collect(),
        planners: ["psofs", "psoa", "psod"].map(String::from).to_vec(),
        runs: 20,
        seed: 1,
        seeds: Vec::new(),
        params: pathlab_core::run::Params::default(),
    };
    experiment.run(0, |_| {}).expect("the experiment runs")
}

/// BARN's calibration worlds with their reference paths, as `pathlab
/// benchmark barn` reads them.
fn calibration_worlds() -> Option<Vec<pathlab_core::barn::BarnWorld>> {
    use pathlab_core::barn::{read_npy_pairs, reference_path, BarnWorld};
    use pathlab_core::import::sdf::{import_sdf, Preset, SdfOptions};
    let dir = common::shared_data("barn-calibration")?;
    let mut indices: Vec<u32> = std::fs::read_dir(dir.join("worlds"))
        .expect("the calibration worlds' directory reads")
        .filter_map(|e| {
            let name = e.ok()?.file_name().into_string().ok()?;
            name.strip_prefix("world_")?
                .strip_suffix(".world")?
                .parse()
                .ok()
        })
        .collect();
    indices.sort();
    let worlds = indices
        .iter()
        .map(|n| {
            let text = std::fs::read_to_string(dir.join(format!("worlds/world_{n}.world")))
                .expect("a calibration world reads");
            let options = SdfOptions {
                name: Some(format!("world_{n}")),
                preset: Some(Preset::Barn),
                ..Default::default()
            };
            let mut world = import_sdf(&text, &options).expect("a calibration world imports");
            let npy = std::fs::read(dir.join(format!("path_files/path_{n}.npy")))
                .expect("a reference path reads");
            let cells = read_npy_pairs(&npy).expect("a reference path parses");
            world.reference_path = reference_path(&cells, world.start, world.goal);
            BarnWorld::new(world).expect("a calibration world is scorable")
        })
        .collect();
    Some(worlds)
}

fn barn_runs(worlds: &[pathlab_core::barn::BarnWorld]) -> Vec<RunRecord> {
    let planners: Vec<String> = pathlab_core::planners::names().map(String::from).collect();
    let params = pathlab_core::profile::RobotProfile::Jackal.params();
    pathlab_core::barn::benchmark_with_records(worlds, &planners, 2, 1, params, 0)
        .expect("the benchmark runs")
        .1
}

#[test]
fn every_record_is_the_reference_one() {
    let mut got: BTreeMap<String, String> = BTreeMap::new();
    for r in paper_runs() {
        got.insert(key("paper", &r), digest(&r));
    }
    let barn = calibration_worlds();
    if let Some(worlds) = &barn {
        for r in barn_runs(worlds) {
            got.insert(key("barn", &r), digest(&r));
        }
    }
    if std::env::var_os("PATHLAB_WRITE_RECORD_DIGESTS").is_some() {
        assert!(barn.is_some(), "the reference needs ../shared/ too");
        let text: String = got.iter().map(|(k, d)| format!("{k}\t{d}\n")).collect();
        std::fs::write(fixture(), text).expect("the digests are written");
        return;
    }
    let text = std::fs::read_to_string(fixture()).expect("fixtures/record-digests.tsv reads");
    let want: BTreeMap<String, String> = text
        .lines()
        .filter_map(|l| l.rsplit_once('\t'))
        .map(|(k, d)| (k.to_string(), d.to_string()))
        .filter(|(k, _)| barn.is_some() || k.starts_with("paper\t"))
        .collect();
    let missing: Vec<&String> = want.keys().filter(|k| !got.contains_key(*k)).collect();
    let extra: Vec<&String> = got.keys().filter(|k| !want.contains_key(*k)).collect();
    let changed: Vec<&String> = want
        .iter()
        .filter(|(k, d)| got.get(*k).is_some_and(|g| g != *d))
        .map(|(k, _)| k)
        .collect();
    assert!(
        missing.is_empty() && extra.is_empty() && changed.is_empty(),
        "{} of {} records changed (first: {:?}), {} missing ({:?}), {} new ({:?})",
        changed.len(),
        want.len(),
        changed.first(),
        missing.len(),
        missing.first(),
        extra.len(),
        extra.first()
    );
}
