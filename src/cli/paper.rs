//! `pathlab paper`: the paper checked number by number.

use super::files::{open_html, write_output};
use super::CliError;

/// Checks the paper number by number: its nine published best paths
/// recomputed with its code's metrics, their exact margins as printed and
/// mirrored across the diagonal, and its six t-test p-values beside pathlab's
/// (from a fresh run of PSOFS, PSOA and PSOD on the three worlds).
#[derive(clap::Args, Debug)]
pub(super) struct Args {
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
    html: Option<std::path::PathBuf>,
}

pub(super) fn exec(a: Args) -> Result<(), CliError> {
    let html_file = open_html(a.html.as_deref())?;
    let report = pathlab_core::paper::report(a.runs, a.seed, a.threads)?;
    if let Some(file) = html_file {
        write_output(file, &crate::html::paper_document(&report, a.runs, a.seed))?;
    }
    if a.json {
        println!(
            "{}",
            serde_json::to_string(&report).expect("reports serialise")
        );
    } else {
        print!("{}", crate::report::paper_text(&report));
    }
    Ok(())
}
