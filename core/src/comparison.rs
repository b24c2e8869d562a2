//! An experiment compared the way the field compares randomised algorithms
//! (docs/statistics.md): for each world, metric and opponent of a reference planner, the
//! t-tests beside the rank tests, effect sizes, bootstrap intervals and Holm's
//! adjustment over the world's table; and per world and planner the success rate
//! with Wilson's interval and Fisher's test against the reference.
//!
//! Only runs that reached the goal are solutions (as in the t-test table). The
//! paired tests pair runs by run index. Bootstrap seeds derive from (world,
//! metric, opponent), so the table is the same bytes on every call.

use crate::analysis::{effect, fisher, holm, interval, mann_whitney, ttest, wilcoxon};
use crate::experiment::{
    mean_sd, metric_samples, solutions, worlds_and_planners, Metric, MetricSet, TestResult,
};
use crate::run::{Outcome, RunRecord};
use serde::Serialize;

/// A rank test's statistic and p-value.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
#[cfg_attr(feature = "schema", derive(utoipa::ToSchema))]
pub struct RankTest {
    /// U (Mann-Whitney) or W (Wilcoxon).
    pub statistic: f64,
    /// Two-sided p-value.
    pub p: f64,
}

/// Bootstrap intervals of each side's median.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
#[cfg_attr(feature = "schema", derive(utoipa::ToSchema))]
pub struct MedianIntervals {
    /// The reference's.
    pub reference: Option<[f64; 2]>,
    /// The opponent's.
    pub opponent: Option<[f64; 2]>,
}

/// Holm-adjusted p-values over the world's table.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
#[cfg_attr(feature = "schema", derive(utoipa::ToSchema))]
pub struct HolmP {
    /// Of Welch's test.
    pub welch: Option<f64>,
    /// Of Mann-Whitney's.
    pub mann_whitney: Option<f64>,
}

/// One (world, metric, opponent) comparison.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[cfg_attr(feature = "schema", derive(utoipa::ToSchema))]
pub struct StatsRow {
    /// World name.
    pub world: String,
    /// `length`, `smoothness`, and `safety` (paper set) or `clearance` (exact).
    pub metric: Metric,
    /// The other planner.
    pub opponent: String,
    /// Solutions of the reference and of the opponent.
    pub n: [usize; 2],
    /// Means (reference, opponent).
    pub mean: [Option<f64>; 2],
    /// Sample standard deviations.
    pub sd: [Option<f64>; 2],
    /// Medians.
    pub median: [Option<f64>; 2],
    /// Student's pooled t-test.
    pub student: TestResult,
    /// Welch's t-test.
    pub welch: TestResult,
    /// Paired t-test over the run indices both solved.
    pub paired: TestResult,
    /// Mann-Whitney U (U of the reference).
    pub mann_whitney: Option<RankTest>,
    /// Wilcoxon signed-rank over the pairs (null when no pair differs).
    pub wilcoxon: Option<RankTest>,
    /// Vargha-Delaney A12: P(reference > opponent) + ties / 2.
    pub a12: Option<f64>,
    /// Cliff's delta = 2 A12 − 1.
    pub cliffs_delta: Option<f64>,
    /// Hedges' g (reference − opponent).
    pub hedges_g: Option<f64>,
    /// Bootstrap 95% interval of mean(reference) − mean(opponent).
    pub mean_diff_ci95: Option<[f64; 2]>,
    /// Bootstrap 95% intervals of the medians.
    pub median_ci95: MedianIntervals,
    /// Holm over the world's table.
    pub p_holm: HolmP,
    /// In words: which is better, how large the effect (A12), whether Holm's
    /// Mann-Whitney p is below 0.05.
    pub verdict: String,
}

/// One (world, planner) success rate.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[cfg_attr(feature = "schema", derive(utoipa::ToSchema))]
pub struct SuccessRow {
    /// World name.
    pub world: String,
    /// Planner.
    pub planner: String,
    /// Runs that reached the goal.
    pub reached: u64,
    /// Runs stored.
    pub runs: u64,
    /// Wilson's 95% interval of the success rate.
    pub success_ci95: Option<[f64; 2]>,
    /// Fisher's exact p against the reference (null for the reference).
    pub fisher_p: Option<f64>,
}

/// How often one verdict held across the seeds.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[cfg_attr(feature = "schema", derive(utoipa::ToSchema))]
pub struct VerdictShare {
    /// The verdict, as in [`StatsRow::verdict`].
    pub verdict: String,
    /// The seeds whose runs alone give this verdict.
    pub seeds: Vec<u64>,
    /// Their fraction of all seeds.
    pub fraction: f64,
}

/// How stable one comparison's verdict is across seeds.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[cfg_attr(feature = "schema", derive(utoipa::ToSchema))]
pub struct StabilityRow {
    /// The world.
    pub world: String,
    /// The metric, by its name in its set.
    pub metric: Metric,
    /// The planner compared with the reference.
    pub opponent: String,
    /// The verdict on every seed's runs pooled (the row of `rows`).
    pub pooled: String,
    /// The fraction of seeds where the pooled verdict holds on that seed's runs.
    pub pooled_fraction: f64,
    /// The fraction of seeds whose verdict points the same way as the pooled one
    /// (better, worse, or no practical difference), whatever its effect size and
    /// significance: fewer runs per seed than pooled often miss p_holm < 0.05.
    pub same_direction_fraction: f64,
    /// Each verdict the seeds gave, most frequent first (ties: as first seen).
    pub verdicts: Vec<VerdictShare>,
}

impl StabilityRow {
    /// The seeds' count behind the pooled verdict, as "k/n".
    pub fn pooled_count(&self) -> String {
        let n: usize = self.verdicts.iter().map(|v| v.seeds.len()).sum();
        let k = self
            .verdicts
            .iter()
            .find(|v| v.verdict == self.pooled)
            .map_or(0, |v| v.seeds.len());
        format!("{k}/{n}")
    }

    /// The verdicts other than the pooled one, as "verdict: k/n (seeds a, b)".
    pub fn others(&self) -> String {
        let n: usize = self.verdicts.iter().map(|v| v.seeds.len()).sum();
        let list: Vec<String> = self
            .verdicts
            .iter()
            .filter(|v| v.verdict != self.pooled)
            .map(|v| {
                let seeds: Vec<String> = v.seeds.iter().map(u64::to_string).collect();
                format!(
                    "{}: {}/{n} (seeds {})",
                    v.verdict,
                    v.seeds.len(),
                    seeds.join(", ")
                )
            })
            .collect();
        if list.is_empty() {
            "-".into()
        } else {
            list.join("; ")
        }
    }
}

/// The comparison tables.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[cfg_attr(feature = "schema", derive(utoipa::ToSchema))]
pub struct StatsTable {
    /// The metric set.
    pub metrics: MetricSet,
    /// The reference planner.
    pub reference: String,
    /// One per (world, metric, opponent).
    pub rows: Vec<StatsRow>,
    /// One per (world, planner).
    pub success: Vec<SuccessRow>,
    /// With runs of several seeds, one per row of `rows`: the verdict of each
    /// seed's runs alone (its own Holm family), tallied. Empty with one seed.
    pub stability: Vec<StabilityRow>,
}

/// Tallies each seed's verdicts for the rows of `pooled`; empty unless `runs`
/// hold at least two seeds.
fn stability(
    runs: &[RunRecord],
    set: MetricSet,
    reference: &str,
    pooled: &[StatsRow],
) -> Vec<StabilityRow> {
    let mut seeds: Vec<u64> = Vec::new();
    for r in runs {
        if !seeds.contains(&r.seed) {
            seeds.push(r.seed);
        }
    }
    if seeds.len() < 2 {
        return Vec::new();
    }
    let per_seed: Vec<(u64, StatsTable)> = seeds
        .iter()
        .map(|&s| {
            let own: Vec<RunRecord> = runs.iter().filter(|r| r.seed == s).cloned().collect();
            (s, stats_with(&own, set, reference, false))
        })
        .collect();
    pooled
        .iter()
        .map(|row| {
            let mut verdicts: Vec<VerdictShare> = Vec::new();
            let mut same_direction = 0;
            for (seed, table) in &per_seed {
                let own = table.rows.iter().find(|r| {
                    r.world == row.world && r.metric == row.metric && r.opponent == row.opponent
                });
                if own.and_then(leaning) == leaning(row) {
                    same_direction += 1;
                }
                let verdict =
                    own.map_or_else(|| "no runs of this seed".to_string(), |r| r.verdict.clone());
                match verdicts.iter_mut().find(|v| v.verdict == verdict) {
                    Some(v) => v.seeds.push(*seed),
                    None => verdicts.push(VerdictShare {
                        verdict,
                        seeds: vec![*seed],
                        fraction: 0.0,
                    }),
                }
            }
            for v in &mut verdicts {
                v.fraction = v.seeds.len() as f64 / seeds.len() as f64;
            }
            // Stable sort: ties keep the order first seen.
            verdicts.sort_by_key(|v| std::cmp::Reverse(v.seeds.len()));
            StabilityRow {
                world: row.world.clone(),
                metric: row.metric,
                opponent: row.opponent.clone(),
                pooled: row.verdict.clone(),
                pooled_fraction: verdicts
                    .iter()
                    .find(|v| v.verdict == row.verdict)
                    .map_or(0.0, |v| v.fraction),
                same_direction_fraction: same_direction as f64 / seeds.len() as f64,
                verdicts,
            }
        })
        .collect()
}

/// A stable seed from the names (FNV-1a).
fn seed_of(parts: &[&str]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for p in parts {
        for b in p.bytes().chain([0]) {
            h ^= u64::from(b);
            h = h.wrapping_mul(0x0100_0000_01b3);
        }
    }
    h
}

fn median(x: &[f64]) -> Option<f64> {
    if x.is_empty() {
        return None;
    }
    let mut s = x.to_vec();
    s.sort_by(f64::total_cmp);
    let m = s.len() / 2;
    Some(if s.len() % 2 == 1 {
        s[m]
    } else {
        0.5 * (s[m - 1] + s[m])
    })
}

/// Vargha and Delaney's thresholds on |A12 − 0.5|.
fn magnitude(a12: f64) -> &'static str {
    let d = (a12 - 0.5).abs();
    if d < 0.06 {
        "negligible"
    } else if d < 0.14 {
        "small"
    } else if d < 0.21 {
        "medium"
    } else {
        "large"
    }
}

/// The tables for `runs`, `reference` against every other planner.
pub fn stats(runs: &[RunRecord], set: MetricSet, reference: &str) -> StatsTable {
    stats_with(runs, set, reference, true)
}

/// [`stats`] with or without the bootstrap intervals (left null), which are
/// most of its cost: the dashboard's report of a 10,008-run experiment took
/// 1.62 s with them and 0.16 s without (`cargo bench --bench dashboard`).
pub fn stats_with(
    runs: &[RunRecord],
    set: MetricSet,
    reference: &str,
    intervals: bool,
) -> StatsTable {
    let (worlds, planners) = worlds_and_planners(runs);
    let names = Metric::of(set);
    let mut rows = Vec::new();
    let mut success = Vec::new();
    for world in &worlds {
        let first = rows.len();
        let refs = solutions(runs, set, world, reference);
        for opponent in planners.iter().filter(|p| *p != reference) {
            let opps = solutions(runs, set, world, opponent);
            for (k, &metric) in names.iter().enumerate() {
                let (a, b, pa, pb) = metric_samples(&refs, &opps, k);
                let (ma, sa) = mean_sd(&a);
                let (mb, sb) = mean_sd(&b);
                let (meda, medb) = (median(&a), median(&b));
                let seed = seed_of(&[world, metric.name(), opponent]);
                let mw = mann_whitney::mann_whitney(&a, &b).ok();
                let a12 = effect::a12(&a, &b).ok();
                let pair = |r: Result<(f64, f64), _>| r.ok().map(|(lo, hi)| [lo, hi]);
                rows.push(StatsRow {
                    world: world.clone(),
                    metric,
                    opponent: opponent.clone(),
                    n: [a.len(), b.len()],
                    mean: [ma, mb],
                    sd: [sa, sb],
                    median: [meda, medb],
                    student: ttest::student(&a, &b).into(),
                    welch: ttest::welch(&a, &b).into(),
                    paired: ttest::paired(&pa, &pb).into(),
                    mann_whitney: mw.map(|r| RankTest {
                        statistic: r.u,
                        p: r.p,
                    }),
                    wilcoxon: wilcoxon::wilcoxon(&pa, &pb).ok().map(|r| RankTest {
                        statistic: r.w,
                        p: r.p,
                    }),
                    a12,
                    cliffs_delta: a12.map(|v| 2.0 * v - 1.0),
                    hedges_g: effect::hedges_g(&a, &b).ok(),
                    mean_diff_ci95: intervals
                        .then(|| pair(interval::mean_diff_ci95(&a, &b, seed)))
                        .flatten(),
                    median_ci95: MedianIntervals {
                        reference: intervals
                            .then(|| pair(interval::median_ci95(&a, seed ^ 1)))
                            .flatten(),
                        opponent: intervals
                            .then(|| pair(interval::median_ci95(&b, seed ^ 2)))
                            .flatten(),
                    },
                    p_holm: HolmP {
                        welch: None,
                        mann_whitney: None,
                    },
                    verdict: String::new(),
                });
            }
        }
        // Holm over this world's table, one family per test.
        let table = &mut rows[first..];
        let family = |pick: &dyn Fn(&StatsRow) -> Option<f64>| -> Vec<Option<f64>> {
            let present: Vec<f64> = table.iter().filter_map(pick).collect();
            let adjusted = holm::holm(&present);
            let mut it = adjusted.into_iter();
            table.iter().map(|r| pick(r).and(it.next())).collect()
        };
        let welch = family(&|r| r.welch.p);
        let mw = family(&|r| r.mann_whitney.map(|m| m.p));
        for (i, r) in table.iter_mut().enumerate() {
            r.p_holm = HolmP {
                welch: welch[i],
                mann_whitney: mw[i],
            };
            r.verdict = verdict(reference, r);
        }
        // Success rates.
        let reached = |planner: &str| -> (u64, u64) {
            let of: Vec<&RunRecord> = runs
                .iter()
                .filter(|r| r.world == *world && r.planner == planner)
                .collect();
            let ok = of.iter().filter(|r| r.outcome == Outcome::Reached).count();
            (ok as u64, of.len() as u64)
        };
        let (ref_ok, ref_n) = reached(reference);
        for planner in &planners {
            let (ok, n) = reached(planner);
            success.push(SuccessRow {
                world: world.clone(),
                planner: planner.clone(),
                reached: ok,
                runs: n,
                success_ci95: interval::wilson(ok, n).ok().map(|(lo, hi)| [lo, hi]),
                fisher_p: (planner != reference)
                    .then(|| fisher::fisher_exact([[ref_ok, ref_n - ref_ok], [ok, n - ok]])),
            });
        }
    }
    let stability = stability(runs, set, reference, &rows);
    StatsTable {
        metrics: set,
        reference: reference.to_string(),
        rows,
        success,
        stability,
    }
}

/// Which way a comparison points, whatever its significance.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Leaning {
    /// The reference does better.
    Better,
    /// The reference does worse.
    Worse,
    /// The effect is negligible (Vargha and Delaney).
    Negligible,
}

/// The row's [`Leaning`], or `None` when there is nothing to compare.
fn leaning(r: &StatsRow) -> Option<Leaning> {
    // As the verdict: both the effect size and the Holm family's p are needed.
    r.p_holm.mann_whitney?;
    let a12 = r.a12?;
    // Safety and clearance are maximised, length and smoothness minimised.
    let higher_is_better = r.metric.higher_is_better();
    Some(if magnitude(a12) == "negligible" {
        Leaning::Negligible
    } else if (a12 > 0.5) == higher_is_better {
        Leaning::Better
    } else {
        Leaning::Worse
    })
}

fn verdict(reference: &str, r: &StatsRow) -> String {
    let (Some(lean), Some(a12), Some(p)) = (leaning(r), r.a12, r.p_holm.mann_whitney) else {
        return "not enough solutions to compare".into();
    };
    let word = match (r.metric, a12 > 0.5) {
        (Metric::Length, false) => "shorter",
        (Metric::Length, true) => "longer",
        (Metric::Smoothness, false) => "smoother",
        (Metric::Smoothness, true) => "less smooth",
        (_, true) => "safer",
        (_, false) => "less safe",
    };
    let size = magnitude(a12);
    let significance = if p < 0.05 {
        "p_holm < 0.05"
    } else {
        "p_holm >= 0.05"
    };
    let who = match lean {
        Leaning::Negligible => {
            return format!(
                "no practical difference from {} ({significance})",
                r.opponent
            )
        }
        Leaning::Better => "better",
        Leaning::Worse => "worse",
    };
    format!(
        "{reference} {word} than {} ({who}), {size} effect, {significance}",
        r.opponent
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_table_agrees_with_its_parts_and_holm_spans_a_world() {
        let world = crate::world::builtin("easy").unwrap();
        let params = crate::run::Params::default();
        let mut runs = Vec::new();
        for planner in ["psofs", "astar", "psod"] {
            for i in 0..6 {
                runs.push(crate::run::execute(&world, planner, 2, i, &params, None).unwrap());
            }
        }
        let t = stats(&runs, MetricSet::Exact, "psofs");
        assert_eq!(t.rows.len(), 2 * 3);
        assert_eq!(t.rows[2].metric, Metric::Clearance);
        let row = &t.rows[0];
        let a: Vec<f64> = runs
            .iter()
            .filter(|r| r.planner == "psofs")
            .filter_map(|r| MetricSet::Exact.solution(r).map(|s| s[0]))
            .collect();
        let b: Vec<f64> = runs
            .iter()
            .filter(|r| r.planner == "astar")
            .filter_map(|r| MetricSet::Exact.solution(r).map(|s| s[0]))
            .collect();
        assert_eq!(row.n, [6, 6]);
        let mw = mann_whitney::mann_whitney(&a, &b).unwrap();
        assert_eq!(row.mann_whitney.unwrap().p, mw.p);
        assert_eq!(row.a12, Some(mw.u / 36.0));
        let raw: Vec<f64> = t.rows.iter().map(|r| r.mann_whitney.unwrap().p).collect();
        let adjusted = holm::holm(&raw);
        for (r, q) in t.rows.iter().zip(adjusted) {
            assert_eq!(r.p_holm.mann_whitney, Some(q));
            assert!(!r.verdict.is_empty());
        }
        assert_eq!(t.success.len(), 3);
        assert_eq!(t.success[0].fisher_p, None);
        assert_eq!(t.success[1].fisher_p, Some(1.0), "6/6 against 6/6");
        // The same bytes twice.
        assert_eq!(stats(&runs, MetricSet::Exact, "psofs"), t);
    }
}
