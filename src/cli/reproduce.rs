//! `pathlab reproduce`: the paper's experiment (or any worlds x planners x runs),
//! its tables on stdout, optionally JSON and an HTML report.

use super::args::{parse_seeds, ParamArgs, SeedList};
use super::files::{open_html, resolve_world, write_output};
use super::CliError;
use std::path::PathBuf;

/// Runs the paper's whole experiment (or any worlds x planners x runs) and prints
/// the paper's tables, or one JSON document with --json.
#[derive(clap::Args, Debug)]
pub(super) struct Args {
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
}

pub(super) fn exec(a: Args) -> Result<(), CliError> {
    let worlds = a
        .worlds
        .iter()
        .map(|w| resolve_world(w))
        .collect::<Result<Vec<_>, _>>()?;
    let planners = a.planners;
    let reference = a
        .reference
        .unwrap_or_else(|| pathlab_core::experiment::default_reference(&planners));
    if !planners.contains(&reference) {
        return Err(CliError::Usage(format!(
            "--reference {reference:?} is not among --planners {}",
            planners.join(",")
        )));
    }
    let alpha = a.alpha;
    if !(alpha > 0.0 && alpha < 1.0) {
        return Err(CliError::Usage(format!(
            "--alpha {alpha} must be in (0, 1)"
        )));
    }
    let experiment = pathlab_core::experiment::Experiment {
        worlds,
        planners,
        runs: a.runs,
        seed: a.seed,
        seeds: a.seeds.map(|s| s.0).unwrap_or_default(),
        params: a.params.resolve()?,
    };
    experiment.validate()?;
    let html_file = open_html(a.html.as_deref())?;
    let options = crate::report::ReproduceOptions {
        threads: a.threads,
        reference: reference.clone(),
        alpha,
        json: a.json,
        no_timing: a.no_timing,
    };
    let (runs, oracles) = crate::report::reproduce(&experiment, &options)?;
    if let Some(file) = html_file {
        let doc = crate::html::reproduce_document(&experiment, &runs, &oracles, &reference, alpha);
        write_output(file, &doc)?;
    }
    Ok(())
}
