//! The run table as CSV: one row per stored run, the most used fields flat.

use pathlab_core::run::RunRecord;

/// The CSV columns of one run.
const HEADER: [&str; 22] = [
    "world",
    "planner",
    "run_index",
    "seed",
    "outcome",
    "paper_length",
    "paper_smoothness",
    "paper_safety",
    "exact_length",
    "exact_smoothness",
    "exact_max_turn",
    "exact_clearance",
    "exact_margin",
    "trajectory_length",
    "trajectory_clearance",
    "oracle_length",
    "length_ratio",
    "sim_time_s",
    "wall_ms",
    "decisions",
    "replans",
    "turning_points",
];

fn row(r: &RunRecord) -> Vec<String> {
    let f = |v: Option<f64>| v.map(|x| x.to_string()).unwrap_or_default();
    vec![
        r.world.clone(),
        r.planner.clone(),
        r.run_index.to_string(),
        r.seed.to_string(),
        r.outcome.name().to_string(),
        f(r.paper.map(|m| m.length)),
        f(r.paper.map(|m| m.smoothness)),
        f(r.paper.and_then(|m| m.safety)),
        f(r.exact.map(|m| m.length)),
        f(r.exact.map(|m| m.smoothness)),
        f(r.exact.map(|m| m.max_turn)),
        f(r.exact.map(|m| m.clearance)),
        f(r.exact.map(|m| m.margin)),
        f(r.trajectory_exact.map(|m| m.length)),
        f(r.trajectory_exact.map(|m| m.clearance)),
        f(r.oracle_length),
        f(r.length_ratio),
        r.sim_time_s.to_string(),
        r.wall_ms.to_string(),
        r.stats.planner.decisions.to_string(),
        r.stats.planner.replans.to_string(),
        r.path.len().to_string(),
    ]
}

/// The runs as CSV bytes, header first.
pub(super) fn runs_csv(runs: &[RunRecord]) -> Result<Vec<u8>, csv::Error> {
    let mut w = csv::Writer::from_writer(Vec::new());
    w.write_record(HEADER)?;
    for r in runs {
        w.write_record(row(r))?;
    }
    w.flush()?;
    w.into_inner().map_err(|e| e.into_error().into())
}
