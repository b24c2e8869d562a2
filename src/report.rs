//! `pathlab reproduce`'s output: the paper's tables as text, or one JSON document.
//! An edge module: it prints, and shows a progress bar on stderr.

use indicatif::{ProgressBar, ProgressStyle};
use pathlab_core::experiment::{
    pareto_fronts, ttests, Experiment, ExperimentError, Front, MetricSet, TTests,
};
use pathlab_core::run::{Outcome, RunRecord};
use serde_json::json;
use std::fmt::Write as _;

/// How `pathlab reproduce` runs and prints.
#[derive(Clone, Debug)]
pub struct ReproduceOptions {
    /// Worker threads (0: rayon's default).
    pub threads: usize,
    /// The t-tests' reference planner.
    pub reference: String,
    /// The t-tests' significance level.
    pub alpha: f64,
    /// Print one JSON document instead of the text tables.
    pub json: bool,
    /// Zero every run's wall time, for byte-identical output.
    pub no_timing: bool,
}

/// Runs the experiment and prints its report to stdout; returns the runs and the
/// worlds' oracle lengths.
pub fn reproduce(
    experiment: &Experiment,
    options: &ReproduceOptions,
) -> Result<(Vec<RunRecord>, Vec<Option<f64>>), ExperimentError> {
    let ReproduceOptions {
        threads,
        ref reference,
        alpha,
        json: as_json,
        no_timing,
    } = *options;
    let total = experiment.slots().len() as u64;
    let bar = ProgressBar::new(total);
    bar.set_style(
        ProgressStyle::with_template(
            "{spinner} {elapsed_precise} [{bar:40}] {pos}/{len} runs {msg}",
        )
        .expect("a valid template")
        .progress_chars("=> "),
    );
    let started = std::time::Instant::now();
    let oracles = experiment.oracle_lengths();
    let oracle_s = started.elapsed().as_secs_f64();
    let mut runs = experiment.run_with_oracles(threads, Some(&oracles), |_| bar.inc(1))?;
    bar.finish_and_clear();
    let wall_s = started.elapsed().as_secs_f64();
    if no_timing {
        runs.iter_mut().for_each(|r| r.wall_ms = 0.0);
    }
    if as_json {
        println!(
            "{}",
            serde_json::to_string(&document(experiment, &runs, &oracles, reference, alpha))
                .expect("serialises")
        );
    } else {
        print!(
            "{}",
            text_report(experiment, &runs, &oracles, reference, alpha)
        );
        if !no_timing {
            println!(
                "{} runs in {:.2} s wall time ({:.2} s of it for the oracles)",
                runs.len(),
                wall_s,
                oracle_s
            );
        }
    }
    Ok((runs, oracles))
}

/// The `--json` document.
pub fn document(
    experiment: &Experiment,
    runs: &[RunRecord],
    oracles: &[Option<f64>],
    reference: &str,
    alpha: f64,
) -> serde_json::Value {
    let light: Vec<RunRecord> = runs
        .iter()
        .map(|r| RunRecord {
            trajectory: vec![],
            ..r.clone()
        })
        .collect();
    let oracle: serde_json::Map<String, serde_json::Value> = experiment
        .worlds
        .iter()
        .zip(oracles)
        .map(|(w, o)| (w.name.clone(), json!(o)))
        .collect();
    json!({
        "experiment": {
            "worlds": experiment.worlds.iter().map(|w| &w.name).collect::<Vec<_>>(),
            "planners": experiment.planners,
            "runs": experiment.runs,
            "seed": experiment.seed,
            "seeds": experiment.seed_list(),
            "params": experiment.params,
        },
        "oracle": oracle,
        "runs": light,
        "pareto": {
            "paper": pareto_fronts(runs, MetricSet::Paper),
            "exact": pareto_fronts(runs, MetricSet::Exact),
        },
        "ttests": {
            "paper": ttests(runs, MetricSet::Paper, reference, alpha),
            "exact": ttests(runs, MetricSet::Exact, reference, alpha),
        },
        "stats": {
            "paper": pathlab_core::comparison::stats(runs, MetricSet::Paper, reference),
            "exact": pathlab_core::comparison::stats(runs, MetricSet::Exact, reference),
        },
    })
}

fn fmt_path(p: &[[f64; 2]]) -> String {
    p.iter()
        .map(|q| format!("({:.2}, {:.2})", q[0], q[1]))
        .collect::<Vec<_>>()
        .join(" ")
}

fn opt(v: Option<f64>, digits: usize) -> String {
    v.map_or("-".into(), |x| format!("{x:.digits$}"))
}

fn p_cell(v: Option<f64>, alpha: f64) -> String {
    match v {
        Some(p) if p < alpha => format!("{p:.4}*"),
        Some(p) => format!("{p:.4}"),
        None => "-".into(),
    }
}

/// The text report: per world, the paper's table in both metric sets, the oracle,
/// success rates and the t-tests.
pub fn text_report(
    experiment: &Experiment,
    runs: &[RunRecord],
    oracles: &[Option<f64>],
    reference: &str,
    alpha: f64,
) -> String {
    let mut out = String::new();
    let fronts: Vec<(MetricSet, Vec<Front>)> = MetricSet::ALL
        .iter()
        .map(|s| (*s, pareto_fronts(runs, *s)))
        .collect();
    let tests: Vec<TTests> = MetricSet::ALL
        .iter()
        .map(|s| ttests(runs, *s, reference, alpha))
        .collect();
    let comparisons: Vec<pathlab_core::comparison::StatsTable> = MetricSet::ALL
        .iter()
        .map(|s| pathlab_core::comparison::stats_with(runs, *s, reference, false))
        .collect();
    for (wi, world) in experiment.worlds.iter().enumerate() {
        let oracle = oracles[wi];
        let _ = writeln!(
            out,
            "== {} == oracle length {} m at {} m clearance",
            world.name,
            opt(oracle, 3),
            experiment.params.planner.oracle_clearance
        );
        let mut rates = vec![];
        for p in &experiment.planners {
            let group: Vec<&RunRecord> = runs
                .iter()
                .filter(|r| r.world == world.name && &r.planner == p)
                .collect();
            let ok = group
                .iter()
                .filter(|r| r.outcome == Outcome::Reached)
                .count();
            let mut fails: Vec<String> = vec![];
            for o in Outcome::FAILURES {
                let n = group.iter().filter(|r| r.outcome == o).count();
                if n > 0 {
                    fails.push(format!("{n} {}", o.name()));
                }
            }
            let extra = if fails.is_empty() {
                String::new()
            } else {
                format!(" ({})", fails.join(", "))
            };
            rates.push(format!("{p} {ok}/{}{extra}", group.len()));
        }
        let _ = writeln!(out, "success: {}", rates.join(", "));
        for (set, fs) in &fronts {
            let safety = if *set == MetricSet::Paper {
                "safety"
            } else {
                "clearance"
            };
            let _ = writeln!(out, "\n{} metrics: algorithm | best run | [length, smoothness, {safety}] | length/oracle | best path", set.name());
            for f in fs.iter().filter(|f| f.world == world.name) {
                let (sol, ratio) = match f.solution {
                    Some(s) => (
                        format!("[{:.2}, {:.2}, {:.2}]", s[0], s[1], s[2]),
                        opt(oracle.map(|o| s[0] / o), 3),
                    ),
                    None => ("-".into(), "-".into()),
                };
                let _ = writeln!(
                    out,
                    "  {:<10} | {:>4} | {} | {} | {}",
                    f.planner,
                    f.best.map_or("-".into(), |b| b.to_string()),
                    sol,
                    ratio,
                    f.path.as_deref().map_or("-".into(), fmt_path)
                );
            }
        }
        for t in &tests {
            let _ = writeln!(
                out,
                "\nt-tests, {} metrics, {reference} vs: metric | opponent | {reference} mean (sd) | opponent mean (sd) | Student p | Welch p | paired p   (* p < {alpha})",
                t.metrics.name()
            );
            let _ = writeln!(out, "  ({})", pathlab_core::experiment::PAIRING);
            for r in t.rows.iter().filter(|r| r.world == world.name) {
                let _ = writeln!(
                    out,
                    "  {:<10} | {:<10} | {} ({}) | {} ({}) | {} | {} | {}",
                    r.metric,
                    r.opponent,
                    opt(r.reference_mean, 3),
                    opt(r.reference_sd, 3),
                    opt(r.opponent_mean, 3),
                    opt(r.opponent_sd, 3),
                    p_cell(r.student.p, alpha),
                    p_cell(r.welch.p, alpha),
                    p_cell(r.paired.p, alpha)
                );
            }
        }
        for c in &comparisons {
            let _ = writeln!(
                out,
                "\nbeyond the t-tests, {} metrics, {reference} vs: metric | opponent | A12 | Hedges' g | Mann-Whitney p | p_holm | verdict",
                c.metrics.name()
            );
            for r in c.rows.iter().filter(|r| r.world == world.name) {
                let _ = writeln!(
                    out,
                    "  {:<10} | {:<10} | {} | {} | {} | {} | {}",
                    r.metric,
                    r.opponent,
                    opt(r.a12, 2),
                    opt(r.hedges_g, 2),
                    opt(r.mann_whitney.map(|m| m.p), 4),
                    opt(r.p_holm.mann_whitney, 4),
                    r.verdict
                );
            }
            let stable: Vec<_> = c
                .stability
                .iter()
                .filter(|r| r.world == world.name)
                .collect();
            if !stable.is_empty() {
                let _ = writeln!(
                    out,
                    "\nverdicts across {} seeds, {} metrics: metric | opponent | verdict on all runs | seeds where it holds | same direction | other verdicts",
                    experiment.seed_list().len(),
                    c.metrics.name()
                );
                for r in stable {
                    let _ = writeln!(
                        out,
                        "  {:<10} | {:<10} | {} | {} | {:.0}% | {}",
                        r.metric,
                        r.opponent,
                        r.pooled,
                        r.pooled_count(),
                        100.0 * r.same_direction_fraction,
                        r.others()
                    );
                }
            }
        }
        if let Some(c) = comparisons.first() {
            let rates: Vec<String> = c
                .success
                .iter()
                .filter(|s| s.world == world.name)
                .map(|s| {
                    let ci = s
                        .success_ci95
                        .map_or("-".into(), |[lo, hi]| format!("[{lo:.2}, {hi:.2}]"));
                    match s.fisher_p {
                        Some(p) => format!("{} {ci} (Fisher p {p:.3})", s.planner),
                        None => format!("{} {ci}", s.planner),
                    }
                })
                .collect();
            let _ = writeln!(out, "\nsuccess rate, Wilson 95%: {}", rates.join(", "));
        }
        out.push('\n');
    }
    for t in &tests {
        let _ = writeln!(out, "summary, {} metrics:", t.metrics.name());
        for line in &t.summary.text {
            let _ = writeln!(out, "  {line}");
        }
    }
    out
}

/// The paper report as text tables.
pub fn paper_text(report: &pathlab_core::paper::PaperReport) -> String {
    let mut out = String::new();
    let mark = |ok: bool| if ok { "=" } else { "≠" };
    let _ = writeln!(
        out,
        "The nine published best paths (Tables 2-4), recomputed with the paper's code's \
         metrics on the worlds as it read them (model poses); margins exact, on the \
         built-in worlds, as printed and mirrored (x and y swapped):\n"
    );
    let _ = writeln!(
        out,
        "{:<6} {:<7} {:<6} {:<22} {:<34} {:>9} {:>9}",
        "table",
        "world",
        "planner",
        "published",
        "recomputed (= matches at 2 dp)",
        "margin",
        "mirrored"
    );
    for p in &report.paths {
        let recomputed: Vec<String> = (0..3)
            .map(|i| format!("{:.2}{}", p.recomputed[i], mark(p.matches[i])))
            .collect();
        let _ = writeln!(
            out,
            "{:<6} {:<7} {:<7} {:<22} {:<34} {:>8.3}m {:>8.3}m",
            p.table,
            p.world,
            p.planner,
            format!(
                "{} / {} / {}",
                p.published[0], p.published[1], p.published[2]
            ),
            recomputed.join(" / "),
            p.margin_as_given,
            p.margin_mirrored
        );
    }
    let matched: Vec<usize> = (0..3)
        .map(|i| report.paths.iter().filter(|p| p.matches[i]).count())
        .collect();
    let _ = writeln!(
        out,
        "\nmatches: length {}/9, smoothness {}/9, safety {}/9; positive margin as printed {}/9, mirrored {}/9\n",
        matched[0],
        matched[1],
        matched[2],
        report.paths.iter().filter(|p| p.margin_as_given > 0.0).count(),
        report.paths.iter().filter(|p| p.margin_mirrored > 0.0).count()
    );
    let _ = writeln!(
        out,
        "The paper's six t-test p-values (PSOFS against each opponent; it names no metric \
         or test kind) beside pathlab's closest (log scale) of 2 metric sets x 3 metrics x 3 kinds:\n"
    );
    let _ = writeln!(
        out,
        "{:<7} {:<9} {:>10} {:>12}  closest of pathlab's",
        "world", "opponent", "published", "pathlab"
    );
    for t in &report.ttests {
        let (p, what) = match t.closest.map(|i| &t.ours[i]) {
            Some(o) => (
                format!("{:.3e}", o.p.unwrap_or(f64::NAN)),
                format!("{} {}, {}", o.metrics.name(), o.metric, o.kind),
            ),
            None => ("-".into(), "no test could be computed".into()),
        };
        let _ = writeln!(
            out,
            "{:<7} {:<9} {:>10} {:>12}  {}",
            t.world,
            t.opponent,
            format!("{:.3e}", t.published),
            p,
            what
        );
    }
    out
}

/// The BARN benchmark as text: the per-planner summary, then one row per world.
pub fn barn_text(report: &pathlab_core::barn::BarnReport, runs: u32, seed: u64) -> String {
    let mut out = String::new();
    let worlds = report.summary.first().map_or(0, |s| s.worlds);
    let _ = writeln!(
        out,
        "BARN: {worlds} worlds, {runs} runs per (world, planner), seed {seed}; success = within \
         {} m of the goal without a collision within {} s; score = success x t_opt / \
         clip(t, 2 t_opt, 8 t_opt)\n",
        pathlab_core::barn::SUCCESS_RADIUS,
        pathlab_core::barn::TIME_LIMIT
    );
    let _ = writeln!(
        out,
        "{:<12} {:>5} {:>8} {:>9} {:>8} {:>6} {:>12} {:>10} {:>11} {:>11} {:>9}",
        "planner",
        "runs",
        "success",
        "collision",
        "timeout",
        "other",
        "mean time s",
        "mean score",
        "step p50 ms",
        "step p99 ms",
        "real-time"
    );
    let ms = |v: Option<f64>| v.map_or("-".into(), |t| format!("{t:.3}"));
    for s in &report.summary {
        let _ = writeln!(
            out,
            "{:<12} {:>5} {:>8.3} {:>9.3} {:>8.3} {:>6.3} {:>12} {:>10.4} {:>11} {:>11} {:>9}",
            s.planner,
            s.runs,
            s.success,
            s.collision,
            s.timeout,
            s.other,
            s.mean_time_s.map_or("-".into(), |t| format!("{t:.2}")),
            s.mean_score,
            ms(s.step_p50_ms),
            ms(s.step_p99_ms),
            match s.real_time {
                Some(true) => "yes",
                Some(false) => "NO",
                None => "-",
            }
        );
    }
    let _ = writeln!(
        out,
        "95% intervals: success by Wilson, mean score by a percentile bootstrap (seed {})",
        pathlab_core::barn::SCORE_CI_SEED
    );
    for s in &report.summary {
        let _ = writeln!(
            out,
            "  {:<12} success {:.3} {}  score {:.4} {}",
            s.planner,
            s.success,
            interval(s.success_ci95, 3),
            s.mean_score,
            interval(s.score_ci95, 4)
        );
    }
    if report.summary.iter().any(|s| s.real_time.is_some()) {
        let _ = writeln!(
            out,
            "step: the robot's compute per control step (its scans read, its decision or \
             velocity), over every step of every run; real-time = p99 within the 20 Hz budget \
             of {} ms on one core",
            pathlab_core::barn::STEP_BUDGET_MS
        );
    }
    if !report.failures.is_empty() {
        let _ = writeln!(out, "\nfailures: planner, ending, runs, worlds, first run");
        for f in &report.failures {
            let _ = writeln!(
                out,
                "  {:<12} {:<10} {:>5} {:>6}  {} run {}",
                f.planner,
                f.outcome.name(),
                f.runs,
                f.worlds,
                f.first_world,
                f.first_run_index
            );
        }
    }
    let planners: Vec<&str> = report.summary.iter().map(|s| s.planner.as_str()).collect();
    let _ = writeln!(
        out,
        "\nper world (difficulty = reference length / straight line): world | difficulty | \
         t_opt s | {}",
        planners
            .iter()
            .map(|p| format!("{p} success / score (/ step p99 ms)"))
            .collect::<Vec<_>>()
            .join(" | ")
    );
    let mut names: Vec<&str> = Vec::new();
    for row in &report.worlds {
        if !names.contains(&row.world.as_str()) {
            names.push(&row.world);
        }
    }
    for name in names {
        let cells: Vec<&pathlab_core::barn::BarnWorldRow> =
            report.worlds.iter().filter(|r| r.world == name).collect();
        let Some(first) = cells.first() else { continue };
        let per: Vec<String> = cells
            .iter()
            .map(|r| {
                let p99 = r
                    .step_p99_ms
                    .map_or(String::new(), |t| format!(" / {t:.1}"));
                format!("{:.2} / {:.3}{p99}", r.success, r.mean_score)
            })
            .collect();
        let _ = writeln!(
            out,
            "  {:<10} | {:.3} | {:.2} | {}",
            name,
            first.difficulty,
            first.optimal_time_s,
            per.join(" | ")
        );
    }
    out
}

/// A 95% interval as `[lo, hi]` to `digits` places, `-` when there is none.
pub(crate) fn interval(v: Option<[f64; 2]>, digits: usize) -> String {
    v.map_or("-".into(), |[lo, hi]| {
        format!("[{lo:.digits$}, {hi:.digits$}]")
    })
}

/// A `--compare`: pathlab's planner beside a published per-run file, overall
/// and per world, with the rank correlations and the worlds that disagree most.
pub fn barn_comparison_text(c: &pathlab_core::barn::compare::Comparison) -> String {
    use pathlab_core::barn::compare::{Correlation, Figures};
    let mut out = String::new();
    let time = |t: Option<f64>| t.map_or("-".to_string(), |t| format!("{t:.1}"));
    let side = |f: &Figures| {
        format!(
            "{:>4} {:>5.3} {:>5.3} {:>5.3} {:>6} {:>6.3}",
            f.runs,
            f.success,
            f.collision,
            f.timeout,
            time(f.mean_time_s),
            f.mean_score
        )
    };
    let _ = writeln!(
        out,
        "\npathlab {} beside {} (scores on the 2 t_opt scale, recomputed from each run's time; \
         pathlab's stuck / no path count as timeouts)",
        c.planner, c.published
    );
    let head = "runs succ  coll  tout  time s  score";
    let _ = writeln!(
        out,
        "{:<10} | pathlab: {head} | {}: {head}",
        "world", c.published
    );
    for r in c.worlds.iter().chain(std::iter::once(&c.overall)) {
        let _ = writeln!(
            out,
            "{:<10} | pathlab: {} | {}: {}",
            r.world,
            side(&r.pathlab),
            c.published,
            side(&r.published)
        );
    }
    let corr = |what: &str, k: &Correlation| {
        let rho = k.rho.map_or("undefined".to_string(), |r| format!("{r:.3}"));
        let ci = k.ci95.map_or(String::new(), |(lo, hi)| {
            format!(" (95% bootstrap over worlds {lo:.3} to {hi:.3})")
        });
        format!(
            "Spearman of per-world {what}: {rho}{ci}, {} worlds",
            k.worlds
        )
    };
    let _ = writeln!(out, "{}", corr("success", &c.success_rank));
    let _ = writeln!(out, "{}", corr("mean time of successes", &c.time_rank));
    let _ = writeln!(
        out,
        "{} over these worlds: success {:.3} {} (Wilson)  score {:.4} {} (bootstrap, seed {})",
        c.published,
        c.overall.published.success,
        interval(c.published_success_ci95, 3),
        c.overall.published.mean_score,
        interval(c.published_score_ci95, 4),
        pathlab_core::barn::SCORE_CI_SEED
    );
    let _ = writeln!(out, "disagree most: {}", c.disagreements.join(", "));
    if !c.unmatched_worlds.is_empty() {
        let _ = writeln!(
            out,
            "worlds in {} that were not run: {}",
            c.published,
            c.unmatched_worlds
                .iter()
                .map(|w| w.to_string())
                .collect::<Vec<_>>()
                .join(", ")
        );
    }
    out
}
