//! A* on the octile grid with a binary heap and the octile heuristic.
//!
//! Ties on f are broken toward larger g (deeper nodes), which on grids with many
//! equal-cost paths saves most of the expansions a plain f-ordering makes. Stale heap
//! entries are skipped on pop rather than decreased in place.

use super::{check_endpoint, key, reconstruct, Search, SearchError, NONE};
use crate::grid::{octile, Cell, Grid};
use std::cmp::Reverse;
use std::collections::BinaryHeap;

/// Finds an optimal path with A*.
pub fn astar(grid: &Grid, start: Cell, goal: Cell) -> Result<Search, SearchError> {
    let s = check_endpoint(grid, "start", start)?;
    let t = check_endpoint(grid, "goal", goal)?;
    let n = grid.width() * grid.height();
    let mut g = vec![f64::INFINITY; n];
    let mut parent = vec![NONE; n];
    let mut closed = vec![false; n];
    // (f, u64::MAX - g, node): min-f first, then max-g.
    let mut open = BinaryHeap::new();
    g[s] = 0.0;
    open.push(Reverse((key(octile(start, goal)), u64::MAX, s as u32)));
    let mut expanded = 0;
    while let Some(Reverse((_, _, u))) = open.pop() {
        let u = u as usize;
        if closed[u] {
            continue;
        }
        closed[u] = true;
        expanded += 1;
        if u == t {
            return Ok(Search {
                path: Some(reconstruct(grid, &parent, s, t, g[t])),
                expanded,
            });
        }
        let gu = g[u];
        grid.for_each_successor(u, |v, cell, cost| {
            let gv = gu + cost;
            if gv < g[v] {
                g[v] = gv;
                parent[v] = u as u32;
                let f = gv + octile(cell, goal);
                open.push(Reverse((key(f), u64::MAX - key(gv), v as u32)));
            }
        });
    }
    Ok(Search {
        path: None,
        expanded,
    })
}
