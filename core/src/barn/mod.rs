//! The BARN benchmark's rules (docs/barn.md): its reference paths, stored as NumPy
//! `.npy` arrays of lattice cells, and the score of a run.
//!
//! A reference path file holds an int64 array of shape (N, 2), little-endian, C
//! order, format version 1; cell (x, y) lies at (0.15 x − 0.075 − 4.5,
//! 0.15 y + 0.075 + 5) m. The reference path is start, cells, goal as one polyline;
//! t_opt is its length at 2 m/s (BARN's Jackal), and a run scores
//! `success × t_opt / clip(t, 2 t_opt, 8 t_opt)`. [`benchmark`] runs planners
//! over BARN worlds by those rules and tallies what the BARN Challenge reports.
//! Pure: bytes and worlds in, numbers out (the CLI reads the directory).

pub mod compare;

use crate::experiment::{Experiment, ExperimentError};
use crate::geometry::{dist, polyline_length, Point};
use crate::run::{Outcome, Params, RunRecord, StepTimes};
use crate::world::World;
use serde::Serialize;

/// Why a `.npy` file cannot be read as a path.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum NpyError {
    /// The file is shorter than its header or data say.
    #[error("the file ends at byte {0}, before its {1} does")]
    Truncated(usize, &'static str),
    /// The first six bytes are not `\x93NUMPY`.
    #[error("bytes 0-5 are not the NumPy magic \\x93NUMPY")]
    Magic,
    /// A format version other than 1.0.
    #[error("byte 6: format version {0}.{1}; only 1.0 is read")]
    Version(u8, u8),
    /// The header dictionary is not what a path file has.
    #[error("header (bytes 10-{end}): {problem}")]
    Header {
        /// The header's last byte offset.
        end: usize,
        /// What is wrong with it.
        problem: String,
    },
    /// The data size does not match the shape.
    #[error(
        "byte {offset}: {found} data bytes for shape ({rows}, 2) of int64 ({expected} expected)"
    )]
    Size {
        /// Where the data start.
        offset: usize,
        /// Rows in the shape.
        rows: usize,
        /// Data bytes present.
        found: usize,
        /// Data bytes the shape needs.
        expected: usize,
    },
}

/// Reads an (N, 2) little-endian int64 C-order `.npy` array (format 1.0).
///
/// ```
/// let mut file = b"\x93NUMPY\x01\x00".to_vec();
/// let header = "{'descr': '<i8', 'fortran_order': False, 'shape': (1, 2), }";
/// let pad = 64 - (10 + header.len() + 1) % 64;
/// let header = format!("{header}{}\n", " ".repeat(pad % 64));
/// file.extend((header.len() as u16).to_le_bytes());
/// file.extend(header.as_bytes());
/// file.extend(7i64.to_le_bytes());
/// file.extend((-3i64).to_le_bytes());
/// assert_eq!(pathlab_core::barn::read_npy_pairs(&file).unwrap(), vec![[7, -3]]);
/// ```
pub fn read_npy_pairs(bytes: &[u8]) -> Result<Vec<[i64; 2]>, NpyError> {
    if bytes.len() < 10 {
        return Err(NpyError::Truncated(bytes.len(), "preamble (10 bytes)"));
    }
    if &bytes[..6] != b"\x93NUMPY" {
        return Err(NpyError::Magic);
    }
    if (bytes[6], bytes[7]) != (1, 0) {
        return Err(NpyError::Version(bytes[6], bytes[7]));
    }
    let header_len = usize::from(u16::from_le_bytes([bytes[8], bytes[9]]));
    let data_at = 10 + header_len;
    if bytes.len() < data_at {
        return Err(NpyError::Truncated(bytes.len(), "header"));
    }
    let bad = |problem: String| NpyError::Header {
        end: data_at.saturating_sub(1),
        problem,
    };
    let header = std::str::from_utf8(&bytes[10..data_at])
        .map_err(|e| bad(format!("not ASCII text: {e}")))?;
    let field = |key: &str| -> Result<&str, NpyError> {
        let at = header
            .find(&format!("'{key}':"))
            .ok_or_else(|| bad(format!("no '{key}' key in {header:?}")))?;
        Ok(header[at + key.len() + 3..].trim_start())
    };
    let descr = field("descr")?;
    if !descr.starts_with("'<i8'") {
        return Err(bad(format!(
            "descr {:?} is not '<i8' (little-endian int64)",
            descr.split(',').next().unwrap_or("")
        )));
    }
    if !field("fortran_order")?.starts_with("False") {
        return Err(bad("fortran_order is not False".into()));
    }
    let shape = field("shape")?;
    let shape = shape
        .strip_prefix('(')
        .and_then(|s| s.split(')').next())
        .ok_or_else(|| bad(format!("shape {shape:?} is not a tuple")))?;
    let dims: Vec<&str> = shape
        .split(',')
        .map(str::trim)
        .filter(|s| !s.is_empty())
        .collect();
    let rows = match dims.as_slice() {
        [rows, "2"] => rows
            .parse::<usize>()
            .map_err(|e| bad(format!("shape ({shape}): {e}")))?,
        _ => return Err(bad(format!("shape ({shape}) is not (N, 2)"))),
    };
    let data = &bytes[data_at..];
    let expected = rows
        .checked_mul(16)
        .ok_or_else(|| bad(format!("shape ({shape}) is too large")))?;
    if data.len() != expected {
        return Err(NpyError::Size {
            offset: data_at,
            rows,
            found: data.len(),
            expected,
        });
    }
    Ok(data
        .chunks_exact(16)
        .map(|c| {
            let x = i64::from_le_bytes(c[..8].try_into().expect("8 bytes"));
            let y = i64::from_le_bytes(c[8..].try_into().expect("8 bytes"));
            [x, y]
        })
        .collect())
}

/// BARN's lattice spacing (m).
pub const CELL: f64 = 0.15;

/// A lattice cell's centre in metres (docs/barn.md).
pub fn cell_to_metres(cell: [i64; 2]) -> Point {
    [
        cell[0] as f64 * CELL - 0.075 - 30.0 * CELL,
        cell[1] as f64 * CELL + 0.075 + 5.0,
    ]
}

/// The reference path: start, the cells' centres, goal.
pub fn reference_path(cells: &[[i64; 2]], start: Point, goal: Point) -> Vec<Point> {
    std::iter::once(start)
        .chain(cells.iter().map(|&c| cell_to_metres(c)))
        .chain(std::iter::once(goal))
        .collect()
}

/// BARN's speed for t_opt (m/s).
pub const REFERENCE_SPEED: f64 = 2.0;

/// t_opt: the reference path's length at [`REFERENCE_SPEED`].
pub fn optimal_time(reference: &[Point]) -> f64 {
    polyline_length(reference) / REFERENCE_SPEED
}

/// A run's score: `t_opt / clip(t, 2 t_opt, 8 t_opt)` if it succeeded, else 0.
///
/// ```
/// use pathlab_core::barn::score;
/// assert_eq!(score(true, 10.0, 5.0), 0.5); // t = 2 t_opt: the best a run can do
/// assert_eq!(score(true, 3.0, 5.0), 0.5);  // faster still counts as 2 t_opt
/// assert_eq!(score(true, 60.0, 5.0), 0.125);
/// assert_eq!(score(false, 10.0, 5.0), 0.0);
/// ```
pub fn score(success: bool, time_s: f64, t_opt: f64) -> f64 {
    if !success || t_opt.is_nan() || t_opt <= 0.0 {
        return 0.0;
    }
    t_opt / time_s.clamp(2.0 * t_opt, 8.0 * t_opt)
}

/// BARN's success radius around the goal (m).
pub const SUCCESS_RADIUS: f64 = 1.0;

/// BARN's time limit (s).
pub const TIME_LIMIT: f64 = 100.0;

/// `params` under BARN's rules: a run ends successfully within
/// [`SUCCESS_RADIUS`] of the goal, and times out at [`TIME_LIMIT`].
pub fn rules(mut params: Params) -> Params {
    params.sim.goal_tolerance = SUCCESS_RADIUS;
    params.sim.time_limit = TIME_LIMIT;
    params
}

/// Why BARN cannot score a world or an experiment's runs.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum BarnError {
    /// The world has no reference path, which t_opt needs.
    #[error(
        "world {0:?} has no reference_path, which BARN's score needs for t_opt \
         (`pathlab import world_N.world --preset barn --reference path_N.npy` adds it)"
    )]
    NoReference(String),
    /// The runs were not made by BARN's rules.
    #[error(
        "the runs were made with params.sim.goal_tolerance {goal_tolerance} m and \
         params.sim.time_limit {time_limit} s; BARN scores runs made by its rules, \
         {SUCCESS_RADIUS} m and {TIME_LIMIT} s"
    )]
    Rules {
        /// The runs' goal tolerance (m).
        goal_tolerance: f64,
        /// The runs' time limit (s).
        time_limit: f64,
    },
}

/// One BARN world: a world with its reference path (`world.reference_path`).
#[derive(Clone, Debug)]
pub struct BarnWorld {
    /// The world (named `world_N`); its reference path is start, cells, goal (m).
    pub world: World,
}

impl BarnWorld {
    /// A world BARN can score: one with a reference path.
    pub fn new(world: World) -> Result<BarnWorld, BarnError> {
        if world.reference_path.len() < 2 {
            return Err(BarnError::NoReference(world.name));
        }
        Ok(BarnWorld { world })
    }

    /// The reference path: start, the lattice cells' centres, goal (m).
    pub fn reference(&self) -> &[Point] {
        &self.world.reference_path
    }

    /// t_opt of the reference path (s).
    pub fn optimal_time(&self) -> f64 {
        optimal_time(self.reference())
    }

    /// Reference path length over the straight line from start to goal: how
    /// much the cylinders make a robot detour.
    pub fn difficulty(&self) -> f64 {
        let straight = dist(self.world.start, self.world.goal);
        let length = polyline_length(self.reference());
        if straight > 0.0 {
            length / straight
        } else {
            1.0
        }
    }
}

/// The worlds of an experiment that BARN can score, or why not: every world needs
/// its reference path, and the runs must have been made by BARN's rules
/// ([`rules`]: goal tolerance [`SUCCESS_RADIUS`], time limit [`TIME_LIMIT`]).
pub fn scorable(worlds: &[World], params: &Params) -> Result<Vec<BarnWorld>, BarnError> {
    let sim = &params.sim;
    if sim.goal_tolerance != SUCCESS_RADIUS || sim.time_limit != TIME_LIMIT {
        return Err(BarnError::Rules {
            goal_tolerance: sim.goal_tolerance,
            time_limit: sim.time_limit,
        });
    }
    worlds.iter().cloned().map(BarnWorld::new).collect()
}

/// One run, as BARN scores it.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[cfg_attr(feature = "schema", derive(utoipa::ToSchema))]
pub struct BarnRun {
    /// World name.
    pub world: String,
    /// Planner.
    pub planner: String,
    /// Run index.
    pub run_index: u32,
    /// How it ended (`reached` is BARN's success).
    pub outcome: Outcome,
    /// Simulated time to the end of the run (s).
    pub time_s: f64,
    /// BARN's score.
    pub score: f64,
    /// Length of the path driven (m), if it has one.
    pub length: Option<f64>,
    /// The oracle's length in this world (m), if it found one.
    pub oracle_length: Option<f64>,
}

/// One planner over all worlds.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[cfg_attr(feature = "schema", derive(utoipa::ToSchema))]
pub struct BarnSummary {
    /// Planner.
    pub planner: String,
    /// Worlds run.
    pub worlds: usize,
    /// Runs.
    pub runs: usize,
    /// Fraction of runs that reached the goal.
    pub success: f64,
    /// Fraction that collided.
    pub collision: f64,
    /// Fraction that timed out.
    pub timeout: f64,
    /// Fraction that stopped otherwise (stuck, no path, missed): BARN counts
    /// these as neither success nor collision nor timeout.
    pub other: f64,
    /// Mean time of the successful runs (s), if any.
    pub mean_time_s: Option<f64>,
    /// Mean score over all runs.
    pub mean_score: f64,
    /// Wilson's 95% interval for the success rate.
    #[cfg_attr(feature = "schema", schema(value_type = Option<Vec<f64>>))]
    pub success_ci95: Option<[f64; 2]>,
    /// A 95% percentile bootstrap interval for the mean score (seeded: the
    /// same runs give the same interval).
    #[cfg_attr(feature = "schema", schema(value_type = Option<Vec<f64>>))]
    pub score_ci95: Option<[f64; 2]>,
    /// Median of the robot's compute per control step over every run (ms);
    /// only where the runs were measured as they ran (the CLI's benchmark,
    /// not stored runs).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub step_p50_ms: Option<f64>,
    /// Its 99th percentile (ms).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub step_p99_ms: Option<f64>,
    /// Whether that 99th percentile is within one control period at 20 Hz
    /// ([`STEP_BUDGET_MS`]): a planner over it is not real-time, whatever it
    /// scores.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub real_time: Option<bool>,
}

/// The seed of the mean score's bootstrap interval.
pub const SCORE_CI_SEED: u64 = 1;

/// One control period at 20 Hz (ms): the compute a step may take on one core.
pub const STEP_BUDGET_MS: f64 = 50.0;

/// One (world, planner) cell.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[cfg_attr(feature = "schema", derive(utoipa::ToSchema))]
pub struct BarnWorldRow {
    /// World name.
    pub world: String,
    /// Planner.
    pub planner: String,
    /// The world's [`BarnWorld::difficulty`].
    pub difficulty: f64,
    /// t_opt (s).
    pub optimal_time_s: f64,
    /// Fraction of runs that reached the goal.
    pub success: f64,
    /// Mean score.
    pub mean_score: f64,
    /// The 99th percentile of the robot's compute per control step over
    /// the world's runs (ms), where they were measured as they ran (as
    /// [`BarnSummary::step_p99_ms`]).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub step_p99_ms: Option<f64>,
}

/// How one planner's runs failed one way: BARN's "say why".
#[derive(Clone, Debug, PartialEq, Serialize)]
#[cfg_attr(feature = "schema", derive(utoipa::ToSchema))]
pub struct BarnFailure {
    /// Planner.
    pub planner: String,
    /// How the runs ended (never `reached`).
    pub outcome: Outcome,
    /// How many runs ended so.
    pub runs: usize,
    /// In how many worlds.
    pub worlds: usize,
    /// The world of the first such run, in plan order.
    pub first_world: String,
    /// That run's index.
    pub first_run_index: u32,
}

/// Everything a BARN benchmark reports.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[cfg_attr(feature = "schema", derive(utoipa::ToSchema))]
pub struct BarnReport {
    /// Every run.
    pub runs: Vec<BarnRun>,
    /// Per planner, in the planners' order.
    pub summary: Vec<BarnSummary>,
    /// Per world and planner.
    pub worlds: Vec<BarnWorldRow>,
    /// Per planner, each way its runs failed, in [`Outcome::FAILURES`] order.
    pub failures: Vec<BarnFailure>,
}

/// Scores the runs of an experiment over `worlds` by BARN's rules.
pub fn score_runs(worlds: &[BarnWorld], planners: &[String], records: &[RunRecord]) -> BarnReport {
    let t_opt = |name: &str| {
        worlds
            .iter()
            .find(|w| w.world.name == name)
            .map_or(0.0, BarnWorld::optimal_time)
    };
    let runs: Vec<BarnRun> = records
        .iter()
        .map(|r| {
            let success = r.outcome == Outcome::Reached;
            // BARN's clock: from when the robot first moved (`run.py`).
            let time_s = r.sim_time_s - r.stats.clock_start_s;
            BarnRun {
                world: r.world.clone(),
                planner: r.planner.clone(),
                run_index: r.run_index,
                outcome: r.outcome,
                time_s,
                score: score(success, time_s, t_opt(&r.world)),
                length: r.exact.map(|m| m.length),
                oracle_length: r.oracle_length,
            }
        })
        .collect();
    let fraction = |of: &[&BarnRun], pick: &dyn Fn(&BarnRun) -> bool| {
        if of.is_empty() {
            0.0
        } else {
            of.iter().filter(|r| pick(r)).count() as f64 / of.len() as f64
        }
    };
    let mean = |v: &[f64]| (!v.is_empty()).then(|| v.iter().sum::<f64>() / v.len() as f64);
    let summary = planners
        .iter()
        .map(|p| {
            let of: Vec<&BarnRun> = runs.iter().filter(|r| &r.planner == p).collect();
            let times: Vec<f64> = of
                .iter()
                .filter(|r| r.outcome == Outcome::Reached)
                .map(|r| r.time_s)
                .collect();
            let scores: Vec<f64> = of.iter().map(|r| r.score).collect();
            let steps = || {
                records
                    .iter()
                    .filter(|r| &r.planner == p)
                    .map(|r| &r.step_times)
            };
            let step_p99_ms = StepTimes::quantile(steps(), 0.99);
            BarnSummary {
                planner: p.clone(),
                worlds: worlds.len(),
                runs: of.len(),
                success: fraction(&of, &|r| r.outcome == Outcome::Reached),
                collision: fraction(&of, &|r| r.outcome == Outcome::Collision),
                timeout: fraction(&of, &|r| r.outcome == Outcome::Timeout),
                other: fraction(&of, &|r| {
                    !matches!(
                        r.outcome,
                        Outcome::Reached | Outcome::Collision | Outcome::Timeout
                    )
                }),
                mean_time_s: mean(&times),
                mean_score: mean(&scores).unwrap_or(0.0),
                success_ci95: crate::analysis::interval::wilson(
                    of.iter().filter(|r| r.outcome == Outcome::Reached).count() as u64,
                    of.len() as u64,
                )
                .ok()
                .map(|(lo, hi)| [lo, hi]),
                score_ci95: crate::analysis::interval::mean_ci95(&scores, SCORE_CI_SEED)
                    .ok()
                    .map(|(lo, hi)| [lo, hi]),
                step_p50_ms: StepTimes::quantile(steps(), 0.5),
                step_p99_ms,
                real_time: step_p99_ms.map(|p99| p99 <= STEP_BUDGET_MS),
            }
        })
        .collect();
    let mut rows = Vec::new();
    for w in worlds {
        for p in planners {
            let of: Vec<&BarnRun> = runs
                .iter()
                .filter(|r| &r.planner == p && r.world == w.world.name)
                .collect();
            let scores: Vec<f64> = of.iter().map(|r| r.score).collect();
            let steps = records
                .iter()
                .filter(|r| &r.planner == p && r.world == w.world.name)
                .map(|r| &r.step_times);
            rows.push(BarnWorldRow {
                world: w.world.name.clone(),
                planner: p.clone(),
                difficulty: w.difficulty(),
                optimal_time_s: w.optimal_time(),
                success: fraction(&of, &|r| r.outcome == Outcome::Reached),
                mean_score: mean(&scores).unwrap_or(0.0),
                step_p99_ms: StepTimes::quantile(steps, 0.99),
            });
        }
    }
    let mut failures = Vec::new();
    for p in planners {
        for outcome in Outcome::FAILURES {
            let of: Vec<&BarnRun> = runs
                .iter()
                .filter(|r| &r.planner == p && r.outcome == outcome)
                .collect();
            let Some(first) = of.first() else { continue };
            let mut in_worlds: Vec<&str> = of.iter().map(|r| r.world.as_str()).collect();
            in_worlds.sort_unstable();
            in_worlds.dedup();
            failures.push(BarnFailure {
                planner: p.clone(),
                outcome,
                runs: of.len(),
                worlds: in_worlds.len(),
                first_world: first.world.clone(),
                first_run_index: first.run_index,
            });
        }
    }
    BarnReport {
        runs,
        summary,
        worlds: rows,
        failures,
    }
}

/// Runs `planners` `runs` times in every world by BARN's rules ([`rules`] over
/// `params`) on `threads` threads (0: one per core) and scores the runs.
pub fn benchmark(
    worlds: &[BarnWorld],
    planners: &[String],
    runs: u32,
    seed: u64,
    params: Params,
    threads: usize,
) -> Result<BarnReport, ExperimentError> {
    benchmark_with_records(worlds, planners, runs, seed, params, threads).map(|(r, _)| r)
}

/// [`benchmark`], also handing back the run records (with trajectories), in plan
/// order, for plots of the runs.
pub fn benchmark_with_records(
    worlds: &[BarnWorld],
    planners: &[String],
    runs: u32,
    seed: u64,
    params: Params,
    threads: usize,
) -> Result<(BarnReport, Vec<RunRecord>), ExperimentError> {
    let experiment = Experiment {
        worlds: worlds.iter().map(|w| w.world.clone()).collect(),
        planners: planners.to_vec(),
        runs,
        seed,
        seeds: Vec::new(),
        params: rules(params),
    };
    let records = experiment.run(threads, |_| {})?;
    Ok((score_runs(worlds, planners, &records), records))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn npy(header: &str, data: &[i64]) -> Vec<u8> {
        let mut file = b"\x93NUMPY\x01\x00".to_vec();
        let pad = (64 - (10 + header.len() + 1) % 64) % 64;
        let header = format!("{header}{}\n", " ".repeat(pad));
        file.extend((header.len() as u16).to_le_bytes());
        file.extend(header.as_bytes());
        for v in data {
            file.extend(v.to_le_bytes());
        }
        file
    }

    const OK: &str = "{'descr': '<i8', 'fortran_order': False, 'shape': (2, 2), }";

    #[test]
    fn reads_pairs_and_names_every_fault() {
        assert_eq!(
            read_npy_pairs(&npy(OK, &[1, 2, -3, 4])).unwrap(),
            vec![[1, 2], [-3, 4]]
        );
        let good = npy(OK, &[1, 2, -3, 4]);
        let mut wrong_magic = good.clone();
        wrong_magic[1] = b'M';
        let mut v2 = good.clone();
        v2[6] = 2;
        for (bytes, needle) in [
            (good[..5].to_vec(), "ends at byte 5"),
            (wrong_magic, "magic"),
            (v2, "version 2.0"),
            (good[..40].to_vec(), "before its header"),
            (
                good[..good.len() - 1].to_vec(),
                "31 data bytes for shape (2, 2)",
            ),
            (npy(&OK.replace("<i8", ">i8"), &[1, 2, 3, 4]), "'>i8'"),
            (npy(&OK.replace("<i8", "<f8"), &[1, 2, 3, 4]), "'<f8'"),
            (
                npy(&OK.replace("False", "True"), &[1, 2, 3, 4]),
                "fortran_order",
            ),
            (
                npy(&OK.replace("(2, 2)", "(4,)"), &[1, 2, 3, 4]),
                "not (N, 2)",
            ),
            (
                npy(&OK.replace("(2, 2)", "(2, 3)"), &[1, 2, 3, 4, 5, 6]),
                "not (N, 2)",
            ),
            (npy("{'descr': '<i8'}", &[]), "no 'fortran_order' key"),
        ] {
            let e = read_npy_pairs(&bytes).unwrap_err().to_string();
            assert!(e.contains(needle), "{needle}: {e}");
        }
    }

    #[test]
    fn cells_land_on_the_lattice() {
        assert_eq!(cell_to_metres([0, 0]), [-4.575, 5.075]);
        let p = cell_to_metres([29, 29]);
        assert!((p[0] + 0.225).abs() < 1e-12 && (p[1] - 9.425).abs() < 1e-12);
        let r = reference_path(&[[15, 0]], [-2.25, 3.0], [-2.25, 13.0]);
        assert_eq!(r.len(), 3);
        let t = optimal_time(&r);
        let expect = (dist(r[0], r[1]) + dist(r[1], r[2])) / 2.0;
        assert!((t - expect).abs() < 1e-12);
    }
}
