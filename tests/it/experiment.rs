//! The paper's experiment end to end: every planner on the three built-in worlds,
//! the quality bar, determinism across thread counts, and each way a run can end.

use crate::common;
use pathlab_core::experiment::Experiment;
use pathlab_core::geometry::OrientedBox;
use pathlab_core::run::{execute, Outcome, Params};
use pathlab_core::world::{builtin, Bounds, World};
use std::collections::BTreeMap;

fn worlds() -> Vec<World> {
    ["easy", "medium", "hard"]
        .iter()
        .map(|n| builtin(n).unwrap())
        .collect()
}

/// 20 runs of every planner on every built-in world (docs/experiment.md's experiment, all
/// planners): every run reaches the goal with a positive exact margin, and the
/// improved PSOFS keeps its mean length within 5% of the oracle at 0.3 m. The
/// faithful PSOFS's ratios are printed, not asserted: as the paper describes it,
/// it does not meet 5% on Easy (see docs/experiment.md).
#[test]
fn every_planner_reaches_every_goal_and_psofs_plus_is_near_the_oracle() {
    // Every planner but the two stacks, `dwa` (BARN's move_base) and `mppi`
    // (Nav2's MPPI in the DWA's place): they are the Jackal's, held to BARN's
    // worlds (core/tests/it/outside_data.rs, docs/barn.md), and stop at their
    // 0.25 m goal tolerance, looser than the Burger's 0.1 m (core/src/run.rs).
    let planners: Vec<String> = pathlab_core::planners::names()
        .filter(|p| !matches!(*p, "dwa" | "mppi"))
        .map(String::from)
        .collect();
    let exp = Experiment {
        worlds: worlds(),
        planners: planners.clone(),
        runs: 20,
        seed: 1,
        seeds: Vec::new(),
        params: Params::default(),
    };
    let runs = exp.run(0, |_| {}).unwrap();
    assert_eq!(runs.len(), 3 * planners.len() * 20);
    let oracle: Vec<f64> = exp
        .oracle_lengths()
        .into_iter()
        .map(Option::unwrap)
        .collect();
    let mut ratios: BTreeMap<(String, String), f64> = BTreeMap::new();
    for (wi, w) in exp.worlds.iter().enumerate() {
        for p in &planners {
            let group: Vec<_> = runs
                .iter()
                .filter(|r| r.world == w.name && &r.planner == p)
                .collect();
            for r in &group {
                assert_eq!(
                    r.outcome,
                    Outcome::Reached,
                    "{} {} run {}",
                    w.name,
                    p,
                    r.run_index
                );
                let margin = r.exact.unwrap().margin;
                assert!(
                    margin > 0.0,
                    "{} {} run {}: margin {margin}",
                    w.name,
                    p,
                    r.run_index
                );
                assert!(r.trajectory_exact.unwrap().margin > 0.0);
            }
            let mean =
                group.iter().map(|r| r.paper.unwrap().length).sum::<f64>() / group.len() as f64;
            ratios.insert((w.name.clone(), p.clone()), mean / oracle[wi]);
        }
    }
    for ((w, p), ratio) in &ratios {
        eprintln!("{w} {p}: mean length / oracle = {ratio:.4}");
    }
    for w in ["easy", "medium", "hard"] {
        let r = ratios[&(w.to_string(), "psofs+".to_string())];
        assert!(r <= 1.05, "psofs+ on {w}: mean length {r:.4} x the oracle");
    }
}

fn reproduce(threads: &str) -> String {
    let out = common::pathlab_output(&[
        "reproduce",
        "--runs",
        "5",
        "--json",
        "--no-timing",
        "--threads",
        threads,
    ]);
    String::from_utf8(out).unwrap()
}

#[test]
fn reproduce_is_identical_on_one_and_two_threads() {
    let one = reproduce("1");
    let two = reproduce("2");
    assert_eq!(one, two);
    let doc: serde_json::Value = serde_json::from_str(&one).unwrap();
    assert_eq!(doc["runs"].as_array().unwrap().len(), 45);
    assert!(doc["runs"][0].get("trajectory").is_none());
    assert_eq!(doc["pareto"]["paper"].as_array().unwrap().len(), 9);
    assert_eq!(doc["ttests"]["exact"]["rows"].as_array().unwrap().len(), 18);
    // The same comparisons beyond the t-tests, and a success row per planner.
    assert_eq!(doc["stats"]["exact"]["rows"].as_array().unwrap().len(), 18);
    assert_eq!(
        doc["stats"]["paper"]["success"].as_array().unwrap().len(),
        9
    );
}

#[test]
fn the_same_run_twice_is_the_same_run() {
    let w = builtin("medium").unwrap();
    let p = Params::default();
    let mut a = execute(&w, "psod", 9, 3, &p, None).unwrap();
    let mut b = execute(&w, "psod", 9, 3, &p, None).unwrap();
    a.wall_ms = 0.0;
    b.wall_ms = 0.0;
    assert_eq!(
        serde_json::to_string(&a).unwrap(),
        serde_json::to_string(&b).unwrap()
    );
    let c = execute(&w, "psod", 9, 4, &p, None).unwrap();
    assert_ne!(
        a.path, c.path,
        "a different run index draws different numbers"
    );
}

fn params(f: impl FnOnce(&mut Params)) -> Params {
    let mut p = Params::default();
    f(&mut p);
    p
}

#[test]
fn each_ending() {
    let easy = builtin("easy").unwrap();
    // An oracle that keeps only 5 cm from the boxes drives the 10.5 cm robot into one.
    let p = params(|p| p.planner.oracle_clearance = 0.05);
    assert_eq!(
        execute(&easy, "oracle", 1, 0, &p, None).unwrap().outcome,
        Outcome::Collision
    );
    // Not enough time.
    let p = params(|p| p.sim.time_limit = 5.0);
    let r = execute(&easy, "astar", 1, 0, &p, None).unwrap();
    assert_eq!(r.outcome, Outcome::Timeout);
    assert!((r.sim_time_s - 5.0).abs() < 0.06);
    // Turning on the spot at the start takes longer than the allowed stall.
    let p = params(|p| p.sim.stuck_time = 0.2);
    let world = World {
        goal: [-4.5, 4.5],
        ..easy.clone()
    };
    let r = execute(&world, "astar", 1, 0, &p, None).unwrap();
    assert_eq!(r.outcome, Outcome::Stuck);
    // A goal walled in on every side: once the robot has seen the walls, no path.
    let ring = |c: [f64; 2]| {
        vec![
            OrientedBox::axis_aligned([c[0], c[1] + 0.6], [1.4, 0.2]).into(),
            OrientedBox::axis_aligned([c[0], c[1] - 0.6], [1.4, 0.2]).into(),
            OrientedBox::axis_aligned([c[0] + 0.6, c[1]], [0.2, 1.4]).into(),
            OrientedBox::axis_aligned([c[0] - 0.6, c[1]], [0.2, 1.4]).into(),
        ]
    };
    let closed = World {
        name: "closed".into(),
        bounds: Bounds {
            min: [0.0, 0.0],
            max: [6.0, 4.0],
        },
        start: [1.0, 2.0],
        goal: [4.5, 2.0],
        obstacles: vec![],
        walls: ring([4.5, 2.0]),
        reference_path: vec![],
    };
    for planner in ["astar", "psofs", "psod"] {
        let r = execute(&closed, planner, 1, 0, &Params::default(), None).unwrap();
        assert_eq!(r.outcome, Outcome::NoPath, "{planner}");
        assert!(r.exact.unwrap().margin > 0.0);
    }
}

#[test]
fn bad_parameters_and_planners_are_errors() {
    let easy = builtin("easy").unwrap();
    let e = execute(&easy, "rrt", 1, 0, &Params::default(), None).unwrap_err();
    assert!(e.to_string().contains("unknown planner \"rrt\""), "{e}");
    let e = execute(&easy, "psofs", 1, 0, &params(|p| p.sim.dt = 0.0), None).unwrap_err();
    assert!(e.to_string().contains("sim.dt"), "{e}");
    let e = execute(
        &easy,
        "psofs",
        1,
        0,
        &params(|p| p.planner.population = 0),
        None,
    )
    .unwrap_err();
    assert!(e.to_string().contains("planner.population"), "{e}");
    let huge = World {
        bounds: Bounds {
            min: [-5.0, -5.0],
            max: [5000.0, 5000.0],
        },
        ..easy.clone()
    };
    let e = execute(&huge, "psofs", 1, 0, &Params::default(), None).unwrap_err();
    assert!(e.to_string().contains("the limit is 4000000"), "{e}");
    let exp = Experiment {
        worlds: vec![easy.clone()],
        planners: vec!["psofs".into()],
        runs: u32::MAX,
        seed: 1,
        seeds: Vec::new(),
        params: Params::default(),
    };
    assert!(exp
        .validate()
        .unwrap_err()
        .to_string()
        .contains("the limit is 1000000"));
    let bad: Result<Params, _> = serde_json::from_str(r#"{"sim": {"speed": 1}}"#);
    assert!(bad.unwrap_err().to_string().contains("speed"));
}

/// Several seeds: run `k * runs + i` is run `i` of an experiment with `seeds[k]`
/// alone (only its index differs), and the stability table tallies the verdict
/// each single-seed experiment gives on its own.
#[test]
fn several_seeds_repeat_the_single_seed_experiments() {
    use pathlab_core::comparison::stats;
    use pathlab_core::experiment::MetricSet;
    let single = |seed: u64| Experiment {
        worlds: vec![builtin("easy").unwrap()],
        planners: vec!["psofs".into(), "psoa".into()],
        runs: 3,
        seed,
        seeds: Vec::new(),
        params: Params::default(),
    };
    let seeds = vec![5, 2, 9];
    let many = Experiment {
        seeds: seeds.clone(),
        ..single(1)
    };
    assert_eq!(many.total_runs(), 18);
    let pooled = many.run(2, |_| {}).unwrap();
    assert_eq!(pooled.len(), 18);
    let mut alone = Vec::new();
    for (k, &seed) in seeds.iter().enumerate() {
        let runs = single(seed).run(1, |_| {}).unwrap();
        for r in &runs {
            let mut expected = r.clone();
            expected.run_index = k as u32 * 3 + r.run_index;
            let got = pooled
                .iter()
                .find(|p| p.planner == r.planner && p.run_index == expected.run_index)
                .unwrap();
            expected.wall_ms = got.wall_ms;
            assert_eq!(
                got, &expected,
                "seed {seed} {} run {}",
                r.planner, r.run_index
            );
        }
        alone.push((seed, runs));
    }
    for set in [MetricSet::Paper, MetricSet::Exact] {
        let table = stats(&pooled, set, "psofs");
        assert_eq!(table.stability.len(), table.rows.len());
        for (row, st) in table.rows.iter().zip(&table.stability) {
            assert_eq!(
                (&st.world, st.metric, &st.opponent),
                (&row.world, row.metric, &row.opponent)
            );
            assert_eq!(st.pooled, row.verdict);
            // Tally the single-seed experiments' own verdicts.
            let verdicts: Vec<String> = alone
                .iter()
                .map(|(_, runs)| {
                    stats(runs, set, "psofs")
                        .rows
                        .into_iter()
                        .find(|r| r.metric == row.metric && r.opponent == row.opponent)
                        .unwrap()
                        .verdict
                })
                .collect();
            let holds = verdicts.iter().filter(|v| **v == row.verdict).count();
            assert_eq!(st.pooled_fraction, holds as f64 / 3.0, "{st:?}");
            let way = |v: &str| {
                ["no practical", "(better)", "(worse)"]
                    .iter()
                    .position(|w| v.contains(w))
            };
            let same = verdicts
                .iter()
                .filter(|v| way(v) == way(&row.verdict))
                .count();
            assert!(
                (st.same_direction_fraction - same as f64 / 3.0).abs() < 1e-12,
                "{st:?}"
            );
            let total: usize = st.verdicts.iter().map(|v| v.seeds.len()).sum();
            assert_eq!(total, 3);
            for v in &st.verdicts {
                let expected: Vec<u64> = alone
                    .iter()
                    .zip(&verdicts)
                    .filter(|(_, w)| **w == v.verdict)
                    .map(|((s, _), _)| *s)
                    .collect();
                assert_eq!(v.seeds, expected, "{v:?}");
            }
        }
        // One seed: no stability table.
        assert!(stats(&alone[0].1, set, "psofs").stability.is_empty());
    }
    // Seeds are checked: a repeated one is named.
    let twice = Experiment {
        seeds: vec![1, 4, 1],
        ..single(1)
    };
    assert_eq!(
        twice.validate().unwrap_err().to_string(),
        "seeds[2] 1 is listed twice"
    );
    // So are worlds and planners, by the experiment itself (the CLI and the API
    // refuse them alike).
    let planners = Experiment {
        planners: vec!["psofs".into(), "astar".into(), "psofs".into()],
        ..single(1)
    };
    assert_eq!(
        planners.validate().unwrap_err().to_string(),
        "planners[2] \"psofs\" is listed twice"
    );
    let mut worlds = single(1);
    worlds.worlds.push(worlds.worlds[0].clone());
    let e = worlds.validate().unwrap_err().to_string();
    assert!(
        e.starts_with("worlds[1] \"") && e.ends_with("is listed twice"),
        "{e}"
    );
}
