//! Simulation benchmarks: one PSOFS run on Hard, and the paper's whole experiment
//! (3 worlds x 3 planners x 20 runs = 180 runs) on all cores, LiDAR and mapping on.
//!
//! Run with `cargo bench --bench sim`; docs/benchmarks.md records the medians. The
//! sim-time / wall-time ratio is printed at the start (simulated seconds per wall
//! second of one run).

use criterion::{criterion_group, criterion_main, Criterion};

// The same allocator as the `pathlab` binary (see src/main.rs), so that the
// benchmark measures what `pathlab reproduce` does.
#[global_allocator]
static ALLOCATOR: mimalloc::MiMalloc = mimalloc::MiMalloc;
use pathlab_core::experiment::Experiment;
use pathlab_core::run::{execute, Params};
use pathlab_core::world::builtin;
use std::hint::black_box;
use std::time::{Duration, Instant};

fn one_run(c: &mut Criterion) {
    let hard = builtin("hard").unwrap();
    let params = Params::default();
    let r = execute(&hard, "psofs", 1, 0, &params, None).unwrap();
    let t = Instant::now();
    let n = 20;
    for i in 0..n {
        black_box(execute(&hard, "psofs", 1, i, &params, None).unwrap());
    }
    let per_run = t.elapsed().as_secs_f64() / f64::from(n);
    eprintln!(
        "psofs on hard: {:.1} s simulated in {:.1} ms: {:.0}x real time (mean of {n} runs)",
        r.sim_time_s,
        per_run * 1e3,
        r.sim_time_s / per_run
    );
    let mut g = c.benchmark_group("run");
    g.sample_size(30);
    g.bench_function("psofs_hard", |b| {
        b.iter(|| black_box(execute(&hard, "psofs", 1, 0, &params, None).unwrap()))
    });
    g.finish();
}

fn reproduce(c: &mut Criterion) {
    let exp = Experiment {
        worlds: ["easy", "medium", "hard"]
            .iter()
            .map(|n| builtin(n).unwrap())
            .collect(),
        planners: ["psofs", "psoa", "psod"]
            .iter()
            .map(|s| s.to_string())
            .collect(),
        runs: 20,
        seed: 1,
        seeds: Vec::new(),
        params: Params::default(),
    };
    let mut g = c.benchmark_group("reproduce");
    g.sample_size(10);
    g.measurement_time(Duration::from_secs(60));
    g.bench_function("180_runs_all_cores", |b| {
        b.iter(|| black_box(exp.run(0, |_| {}).unwrap()))
    });
    g.finish();
}

criterion_group!(benches, one_run, reproduce);
criterion_main!(benches);
