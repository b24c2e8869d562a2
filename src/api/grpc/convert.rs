//! Protobuf messages to and from the core's types; a missing required field is
//! INVALID_ARGUMENT naming it.

use super::{invalid, proto};
use crate::api::{WorldEntry, WorldRef};
use crate::job::{ExperimentSpec, ExperimentView, ProgressEvent, Status as Status_};
use pathlab_core::experiment::{Front, Metric, MetricSet, TTests, TestResult};
use pathlab_core::geometry::{Circle, OrientedBox, Shape};
use pathlab_core::paths::Unknown;
use pathlab_core::profile::RobotProfile;
use pathlab_core::run::{Outcome, Params, RunRecord};
use pathlab_core::world::{Bounds, World};
use tonic::Status;

pub(super) fn point_in(p: Option<proto::Point>, field: &str) -> Result<[f64; 2], Status> {
    let p = p.ok_or_else(|| invalid(format!("{field} is required")))?;
    Ok([p.x, p.y])
}

pub(super) fn point_out(p: [f64; 2]) -> proto::Point {
    proto::Point { x: p[0], y: p[1] }
}

fn box_in(b: proto::OrientedBox, field: &str) -> Result<OrientedBox, Status> {
    Ok(OrientedBox {
        center: point_in(b.center, &format!("{field}.center"))?,
        size: [b.width, b.height],
        yaw: b.yaw,
    })
}

fn box_out(b: &OrientedBox) -> proto::OrientedBox {
    proto::OrientedBox {
        center: Some(point_out(b.center)),
        width: b.size[0],
        height: b.size[1],
        yaw: b.yaw,
    }
}

fn boxes_out(shapes: &[Shape]) -> Vec<proto::OrientedBox> {
    shapes
        .iter()
        .filter_map(|s| match s {
            Shape::Box(b) => Some(box_out(b)),
            Shape::Circle(_) => None,
        })
        .collect()
}

fn circles_out(shapes: &[Shape]) -> Vec<proto::Circle> {
    shapes
        .iter()
        .filter_map(|s| match s {
            Shape::Circle(c) => Some(proto::Circle {
                center: Some(point_out(c.center)),
                radius: c.radius,
            }),
            Shape::Box(_) => None,
        })
        .collect()
}

pub(super) fn world_in(w: proto::World) -> Result<World, Status> {
    let bounds = w
        .bounds
        .ok_or_else(|| invalid("world.bounds is required"))?;
    let shapes = |list: Vec<proto::OrientedBox>,
                  circles: Vec<proto::Circle>,
                  field: &str,
                  circle_field: &str| {
        let mut out: Vec<Shape> = list
            .into_iter()
            .enumerate()
            .map(|(i, b)| box_in(b, &format!("world.{field}[{i}]")).map(Shape::Box))
            .collect::<Result<_, _>>()?;
        for (i, c) in circles.into_iter().enumerate() {
            out.push(Shape::Circle(Circle {
                center: point_in(c.center, &format!("world.{circle_field}[{i}].center"))?,
                radius: c.radius,
            }));
        }
        Ok::<_, Status>(out)
    };
    Ok(World {
        name: w.name,
        bounds: Bounds {
            min: point_in(bounds.min, "world.bounds.min")?,
            max: point_in(bounds.max, "world.bounds.max")?,
        },
        start: point_in(w.start, "world.start")?,
        goal: point_in(w.goal, "world.goal")?,
        obstacles: shapes(
            w.obstacles,
            w.circle_obstacles,
            "obstacles",
            "circle_obstacles",
        )?,
        walls: shapes(w.walls, w.circle_walls, "walls", "circle_walls")?,
        reference_path: w
            .reference_path
            .into_iter()
            .enumerate()
            .map(|(i, p)| point_in(Some(p), &format!("world.reference_path[{i}]")))
            .collect::<Result<_, _>>()?,
    })
}

/// A world as a protobuf message.
pub fn world_out(w: &World) -> proto::World {
    proto::World {
        name: w.name.clone(),
        bounds: Some(proto::Bounds {
            min: Some(point_out(w.bounds.min)),
            max: Some(point_out(w.bounds.max)),
        }),
        start: Some(point_out(w.start)),
        goal: Some(point_out(w.goal)),
        obstacles: boxes_out(&w.obstacles),
        walls: boxes_out(&w.walls),
        reference_path: w.reference_path.iter().map(|&p| point_out(p)).collect(),
        circle_obstacles: circles_out(&w.obstacles),
        circle_walls: circles_out(&w.walls),
    }
}

pub(super) fn entry_out(e: WorldEntry) -> proto::WorldEntry {
    proto::WorldEntry {
        world: Some(world_out(&e.world)),
        id: e.id,
        builtin: e.builtin,
    }
}

// Parameters cross the wire as `SimParams` / `PlannerParams`, whose fields are
// the Rust structs' own names and types, every one optional; build.rs derives
// serde for both (`deny_unknown_fields`), so the conversion is the JSON shape
// REST takes, and a field the proto lacks or has extra fails the tests.

/// The parameters a request sets, laid over `robot`'s (unset: the robot's own).
pub(super) fn params_in(p: Option<proto::Params>, robot: RobotProfile) -> Result<Params, Status> {
    let Some(p) = p else {
        return Ok(robot.params());
    };
    let mut overrides = serde_json::json!({
        "sim": serde_json::to_value(p.sim.unwrap_or_default()).expect("params serialise"),
        "planner": serde_json::to_value(p.planner.unwrap_or_default()).expect("params serialise"),
    });
    drop_unset(&mut overrides);
    robot
        .params_under(&overrides, "params")
        .map_err(|e| invalid(e.to_string()))
}

/// Removes the null members (unset optional fields) of every object.
fn drop_unset(v: &mut serde_json::Value) {
    if let serde_json::Value::Object(m) = v {
        m.retain(|_, x| !x.is_null());
        m.values_mut().for_each(drop_unset);
    }
}

/// Every parameter, set, as a message (what a client sends to run with
/// exactly these).
pub fn params_out(p: &Params) -> proto::Params {
    // Through text, so that f32 fields keep their own digits.
    let v: serde_json::Value =
        serde_json::from_str(&serde_json::to_string(p).expect("params serialise"))
            .expect("serde_json reads what it writes");
    proto::Params {
        sim: Some(serde_json::from_value(v["sim"].clone()).expect("SimParams has every sim field")),
        planner: Some(
            serde_json::from_value(v["planner"].clone())
                .expect("PlannerParams has every planner field"),
        ),
    }
}

/// A request's robot (unspecified: the Burger).
pub(super) fn robot_in(robot: i32) -> Result<RobotProfile, Status> {
    match proto::Robot::try_from(robot) {
        Ok(proto::Robot::Unspecified | proto::Robot::Burger) => Ok(RobotProfile::Burger),
        Ok(proto::Robot::Jackal) => Ok(RobotProfile::Jackal),
        Ok(proto::Robot::JackalKinematic) => Ok(RobotProfile::JackalKinematic),
        Err(_) => Err(invalid(format!("robot {robot} is not a Robot"))),
    }
}

fn robot_out(r: RobotProfile) -> proto::Robot {
    match r {
        RobotProfile::Burger => proto::Robot::Burger,
        RobotProfile::Jackal => proto::Robot::Jackal,
        RobotProfile::JackalKinematic => proto::Robot::JackalKinematic,
    }
}

/// A request's status filter (unspecified: any).
pub(super) fn status_in(status: i32) -> Result<Option<Status_>, Status> {
    use proto::ExperimentStatus as S;
    Ok(match S::try_from(status) {
        Ok(S::Unspecified) => None,
        Ok(S::Queued) => Some(Status_::Queued),
        Ok(S::Running) => Some(Status_::Running),
        Ok(S::Done) => Some(Status_::Done),
        Ok(S::Failed) => Some(Status_::Failed),
        Ok(S::Cancelled) => Some(Status_::Cancelled),
        Err(_) => {
            return Err(invalid(format!(
                "status {status} is not an ExperimentStatus"
            )))
        }
    })
}

fn status_out(s: Status_) -> proto::ExperimentStatus {
    use proto::ExperimentStatus as S;
    match s {
        Status_::Queued => S::Queued,
        Status_::Running => S::Running,
        Status_::Done => S::Done,
        Status_::Failed => S::Failed,
        Status_::Cancelled => S::Cancelled,
    }
}

pub(super) fn outcome_out(o: Outcome) -> proto::Outcome {
    match o {
        Outcome::Reached => proto::Outcome::Reached,
        Outcome::Collision => proto::Outcome::Collision,
        Outcome::Timeout => proto::Outcome::Timeout,
        Outcome::Stuck => proto::Outcome::Stuck,
        Outcome::NoPath => proto::Outcome::NoPath,
        Outcome::Missed => proto::Outcome::Missed,
    }
}

/// A filter's outcome: unspecified is none; a number no `Outcome` has is refused.
pub(super) fn outcome_in(o: i32) -> Result<Option<Outcome>, Status> {
    Ok(match proto::Outcome::try_from(o) {
        Ok(proto::Outcome::Unspecified) => None,
        Ok(proto::Outcome::Reached) => Some(Outcome::Reached),
        Ok(proto::Outcome::Collision) => Some(Outcome::Collision),
        Ok(proto::Outcome::Timeout) => Some(Outcome::Timeout),
        Ok(proto::Outcome::Stuck) => Some(Outcome::Stuck),
        Ok(proto::Outcome::NoPath) => Some(Outcome::NoPath),
        Ok(proto::Outcome::Missed) => Some(Outcome::Missed),
        Err(_) => return Err(invalid(format!("outcome {o} is not an Outcome"))),
    })
}

fn metric_out(m: Metric) -> proto::Metric {
    match m {
        Metric::Length => proto::Metric::Length,
        Metric::Smoothness => proto::Metric::Smoothness,
        Metric::Safety => proto::Metric::Safety,
        Metric::Clearance => proto::Metric::Clearance,
    }
}

pub(super) fn metric_set_out(m: MetricSet) -> proto::MetricSet {
    match m {
        MetricSet::Paper => proto::MetricSet::Paper,
        MetricSet::Exact => proto::MetricSet::Exact,
    }
}

/// A request's unknown-cell policy (unspecified: free).
pub(super) fn unknown_in(u: i32) -> Result<Unknown, Status> {
    match proto::UnknownCells::try_from(u) {
        Ok(proto::UnknownCells::Unspecified | proto::UnknownCells::Free) => Ok(Unknown::Free),
        Ok(proto::UnknownCells::Blocked) => Ok(Unknown::Blocked),
        Err(_) => Err(invalid(format!("unknown {u} is not an UnknownCells"))),
    }
}

pub(super) fn spec_out(s: &ExperimentSpec) -> proto::ExperimentSpec {
    proto::ExperimentSpec {
        worlds: s.worlds.clone(),
        planners: s.planners.clone(),
        runs: s.runs,
        seed: s.seed,
        seeds: s.seeds.clone().unwrap_or_default(),
        robot: robot_out(s.robot).into(),
        params: Some(params_out(&s.params)),
        priority: s.priority,
        external: s.external.clone(),
    }
}

pub(super) fn experiment_out(v: ExperimentView) -> proto::Experiment {
    proto::Experiment {
        status: status_out(v.status).into(),
        progress: Some(proto::Progress {
            planned: v.progress.planned,
            done: v.progress.done,
            failed: v.progress.failed,
        }),
        worlds: v.spec.worlds.clone(),
        planners: v.spec.planners.clone(),
        runs: v.spec.runs,
        seed: v.spec.seed,
        spec: Some(spec_out(&v.spec)),
        created_at: v.created_at,
        id: v.id,
    }
}

/// A progress event as a protobuf message.
pub(super) fn progress_out(p: ProgressEvent) -> proto::ExperimentProgress {
    proto::ExperimentProgress {
        id: p.id,
        status: status_out(p.status).into(),
        progress: Some(proto::Progress {
            planned: p.progress.planned,
            done: p.progress.done,
            failed: p.progress.failed,
        }),
    }
}

/// A run record as a protobuf message.
pub fn run_out(r: &RunRecord) -> proto::Run {
    proto::Run {
        world: r.world.clone(),
        planner: r.planner.clone(),
        run_index: r.run_index,
        seed: r.seed,
        outcome: outcome_out(r.outcome).into(),
        path: r.path.iter().map(|p| point_out(*p)).collect(),
        paper: r.paper.map(|m| proto::PaperMetrics {
            length: m.length,
            smoothness: m.smoothness,
            safety: m.safety,
        }),
        exact: r.exact.map(exact_out),
        oracle_length: r.oracle_length,
        length_ratio: r.length_ratio,
        sim_time_s: r.sim_time_s,
        wall_ms: r.wall_ms,
        trajectory_exact: r.trajectory_exact.map(exact_out),
        trajectory: r
            .trajectory
            .iter()
            .map(|&[t, x, y, theta]| proto::TrajectoryPoint { t, x, y, theta })
            .collect(),
        stats: Some(proto::RunStats {
            scans: r.stats.scans,
            steps: r.stats.steps,
            pose_error_m: r.stats.pose_error_m,
            clock_start_s: r.stats.clock_start_s,
            ..planner_stats_out(&r.stats.planner)
        }),
    }
}

/// A planner's counters as a run's counters message (the robot's own
/// counters, `scans` to `clock_start_s`, left at 0 for the caller to set).
pub fn planner_stats_out(p: &pathlab_core::planners::PlannerStats) -> proto::RunStats {
    proto::RunStats {
        decisions: p.decisions,
        pso_iterations: p.pso_iterations,
        grid_searches: p.grid_searches,
        expansions: p.expansions,
        fallbacks: p.fallbacks,
        replans: p.replans,
        rollouts: p.rollouts,
        ..Default::default()
    }
}

/// The planner's counters of a run's (or a drive command's) counters.
pub fn planner_stats_in(s: &proto::RunStats) -> pathlab_core::planners::PlannerStats {
    pathlab_core::planners::PlannerStats {
        decisions: s.decisions,
        pso_iterations: s.pso_iterations,
        grid_searches: s.grid_searches,
        expansions: s.expansions,
        fallbacks: s.fallbacks,
        replans: s.replans,
        rollouts: s.rollouts,
    }
}

/// A run record from its message (what a Rust client of the gRPC API reads
/// back); `run_in(run_out(r)) == r`. Fails on an outcome this build does not
/// know.
pub fn run_in(r: proto::Run) -> Result<RunRecord, Status> {
    let outcome = outcome_in(r.outcome)?
        .ok_or_else(|| invalid("a run's outcome is unspecified".to_string()))?;
    let exact_in = |m: proto::ExactMetrics| pathlab_core::metrics::ExactMetrics {
        length: m.length,
        smoothness: m.smoothness,
        max_turn: m.max_turn,
        clearance: m.clearance,
        margin: m.margin,
    };
    let s = r.stats.unwrap_or_default();
    Ok(RunRecord {
        world: r.world,
        planner: r.planner,
        run_index: r.run_index,
        seed: r.seed,
        outcome,
        path: r.path.iter().map(|p| [p.x, p.y]).collect(),
        trajectory: r
            .trajectory
            .iter()
            .map(|p| [p.t, p.x, p.y, p.theta])
            .collect(),
        paper: r.paper.map(|m| pathlab_core::metrics::PaperMetrics {
            length: m.length,
            smoothness: m.smoothness,
            safety: m.safety,
        }),
        exact: r.exact.map(exact_in),
        trajectory_exact: r.trajectory_exact.map(exact_in),
        oracle_length: r.oracle_length,
        length_ratio: r.length_ratio,
        sim_time_s: r.sim_time_s,
        wall_ms: r.wall_ms,
        stats: pathlab_core::run::RunStats {
            planner: planner_stats_in(&s),
            scans: s.scans,
            steps: s.steps,
            pose_error_m: s.pose_error_m,
            clock_start_s: s.clock_start_s,
        },
        step_times: Default::default(),
    })
}

pub(super) fn exact_out(m: pathlab_core::metrics::ExactMetrics) -> proto::ExactMetrics {
    proto::ExactMetrics {
        length: m.length,
        smoothness: m.smoothness,
        max_turn: m.max_turn,
        clearance: m.clearance,
        margin: m.margin,
    }
}

pub(super) fn front_out(f: Front) -> proto::Front {
    proto::Front {
        world: f.world,
        planner: f.planner,
        front: f.front,
        best: f.best,
        solution: f.solution.map(|s| s.to_vec()).unwrap_or_default(),
        path: f
            .path
            .unwrap_or_default()
            .into_iter()
            .map(point_out)
            .collect(),
    }
}

fn test_out(t: TestResult) -> proto::TestResult {
    proto::TestResult {
        t: t.t,
        df: t.df,
        p: t.p,
        error: t.error.unwrap_or_default(),
    }
}

fn counts_out(c: pathlab_core::experiment::KindCounts) -> proto::KindCounts {
    proto::KindCounts {
        student: c.student as u64,
        welch: c.welch as u64,
        paired: c.paired as u64,
    }
}

pub(super) fn ttests_out(t: TTests) -> proto::TTestsResponse {
    proto::TTestsResponse {
        metrics: metric_set_out(t.metrics).into(),
        reference: t.reference,
        rows: t
            .rows
            .into_iter()
            .map(|r| proto::TTestRow {
                world: r.world,
                metric: metric_out(r.metric).into(),
                opponent: r.opponent,
                reference_mean: r.reference_mean,
                reference_sd: r.reference_sd,
                opponent_mean: r.opponent_mean,
                opponent_sd: r.opponent_sd,
                student: Some(test_out(r.student)),
                welch: Some(test_out(r.welch)),
                paired: Some(test_out(r.paired)),
            })
            .collect(),
        summary: Some(proto::TTestSummary {
            reference: t.summary.reference,
            alpha: t.summary.alpha,
            tests: t.summary.tests as u64,
            better: Some(counts_out(t.summary.better)),
            worse: Some(counts_out(t.summary.worse)),
            text: t.summary.text,
        }),
    }
}

pub(super) fn world_ref_in(r: Option<proto::plan_request::WorldRef>) -> Result<WorldRef, Status> {
    match r {
        Some(proto::plan_request::WorldRef::WorldId(id)) => Ok(WorldRef::Id(id)),
        Some(proto::plan_request::WorldRef::World(w)) => {
            Ok(WorldRef::Inline(Box::new(world_in(w)?)))
        }
        None => Err(invalid("world_id or world is required")),
    }
}

/// A metric set by name (empty: paper).
/// A request's metric set (unspecified: the paper's).
pub(super) fn metric_set_in(set: i32) -> Result<MetricSet, Status> {
    match proto::MetricSet::try_from(set) {
        Ok(proto::MetricSet::Unspecified | proto::MetricSet::Paper) => Ok(MetricSet::Paper),
        Ok(proto::MetricSet::Exact) => Ok(MetricSet::Exact),
        Err(_) => Err(invalid(format!("metrics {set} is not a MetricSet"))),
    }
}

/// A world given by id or whole, in either request's oneof.
pub(super) fn evaluate_world_in(
    r: Option<proto::evaluate_request::WorldRef>,
) -> Result<WorldRef, Status> {
    match r {
        Some(proto::evaluate_request::WorldRef::WorldId(id)) => Ok(WorldRef::Id(id)),
        Some(proto::evaluate_request::WorldRef::World(w)) => {
            Ok(WorldRef::Inline(Box::new(world_in(w)?)))
        }
        None => Err(invalid("world_id or world is required")),
    }
}

fn interval_out(i: Option<[f64; 2]>) -> Option<proto::Interval> {
    i.map(|[low, high]| proto::Interval { low, high })
}

fn rank_out(r: Option<pathlab_core::comparison::RankTest>) -> Option<proto::RankTest> {
    r.map(|r| proto::RankTest {
        statistic: r.statistic,
        p: r.p,
    })
}

pub(super) fn stats_out(t: pathlab_core::comparison::StatsTable) -> proto::StatsResponse {
    proto::StatsResponse {
        metrics: metric_set_out(t.metrics).into(),
        reference: t.reference,
        rows: t
            .rows
            .into_iter()
            .map(|r| proto::StatsRow {
                world: r.world,
                metric: metric_out(r.metric).into(),
                opponent: r.opponent,
                n_reference: r.n[0] as u64,
                n_opponent: r.n[1] as u64,
                mean_reference: r.mean[0],
                mean_opponent: r.mean[1],
                sd_reference: r.sd[0],
                sd_opponent: r.sd[1],
                median_reference: r.median[0],
                median_opponent: r.median[1],
                student: Some(test_out(r.student)),
                welch: Some(test_out(r.welch)),
                paired: Some(test_out(r.paired)),
                mann_whitney: rank_out(r.mann_whitney),
                wilcoxon: rank_out(r.wilcoxon),
                a12: r.a12,
                cliffs_delta: r.cliffs_delta,
                hedges_g: r.hedges_g,
                mean_diff_ci95: interval_out(r.mean_diff_ci95),
                median_ci95_reference: interval_out(r.median_ci95.reference),
                median_ci95_opponent: interval_out(r.median_ci95.opponent),
                p_holm_welch: r.p_holm.welch,
                p_holm_mann_whitney: r.p_holm.mann_whitney,
                verdict: r.verdict,
            })
            .collect(),
        success: t
            .success
            .into_iter()
            .map(|s| proto::SuccessRow {
                world: s.world,
                planner: s.planner,
                reached: s.reached,
                runs: s.runs,
                success_ci95: interval_out(s.success_ci95),
                fisher_p: s.fisher_p,
            })
            .collect(),
        stability: t
            .stability
            .into_iter()
            .map(|r| proto::StabilityRow {
                world: r.world,
                metric: metric_out(r.metric).into(),
                opponent: r.opponent,
                pooled: r.pooled,
                pooled_fraction: r.pooled_fraction,
                same_direction_fraction: r.same_direction_fraction,
                verdicts: r
                    .verdicts
                    .into_iter()
                    .map(|v| proto::VerdictShare {
                        verdict: v.verdict,
                        seeds: v.seeds,
                        fraction: v.fraction,
                    })
                    .collect(),
            })
            .collect(),
    }
}

/// BARN's report as a protobuf message.
pub(super) fn barn_out(r: pathlab_core::barn::BarnReport) -> proto::BarnReport {
    proto::BarnReport {
        runs: r
            .runs
            .into_iter()
            .map(|x| proto::BarnRun {
                world: x.world,
                planner: x.planner,
                run_index: x.run_index,
                outcome: outcome_out(x.outcome).into(),
                time_s: x.time_s,
                score: x.score,
                length: x.length,
                oracle_length: x.oracle_length,
            })
            .collect(),
        summary: r
            .summary
            .into_iter()
            .map(|x| proto::BarnSummary {
                planner: x.planner,
                worlds: x.worlds as u64,
                runs: x.runs as u64,
                success: x.success,
                collision: x.collision,
                timeout: x.timeout,
                other: x.other,
                mean_time_s: x.mean_time_s,
                mean_score: x.mean_score,
                success_ci95: interval_out(x.success_ci95),
                score_ci95: interval_out(x.score_ci95),
            })
            .collect(),
        worlds: r
            .worlds
            .into_iter()
            .map(|x| proto::BarnWorldRow {
                world: x.world,
                planner: x.planner,
                difficulty: x.difficulty,
                optimal_time_s: x.optimal_time_s,
                success: x.success,
                mean_score: x.mean_score,
            })
            .collect(),
        failures: r
            .failures
            .into_iter()
            .map(|x| proto::BarnFailure {
                planner: x.planner,
                outcome: outcome_out(x.outcome).into(),
                runs: x.runs as u64,
                worlds: x.worlds as u64,
                first_world: x.first_world,
                first_run_index: x.first_run_index,
            })
            .collect(),
    }
}
