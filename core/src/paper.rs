//! The paper checked number by number: its published best paths (Tables 2-4)
//! and their solutions, and its six t-test p-values, typed from the paper's text;
//! and the pure checks `pathlab paper` prints ([`check_paths`],
//! [`compare_ttests`]). Coordinates as printed (rounded to 0.1 m), the last point
//! repeated where the paper repeats it.
//!
//! The paper metric set is recomputed on the worlds as the paper's code read
//! them (the models' own poses: [`code_world`], from `worlds/*-model.json`, the
//! SDF importer's `--poses model` output); margins are exact, on the built-in
//! worlds (the `<state>` poses, where the boxes really are), as printed and
//! mirrored across the diagonal (docs/metrics.md).

use crate::experiment::{ttests, Experiment, ExperimentError, Metric, MetricSet};
use crate::geometry::Point;
use crate::metrics::Scorer;
use crate::run::RunRecord;
use crate::world::World;
use serde::Serialize;

/// Most runs per (world, planner) [`report`] takes (the service's limit).
pub const MAX_REPORT_RUNS: u32 = 100;

/// The paper pathlab reproduces.
pub const CITATION: &str = "\"Path Planning for Mobile Robot Navigation in Unknown Indoor \
Environments Using Hybrid PSOFS Algorithm\" (IEEE Access, 2020)";

/// One published best path.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PublishedPath {
    /// The paper's table (2: Easy, 3: Medium, 4: Hard).
    pub table: u8,
    /// The world (`easy`, `medium`, `hard`).
    pub world: &'static str,
    /// The planner (`psofs`, `psoa`, `psod`).
    pub planner: &'static str,
    /// The path as printed.
    pub path: &'static [Point],
    /// The printed solution: length, smoothness, safety.
    pub solution: [f64; 3],
}

/// The nine published best paths, in the tables' order.
pub const PUBLISHED: [PublishedPath; 9] = [
    PublishedPath {
        table: 2,
        world: "easy",
        planner: "psofs",
        path: &[
            [-4.5, -4.5],
            [-1.2, -3.2],
            [2.2, 2.7],
            [3.7, 4.2],
            [3.6, 4.3],
            [4.3, 4.4],
            [4.5, 4.4],
            [4.5, 4.5],
        ],
        solution: [13.63, 0.01, 1.41],
    },
    PublishedPath {
        table: 2,
        world: "easy",
        planner: "psoa",
        path: &[
            [-4.5, -4.5],
            [-1.8, -3.3],
            [-0.0, 3.5],
            [3.3, 3.7],
            [3.8, 4.0],
            [4.0, 4.3],
            [4.3, 4.6],
            [4.4, 4.5],
            [4.5, 4.5],
        ],
        solution: [14.9, 0.05, 0.86],
    },
    PublishedPath {
        table: 2,
        world: "easy",
        planner: "psod",
        path: &[
            [-4.5, -4.5],
            [-1.2, -3.3],
            [1.6, 4.0],
            [2.3, 4.4],
            [2.6, 4.5],
            [4.5, 4.5],
            [4.5, 4.5],
        ],
        solution: [14.35, 6.19, 0.58],
    },
    PublishedPath {
        table: 3,
        world: "medium",
        planner: "psofs",
        path: &[
            [-4.5, -4.5],
            [1.2, -1.5],
            [2.1, 4.3],
            [2.8, 4.3],
            [2.9, 4.3],
            [4.0, 4.5],
            [4.4, 4.4],
            [4.5, 4.5],
        ],
        solution: [14.78, 0.11, 0.91],
    },
    PublishedPath {
        table: 3,
        world: "medium",
        planner: "psoa",
        path: &[
            [-4.5, -4.5],
            [-3.5, -0.5],
            [1.8, 3.0],
            [3.8, 4.2],
            [4.2, 4.2],
            [4.3, 4.2],
            [4.4, 4.3],
            [4.5, 4.5],
        ],
        solution: [13.67, 6.24, 1.52],
    },
    PublishedPath {
        table: 3,
        world: "medium",
        planner: "psod",
        path: &[
            [-4.5, -4.5],
            [0.2, -2.0],
            [3.2, 3.9],
            [3.3, 4.2],
            [3.7, 4.3],
            [4.2, 4.3],
            [4.4, 4.4],
            [4.5, 4.5],
        ],
        solution: [13.54, 0.08, 0.85],
    },
    PublishedPath {
        table: 4,
        world: "hard",
        planner: "psofs",
        path: &[[-4.5, -4.5], [-0.4, -2.7], [4.1, 0.2], [4.5, 4.5]],
        solution: [14.15, 0.53, 5.1],
    },
    PublishedPath {
        table: 4,
        world: "hard",
        planner: "psoa",
        path: &[
            [-4.5, -4.5],
            [-2.4, -4.2],
            [3.7, -0.5],
            [4.3, 0.5],
            [4.3, 1.9],
            [4.3, 2.2],
            [4.4, 3.7],
            [4.4, 4.2],
            [4.4, 4.4],
            [4.4, 4.5],
            [4.5, 4.5],
        ],
        solution: [14.53, 0.0, 0.2],
    },
    PublishedPath {
        table: 4,
        world: "hard",
        planner: "psod",
        path: &[
            [-4.5, -4.5],
            [1.8, -0.9],
            [4.2, 0.0],
            [4.2, 2.6],
            [4.2, 3.0],
            [4.3, 3.5],
            [4.4, 3.6],
            [4.4, 3.7],
            [4.4, 4.3],
            [4.5, 4.4],
            [4.5, 4.5],
        ],
        solution: [14.44, 0.27, 1.37],
    },
];

/// One of the paper's six t-test p-values (its section on statistical
/// analysis; it names neither the metric nor the kind of test).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PublishedP {
    /// The world.
    pub world: &'static str,
    /// PSOFS's opponent.
    pub opponent: &'static str,
    /// The printed p-value.
    pub p: f64,
}

/// PSOFS against PSOA and PSOD on Easy, Medium, Hard.
pub const PUBLISHED_P: [PublishedP; 6] = [
    PublishedP {
        world: "easy",
        opponent: "psoa",
        p: 0.966,
    },
    PublishedP {
        world: "medium",
        opponent: "psoa",
        p: 0.00108,
    },
    PublishedP {
        world: "hard",
        opponent: "psoa",
        p: 0.0109,
    },
    PublishedP {
        world: "easy",
        opponent: "psod",
        p: 1.5e-11,
    },
    PublishedP {
        world: "medium",
        opponent: "psod",
        p: 7.4e-11,
    },
    PublishedP {
        world: "hard",
        opponent: "psod",
        p: 0.703,
    },
];

/// A paper world as the paper's code read it (the models' own poses), by the
/// built-in world's name.
pub fn code_world(name: &str) -> Option<World> {
    let text = match name {
        "easy" => include_str!("../../worlds/easy-model.json"),
        "medium" => include_str!("../../worlds/medium-model.json"),
        "hard" => include_str!("../../worlds/hard-model.json"),
        _ => return None,
    };
    Some(serde_json::from_str(text).expect("the compiled-in model-pose worlds parse"))
}

/// One published path, checked.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[cfg_attr(feature = "schema", derive(utoipa::ToSchema))]
pub struct PathCheck {
    /// The paper's table.
    pub table: u8,
    /// The world.
    pub world: &'static str,
    /// The planner.
    pub planner: &'static str,
    /// The path as printed.
    #[cfg_attr(feature = "schema", schema(value_type = Vec<crate::schema::PointSchema>))]
    pub path: Vec<Point>,
    /// The printed length, smoothness, safety.
    pub published: [f64; 3],
    /// The same, recomputed with the paper's code's metrics on the world as its
    /// code read it.
    pub recomputed: [f64; 3],
    /// Whether each recomputed value rounds to the printed one (2 decimals).
    #[serde(rename = "match")]
    pub matches: [bool; 3],
    /// Exact margin (clearance − footprint, m) of the printed path in the world.
    pub margin_as_given: f64,
    /// The same with x and y swapped (mirrored across the diagonal).
    pub margin_mirrored: f64,
}

fn round2(v: f64) -> f64 {
    (v * 100.0).round() / 100.0
}

/// The nine published paths, recomputed and placed in both frames.
pub fn check_paths() -> Vec<PathCheck> {
    PUBLISHED
        .iter()
        .map(|p| {
            let code = code_world(p.world).expect("a paper world");
            let truth = crate::world::builtin(p.world).expect("a paper world");
            let m = Scorer::new(&code)
                .paper(p.path)
                .expect("published paths have points");
            let recomputed = [m.length, m.smoothness, m.safety.unwrap_or(f64::NAN)];
            let matches = [0, 1, 2].map(|i| round2(recomputed[i]) == p.solution[i]);
            let exact = Scorer::new(&truth);
            let mirrored: Vec<Point> = p.path.iter().map(|q| [q[1], q[0]]).collect();
            PathCheck {
                table: p.table,
                world: p.world,
                planner: p.planner,
                path: p.path.to_vec(),
                published: p.solution,
                recomputed,
                matches,
                margin_as_given: exact.exact(p.path).expect("points").margin,
                margin_mirrored: exact.exact(&mirrored).expect("points").margin,
            }
        })
        .collect()
}

/// One of pathlab's p-values for a published comparison.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[cfg_attr(feature = "schema", derive(utoipa::ToSchema))]
pub struct OwnP {
    /// `paper` or `exact`.
    pub metrics: MetricSet,
    /// `length`, `smoothness` or `safety` (the clearance in the exact set).
    pub metric: Metric,
    /// `student`, `welch` or `paired`.
    pub kind: &'static str,
    /// The p-value, if the test could be computed.
    pub p: Option<f64>,
}

/// A published p-value beside pathlab's for every metric and test kind.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[cfg_attr(feature = "schema", derive(utoipa::ToSchema))]
pub struct PCompare {
    /// The world.
    pub world: &'static str,
    /// PSOFS's opponent.
    pub opponent: &'static str,
    /// The printed p-value.
    pub published: f64,
    /// pathlab's p-values: 2 metric sets × 3 metrics × 3 kinds.
    pub ours: Vec<OwnP>,
    /// Index into `ours` of the one closest to the published value (on a log
    /// scale), if any was computed.
    pub closest: Option<usize>,
}

/// Sets the paper's six p-values beside pathlab's own, from the runs of PSOFS,
/// PSOA and PSOD on the paper's worlds.
pub fn compare_ttests(runs: &[RunRecord]) -> Vec<PCompare> {
    let tables =
        [MetricSet::Paper, MetricSet::Exact].map(|set| (set, ttests(runs, set, "psofs", 0.05)));
    PUBLISHED_P
        .iter()
        .map(|published| {
            let mut ours = Vec::new();
            for (set, table) in &tables {
                for row in table
                    .rows
                    .iter()
                    .filter(|r| r.world == published.world && r.opponent == published.opponent)
                {
                    for (kind, test) in [
                        ("student", &row.student),
                        ("welch", &row.welch),
                        ("paired", &row.paired),
                    ] {
                        ours.push(OwnP {
                            metrics: *set,
                            metric: row.metric,
                            kind,
                            p: test.p,
                        });
                    }
                }
            }
            let closest = ours
                .iter()
                .enumerate()
                .filter_map(|(i, o)| {
                    o.p.filter(|p| *p > 0.0)
                        .map(|p| (i, (p.ln() - published.p.ln()).abs()))
                })
                .min_by(|a, b| a.1.total_cmp(&b.1))
                .map(|(i, _)| i);
            PCompare {
                world: published.world,
                opponent: published.opponent,
                published: published.p,
                ours,
                closest,
            }
        })
        .collect()
}

/// The whole reproduction report.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[cfg_attr(feature = "schema", derive(utoipa::ToSchema))]
pub struct PaperReport {
    /// The nine published paths, checked.
    pub paths: Vec<PathCheck>,
    /// The six published p-values beside pathlab's.
    pub ttests: Vec<PCompare>,
}

/// The report: the nine published paths checked, and the paper's six p-values
/// beside pathlab's from `runs` runs of PSOFS, PSOA and PSOD per paper world
/// with `seed` (on `threads` threads; 0: one per core; the result does not
/// depend on it).
pub fn report(runs: u32, seed: u64, threads: usize) -> Result<PaperReport, ExperimentError> {
    let experiment = Experiment {
        worlds: ["easy", "medium", "hard"]
            .iter()
            .map(|w| crate::world::builtin(w).expect("built-in"))
            .collect(),
        planners: vec!["psofs".into(), "psoa".into(), "psod".into()],
        runs,
        seed,
        seeds: Vec::new(),
        params: crate::run::Params::default(),
    };
    experiment.validate()?;
    let records = experiment.run(threads, |_| {})?;
    Ok(PaperReport {
        paths: check_paths(),
        ttests: compare_ttests(&records),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_published_paths_check_as_spec_section_3_says() {
        let checks = check_paths();
        assert_eq!(checks.len(), 9);
        for c in &checks {
            let misprint = c.table == 4 && c.planner == "psod";
            assert!(
                c.matches[2],
                "safety of table {} {}: {c:?}",
                c.table, c.planner
            );
            assert_eq!(c.matches[0] && c.matches[1], !misprint, "{c:?}");
            // Every printed path passes through a box of the world it ran in.
            assert!((-0.75..-0.29).contains(&c.margin_as_given), "{c:?}");
            // Mirrored, all but two clear the boxes, and those two by 0.05 m.
            assert!(c.margin_mirrored > -0.05, "{c:?}");
        }
        let mirrored_clear = checks.iter().filter(|c| c.margin_mirrored > 0.0).count();
        assert_eq!(mirrored_clear, 7);
    }

    #[test]
    fn the_closest_p_value_is_the_nearest_on_a_log_scale() {
        let world = crate::world::builtin("easy").unwrap();
        let mut runs = Vec::new();
        for planner in ["psofs", "psoa", "psod"] {
            for i in 0..3 {
                let params = crate::run::Params::default();
                runs.push(crate::run::execute(&world, planner, 1, i, &params, None).unwrap());
            }
        }
        let compared = compare_ttests(&runs);
        assert_eq!(compared.len(), 6);
        let easy_psoa = &compared[0];
        assert_eq!(easy_psoa.ours.len(), 18, "2 sets x 3 metrics x 3 kinds");
        let best = easy_psoa.closest.expect("some test computed");
        let gap = |o: &OwnP| o.p.map(|p| (p.ln() - 0.966f64.ln()).abs());
        let best_gap = gap(&easy_psoa.ours[best]).unwrap();
        assert!(easy_psoa.ours.iter().filter_map(gap).all(|g| g >= best_gap));
        // Medium was not run: nothing to compare.
        assert!(compared[1].ours.is_empty() && compared[1].closest.is_none());
    }
}
