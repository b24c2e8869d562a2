//! Jump Point Search (Harabor and Grastien, AAAI 2011) on the octile grid without
//! corner cutting: A* over *jump points* only.
//!
//! From a node reached in direction (dx, dy), JPS skips every cell an optimal path
//! could also reach without passing through it, and stops ("jumps") only where a
//! decision must be made: the goal, or a cell with a *forced* neighbour, one that
//! only a path through this cell reaches optimally. Because a diagonal move here
//! needs both side cells free, the rules are those of the no-corner-cutting variant:
//! - straight (dx, 0): stop at (x, y) if a side cell (x, y ± 1) is free while the
//!   cell behind it, (x − dx, y ± 1), is blocked (the path must turn round that
//!   corner here); likewise for (0, dy);
//! - diagonal (dx, dy): stop at (x, y) if a straight jump along x or along y from
//!   it finds a jump point; continue only while both side cells are free.
//!
//! The successors of a node are then the jump points found from its pruned
//! neighbours: after a straight move, ahead, the two sides, and the two forward
//! diagonals (where legal); after a diagonal move, its two straight components and
//! the diagonal. The cost between a node and its jump point is the octile distance
//! (they lie on one straight or diagonal line), so the search stays optimal; the
//! returned path fills in the cells between jump points, as the other searches'
//! paths hold every cell. `expanded` counts jump points expanded.

use super::{check_endpoint, key, GridPath, Search, SearchError, NONE};
use crate::grid::{octile, BlockedLines, Cell, Grid, Run};
use rustc_hash::FxHashMap as HashMap;
use std::cmp::Reverse;
use std::collections::BinaryHeap;

/// Finds an optimal path with Jump Point Search.
///
/// ```
/// use pathlab_core::grid::{Cell, Grid};
/// use pathlab_core::search::{astar, jps};
///
/// let mut grid = Grid::empty(40, 40);
/// for y in 0..39 {
///     grid.set_blocked(Cell::new(20, y), true); // a wall open at the top row
/// }
/// let (s, t) = (Cell::new(0, 0), Cell::new(39, 0));
/// let j = jps(&grid, s, t).unwrap();
/// let a = astar(&grid, s, t).unwrap();
/// // The same cost (summed per jump rather than per step, so equal to rounding).
/// assert!((j.path.as_ref().unwrap().cost - a.path.unwrap().cost).abs() < 1e-9);
/// assert!(j.expanded < a.expanded / 10); // a few jump points, not hundreds of cells
/// ```
pub fn jps(grid: &Grid, start: Cell, goal: Cell) -> Result<Search, SearchError> {
    search(grid, start, goal, grid.blocked_lines())
}

/// JPS whose straight runs read `lines` (or the mask cell by cell without).
fn search(
    grid: &Grid,
    start: Cell,
    goal: Cell,
    lines: Option<&BlockedLines>,
) -> Result<Search, SearchError> {
    let s = check_endpoint(grid, "start", start)?;
    let t = check_endpoint(grid, "goal", goal)?;
    // Only jump points get a record, so a map of them (not arrays over the whole
    // grid, which on a 2000 x 2000 map cost more to clear than the search).
    // (Keys are cell indices, so a plain multiplicative hash does.)
    let mut nodes: HashMap<u32, Record> = HashMap::default();
    nodes.insert(
        s as u32,
        Record {
            g: 0.0,
            parent: NONE,
            closed: false,
        },
    );
    let mut open = BinaryHeap::new();
    open.push(Reverse((key(octile(start, goal)), u64::MAX, s as u32)));
    let jumper = Jumper {
        grid,
        lines,
        w: grid.width() as i64,
        h: grid.height() as i64,
        goal: (goal.x as i64, goal.y as i64),
    };
    let mut expanded = 0;
    let mut directions = Vec::with_capacity(8);
    while let Some(Reverse((_, _, u))) = open.pop() {
        let record = nodes.get_mut(&u).expect("queued nodes have records");
        if record.closed {
            continue;
        }
        record.closed = true;
        let (g_u, parent) = (record.g, record.parent);
        expanded += 1;
        let u = u as usize;
        if u == t {
            return Ok(Search {
                path: Some(fill_in(grid, &nodes, s, t, g_u)),
                expanded,
            });
        }
        let here = grid.cell(u);
        let (x, y) = (here.x as i64, here.y as i64);
        directions.clear();
        match parent {
            NONE => jumper.all_directions(x, y, &mut directions),
            p => {
                let from = grid.cell(p as usize);
                let dx = (x - from.x as i64).signum();
                let dy = (y - from.y as i64).signum();
                jumper.pruned_directions(x, y, dx, dy, &mut directions);
            }
        }
        for &(dx, dy) in &directions {
            let Some((jx, jy)) = jumper.jump(x + dx, y + dy, dx, dy) else {
                continue;
            };
            let cell = Cell::new(jx as u32, jy as u32);
            let v = grid.index(cell) as u32;
            let gv = g_u + octile(here, cell);
            let r = nodes.entry(v).or_insert(Record {
                g: f64::INFINITY,
                parent: NONE,
                closed: false,
            });
            if !r.closed && gv < r.g {
                r.g = gv;
                r.parent = u as u32;
                let f = gv + octile(cell, goal);
                open.push(Reverse((key(f), u64::MAX - key(gv), v)));
            }
        }
    }
    Ok(Search {
        path: None,
        expanded,
    })
}

/// A jump point's search state.
struct Record {
    g: f64,
    parent: u32,
    closed: bool,
}

struct Jumper<'a> {
    grid: &'a Grid,
    /// The mask 64 cells a word, for the straight runs (`None`: cell by cell).
    lines: Option<&'a BlockedLines>,
    w: i64,
    h: i64,
    goal: (i64, i64),
}

impl Jumper<'_> {
    #[inline]
    fn free(&self, x: i64, y: i64) -> bool {
        x >= 0
            && y >= 0
            && x < self.w
            && y < self.h
            && !self.grid.is_blocked(Cell::new(x as u32, y as u32))
    }

    /// Every legal first move from the start.
    fn all_directions(&self, x: i64, y: i64, out: &mut Vec<(i64, i64)>) {
        for (dx, dy) in [(1, 0), (0, 1), (-1, 0), (0, -1)] {
            if self.free(x + dx, y + dy) {
                out.push((dx, dy));
            }
        }
        for (dx, dy) in [(1, 1), (-1, 1), (-1, -1), (1, -1)] {
            if self.free(x + dx, y) && self.free(x, y + dy) && self.free(x + dx, y + dy) {
                out.push((dx, dy));
            }
        }
    }

    /// The moves worth trying from (x, y) reached in direction (dx, dy).
    fn pruned_directions(&self, x: i64, y: i64, dx: i64, dy: i64, out: &mut Vec<(i64, i64)>) {
        if dx != 0 && dy != 0 {
            let along_x = self.free(x + dx, y);
            let along_y = self.free(x, y + dy);
            if along_x {
                out.push((dx, 0));
            }
            if along_y {
                out.push((0, dy));
            }
            if along_x && along_y && self.free(x + dx, y + dy) {
                out.push((dx, dy));
            }
        } else if dx != 0 {
            let ahead = self.free(x + dx, y);
            for side in [1, -1] {
                if self.free(x, y + side) {
                    out.push((0, side));
                    if ahead && self.free(x + dx, y + side) {
                        out.push((dx, side));
                    }
                }
            }
            if ahead {
                out.push((dx, 0));
            }
        } else {
            let ahead = self.free(x, y + dy);
            for side in [1, -1] {
                if self.free(x + side, y) {
                    out.push((side, 0));
                    if ahead && self.free(x + side, y + dy) {
                        out.push((side, dy));
                    }
                }
            }
            if ahead {
                out.push((0, dy));
            }
        }
    }

    /// Whether a straight jump from (x, y) (already one step along) finds a jump
    /// point: the goal or a cell with a forced neighbour.
    fn straight_finds(&self, x: i64, y: i64, dx: i64, dy: i64) -> bool {
        self.straight(x, y, dx, dy).is_some()
    }

    /// The straight jump from (x, y) in (dx, 0) or (0, dy): the first jump point, or
    /// `None` at a blocked cell or the edge. The hot loop of JPS (nearly 80% of a
    /// query cell by cell), so it reads the grid's bit lines, 64 cells a word.
    fn straight(&self, x: i64, y: i64, dx: i64, dy: i64) -> Option<(i64, i64)> {
        let Some(lines) = self.lines else {
            return self.straight_by_cell(x, y, dx, dy);
        };
        let run = if dx != 0 {
            let goal = (self.goal.1 == y).then_some(self.goal.0);
            lines.run(true, y, x, dx, goal)
        } else {
            let goal = (self.goal.0 == x).then_some(self.goal.1);
            lines.run(false, x, y, dy, goal)
        };
        match run {
            Run::Blocked => None,
            Run::Stop(p) => Some(if dx != 0 { (p, y) } else { (x, p) }),
        }
    }

    /// [`Jumper::straight`] one cell at a time: for grids without bit lines, and
    /// the reference the lines are tested against. The side rows or columns are
    /// fixed for the whole run, so it walks the mask by index.
    fn straight_by_cell(&self, x: i64, y: i64, dx: i64, dy: i64) -> Option<(i64, i64)> {
        let mask = self.grid.blocked_mask();
        let (w, h) = (self.w, self.h);
        // Along the run: position p (x or y), its limit, the stride in the mask,
        // and the two side lines' offsets (None off the grid).
        let (mut p, limit, stride, step, fixed, side_limit, side_stride) = if dx != 0 {
            (x, w, 1, dx, y, h, w)
        } else {
            (y, h, w, dy, x, w, 1)
        };
        let base = if dx != 0 { y * w } else { x };
        let sides = [fixed + 1, fixed - 1]
            .map(|f| (f >= 0 && f < side_limit).then(|| (f - fixed) * side_stride));
        let goal = if dx != 0 {
            (self.goal.1 == y).then_some(self.goal.0)
        } else {
            (self.goal.0 == x).then_some(self.goal.1)
        };
        loop {
            if p < 0 || p >= limit {
                return None;
            }
            let i = base + p * stride;
            if mask[i as usize] {
                return None;
            }
            if goal == Some(p) {
                return Some(if dx != 0 { (p, y) } else { (x, p) });
            }
            // The cell behind (p - step) is on the grid: the run came from it.
            let behind = i - step * stride;
            for side in sides.iter().flatten() {
                if !mask[(i + side) as usize] && mask[(behind + side) as usize] {
                    return Some(if dx != 0 { (p, y) } else { (x, p) });
                }
            }
            p += step;
        }
    }

    /// The jump from (x, y), one step along (dx, dy) from its predecessor.
    fn jump(&self, mut x: i64, mut y: i64, dx: i64, dy: i64) -> Option<(i64, i64)> {
        if dx == 0 || dy == 0 {
            return self.straight(x, y, dx, dy);
        }
        loop {
            if !self.free(x, y) {
                return None;
            }
            if (x, y) == self.goal
                || self.straight_finds(x + dx, y, dx, 0)
                || self.straight_finds(x, y + dy, 0, dy)
            {
                return Some((x, y));
            }
            // No corner cutting: the next diagonal step needs both side cells.
            if !(self.free(x + dx, y) && self.free(x, y + dy)) {
                return None;
            }
            x += dx;
            y += dy;
        }
    }
}

/// The path through the jump points, with the cells between consecutive ones.
fn fill_in(
    grid: &Grid,
    nodes: &HashMap<u32, Record>,
    start: usize,
    goal: usize,
    cost: f64,
) -> GridPath {
    let mut points = vec![grid.cell(goal)];
    let mut i = goal;
    while i != start {
        i = nodes[&(i as u32)].parent as usize;
        points.push(grid.cell(i));
    }
    points.reverse();
    let mut cells = vec![points[0]];
    for pair in points.windows(2) {
        let (a, b) = (pair[0], pair[1]);
        let dx = (b.x as i64 - a.x as i64).signum();
        let dy = (b.y as i64 - a.y as i64).signum();
        let (mut x, mut y) = (a.x as i64, a.y as i64);
        while (x, y) != (b.x as i64, b.y as i64) {
            x += dx;
            y += dy;
            cells.push(Cell::new(x as u32, y as u32));
        }
    }
    GridPath { cells, cost }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::search::astar;
    use crate::search::tests::scattered_at as scattered;

    /// Rooms and doors, where pruning matters: JPS expands far fewer nodes than A*
    /// and finds the same cost, and its path steps only between neighbours.
    #[test]
    fn rooms_with_doors_cost_the_same_as_astar() {
        let mut g = Grid::empty(60, 60);
        for k in [15u32, 30, 45] {
            for i in 0..60 {
                if i % 15 != 7 {
                    g.set_blocked(Cell::new(k, i), true);
                    g.set_blocked(Cell::new(i, k), true);
                }
            }
        }
        let (s, t) = (Cell::new(1, 1), Cell::new(58, 58));
        let j = jps(&g, s, t).unwrap();
        let a = astar(&g, s, t).unwrap();
        let (jp, ap) = (j.path.unwrap(), a.path.unwrap());
        assert!(
            (jp.cost - ap.cost).abs() < 1e-9,
            "{} vs {}",
            jp.cost,
            ap.cost
        );
        assert_eq!(
            g.path_cost(&jp.cells).map(|c| (c - jp.cost).abs() < 1e-9),
            Some(true)
        );
        assert!(
            j.expanded * 5 < a.expanded,
            "{} vs {}",
            j.expanded,
            a.expanded
        );
    }

    proptest::proptest! {
        /// Every straight run, from every cell in all four directions and with the
        /// goal on its line or not, stops where the cell-by-cell scan stops: on
        /// grids across the 64-cell word edges, sparse to dense.
        #[test]
        fn bit_line_runs_equal_the_cell_scan(
            w in 1usize..140,
            h in 1usize..140,
            density in 0u64..60,
            seed in proptest::prelude::any::<u64>(),
            gx in 0i64..140,
            gy in 0i64..140,
        ) {
            let g = scattered(w, h, density, seed);
            let lines = BlockedLines::of(&g).expect("square-ish grids have lines");
            let (wi, hi) = (w as i64, h as i64);
            let jumper = Jumper { grid: &g, lines: Some(&lines), w: wi, h: hi, goal: (gx % wi, gy % hi) };
            for y in 0..hi {
                for x in 0..wi {
                    // A run starts one step from a cell on the grid.
                    for (dx, dy) in [(1, 0), (-1, 0), (0, 1), (0, -1)] {
                        if !jumper.free(x, y) {
                            continue;
                        }
                        let (px, py) = (x + dx, y + dy);
                        proptest::prop_assert_eq!(
                            jumper.straight(px, py, dx, dy),
                            jumper.straight_by_cell(px, py, dx, dy),
                            "from ({}, {}) by ({}, {}) on {}x{}", px, py, dx, dy, w, h
                        );
                    }
                }
            }
        }

        /// Whole searches with and without the lines: the same path and the same
        /// jump points expanded.
        #[test]
        fn searches_with_lines_equal_searches_without(
            w in 2usize..200,
            h in 2usize..200,
            density in 0u64..45,
            seed in proptest::prelude::any::<u64>(),
        ) {
            let mut g = scattered(w, h, density, seed);
            let (s, t) = (Cell::new(0, 0), Cell::new(w as u32 - 1, h as u32 - 1));
            g.set_blocked(s, false);
            g.set_blocked(t, false);
            let lines = BlockedLines::of(&g).expect("square-ish grids have lines");
            proptest::prop_assert_eq!(search(&g, s, t, Some(&lines)), search(&g, s, t, None));
            proptest::prop_assert_eq!(jps(&g, s, t), search(&g, s, t, None));
        }
    }

    /// A grid changed after a search gets new lines: the next search sees the wall.
    #[test]
    fn lines_follow_the_cells() {
        let mut g = Grid::empty(100, 3);
        let (s, t) = (Cell::new(0, 1), Cell::new(99, 1));
        assert_eq!(jps(&g, s, t).unwrap().path.unwrap().cells.len(), 100);
        for y in 0..3 {
            g.set_blocked(Cell::new(70, y), true);
        }
        assert!(jps(&g, s, t).unwrap().path.is_none());
        // A grid one row high has no lines (they would outweigh its mask) and
        // searches cell by cell.
        let line = Grid::empty(100_000, 1);
        assert!(line.blocked_lines().is_none());
        let r = jps(&line, Cell::new(0, 0), Cell::new(99_999, 0)).unwrap();
        assert_eq!(r.path.unwrap().cost, 99_999.0);
    }

    #[test]
    fn no_corner_cutting_between_diagonal_blocks() {
        // Two cells touching at a corner: the diagonal between them is closed.
        let mut g = Grid::empty(3, 3);
        g.set_blocked(Cell::new(1, 0), true);
        g.set_blocked(Cell::new(0, 1), true);
        let r = jps(&g, Cell::new(0, 0), Cell::new(2, 2)).unwrap();
        assert!(r.path.is_none());
    }
}
