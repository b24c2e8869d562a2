//! `pathlab evaluate`: a path scored in a world with both metric sets.

use super::files::resolve_world;
use super::CliError;
use pathlab_core::geometry::Point;
use pathlab_core::metrics::Scorer;

/// Scores a path in a world with both metric sets.
#[derive(clap::Args, Debug)]
pub(super) struct Args {
    /// A built-in world name, a world JSON file, an SDF .world or a .map file.
    #[arg(long)]
    world: String,
    /// The path as JSON: [[x, y], ...].
    #[arg(long, allow_hyphen_values = true)]
    path: String,
}

pub(super) fn exec(a: Args) -> Result<(), CliError> {
    let world = resolve_world(&a.world)?;
    let path = parse_path(&a.path)?;
    let m = Scorer::new(&world).evaluate(&path)?;
    println!("{}", serde_json::to_string(&m).expect("metrics serialise"));
    Ok(())
}

fn parse_path(text: &str) -> Result<Vec<Point>, CliError> {
    // serde_json rejects NaN and infinities, so only finite numbers get through.
    serde_json::from_str::<Vec<Point>>(text)
        .map_err(|e| CliError::Usage(format!("--path must be a JSON list of [x, y] pairs: {e}")))
}
