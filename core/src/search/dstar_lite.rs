//! D* Lite (Koenig and Likhachev, 2002), the optimised version: an incremental
//! search from the goal back to the robot, which repairs its previous solution when
//! cells change instead of searching again.
//!
//! Keys are `[min(g, rhs) + h(start, s) + km, min(g, rhs)]`; `km` grows by
//! `h(last, start)` each time the robot moves so that old keys stay valid lower
//! bounds. The priority queue is a binary heap with lazy deletion: each cell
//! counts its enqueues, an entry carries the count it was pushed with, and an entry
//! whose cell has been queued again (or taken out) since is stale and dropped.
//!
//! Costs are exact integers (fixed point, 10⁹ per cell, √2 rounded): D* Lite's
//! termination and ordering rest on ties between keys (a cell on the robot's
//! shortest path has exactly the robot's first key component), and floating-point
//! sums of 1 and √2 break such ties by an ulp either way, leaving stale g values on
//! the path. The rounding of √2 cannot change which path is optimal for paths under
//! ~10⁵ moves (distinct a + b√2 differ by far more than the accumulated rounding),
//! and reported costs are recomputed in floating point along the path.
//!
//! Edge costs follow [`Grid`]: when cell `x` changes, every edge that changes cost
//! joins two cells of `{x} ∪ neighbours(x)` (a diagonal edge past `x` joins two of
//! its neighbours), so only those cells' `rhs` are recomputed.

use super::{check_endpoint, GridPath, Search, SearchError};
use crate::grid::{Cell, Grid, MOVES};
use std::cmp::Reverse;
use std::collections::BinaryHeap;

type Key = (u64, u64);

/// Fixed-point cost of a straight move.
const STRAIGHT: u64 = 1_000_000_000;
/// Fixed-point cost of a diagonal move (√2, rounded).
const DIAGONAL: u64 = 1_414_213_562;
/// No path.
const INF: u64 = u64::MAX;

/// Fixed-point cost of a legal move whose floating-point cost is `c`.
#[inline]
fn fixed(c: f64) -> u64 {
    if c == 1.0 {
        STRAIGHT
    } else {
        DIAGONAL
    }
}

/// The octile distance in fixed point: exact for these move costs, so admissible
/// and consistent without rounding.
#[inline]
fn octile_fixed(a: Cell, b: Cell) -> u64 {
    let dx = u64::from(a.x.abs_diff(b.x));
    let dy = u64::from(a.y.abs_diff(b.y));
    let (lo, hi) = if dx < dy { (dx, dy) } else { (dy, dx) };
    (hi - lo) * STRAIGHT + lo * DIAGONAL
}

/// An incremental D* Lite planner that owns its map.
#[derive(Clone, Debug)]
pub struct DStarLite {
    grid: Grid,
    start: usize,
    goal: usize,
    last: usize,
    km: u64,
    g: Vec<u64>,
    rhs: Vec<u64>,
    /// Whether a cell is in the queue.
    queued: Vec<bool>,
    /// How often each cell has been pushed: only its latest entry is live.
    pushes: Vec<u32>,
    /// Cells in the queue (live heap entries).
    live: usize,
    heap: BinaryHeap<Reverse<(Key, u32, u32)>>,
    /// Per cell, the last `update_cells` call that touched it (deduplication).
    mark: Vec<u32>,
    epoch: u32,
}

impl DStarLite {
    /// Sets up a search on `grid` from `start` to `goal`; nothing is expanded until
    /// [`compute`](Self::compute).
    pub fn new(grid: Grid, start: Cell, goal: Cell) -> Result<DStarLite, SearchError> {
        let s = check_endpoint(&grid, "start", start)?;
        let t = check_endpoint(&grid, "goal", goal)?;
        let n = grid.width() * grid.height();
        let mut d = DStarLite {
            grid,
            start: s,
            goal: t,
            last: s,
            km: 0,
            g: vec![INF; n],
            rhs: vec![INF; n],
            queued: vec![false; n],
            pushes: vec![0; n],
            live: 0,
            heap: BinaryHeap::new(),
            mark: vec![0; n],
            epoch: 0,
        };
        d.rhs[t] = 0;
        let k = d.calculate_key(t);
        d.enqueue(t, k);
        Ok(d)
    }

    /// The planner's current map.
    pub fn grid(&self) -> &Grid {
        &self.grid
    }

    /// The robot's current cell.
    pub fn start(&self) -> Cell {
        self.grid.cell(self.start)
    }

    #[inline]
    fn h(&self, a: usize, b: usize) -> u64 {
        octile_fixed(self.grid.cell(a), self.grid.cell(b))
    }

    fn calculate_key(&self, s: usize) -> Key {
        let m = self.g[s].min(self.rhs[s]);
        (
            m.saturating_add(self.h(self.start, s))
                .saturating_add(self.km),
            m,
        )
    }

    fn enqueue(&mut self, s: usize, k: Key) {
        if !self.queued[s] {
            self.queued[s] = true;
            self.live += 1;
        }
        self.pushes[s] = self.pushes[s].wrapping_add(1);
        self.heap.push(Reverse((k, s as u32, self.pushes[s])));
        // Stale entries pile up (every re-queue leaves one behind, and entries
        // keyed above the robot's may never be popped). Dropping them changes no
        // pop: live entries are all distinct, so their order is fixed by the set.
        if self.heap.len() > 4 * self.live + 4096 {
            let (queued, pushes) = (&self.queued, &self.pushes);
            self.heap
                .retain(|Reverse((_, c, n))| queued[*c as usize] && pushes[*c as usize] == *n);
        }
    }

    fn dequeue(&mut self, s: usize) {
        if self.queued[s] {
            self.queued[s] = false;
            self.live -= 1;
        }
    }

    /// Drops stale entries and returns the smallest live key.
    fn top_key(&mut self) -> Option<Key> {
        while let Some(&Reverse((k, s, n))) = self.heap.peek() {
            if self.queued[s as usize] && self.pushes[s as usize] == n {
                return Some(k);
            }
            self.heap.pop();
        }
        None
    }

    /// The best `c(u, s') + g(s')` over u's successors.
    fn best_successor_value(&self, u: usize) -> u64 {
        if self.grid.is_blocked(self.grid.cell(u)) {
            return INF;
        }
        let mut best = INF;
        self.grid.for_each_successor(u, |v, _, c| {
            best = best.min(fixed(c).saturating_add(self.g[v]))
        });
        best
    }

    fn update_vertex(&mut self, u: usize) {
        if u != self.goal {
            self.rhs[u] = self.best_successor_value(u);
        }
        self.dequeue(u);
        if self.g[u] != self.rhs[u] {
            let k = self.calculate_key(u);
            self.enqueue(u, k);
        }
    }

    /// All on-grid neighbours of `u`, legal moves or not (a superset of its
    /// predecessors, for when u's own cell has just become blocked).
    fn neighbours(&self, u: usize) -> impl Iterator<Item = usize> + '_ {
        let c = self.grid.cell(u);
        MOVES.iter().filter_map(move |&(dx, dy, _)| {
            let (x, y) = (c.x as i64 + dx as i64, c.y as i64 + dy as i64);
            let n = Cell::new(x.try_into().ok()?, y.try_into().ok()?);
            self.grid.contains(n).then(|| self.grid.index(n))
        })
    }

    /// Brings g and rhs up to date for the current start; returns the expansions.
    fn compute_shortest_path(&mut self) -> usize {
        let mut expanded = 0;
        while let Some(top) = self.top_key() {
            let start_key = self.calculate_key(self.start);
            if top >= start_key && self.rhs[self.start] == self.g[self.start] {
                break;
            }
            let Some(Reverse((k_old, u, _))) = self.heap.pop() else {
                break;
            };
            let u = u as usize;
            let k_new = self.calculate_key(u);
            if k_old < k_new {
                self.enqueue(u, k_new);
                continue;
            }
            self.dequeue(u);
            expanded += 1;
            if self.g[u] > self.rhs[u] {
                self.g[u] = self.rhs[u];
                let mut preds = [0usize; 8];
                let mut n = 0;
                self.grid.for_each_successor(u, |v, _, _| {
                    preds[n] = v;
                    n += 1;
                });
                for &p in &preds[..n] {
                    self.update_vertex(p);
                }
            } else {
                self.g[u] = INF;
                let preds: Vec<usize> = self.neighbours(u).collect();
                for p in preds {
                    self.update_vertex(p);
                }
                self.update_vertex(u);
            }
        }
        expanded
    }

    /// Plans (or repairs the plan) from the current start; `expanded` counts only
    /// this call's expansions.
    pub fn compute(&mut self) -> Search {
        let expanded = self.compute_shortest_path();
        Search {
            path: self.extract_path(),
            expanded,
        }
    }

    /// Follows the cheapest successor from the start to the goal.
    fn extract_path(&self) -> Option<GridPath> {
        if self.g[self.start] == INF {
            return None;
        }
        let mut cells = vec![self.grid.cell(self.start)];
        let mut cost = 0.0;
        let mut u = self.start;
        while u != self.goal {
            let mut best = (INF, 0.0, usize::MAX);
            self.grid.for_each_successor(u, |v, _, c| {
                let total = fixed(c).saturating_add(self.g[v]);
                if total < best.0 {
                    best = (total, c, v);
                }
            });
            if best.0 == INF || cells.len() > self.g.len() {
                return None;
            }
            cost += best.1;
            u = best.2;
            cells.push(self.grid.cell(u));
        }
        Some(GridPath { cells, cost })
    }

    /// Moves the robot to `start` (it need not be adjacent); the next
    /// [`compute`](Self::compute) plans from there.
    pub fn set_start(&mut self, start: Cell) -> Result<(), SearchError> {
        let s = check_endpoint(&self.grid, "start", start)?;
        self.km = self.km.saturating_add(self.h(self.last, s));
        self.last = s;
        self.start = s;
        Ok(())
    }

    /// Applies cell changes `(cell, blocked)`; cells off the grid or unchanged are
    /// ignored. Returns how many cells changed. Call [`compute`](Self::compute) next.
    pub fn update_cells(&mut self, changes: &[(Cell, bool)]) -> usize {
        let mut touched = Vec::new();
        let mut changed = 0;
        self.epoch = self.epoch.wrapping_add(1);
        if self.epoch == 0 {
            self.mark.iter_mut().for_each(|m| *m = 0);
            self.epoch = 1;
        }
        for &(c, blocked) in changes {
            if self.grid.set_blocked(c, blocked) {
                changed += 1;
                let i = self.grid.index(c);
                let mut near = [0usize; 9];
                let mut k = 0;
                for u in std::iter::once(i).chain(self.neighbours(i)) {
                    near[k] = u;
                    k += 1;
                }
                for &u in &near[..k] {
                    if self.mark[u] != self.epoch {
                        self.mark[u] = self.epoch;
                        touched.push(u);
                    }
                }
            }
        }
        // The order does not matter: each update reads g values, which none changes.
        for u in touched {
            self.update_vertex(u);
        }
        changed
    }
}

/// Finds an optimal path with a fresh D* Lite search (the uniform signature).
pub fn dstar_lite(grid: &Grid, start: Cell, goal: Cell) -> Result<Search, SearchError> {
    Ok(DStarLite::new(grid.clone(), start, goal)?.compute())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::search::astar;

    #[test]
    fn repairs_instead_of_replanning() {
        // A 60x60 room with a wall across the middle, a gap at each end.
        let mut grid = Grid::empty(60, 60);
        for x in 3..57 {
            grid.set_blocked(Cell::new(x, 30), true);
        }
        let (start, goal) = (Cell::new(30, 2), Cell::new(30, 57));
        let mut d = DStarLite::new(grid.clone(), start, goal).unwrap();
        let first = d.compute();
        let fresh_cost = astar(&grid, start, goal).unwrap().path.unwrap().cost;
        assert!((first.path.as_ref().unwrap().cost - fresh_cost).abs() < 1e-9);

        // The robot walks four cells along its path and then sees a small new obstacle
        // right ahead of it.
        let path = first.path.unwrap().cells;
        let here = path[4];
        d.set_start(here).unwrap();
        let ahead = path[6];
        let changes: Vec<(Cell, bool)> = (0..3)
            .map(|k| (Cell::new(ahead.x - 1 + k, ahead.y), true))
            .collect();
        assert_eq!(d.update_cells(&changes), 3);
        let repaired = d.compute();
        for (c, b) in &changes {
            grid.set_blocked(*c, *b);
        }
        let fresh = astar(&grid, here, goal).unwrap();
        let fresh_dstar = dstar_lite(&grid, here, goal).unwrap();
        let (rc, fc) = (
            repaired.path.as_ref().unwrap().cost,
            fresh.path.unwrap().cost,
        );
        assert!((rc - fc).abs() < 1e-9, "repaired {rc} vs fresh {fc}");
        assert_eq!(grid.path_cost(&repaired.path.unwrap().cells), Some(rc));
        assert!(
            repaired.expanded * 5 < fresh_dstar.expanded && repaired.expanded * 5 < fresh.expanded,
            "repair expanded {}, fresh D* Lite {}, fresh A* {}",
            repaired.expanded,
            fresh_dstar.expanded,
            fresh.expanded
        );
    }

    #[test]
    fn unblocking_and_blocking_the_only_gap() {
        let mut grid = Grid::empty(9, 9);
        for x in 0..9 {
            grid.set_blocked(Cell::new(x, 4), x != 8);
        }
        let (s, t) = (Cell::new(0, 0), Cell::new(0, 8));
        let mut d = DStarLite::new(grid, s, t).unwrap();
        assert!(d.compute().path.is_some());
        d.update_cells(&[(Cell::new(8, 4), true)]);
        assert!(d.compute().path.is_none());
        d.update_cells(&[(Cell::new(0, 4), false)]);
        let p = d.compute().path.unwrap();
        assert!((p.cost - 8.0).abs() < 1e-9);
    }
}
