//! `pathlab benchmark`: a benchmark suite by its own rules (BARN, docs/barn.md).

use super::args::ParamArgs;
use super::files::{open_html, open_output, read_barn, write_output};
use super::CliError;
use clap::ValueEnum;
use pathlab_core::barn::compare::{self, Comparison};
use pathlab_core::run::RunRecord;
use pathlab_core::world::World;
use std::path::PathBuf;

#[derive(Clone, Copy, Debug, ValueEnum)]
pub(super) enum Suite {
    /// The BARN benchmark (docs/barn.md).
    Barn,
}

/// Runs a benchmark suite: `barn DIR` runs every DIR/worlds/world_N.world
/// (imported with --preset barn) against its DIR/path_files/path_N.npy by
/// BARN's rules (success within 1 m of the goal, no collision, within 100 s;
/// score = success x t_opt / clip(t, 2 t_opt, 8 t_opt)) and prints the
/// per-planner summary and the per-world table, or --json. BARN's goal radius
/// and time limit are applied over --params.
#[derive(clap::Args, Debug)]
pub(super) struct Args {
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
    /// Print one JSON document: {"runs", "summary", "worlds", "failures"}, and
    /// "comparisons" with --compare.
    #[arg(long)]
    json: bool,
    /// Also write the summary, the difficulty plot and the per-world table as
    /// one self-contained HTML file.
    #[arg(long)]
    html: Option<PathBuf>,
    /// Also write the standing plot as an SVG file: every planner's success
    /// and mean score with their 95% intervals, the --compare entries beside
    /// them in black.
    #[arg(long)]
    svg: Option<PathBuf>,
    /// Compare with a published per-run file (`world success collision
    /// timeout time score` a line, as the BARN Challenge publishes them):
    /// `[PLANNER=]FILE`, repeatable. Without PLANNER, the planner the file is
    /// named after (dwa.txt: dwa) if it ran, else the first planner.
    #[arg(long, value_name = "[PLANNER=]FILE")]
    compare: Vec<String>,
}

/// One `--compare`: pathlab's planner, the entry's name, its runs.
struct Published {
    planner: String,
    name: String,
    runs: Vec<pathlab_core::barn::compare::PublishedRun>,
}

fn read_compare(spec: &str, planners: &[String]) -> Result<Published, CliError> {
    let (planner, file) = match spec.split_once('=') {
        Some((p, f)) if !p.is_empty() && !p.contains('/') => (Some(p.to_string()), f),
        _ => (None, spec),
    };
    let path = std::path::Path::new(file);
    let name = super::files::file_stem(path);
    let planner = match planner {
        Some(p) if planners.contains(&p) => p,
        Some(p) => {
            return Err(CliError::Usage(format!(
                "--compare {spec}: planner {p:?} is not among --planners ({})",
                planners.join(",")
            )))
        }
        None if planners.contains(&name) => name.clone(),
        None => planners.first().cloned().unwrap_or_default(),
    };
    let text = super::files::read(path)?;
    let runs = pathlab_core::barn::compare::read_published(&text)
        .map_err(|e| CliError::Usage(format!("--compare {}: {e}", path.display())))?;
    Ok(Published {
        planner,
        name,
        runs,
    })
}

pub(super) fn exec(a: Args) -> Result<(), CliError> {
    let Suite::Barn = a.suite;
    let robot = pathlab_core::profile::RobotProfile::from(a.params.robot);
    let params = a.params.resolve()?;
    let worlds = read_barn(&a.dir)?;
    let published = a
        .compare
        .iter()
        .map(|spec| read_compare(spec, &a.planners))
        .collect::<Result<Vec<_>, _>>()?;
    let html_file = open_html(a.html.as_deref())?;
    let svg_file = open_output("--svg", a.svg.as_deref())?;
    let (report, records) = pathlab_core::barn::benchmark_with_records(
        &worlds,
        &a.planners,
        a.runs,
        a.seed,
        params,
        a.threads,
    )?;
    let comparisons: Vec<Comparison> = published
        .iter()
        .map(|p| compare::compare(&p.planner, &p.name, &report.runs, &worlds, &p.runs, a.seed))
        .collect();
    if let Some(file) = svg_file {
        let svg = crate::plots::barn_standing_svg(&report, &comparisons).map_err(|source| {
            CliError::Plot {
                what: "--svg",
                source,
            }
        })?;
        write_output(file, &svg)?;
    }
    if let Some(file) = html_file {
        // The first run of each (planner, ending) that failed, to plot.
        let failing: Vec<(&World, &RunRecord)> = report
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
        let doc = crate::html::barn_document(
            &report,
            &comparisons,
            &failing,
            worlds.len(),
            a.runs,
            a.seed,
            robot,
        );
        write_output(file, &doc)?;
    }
    if a.json {
        #[derive(serde::Serialize)]
        struct Document<'a> {
            #[serde(flatten)]
            report: &'a pathlab_core::barn::BarnReport,
            #[serde(skip_serializing_if = "<[Comparison]>::is_empty")]
            comparisons: &'a [Comparison],
        }
        let doc = Document {
            report: &report,
            comparisons: &comparisons,
        };
        println!(
            "{}",
            serde_json::to_string(&doc).expect("reports serialise")
        );
    } else {
        print!("{}", crate::report::barn_text(&report, a.runs, a.seed));
        for c in &comparisons {
            print!("{}", crate::report::barn_comparison_text(c));
        }
    }
    Ok(())
}
