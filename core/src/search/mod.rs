//! Optimal grid searches on a [`Grid`]: one algorithm per file, one signature.
//!
//! Every search is `fn(&Grid, start: Cell, goal: Cell) -> Result<Search, SearchError>`:
//! an error when an endpoint is off the grid or blocked, otherwise the optimal path
//! (or `None` when the goal is unreachable) and how many nodes were expanded.
//! [`Algorithm`] names them for the CLI and the planners.
//!
//! ```
//! use pathlab_core::grid::{Cell, Grid};
//! use pathlab_core::search::{astar, fringe_search};
//!
//! let mut grid = Grid::empty(5, 5);
//! for y in 0..4 {
//!     grid.set_blocked(Cell::new(2, y), true); // a wall with a gap at the bottom row
//! }
//! let a = astar(&grid, Cell::new(0, 0), Cell::new(4, 0)).unwrap();
//! let f = fringe_search(&grid, Cell::new(0, 0), Cell::new(4, 0)).unwrap();
//! let cost = a.path.as_ref().unwrap().cost;
//! // Down to the gap without cutting its corners, through it, and back up.
//! assert!((cost - (8.0 + 2.0 * 2f64.sqrt())).abs() < 1e-9);
//! assert_eq!(f.path.unwrap().cost, cost);
//! ```

mod astar;
mod dstar_lite;
mod fringe;
mod jps;

pub use astar::astar;
pub use dstar_lite::{dstar_lite, DStarLite};
pub use fringe::{fringe_search, fringe_search_with_slack, DEFAULT_SLACK as FRINGE_DEFAULT_SLACK};
pub use jps::jps;

use crate::grid::{Cell, Grid};
use serde::Serialize;
use std::fmt;
use std::str::FromStr;

/// Marks "no cell" in parent and link arrays.
pub(crate) const NONE: u32 = u32::MAX;

/// A path of grid cells from start to goal, both included.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct GridPath {
    /// The cells, start first.
    pub cells: Vec<Cell>,
    /// Octile cost of the path.
    pub cost: f64,
}

/// What a search found.
#[derive(Clone, Debug, PartialEq)]
pub struct Search {
    /// The optimal path, or `None` when the goal cannot be reached.
    pub path: Option<GridPath>,
    /// Nodes expanded (successors generated) by this search.
    pub expanded: usize,
}

/// An endpoint the search cannot start from or aim at.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum SearchError {
    /// The cell lies outside the grid.
    #[error("{which} ({}, {}) is outside the {width}x{height} grid", cell.x, cell.y)]
    OffGrid {
        /// `start` or `goal`.
        which: &'static str,
        /// The cell asked for.
        cell: Cell,
        /// Grid columns.
        width: usize,
        /// Grid rows.
        height: usize,
    },
    /// The cell is blocked.
    #[error("{which} ({}, {}) is a blocked cell", cell.x, cell.y)]
    Blocked {
        /// `start` or `goal`.
        which: &'static str,
        /// The cell asked for.
        cell: Cell,
    },
}

pub(crate) fn check_endpoint(
    grid: &Grid,
    which: &'static str,
    cell: Cell,
) -> Result<usize, SearchError> {
    if !grid.contains(cell) {
        return Err(SearchError::OffGrid {
            which,
            cell,
            width: grid.width(),
            height: grid.height(),
        });
    }
    if grid.is_blocked(cell) {
        return Err(SearchError::Blocked { which, cell });
    }
    Ok(grid.index(cell))
}

/// Walks parent links back from `goal` to `start`.
pub(crate) fn reconstruct(
    grid: &Grid,
    parent: &[u32],
    start: usize,
    goal: usize,
    cost: f64,
) -> GridPath {
    let mut cells = vec![grid.cell(goal)];
    let mut i = goal;
    while i != start {
        i = parent[i] as usize;
        cells.push(grid.cell(i));
    }
    cells.reverse();
    GridPath { cells, cost }
}

/// Order-preserving key of a non-negative f64 (its bit pattern), for integer heaps.
#[inline]
pub(crate) fn key(v: f64) -> u64 {
    debug_assert!(v >= 0.0);
    v.to_bits()
}

/// The grid searches, by name: the registry the CLI and planners choose from.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Algorithm {
    /// A* with a binary heap ([`astar`]).
    AStar,
    /// Fringe Search ([`fringe_search`]).
    Fringe,
    /// D* Lite, run from scratch ([`dstar_lite`]).
    DStarLite,
    /// Jump Point Search ([`jps`]).
    Jps,
}

impl Algorithm {
    /// Every algorithm, in a stable order.
    pub const ALL: [Algorithm; 4] = [
        Algorithm::AStar,
        Algorithm::Fringe,
        Algorithm::DStarLite,
        Algorithm::Jps,
    ];

    /// The algorithm's command-line name.
    pub fn name(self) -> &'static str {
        match self {
            Algorithm::AStar => "astar",
            Algorithm::Fringe => "fringe",
            Algorithm::DStarLite => "dstar-lite",
            Algorithm::Jps => "jps",
        }
    }

    /// Runs the search.
    pub fn run(self, grid: &Grid, start: Cell, goal: Cell) -> Result<Search, SearchError> {
        match self {
            Algorithm::AStar => astar(grid, start, goal),
            Algorithm::Fringe => fringe_search(grid, start, goal),
            Algorithm::DStarLite => dstar_lite(grid, start, goal),
            Algorithm::Jps => jps(grid, start, goal),
        }
    }
}

impl fmt::Display for Algorithm {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for Algorithm {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Algorithm::ALL
            .into_iter()
            .find(|a| a.name() == s)
            .ok_or_else(|| {
                format!("unknown algorithm {s:?}; expected astar, fringe, dstar-lite or jps")
            })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A `w` x `h` grid blocked where a seeded draw falls under `density` (%):
    /// the searches' tests share it.
    pub(super) fn scattered_at(w: usize, h: usize, density: u64, seed: u64) -> Grid {
        let mut g = Grid::empty(w, h);
        let mut s = seed;
        for y in 0..h as u32 {
            for x in 0..w as u32 {
                s = s
                    .wrapping_mul(6364136223846793005)
                    .wrapping_add(1442695040888963407);
                g.set_blocked(Cell::new(x, y), (s >> 33) % 100 < density);
            }
        }
        g
    }

    /// A grid with a deterministic scatter of blocked cells (30%), its corners free.
    fn scattered(w: usize, h: usize, seed: u64) -> Grid {
        let mut g = scattered_at(w, h, 30, seed);
        g.set_blocked(Cell::new(0, 0), false);
        g.set_blocked(Cell::new(w as u32 - 1, h as u32 - 1), false);
        g
    }

    #[test]
    fn all_algorithms_agree_and_paths_are_legal() {
        for seed in 0..20 {
            let g = scattered(30, 20, seed);
            let (s, t) = (Cell::new(0, 0), Cell::new(29, 19));
            let results: Vec<Search> = Algorithm::ALL
                .iter()
                .map(|a| a.run(&g, s, t).unwrap())
                .collect();
            let costs: Vec<Option<f64>> = results
                .iter()
                .map(|r| r.path.as_ref().map(|p| p.cost))
                .collect();
            for (a, c) in Algorithm::ALL.iter().zip(&costs) {
                match (c, costs[0]) {
                    (Some(c), Some(c0)) => {
                        assert!((c - c0).abs() < 1e-9, "{a} seed {seed}: {c} vs {c0}")
                    }
                    (None, None) => {}
                    _ => panic!("{a} seed {seed}: reachability differs"),
                }
            }
            for r in &results {
                if let Some(p) = &r.path {
                    assert_eq!(p.cells.first(), Some(&s));
                    assert_eq!(p.cells.last(), Some(&t));
                    let c = g.path_cost(&p.cells).expect("every step legal");
                    assert!((c - p.cost).abs() < 1e-9);
                }
            }
        }
    }

    #[test]
    fn endpoint_errors() {
        let mut g = Grid::empty(3, 3);
        g.set_blocked(Cell::new(1, 1), true);
        for a in Algorithm::ALL {
            let e = a.run(&g, Cell::new(5, 0), Cell::new(0, 0)).unwrap_err();
            assert_eq!(e.to_string(), "start (5, 0) is outside the 3x3 grid");
            let e = a.run(&g, Cell::new(0, 0), Cell::new(1, 1)).unwrap_err();
            assert_eq!(e.to_string(), "goal (1, 1) is a blocked cell");
            let same = a.run(&g, Cell::new(0, 0), Cell::new(0, 0)).unwrap();
            assert_eq!(same.path.unwrap().cost, 0.0);
        }
    }

    #[test]
    fn unreachable_goal_gives_no_path() {
        let mut g = Grid::empty(5, 5);
        for y in 0..5 {
            g.set_blocked(Cell::new(2, y), true);
        }
        for a in Algorithm::ALL {
            let r = a.run(&g, Cell::new(0, 0), Cell::new(4, 4)).unwrap();
            assert!(r.path.is_none(), "{a}");
        }
        assert_eq!("fringe".parse::<Algorithm>(), Ok(Algorithm::Fringe));
        assert!("dijkstra".parse::<Algorithm>().is_err());
    }
}
