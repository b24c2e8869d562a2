//! Files in and out: reading and importing worlds, maps and BARN's directory,
//! and the `--html` files the reports are written to. The core's importers take
//! text and bytes; opening the files is done here.

use super::CliError;
use pathlab_core::geometry::Point;
use pathlab_core::import::{movingai, sdf, ImportError};
use pathlab_core::world::{self, World};
use std::path::Path;

/// An output file (`--html`, `--svg`) being written, opened before any work
/// so that a bad path fails at once.
pub(super) struct OutputFile {
    file: std::fs::File,
    path: String,
    what: &'static str,
}

pub(super) fn open_html(path: Option<&std::path::Path>) -> Result<Option<OutputFile>, CliError> {
    open_output("--html", path)
}

/// Opens the file of the option `what`, if it was given.
pub(super) fn open_output(
    what: &'static str,
    path: Option<&std::path::Path>,
) -> Result<Option<OutputFile>, CliError> {
    let Some(path) = path else { return Ok(None) };
    let path = path.display().to_string();
    match std::fs::File::create(&path) {
        Ok(file) => Ok(Some(OutputFile { file, path, what })),
        Err(source) => Err(CliError::Write { what, path, source }),
    }
}

pub(super) fn write_output(mut out: OutputFile, doc: &str) -> Result<(), CliError> {
    use std::io::Write;
    out.file
        .write_all(doc.as_bytes())
        .map_err(|source| CliError::Write {
            what: out.what,
            path: out.path,
            source,
        })
}

/// The largest file the CLI reads (bytes): past any world, map or image it
/// takes (a map of `MAX_CELLS` cells as ASCII PGM is about 64 MB), and a
/// bound on what a path like `/dev/zero` can make it hold.
pub(super) const MAX_FILE_BYTES: u64 = 128 * 1024 * 1024;

/// The bytes of `path`, at most [`MAX_FILE_BYTES`]; `shown` is how errors name it.
fn read_capped(path: &Path, shown: impl Fn() -> String) -> Result<Vec<u8>, CliError> {
    use std::io::Read;
    let error = |source| CliError::Read {
        path: shown(),
        source,
    };
    let file = std::fs::File::open(path).map_err(error)?;
    let mut bytes = Vec::new();
    file.take(MAX_FILE_BYTES + 1)
        .read_to_end(&mut bytes)
        .map_err(error)?;
    if bytes.len() as u64 > MAX_FILE_BYTES {
        return Err(error(std::io::Error::other(format!(
            "it is over the limit of {MAX_FILE_BYTES} bytes"
        ))));
    }
    Ok(bytes)
}

/// The text of `path`, at most [`MAX_FILE_BYTES`].
pub(super) fn read(path: &Path) -> Result<String, CliError> {
    let shown = || path.display().to_string();
    String::from_utf8(read_capped(path, shown)?).map_err(|_| CliError::Read {
        path: shown(),
        source: std::io::Error::new(std::io::ErrorKind::InvalidData, "it is not UTF-8 text"),
    })
}

/// The BARN worlds of `dir` (`worlds/world_N.world`, each with
/// `path_files/path_N.npy`), in the order of N.
pub(super) fn read_barn(dir: &Path) -> Result<Vec<pathlab_core::barn::BarnWorld>, CliError> {
    use pathlab_core::import::sdf;
    let worlds_dir = dir.join("worlds");
    let entries = std::fs::read_dir(&worlds_dir).map_err(|source| CliError::Read {
        path: worlds_dir.display().to_string(),
        source,
    })?;
    let mut indexed = Vec::new();
    for entry in entries {
        let path = entry
            .map_err(|source| CliError::Read {
                path: worlds_dir.display().to_string(),
                source,
            })?
            .path();
        let stem = file_stem(&path);
        let index = stem
            .strip_prefix("world_")
            .and_then(|n| n.parse::<u32>().ok())
            .filter(|_| path.extension().is_some_and(|e| e == "world"));
        if let Some(n) = index {
            indexed.push((n, path));
        }
    }
    if indexed.is_empty() {
        return Err(CliError::Usage(format!(
            "{} holds no world_N.world files",
            worlds_dir.display()
        )));
    }
    indexed.sort();
    let mut out = Vec::new();
    for (n, path) in indexed {
        let name = format!("world_{n}");
        let options = sdf::SdfOptions {
            name: Some(name.clone()),
            preset: Some(sdf::Preset::Barn),
            ..sdf::SdfOptions::default()
        };
        let mut world =
            sdf::import_sdf(&read(&path)?, &options).map_err(|source| CliError::Import {
                path: path.display().to_string(),
                source,
            })?;
        let npy = dir.join("path_files").join(format!("path_{n}.npy"));
        world.reference_path = read_reference(&npy, &world)?;
        out.push(
            pathlab_core::barn::BarnWorld::new(world)
                .map_err(|e| CliError::Usage(e.to_string()))?,
        );
    }
    Ok(out)
}

/// A ROS map_server map: the YAML file and the image it names (relative to it),
/// named `name` or after the YAML file.
pub(super) fn import_ros_map(
    yaml_path: &Path,
    name: Option<&str>,
) -> Result<pathlab_core::occupancy::OccupancyMap, CliError> {
    use pathlab_core::import::rosmap;
    let text = read(yaml_path)?;
    let wrap = |path: &Path| {
        let path = path.display().to_string();
        move |source| CliError::RosMap { path, source }
    };
    let yaml = rosmap::parse_yaml(&text).map_err(wrap(yaml_path))?;
    let image_path = yaml_path
        .parent()
        .unwrap_or_else(|| Path::new("."))
        .join(&yaml.image);
    let bytes = read_capped(&image_path, || {
        format!(
            "{} (the image {} names)",
            image_path.display(),
            yaml_path.display()
        )
    })?;
    let image = rosmap::decode_image(&bytes).map_err(wrap(&image_path))?;
    let name = name.map_or_else(|| file_stem(yaml_path), str::to_string);
    rosmap::occupancy(&yaml, &image, &name).map_err(wrap(yaml_path))
}

/// A BARN reference path from its `.npy` cells, between `world`'s start and goal.
pub(super) fn read_reference(
    npy: &Path,
    world: &pathlab_core::world::World,
) -> Result<Vec<Point>, CliError> {
    let bytes = read_capped(npy, || npy.display().to_string())?;
    let cells = pathlab_core::barn::read_npy_pairs(&bytes)
        .map_err(|e| CliError::Usage(format!("{}: {e}", npy.display())))?;
    Ok(pathlab_core::barn::reference_path(
        &cells,
        world.start,
        world.goal,
    ))
}

pub(super) fn file_stem(path: &Path) -> String {
    path.file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "world".into())
}

/// How `import` and `--world` read a file: the SDF choices, whose name, start
/// and goal apply to every format, and the cell size of a Moving AI map.
pub(super) struct ImportOptions {
    pub(super) sdf: sdf::SdfOptions,
    pub(super) cell_size: f64,
}

impl Default for ImportOptions {
    fn default() -> Self {
        ImportOptions {
            sdf: sdf::SdfOptions::default(),
            cell_size: 1.0,
        }
    }
}

/// The extensions (lower case) of the Gazebo SDF files `import_file` reads.
const SDF_EXTENSIONS: [&str; 3] = ["world", "sdf", "xml"];

/// A file's extension, lower case.
fn extension(path: &Path) -> Option<String> {
    path.extension().map(|e| e.to_string_lossy().to_lowercase())
}

/// Reads a world from a file, choosing the importer by extension.
pub(super) fn import_file(path: &Path, o: &ImportOptions) -> Result<World, CliError> {
    let text = read(path)?;
    let ext = extension(path);
    let wrap = |source| CliError::Import {
        path: path.display().to_string(),
        source,
    };
    let mut world = match ext.as_deref() {
        Some(e) if SDF_EXTENSIONS.contains(&e) => {
            // Every BARN world is named "default": name it after its file.
            let name = o
                .sdf
                .name
                .clone()
                .or_else(|| o.sdf.preset.is_some().then(|| file_stem(path)));
            let opts = sdf::SdfOptions {
                name,
                ..o.sdf.clone()
            };
            sdf::import_sdf(&text, &opts).map_err(wrap)?
        }
        Some("map") => {
            let name = o.sdf.name.clone().unwrap_or_else(|| file_stem(path));
            movingai::map_to_world(&text, &name, o.cell_size, o.sdf.start, o.sdf.goal)
                .map_err(wrap)?
        }
        _ => World::from_json(&text).map_err(|e| wrap(ImportError::World(e)))?,
    };
    if ext.as_deref() == Some("json")
        || !ext
            .as_deref()
            .is_some_and(|e| e == "map" || SDF_EXTENSIONS.contains(&e))
    {
        if let Some(n) = &o.sdf.name {
            world.name = n.clone();
        }
        if let Some(s) = o.sdf.start {
            world.start = s;
        }
        if let Some(g) = o.sdf.goal {
            world.goal = g;
        }
        world.validate(pathlab_core::burger::FOOTPRINT_RADIUS)?;
    }
    Ok(world)
}

/// A built-in world's name, or a file to import.
pub(super) fn resolve_world(spec: &str) -> Result<World, CliError> {
    resolve_world_as(spec, None)
}

/// A built-in world's name, or a file to import; an SDF file with `preset`'s
/// start, goal and bounds when one is given (`run --preset barn`, as
/// `benchmark barn` imports BARN's worlds).
pub(super) fn resolve_world_as(spec: &str, preset: Option<sdf::Preset>) -> Result<World, CliError> {
    let path = Path::new(spec);
    let sdf_file = extension(path).is_some_and(|e| SDF_EXTENSIONS.contains(&e.as_str()));
    if preset.is_none() {
        if let Some(w) = world::builtin(spec) {
            return Ok(w);
        }
    } else if !sdf_file {
        return Err(CliError::Usage(format!(
            "--preset applies to a Gazebo SDF file (.world, .sdf, .xml), and {spec:?} is not one"
        )));
    }
    if !path.exists() {
        let names: Vec<_> = world::builtin_names().collect();
        return Err(CliError::Usage(format!(
            "--world {spec:?} is neither a built-in world ({}) nor a file",
            names.join(", ")
        )));
    }
    let options = ImportOptions {
        sdf: sdf::SdfOptions {
            preset,
            ..sdf::SdfOptions::default()
        },
        ..ImportOptions::default()
    };
    import_file(path, &options)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_endless_file_is_refused_at_the_cap_not_read_to_the_end() {
        // /dev/zero never ends: it once ran `pathlab import` out of memory as
        // a map's image.
        let e = read_capped(Path::new("/dev/zero"), || "/dev/zero".into()).unwrap_err();
        assert_eq!(
            e.to_string(),
            format!("cannot read /dev/zero: it is over the limit of {MAX_FILE_BYTES} bytes")
        );
        let dir = std::env::temp_dir().join(format!("pathlab-files-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let yaml = dir.join("zero.yaml");
        std::fs::write(
            &yaml,
            "image: /dev/zero\nresolution: 0.05\norigin: [0.0, 0.0, 0.0]\n\
             negate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n",
        )
        .unwrap();
        let e = import_ros_map(&yaml, None).unwrap_err().to_string();
        assert!(
            e.contains("the image") && e.contains("over the limit"),
            "{e}"
        );
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
