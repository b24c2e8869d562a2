//! The command-line edge: parses arguments (clap), reads files, calls the core and
//! prints JSON. Every failure becomes one `error: ...` line on stderr and a
//! non-zero exit; nothing here panics on bad input.
//!
//! One file per command, each with its `Args` and `fn exec(args) -> Result<(),
//! CliError>`; [`args`] holds what several commands share, [`files`] what reads
//! and writes files. Text reports come from [`crate::report`], HTML from
//! [`crate::html`].

mod args;
mod benchmark;
mod evaluate;
mod files;
mod grid;
mod health;
mod import;
mod paper;
mod reproduce;
mod run;
mod serve;
mod worker;
mod worlds;

pub use args::SeedList;
pub use grid::OPTIMAL_TOLERANCE;

use clap::{Parser, Subcommand};
use pathlab_core::import::ImportError;
use pathlab_core::metrics::MetricsError;
use pathlab_core::search::SearchError;
use pathlab_core::world::WorldError;
use std::process::ExitCode;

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

#[derive(Subcommand, Debug)]
enum Command {
    Import(import::Args),
    /// Lists the built-in worlds.
    Worlds,
    Evaluate(evaluate::Args),
    Run(run::Args),
    Reproduce(reproduce::Args),
    Paper(paper::Args),
    Benchmark(benchmark::Args),
    Serve(serve::Args),
    Worker(worker::Args),
    Health(health::Args),
    Grid(grid::Args),
}

/// Every way a command can fail.
#[derive(Debug, thiserror::Error)]
pub(crate) enum CliError {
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
        source: pathlab_core::import::rosmap::RosMapError,
    },
    #[error("{0}")]
    World(#[from] WorldError),
    #[error("{0}")]
    Metrics(#[from] MetricsError),
    #[error("{0}")]
    Search(#[from] SearchError),
    #[error("{0}")]
    Run(#[from] pathlab_core::run::RunError),
    #[error("{0}")]
    Experiment(#[from] pathlab_core::experiment::ExperimentError),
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
    #[error("{what}: {source}")]
    Plot {
        what: &'static str,
        source: crate::plots::PlotError,
    },
}

fn exec(command: Command) -> Result<(), CliError> {
    match command {
        Command::Import(a) => import::exec(a),
        Command::Worlds => worlds::exec(),
        Command::Evaluate(a) => evaluate::exec(a),
        Command::Run(a) => run::exec(a),
        Command::Reproduce(a) => reproduce::exec(a),
        Command::Paper(a) => paper::exec(a),
        Command::Benchmark(a) => benchmark::exec(a),
        Command::Serve(a) => serve::exec(a),
        Command::Worker(a) => worker::exec(a),
        Command::Health(a) => health::exec(a),
        Command::Grid(a) => grid::exec(a),
    }
}

/// Runs a server (`serve`, `worker`) on a multi-threaded runtime. The server
/// has already spent the shutdown grace when it returns: the runtime is then
/// shut down without waiting for blocking tasks (a run cut off at the grace, a
/// plot still drawing), which end with the process.
fn run_server(
    server: impl std::future::Future<Output = Result<(), crate::server::ServeError>>,
) -> Result<(), CliError> {
    let runtime = tokio::runtime::Builder::new_multi_thread()
        .enable_all()
        .build()
        .map_err(CliError::Runtime)?;
    let result = runtime.block_on(server);
    runtime.shutdown_timeout(std::time::Duration::from_millis(100));
    Ok(result?)
}

/// Runs the command line; the binary's `main`.
pub fn main() -> ExitCode {
    let cli = Cli::parse();
    match exec(cli.command) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::FAILURE
        }
    }
}
