//! Our searches against the `pathfinding` crate's, on random grids: same optimal
//! cost, every time.

use pathfinding::prelude::{astar as pf_astar, dijkstra};
use pathlab_core::grid::{Cell, Grid};
use pathlab_core::search::{fringe_search_with_slack, Algorithm};
use proptest::prelude::*;

/// Integer costs for the peer (it needs `Ord`): 1e6 per unit, √2 rounded.
const SCALE: f64 = 1e6;

fn peer_cost(grid: &Grid, start: Cell, goal: Cell) -> Option<f64> {
    let succ = |c: &Cell| {
        let mut v = vec![];
        grid.for_each_successor(grid.index(*c), |_, n, cost| {
            v.push((n, (cost * SCALE).round() as u64))
        });
        v
    };
    let a = pf_astar(
        &start,
        succ,
        |c| (pathlab_core::grid::octile(*c, goal) * SCALE).floor() as u64 / 2,
        |c| *c == goal,
    )
    .map(|(_, c)| c as f64 / SCALE);
    let d = dijkstra(&start, succ, |c| *c == goal).map(|(_, c)| c as f64 / SCALE);
    assert_eq!(a, d, "the peer disagrees with itself");
    a
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]
    #[test]
    fn same_costs_as_pathfinding(
        w in 2usize..24,
        h in 2usize..24,
        density in 0u32..45,
        seed in any::<u64>(),
    ) {
        let mut grid = Grid::empty(w, h);
        let mut s = seed | 1;
        for y in 0..h as u32 {
            for x in 0..w as u32 {
                s ^= s << 13; s ^= s >> 7; s ^= s << 17;
                if (s % 100) < u64::from(density) {
                    grid.set_blocked(Cell::new(x, y), true);
                }
            }
        }
        let (start, goal) = (Cell::new(0, 0), Cell::new(w as u32 - 1, h as u32 - 1));
        grid.set_blocked(start, false);
        grid.set_blocked(goal, false);
        let peer = peer_cost(&grid, start, goal);
        for slack in [0.0, 0.1, 1.0, 3.0] {
            let ours = fringe_search_with_slack(&grid, start, goal, slack).unwrap().path.map(|p| p.cost);
            match (ours, peer) {
                (Some(a), Some(b)) => prop_assert!((a - b).abs() < 1e-4, "fringe slack {slack}: {a} vs {b}"),
                (None, None) => {}
                (a, b) => prop_assert!(false, "fringe slack {slack}: {a:?} vs peer {b:?}"),
            }
        }
        for algo in Algorithm::ALL {
            let ours = algo.run(&grid, start, goal).unwrap().path.map(|p| p.cost);
            match (ours, peer) {
                (Some(a), Some(b)) => prop_assert!((a - b).abs() < 1e-4, "{algo}: {a} vs {b}"),
                (None, None) => {}
                (a, b) => prop_assert!(false, "{algo}: {a:?} vs peer {b:?}"),
            }
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(512))]
    /// D* Lite, repairing after each batch of changes while the robot walks its
    /// path, always agrees with a fresh A* on the current map from the current cell.
    #[test]
    fn dstar_lite_repairs_match_fresh_astar(
        seed in any::<u64>(),
        rounds in 1usize..8,
        big in any::<bool>(),
    ) {
        use pathlab_core::search::{astar, DStarLite};
        let (w, h) = if big { (40u32, 30u32) } else { (16u32, 12u32) };
        let mut s = seed | 1;
        let mut rnd = move |m: u64| { s ^= s << 13; s ^= s >> 7; s ^= s << 17; s % m };
        let mut grid = Grid::empty(w as usize, h as usize);
        for y in 0..h { for x in 0..w { if rnd(100) < 25 { grid.set_blocked(Cell::new(x, y), true); } } }
        let (start, goal) = (Cell::new(0, 0), Cell::new(w - 1, h - 1));
        grid.set_blocked(start, false);
        grid.set_blocked(goal, false);
        let mut d = DStarLite::new(grid.clone(), start, goal).unwrap();
        let mut here = start;
        for _ in 0..rounds {
            let r = d.compute();
            let fresh = astar(&grid, here, goal).unwrap();
            match (&r.path, &fresh.path) {
                (Some(a), Some(b)) => {
                    prop_assert!((a.cost - b.cost).abs() < 1e-9, "{} vs {}", a.cost, b.cost);
                    prop_assert_eq!(grid.path_cost(&a.cells).map(|c| (c - a.cost).abs() < 1e-9), Some(true));
                    // Walk a few cells along the path.
                    let step = if big { 15 } else { 4 };
                    here = a.cells[a.cells.len().min(step) - 1];
                    d.set_start(here).unwrap();
                }
                (None, None) => break,
                (a, b) => prop_assert!(false, "D* Lite {:?} vs A* {:?}", a.is_some(), b.is_some()),
            }
            // Toggle a few cells, never the robot's or the goal's.
            let mut changes = vec![];
            for _ in 0..1 + rnd(if big { 120 } else { 6 }) {
                let c = Cell::new(rnd(u64::from(w)) as u32, rnd(u64::from(h)) as u32);
                if c != here && c != goal {
                    let blocked = !grid.is_blocked(c);
                    grid.set_blocked(c, blocked);
                    changes.push((c, blocked));
                }
            }
            d.update_cells(&changes);
        }
    }
}
