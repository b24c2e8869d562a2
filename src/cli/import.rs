//! `pathlab import`: a world or a map file, validated, printed as JSON.

use super::args::{parse_point, Poses, PresetArg};
use super::files::{import_file, import_ros_map, read_reference, ImportOptions};
use super::CliError;
use pathlab_core::geometry::Point;
use pathlab_core::import::sdf::SdfOptions;
use std::path::PathBuf;

/// Imports a Gazebo SDF world (.world, .sdf), a Moving AI map (.map) or a world
/// JSON file, validates it and prints the world JSON; or a ROS map_server map
/// (.yaml with its PGM or PNG image) and prints the map JSON (docs/maps.md).
#[derive(clap::Args, Debug)]
pub(super) struct Args {
    /// The file to import.
    file: PathBuf,
    /// The world's name (default: the SDF world name or the file stem).
    #[arg(long)]
    name: Option<String>,
    /// Start point "x,y" (default: the paper's -4.5,-4.5 for SDF).
    #[arg(long, value_parser = parse_point, allow_hyphen_values = true)]
    start: Option<Point>,
    /// Goal point "x,y" (default: the paper's 4.5,4.5 for SDF).
    #[arg(long, value_parser = parse_point, allow_hyphen_values = true)]
    goal: Option<Point>,
    /// Which SDF poses place the models.
    #[arg(long, value_enum, default_value = "state")]
    poses: Poses,
    /// Cell size in metres for Moving AI maps.
    #[arg(long, default_value_t = 1.0)]
    cell_size: f64,
    /// SDF: a benchmark's start, goal and bounds, every model an obstacle
    /// (barn: docs/barn.md); the name defaults to the file stem.
    #[arg(long, value_enum)]
    preset: Option<PresetArg>,
    /// A BARN reference path (`path_N.npy`) to store in the world as its
    /// `reference_path`, between its start and goal: what the service's BARN
    /// scores need.
    #[arg(long)]
    reference: Option<PathBuf>,
}

pub(super) fn exec(a: Args) -> Result<(), CliError> {
    let opts = ImportOptions {
        sdf: SdfOptions {
            name: a.name,
            start: a.start,
            goal: a.goal,
            poses: a.poses.into(),
            preset: a.preset.map(Into::into),
        },
        cell_size: a.cell_size,
    };
    let ext = a
        .file
        .extension()
        .map(|e| e.to_string_lossy().to_lowercase());
    if matches!(ext.as_deref(), Some("yaml" | "yml")) {
        let map = import_ros_map(&a.file, opts.sdf.name.as_deref())?;
        println!("{}", map.to_json());
        return Ok(());
    }
    let mut world = import_file(&a.file, &opts)?;
    if let Some(npy) = a.reference {
        world.reference_path = read_reference(&npy, &world)?;
        world.validate(pathlab_core::burger::FOOTPRINT_RADIUS)?;
    }
    println!("{}", world.to_json_pretty());
    Ok(())
}
