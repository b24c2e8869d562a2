//! The command-line edge: parses arguments (clap), reads files, calls the core and
//! prints JSON. Every failure becomes one `error: ...` line on stderr and a
//! non-zero exit; nothing here panics on bad input.

use crate::geometry::Point;
use crate::grid::Grid;
use crate::import::{movingai, sdf, ImportError};
use crate::metrics::{MetricsError, Scorer};
use crate::search::{Algorithm, SearchError};
use crate::world::{self, World, WorldError};
use clap::{Parser, Subcommand, ValueEnum};
use serde_json::json;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

/// Lengths within this of a benchmark's optimum count as optimal (SPEC §5).
pub const OPTIMAL_TOLERANCE: f64 = 1e-3;

#[derive(Parser, Debug)]
#[command(
    name = "pathlab",
    version,
    about = "Path-planning experiments for mobile robots"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

/// How workers claim (serve and worker).
#[derive(clap::Args, Clone, Debug)]
struct QueueArgs {
    /// Seconds a claimed run's lease lasts without renewal; a worker renews its
    /// leases three times per lease, and another worker takes the runs of one
    /// that stopped once their leases expire.
    #[arg(long, default_value_t = 30.0)]
    lease_seconds: f64,
    /// Runs a worker claims at once.
    #[arg(long, default_value_t = 2)]
    claim_batch: u32,
    /// Attempts per run (a panic or a lost lease spends one) before it ends
    /// failed with its last error.
    #[arg(long, default_value_t = 3)]
    max_attempts: u32,
}

impl QueueArgs {
    fn policy(&self) -> Result<crate::store::LeasePolicy, CliError> {
        if !(self.lease_seconds.is_finite() && (0.1..=86_400.0).contains(&self.lease_seconds)) {
            return Err(CliError::Usage(
                "--lease-seconds must be a number of seconds from 0.1 to 86400".into(),
            ));
        }
        if !(1..=1000).contains(&self.claim_batch) {
            return Err(CliError::Usage("--claim-batch must be 1 to 1000".into()));
        }
        if !(1..=1000).contains(&self.max_attempts) {
            return Err(CliError::Usage("--max-attempts must be 1 to 1000".into()));
        }
        Ok(crate::store::LeasePolicy {
            ttl: std::time::Duration::from_secs_f64(self.lease_seconds),
            batch: self.claim_batch,
            max_attempts: self.max_attempts,
        })
    }
}

fn cores() -> usize {
    std::thread::available_parallelism().map_or(1, |n| n.get())
}

fn grace(seconds: f64) -> Result<std::time::Duration, CliError> {
    if !(seconds.is_finite() && (0.0..=86_400.0).contains(&seconds)) {
        return Err(CliError::Usage(
            "--shutdown-grace must be a number of seconds from 0 to 86400".into(),
        ));
    }
    Ok(std::time::Duration::from_secs_f64(seconds))
}

#[derive(Clone, Copy, Debug, ValueEnum)]
enum Poses {
    /// The <state> block's poses, where Gazebo last saw the boxes.
    State,
    /// The models' own <pose> elements (what the paper's code read).
    Model,
}

#[derive(Clone, Copy, Debug, ValueEnum)]
enum RobotArg {
    /// The TurtleBot3 Burger (SPEC §2).
    Burger,
    /// The Clearpath Jackal (SPEC §5): 0.27 m, 0.5 m/s, a 270° LiDAR to 10 m.
    Jackal,
}

impl From<RobotArg> for crate::profile::RobotProfile {
    fn from(r: RobotArg) -> Self {
        match r {
            RobotArg::Burger => crate::profile::RobotProfile::Burger,
            RobotArg::Jackal => crate::profile::RobotProfile::Jackal,
        }
    }
}

#[derive(Clone, Copy, Debug, ValueEnum)]
enum Suite {
    /// The BARN benchmark (SPEC §5).
    Barn,
}

#[derive(Clone, Copy, Debug, ValueEnum)]
enum PresetArg {
    /// The BARN benchmark: start (-2.25, 3), goal (-2.25, 13), x -4.5..0, y 0..14.
    Barn,
}

#[derive(Clone, Copy, Debug, ValueEnum)]
enum LogFormat {
    /// Human-readable lines.
    Text,
    /// One JSON object per event.
    Json,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Imports a Gazebo SDF world (.world, .sdf), a Moving AI map (.map) or a world
    /// JSON file, validates it and prints the world JSON; or a ROS map_server map
    /// (.yaml with its PGM or PNG image) and prints the map JSON (SPEC §7).
    Import {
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
        /// (barn: SPEC §5); the name defaults to the file stem.
        #[arg(long, value_enum)]
        preset: Option<PresetArg>,
        /// A BARN reference path (`path_N.npy`) to store in the world as its
        /// `reference_path`, between its start and goal: what the service's BARN
        /// scores need.
        #[arg(long)]
        reference: Option<PathBuf>,
    },
    /// Lists the built-in worlds.
    Worlds,
    /// Scores a path in a world with both metric sets.
    Evaluate {
        /// A built-in world name, a world JSON file, an SDF .world or a .map file.
        #[arg(long)]
        world: String,
        /// The path as JSON: [[x, y], ...].
        #[arg(long, allow_hyphen_values = true)]
        path: String,
    },
    /// Runs one simulated run and prints it as JSON.
    Run {
        /// A built-in world name, a world JSON file, an SDF .world or a .map file.
        #[arg(long)]
        world: String,
        /// The planner (psofs, psoa, psod, astar, fringe, dstar-lite, oracle).
        #[arg(long, default_value = "psofs")]
        planner: String,
        /// The experiment seed.
        #[arg(long, default_value_t = 1)]
        seed: u64,
        /// The run's index within its (world, planner) group.
        #[arg(long, default_value_t = 0)]
        run_index: u32,
        #[command(flatten)]
        params: ParamArgs,
        /// Leave the trajectory out of the output.
        #[arg(long)]
        no_trajectory: bool,
    },
    /// Runs the paper's whole experiment (or any worlds x planners x runs) and prints
    /// the paper's tables, or one JSON document with --json.
    Reproduce {
        /// Runs per (world, planner).
        #[arg(long, default_value_t = 20)]
        runs: u32,
        /// The experiment seed.
        #[arg(long, default_value_t = 1, conflicts_with = "seeds")]
        seed: u64,
        /// Several seeds instead of --seed: a range "1..5" (inclusive) or a list
        /// "1,4,9". The experiment is repeated per seed, the tables pool every run,
        /// and a last table says how stable each verdict is across the seeds.
        #[arg(long, value_parser = parse_seeds)]
        seeds: Option<SeedList>,
        /// Comma-separated worlds: built-in names or files.
        #[arg(long, default_value = "easy,medium,hard", value_delimiter = ',')]
        worlds: Vec<String>,
        /// Comma-separated planners.
        #[arg(long, default_value = "psofs,psoa,psod", value_delimiter = ',')]
        planners: Vec<String>,
        /// Worker threads (0: one per core).
        #[arg(long, default_value_t = 0)]
        threads: usize,
        /// The planner the t-tests compare every other planner against (default:
        /// psofs if it runs, else the first planner).
        #[arg(long)]
        reference: Option<String>,
        /// Significance level for the summary.
        #[arg(long, default_value_t = 0.05)]
        alpha: f64,
        #[command(flatten)]
        params: ParamArgs,
        /// Print one JSON document (runs without trajectories, Pareto fronts, t-tests).
        #[arg(long)]
        json: bool,
        /// Report wall times as 0, so that identical experiments print identical bytes.
        #[arg(long)]
        no_timing: bool,
        /// Also write the tables and plots as one self-contained HTML file.
        #[arg(long)]
        html: Option<PathBuf>,
    },
    /// Checks the paper number by number: its nine published best paths
    /// recomputed with its code's metrics, their exact margins as printed and
    /// mirrored across the diagonal, and its six t-test p-values beside pathlab's
    /// (from a fresh run of PSOFS, PSOA and PSOD on the three worlds).
    Paper {
        /// Runs per (world, planner) for the t-tests.
        #[arg(long, default_value_t = 20)]
        runs: u32,
        /// The experiment seed.
        #[arg(long, default_value_t = 1)]
        seed: u64,
        /// Worker threads (0: one per core).
        #[arg(long, default_value_t = 0)]
        threads: usize,
        /// Print one JSON document.
        #[arg(long)]
        json: bool,
        /// Also write the report, with a plot of each path over both frames, as one
        /// self-contained HTML file.
        #[arg(long)]
        html: Option<PathBuf>,
    },
    /// Runs a benchmark suite: `barn DIR` runs every DIR/worlds/world_N.world
    /// (imported with --preset barn) against its DIR/path_files/path_N.npy by
    /// BARN's rules (success within 1 m of the goal, no collision, within 100 s;
    /// score = success x t_opt / clip(t, 2 t_opt, 8 t_opt)) and prints the
    /// per-planner summary and the per-world table, or --json. BARN's goal radius
    /// and time limit are applied over --params.
    Benchmark {
        /// The suite.
        #[arg(value_enum)]
        suite: Suite,
        /// The suite's directory (for barn: the layout of ../shared/data/barn/).
        dir: PathBuf,
        /// Comma-separated planners.
        #[arg(long, default_value = "psofs,psoa,psod", value_delimiter = ',')]
        planners: Vec<String>,
        /// Runs per (world, planner).
        #[arg(long, default_value_t = 10)]
        runs: u32,
        /// The experiment seed.
        #[arg(long, default_value_t = 1)]
        seed: u64,
        /// Worker threads (0: one per core).
        #[arg(long, default_value_t = 0)]
        threads: usize,
        #[command(flatten)]
        params: ParamArgs,
        /// Print one JSON document: {"runs", "summary", "worlds"}.
        #[arg(long)]
        json: bool,
        /// Also write the summary, the difficulty plot and the per-world table as
        /// one self-contained HTML file.
        #[arg(long)]
        html: Option<PathBuf>,
    },
    /// Serves the REST API (under /v1) and the gRPC API, with a pool of workers
    /// running submitted experiments, on a SQLite file or a shared PostgreSQL.
    Serve {
        /// HTTP listen address; port 0 (or just "0") picks a free port.
        #[arg(long, default_value = "127.0.0.1:8080")]
        http: String,
        /// gRPC listen address; port 0 (or just "0") picks a free port.
        #[arg(long, default_value = "127.0.0.1:50051")]
        grpc: String,
        /// The store: a SQLite file (or sqlite:PATH), sqlite::memory: for a
        /// throwaway one, or postgres://... shared with other processes.
        #[arg(long, env = "PATHLAB_DB", default_value = "pathlab.db")]
        db: String,
        /// Workers running experiment runs (default: one per core; 0: none,
        /// an API-only process, with `pathlab worker` processes elsewhere).
        #[arg(long)]
        workers: Option<usize>,
        #[command(flatten)]
        queue: QueueArgs,
        /// Bearer token required on every mutating request (POST; gRPC
        /// CreateWorld, Submit, Cancel, Plan, Evaluate).
        #[arg(long, env = "PATHLAB_TOKEN", hide_env_values = true)]
        token: Option<String>,
        /// Largest request body in bytes.
        #[arg(long, default_value_t = 2 * 1024 * 1024)]
        max_body_bytes: usize,
        /// Largest map upload in bytes (POST /v1/maps, gRPC CreateMap): the
        /// largest map, 16M cells, is about 64 MB as JSON.
        #[arg(long, default_value_t = 80 * 1024 * 1024)]
        max_map_bytes: usize,
        /// Most runs one experiment may plan.
        #[arg(long, default_value_t = 10_000)]
        max_runs: u64,
        /// Most runs waiting or running at once, over all experiments.
        #[arg(long, default_value_t = 1_000_000)]
        max_queued_runs: u64,
        /// Most synchronous plans computing at once (more get 429).
        #[arg(long, default_value_t = 16)]
        max_concurrent_plans: usize,
        /// Seconds a path session (gRPC Paths/Session) may wait for its client's
        /// next message before the server ends it and frees its map cells.
        #[arg(long, default_value_t = 300)]
        session_idle_seconds: u64,
        /// Seconds shutdown waits for runs in flight before it leaves them to the
        /// next start.
        #[arg(long, default_value_t = 30.0)]
        shutdown_grace: f64,
        /// Log as text lines or as JSON objects (one per line, on stderr).
        #[arg(long, value_enum, default_value = "text")]
        log_format: LogFormat,
    },
    /// Runs workers only: claims runs from the store (PostgreSQL, shared with
    /// `pathlab serve --workers 0` and other workers) until SIGTERM or Ctrl-C.
    Worker {
        /// The store (as for serve).
        #[arg(long, env = "PATHLAB_DB")]
        db: String,
        /// Worker tasks (default: one per core).
        #[arg(long)]
        workers: Option<usize>,
        /// Serve /healthz, /readyz and /metrics (Prometheus) on this address.
        #[arg(long)]
        metrics: Option<String>,
        #[command(flatten)]
        queue: QueueArgs,
        /// Seconds shutdown waits for runs in flight before it leaves them to
        /// other workers.
        #[arg(long, default_value_t = 30.0)]
        shutdown_grace: f64,
        /// Log as text lines or as JSON objects (one per line, on stderr).
        #[arg(long, value_enum, default_value = "text")]
        log_format: LogFormat,
    },
    /// Asks a running server whether it is ready (GET /readyz); exits 0 if so.
    /// The container's health check.
    Health {
        /// The server's HTTP address.
        #[arg(long, default_value = "http://127.0.0.1:8080")]
        url: String,
        /// Seconds to wait for each step of the request.
        #[arg(long, default_value_t = 3.0)]
        timeout: f64,
    },
    /// Solves every problem of a Moving AI scenario and checks the optimal lengths.
    Grid {
        /// The octile .map file.
        #[arg(long)]
        map: PathBuf,
        /// The .scen file.
        #[arg(long)]
        scen: PathBuf,
        /// The search algorithm.
        #[arg(long, default_value = "astar")]
        algo: Algorithm,
    },
}

/// Every way a command can fail.
#[derive(Debug, thiserror::Error)]
enum CliError {
    #[error("cannot read {path}: {source}")]
    Read {
        path: String,
        source: std::io::Error,
    },
    #[error("{path}: {source}")]
    Import { path: String, source: ImportError },
    #[error("{path}: {source}")]
    RosMap {
        path: String,
        source: crate::import::rosmap::RosMapError,
    },
    #[error("{0}")]
    World(#[from] WorldError),
    #[error("{0}")]
    Metrics(#[from] MetricsError),
    #[error("{0}")]
    Search(#[from] SearchError),
    #[error("{0}")]
    Run(#[from] crate::run::RunError),
    #[error("{0}")]
    Experiment(#[from] crate::experiment::ExperimentError),
    #[error("{0}")]
    Serve(#[from] crate::server::ServeError),
    #[error("not healthy: {0}")]
    Health(#[from] crate::health::HealthError),
    #[error("cannot start the async runtime: {0}")]
    Runtime(std::io::Error),
    #[error("{what} {path}: {source}")]
    Write {
        what: &'static str,
        path: String,
        source: std::io::Error,
    },
    #[error("{0}")]
    Usage(String),
}

/// An `--html` file being written, opened before any work so that a bad path
/// fails at once.
struct HtmlFile {
    file: std::fs::File,
    path: String,
}

fn open_html(path: Option<&std::path::Path>) -> Result<Option<HtmlFile>, CliError> {
    let Some(path) = path else { return Ok(None) };
    let path = path.display().to_string();
    match std::fs::File::create(&path) {
        Ok(file) => Ok(Some(HtmlFile { file, path })),
        Err(source) => Err(CliError::Write {
            what: "--html",
            path,
            source,
        }),
    }
}

fn write_html(mut out: HtmlFile, doc: &str) -> Result<(), CliError> {
    use std::io::Write;
    out.file
        .write_all(doc.as_bytes())
        .map_err(|source| CliError::Write {
            what: "--html",
            path: out.path,
            source,
        })
}

/// The seeds of `--seeds` (one value to clap, not many).
#[derive(Clone, Debug)]
pub struct SeedList(Vec<u64>);

/// `--seeds`: "A..B" (inclusive, at most [`crate::experiment::MAX_SEEDS`]) or
/// "a,b,c".
fn parse_seeds(s: &str) -> Result<SeedList, String> {
    let number = |t: &str| {
        t.trim()
            .parse::<u64>()
            .map_err(|e| format!("{t:?} is not a seed (an integer from 0 to 2^64 - 1): {e}"))
    };
    let seeds: Vec<u64> = if let Some((a, b)) = s.split_once("..") {
        let (a, b) = (number(a)?, number(b)?);
        if a > b {
            return Err(format!("{s:?}: the range is empty ({a} > {b})"));
        }
        if b - a >= crate::experiment::MAX_SEEDS as u64 {
            return Err(format!(
                "{s:?}: {} seeds; the most is {}",
                u128::from(b - a) + 1,
                crate::experiment::MAX_SEEDS
            ));
        }
        (a..=b).collect()
    } else {
        s.split(',').map(number).collect::<Result<_, _>>()?
    };
    crate::experiment::check_seeds(&seeds)?;
    Ok(SeedList(seeds))
}

fn parse_point(s: &str) -> Result<Point, String> {
    let parts: Vec<&str> = s.split(',').collect();
    match parts.as_slice() {
        [x, y] => match (x.trim().parse::<f64>(), y.trim().parse::<f64>()) {
            (Ok(x), Ok(y)) if x.is_finite() && y.is_finite() => Ok([x, y]),
            _ => Err(format!("{s:?} is not two finite numbers")),
        },
        _ => Err(format!("{s:?} must be \"x,y\"")),
    }
}

fn read(path: &Path) -> Result<String, CliError> {
    std::fs::read_to_string(path).map_err(|source| CliError::Read {
        path: path.display().to_string(),
        source,
    })
}

/// The BARN worlds of `dir` (`worlds/world_N.world`, each with
/// `path_files/path_N.npy`), in the order of N.
fn read_barn(dir: &Path) -> Result<Vec<crate::barn::BarnWorld>, CliError> {
    use crate::import::sdf;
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
        let options = sdf::SdfOptions::chosen(
            Some(sdf::Preset::Barn),
            Some(name.clone()),
            None,
            None,
            sdf::PoseSource::State,
        );
        let mut world =
            sdf::import_sdf(&read(&path)?, &options).map_err(|source| CliError::Import {
                path: path.display().to_string(),
                source,
            })?;
        let npy = dir.join("path_files").join(format!("path_{n}.npy"));
        world.reference_path = read_reference(&npy, &world)?;
        out.push(crate::barn::BarnWorld::new(world).map_err(CliError::Usage)?);
    }
    Ok(out)
}

/// A ROS map_server map: the YAML file and the image it names (relative to it),
/// named `name` or after the YAML file.
fn import_ros_map(
    yaml_path: &Path,
    name: Option<&str>,
) -> Result<crate::occupancy::OccupancyMap, CliError> {
    use crate::import::rosmap;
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
    let bytes = std::fs::read(&image_path).map_err(|source| CliError::Read {
        path: format!(
            "{} (the image {} names)",
            image_path.display(),
            yaml_path.display()
        ),
        source,
    })?;
    let image = rosmap::decode_image(&bytes).map_err(wrap(&image_path))?;
    let name = name.map_or_else(|| file_stem(yaml_path), str::to_string);
    rosmap::occupancy(&yaml, &image, &name).map_err(wrap(yaml_path))
}

/// A BARN reference path from its `.npy` cells, between `world`'s start and goal.
fn read_reference(npy: &Path, world: &crate::world::World) -> Result<Vec<Point>, CliError> {
    let bytes = std::fs::read(npy).map_err(|source| CliError::Read {
        path: npy.display().to_string(),
        source,
    })?;
    let cells = crate::barn::read_npy_pairs(&bytes)
        .map_err(|e| CliError::Usage(format!("{}: {e}", npy.display())))?;
    Ok(crate::barn::reference_path(&cells, world.start, world.goal))
}

fn file_stem(path: &Path) -> String {
    path.file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_else(|| "world".into())
}

struct ImportOptions {
    name: Option<String>,
    start: Option<Point>,
    goal: Option<Point>,
    poses: sdf::PoseSource,
    cell_size: f64,
    preset: Option<sdf::Preset>,
}

impl Default for ImportOptions {
    fn default() -> Self {
        ImportOptions {
            name: None,
            start: None,
            goal: None,
            poses: sdf::PoseSource::State,
            cell_size: 1.0,
            preset: None,
        }
    }
}

/// Reads a world from a file, choosing the importer by extension.
fn import_file(path: &Path, o: &ImportOptions) -> Result<World, CliError> {
    let text = read(path)?;
    let ext = path.extension().map(|e| e.to_string_lossy().to_lowercase());
    let wrap = |source| CliError::Import {
        path: path.display().to_string(),
        source,
    };
    let mut world = match ext.as_deref() {
        Some("world") | Some("sdf") | Some("xml") => {
            // Every BARN world is named "default": name it after its file.
            let name = o
                .name
                .clone()
                .or_else(|| o.preset.is_some().then(|| file_stem(path)));
            let opts = sdf::SdfOptions::chosen(o.preset, name, o.start, o.goal, o.poses);
            sdf::import_sdf(&text, &opts).map_err(wrap)?
        }
        Some("map") => {
            let name = o.name.clone().unwrap_or_else(|| file_stem(path));
            movingai::map_to_world(&text, &name, o.cell_size, o.start, o.goal).map_err(wrap)?
        }
        _ => World::from_json(&text).map_err(|e| wrap(ImportError::World(e)))?,
    };
    if ext.as_deref() == Some("json")
        || !matches!(ext.as_deref(), Some("world" | "sdf" | "xml" | "map"))
    {
        if let Some(n) = &o.name {
            world.name = n.clone();
        }
        if let Some(s) = o.start {
            world.start = s;
        }
        if let Some(g) = o.goal {
            world.goal = g;
        }
        world.validate(crate::burger::FOOTPRINT_RADIUS)?;
    }
    Ok(world)
}

/// A built-in world's name, or a file to import.
fn resolve_world(spec: &str) -> Result<World, CliError> {
    if let Some(w) = world::builtin(spec) {
        return Ok(w);
    }
    let path = Path::new(spec);
    if !path.exists() {
        let names: Vec<_> = world::builtin_names().collect();
        return Err(CliError::Usage(format!(
            "--world {spec:?} is neither a built-in world ({}) nor a file",
            names.join(", ")
        )));
    }
    import_file(path, &ImportOptions::default())
}

fn parse_path(text: &str) -> Result<Vec<Point>, CliError> {
    // serde_json rejects NaN and infinities, so only finite numbers get through.
    serde_json::from_str::<Vec<Point>>(text)
        .map_err(|e| CliError::Usage(format!("--path must be a JSON list of [x, y] pairs: {e}")))
}

/// `--params` and `--robot`, as run, reproduce and benchmark take them.
#[derive(clap::Args, Debug)]
struct ParamArgs {
    /// Parameter overrides as JSON, e.g. '{"sim": {"safety_margin": 0.2}, "planner":
    /// {"population": 30}}' (names as in src/sim/mod.rs and src/planners/mod.rs).
    #[arg(long)]
    params: Option<String>,
    /// The robot whose figures the parameters start from (SPEC §2, §5); --params
    /// then overrides them field by field.
    #[arg(long, value_enum, default_value = "burger")]
    robot: RobotArg,
}

impl ParamArgs {
    fn resolve(&self) -> Result<crate::run::Params, CliError> {
        parse_params(self.params.as_deref(), self.robot)
    }
}

fn parse_params(text: Option<&str>, robot: RobotArg) -> Result<crate::run::Params, CliError> {
    let profile = crate::profile::RobotProfile::from(robot);
    let params = match text {
        Some(t) => {
            let overrides: serde_json::Value =
                serde_json::from_str(t).map_err(|e| CliError::Usage(format!("--params: {e}")))?;
            profile
                .params_with(&overrides)
                .map_err(|e| CliError::Usage(format!("--params: {e}")))?
        }
        None => profile.params(),
    };
    params
        .validate()
        .map_err(|e| CliError::Usage(format!("--params: {e}")))?;
    Ok(params)
}

fn run(cli: Cli) -> Result<(), CliError> {
    match cli.command {
        Command::Import {
            file,
            name,
            start,
            goal,
            poses,
            cell_size,
            preset,
            reference,
        } => {
            let opts = ImportOptions {
                name,
                start,
                goal,
                poses: match poses {
                    Poses::State => sdf::PoseSource::State,
                    Poses::Model => sdf::PoseSource::Model,
                },
                cell_size,
                preset: preset.map(|PresetArg::Barn| sdf::Preset::Barn),
            };
            let ext = file.extension().map(|e| e.to_string_lossy().to_lowercase());
            if matches!(ext.as_deref(), Some("yaml" | "yml")) {
                let map = import_ros_map(&file, opts.name.as_deref())?;
                println!("{}", map.to_json());
                return Ok(());
            }
            let mut world = import_file(&file, &opts)?;
            if let Some(npy) = reference {
                world.reference_path = read_reference(&npy, &world)?;
                world.validate(crate::burger::FOOTPRINT_RADIUS)?;
            }
            println!("{}", world.to_json_pretty());
        }
        Command::Worlds => {
            for name in world::builtin_names() {
                let w = world::builtin(name).expect("listed names exist");
                println!(
                    "{name}\t{} obstacles\t{} walls\tstart {:?}\tgoal {:?}",
                    w.obstacles.len(),
                    w.walls.len(),
                    w.start,
                    w.goal
                );
            }
        }
        Command::Evaluate { world, path } => {
            let world = resolve_world(&world)?;
            let path = parse_path(&path)?;
            let m = Scorer::new(&world).evaluate(&path)?;
            println!("{}", serde_json::to_string(&m).expect("metrics serialise"));
        }
        Command::Run {
            world,
            planner,
            seed,
            run_index,
            params,
            no_trajectory,
        } => {
            let world = resolve_world(&world)?;
            let params = params.resolve()?;
            let oracle = crate::run::oracle_length(&world, &params.planner);
            let mut record =
                crate::run::execute(&world, &planner, seed, run_index, &params, oracle)?;
            if no_trajectory {
                record.trajectory.clear();
            }
            println!(
                "{}",
                serde_json::to_string(&record).expect("records serialise")
            );
        }
        Command::Paper {
            runs,
            seed,
            threads,
            json,
            html,
        } => {
            let html_file = open_html(html.as_deref())?;
            let report = crate::paper::report(runs, seed, threads)?;
            if let Some(file) = html_file {
                write_html(
                    file,
                    &crate::report::paper_html_document(&report, runs, seed),
                )?;
            }
            if json {
                println!(
                    "{}",
                    serde_json::to_string(&report).expect("reports serialise")
                );
            } else {
                print!("{}", crate::report::paper_text(&report));
            }
        }
        Command::Reproduce {
            runs,
            seed,
            seeds,
            worlds,
            planners,
            threads,
            reference,
            alpha,
            params,
            json,
            no_timing,
            html,
        } => {
            let worlds = worlds
                .iter()
                .map(|w| resolve_world(w))
                .collect::<Result<Vec<_>, _>>()?;
            let reference = reference.unwrap_or_else(|| {
                let psofs = "psofs".to_string();
                if planners.contains(&psofs) {
                    psofs
                } else {
                    planners.first().cloned().unwrap_or(psofs)
                }
            });
            if !planners.contains(&reference) {
                return Err(CliError::Usage(format!(
                    "--reference {reference:?} is not among --planners {}",
                    planners.join(",")
                )));
            }
            if !(alpha > 0.0 && alpha < 1.0) {
                return Err(CliError::Usage(format!(
                    "--alpha {alpha} must be in (0, 1)"
                )));
            }
            let experiment = crate::experiment::Experiment {
                worlds,
                planners,
                runs,
                seed,
                seeds: seeds.map(|s| s.0).unwrap_or_default(),
                params: params.resolve()?,
            };
            experiment.validate()?;
            let html_file = open_html(html.as_deref())?;
            let options = crate::report::ReproduceOptions {
                threads,
                reference: reference.clone(),
                alpha,
                json,
                no_timing,
            };
            let (runs, oracles) = crate::report::reproduce(&experiment, &options)?;
            if let Some(file) = html_file {
                let doc =
                    crate::report::html_document(&experiment, &runs, &oracles, &reference, alpha);
                write_html(file, &doc)?;
            }
        }
        Command::Benchmark {
            suite: Suite::Barn,
            dir,
            planners,
            runs,
            seed,
            threads,
            params,
            json,
            html,
        } => {
            let robot = crate::profile::RobotProfile::from(params.robot);
            let params = params.resolve()?;
            let worlds = read_barn(&dir)?;
            let html_file = open_html(html.as_deref())?;
            let (report, records) = crate::barn::benchmark_with_records(
                &worlds, &planners, runs, seed, params, threads,
            )?;
            if let Some(file) = html_file {
                // The first run of each (planner, ending) that failed, to plot.
                let failing: Vec<(&World, &crate::run::RunRecord)> = report
                    .failures
                    .iter()
                    .filter_map(|f| {
                        let run = records.iter().find(|r| {
                            r.planner == f.planner
                                && r.world == f.first_world
                                && r.run_index == f.first_run_index
                        })?;
                        let world = worlds.iter().find(|w| w.world.name == run.world)?;
                        Some((&world.world, run))
                    })
                    .collect();
                let body = format!(
                    "<h1>BARN benchmark</h1><p>{} worlds, {runs} runs per (world, planner), \
                     seed {seed}, robot {}. Made by <code>pathlab benchmark barn</code>.</p>{}",
                    worlds.len(),
                    robot.name(),
                    crate::html::barn_report(&report, &failing)
                );
                write_html(file, &crate::html::page("pathlab: BARN", &body, true))?;
            }
            if json {
                println!(
                    "{}",
                    serde_json::to_string(&report).expect("reports serialise")
                );
            } else {
                print!("{}", crate::report::barn_text(&report, runs, seed));
            }
        }
        Command::Serve {
            http,
            grpc,
            db,
            workers,
            queue,
            token,
            max_body_bytes,
            max_map_bytes,
            max_runs,
            max_queued_runs,
            max_concurrent_plans,
            session_idle_seconds,
            shutdown_grace,
            log_format,
        } => {
            let shutdown_grace = grace(shutdown_grace)?;
            let policy = queue.policy()?;
            init_logging(log_format);
            let config = crate::server::ServeConfig {
                http: listen_address(&http),
                grpc: listen_address(&grpc),
                db,
                workers: workers.unwrap_or_else(cores),
                policy,
                token: token.filter(|t| !t.is_empty()),
                limits: crate::api::Limits {
                    body_bytes: max_body_bytes,
                    map_body_bytes: max_map_bytes,
                    runs_per_experiment: max_runs,
                    queued_runs: max_queued_runs,
                    concurrent_plans: max_concurrent_plans,
                    session_idle: std::time::Duration::from_secs(session_idle_seconds),
                },
                shutdown_grace,
            };
            let runtime = tokio::runtime::Builder::new_multi_thread()
                .enable_all()
                .build()
                .map_err(CliError::Runtime)?;
            runtime.block_on(crate::server::serve(config))?;
        }
        Command::Worker {
            db,
            workers,
            metrics,
            queue,
            shutdown_grace,
            log_format,
        } => {
            let config = crate::server::WorkerProcessConfig {
                db,
                workers: workers.unwrap_or_else(cores).max(1),
                policy: queue.policy()?,
                metrics: metrics.as_deref().map(listen_address),
                shutdown_grace: grace(shutdown_grace)?,
            };
            init_logging(log_format);
            let runtime = tokio::runtime::Builder::new_multi_thread()
                .enable_all()
                .build()
                .map_err(CliError::Runtime)?;
            runtime.block_on(crate::server::work(config))?;
        }
        Command::Health { url, timeout } => {
            if !(timeout > 0.0 && timeout <= 3600.0) {
                return Err(CliError::Usage(format!(
                    "--timeout must be a number of seconds in (0, 3600] (got {timeout})"
                )));
            }
            crate::health::check(&url, std::time::Duration::from_secs_f64(timeout))?;
            println!("ready");
        }
        Command::Grid { map, scen, algo } => {
            let grid: Grid =
                movingai::parse_map(&read(&map)?).map_err(|source| CliError::Import {
                    path: map.display().to_string(),
                    source,
                })?;
            let problems =
                movingai::parse_scen(&read(&scen)?).map_err(|source| CliError::Import {
                    path: scen.display().to_string(),
                    source,
                })?;
            let mut optimal = 0;
            for p in &problems {
                let r = algo.run(&grid, p.start, p.goal)?;
                let length = r.path.as_ref().map(|path| path.cost);
                let ok = match length {
                    Some(l) => (l - p.optimal).abs() <= OPTIMAL_TOLERANCE,
                    None => p.optimal == 0.0,
                };
                optimal += usize::from(ok);
                println!(
                    "{}",
                    json!({
                        "start": [p.start.x, p.start.y],
                        "goal": [p.goal.x, p.goal.y],
                        "length": length,
                        "expected": p.optimal,
                        "expanded": r.expanded,
                    })
                );
            }
            println!("{optimal}/{} optimal", problems.len());
        }
    }
    Ok(())
}

/// A bare port ("8080", "0") listens on loopback.
fn listen_address(a: &str) -> String {
    if a.parse::<u16>().is_ok() {
        format!("127.0.0.1:{a}")
    } else {
        a.to_string()
    }
}

/// Structured logs on stderr: `RUST_LOG` filters (default `info`).
fn init_logging(format: LogFormat) {
    use std::io::IsTerminal;
    let filter = tracing_subscriber::EnvFilter::try_from_default_env()
        .unwrap_or_else(|_| tracing_subscriber::EnvFilter::new("info"));
    let builder = tracing_subscriber::fmt()
        .with_env_filter(filter)
        .with_writer(std::io::stderr);
    let _ = match format {
        LogFormat::Json => builder.json().try_init(),
        LogFormat::Text => builder
            .with_ansi(std::io::stderr().is_terminal())
            .try_init(),
    };
}

/// Runs the command line; the binary's `main`.
pub fn main() -> ExitCode {
    let cli = Cli::parse();
    match run(cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::FAILURE
        }
    }
}
