//! Protobuf messages to and from the core's types; a missing required field is
//! INVALID_ARGUMENT naming it.

use super::{invalid, proto};
use crate::api::{ExperimentView, WorldEntry, WorldRef};
use pathlab_core::experiment::{Front, MetricSet, TTests, TestResult};
use pathlab_core::geometry::{Circle, OrientedBox, Shape};
use pathlab_core::profile::RobotProfile;
use pathlab_core::run::{Params, RunRecord};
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

/// Parameters from `params_json` laid over `robot`'s (empty JSON: the robot's own).
pub(super) fn params_in(json: &str, robot: RobotProfile) -> Result<Params, Status> {
    if json.trim().is_empty() {
        return Ok(robot.params());
    }
    let overrides: serde_json::Value =
        serde_json::from_str(json).map_err(|e| invalid(format!("params_json is not JSON: {e}")))?;
    robot
        .params_under(&overrides, "params_json")
        .map_err(invalid)
}

/// The robot named by a request's `robot` field ("" is the Burger).
pub(super) fn robot_in(name: &str) -> Result<RobotProfile, Status> {
    RobotProfile::named(name).map_err(|e| invalid(format!("robot: {e}")))
}

pub(super) fn experiment_out(v: ExperimentView) -> proto::Experiment {
    proto::Experiment {
        status: v.status.name().to_string(),
        progress: Some(proto::Progress {
            planned: v.progress.planned,
            done: v.progress.done,
            failed: v.progress.failed,
        }),
        worlds: v.spec.worlds.clone(),
        planners: v.spec.planners.clone(),
        runs: v.spec.runs,
        seed: v.spec.seed,
        spec_json: serde_json::to_string(&v.spec).expect("specs serialise"),
        created_at: v.created_at,
        id: v.id,
    }
}

/// A run record as a protobuf message.
pub fn run_out(r: &RunRecord) -> proto::Run {
    proto::Run {
        world: r.world.clone(),
        planner: r.planner.clone(),
        run_index: r.run_index,
        seed: r.seed,
        outcome: r.outcome.name().to_string(),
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
        record_json: serde_json::to_string(r).expect("records serialise"),
    }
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
        metrics: t.metrics.name().to_string(),
        reference: t.reference,
        rows: t
            .rows
            .into_iter()
            .map(|r| proto::TTestRow {
                world: r.world,
                metric: r.metric.to_string(),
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
pub(super) fn metric_set_in(name: &str) -> Result<MetricSet, Status> {
    match name {
        "" | "paper" => Ok(MetricSet::Paper),
        "exact" => Ok(MetricSet::Exact),
        other => Err(invalid(format!(
            "metrics {other:?} must be \"paper\" or \"exact\""
        ))),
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
        metrics: t.metrics.name().to_string(),
        reference: t.reference,
        rows: t
            .rows
            .into_iter()
            .map(|r| proto::StatsRow {
                world: r.world,
                metric: r.metric.to_string(),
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
                metric: r.metric.to_string(),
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
                outcome: x.outcome.name().to_string(),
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
                outcome: x.outcome.name().to_string(),
                runs: x.runs as u64,
                worlds: x.worlds as u64,
                first_world: x.first_world,
                first_run_index: x.first_run_index,
            })
            .collect(),
    }
}
