//! HTML for the dashboard and `pathlab reproduce --html`: one function renders an
//! experiment's per-world tables (best solutions in both metric sets, oracle
//! length and length/oracle ratios, success rates, t-tests with p < alpha
//! marked), its plots inline as SVG, and its run table. Pure text in, text out.

use crate::job::ExperimentView;
use crate::plots;
use crate::report::interval;
use pathlab_core::experiment::{
    pareto_fronts, ttests, Experiment, Metric, MetricSet, TestResult, METRICS,
};
use pathlab_core::run::{Outcome, RunRecord};
use pathlab_core::world::World;
use std::fmt::Write as _;

/// The dashboard's stylesheet.
pub const STYLE: &str = include_str!("../assets/style.css");
/// The dashboard's script (live progress, cancel, run filter, submit form).
pub const SCRIPT: &str = include_str!("../assets/app.js");

/// Escapes text for HTML content and attribute values.
pub fn esc(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&#39;"),
            c => out.push(c),
        }
    }
    out
}

/// A whole page. With `inline` the stylesheet and script are embedded (a
/// self-contained file); otherwise they are linked from `/assets/`.
pub fn page(title: &str, body: &str, inline: bool) -> String {
    let (style, script) = if inline {
        (
            format!("<style>\n{STYLE}</style>"),
            format!("<script>\n{SCRIPT}</script>"),
        )
    } else {
        (
            "<link rel=\"stylesheet\" href=\"/assets/style.css\">".to_string(),
            "<script src=\"/assets/app.js\" defer></script>".to_string(),
        )
    };
    format!(
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n\
         <meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n\
         <title>{}</title>\n{style}\n{script}\n</head>\n<body>\n{body}\n</body>\n</html>\n",
        esc(title)
    )
}

fn num(v: Option<f64>, digits: usize) -> String {
    v.map_or_else(|| "–".to_string(), |x| format!("{x:.digits$}"))
}

fn p_cell(t: &TestResult, alpha: f64) -> String {
    match (t.t, t.p) {
        (Some(tv), Some(p)) if p < alpha => {
            format!("<td class=\"sig\" title=\"p &lt; {alpha}\">{tv:.2} / {p:.4}*</td>")
        }
        (Some(tv), Some(p)) => format!("<td>{tv:.2} / {p:.4}</td>"),
        _ => format!(
            "<td class=\"na\" title=\"{}\">–</td>",
            esc(t.error.as_deref().unwrap_or(""))
        ),
    }
}

/// What an experiment report shows.
pub struct Report<'a> {
    /// The worlds, in order.
    pub worlds: &'a [World],
    /// The planners, in order.
    pub planners: &'a [String],
    /// Every finished run (trajectories optional).
    pub runs: &'a [RunRecord],
    /// Each world's oracle length.
    pub oracles: &'a [Option<f64>],
    /// The oracle's clearance (m).
    pub clearance: f64,
    /// The t-tests' reference planner.
    pub reference: &'a str,
    /// Significance level.
    pub alpha: f64,
    /// Draws each plot the report shows (SVG text, inlined), or `None` to leave it
    /// out; [`draw_plot`] draws them from the runs.
    pub plot: &'a dyn Fn(PlotKind<'_>) -> Option<String>,
}

/// A plot the report wants.
#[derive(Clone, Copy, Debug)]
pub enum PlotKind<'a> {
    /// Paths of every planner in a world.
    Paths(&'a World),
    /// Box plots of a metric in a world.
    Metric(&'a World, Metric),
    /// A (world, planner) group's Pareto projections.
    Pareto(&'a World, &'a str),
}

/// Draws a plot from the runs themselves (what `reproduce --html` uses).
pub fn draw_plot(
    runs: &[RunRecord],
    oracles: &[(String, Option<f64>)],
    kind: PlotKind<'_>,
) -> Option<String> {
    match kind {
        PlotKind::Paths(w) => plots::paths_svg(w, runs, MetricSet::Paper, false).ok(),
        PlotKind::Metric(w, m) => {
            let oracle = oracles
                .iter()
                .find(|(n, _)| *n == w.name)
                .and_then(|(_, o)| *o);
            plots::metrics_svg(runs, &w.name, m, MetricSet::Paper, oracle).ok()
        }
        PlotKind::Pareto(w, p) => plots::pareto_svg(runs, &w.name, p, MetricSet::Paper).ok(),
    }
}

/// A row of figures (those drawn; a plot that could not be drawn is left out)
/// in a `div` of class `class`.
fn figures(class: &str, plots: impl Iterator<Item = (Option<String>, String)>) -> String {
    let mut out = format!("<div class=\"plots {class}\">\n");
    for (svg, caption) in plots {
        if let Some(svg) = svg {
            let _ = writeln!(
                out,
                "<figure>{svg}<figcaption>{}</figcaption></figure>",
                esc(&caption)
            );
        }
    }
    out.push_str("</div>\n");
    out
}

/// The per-world sections: the paths and Pareto plots first, then the tables,
/// then the box plots of each metric.
pub fn report(r: &Report<'_>) -> String {
    let mut out = String::new();
    let fronts: Vec<(MetricSet, Vec<pathlab_core::experiment::Front>)> = MetricSet::ALL
        .iter()
        .map(|s| (*s, pareto_fronts(r.runs, *s)))
        .collect();
    let tests: Vec<pathlab_core::experiment::TTests> = MetricSet::ALL
        .iter()
        .map(|s| ttests(r.runs, *s, r.reference, r.alpha))
        .collect();
    let comparisons: Vec<pathlab_core::comparison::StatsTable> = MetricSet::ALL
        .iter()
        // Without the bootstrap intervals: they would make the page of a large
        // experiment ten times slower (the stats route has them).
        .map(|s| pathlab_core::comparison::stats_with(r.runs, *s, r.reference, false))
        .collect();
    for (wi, world) in r.worlds.iter().enumerate() {
        let oracle = r.oracles.get(wi).copied().flatten();
        let _ = writeln!(
            out,
            "<section class=\"world\" id=\"world-{0}\">\n<h2>{0}</h2>\n<p>Oracle length \
             <b>{1} m</b> at {2} m clearance.</p>",
            esc(&world.name),
            num(oracle, 3),
            r.clearance
        );
        // What a reader looks at first: the paths over the world and each
        // planner's Pareto front, above the tables.
        out.push_str(&figures(
            "overview",
            std::iter::once((
                (r.plot)(PlotKind::Paths(world)),
                "paths: every run faint, each planner's best bold".to_string(),
            ))
            .chain(r.planners.iter().map(|p| {
                (
                    (r.plot)(PlotKind::Pareto(world, p)),
                    format!("{p}: Pareto front (paper metrics)"),
                )
            })),
        ));
        // Success rates and mean length ratio.
        out.push_str(
            "<table class=\"success\"><caption>Success</caption><thead><tr><th>planner</th>\
             <th>reached</th><th>other endings</th><th>mean length / oracle</th></tr></thead><tbody>\n",
        );
        for p in r.planners {
            let group: Vec<&RunRecord> = r
                .runs
                .iter()
                .filter(|x| x.world == world.name && &x.planner == p)
                .collect();
            let ok = group
                .iter()
                .filter(|x| x.outcome == Outcome::Reached)
                .count();
            let others: Vec<String> = Outcome::FAILURES
                .iter()
                .filter_map(|o| {
                    let n = group.iter().filter(|x| x.outcome == *o).count();
                    (n > 0).then(|| format!("{n} {}", o.name()))
                })
                .collect();
            let ratios: Vec<f64> = group
                .iter()
                .filter(|x| x.outcome == Outcome::Reached)
                .filter_map(|x| x.length_ratio)
                .collect();
            let mean =
                (!ratios.is_empty()).then(|| ratios.iter().sum::<f64>() / ratios.len() as f64);
            let _ = writeln!(
                out,
                "<tr><td><span class=\"swatch\" style=\"background:{}\"></span>{}</td>\
                 <td>{ok}/{}</td><td>{}</td><td>{}</td></tr>",
                plots::planner_colour_hex(p),
                esc(p),
                group.len(),
                if others.is_empty() {
                    "–".into()
                } else {
                    others.join(", ")
                },
                num(mean, 3)
            );
        }
        out.push_str("</tbody></table>\n");
        // Best solutions by the paper's rule, in both metric sets.
        for (set, fs) in &fronts {
            let safety = if *set == MetricSet::Paper {
                "safety"
            } else {
                "clearance"
            };
            let _ = writeln!(
                out,
                "<table class=\"best\" data-metrics=\"{0}\"><caption>Best solutions, {0} metrics \
                 (Pareto front, the paper's rule)</caption><thead><tr><th>planner</th><th>best run</th>\
                 <th>front</th><th>length (m)</th><th>smoothness (rad)</th><th>{safety} (m)</th>\
                 <th>length / oracle</th></tr></thead><tbody>",
                set.name()
            );
            for f in fs.iter().filter(|f| f.world == world.name) {
                let s = f.solution;
                let _ = writeln!(
                    out,
                    "<tr><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>",
                    esc(&f.planner),
                    f.best.map_or("–".into(), |b| b.to_string()),
                    f.front.iter().map(|i| i.to_string()).collect::<Vec<_>>().join(" "),
                    num(s.map(|s| s[0]), 3),
                    num(s.map(|s| s[1]), 3),
                    num(s.map(|s| s[2]), 3),
                    num(s.and_then(|s| oracle.map(|o| s[0] / o)), 3),
                );
            }
            out.push_str("</tbody></table>\n");
        }
        // t-tests.
        for t in &tests {
            let _ = writeln!(
                out,
                "<table class=\"ttests\" data-metrics=\"{0}\"><caption>t-tests, {0} metrics: {1} \
                 against each planner (t / p; * p &lt; {2})</caption><thead><tr><th>metric</th>\
                 <th>opponent</th><th>{1} mean (sd)</th><th>opponent mean (sd)</th><th>Student</th>\
                 <th>Welch</th><th>paired</th></tr></thead><tbody>",
                t.metrics.name(),
                esc(r.reference),
                r.alpha
            );
            for row in t.rows.iter().filter(|x| x.world == world.name) {
                let _ = writeln!(
                    out,
                    "<tr><td>{}</td><td>{}</td><td>{} ({})</td><td>{} ({})</td>{}{}{}</tr>",
                    row.metric,
                    esc(&row.opponent),
                    num(row.reference_mean, 3),
                    num(row.reference_sd, 3),
                    num(row.opponent_mean, 3),
                    num(row.opponent_sd, 3),
                    p_cell(&row.student, r.alpha),
                    p_cell(&row.welch, r.alpha),
                    p_cell(&row.paired, r.alpha),
                );
            }
            out.push_str("</tbody></table>\n");
            let _ = writeln!(
                out,
                "<p class=\"pairing\">{}.</p>",
                esc(pathlab_core::experiment::PAIRING)
            );
        }
        // Beyond the t-tests: effect sizes, Holm, verdicts (docs/statistics.md).
        for c in &comparisons {
            let _ = writeln!(
                out,
                "<table class=\"stats\" data-metrics=\"{0}\"><caption>beyond the t-tests, {0} \
                 metrics: {1} against each planner (Mann-Whitney, Holm over this world's table)\
                 </caption><thead><tr><th>metric</th><th>opponent</th><th>A12</th>\
                 <th>Hedges' g</th><th>Mann-Whitney p</th><th>p<sub>Holm</sub></th>\
                 <th>verdict</th></tr></thead><tbody>",
                c.metrics.name(),
                esc(r.reference)
            );
            for row in c.rows.iter().filter(|x| x.world == world.name) {
                let _ = writeln!(
                    out,
                    "<tr><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td>\
                     <td>{}</td></tr>",
                    row.metric,
                    esc(&row.opponent),
                    num(row.a12, 2),
                    num(row.hedges_g, 2),
                    num(row.mann_whitney.map(|m| m.p), 4),
                    num(row.p_holm.mann_whitney, 4),
                    esc(&row.verdict),
                );
            }
            out.push_str("</tbody></table>\n");
            let stable: Vec<_> = c
                .stability
                .iter()
                .filter(|x| x.world == world.name)
                .collect();
            if let Some(first) = stable.first() {
                let n: usize = first.verdicts.iter().map(|v| v.seeds.len()).sum();
                let _ = writeln!(
                    out,
                    "<table class=\"stability\" data-metrics=\"{0}\"><caption>verdicts across {n} \
                     seeds, {0} metrics: the verdict on all runs, and on each seed's runs alone\
                     </caption><thead><tr><th>metric</th><th>opponent</th><th>verdict on all runs\
                     </th><th>seeds where it holds</th><th>same direction</th><th>other verdicts</th></tr>\
                     </thead><tbody>",
                    c.metrics.name()
                );
                for row in stable {
                    let _ = writeln!(
                        out,
                        "<tr><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{:.0}%</td><td>{}</td></tr>",
                        row.metric,
                        esc(&row.opponent),
                        esc(&row.pooled),
                        row.pooled_count(),
                        100.0 * row.same_direction_fraction,
                        esc(&row.others())
                    );
                }
                out.push_str("</tbody></table>\n");
            }
        }
        if let Some(c) = comparisons.first() {
            out.push_str(
                "<table class=\"success-ci\"><caption>success rates (Wilson 95%; Fisher's exact p \
                 against the reference)</caption><thead><tr><th>planner</th><th>reached</th>\
                 <th>95%</th><th>Fisher p</th></tr></thead><tbody>\n",
            );
            for s in c.success.iter().filter(|x| x.world == world.name) {
                let _ = writeln!(
                    out,
                    "<tr><td>{}</td><td>{}/{}</td><td>{}</td><td>{}</td></tr>",
                    esc(&s.planner),
                    s.reached,
                    s.runs,
                    s.success_ci95
                        .map_or("-".into(), |[lo, hi]| format!("[{lo:.2}, {hi:.2}]")),
                    num(s.fisher_p, 3),
                );
            }
            out.push_str("</tbody></table>\n");
        }
        // The box plots, below the tables they summarise.
        out.push_str(&figures(
            "metric-plots",
            METRICS.iter().map(|m| {
                (
                    (r.plot)(PlotKind::Metric(world, *m)),
                    format!("{m} per planner"),
                )
            }),
        ));
        out.push_str("</section>\n");
    }
    for t in &tests {
        let _ = writeln!(
            out,
            "<section class=\"summary\"><h2>Summary, {} metrics</h2><ul>{}</ul></section>",
            t.metrics.name(),
            t.summary
                .text
                .iter()
                .map(|l| format!("<li>{}</li>", esc(l)))
                .collect::<String>()
        );
    }
    out
}

/// The whole report of an experiment: per-world sections with plots drawn from
/// the runs ([`draw_plot`]), the summary, and the run table. What the dashboard's
/// experiment page and `reproduce --html` both show.
pub fn experiment_report(
    worlds: &[World],
    planners: &[String],
    runs: &[RunRecord],
    oracles: &[Option<f64>],
    clearance: f64,
    reference: &str,
    alpha: f64,
) -> String {
    let named: Vec<(String, Option<f64>)> = worlds
        .iter()
        .zip(oracles)
        .map(|(w, o)| (w.name.clone(), *o))
        .collect();
    let plot = |k: PlotKind<'_>| draw_plot(runs, &named, k);
    let body = report(&Report {
        worlds,
        planners,
        runs,
        oracles,
        clearance,
        reference,
        alpha,
        plot: &plot,
    });
    format!("{body}{}", runs_table(runs))
}

/// The paper checked number by number (what `pathlab paper --html` writes and the
/// dashboard's `/paper` page shows): the nine published paths with their match
/// per value and margins, each drawn over its world as given and mirrored, then
/// the six published p-values beside every one of pathlab's, from `runs` runs per
/// (world, planner) with `seed`.
pub fn paper_report(report: &pathlab_core::paper::PaperReport, runs: u32, seed: u64) -> String {
    let mut out = String::from(
        "<section class=\"paper\"><h2>The nine published best paths (Tables 2-4)</h2>\n<p>Each \
         printed path recomputed with the paper's code's metrics on the worlds as its code read \
         them (the models' own poses; its safety divides where it should multiply, docs/metrics.md), \
         and its exact margin (clearance − footprint) on the built-in worlds as given and \
         mirrored across the diagonal (x and y swapped). A match is equality at the printed 2 \
         decimals.</p>\n<table class=\"paper-paths\"><thead><tr><th>table</th><th>world</th>\
         <th>planner</th><th>published length / smoothness / safety</th><th>recomputed</th>\
         <th>margin as given (m)</th><th>margin mirrored (m)</th></tr></thead><tbody>\n",
    );
    let margin = |m: f64| {
        let class = if m > 0.0 { "ok" } else { "bad" };
        format!("<td class=\"{class}\">{m:.3}</td>")
    };
    for p in &report.paths {
        let recomputed: Vec<String> = (0..3)
            .map(|i| {
                let (class, mark) = if p.matches[i] {
                    ("match", "=")
                } else {
                    ("mismatch", "≠")
                };
                format!(
                    "<span class=\"{class}\">{:.2} {mark}</span>",
                    p.recomputed[i]
                )
            })
            .collect();
        let _ = writeln!(
            out,
            "<tr><td>{}</td><td>{}</td><td>{}</td><td>{} / {} / {}</td><td>{}</td>{}{}</tr>",
            p.table,
            esc(p.world),
            esc(p.planner),
            p.published[0],
            p.published[1],
            p.published[2],
            recomputed.join(" / "),
            margin(p.margin_as_given),
            margin(p.margin_mirrored)
        );
    }
    let count = |f: &dyn Fn(&pathlab_core::paper::PathCheck) -> bool| {
        report.paths.iter().filter(|p| f(p)).count()
    };
    let _ = writeln!(
        out,
        "</tbody></table>\n<p class=\"paper-summary\">matches: length {}/9, smoothness {}/9, \
         safety {}/9; positive margin as printed {}/9, mirrored {}/9.</p>",
        count(&|p| p.matches[0]),
        count(&|p| p.matches[1]),
        count(&|p| p.matches[2]),
        count(&|p| p.margin_as_given > 0.0),
        count(&|p| p.margin_mirrored > 0.0)
    );
    out.push_str("<div class=\"plots paper-plots\">\n");
    for p in &report.paths {
        let world = pathlab_core::world::builtin(p.world).expect("a paper world");
        let title = format!("Table {} {} {}", p.table, p.world, p.planner);
        let svg = plots::path_in_both_frames_svg(
            &world,
            &p.path,
            p.planner,
            [
                &format!("{title}: as given, margin {:.2} m", p.margin_as_given),
                &format!("mirrored (x, y swapped), margin {:.2} m", p.margin_mirrored),
            ],
        )
        .unwrap_or_else(|e| format!("<p class=\"na\">{}</p>", esc(&e.to_string())));
        let _ = writeln!(
            out,
            "<figure data-table=\"{}\" data-planner=\"{}\">{svg}<figcaption>{}: published {} / \
             {} / {}</figcaption></figure>",
            p.table,
            esc(p.planner),
            esc(&title),
            p.published[0],
            p.published[1],
            p.published[2]
        );
    }
    out.push_str("</div>\n</section>\n");
    // The p-values: one column per published comparison, one row per test of ours.
    let _ = writeln!(
        out,
        "<section class=\"paper\"><h2>The paper's six t-test p-values</h2>\n<p>PSOFS against \
         each opponent, as printed (the paper names neither the metric nor the kind of test), \
         beside every p-value pathlab computes from {runs} runs per (world, planner) with seed \
         {seed}; the closest on a log scale is marked. {}.</p>\n<table class=\"paper-ttests\">\
         <thead><tr><th>test</th>",
        esc(pathlab_core::experiment::PAIRING)
    );
    for t in &report.ttests {
        let _ = write!(out, "<th>{} vs {}</th>", esc(t.world), esc(t.opponent));
    }
    out.push_str("</tr></thead><tbody>\n<tr class=\"published\"><th>published</th>");
    for t in &report.ttests {
        let _ = write!(out, "<td>{:.3e}</td>", t.published);
    }
    out.push_str("</tr>\n");
    let kinds = report
        .ttests
        .iter()
        .map(|t| t.ours.len())
        .max()
        .unwrap_or(0);
    for k in 0..kinds {
        let Some(what) = report.ttests.iter().find_map(|t| t.ours.get(k)) else {
            continue;
        };
        let _ = write!(
            out,
            "<tr><th>{} {}, {}</th>",
            esc(what.metrics.name()),
            esc(what.metric.name()),
            esc(what.kind)
        );
        for t in &report.ttests {
            match t.ours.get(k) {
                Some(o) => {
                    let cell = o.p.map_or_else(|| "–".to_string(), |p| format!("{p:.3e}"));
                    if t.closest == Some(k) {
                        let _ = write!(
                            out,
                            "<td class=\"closest\" title=\"closest to the published value\">\
                             {cell}</td>"
                        );
                    } else {
                        let _ = write!(out, "<td>{cell}</td>");
                    }
                }
                None => out.push_str("<td class=\"na\">–</td>"),
            }
        }
        out.push_str("</tr>\n");
    }
    out.push_str("</tbody></table>\n</section>\n");
    out
}

/// The BARN benchmark as HTML: the summary, the standing and difficulty plots,
/// one row per world.
///
/// `comparisons` (the CLI's `--compare`) join the standing plot. `failing` holds, for the failures table's rows, a failing run and its world
/// to plot (the CLI has the records; the service's report has none).
pub fn barn_report(
    report: &pathlab_core::barn::BarnReport,
    comparisons: &[pathlab_core::barn::compare::Comparison],
    failing: &[(&pathlab_core::world::World, &RunRecord)],
) -> String {
    let mut out = String::from(
        "<section class=\"barn\"><h2>Summary</h2>\n<table class=\"barn-summary\"><thead><tr>\
         <th>planner</th><th>runs</th><th>success</th><th>collision</th><th>timeout</th>\
         <th>other</th><th>mean time (s)</th><th>mean score</th><th>step p50 (ms)</th>\
         <th>step p99 (ms)</th><th>real-time (p99 within 50 ms)</th><th>success 95% (Wilson)</th>\
         <th>score 95% (bootstrap)</th></tr></thead><tbody>\n",
    );
    for s in &report.summary {
        let _ = writeln!(
            out,
            "<tr><td>{}</td><td>{}</td><td>{:.3}</td><td>{:.3}</td><td>{:.3}</td><td>{:.3}</td>\
             <td>{}</td><td>{:.4}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>",
            esc(&s.planner),
            s.runs,
            s.success,
            s.collision,
            s.timeout,
            s.other,
            num(s.mean_time_s, 2),
            s.mean_score,
            num(s.step_p50_ms, 3),
            num(s.step_p99_ms, 3),
            match s.real_time {
                Some(true) => "yes",
                Some(false) => "<strong>no</strong>",
                None => "-",
            },
            interval(s.success_ci95, 3),
            interval(s.score_ci95, 4)
        );
    }
    out.push_str("</tbody></table>\n<div class=\"plots\"><figure>");
    match plots::barn_standing_svg(report, comparisons) {
        Ok(svg) => out.push_str(&svg),
        Err(e) => {
            let _ = write!(out, "<p class=\"na\">{}</p>", esc(&e.to_string()));
        }
    }
    out.push_str(
        "<figcaption>every planner's success and mean score with their 95% intervals, \
         published entries in black</figcaption></figure><figure>",
    );
    match plots::barn_difficulty_svg(report) {
        Ok(svg) => out.push_str(&svg),
        Err(e) => {
            let _ = write!(out, "<p class=\"na\">{}</p>", esc(&e.to_string()));
        }
    }
    out.push_str(
        "<figcaption>success and mean score per world against its difficulty</figcaption>\
         </figure></div>\n<h2>Per world</h2>\n<table class=\"barn-worlds\"><thead><tr>\
         <th>world</th><th>planner</th><th>difficulty</th><th>t<sub>opt</sub> (s)</th>\
         <th>success</th><th>mean score</th></tr></thead><tbody>\n",
    );
    for r in &report.worlds {
        let _ = writeln!(
            out,
            "<tr><td>{}</td><td>{}</td><td>{:.3}</td><td>{:.2}</td><td>{:.2}</td><td>{:.3}</td></tr>",
            esc(&r.world),
            esc(&r.planner),
            r.difficulty,
            r.optimal_time_s,
            r.success,
            r.mean_score
        );
    }
    out.push_str("</tbody></table>\n");
    out.push_str(&barn_failures(report, failing));
    out.push_str("</section>\n");
    out
}

/// Why runs failed: per planner and ending, how many runs in how many worlds,
/// the first such run, and a plot of each given failing run.
fn barn_failures(
    report: &pathlab_core::barn::BarnReport,
    failing: &[(&pathlab_core::world::World, &RunRecord)],
) -> String {
    let mut out = String::from("<h2>Failures</h2>\n");
    if report.failures.is_empty() {
        out.push_str("<p>No run failed.</p>\n");
        return out;
    }
    out.push_str(
        "<table class=\"barn-failures\"><thead><tr><th>planner</th><th>ending</th>\
         <th>runs</th><th>worlds</th><th>first run</th></tr></thead><tbody>\n",
    );
    for f in &report.failures {
        let _ = writeln!(
            out,
            "<tr><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{} run {}</td></tr>",
            esc(&f.planner),
            f.outcome.name(),
            f.runs,
            f.worlds,
            esc(&f.first_world),
            f.first_run_index
        );
    }
    out.push_str("</tbody></table>\n");
    if !failing.is_empty() {
        out.push_str("<div class=\"plots failing\">");
        for (world, run) in failing {
            out.push_str("<figure>");
            match plots::run_svg(world, run) {
                Ok(svg) => out.push_str(&svg),
                Err(e) => {
                    let _ = write!(out, "<p class=\"na\">{}</p>", esc(&e.to_string()));
                }
            }
            let _ = write!(
                out,
                "<figcaption>{} in {}, run {}: {}</figcaption></figure>",
                esc(&run.planner),
                esc(&world.name),
                run.run_index,
                run.outcome.name()
            );
        }
        out.push_str("</div>\n");
    }
    out
}

/// The run table's header row.
const RUNS_HEAD: &str = "<table id=\"runs\" class=\"runs\"><thead><tr><th>world</th>\
    <th>planner</th><th>run</th><th>outcome</th><th>length</th><th>paper smoothness</th>\
    <th>paper safety</th><th>exact smoothness</th><th>clearance</th><th>margin</th>\
    <th>length / oracle</th><th>sim time (s)</th><th>wall (ms)</th></tr></thead><tbody>\n";

/// One row of the run table (the dashboard's script renders later pages'
/// rows the same way, from the runs API's JSON).
fn run_row(out: &mut String, r: &RunRecord) {
    let _ = writeln!(
        out,
        "<tr><td>{}</td><td>{}</td><td>{}</td><td class=\"outcome-{outcome}\">{outcome}</td><td>{}</td><td>{}</td>\
         <td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{:.2}</td><td>{:.1}</td></tr>",
        esc(&r.world),
        esc(&r.planner),
        r.run_index,
        num(r.paper.map(|m| m.length), 3),
        num(r.paper.map(|m| m.smoothness), 3),
        num(r.paper.and_then(|m| m.safety), 3),
        num(r.exact.map(|m| m.smoothness), 3),
        num(r.exact.map(|m| m.clearance), 3),
        num(r.exact.map(|m| m.margin), 3),
        num(r.length_ratio, 3),
        r.sim_time_s,
        r.wall_ms,
        outcome = r.outcome.name(),
    );
}

/// The table of every run, filtered in the page by its text (for a
/// self-contained file, where no server answers).
pub fn runs_table(runs: &[RunRecord]) -> String {
    let mut out = format!(
        "<section class=\"runs\"><h2>Runs</h2>\n<p><input type=\"search\" id=\"run-filter\" \
         placeholder=\"filter runs (world, planner, outcome...)\"> <span id=\"run-count\"></span></p>\n\
         {RUNS_HEAD}"
    );
    for r in runs {
        run_row(&mut out, r);
    }
    out.push_str("</tbody></table></section>\n");
    out
}

/// The dashboard's run table: its first page of runs, the rest read page by
/// page from the runs API by the page's script (on scroll or "more"), and
/// filters by world, planner and outcome that ask the server, so that a filter
/// covers every run however many there are. `total` is how many finished runs
/// the experiment has; `next` is the runs API's cursor after `first`.
pub fn runs_page_table(
    id: &str,
    worlds: &[String],
    planners: &[String],
    first: &[RunRecord],
    next: Option<&str>,
    total: u64,
) -> String {
    let options = |name: &str, label: &str, values: &mut dyn Iterator<Item = &str>| {
        let mut s =
            format!("<label>{label} <select name=\"{name}\"><option value=\"\">all</option>");
        for v in values {
            let _ = write!(s, "<option value=\"{0}\">{0}</option>", esc(v));
        }
        s.push_str("</select></label> ");
        s
    };
    let mut out = format!(
        "<section class=\"runs\"><h2>Runs</h2>\n<form id=\"run-query\" \
         data-runs=\"/v1/experiments/{}/runs\" data-total=\"{total}\">{}{}{}\
         <span id=\"run-count\"></span></form>\n{RUNS_HEAD}",
        esc(id),
        options("world", "world", &mut worlds.iter().map(String::as_str)),
        options(
            "planner",
            "planner",
            &mut planners.iter().map(String::as_str)
        ),
        options(
            "outcome",
            "outcome",
            &mut Outcome::ALL.iter().map(|o| o.name())
        ),
    );
    for r in first {
        run_row(&mut out, r);
    }
    let _ = writeln!(
        out,
        "</tbody></table>\n<p><button type=\"button\" id=\"runs-more\" data-next=\"{}\"{}>more runs\
         </button></p></section>",
        esc(next.unwrap_or("")),
        if next.is_some() { "" } else { " hidden" }
    );
    out
}

/// A figure the dashboard serves apart from its page (`src`), loaded when it
/// scrolls into view, at the size it was drawn (read from `svg`'s own width
/// and height, so that it stays to scale and the page does not move as it
/// loads).
pub fn lazy_figure(src: &str, svg: &str) -> String {
    let size = svg_size(svg)
        .map(|(w, h)| format!(" width=\"{w}\" height=\"{h}\""))
        .unwrap_or_default();
    format!(
        "<img loading=\"lazy\" decoding=\"async\" alt=\"\" src=\"{}\"{size}>",
        esc(src)
    )
}

/// The `width` and `height` of an SVG document's root element, in pixels.
fn svg_size(svg: &str) -> Option<(u32, u32)> {
    let start = svg.find("<svg")?;
    let tag = &svg[start..start + svg[start..].find('>')?];
    let attr = |name: &str| -> Option<u32> {
        let at = tag.find(&format!(" {name}=\""))? + name.len() + 3;
        let value = &tag[at..at + tag[at..].find('"')?];
        value.trim_end_matches("px").parse().ok()
    };
    Some((attr("width")?, attr("height")?))
}

/// The `--html` document: the dashboard's experiment report (tables, plots, run
/// table) as one self-contained file.
pub fn reproduce_document(
    experiment: &Experiment,
    runs: &[RunRecord],
    oracles: &[Option<f64>],
    reference: &str,
    alpha: f64,
) -> String {
    let names: Vec<&str> = experiment.worlds.iter().map(|w| w.name.as_str()).collect();
    let head = format!(
        "<h1>pathlab experiment</h1><p>{} runs per (world, planner), {}; worlds {}; \
         planners {}. Made by <code>pathlab reproduce</code>.</p>",
        experiment.runs,
        experiment.seeds_label(),
        esc(&names.join(", ")),
        esc(&experiment.planners.join(", "))
    );
    let report = experiment_report(
        &experiment.worlds,
        &experiment.planners,
        runs,
        oracles,
        experiment.params.planner.oracle_clearance,
        reference,
        alpha,
    );
    let body = format!("{head}{report}");
    page("pathlab experiment", &body, true)
}

/// The `pathlab paper --html` document: [`paper_report`] as one
/// self-contained file.
pub fn paper_document(report: &pathlab_core::paper::PaperReport, runs: u32, seed: u64) -> String {
    let body = format!(
        "<h1>The paper, checked number by number</h1><p>{}. Made by <code>pathlab paper --runs {runs} --seed {seed} --html</code>.</p>{}",
        esc(pathlab_core::paper::CITATION),
        paper_report(report, runs, seed)
    );
    page("pathlab: the paper checked", &body, true)
}

/// The `pathlab benchmark barn --html` document: the summary, the difficulty
/// plot, the per-world table and a plot of each `failing` run, as one
/// self-contained file.
pub fn barn_document(
    report: &pathlab_core::barn::BarnReport,
    comparisons: &[pathlab_core::barn::compare::Comparison],
    failing: &[(&World, &RunRecord)],
    worlds: usize,
    runs: u32,
    seed: u64,
    robot: pathlab_core::profile::RobotProfile,
) -> String {
    let body = format!(
        "<h1>BARN benchmark</h1><p>{worlds} worlds, {runs} runs per (world, planner), \
         seed {seed}, robot {}. Made by <code>pathlab benchmark barn</code>.</p>{}{}",
        robot.name(),
        barn_report(report, comparisons, failing),
        comparisons.iter().map(barn_comparison).collect::<String>()
    );
    page("pathlab: BARN", &body, true)
}

/// A `--compare` section: the overall figures side by side, the rank
/// correlations, the scatters, and the per-world table.
fn barn_comparison(c: &pathlab_core::barn::compare::Comparison) -> String {
    use pathlab_core::barn::compare::Figures;
    let cells = |f: &Figures| {
        format!(
            "<td>{}</td><td>{:.3}</td><td>{:.3}</td><td>{:.3}</td><td>{}</td><td>{:.3}</td>",
            f.runs,
            f.success,
            f.collision,
            f.timeout,
            num(f.mean_time_s, 1),
            f.mean_score
        )
    };
    let rho = |k: &pathlab_core::barn::compare::Correlation| {
        let r = k.rho.map_or("undefined".to_string(), |r| format!("{r:.3}"));
        let ci = k.ci95.map_or(String::new(), |(lo, hi)| {
            format!(" (95% bootstrap {lo:.3} to {hi:.3})")
        });
        format!("{r}{ci} over {} worlds", k.worlds)
    };
    let mut out = format!(
        "<section class=\"barn-compare\"><h2>pathlab {} beside {}</h2>\
         <p>Scores on the 2 t<sub>opt</sub> scale, recomputed from each run's time; \
         pathlab's stuck and no-path endings count as timeouts. Spearman of per-world \
         success: {}; of per-world mean time: {}. Disagree most: {}. {} over these worlds: \
         success {:.3} {} (Wilson), mean score {:.4} {} (bootstrap).</p>\
         <table class=\"barn-compare\"><thead><tr><th>world</th><th>side</th><th>runs</th>\
         <th>success</th><th>collision</th><th>timeout</th><th>mean time (s)</th>\
         <th>mean score</th></tr></thead><tbody>\n",
        esc(&c.planner),
        esc(&c.published),
        rho(&c.success_rank),
        rho(&c.time_rank),
        esc(&c.disagreements.join(", ")),
        esc(&c.published),
        c.overall.published.success,
        interval(c.published_success_ci95, 3),
        c.overall.published.mean_score,
        interval(c.published_score_ci95, 4)
    );
    for r in std::iter::once(&c.overall).chain(&c.worlds) {
        let _ = writeln!(
            out,
            "<tr><td rowspan=\"2\">{}</td><td>pathlab</td>{}</tr><tr><td>{}</td>{}</tr>",
            esc(&r.world),
            cells(&r.pathlab),
            esc(&c.published),
            cells(&r.published)
        );
    }
    out.push_str("</tbody></table><div class=\"plots\"><figure>");
    match plots::barn_comparison_svg(c) {
        Ok(svg) => out.push_str(&svg),
        Err(e) => {
            let _ = write!(out, "<p class=\"na\">{}</p>", esc(&e.to_string()));
        }
    }
    out.push_str(
        "<figcaption>one point per world, its area by the runs behind it; on the grey \
         line the two agree</figcaption></figure></div></section>\n",
    );
    out
}

/// The dashboard's bar of links, atop every page.
fn top() -> &'static str {
    "<header class=\"top\"><a class=\"brand\" href=\"/\">pathlab</a>\
     <a href=\"/#experiments\">experiments</a><a href=\"/#worlds\">worlds</a>\
     <a href=\"/#submit\">submit</a><a href=\"/paper\">the paper</a>\
     <a href=\"/v1/experiments\">API</a></header>"
}

fn progress(v: &ExperimentView, reload: bool) -> String {
    let p = v.progress;
    let failed = if p.failed > 0 {
        format!(" ({} failed)", p.failed)
    } else {
        String::new()
    };
    format!(
        "<span data-watch=\"{}\" data-final=\"{}\" data-reload=\"{reload}\">\
         <span class=\"status\">{}</span> <progress max=\"{}\" value=\"{}\"></progress> \
         <span class=\"count\">{}/{}{failed}</span></span>",
        esc(&v.id),
        v.is_final(),
        v.status.name(),
        p.planned,
        p.done + p.failed,
        p.done,
        p.planned
    )
}

/// A world as the dashboard's index lists it.
pub struct WorldCard<'a> {
    /// Id.
    pub id: &'a str,
    /// The world.
    pub world: &'a World,
    /// Whether it is built in.
    pub builtin: bool,
}

/// The dashboard's index: experiments (newest first), the submit form, worlds.
pub fn index_page(experiments: &[ExperimentView], worlds: &[WorldCard<'_>]) -> String {
    let mut body = String::from(top());
    body.push_str("<h1>Experiments</h1>\n<section id=\"experiments\">");
    if experiments.is_empty() {
        body.push_str(
            "<p>None yet: submit one below, or with <code>POST /v1/experiments</code>.</p>",
        );
    } else {
        body.push_str(
            "<table class=\"experiments\"><thead><tr><th>id</th><th>worlds</th><th>planners</th>\
             <th>runs</th><th>seed</th><th>progress</th><th>submitted</th><th></th></tr></thead><tbody>\n",
        );
        for v in experiments {
            let cancel = if v.is_final() {
                String::new()
            } else {
                format!("<button data-cancel=\"{}\">cancel</button>", esc(&v.id))
            };
            let _ = writeln!(
                body,
                "<tr><td><a href=\"/experiments/{0}\">{0}</a></td><td>{1}</td><td>{2}</td><td>{3}</td>\
                 <td>{4}</td><td>{5}</td><td>{6}</td><td>{cancel}</td></tr>",
                esc(&v.id),
                esc(&v.spec.worlds.join(", ")),
                esc(&v.spec.all_planners().join(", ")),
                v.spec.runs,
                v.spec.seed,
                progress(v, false),
                esc(&v.created_at),
            );
        }
        body.push_str("</tbody></table>");
    }
    body.push_str("</section>\n<h2 id=\"submit\">Submit an experiment</h2>\n");
    body.push_str("<form id=\"submit-form\" class=\"submit\"><fieldset><legend>Worlds</legend>");
    for (i, w) in worlds.iter().enumerate() {
        let _ = write!(
            body,
            "<label><input type=\"checkbox\" name=\"worlds\" value=\"{0}\"{1}> {0}</label>",
            esc(w.id),
            if i < 3 && w.builtin { " checked" } else { "" }
        );
    }
    body.push_str("</fieldset><fieldset><legend>Planners</legend>");
    for p in pathlab_core::planners::names() {
        let checked = matches!(p, "psofs" | "psoa" | "psod");
        let _ = write!(
            body,
            "<label><input type=\"checkbox\" name=\"planners\" value=\"{0}\"{1}> {0}</label>",
            esc(p),
            if checked { " checked" } else { "" }
        );
    }
    body.push_str(
        "</fieldset><label>Runs per world and planner <input type=\"number\" name=\"runs\" \
         value=\"20\" min=\"1\"></label><label>Seed <input type=\"number\" name=\"seed\" value=\"1\" \
         min=\"0\"></label><label>Token (if the server needs one) <input type=\"password\" \
         name=\"token\" autocomplete=\"off\"></label><button type=\"submit\">Submit</button>\
         <p id=\"submit-error\" class=\"error\"></p></form>\n",
    );
    body.push_str("<h2 id=\"worlds\">Worlds</h2><div class=\"worlds\">");
    for w in worlds {
        let _ = write!(
            body,
            "<figure><a href=\"/worlds/{0}\"><img src=\"/v1/worlds/{0}/map.svg\" alt=\"map of {0}\" \
             loading=\"lazy\"></a><figcaption>{0}{1}: {2} obstacles, {3} walls</figcaption></figure>",
            esc(w.id),
            if w.builtin { " (built in)" } else { "" },
            w.world.obstacles.len(),
            w.world.walls.len()
        );
    }
    body.push_str("</div>");
    page("pathlab", &body, false)
}

/// The dashboard's page of one world: its figures and its map.
pub fn world_page(id: &str, w: &World, map_svg: &str) -> String {
    let body = format!(
        "{}<h1>World {}</h1><p>bounds [{}, {}] – [{}, {}] m, start ({}, {}), goal ({}, {}), \
         {} obstacles, {} walls. <a href=\"/v1/worlds/{1}\">JSON</a> · \
         <a href=\"/v1/worlds/{1}/map.svg\">SVG</a></p><div class=\"plots\"><figure>{map_svg}</figure></div>",
        top(),
        esc(id),
        w.bounds.min[0],
        w.bounds.min[1],
        w.bounds.max[0],
        w.bounds.max[1],
        w.start[0],
        w.start[1],
        w.goal[0],
        w.goal[1],
        w.obstacles.len(),
        w.walls.len()
    );
    page(&format!("pathlab: {id}"), &body, false)
}

/// The dashboard's page of one experiment: its progress, downloads, and
/// `report` (from [`experiment_report`]).
pub fn experiment_page(view: &ExperimentView, report: &str) -> String {
    let id = &view.id;
    let head = {
        let cancel = if view.is_final() {
            String::new()
        } else {
            format!(" <button data-cancel=\"{}\">cancel</button>", esc(id))
        };
        format!(
            "{}<h1>Experiment {}</h1><p>{}{cancel}</p><p>{} runs per (world, planner), {}; \
             worlds {}; planners {}; submitted {}.</p><p class=\"downloads\">Download: \
             <a href=\"/v1/experiments/{1}/runs.csv\">runs (CSV)</a>\
             <a href=\"/v1/experiments/{1}/runs?limit=1000\">runs (JSON)</a>\
             <a href=\"/v1/experiments/{1}/pareto\">Pareto fronts (JSON)</a>\
             <a href=\"/v1/experiments/{1}/ttests\">t-tests (JSON)</a>\
             <a href=\"/v1/experiments/{1}\">experiment (JSON)</a></p>",
            top(),
            esc(id),
            progress(view, true),
            view.spec.runs,
            pathlab_core::experiment::seeds_label(
                view.spec.seed,
                view.spec.seeds.as_deref().unwrap_or_default()
            ),
            esc(&view.spec.worlds.join(", ")),
            esc(&view.spec.all_planners().join(", ")),
            esc(&view.created_at)
        )
    };
    let body = format!("{head}{report}");
    page(&format!("pathlab: experiment {id}"), &body, false)
}

/// The dashboard's `/paper` page: [`paper_report`] under the bar of links.
pub fn paper_page(report: &pathlab_core::paper::PaperReport, runs: u32, seed: u64) -> String {
    let body = paper_report(report, runs, seed);
    let body = format!(
        "{}<h1>The paper, checked number by number</h1><p>{}. <a href=\"/v1/paper?runs={runs}&amp;seed={seed}\">JSON</a></p>{body}",
        top(),
        esc(pathlab_core::paper::CITATION)
    );
    page("pathlab: the paper checked", &body, false)
}

/// The dashboard's `/paper` page while its report computes: it reloads
/// itself after `retry_after` seconds.
pub fn paper_computing_page(runs: u32, seed: u64, retry_after: u64) -> String {
    let body = format!(
        "{}<h1>The paper, checked number by number</h1><p>Computing {runs} runs per world and \
         planner with seed {seed}; this page reloads in {retry_after} s.</p>",
        top()
    );
    page("pathlab: the paper checked", &body, false).replacen(
        "<head>",
        &format!("<head><meta http-equiv=\"refresh\" content=\"{retry_after}\">"),
        1,
    )
}

/// BARN's report under its heading, as the dashboard's experiment page ends.
pub fn barn_section(report: &pathlab_core::barn::BarnReport) -> String {
    format!("<h1>BARN</h1>{}", barn_report(report, &[], &[]))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_lazy_figure_has_the_size_plotters_drew_it_at() {
        let world = pathlab_core::world::builtin("easy").unwrap();
        let svg = plots::map_svg(&world).unwrap();
        let (w, h) = svg_size(&svg).expect("plotters writes width and height");
        assert!(w > 100 && h > 100, "{w} x {h}");
        let tag = lazy_figure("/experiments/x/figures/0?at=1-0", &svg);
        assert!(
            tag.contains(&format!(" width=\"{w}\" height=\"{h}\"")),
            "{tag}"
        );
        assert!(tag.contains("loading=\"lazy\"") && tag.contains("at=1-0"));
        assert_eq!(svg_size("<svg viewBox=\"0 0 1 1\">"), None);
    }

    #[test]
    fn escapes_markup() {
        assert_eq!(
            esc("<a href='x'>&\"</a>"),
            "&lt;a href=&#39;x&#39;&gt;&amp;&quot;&lt;/a&gt;"
        );
    }
}
