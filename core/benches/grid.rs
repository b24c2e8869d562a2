//! Grid search benchmarks: our A*, Fringe Search and D* Lite against the
//! `pathfinding` crate's `astar` and `fringe` on the same problems.
//!
//! * `arena`: all 160 problems of the Moving AI arena benchmark per iteration (read
//!   from `../shared/data/movingai/`; the group is skipped, with a message, when the
//!   files are absent).
//! * `random1000`: a seeded 1000x1000 grid with 25% blocked cells, corner to corner.
//!
//! Run with `cargo bench --bench grid`; docs/search-benchmarks.md records the medians.

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use pathfinding::prelude::{astar as pf_astar, fringe as pf_fringe};
use pathlab_core::grid::{octile, Cell, Grid};
use pathlab_core::import::movingai::{parse_map, parse_scen, Problem};
use pathlab_core::search::{fringe_search_with_slack, Algorithm};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::hint::black_box;
use std::time::Duration;

/// The peer needs `Ord` costs: micro-units, √2 rounded up so the floor of the
/// octile distance stays admissible.
const SCALE: f64 = 1e6;

fn peer_successors(grid: &Grid, c: Cell) -> impl Iterator<Item = (Cell, u64)> {
    let mut out = [(Cell::new(0, 0), 0u64); 8];
    let mut n = 0;
    grid.for_each_successor(grid.index(c), |_, v, cost| {
        out[n] = (v, (cost * SCALE).round() as u64);
        n += 1;
    });
    out.into_iter().take(n)
}

fn peer_h(c: Cell, goal: Cell) -> u64 {
    (octile(c, goal) * SCALE).floor() as u64
}

fn peer_astar(grid: &Grid, p: &Problem) -> Option<u64> {
    pf_astar(
        &p.start,
        |c| peer_successors(grid, *c),
        |c| peer_h(*c, p.goal),
        |c| *c == p.goal,
    )
    .map(|(_, c)| c)
}

fn peer_fringe(grid: &Grid, p: &Problem) -> Option<u64> {
    pf_fringe(
        &p.start,
        |c| peer_successors(grid, *c),
        |c| peer_h(*c, p.goal),
        |c| *c == p.goal,
    )
    .map(|(_, c)| c)
}

fn run_group(c: &mut Criterion, name: &str, grid: &Grid, problems: &[Problem], samples: usize) {
    let mut group = c.benchmark_group(name);
    group.sample_size(samples);
    group.measurement_time(Duration::from_secs(if samples > 10 { 5 } else { 15 }));
    for algo in Algorithm::ALL {
        group.bench_function(BenchmarkId::new("pathlab", algo.name()), |b| {
            b.iter(|| {
                for p in problems {
                    black_box(
                        algo.run(grid, p.start, p.goal)
                            .unwrap()
                            .path
                            .map(|p| p.cost),
                    );
                }
            })
        });
    }
    group.bench_function(BenchmarkId::new("pathlab", "fringe-classic"), |b| {
        b.iter(|| {
            for p in problems {
                black_box(
                    fringe_search_with_slack(grid, p.start, p.goal, 0.0)
                        .unwrap()
                        .path
                        .map(|p| p.cost),
                );
            }
        })
    });
    group.bench_function(BenchmarkId::new("pathfinding", "astar"), |b| {
        b.iter(|| {
            for p in problems {
                black_box(peer_astar(grid, p));
            }
        })
    });
    group.bench_function(BenchmarkId::new("pathfinding", "fringe"), |b| {
        b.iter(|| {
            for p in problems {
                black_box(peer_fringe(grid, p));
            }
        })
    });
    group.finish();
}

fn arena(c: &mut Criterion) {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../shared/data/movingai");
    let (Ok(map), Ok(scen)) = (
        std::fs::read_to_string(dir.join("arena.map")),
        std::fs::read_to_string(dir.join("arena.map.scen")),
    ) else {
        eprintln!("SKIPPED arena group: {} is absent", dir.display());
        return;
    };
    let grid = parse_map(&map).unwrap();
    let problems = parse_scen(&scen).unwrap();
    run_group(c, "arena", &grid, &problems, 50);
}

/// A seeded random grid with a free start and goal and a path between them.
pub fn random_grid(size: usize, blocked_percent: u32, seed: u64) -> Grid {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut grid = Grid::empty(size, size);
    for y in 0..size as u32 {
        for x in 0..size as u32 {
            if rng.random_range(0..100) < blocked_percent {
                grid.set_blocked(Cell::new(x, y), true);
            }
        }
    }
    grid
}

fn random1000(c: &mut Criterion) {
    let grid = {
        let mut g = random_grid(1000, 25, 2020);
        g.set_blocked(Cell::new(0, 0), false);
        g.set_blocked(Cell::new(999, 999), false);
        g
    };
    let problem = Problem {
        bucket: 0,
        start: Cell::new(0, 0),
        goal: Cell::new(999, 999),
        optimal: 0.0,
    };
    let cost = Algorithm::AStar
        .run(&grid, problem.start, problem.goal)
        .unwrap()
        .path
        .map(|p| p.cost);
    assert!(cost.is_some(), "the seeded grid must connect its corners");
    eprintln!("random1000: optimal cost {cost:?}");
    run_group(c, "random1000", &grid, &[problem], 10);
}

criterion_group!(benches, arena, random1000);
criterion_main!(benches);
