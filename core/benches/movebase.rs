//! The stages of BARN's move_base stack (`dwa`), each on its own, on inputs
//! recorded from a real run: a `dwa` run of the Jackal in world_297 (the
//! densest BARN world, `../shared/data/barn/`) by BARN's rules, whose
//! trajectory is replayed through a fresh `MoveBase` (a scan at every
//! recorded pose), keeping the stack as it stood at 8 points of the run.
//! At each of those points:
//! - `global_update` / `local_update`: one costmap update from the scan
//!   there (obstacle layer, then inflation);
//! - `navfn`: one global plan from the robot to the goal on the global
//!   costmap as it stood (the planner's buffers warm, as in a run);
//! - `dwa`: one velocity from the local planner (120 trajectories and the
//!   rotations, with their distance grids);
//! - `step`: one whole control step of the stack (the three above).
//!
//! Each figure is the median time for all 8 points. Only the crate's public
//! API is used, so the same file measures an older commit built beside this
//! one (docs/speed.md's before and after). `cargo bench -p pathlab-core --bench
//! movebase`; without `../shared/data/barn/` it says so and measures nothing.

mod common;

use criterion::{criterion_group, criterion_main, BatchSize, Criterion};

#[global_allocator]
static ALLOCATOR: mimalloc::MiMalloc = mimalloc::MiMalloc;
use pathlab_core::movebase::navfn::NavFn;
use pathlab_core::movebase::trajectory::TrajectoryPlanner;
use pathlab_core::movebase::{MoveBase, MoveBaseConfig};
use pathlab_core::profile::RobotProfile;
use pathlab_core::run::execute;
use pathlab_core::sim::lidar::{Lidar, Scan};
use pathlab_core::sim::robot::Robot;
use std::hint::black_box;

/// The stack at one point of the run, the scan taken there and the robot.
struct Snapshot {
    stack: MoveBase,
    scan: Scan,
    robot: Robot,
    t: f64,
    goal: [f64; 2],
}

fn snapshots() -> Option<(Vec<Snapshot>, MoveBaseConfig)> {
    let world = common::barn_world()?;
    let params = pathlab_core::barn::rules(RobotProfile::Jackal.params());
    let run = execute(&world, "dwa", 1, 0, &params, None).expect("dwa runs");
    let lidar = Lidar::new(&world, &params.sim);
    let mut rng = pathlab_core::seed::world_rng(1, &world.name, 0);
    let cfg = MoveBaseConfig::default();
    let mut stack = MoveBase::new(cfg.clone(), world.start, world.goal);
    let every = (run.trajectory.len() / 9).max(1);
    let mut out = Vec::new();
    let mut previous: Option<[f64; 4]> = None;
    for (k, &[t, x, y, theta]) in run.trajectory.iter().enumerate() {
        let (v, w) = match previous {
            Some([t0, x0, y0, th0]) if t > t0 => (
                (x - x0).hypot(y - y0) / (t - t0),
                pathlab_core::sim::robot::wrap_angle(theta - th0) / (t - t0),
            ),
            _ => (0.0, 0.0),
        };
        previous = Some([t, x, y, theta]);
        let mut robot = Robot::at([x, y], theta);
        robot.v = v;
        robot.w = w;
        let scan = lidar.scan([x, y], theta, &mut rng);
        if k > 0 && k % every == 0 && out.len() < 8 {
            out.push(Snapshot {
                stack: stack.clone(),
                scan: scan.clone(),
                robot,
                t,
                goal: world.goal,
            });
        }
        stack.observe(&scan);
        stack.step(&robot, t);
    }
    eprintln!(
        "world_297: dwa ran {:.2} s simulated; {} snapshots",
        run.sim_time_s,
        out.len()
    );
    Some((out, cfg))
}

fn movebase(c: &mut Criterion) {
    let Some((points, cfg)) = snapshots() else {
        return;
    };
    let footprint = cfg.padded_footprint();
    let mut g = c.benchmark_group("movebase");
    type Map = fn(&MoveBase) -> &pathlab_core::movebase::costmap::Costmap;
    let maps: [(&str, Map); 2] = [
        ("global_update", MoveBase::global_costmap),
        ("local_update", MoveBase::local_costmap),
    ];
    for (name, map_of) in maps {
        g.bench_function(name, |b| {
            b.iter_batched_ref(
                || {
                    points
                        .iter()
                        .map(|p| map_of(&p.stack).clone())
                        .collect::<Vec<_>>()
                },
                |maps| {
                    for (map, p) in maps.iter_mut().zip(&points) {
                        let r = p.robot;
                        map.update(&p.scan, [r.x, r.y, r.theta], &footprint);
                    }
                },
                BatchSize::SmallInput,
            )
        });
    }
    g.bench_function("navfn", |b| {
        // One planner per point, warmed on the map; each call plans from a
        // start a cell away from the last, so every call computes.
        let mut planners: Vec<NavFn> = points
            .iter()
            .map(|p| {
                let mut nav = NavFn::new();
                nav.plan(
                    p.stack.global_costmap(),
                    [p.robot.x, p.robot.y],
                    p.goal,
                    cfg.allow_unknown,
                );
                nav
            })
            .collect();
        let mut flip = 0.0;
        b.iter(|| {
            flip = 0.05 - flip;
            for (nav, p) in planners.iter_mut().zip(&points) {
                black_box(nav.plan(
                    p.stack.global_costmap(),
                    [p.robot.x + flip, p.robot.y],
                    p.goal,
                    cfg.allow_unknown,
                ));
            }
        })
    });
    g.bench_function("dwa", |b| {
        let mut planners: Vec<TrajectoryPlanner> = points
            .iter()
            .map(|_| TrajectoryPlanner::new(cfg.trajectory.clone()))
            .collect();
        b.iter(|| {
            for (dwa, p) in planners.iter_mut().zip(&points) {
                let r = p.robot;
                black_box(dwa.compute_velocity(
                    p.stack.local_costmap(),
                    p.stack.plan(),
                    [r.x, r.y, r.theta],
                    [r.v, r.w],
                    &footprint,
                    p.goal,
                    None,
                ));
            }
        })
    });
    g.bench_function("step", |b| {
        b.iter_batched_ref(
            || points.iter().map(|p| p.stack.clone()).collect::<Vec<_>>(),
            |stacks| {
                for (stack, p) in stacks.iter_mut().zip(&points) {
                    stack.observe(&p.scan);
                    black_box(stack.step(&p.robot, p.t));
                }
            },
            BatchSize::SmallInput,
        )
    });
    g.finish();
}

criterion_group! {
    name = benches;
    config = Criterion::default().sample_size(20);
    targets = movebase
}
criterion_main!(benches);
