//! Experiments: worlds x planners x runs with one seed and one parameter set, run
//! in parallel, then summarised as the paper does: per (world, planner) the Pareto
//! front of the solutions and the best one, per world t-tests of a reference
//! planner against each other planner on each metric (docs/experiment.md).
//!
//! Runs are independent and seeded from their own identity, so the records do not
//! depend on the number of threads or the order in which runs finish; results are
//! always returned in plan order (world, planner, run index).

use crate::analysis::pareto::{best_paper, pareto_front, PAPER_SENSES};
use crate::analysis::ttest::{paired, student, welch, TTest};
use crate::geometry::Point;
use crate::param::ParamError;
use crate::run::{execute, oracle_length, Outcome, Params, RunError, RunRecord};
use crate::world::World;
use rayon::prelude::*;
use serde::Serialize;

/// The most runs one experiment may plan.
pub const MAX_RUNS: u64 = 1_000_000;

/// What to run.
#[derive(Clone, Debug)]
pub struct Experiment {
    /// The worlds, each validated.
    pub worlds: Vec<World>,
    /// Planner names (see [`crate::planners::names`]).
    pub planners: Vec<String>,
    /// Runs per (world, planner).
    pub runs: u32,
    /// Experiment seed (when `seeds` is empty).
    pub seed: u64,
    /// Several seeds: the experiment is repeated once per seed, `runs` runs per
    /// (world, planner) each, and `seed` is not used. Empty: just `seed`.
    pub seeds: Vec<u64>,
    /// Simulation and planner parameters.
    pub params: Params,
}

/// The most seeds an experiment repeats over.
pub const MAX_SEEDS: usize = 100;

/// One planned run: indices into the experiment's worlds and planners.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct RunSlot {
    /// Index into `worlds`.
    pub world: usize,
    /// Index into `planners`.
    pub planner: usize,
    /// Run index.
    pub run_index: u32,
}

/// Why an experiment cannot run.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ExperimentError {
    /// `worlds` or `planners` is empty.
    #[error("{0} must not be empty")]
    Empty(&'static str),
    /// `runs` is 0.
    #[error("runs must be > 0")]
    NoRuns,
    /// A world, planner or seed is listed twice: `field` is its place
    /// (`planners[2]`), `value` it as shown.
    #[error("{field} {value} is listed twice")]
    Listed {
        /// Where the second copy is.
        field: String,
        /// The entry.
        value: String,
    },
    /// More seeds than [`MAX_SEEDS`].
    #[error("seeds: {0} seeds; the most is {MAX_SEEDS}")]
    TooManySeeds(usize),
    /// More runs than the limit.
    #[error("worlds x planners x runs x seeds = {total} runs; the limit is {limit}")]
    TooManyRuns {
        /// Runs the experiment plans.
        total: u64,
        /// The most allowed.
        limit: u64,
    },
    /// A planner name the registry does not have.
    #[error("planners[{index}] {name:?} is not a planner; expected one of {known}")]
    UnknownPlanner {
        /// Its place in `planners`.
        index: usize,
        /// The name.
        name: String,
        /// The registry's names.
        known: String,
    },
    /// A world's map would be too large at these parameters.
    #[error("worlds[{index}]: {source}")]
    World {
        /// Its place in `worlds`.
        index: usize,
        /// Why.
        source: ParamError,
    },
    /// A parameter is wrong.
    #[error(transparent)]
    Params(#[from] ParamError),
    /// A caller's oracle lengths are not one per world.
    #[error("{given} oracle lengths for {worlds} worlds: one per world is needed")]
    Oracles {
        /// Lengths given.
        given: usize,
        /// Worlds.
        worlds: usize,
    },
    /// The thread pool could not start.
    #[error("cannot start {threads} threads: {reason}")]
    Threads {
        /// Threads asked for.
        threads: usize,
        /// rayon's account.
        reason: String,
    },
    /// A run could not start.
    #[error(transparent)]
    Run(#[from] RunError),
}

/// The order an experiment's runs start in: the next run of the (world,
/// planner) group whose runs have taken longest so far, groups not yet timed
/// first (in plan order). Long runs then start early, and the pool does not
/// end waiting on one of them while the other threads idle. A record does
/// not depend on when its run started, so this changes no byte of any; the
/// records are handed back in plan order. After a run fails, no more start.
struct Schedule {
    /// Per group (world x planners + planner): its slots not yet started,
    /// last first, and the seconds its finished runs took.
    groups: Vec<(Vec<usize>, f64, u32)>,
    /// The group of each slot.
    group_of: Vec<usize>,
    failed: bool,
}

impl Schedule {
    fn new(slots: &[RunSlot], planners: usize) -> Schedule {
        let group_of: Vec<usize> = slots
            .iter()
            .map(|s| s.world * planners + s.planner)
            .collect();
        let count = group_of.iter().max().map_or(0, |g| g + 1);
        let mut groups = vec![(Vec::new(), 0.0, 0); count];
        for (k, &g) in group_of.iter().enumerate().rev() {
            groups[g].0.push(k);
        }
        Schedule {
            groups,
            group_of,
            failed: false,
        }
    }

    /// The slot to run next, if any.
    fn next(&mut self) -> Option<usize> {
        if self.failed {
            return None;
        }
        let mean = |&(_, seconds, timed): &(Vec<usize>, f64, u32)| {
            if timed == 0 {
                f64::INFINITY
            } else {
                seconds / f64::from(timed)
            }
        };
        let mut best: Option<usize> = None;
        for (g, group) in self.groups.iter().enumerate() {
            if group.0.is_empty() {
                continue;
            }
            if best.is_none_or(|b| mean(group) > mean(&self.groups[b])) {
                best = Some(g);
            }
        }
        self.groups[best?].0.pop()
    }

    fn finished(&mut self, slot: usize, seconds: f64, failed: bool) {
        let group = &mut self.groups[self.group_of[slot]];
        group.1 += seconds;
        group.2 += 1;
        self.failed |= failed;
    }
}

/// The planner the t-tests compare the others against when no one chose: psofs
/// if it ran, else the first planner.
pub fn default_reference(planners: &[String]) -> String {
    let psofs = "psofs";
    if planners.iter().any(|p| p == psofs) {
        psofs.to_string()
    } else {
        planners.first().map_or(psofs.to_string(), Clone::clone)
    }
}

/// "seed S", or "seeds a, b, c (runs per seed)" when `seeds` is not empty.
pub fn seeds_label(seed: u64, seeds: &[u64]) -> String {
    if seeds.is_empty() {
        format!("seed {seed}")
    } else {
        let list: Vec<String> = seeds.iter().map(u64::to_string).collect();
        format!("seeds {} (runs per seed)", list.join(", "))
    }
}

/// Checks a seed list: at most [`MAX_SEEDS`], each once (empty is allowed: the
/// single `seed`).
pub fn check_seeds(seeds: &[u64]) -> Result<(), ExperimentError> {
    if seeds.len() > MAX_SEEDS {
        return Err(ExperimentError::TooManySeeds(seeds.len()));
    }
    once_each("seeds", seeds, |s| s.to_string())
}

/// Refuses a list that holds an entry twice, naming the second copy.
fn once_each<T: PartialEq>(
    field: &str,
    items: &[T],
    show: impl Fn(&T) -> String,
) -> Result<(), ExperimentError> {
    for (i, item) in items.iter().enumerate() {
        if items[..i].contains(item) {
            return Err(ExperimentError::Listed {
                field: format!("{field}[{i}]"),
                value: show(item),
            });
        }
    }
    Ok(())
}

impl Experiment {
    /// Checks the experiment before anything runs.
    pub fn validate(&self) -> Result<(), ExperimentError> {
        self.validate_beside(&[])
    }

    /// [`validate`](Self::validate), where the planners named in `external`
    /// are not the registry's: planners pathlab does not run, whose runs
    /// come from outside (the service's simulation episodes).
    pub fn validate_beside(&self, external: &[String]) -> Result<(), ExperimentError> {
        if self.worlds.is_empty() {
            return Err(ExperimentError::Empty("worlds"));
        }
        if self.planners.is_empty() {
            return Err(ExperimentError::Empty("planners"));
        }
        if self.runs == 0 {
            return Err(ExperimentError::NoRuns);
        }
        let names: Vec<&str> = self.worlds.iter().map(|w| w.name.as_str()).collect();
        once_each("worlds", &names, |n| format!("{n:?}"))?;
        once_each("planners", &self.planners, |p| format!("{p:?}"))?;
        check_seeds(&self.seeds)?;
        let total = self.total_runs();
        if total > MAX_RUNS {
            return Err(ExperimentError::TooManyRuns {
                total,
                limit: MAX_RUNS,
            });
        }
        for (index, w) in self.worlds.iter().enumerate() {
            self.params
                .sim
                .check_map_size(&w.bounds)
                .map_err(|source| ExperimentError::World { index, source })?;
        }
        for (index, p) in self.planners.iter().enumerate() {
            if !external.contains(p) && !crate::planners::names().any(|n| n == p) {
                return Err(ExperimentError::UnknownPlanner {
                    index,
                    name: p.clone(),
                    known: crate::planners::names().collect::<Vec<_>>().join(", "),
                });
            }
        }
        Ok(self.params.validate()?)
    }

    /// The seeds the experiment runs with: `seeds`, or `[seed]` when it is empty.
    pub fn seed_list(&self) -> Vec<u64> {
        if self.seeds.is_empty() {
            vec![self.seed]
        } else {
            self.seeds.clone()
        }
    }

    /// "seed 1", or "seeds 1, 2, 3 (runs per seed)" for reports.
    pub fn seeds_label(&self) -> String {
        seeds_label(self.seed, &self.seeds)
    }

    /// worlds x planners x runs x seeds.
    pub fn total_runs(&self) -> u64 {
        self.worlds.len() as u64
            * self.planners.len() as u64
            * u64::from(self.runs)
            * self.seed_list().len() as u64
    }

    /// The seed and the index within that seed's runs of run `run_index`: with
    /// seeds s0, s1, ... the runs of one (world, planner) are numbered through
    /// the seeds in order, `runs` per seed, so run `k * runs + i` is run `i` of
    /// seed `sk`, with exactly the draws of run `i` of an experiment with seed
    /// `sk` alone (and the same world stream for every planner: common random
    /// numbers hold within each seed).
    pub fn seed_of_run(&self, run_index: u32) -> (u64, u32) {
        let seeds = self.seed_list();
        let k = (run_index / self.runs.max(1)) as usize;
        (seeds[k.min(seeds.len() - 1)], run_index % self.runs.max(1))
    }

    /// Every run, in plan order.
    pub fn slots(&self) -> Vec<RunSlot> {
        let mut out = Vec::new();
        let per_pair = self.runs * self.seed_list().len() as u32;
        for world in 0..self.worlds.len() {
            for planner in 0..self.planners.len() {
                for run_index in 0..per_pair {
                    out.push(RunSlot {
                        world,
                        planner,
                        run_index,
                    });
                }
            }
        }
        out
    }

    /// The oracle length of each world at the configured clearance.
    pub fn oracle_lengths(&self) -> Vec<Option<f64>> {
        self.worlds
            .par_iter()
            .map(|w| oracle_length(w, &self.params.planner))
            .collect()
    }

    /// Runs one slot.
    pub fn run_slot(&self, slot: RunSlot, oracle: Option<f64>) -> Result<RunRecord, RunError> {
        let (seed, index) = self.seed_of_run(slot.run_index);
        let mut record = execute(
            &self.worlds[slot.world],
            &self.planners[slot.planner],
            seed,
            index,
            &self.params,
            oracle,
        )?;
        record.run_index = slot.run_index;
        Ok(record)
    }

    /// Runs everything on a pool of `threads` threads (0 = one per core), calling
    /// `on_done` as each run finishes; returns the records in plan order.
    pub fn run(
        &self,
        threads: usize,
        on_done: impl Fn(&RunRecord) + Sync,
    ) -> Result<Vec<RunRecord>, ExperimentError> {
        self.run_with_oracles(threads, None, on_done)
    }

    /// [`run`](Self::run) with the worlds' oracle lengths already known (from
    /// [`oracle_lengths`](Self::oracle_lengths)); `None` computes them.
    pub fn run_with_oracles(
        &self,
        threads: usize,
        oracles: Option<&[Option<f64>]>,
        on_done: impl Fn(&RunRecord) + Sync,
    ) -> Result<Vec<RunRecord>, ExperimentError> {
        self.validate()?;
        if oracles.is_some_and(|o| o.len() != self.worlds.len()) {
            return Err(ExperimentError::Oracles {
                given: oracles.map_or(0, <[_]>::len),
                worlds: self.worlds.len(),
            });
        }
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .map_err(|e| ExperimentError::Threads {
                threads,
                reason: e.to_string(),
            })?;
        pool.install(|| {
            let computed;
            let oracles = match oracles {
                Some(o) => o,
                None => {
                    computed = self.oracle_lengths();
                    &computed
                }
            };
            let slots = self.slots();
            let schedule = std::sync::Mutex::new(Schedule::new(&slots, self.planners.len()));
            let done: std::sync::Mutex<Vec<(usize, Result<RunRecord, RunError>)>> =
                std::sync::Mutex::new(Vec::with_capacity(slots.len()));
            let lock = |m| -> std::sync::MutexGuard<'_, Schedule> {
                // A run that panicked poisoned nothing the schedule keeps.
                std::sync::Mutex::lock(m).unwrap_or_else(std::sync::PoisonError::into_inner)
            };
            rayon::scope(|scope| {
                for _ in 0..rayon::current_num_threads() {
                    scope.spawn(|_| {
                        loop {
                            // (The guard must not live through the run.)
                            let next = lock(&schedule).next();
                            let Some(k) = next else { break };
                            let slot = slots[k];
                            let started = std::time::Instant::now();
                            let r = self.run_slot(slot, oracles[slot.world]);
                            let failed = r.is_err();
                            lock(&schedule).finished(k, started.elapsed().as_secs_f64(), failed);
                            if let Ok(r) = &r {
                                on_done(r);
                            }
                            done.lock()
                                .unwrap_or_else(std::sync::PoisonError::into_inner)
                                .push((k, r));
                        }
                    });
                }
            });
            let mut done = done
                .into_inner()
                .unwrap_or_else(std::sync::PoisonError::into_inner);
            done.sort_by_key(|(k, _)| *k);
            done.into_iter()
                .map(|(_, r)| r.map_err(ExperimentError::from))
                .collect()
        })
    }
}

/// Which metric set a summary uses.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, serde::Deserialize)]
#[cfg_attr(feature = "schema", derive(utoipa::ToSchema))]
#[serde(rename_all = "snake_case")]
pub enum MetricSet {
    /// The paper's: length, smoothness, safety.
    Paper,
    /// The exact ones: length, smoothness, clearance (in the "safety" slot).
    Exact,
}

impl MetricSet {
    /// Both, paper first.
    pub const ALL: [MetricSet; 2] = [MetricSet::Paper, MetricSet::Exact];

    /// The set's name.
    pub fn name(self) -> &'static str {
        crate::names::serde_name(&self)
    }

    /// A run's `[length, smoothness, safety]` in this set, if the run reached the
    /// goal and has them (failed runs are not solutions).
    pub fn solution(self, r: &RunRecord) -> Option<[f64; 3]> {
        if r.outcome != Outcome::Reached {
            return None;
        }
        match self {
            MetricSet::Paper => {
                let m = r.paper?;
                Some([m.length, m.smoothness, m.safety?])
            }
            MetricSet::Exact => {
                let m = r.exact?;
                Some([m.length, m.smoothness, m.clearance])
            }
        }
    }
}

/// A metric of a solution, as every table, plot and API names it.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, serde::Deserialize)]
#[cfg_attr(feature = "schema", derive(utoipa::ToSchema))]
#[serde(rename_all = "snake_case")]
pub enum Metric {
    /// Path length (m): minimised.
    Length,
    /// Smoothness (the paper's, or the exact total heading change): minimised.
    Smoothness,
    /// The paper's safety: maximised.
    Safety,
    /// The exact clearance (m), the exact set's third metric: maximised.
    Clearance,
}

impl Metric {
    /// The metrics of a solution, `[length, smoothness, safety]`, as the paper's
    /// tables and the t-tests name them in either set.
    pub const SOLUTION: [Metric; 3] = [Metric::Length, Metric::Smoothness, Metric::Safety];

    /// A set's three metrics by their own names (the exact set's third is the
    /// clearance).
    pub fn of(set: MetricSet) -> [Metric; 3] {
        match set {
            MetricSet::Paper => Metric::SOLUTION,
            MetricSet::Exact => [Metric::Length, Metric::Smoothness, Metric::Clearance],
        }
    }

    /// The metric's place in a solution `[length, smoothness, safety]`.
    pub fn slot(self) -> usize {
        match self {
            Metric::Length => 0,
            Metric::Smoothness => 1,
            Metric::Safety | Metric::Clearance => 2,
        }
    }

    /// Whether more is better (safety, clearance); length and smoothness are
    /// minimised.
    pub fn higher_is_better(self) -> bool {
        self.slot() == 2
    }

    /// The name, as in JSON.
    pub fn name(self) -> &'static str {
        crate::names::serde_name(&self)
    }
}

impl std::fmt::Display for Metric {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        // `pad`, so that a width in a format string (the text tables) applies.
        f.pad(self.name())
    }
}

/// The three metrics, in solution order.
pub const METRICS: [Metric; 3] = Metric::SOLUTION;

/// One (world, planner) group's Pareto front.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[cfg_attr(feature = "schema", derive(utoipa::ToSchema))]
pub struct Front {
    /// World name.
    pub world: String,
    /// Planner name.
    pub planner: String,
    /// Run indices on the front.
    pub front: Vec<u32>,
    /// The best run by the paper's rule, if any run succeeded.
    pub best: Option<u32>,
    /// The best run's `[length, smoothness, safety]`.
    pub solution: Option<[f64; 3]>,
    /// The best run's turning points.
    #[cfg_attr(feature = "schema", schema(value_type = Option<Vec<crate::schema::PointSchema>>))]
    pub path: Option<Vec<Point>>,
}

/// The Pareto fronts of every (world, planner) group present in `runs`.
pub fn pareto_fronts(runs: &[RunRecord], set: MetricSet) -> Vec<Front> {
    let mut out = Vec::new();
    for (world, planner) in groups(runs) {
        let members: Vec<&RunRecord> = runs
            .iter()
            .filter(|r| r.world == world && r.planner == planner)
            .filter(|r| set.solution(r).is_some())
            .collect();
        let sols: Vec<[f64; 3]> = members.iter().filter_map(|r| set.solution(r)).collect();
        let front = pareto_front(&sols, PAPER_SENSES).expect("solutions are finite");
        let best = best_paper(&sols, &front);
        out.push(Front {
            world,
            planner,
            front: front.iter().map(|&i| members[i].run_index).collect(),
            best: best.map(|i| members[i].run_index),
            solution: best.map(|i| sols[i]),
            path: best.map(|i| members[i].path.clone()),
        });
    }
    out
}

/// (world, planner) pairs in first-seen order.
fn groups(runs: &[RunRecord]) -> Vec<(String, String)> {
    let mut seen: Vec<(String, String)> = Vec::new();
    for r in runs {
        if !seen.iter().any(|(w, p)| *w == r.world && *p == r.planner) {
            seen.push((r.world.clone(), r.planner.clone()));
        }
    }
    seen
}

/// A t-test's numbers, or why there are none.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[cfg_attr(feature = "schema", derive(utoipa::ToSchema))]
pub struct TestResult {
    /// t statistic.
    pub t: Option<f64>,
    /// Degrees of freedom.
    pub df: Option<f64>,
    /// Two-sided p-value.
    pub p: Option<f64>,
    /// Why the test could not be computed, if it could not.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub error: Option<String>,
}

impl From<Result<TTest, crate::analysis::StatsError>> for TestResult {
    fn from(r: Result<TTest, crate::analysis::StatsError>) -> Self {
        match r {
            Ok(t) => TestResult {
                t: Some(t.t),
                df: Some(t.df),
                p: Some(t.p),
                error: None,
            },
            Err(e) => TestResult {
                t: None,
                df: None,
                p: None,
                error: Some(e.to_string()),
            },
        }
    }
}

/// One row of the t-test table: the reference against one opponent on one metric.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[cfg_attr(feature = "schema", derive(utoipa::ToSchema))]
pub struct TTestRow {
    /// World name.
    pub world: String,
    /// `length`, `smoothness` or `safety` (the clearance in the exact set).
    pub metric: Metric,
    /// The other planner.
    pub opponent: String,
    /// Mean of the reference's successful runs.
    pub reference_mean: Option<f64>,
    /// Their standard deviation.
    pub reference_sd: Option<f64>,
    /// Mean of the opponent's successful runs.
    pub opponent_mean: Option<f64>,
    /// Their standard deviation.
    pub opponent_sd: Option<f64>,
    /// Student's pooled test over all successful runs.
    pub student: TestResult,
    /// Welch's test over all successful runs.
    pub welch: TestResult,
    /// Paired test over the run indices both planners completed.
    pub paired: TestResult,
}

/// How often the reference came out significantly better or worse.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[cfg_attr(feature = "schema", derive(utoipa::ToSchema))]
pub struct TTestSummary {
    /// The reference planner.
    pub reference: String,
    /// Significance level.
    pub alpha: f64,
    /// Number of (world, metric, opponent) comparisons.
    pub tests: usize,
    /// Comparisons where the reference is significantly better, per test kind.
    pub better: KindCounts,
    /// Comparisons where the reference is significantly worse, per test kind.
    pub worse: KindCounts,
    /// One line in the paper's words per test kind.
    pub text: Vec<String>,
}

/// Counts per t-test kind.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize)]
#[cfg_attr(feature = "schema", derive(utoipa::ToSchema))]
pub struct KindCounts {
    /// Student's pooled test.
    pub student: usize,
    /// Welch's test.
    pub welch: usize,
    /// The paired test.
    pub paired: usize,
}

/// The t-test table and its summary.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[cfg_attr(feature = "schema", derive(utoipa::ToSchema))]
pub struct TTests {
    /// Metric set used.
    pub metrics: MetricSet,
    /// Reference planner.
    pub reference: String,
    /// One row per (world, metric, opponent).
    pub rows: Vec<TTestRow>,
    /// Counts of significant results.
    pub summary: TTestSummary,
}

/// The worlds and the planners of `runs`, each once, in order of appearance.
pub(crate) fn worlds_and_planners(runs: &[RunRecord]) -> (Vec<String>, Vec<String>) {
    let mut worlds: Vec<String> = Vec::new();
    let mut planners: Vec<String> = Vec::new();
    for r in runs {
        if !worlds.contains(&r.world) {
            worlds.push(r.world.clone());
        }
        if !planners.contains(&r.planner) {
            planners.push(r.planner.clone());
        }
    }
    (worlds, planners)
}

/// (run index, solution) of one (world, planner)'s runs that reached the goal.
pub(crate) fn solutions(
    runs: &[RunRecord],
    set: MetricSet,
    world: &str,
    planner: &str,
) -> Vec<(u32, [f64; 3])> {
    runs.iter()
        .filter(|r| r.world == world && r.planner == planner)
        .filter_map(|r| Some((r.run_index, set.solution(r)?)))
        .collect()
}

/// What a paired test pairs, for reports (common random numbers, see `seed`).
pub const PAIRING: &str = "paired tests pair run i of the reference with run i of the opponent \
in the same world; each pair shares the world's noise draws (LiDAR, odometry: common random \
numbers), while each planner's own random choices stay its own";

/// Metric `k` of two groups' solutions: all of each, then the pairs of the run
/// indices both have (for the paired tests).
pub(crate) fn metric_samples(
    refs: &[(u32, [f64; 3])],
    opps: &[(u32, [f64; 3])],
    k: usize,
) -> (Vec<f64>, Vec<f64>, Vec<f64>, Vec<f64>) {
    let a: Vec<f64> = refs.iter().map(|(_, s)| s[k]).collect();
    let b: Vec<f64> = opps.iter().map(|(_, s)| s[k]).collect();
    let (pa, pb): (Vec<f64>, Vec<f64>) = refs
        .iter()
        .filter_map(|(i, s)| opps.iter().find(|(j, _)| j == i).map(|(_, o)| (s[k], o[k])))
        .unzip();
    (a, b, pa, pb)
}

/// (mean, sample sd) of a sample: none for no value, no sd for one.
pub(crate) fn mean_sd(x: &[f64]) -> (Option<f64>, Option<f64>) {
    match x.len() {
        0 => (None, None),
        1 => (Some(x[0]), None),
        _ => {
            let (m, v) = crate::analysis::ttest::mean_var(x);
            (Some(m), Some(v.sqrt()))
        }
    }
}

/// t-tests of `reference` against every other planner, per world and metric.
pub fn ttests(runs: &[RunRecord], set: MetricSet, reference: &str, alpha: f64) -> TTests {
    let mut rows = Vec::new();
    let (worlds, planners) = worlds_and_planners(runs);
    let (mut better, mut worse) = (KindCounts::default(), KindCounts::default());
    for world in &worlds {
        let refs = solutions(runs, set, world, reference);
        for opponent in planners.iter().filter(|p| *p != reference) {
            let opps = solutions(runs, set, world, opponent);
            for (k, &metric) in METRICS.iter().enumerate() {
                let (a, b, pa, pb) = metric_samples(&refs, &opps, k);
                let (ma, sa) = mean_sd(&a);
                let (mb, sb) = mean_sd(&b);
                let row = TTestRow {
                    world: world.clone(),
                    metric,
                    opponent: opponent.clone(),
                    reference_mean: ma,
                    reference_sd: sa,
                    opponent_mean: mb,
                    opponent_sd: sb,
                    student: student(&a, &b).into(),
                    welch: welch(&a, &b).into(),
                    paired: paired(&pa, &pb).into(),
                };
                // Safety is maximised, length and smoothness minimised.
                let reference_ahead = match (ma, mb) {
                    (Some(x), Some(y)) if k == 2 => Some(x > y),
                    (Some(x), Some(y)) => Some(x < y),
                    _ => None,
                };
                let mut tally = |res: &TestResult, pick: fn(&mut KindCounts) -> &mut usize| {
                    if let (Some(p), Some(ahead)) = (res.p, reference_ahead) {
                        if p < alpha {
                            *pick(if ahead { &mut better } else { &mut worse }) += 1;
                        }
                    }
                };
                tally(&row.student, |c| &mut c.student);
                tally(&row.welch, |c| &mut c.welch);
                tally(&row.paired, |c| &mut c.paired);
                rows.push(row);
            }
        }
    }
    let n = rows.len();
    let text = [
        ("Student", better.student),
        ("Welch", better.welch),
        ("paired", better.paired),
    ]
    .iter()
    .map(|(kind, k)| format!("{reference} better in {k} of {n} tests at alpha {alpha} ({kind})"))
    .collect();
    TTests {
        metrics: set,
        reference: reference.to_string(),
        rows,
        summary: TTestSummary {
            reference: reference.to_string(),
            alpha,
            tests: n,
            better,
            worse,
            text,
        },
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::metrics::{ExactMetrics, PaperMetrics};
    use crate::run::RunStats;

    fn record(planner: &str, i: u32, sol: [f64; 3], outcome: Outcome) -> RunRecord {
        RunRecord {
            world: "w".into(),
            planner: planner.into(),
            run_index: i,
            seed: 1,
            outcome,
            path: vec![[0.0, 0.0], [sol[0], 0.0]],
            trajectory: vec![],
            paper: Some(PaperMetrics {
                length: sol[0],
                smoothness: sol[1],
                safety: Some(sol[2]),
            }),
            exact: Some(ExactMetrics {
                length: sol[0],
                smoothness: sol[1],
                max_turn: sol[1],
                clearance: sol[2],
                margin: sol[2] - 0.105,
            }),
            trajectory_exact: None,
            oracle_length: None,
            length_ratio: None,
            sim_time_s: 1.0,
            wall_ms: 1.0,
            stats: RunStats::default(),
            step_times: Default::default(),
        }
    }

    /// R's `sleep` data (docs/statistics.md) as the two planners' lengths: the table's Student,
    /// Welch and paired p-values are R's.
    #[test]
    fn ttest_rows_carry_r_values() {
        let a = [0.7, -1.6, -0.2, -1.2, -0.1, 3.4, 3.7, 0.8, 0.0, 2.0];
        let b = [1.9, 0.8, 1.1, 0.1, -0.1, 4.4, 5.5, 1.6, 4.6, 3.4];
        let mut runs = vec![];
        for i in 0..10 {
            runs.push(record(
                "ref",
                i,
                [a[i as usize], 0.1 * f64::from(i), 1.0],
                Outcome::Reached,
            ));
            runs.push(record(
                "other",
                i,
                [b[i as usize], 0.1 * f64::from(i), 1.0],
                Outcome::Reached,
            ));
        }
        let t = ttests(&runs, MetricSet::Paper, "ref", 0.05);
        let row = t.rows.iter().find(|r| r.metric == Metric::Length).unwrap();
        assert!((row.student.p.unwrap() - 0.0791867).abs() < 1e-6);
        assert!((row.welch.p.unwrap() - 0.0793941).abs() < 1e-6);
        assert!((row.paired.p.unwrap() - 0.00283289).abs() < 1e-6);
        // Lengths are minimised: "ref" is shorter, significantly so only when paired.
        assert_eq!(t.summary.better.paired, 1);
        assert_eq!(t.summary.better.student, 0);
        // Identical smoothness and safety: p = 1 for the unpaired tests, and the
        // paired test reports its zero-variance case instead of a NaN.
        let s = t.rows.iter().find(|r| r.metric == Metric::Safety).unwrap();
        assert_eq!(s.student.p, Some(1.0));
        assert_eq!(t.summary.tests, 3);
    }

    #[test]
    fn fronts_keep_only_successful_runs_and_pick_the_safest() {
        let runs = vec![
            record("p", 0, [13.0, 0.2, 0.9], Outcome::Reached),
            record("p", 1, [14.0, 0.1, 1.2], Outcome::Reached),
            record("p", 2, [15.0, 0.3, 0.8], Outcome::Reached),
            record("p", 3, [10.0, 0.0, 2.0], Outcome::Collision),
        ];
        let f = &pareto_fronts(&runs, MetricSet::Paper)[0];
        assert_eq!(f.front, vec![0, 1]);
        assert_eq!(f.best, Some(1));
        assert_eq!(f.solution, Some([14.0, 0.1, 1.2]));
    }
}
