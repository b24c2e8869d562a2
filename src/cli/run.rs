//! `pathlab run`: one simulated run, printed as JSON.

use super::args::{ParamArgs, PresetArg};
use super::files::resolve_world_as;
use super::CliError;
use pathlab_core::import::ImportError;
use pathlab_core::world::WorldError;

/// Runs one simulated run and prints it as JSON.
#[derive(clap::Args, Debug)]
pub(super) struct Args {
    /// A built-in world name, a world JSON file, an SDF .world or a .map file.
    #[arg(long)]
    world: String,
    /// SDF: a benchmark's start, goal and bounds, every model an obstacle
    /// (barn: docs/barn.md), as `benchmark barn` imports its worlds; the name
    /// defaults to the file stem.
    #[arg(long, value_enum)]
    preset: Option<PresetArg>,
    /// The planner (psofs, psofs+, psoa, psod, astar, fringe, dstar-lite, oracle, dwa, mppi, psofs-fast, pso-mpc).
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
}

pub(super) fn exec(a: Args) -> Result<(), CliError> {
    let world = resolve_world_as(&a.world, a.preset.map(Into::into)).map_err(|e| {
        // An SDF world read with the paper's start and goal that lie outside
        // it (BARN's do): say which option reads it as its benchmark does.
        match &e {
            CliError::Import {
                source: ImportError::World(WorldError::Invalid { field, .. }),
                ..
            } if a.preset.is_none() && (field == "start" || field == "goal") => CliError::Usage(
                format!("{e} (SDF worlds get the paper's start and goal; --preset barn reads a BARN world as `benchmark barn` does)"),
            ),
            _ => e,
        }
    })?;
    let params = a.params.resolve()?;
    let oracle = pathlab_core::run::oracle_length(&world, &params.planner);
    let mut record =
        pathlab_core::run::execute(&world, &a.planner, a.seed, a.run_index, &params, oracle)?;
    if a.no_trajectory {
        record.trajectory.clear();
    }
    println!(
        "{}",
        serde_json::to_string(&record).expect("records serialise")
    );
    Ok(())
}
