//! The 8-connected occupancy grid every grid search runs on.
//!
//! Moves go to the 8 neighbours at octile cost (1 straight, √2 diagonal). No corner
//! cutting: a diagonal move is allowed only when both cells it passes between are
//! free (the Moving AI convention, so benchmark optimal lengths apply as published).
//! Cells are stored row-major; `Cell { x, y }` is (column, row).

use crate::geometry::{floor_i64, Point};
use crate::world::World;
use serde::{Deserialize, Serialize};
use std::f64::consts::SQRT_2;
use std::sync::OnceLock;

mod lines;
pub(crate) use lines::{BlockedLines, Run};

/// A grid cell: column `x`, row `y`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
pub struct Cell {
    /// Column.
    pub x: u32,
    /// Row.
    pub y: u32,
}

impl Cell {
    /// The cell at column `x`, row `y`.
    pub const fn new(x: u32, y: u32) -> Self {
        Cell { x, y }
    }
}

/// The most cells a rasterised grid may hold unless the caller asks for more.
pub const DEFAULT_MAX_CELLS: usize = 25_000_000;

/// Why a grid could not be built.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum GridError {
    /// The resolution or inflation radius is not a usable number.
    #[error("{0}")]
    Parameter(String),
    /// The grid would exceed the cell limit.
    #[error("a {width}x{height} grid holds {cells} cells; the limit is {limit}")]
    TooLarge {
        /// Columns.
        width: usize,
        /// Rows.
        height: usize,
        /// width x height.
        cells: usize,
        /// The limit that was exceeded.
        limit: usize,
    },
}

/// (dx, dy, cost) of the 8 moves; straight moves first.
pub(crate) const MOVES: [(i32, i32, f64); 8] = [
    (1, 0, 1.0),
    (0, 1, 1.0),
    (-1, 0, 1.0),
    (0, -1, 1.0),
    (1, 1, SQRT_2),
    (-1, 1, SQRT_2),
    (-1, -1, SQRT_2),
    (1, -1, SQRT_2),
];

/// The octile distance: the exact cost between two cells on an empty grid, and so
/// an admissible, consistent heuristic.
#[inline]
pub fn octile(a: Cell, b: Cell) -> f64 {
    let dx = a.x.abs_diff(b.x) as f64;
    let dy = a.y.abs_diff(b.y) as f64;
    let (lo, hi) = if dx < dy { (dx, dy) } else { (dy, dx) };
    hi + (SQRT_2 - 1.0) * lo
}

/// The rule for "within a radius" on a grid, which the path queries' inflated
/// grids ([`crate::paths::Inflated`]) and sessions ([`crate::paths::PathSession`])
/// share: a cell is within `r_cells` (a radius in cells) of another when the
/// squared distance between their centres, `d2` = dx² + dy² (exact for cell
/// offsets), is at most `r_cells²`, computed in f64 exactly like this so that a
/// distance transform and a disc of offsets agree on every cell. (The
/// simulation's map grows its disc by half a cell instead: see
/// `sim::map::disc_offsets`.)
#[inline]
pub fn within_radius(d2: f64, r_cells: f64) -> bool {
    d2 <= r_cells * r_cells
}

/// Every cell offset (dx, dy) within `r_cells` of (0, 0) by [`within_radius`],
/// (0, 0) included, row by row.
///
/// ```
/// let disc = pathlab_core::grid::disc_offsets(1.0);
/// assert_eq!(disc, [(0, -1), (-1, 0), (0, 0), (1, 0), (0, 1)]);
/// ```
pub fn disc_offsets(r_cells: f64) -> Vec<(isize, isize)> {
    let reach = r_cells.max(0.0).floor() as isize;
    let mut disc = Vec::new();
    for dy in -reach..=reach {
        for dx in -reach..=reach {
            if within_radius((dx * dx + dy * dy) as f64, r_cells) {
                disc.push((dx, dy));
            }
        }
    }
    disc
}

/// An occupancy grid placed in the world: cell (x, y) covers
/// `origin + [x, y] * resolution` to `origin + [x + 1, y + 1] * resolution`.
#[derive(Clone, Debug, PartialEq)]
pub struct Grid {
    width: usize,
    height: usize,
    blocked: Vec<bool>,
    origin: Point,
    resolution: f64,
    lines: LinesCache,
}

/// The mask as bit lines, built on first use and dropped when a cell changes; no
/// part of a grid's value (two grids with the same cells are equal either way).
#[derive(Clone, Default)]
struct LinesCache(OnceLock<Option<BlockedLines>>);

impl PartialEq for LinesCache {
    fn eq(&self, _: &LinesCache) -> bool {
        true
    }
}

impl std::fmt::Debug for LinesCache {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(if self.0.get().is_some() {
            "built"
        } else {
            "not built"
        })
    }
}

impl Grid {
    /// A grid from a row-major blocked mask. Panics if the mask's length is not
    /// `width * height` (a programming error, never input-dependent: importers build
    /// the mask themselves).
    pub fn from_blocked(
        width: usize,
        height: usize,
        blocked: Vec<bool>,
        origin: Point,
        resolution: f64,
    ) -> Grid {
        assert_eq!(
            blocked.len(),
            width * height,
            "mask size must be width * height"
        );
        Grid {
            width,
            height,
            blocked,
            origin,
            resolution,
            lines: LinesCache::default(),
        }
    }

    /// An all-free grid.
    pub fn empty(width: usize, height: usize) -> Grid {
        Grid::from_blocked(width, height, vec![false; width * height], [0.0, 0.0], 1.0)
    }

    /// Rasterises a world at `resolution` metres per cell: a cell is blocked when its
    /// centre lies within `inflate` metres of a box (obstacle or wall) or of the
    /// bounds, or inside a box. With `inflate` set to the robot's radius, a free cell
    /// is a safe place for the robot's centre.
    pub fn from_world(world: &World, resolution: f64, inflate: f64) -> Result<Grid, GridError> {
        Grid::from_world_limited(world, resolution, inflate, DEFAULT_MAX_CELLS)
    }

    /// [`Grid::from_world`] with an explicit cell limit.
    pub fn from_world_limited(
        world: &World,
        resolution: f64,
        inflate: f64,
        max_cells: usize,
    ) -> Result<Grid, GridError> {
        if !(resolution.is_finite() && resolution > 0.0) {
            return Err(GridError::Parameter(format!(
                "resolution {resolution} must be a finite number > 0"
            )));
        }
        if !(inflate.is_finite() && inflate >= 0.0) {
            return Err(GridError::Parameter(format!(
                "inflation radius {inflate} must be a finite number >= 0"
            )));
        }
        let [ew, eh] = world.bounds.extent();
        let (wf, hf) = ((ew / resolution).ceil(), (eh / resolution).ceil());
        let too_large = |w: usize, h: usize| GridError::TooLarge {
            width: w,
            height: h,
            cells: w.saturating_mul(h),
            limit: max_cells,
        };
        if wf * hf > max_cells as f64 {
            return Err(too_large(wf as usize, hf as usize));
        }
        let (width, height) = (wf.max(1.0) as usize, hf.max(1.0) as usize);
        let origin = world.bounds.min;
        let mut grid = Grid::from_blocked(
            width,
            height,
            vec![false; width * height],
            origin,
            resolution,
        );
        for y in 0..height {
            for x in 0..width {
                let c = grid.center(Cell::new(x as u32, y as u32));
                if world.bounds.inner_distance(c) <= inflate {
                    grid.blocked[y * width + x] = true;
                }
            }
        }
        for b in world.shapes() {
            let (lo, hi) = b.aabb();
            let x0 = ((lo[0] - inflate - origin[0]) / resolution)
                .floor()
                .max(0.0) as usize;
            let y0 = ((lo[1] - inflate - origin[1]) / resolution)
                .floor()
                .max(0.0) as usize;
            let x1 =
                (((hi[0] + inflate - origin[0]) / resolution).ceil().max(0.0) as usize).min(width);
            let y1 =
                (((hi[1] + inflate - origin[1]) / resolution).ceil().max(0.0) as usize).min(height);
            for y in y0..y1 {
                for x in x0..x1 {
                    let c = grid.center(Cell::new(x as u32, y as u32));
                    if b.signed_distance_to_point(c) <= inflate {
                        grid.blocked[y * width + x] = true;
                    }
                }
            }
        }
        Ok(grid)
    }

    /// Columns.
    pub fn width(&self) -> usize {
        self.width
    }

    /// Rows.
    pub fn height(&self) -> usize {
        self.height
    }

    /// Metres per cell.
    pub fn resolution(&self) -> f64 {
        self.resolution
    }

    /// World position of cell (0, 0)'s lower-left corner.
    pub fn origin(&self) -> Point {
        self.origin
    }

    /// Whether `c` lies on the grid.
    #[inline]
    pub fn contains(&self, c: Cell) -> bool {
        (c.x as usize) < self.width && (c.y as usize) < self.height
    }

    /// Whether `c` is blocked; cells off the grid count as blocked.
    #[inline]
    pub fn is_blocked(&self, c: Cell) -> bool {
        !self.contains(c) || self.blocked[self.index(c)]
    }

    /// Marks `c` blocked or free; returns whether it changed. Off-grid cells are ignored.
    pub fn set_blocked(&mut self, c: Cell, blocked: bool) -> bool {
        if !self.contains(c) {
            return false;
        }
        let i = self.index(c);
        let changed = self.blocked[i] != blocked;
        self.blocked[i] = blocked;
        if changed {
            self.lines.0.take();
        }
        changed
    }

    /// The mask as bit lines by rows and columns (built once per state of the
    /// cells), or `None` for a grid so thin they would outweigh the mask.
    pub(crate) fn blocked_lines(&self) -> Option<&BlockedLines> {
        self.lines.0.get_or_init(|| BlockedLines::of(self)).as_ref()
    }

    /// The bytes the grid's cells take: the mask, and the bit lines a Jump Point
    /// Search builds on it (counted whether built yet or not, so that a cache can
    /// weigh a grid before its first search).
    pub fn cell_bytes(&self) -> usize {
        self.blocked.len() + BlockedLines::bytes_for(self.width, self.height).unwrap_or(0)
    }

    /// The blocked mask, row-major from cell (0, 0): for searches that scan rows.
    pub fn blocked_mask(&self) -> &[bool] {
        &self.blocked
    }

    /// Number of blocked cells.
    pub fn blocked_count(&self) -> usize {
        self.blocked.iter().filter(|b| **b).count()
    }

    /// Row-major index of an on-grid cell.
    #[inline]
    pub fn index(&self, c: Cell) -> usize {
        c.y as usize * self.width + c.x as usize
    }

    /// The cell at a row-major index.
    #[inline]
    pub fn cell(&self, i: usize) -> Cell {
        Cell::new((i % self.width) as u32, (i / self.width) as u32)
    }

    /// World position of a cell's centre.
    pub fn center(&self, c: Cell) -> Point {
        [
            self.origin[0] + (c.x as f64 + 0.5) * self.resolution,
            self.origin[1] + (c.y as f64 + 0.5) * self.resolution,
        ]
    }

    /// The cell holding world point `p`, if it is on the grid.
    pub fn cell_at(&self, p: Point) -> Option<Cell> {
        let fx = (p[0] - self.origin[0]) / self.resolution;
        let fy = (p[1] - self.origin[1]) / self.resolution;
        // Truncation is floor for the non-negative values that pass; negative, NaN
        // and too-large values fail the tests (NaN compares false).
        if fx >= 0.0 && fy >= 0.0 && fx < self.width as f64 && fy < self.height as f64 {
            Some(Cell::new(fx as u32, fy as u32))
        } else {
            None
        }
    }

    /// Calls `f(neighbour index, neighbour cell, move cost)` for each legal move out
    /// of cell index `i`: on the grid, into a free cell, and for diagonals with both
    /// side cells free. (The cell is passed along so that callers computing a
    /// heuristic need not divide the index again.)
    #[inline]
    pub fn for_each_successor(&self, i: usize, mut f: impl FnMut(usize, Cell, f64)) {
        let (w, h) = (self.width as i64, self.height as i64);
        let (x, y) = ((i % self.width) as i64, (i / self.width) as i64);
        let free = |x: i64, y: i64| {
            x >= 0 && y >= 0 && x < w && y < h && !self.blocked[(y * w + x) as usize]
        };
        let mut straight = [false; 4];
        for (k, &(dx, dy, cost)) in MOVES.iter().enumerate() {
            let (nx, ny) = (x + dx as i64, y + dy as i64);
            let ok = if k < 4 {
                let ok = free(nx, ny);
                straight[k] = ok;
                ok
            } else {
                // Diagonal k-4 lies between straight moves (k-4) and (k-3) mod 4.
                let a = k - 4;
                straight[a] && straight[(a + 1) % 4] && free(nx, ny)
            };
            if ok {
                f(
                    (ny * w + nx) as usize,
                    Cell::new(nx as u32, ny as u32),
                    cost,
                );
            }
        }
    }

    /// Calls `f` with the index of each cell the segment `a`–`b` passes through, in
    /// order (Amanatides–Woo traversal), clipped to the map; `f` returns false to
    /// stop early, and then so does `walk`. The segment is first clipped to the map
    /// (Liang–Barsky), so the walk itself needs no bounds checks.
    #[inline]
    pub fn walk(&self, a: Point, b: Point, mut f: impl FnMut(usize) -> bool) -> bool {
        let g = self;
        let res = g.resolution();
        let o = g.origin();
        let (w, h) = (g.width() as i64, g.height() as i64);
        // In cell units, relative to the map's corner.
        let (ax, ay) = ((a[0] - o[0]) / res, (a[1] - o[1]) / res);
        let (dx, dy) = ((b[0] - a[0]) / res, (b[1] - a[1]) / res);
        // Clip the parameter range [0, 1] to the map rectangle, just inside it.
        let (mut t0, mut t1) = (0.0f64, 1.0f64);
        let hi = [w as f64 - 1e-9, h as f64 - 1e-9];
        for (p, d, top) in [(ax, dx, hi[0]), (ay, dy, hi[1])] {
            if d == 0.0 {
                if p < 0.0 || p > top {
                    return true;
                }
            } else {
                let (ta, tb) = ((0.0 - p) / d, (top - p) / d);
                let (lo_t, hi_t) = if ta < tb { (ta, tb) } else { (tb, ta) };
                t0 = t0.max(lo_t);
                t1 = t1.min(hi_t);
            }
        }
        if t0 > t1 {
            return true;
        }
        let (fx, fy) = (ax + t0 * dx, ay + t0 * dy);
        let (bx, by) = (ax + t1 * dx, ay + t1 * dy);
        let (mut x, mut y) = (floor_i64(fx).clamp(0, w - 1), floor_i64(fy).clamp(0, h - 1));
        let (ex, ey) = (floor_i64(bx).clamp(0, w - 1), floor_i64(by).clamp(0, h - 1));
        let step_x: i64 = if dx > 0.0 { 1 } else { -1 };
        let step_y: i64 = if dy > 0.0 { 1 } else { -1 };
        let t_dx = if dx != 0.0 {
            (1.0 / dx).abs()
        } else {
            f64::INFINITY
        };
        let t_dy = if dy != 0.0 {
            (1.0 / dy).abs()
        } else {
            f64::INFINITY
        };
        let mut t_x = if dx > 0.0 {
            (x as f64 + 1.0 - fx) * t_dx
        } else if dx < 0.0 {
            (fx - x as f64) * t_dx
        } else {
            f64::INFINITY
        };
        let mut t_y = if dy > 0.0 {
            (y as f64 + 1.0 - fy) * t_dy
        } else if dy < 0.0 {
            (fy - y as f64) * t_dy
        } else {
            f64::INFINITY
        };
        let steps = (ex - x).abs() + (ey - y).abs();
        let mut idx = y * w + x;
        for _ in 0..=steps {
            if !f(idx as usize) {
                return false;
            }
            if t_x < t_y {
                t_x += t_dx;
                x += step_x;
                idx += step_x;
            } else {
                t_y += t_dy;
                y += step_y;
                idx += step_y * w;
            }
            // Rounding at a corner can step one cell past the end: stop there.
            if x < 0 || y < 0 || x >= w || y >= h {
                break;
            }
        }
        true
    }

    /// The cost of moving from `a` to neighbour `b`, or `None` if the move is illegal.
    pub fn move_cost(&self, a: Cell, b: Cell) -> Option<f64> {
        if self.is_blocked(a) || self.is_blocked(b) {
            return None;
        }
        let (dx, dy) = (b.x as i64 - a.x as i64, b.y as i64 - a.y as i64);
        match (dx.abs(), dy.abs()) {
            (1, 0) | (0, 1) => Some(1.0),
            (1, 1) => {
                let side1 = Cell::new(b.x, a.y);
                let side2 = Cell::new(a.x, b.y);
                (!self.is_blocked(side1) && !self.is_blocked(side2)).then_some(SQRT_2)
            }
            _ => None,
        }
    }

    /// The cost of a cell path, or `None` if any step is illegal.
    pub fn path_cost(&self, cells: &[Cell]) -> Option<f64> {
        cells
            .windows(2)
            .try_fold(0.0, |acc, w| Some(acc + self.move_cost(w[0], w[1])?))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::OrientedBox;
    use crate::world::Bounds;

    #[test]
    fn successors_respect_corner_cutting() {
        // Row 0 is ". #", row 1 is ". .": the diagonal (0,0) -> (1,1) would cut the
        // corner of the blocked (1,0), so only the straight move down is legal.
        let mut g = Grid::empty(2, 2);
        g.set_blocked(Cell::new(1, 0), true);
        let mut out = vec![];
        g.for_each_successor(g.index(Cell::new(0, 0)), |n, cell, c| {
            out.push((g.cell(n), cell, c))
        });
        assert_eq!(out, vec![(Cell::new(0, 1), Cell::new(0, 1), 1.0)]);
        assert_eq!(g.move_cost(Cell::new(0, 0), Cell::new(1, 1)), None);
        assert_eq!(g.move_cost(Cell::new(0, 1), Cell::new(1, 1)), Some(1.0));
        g.set_blocked(Cell::new(1, 0), false);
        assert_eq!(g.move_cost(Cell::new(0, 0), Cell::new(1, 1)), Some(SQRT_2));
    }

    #[test]
    fn octile_is_exact_on_empty_grid() {
        assert!((octile(Cell::new(0, 0), Cell::new(3, 1)) - (2.0 + SQRT_2)).abs() < 1e-12);
    }

    #[test]
    fn rasterises_and_inflates() {
        let w = World {
            name: "r".into(),
            bounds: Bounds {
                min: [0.0, 0.0],
                max: [4.0, 4.0],
            },
            start: [0.5, 0.5],
            goal: [3.5, 3.5],
            obstacles: vec![OrientedBox::axis_aligned([2.0, 2.0], [1.0, 1.0]).into()],
            walls: vec![],
            reference_path: vec![],
        };
        let g = Grid::from_world(&w, 0.5, 0.0).unwrap();
        assert_eq!((g.width(), g.height()), (8, 8));
        // The box covers [1.5, 2.5]^2: cells 3 and 4 in each axis.
        assert_eq!(g.blocked_count(), 4);
        let g = Grid::from_world(&w, 0.5, 0.3).unwrap();
        // Inflated by 0.3 m: centres at 1.25 and 2.75 are 0.25 m from the faces, so
        // the 4x4 block around the box is blocked, and the outer ring (0.25 m from the
        // bounds) as well.
        assert!(g.is_blocked(Cell::new(2, 3)) && g.is_blocked(Cell::new(0, 5)));
        assert!(!g.is_blocked(Cell::new(1, 1)));
        assert_eq!(g.cell_at([1.3, 0.2]), Some(Cell::new(2, 0)));
        assert_eq!(g.cell_at([-0.1, 0.2]), None);
        assert!(matches!(
            Grid::from_world_limited(&w, 0.001, 0.0, 1000),
            Err(GridError::TooLarge { .. })
        ));
        assert!(Grid::from_world(&w, f64::NAN, 0.0).is_err());
    }

    /// A circle is rasterised exactly: a cell is blocked iff its centre lies
    /// within the radius plus the inflation, however the circle sits on the grid.
    #[test]
    fn circles_are_rasterised_by_distance() {
        let circle = crate::geometry::Circle {
            center: [2.03, 1.97],
            radius: 0.77,
        };
        let w = World {
            name: "round".into(),
            bounds: Bounds {
                min: [0.0, 0.0],
                max: [4.0, 4.0],
            },
            start: [0.3, 0.3],
            goal: [3.7, 3.7],
            obstacles: vec![circle.into()],
            walls: vec![],
            reference_path: vec![],
        };
        let g = Grid::from_world(&w, 0.1, 0.2).unwrap();
        let mut blocked = 0;
        for y in 0..g.height() {
            for x in 0..g.width() {
                let cell = Cell::new(x as u32, y as u32);
                let c = g.center(cell);
                if w.bounds.inner_distance(c) <= 0.2 {
                    continue;
                }
                let inside = crate::geometry::dist(c, circle.center) <= 0.97;
                assert_eq!(g.is_blocked(cell), inside, "cell {x},{y} at {c:?}");
                blocked += usize::from(inside);
            }
        }
        // About the disc's area in cells: π 0.97² / 0.01.
        let area = std::f64::consts::PI * 0.97f64.powi(2) / 0.01;
        assert!(
            (blocked as f64 - area).abs() < 0.05 * area,
            "{blocked} vs {area}"
        );
    }
}
