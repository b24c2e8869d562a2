//! BARN benchmarks: what many small round obstacles cost (docs/barn.md). On the densest
//! of the 50 BARN worlds in `../shared/data/barn/` (world_297, 200 cylinders plus
//! the corridor's), with the Jackal profile:
//! - one 1081-beam, 270° LiDAR scan by the sector test the simulation uses, beside a
//!   brute-force cast of every beam against every shape;
//! - the exact clearance of a path (`metrics::clearance`);
//! - the oracle's exact tangent graph (`visibility::shortest_path`);
//! - one whole Jackal run of PSOFS, and one each of `dwa` (BARN's move_base
//!   stack), `mppi` (Nav2's MPPI in that stack) and `psofs-fast` by BARN's
//!   rules, whose simulated times the bench prints, and each profile's scan:
//!   BARN's robot (`jackal_*`) beside the kinematic Jackal of before
//!   (`jackal_kinematic_*`);
//! - one control step of the Jackal's base, its kinematics against its
//!   skid-steer dynamics (`base_step`, needs no outside data).
//!
//! Run with `cargo bench --bench barn`; docs/barn.md records the medians. Without
//! `../shared/data/barn/` it says so and measures nothing.

mod common;

use common::barn_world;
use criterion::{criterion_group, criterion_main, Criterion};

#[global_allocator]
static ALLOCATOR: mimalloc::MiMalloc = mimalloc::MiMalloc;
use pathlab_core::geometry::Point;
use pathlab_core::profile::RobotProfile;
use pathlab_core::run::execute;
use pathlab_core::sim::lidar::Lidar;
use pathlab_core::world::World;
use std::hint::black_box;

/// Every beam against every shape and the bounds: what the sector test avoids.
fn brute_force_scan(
    world: &World,
    origin: Point,
    heading: f64,
    beams: usize,
    fov: f64,
) -> Vec<f64> {
    let step = fov / (beams - 1) as f64;
    (0..beams)
        .map(|i| {
            let a = heading - 0.5 * fov + step * i as f64;
            let dir = [a.cos(), a.sin()];
            world
                .shapes()
                .filter_map(|s| s.ray_distance(origin, dir))
                .fold(f64::INFINITY, f64::min)
        })
        .collect()
}

fn barn(c: &mut Criterion) {
    let Some(world) = barn_world() else { return };
    let params = RobotProfile::Jackal.params();
    let lidar = Lidar::new(&world, &params.sim);
    // In the middle of the field, looking up it.
    let (origin, heading) = ([-2.25, 4.8], std::f64::consts::FRAC_PI_2);
    let oracle = pathlab_core::visibility::shortest_path(
        &world,
        params.planner.oracle_clearance,
        world.start,
        world.goal,
    )
    .expect("world_297 has an oracle path");
    eprintln!(
        "world_297: {} shapes; oracle {:.3} m over {} waypoints",
        world.shapes().count(),
        oracle.length,
        oracle.waypoints.len()
    );
    let mut g = c.benchmark_group("barn");
    g.bench_function("lidar_scan_sector", |b| {
        let mut rng = pathlab_core::seed::world_rng(1, &world.name, 0);
        b.iter(|| black_box(lidar.scan(origin, heading, &mut rng)))
    });
    g.bench_function("lidar_scan_brute_force", |b| {
        b.iter(|| {
            black_box(brute_force_scan(
                &world,
                origin,
                heading,
                params.sim.beams,
                params.sim.lidar_fov_deg.to_radians(),
            ))
        })
    });
    g.bench_function("clearance_of_oracle_path", |b| {
        b.iter(|| {
            black_box(pathlab_core::metrics::clearance(
                world.shapes(),
                &world.bounds,
                &oracle.waypoints,
            ))
        })
    });
    g.bench_function("oracle", |b| {
        b.iter(|| {
            black_box(pathlab_core::visibility::shortest_path(
                &world,
                params.planner.oracle_clearance,
                world.start,
                world.goal,
            ))
        })
    });
    g.sample_size(10);
    // Whole runs of BARN's robot (`jackal`: 720 beams to 30 m, the dynamics,
    // the EKF) beside the kinematic Jackal of before (`jackal_kinematic`: 1081
    // beams to 10 m), in one run of the bench.
    for (tag, profile) in [
        ("jackal", RobotProfile::Jackal),
        ("jackal_kinematic", RobotProfile::JackalKinematic),
    ] {
        let params = profile.params();
        let lidar = Lidar::new(&world, &params.sim);
        g.bench_function(format!("{tag}_lidar_scan"), |b| {
            let mut rng = pathlab_core::seed::world_rng(1, &world.name, 0);
            b.iter(|| black_box(lidar.scan(origin, heading, &mut rng)))
        });
        g.bench_function(format!("{tag}_psofs_run"), |b| {
            b.iter(|| black_box(execute(&world, "psofs", 1, 0, &params, Some(oracle.length))))
        });
        // BARN's baseline stack, Nav2's MPPI in its place, psofs-fast and pso-mpc by
        // BARN's rules: divide the simulated time printed here by the median
        // to get how much faster than real time each runs.
        let rules = pathlab_core::barn::rules(params.clone());
        for planner in ["dwa", "mppi", "psofs-fast", "pso-mpc"] {
            let run = execute(&world, planner, 1, 0, &rules, None).expect("it runs");
            eprintln!(
                "{tag} {planner} in world_297: {} after {:.2} s simulated",
                run.outcome.name(),
                run.sim_time_s
            );
            g.bench_function(format!("{tag}_{}_run", planner.replace('-', "_")), |b| {
                b.iter(|| black_box(execute(&world, planner, 1, 0, &rules, None)))
            });
        }
    }
    g.finish();
}

/// One control step of the Jackal's base: the kinematics against the
/// skid-steer dynamics (`sim.traction` 0.5: 50 substeps of four contacts), on
/// an arc at 1 m/s and 1 rad/s. The LiDAR scan above is what a step costs
/// besides.
fn base_step(c: &mut Criterion) {
    use pathlab_core::sim::base::Base;
    use pathlab_core::sim::robot::Robot;
    let mut g = c.benchmark_group("base_step");
    for (name, traction) in [("kinematics", 0.0), ("dynamics", 0.5)] {
        let mut cfg = pathlab_core::profile::RobotProfile::JackalKinematic.sim();
        cfg.command_latency = 0.0;
        cfg.traction = traction;
        let mut base = Base::new();
        let mut robot = Robot::at([0.0, 0.0], 0.0);
        let mut noise = pathlab_core::seed::wheel_rng(1, "bench", 0);
        let mut step = 0u64;
        g.bench_function(name, |b| {
            b.iter(|| {
                base.command(step, 1.0, 1.0, &cfg);
                base.step(&mut robot, step, &cfg, &mut noise);
                step += 1;
                black_box(robot.x)
            })
        });
    }
    g.finish();
}

criterion_group!(benches, barn, base_step);
criterion_main!(benches);
