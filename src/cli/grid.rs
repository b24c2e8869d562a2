//! `pathlab grid`: a Moving AI scenario solved and checked against its optimal
//! lengths.

use super::files::read;
use super::CliError;
use pathlab_core::grid::Grid;
use pathlab_core::import::movingai;
use pathlab_core::search::Algorithm;
use serde_json::json;
use std::path::PathBuf;

/// Lengths within this of a benchmark's optimum count as optimal (docs/tests.md).
pub const OPTIMAL_TOLERANCE: f64 = 1e-3;

/// Solves every problem of a Moving AI scenario and checks the optimal lengths.
#[derive(clap::Args, Debug)]
pub(super) struct Args {
    /// The octile .map file.
    #[arg(long)]
    map: PathBuf,
    /// The .scen file.
    #[arg(long)]
    scen: PathBuf,
    /// The search algorithm.
    #[arg(long, default_value = "astar")]
    algo: Algorithm,
}

pub(super) fn exec(a: Args) -> Result<(), CliError> {
    let grid: Grid = movingai::parse_map(&read(&a.map)?).map_err(|source| CliError::Import {
        path: a.map.display().to_string(),
        source,
    })?;
    let problems = movingai::parse_scen(&read(&a.scen)?).map_err(|source| CliError::Import {
        path: a.scen.display().to_string(),
        source,
    })?;
    let mut optimal = 0;
    for p in &problems {
        let r = a.algo.run(&grid, p.start, p.goal)?;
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
    Ok(())
}
