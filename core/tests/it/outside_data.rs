//! Checks against data no one here wrote: the paper's Gazebo worlds and worked
//! example, and the Moving AI arena benchmark. Reads `../shared/data/`; each test
//! says so and skips when the files are absent.

use crate::common::shared_data;
use pathlab_core::import::movingai::{parse_map, parse_scen};
use pathlab_core::import::sdf::{import_sdf, PoseSource, SdfOptions};
use pathlab_core::metrics::evaluate;
use pathlab_core::search::Algorithm;
use std::collections::HashMap;

/// The `<state>` block's model poses (x, y), read with plain string scanning so that
/// the check does not share code with the importer.
fn state_poses(text: &str) -> HashMap<String, (f64, f64)> {
    let state = &text[text.find("<state").unwrap()..text.find("</state>").unwrap()];
    let mut out = HashMap::new();
    for chunk in state.split("<model name='").skip(1) {
        let name = chunk[..chunk.find('\'').unwrap()].to_string();
        let pose = &chunk[chunk.find("<pose").unwrap()..];
        let body = &pose[pose.find('>').unwrap() + 1..pose.find("</pose>").unwrap()];
        let v: Vec<f64> = body
            .split_whitespace()
            .map(|s| s.parse().unwrap())
            .collect();
        out.insert(name, (v[0], v[1]));
    }
    out
}

/// Names of the models whose material is Gazebo/Wood, outside the state block.
fn wood_models(text: &str) -> Vec<String> {
    let before_state = &text[..text.find("<state").unwrap()];
    let after_state = &text[text.find("</state>").unwrap()..];
    let mut names = vec![];
    for part in [before_state, after_state] {
        for chunk in part.split("<model name='").skip(1) {
            let name = chunk[..chunk.find('\'').unwrap()].to_string();
            let body = &chunk[..chunk.find("</model>").unwrap_or(chunk.len())];
            if body.contains("Gazebo/Wood") {
                names.push(name);
            }
        }
    }
    names
}

#[test]
fn gazebo_worlds_import_with_state_poses() {
    for (file, name, count) in [
        ("easy", "easy", 8),
        ("medium", "medium", 12),
        ("hard", "hard", 14),
    ] {
        let Some(path) = shared_data(&format!("gazebo/{file}_10x10_wall_world.world")) else {
            return;
        };
        let text = std::fs::read_to_string(&path).unwrap();
        let world = import_sdf(&text, &SdfOptions::default()).unwrap();
        assert_eq!(world.obstacles.len(), count, "{name}");
        let state = state_poses(&text);
        let wood = wood_models(&text);
        assert_eq!(wood.len(), count, "{name}");
        for model in &wood {
            let (x, y) = state[model];
            assert!(
                world
                    .obstacles
                    .iter()
                    .any(|o| (o.center()[0] - x).abs() < 1e-4 && (o.center()[1] - y).abs() < 1e-4),
                "{name}: no obstacle at {model}'s state pose ({x}, {y})"
            );
        }
        // The wall ring: 44 boxes whose inner faces sit at about ±5 m.
        assert_eq!(world.walls.len(), 44, "{name}");
        for w in &world.walls {
            let r = w.center()[0].abs().max(w.center()[1].abs());
            assert!((r - 5.5).abs() < 0.1, "{name}: wall at {:?}", w.center());
        }
        // The committed built-in world is exactly this importer's output.
        let builtin = pathlab_core::world::builtin(name).unwrap();
        let renamed = pathlab_core::world::World {
            name: name.into(),
            ..world
        };
        assert_eq!(
            builtin, renamed,
            "worlds/{name}.json is stale: re-run pathlab import"
        );
    }
}

#[test]
fn paper_worked_example_table_2() {
    let Some(path) = shared_data("gazebo/easy_10x10_wall_world.world") else {
        return;
    };
    let text = std::fs::read_to_string(path).unwrap();
    // The paper's code read the models' own poses, not the state block's.
    let opts = SdfOptions {
        poses: PoseSource::Model,
        ..Default::default()
    };
    let world = import_sdf(&text, &opts).unwrap();
    let path = [
        [-4.5, -4.5],
        [-1.2, -3.3],
        [1.6, 4.0],
        [2.3, 4.4],
        [2.6, 4.5],
        [4.5, 4.5],
        [4.5, 4.5],
    ];
    let m = evaluate(&world, &path).unwrap();
    let round2 = |v: f64| (v * 100.0).round() / 100.0;
    assert_eq!(round2(m.paper.length), 14.35);
    assert_eq!(round2(m.paper.smoothness), 6.19);
    assert_eq!(round2(m.paper.safety.unwrap()), 0.58);
}

/// The Moving AI arena map and its 160 problems, if `../shared/data/movingai` is here.
fn arena() -> Option<(
    pathlab_core::grid::Grid,
    Vec<pathlab_core::import::movingai::Problem>,
)> {
    let map = shared_data("movingai/arena.map")?;
    let scen = shared_data("movingai/arena.map.scen")?;
    Some((
        parse_map(&std::fs::read_to_string(map).unwrap()).unwrap(),
        parse_scen(&std::fs::read_to_string(scen).unwrap()).unwrap(),
    ))
}

/// The path query pipeline on the arena as an occupancy map (0.05 m cells, '@'
/// cells 100, radius 0): every problem's grid length is its optimal length in
/// metres, for every search, and the shortened path is no longer and stays visible.
#[test]
fn arena_path_queries_are_optimal_before_shortening() {
    use pathlab_core::occupancy::OccupancyMap;
    use pathlab_core::paths::{plan, Inflated, Unknown};
    let Some((grid, problems)) = arena() else {
        return;
    };
    let res = 0.05;
    let occupancy = OccupancyMap {
        name: "arena".into(),
        resolution: res,
        origin: [2.0, -3.0, 0.0],
        width: grid.width(),
        height: grid.height(),
        data: (0..grid.width() * grid.height())
            .map(|i| {
                if grid.is_blocked(grid.cell(i)) {
                    100
                } else {
                    0
                }
            })
            .collect(),
    };
    occupancy.validate().unwrap();
    let inflated = Inflated::new(&occupancy, 0.0, 65, Unknown::Free).unwrap();
    let centre = |c: pathlab_core::grid::Cell| {
        [
            2.0 + (c.x as f64 + 0.5) * res,
            -3.0 + (c.y as f64 + 0.5) * res,
        ]
    };
    for algo in Algorithm::ALL {
        for p in &problems {
            let a = plan(&inflated, centre(p.start), centre(p.goal), algo).unwrap();
            assert!(
                (a.grid_length - p.optimal * res).abs() <= 1e-3 * res,
                "{algo}: {} vs {} for {p:?}",
                a.grid_length,
                p.optimal * res
            );
            assert!(a.length <= a.grid_length + 1e-9, "{algo}: {a:?}");
            assert!(a.path.windows(2).all(|w| inflated.visible(w[0], w[1])));
        }
    }
}

#[test]
fn arena_optimal_lengths_all_algorithms() {
    let Some((grid, problems)) = arena() else {
        return;
    };
    assert_eq!(problems.len(), 160);
    for algo in Algorithm::ALL {
        for p in &problems {
            let r = algo.run(&grid, p.start, p.goal).unwrap();
            let path = r
                .path
                .unwrap_or_else(|| panic!("{algo}: no path for {p:?}"));
            assert!(
                (path.cost - p.optimal).abs() <= 1e-3,
                "{algo}: {} vs {} for {p:?}",
                path.cost,
                p.optimal
            );
            assert_eq!(
                grid.path_cost(&path.cells)
                    .map(|c| (c - path.cost).abs() < 1e-9),
                Some(true)
            );
        }
    }
}

/// docs/planners.md gives oracle lengths measured outside this project (visibility graph over
/// the inflated boxes): Easy 12.90 m at 0.105 m clearance, Medium 12.90, Hard 13.17.
/// An optimal 8-connected grid path on the rasterised, inflated world can only be
/// longer (octile moves), by at most the octile/Euclidean ratio of about 8%.
#[test]
fn grid_paths_on_builtin_worlds_bracket_the_oracle() {
    use pathlab_core::grid::Grid;
    for (name, oracle) in [("easy", 12.90), ("medium", 12.90), ("hard", 13.17)] {
        let world = pathlab_core::world::builtin(name).unwrap();
        let res = 0.05;
        let grid = Grid::from_world(&world, res, pathlab_core::burger::FOOTPRINT_RADIUS).unwrap();
        let s = grid.cell_at(world.start).unwrap();
        let t = grid.cell_at(world.goal).unwrap();
        let r = Algorithm::AStar.run(&grid, s, t).unwrap();
        let len = r.path.unwrap().cost * res;
        eprintln!("{name}: grid path {len:.3} m, oracle {oracle} m");
        // Half a cell at each end may be saved by the grid's snapping.
        assert!(
            len >= oracle - 0.01 - res,
            "{name}: grid {len} below the oracle {oracle}"
        );
        assert!(
            len <= oracle * 1.0824,
            "{name}: grid {len} far above the oracle {oracle}"
        );
    }
}

/// docs/planners.md's oracle lengths, measured outside this project with a visibility graph
/// over the inflated boxes (arcs as 64-gons): Easy 12.90 / 13.04 m, Medium 12.90 /
/// 13.04, Hard 13.17 / 13.29 at 0.105 / 0.3 m clearance. The built-in worlds are
/// this project's import of the paper's SDF files, so this also checks the import.
#[test]
fn oracle_lengths_match_spec() {
    use pathlab_core::geometry::polyline_length;
    use pathlab_core::visibility::shortest_path;
    for (name, at_footprint, at_03) in [
        ("easy", 12.90, 13.04),
        ("medium", 12.90, 13.04),
        ("hard", 13.17, 13.29),
    ] {
        let w = pathlab_core::world::builtin(name).unwrap();
        for (c, expect) in [(0.105, at_footprint), (0.3, at_03)] {
            let p = shortest_path(&w, c, w.start, w.goal).unwrap();
            let l = p.length;
            assert!(polyline_length(&p.waypoints) - l < 1e-3 * l);
            assert!(
                (l - expect).abs() <= 0.005 + 1e-9,
                "{name} at {c}: {l} vs {expect}"
            );
            let clear = pathlab_core::metrics::clearance(w.shapes(), &w.bounds, &p.waypoints);
            assert!(clear >= c - 1e-6, "{name}: clearance {clear} < {c}");
        }
    }
}

/// docs/metrics.md: with the paper's code's distance and the models' own poses (what
/// that code read), the nine published best paths give all nine published
/// safety values, and eight of nine lengths and smoothnesses (Table 4's PSOD
/// path, as printed, gives 14.41 / 6.17 against the printed 14.44 / 0.27: a
/// misprint). With the true distance only two safety values would match.
#[test]
fn the_nine_published_best_paths_reproduce_with_the_papers_code() {
    let mut worlds = HashMap::new();
    for name in ["easy", "medium", "hard"] {
        let Some(file) = shared_data(&format!("gazebo/{name}_10x10_wall_world.world")) else {
            return;
        };
        let text = std::fs::read_to_string(file).unwrap();
        let opts = SdfOptions {
            poses: PoseSource::Model,
            ..Default::default()
        };
        worlds.insert(name, import_sdf(&text, &opts).unwrap());
    }
    let round2 = |v: f64| (v * 100.0).round() / 100.0;
    let (mut safety, mut both, mut true_safety) = (0, 0, 0);
    for p in pathlab_core::paper::PUBLISHED {
        let world = &worlds[p.world];
        let m = evaluate(world, p.path).unwrap();
        let got = [m.paper.length, m.paper.smoothness, m.paper.safety.unwrap()];
        let [length, smoothness, published_safety] = p.solution;
        assert_eq!(
            round2(got[2]),
            published_safety,
            "Table {} {} safety: {got:?} vs {:?}",
            p.table,
            p.planner,
            p.solution
        );
        safety += 1;
        let misprint = p.table == 4 && p.planner == "psod";
        let matches = round2(got[0]) == length && round2(got[1]) == smoothness;
        assert_eq!(
            matches, !misprint,
            "Table {} {}: {got:?} vs {:?}",
            p.table, p.planner, p.solution
        );
        if misprint {
            assert_eq!((round2(got[0]), round2(got[1])), (14.41, 6.17));
        } else {
            both += 1;
        }
        // The correct distance, for contrast.
        let centres: Vec<[f64; 2]> = world.obstacles.iter().map(|b| b.center()).collect();
        let correct = p
            .path
            .windows(2)
            .map(|w| {
                let mid = [0.5 * (w[0][0] + w[1][0]), 0.5 * (w[0][1] + w[1][1])];
                let c = centres
                    .iter()
                    .min_by(|a, b| {
                        pathlab_core::geometry::dist(**a, mid)
                            .total_cmp(&pathlab_core::geometry::dist(**b, mid))
                    })
                    .unwrap();
                pathlab_core::geometry::point_segment_distance(*c, w[0], w[1])
            })
            .fold(f64::INFINITY, f64::min);
        if round2(correct) == published_safety {
            true_safety += 1;
        }
    }
    assert_eq!((safety, both), (9, 8));
    assert_eq!(true_safety, 2, "the true distance matches only two");
}

/// `worlds/*-model.json` (the worlds as the paper's code read them, compiled in
/// for `pathlab paper`) are the SDF importer's `--poses model` output.
#[test]
fn the_compiled_in_model_pose_worlds_are_the_importers_output() {
    for name in ["easy", "medium", "hard"] {
        let Some(file) = shared_data(&format!("gazebo/{name}_10x10_wall_world.world")) else {
            return;
        };
        let text = std::fs::read_to_string(file).unwrap();
        let opts = SdfOptions {
            name: Some(format!("{name}-model")),
            poses: PoseSource::Model,
            ..Default::default()
        };
        let imported = import_sdf(&text, &opts).unwrap();
        assert_eq!(
            pathlab_core::paper::code_world(name).unwrap(),
            imported,
            "{name}"
        );
    }
}

/// BARN (docs/barn.md): `import --preset barn` reads every cylinder of
/// `../shared/data/barn/worlds/world_3.world` as a circle at its `<state>` pose,
/// with BARN's start, goal and bounds; all 50 worlds import.
#[test]
fn barn_worlds_import_with_their_cylinders() {
    use pathlab_core::geometry::Shape;
    use pathlab_core::import::sdf::{Preset, BARN_BOUNDS, BARN_GOAL, BARN_START};
    let Some(dir) = shared_data("barn/worlds") else {
        return;
    };
    let text = std::fs::read_to_string(dir.join("world_3.world")).unwrap();
    let options = pathlab_core::import::sdf::SdfOptions {
        name: Some("world_3".into()),
        preset: Some(Preset::Barn),
        ..Default::default()
    };
    let w = import_sdf(&text, &options).unwrap();
    let state = state_poses(&text);
    let cylinders: Vec<(&String, &(f64, f64))> = state
        .iter()
        .filter(|(n, _)| n.starts_with("unit_cylinder"))
        .collect();
    // Every cylinder model, none twice, and nothing else.
    let models_outside_state = text[..text.find("<state").unwrap()]
        .matches("<model name='unit_cylinder_")
        .count();
    assert_eq!(w.obstacles.len(), models_outside_state);
    assert_eq!(w.obstacles.len(), cylinders.len());
    assert!(w.walls.is_empty());
    assert_eq!(
        (w.start, w.goal, w.bounds),
        (BARN_START, BARN_GOAL, BARN_BOUNDS)
    );
    for (name, &(x, y)) in cylinders.iter().take(20) {
        let hit = w.obstacles.iter().any(|s| {
            matches!(s, Shape::Circle(c) if c.radius == 0.075
                && (c.center[0] - x).abs() < 1e-9 && (c.center[1] - y).abs() < 1e-9)
        });
        assert!(hit, "{name} at ({x}, {y})");
    }
    // The corridor walls docs/barn.md describes: x = -4.425 and x = -0.075, y = 0.075.
    for (axis, at) in [(0, -4.425), (0, -0.075), (1, 0.075)] {
        let n = w
            .obstacles
            .iter()
            .filter(|s| (s.center()[axis] - at).abs() < 1e-9)
            .count();
        assert!(n >= 20, "axis {axis} at {at}: {n}");
    }
    let mut imported = 0;
    for entry in std::fs::read_dir(&dir).unwrap() {
        let path = entry.unwrap().path();
        let text = std::fs::read_to_string(&path).unwrap();
        let w = import_sdf(&text, &options).unwrap_or_else(|e| panic!("{path:?}: {e}"));
        assert!(
            w.obstacles.iter().all(|s| s.as_circle().is_some()),
            "{path:?}"
        );
        imported += 1;
    }
    assert_eq!(imported, 50);
}

/// BARN's reference paths (`../shared/data/barn/path_files/`): every file reads
/// as NumPy itself reads it, and each path runs from the start through the
/// obstacle field (y from 5 to 9.5) to the goal.
#[test]
fn barn_reference_paths_read_as_numpy_reads_them() {
    use pathlab_core::barn::{optimal_time, read_npy_pairs, reference_path};
    use pathlab_core::import::sdf::{BARN_GOAL, BARN_START};
    let Some(dir) = shared_data("barn/path_files") else {
        return;
    };
    let has_numpy = std::process::Command::new("python3")
        .args(["-c", "import numpy"])
        .status()
        .is_ok_and(|s| s.success());
    if !has_numpy && std::env::var_os("PATHLAB_REQUIRE_TOOLS").is_some() {
        panic!("python3 with numpy is absent (.ci/run installs scipy, which brings it)");
    }
    let mut files: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .collect();
    files.sort();
    assert_eq!(files.len(), 50);
    let ours: Vec<Vec<[i64; 2]>> = files
        .iter()
        .map(|f| {
            read_npy_pairs(&std::fs::read(f).unwrap()).unwrap_or_else(|e| panic!("{f:?}: {e}"))
        })
        .collect();
    if has_numpy {
        let script = "import json, sys, numpy\nprint(json.dumps([numpy.load(f).tolist() for f in sys.argv[1:]]))";
        let out = std::process::Command::new("python3")
            .arg("-c")
            .arg(script)
            .args(&files)
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let theirs: Vec<Vec<[i64; 2]>> = serde_json::from_slice(&out.stdout).unwrap();
        assert_eq!(ours, theirs);
    } else {
        eprintln!("SKIPPED: the numpy comparison (python3 with numpy is absent)");
    }
    for (f, cells) in files.iter().zip(&ours) {
        let path = reference_path(cells, BARN_START, BARN_GOAL);
        let ys: Vec<f64> = path[1..path.len() - 1].iter().map(|p| p[1]).collect();
        assert!(ys.iter().all(|y| (5.0..=9.5).contains(y)), "{f:?}");
        assert!(
            path[1..path.len() - 1]
                .iter()
                .all(|p| (-4.5..=0.0).contains(&p[0])),
            "{f:?}"
        );
        // Longer than the straight 10 m, at 2 m/s.
        let t = optimal_time(&path);
        assert!(t > 5.0 && t < 10.0, "{f:?}: t_opt {t}");
    }
}

/// BARN's baseline stack (`dwa`, docs/movebase.md) on a calibration world
/// (`../shared/data/barn-calibration/`, world_36, whose reference path is
/// nearly straight and where Gazebo's DWA succeeds in all ten published runs)
/// by BARN's rules with the Jackal: it reaches the goal, never faster than
/// DWA's 0.5 m/s between two scans (within 1%: BARN's robot is the skid-steer
/// dynamics, whose centre slides sideways a little in a turn, beside what its
/// wheels roll), so in no less than the 9 m it must cover at that speed, and
/// the Jackal's outline touched nothing.
/// BARN's calibration world_36 with its reference path, and the Jackal's
/// parameters under BARN's rules; `None` (said) without `../shared/`.
fn calibration_world_36() -> Option<(pathlab_core::world::World, pathlab_core::run::Params)> {
    use pathlab_core::barn::{read_npy_pairs, reference_path, rules};
    let dir = shared_data("barn-calibration")?;
    let text = std::fs::read_to_string(dir.join("worlds/world_36.world")).unwrap();
    let options = SdfOptions {
        name: Some("world_36".into()),
        preset: Some(pathlab_core::import::sdf::Preset::Barn),
        ..Default::default()
    };
    let mut world = import_sdf(&text, &options).unwrap();
    let cells =
        read_npy_pairs(&std::fs::read(dir.join("path_files/path_36.npy")).unwrap()).unwrap();
    world.reference_path = reference_path(&cells, world.start, world.goal);
    Some((
        world,
        rules(pathlab_core::profile::RobotProfile::Jackal.params()),
    ))
}

#[test]
fn barns_dwa_stack_drives_a_calibration_world() {
    let Some((world, params)) = calibration_world_36() else {
        return;
    };
    let run = pathlab_core::run::execute(&world, "dwa", 1, 0, &params, None).unwrap();
    assert_eq!(
        run.outcome,
        pathlab_core::run::Outcome::Reached,
        "{:?}",
        run.stats
    );
    assert!(run.sim_time_s >= 9.0 / 0.5, "{} s", run.sim_time_s);
    for pair in run.trajectory.windows(2) {
        let (a, b) = (pair[0], pair[1]);
        let speed = (b[1] - a[1]).hypot(b[2] - a[2]) / (b[0] - a[0]);
        assert!(speed <= 0.5 * 1.01, "{speed} m/s at t = {}", a[0]);
    }
    assert!(run.stats.planner.grid_searches > 100, "{:?}", run.stats);
}

/// `planner`'s run 0 (seed 1) in `world`, which must reach the goal.
fn reached(
    world: &pathlab_core::world::World,
    planner: &str,
    params: &pathlab_core::run::Params,
) -> pathlab_core::run::RunRecord {
    let run = pathlab_core::run::execute(world, planner, 1, 0, params, None).unwrap();
    assert_eq!(
        run.outcome,
        pathlab_core::run::Outcome::Reached,
        "{planner}: {:?}",
        run.stats
    );
    run
}

/// The fastest speed between two trajectory points, each one held to the
/// Jackal's 2.0 m/s.
fn fastest_within_the_jackals_limit(run: &pathlab_core::run::RunRecord) -> f64 {
    let mut fastest: f64 = 0.0;
    for pair in run.trajectory.windows(2) {
        let (a, b) = (pair[0], pair[1]);
        let speed = (b[1] - a[1]).hypot(b[2] - a[2]) / (b[0] - a[0]);
        assert!(speed <= 2.0 + 1e-6, "{speed} m/s at t = {}", a[0]);
        fastest = fastest.max(speed);
    }
    fastest
}

/// Nav2's MPPI in the DWA's place drives the same calibration world at the
/// Jackal's own limits: it reaches the goal, faster than the DWA's 0.5 m/s
/// allows, never over 2.0 m/s, its runs the same to the byte each time.
/// Reads `../shared/data/barn-calibration/`.
#[test]
fn mppi_drives_a_calibration_world_at_the_jackals_limits() {
    let Some((world, params)) = calibration_world_36() else {
        return;
    };
    let run = reached(&world, "mppi", &params);
    let fastest = fastest_within_the_jackals_limit(&run);
    assert!(fastest > 0.6, "never faster than {fastest} m/s");
    let mut again = pathlab_core::run::execute(&world, "mppi", 1, 0, &params, None).unwrap();
    again.wall_ms = run.wall_ms;
    assert_eq!(again, run);
    assert!(again.step_times.0.len() as u64 == run.stats.steps);
}

/// `psofs-fast` at the Jackal's own limits in a calibration world: it
/// reaches the goal without a collision, faster than the stacks' 0.5 m/s,
/// never over 2.0 m/s. Reads `../shared/data/barn-calibration/`.
#[test]
fn psofs_fast_drives_a_calibration_world_at_the_jackals_limits() {
    let Some((world, params)) = calibration_world_36() else {
        return;
    };
    let run = reached(&world, "psofs-fast", &params);
    let fastest = fastest_within_the_jackals_limit(&run);
    assert!(fastest > 1.0, "never faster than {fastest} m/s");
}
