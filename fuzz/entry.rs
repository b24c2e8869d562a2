// The fuzz targets' bodies, one function per parser of outside input. Shared by
// the cargo-fuzz targets (`fuzz_targets/*.rs`, nightly) and by the corpus
// replay test (`core/tests/it/fuzz_corpus.rs`, stable), which includes this file:
// every input either parses or is refused with an error; none may panic, hang
// or allocate without bound.

use pathlab_core::import::{movingai, rosmap, sdf};
use pathlab_core::occupancy::OccupancyMap;
use pathlab_core::paths::{self, CellChange, Inflated, PathSession, Unknown};
use pathlab_core::search::Algorithm;
use pathlab_core::world::World;

/// A target's body: one input, which must not panic.
pub type Target = fn(&[u8]);

/// The targets by name, as `cargo fuzz run NAME` and the corpus directories
/// call them.
#[allow(dead_code)]
pub const TARGETS: [(&str, Target); 9] = [
    ("sdf", sdf_world),
    ("ros_yaml", ros_yaml),
    ("ros_image", ros_image),
    ("npy", npy),
    ("movingai_map", movingai_map),
    ("movingai_scen", movingai_scen),
    ("world_json", world_json),
    ("map_json", map_json),
    ("session", session),
];

fn text(data: &[u8]) -> Option<&str> {
    std::str::from_utf8(data).ok()
}

/// A Gazebo SDF world, with the paper's defaults and with BARN's preset.
pub fn sdf_world(data: &[u8]) {
    let Some(text) = text(data) else { return };
    for preset in [None, Some(sdf::Preset::Barn)] {
        let options = sdf::SdfOptions {
            preset,
            ..sdf::SdfOptions::default()
        };
        if let Ok(world) = sdf::import_sdf(text, &options) {
            let _ = world.validate(pathlab_core::burger::FOOTPRINT_RADIUS);
        }
    }
}

/// A ROS map_server YAML file.
pub fn ros_yaml(data: &[u8]) {
    let Some(text) = text(data) else { return };
    let _ = rosmap::parse_yaml(text);
}

/// A map_server image (PGM P5/P2 or PNG) under a fixed YAML, then the map it
/// makes and that map's planning grid.
pub fn ros_image(data: &[u8]) {
    const YAML: &str = "image: m.pgm\nresolution: 0.05\norigin: [0.0, 0.0, 0.0]\n\
                        negate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n";
    if let Ok(map) = rosmap::import(YAML, data, "fuzz") {
        small_map_queries(&map);
    }
}

/// A BARN reference path's `.npy` file.
pub fn npy(data: &[u8]) {
    if let Ok(cells) = pathlab_core::barn::read_npy_pairs(data) {
        let path = pathlab_core::barn::reference_path(&cells, [-2.25, 3.0], [-2.25, 13.0]);
        let _ = pathlab_core::barn::optimal_time(&path);
    }
}

/// A Moving AI `.map` file, then a world made of it.
pub fn movingai_map(data: &[u8]) {
    let Some(text) = text(data) else { return };
    if let Ok(grid) = movingai::parse_map(text) {
        let _ = grid.blocked_count();
    }
}

/// A Moving AI `.scen` file.
pub fn movingai_scen(data: &[u8]) {
    let Some(text) = text(data) else { return };
    let _ = movingai::parse_scen(text);
}

/// A world as JSON, validated.
pub fn world_json(data: &[u8]) {
    let Some(text) = text(data) else { return };
    if let Ok(world) = World::from_json(text) {
        let _ = world.shapes().count();
        let _ = world.mirrored();
    }
}

/// An occupancy map as JSON, validated, then queried if small.
pub fn map_json(data: &[u8]) {
    let Ok(map) = serde_json::from_slice::<OccupancyMap>(data) else {
        return;
    };
    if map.validate().is_ok() {
        let [x0, y0, x1, y1] = map.bounds();
        assert!(
            [x0, y0, x1, y1].iter().all(|v| v.is_finite()),
            "a valid map has finite bounds"
        );
        small_map_queries(&map);
    }
}

/// Planning grids and a path on a map of at most 64 x 64 cells.
fn small_map_queries(map: &OccupancyMap) {
    if map.width * map.height > 64 * 64 {
        return;
    }
    for radius in [0.0, 0.1] {
        if let Ok(grid) = Inflated::new(map, radius, 65, Unknown::Free) {
            let [x0, y0, x1, y1] = map.bounds();
            let _ = paths::plan(&grid, [x0, y0], [x1, y1], Algorithm::AStar);
        }
    }
}

/// A path session's messages: the first bytes make a small map and the
/// session's radius, the rest are cell changes (x, y, value) and moves.
pub fn session(data: &[u8]) {
    let [w, h, r, rest @ ..] = data else { return };
    let (w, h) = (usize::from(*w % 32) + 4, usize::from(*h % 32) + 4);
    let map = OccupancyMap {
        name: "fuzz".into(),
        resolution: 0.1,
        origin: [0.0, 0.0, 0.0],
        width: w,
        height: h,
        data: vec![0; w * h],
    };
    let radius = f64::from(*r % 40) * 0.01;
    let Ok(inflated) = Inflated::new(&map, radius, 65, Unknown::Free) else {
        return;
    };
    let (start, goal) = ([0.05, 0.05], [w as f64 * 0.1 - 0.05, h as f64 * 0.1 - 0.05]);
    let Ok((mut s, _)) = PathSession::open(&map, &inflated, radius, 65, Unknown::Free, start, goal)
    else {
        return;
    };
    for message in rest.chunks(48) {
        if message[0] % 5 == 0 && message.len() >= 3 {
            let to = [
                f64::from(message[1]) * 0.02 - 0.5,
                f64::from(message[2]) * 0.02 - 0.5,
            ];
            let _ = s.move_to(to);
            continue;
        }
        let changes: Vec<CellChange> = message
            .chunks_exact(3)
            .map(|c| CellChange {
                x: usize::from(c[0]) % (w + 2),
                y: usize::from(c[1]) % (h + 2),
                value: i32::from(c[2] as i8),
            })
            .collect();
        let _ = s.update(&changes);
    }
}
