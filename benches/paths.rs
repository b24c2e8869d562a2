//! Path queries on occupancy maps (issue 13), from the library: an indoor map of
//! rooms and doors at 0.05 m per cell, 400 x 400 cells (20 m) and 2000 x 2000
//! (100 m), robot radius 0.2 m.
//! - `inflate`: the distance transform and inflation, once per (map, radius);
//! - `query/<algorithm>`: one query across the map, corner room to corner room,
//!   for A* and JPS (and the other searches on the small map);
//! - `search/<algorithm>`: the grid search alone, without the shortening.
//!
//! Run with `cargo bench --bench paths`; the README records the medians.

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};

#[global_allocator]
static ALLOCATOR: mimalloc::MiMalloc = mimalloc::MiMalloc;
use pathlab::occupancy::OccupancyMap;
use pathlab::paths::{plan, Inflated, Unknown};
use pathlab::search::Algorithm;
use std::hint::black_box;

/// Rooms of 5 m (100 cells) walled by 2-cell walls, each wall with a 1 m door at a
/// seeded place, and a few seeded crates per room.
fn indoor(cells: usize) -> OccupancyMap {
    let mut data = vec![0i8; cells * cells];
    let mut s = 0x2545_f491_4f6c_dd1du64;
    let mut next = move |n: usize| {
        s ^= s << 13;
        s ^= s >> 7;
        s ^= s << 17;
        (s % n as u64) as usize
    };
    let room = 100;
    let mut put = |x: usize, y: usize, v: i8| data[y * cells + x] = v;
    for k in (room..cells).step_by(room) {
        for along in 0..cells {
            for t in 0..2 {
                put(k + t, along, 100);
                put(along, k + t, 100);
            }
        }
        // A 20-cell (1 m) door in every room's stretch of this wall, both ways.
        for start in (0..cells).step_by(room) {
            let (across, up) = (start + 10 + next(room - 40), start + 10 + next(room - 40));
            for d in 0..20 {
                for t in 0..2 {
                    put(k + t, across + d, 0);
                    put(up + d, k + t, 0);
                }
            }
        }
    }
    // Three 0.4 m crates per room.
    for ry in (0..cells).step_by(room) {
        for rx in (0..cells).step_by(room) {
            for _ in 0..3 {
                let (x, y) = (rx + 15 + next(room - 40), ry + 15 + next(room - 40));
                for dy in 0..8 {
                    for dx in 0..8 {
                        put(x + dx, y + dy, 100);
                    }
                }
            }
        }
    }
    OccupancyMap {
        name: format!("indoor{cells}"),
        resolution: 0.05,
        origin: [0.0, 0.0, 0.0],
        width: cells,
        height: cells,
        data,
    }
}

fn paths(c: &mut Criterion) {
    for cells in [400, 2000] {
        let map = indoor(cells);
        let inflated = Inflated::new(&map, 0.2, 65, Unknown::Free).unwrap();
        let side = cells as f64 * 0.05;
        let (start, goal) = ([0.6, 0.6], [side - 0.6, side - 0.6]);
        let a = plan(&inflated, start, goal, Algorithm::AStar).unwrap();
        let j = plan(&inflated, start, goal, Algorithm::Jps).unwrap();
        eprintln!(
            "{cells}x{cells}: grid length {:.2} m (A*) / {:.2} m (JPS), shortened {:.2} m, expanded {} / {}",
            a.grid_length, j.grid_length, j.length, a.expanded, j.expanded
        );
        let mut g = c.benchmark_group(format!("paths{cells}"));
        g.sample_size(10);
        g.bench_function("inflate", |b| {
            b.iter(|| black_box(Inflated::new(&map, 0.2, 65, Unknown::Free).unwrap()))
        });
        let algorithms: Vec<Algorithm> = if cells <= 400 {
            Algorithm::ALL.to_vec()
        } else {
            vec![Algorithm::AStar, Algorithm::Jps]
        };
        let cell = |p| inflated.grid.cell_at(p).unwrap();
        for algo in algorithms {
            g.bench_function(BenchmarkId::new("query", algo.name()), |b| {
                b.iter(|| black_box(plan(&inflated, start, goal, algo).unwrap()))
            });
            // The search alone, without the shortening.
            g.bench_function(BenchmarkId::new("search", algo.name()), |b| {
                b.iter(|| black_box(algo.run(&inflated.grid, cell(start), cell(goal)).unwrap()))
            });
        }
        g.finish();
    }
}

criterion_group!(benches, paths);
criterion_main!(benches);
