//! costmap_2d as BARN configures it (docs/movebase.md): an obstacle layer built from the
//! scan and an inflation layer, on 0.05 m cells, either fixed (the global map)
//! or a window that rolls with the robot (the local map).
//!
//! The obstacle layer, per update: every beam with a return clears the cells
//! from the sensor to its end (a Bresenham line cut at `raytrace_range`), then
//! every return nearer than `obstacle_range` marks its cell lethal, then the
//! cells under the robot's footprint are cleared. Beams with no return clear
//! nothing (ROS turns a scan into points and drops those). Cells never seen are
//! free (`track_unknown_space` is off by default), so nothing is unknown here.
//! The inflation layer gives each cell the highest cost any lethal cell within
//! `inflation_radius` casts on it: 254 on the cell, 253 within the inscribed
//! radius of the padded footprint, `252 e^(-k (d - r))` beyond, with d the
//! distance between cell centres.

use crate::geometry::{floor_i64, Point};
use crate::sim::lidar::Scan;

/// A cell nothing is known to occupy.
pub const FREE: u8 = 0;
/// A cell within the inscribed radius of an obstacle: the robot's centre there
/// means a collision.
pub const INSCRIBED: u8 = 253;
/// A cell an obstacle occupies.
pub const LETHAL: u8 = 254;
/// A cell of unknown state (unused while unknown space is not tracked).
pub const NO_INFORMATION: u8 = 255;

/// What one costmap is.
#[derive(Clone, Debug, PartialEq)]
pub struct CostmapConfig {
    /// Cell size (m).
    pub resolution: f64,
    /// Width and height (m).
    pub size: f64,
    /// Whether the map is a window centred on the robot, moved as it moves.
    pub rolling: bool,
    /// Returns nearer than this mark their cell (m).
    pub obstacle_range: f64,
    /// Beams clear cells up to this distance (m).
    pub raytrace_range: f64,
    /// Distance to which lethal cells cast a cost (m).
    pub inflation_radius: f64,
    /// The exponential decay of cost beyond the inscribed radius (1/m).
    pub cost_scaling_factor: f64,
    /// Inscribed radius of the padded footprint (m).
    pub inscribed_radius: f64,
}

/// One costmap: its obstacle layer and the combined costs.
#[derive(Clone, Debug)]
pub struct Costmap {
    /// World position of the lower-left corner of cell (0, 0).
    pub origin: Point,
    /// Cells per row and per column.
    pub cells: usize,
    /// Cell size (m).
    pub resolution: f64,
    cfg: CostmapConfig,
    /// The obstacle layer: `LETHAL` or `FREE`.
    obstacles: Vec<u8>,
    /// The master grid: the inflated costs.
    costs: Vec<u8>,
    /// The cost a lethal cell casts on each offset within the inflation
    /// radius r, as rows: row dy + r, column dx + r (0 where it casts none).
    kernel_rows: Vec<u8>,
    kernel_radius: i32,
    /// Whether the rolling window has been placed yet.
    placed: bool,
    /// Counts cost recomputations; with `windows`, what a reader of the costs
    /// (NavFn's translated copy) must refresh.
    version: u64,
    /// The cell windows (lo, hi) recomputed by the latest versions.
    windows: std::collections::VecDeque<(u64, [i64; 2], [i64; 2])>,
    /// Rolling maps: a summed-area table of the cells with a cost, so that a
    /// footprint far from everything is told free without walking its outline.
    occupied_sums: Vec<u32>,
}

/// How many recomputed windows a costmap remembers.
const WINDOWS_KEPT: usize = 64;

impl Costmap {
    /// A costmap of free cells whose centre is `center` (a rolling map is
    /// placed on the robot at its first update).
    pub fn new(cfg: CostmapConfig, center: Point) -> Costmap {
        let cells = (cfg.size / cfg.resolution).round().max(1.0) as usize;
        let half = 0.5 * cells as f64 * cfg.resolution;
        let kernel_radius = (cfg.inflation_radius / cfg.resolution).ceil() as i32;
        let side = (2 * kernel_radius + 1) as usize;
        let mut kernel_rows = vec![FREE; side * side];
        for dy in -kernel_radius..=kernel_radius {
            for dx in -kernel_radius..=kernel_radius {
                let cells_away = f64::from(dx).hypot(f64::from(dy));
                if cells_away > f64::from(kernel_radius) {
                    continue;
                }
                let d = cells_away * cfg.resolution;
                let cost = if cells_away == 0.0 {
                    LETHAL
                } else if d <= cfg.inscribed_radius {
                    INSCRIBED
                } else {
                    let factor = (-cfg.cost_scaling_factor * (d - cfg.inscribed_radius)).exp();
                    (f64::from(INSCRIBED - 1) * factor) as u8
                };
                kernel_rows[(dy + kernel_radius) as usize * side + (dx + kernel_radius) as usize] =
                    cost;
            }
        }
        Costmap {
            origin: [center[0] - half, center[1] - half],
            cells,
            resolution: cfg.resolution,
            obstacles: vec![FREE; cells * cells],
            costs: vec![FREE; cells * cells],
            kernel_rows,
            kernel_radius,
            placed: !cfg.rolling,
            version: 0,
            windows: std::collections::VecDeque::new(),
            occupied_sums: Vec::new(),
            cfg,
        }
    }

    /// The cell holding `p`, if the map does.
    pub fn cell_of(&self, p: Point) -> Option<(usize, usize)> {
        let x = (p[0] - self.origin[0]) / self.resolution;
        let y = (p[1] - self.origin[1]) / self.resolution;
        let n = self.cells as f64;
        // Within [0, n) truncation is the floor (and NaN fails the test).
        (x >= 0.0 && y >= 0.0 && x < n && y < n).then_some((x as usize, y as usize))
    }

    /// Signed cell coordinates of `p` (outside the map too).
    pub fn cell_coords(&self, p: Point) -> (i64, i64) {
        (
            floor_i64((p[0] - self.origin[0]) / self.resolution),
            floor_i64((p[1] - self.origin[1]) / self.resolution),
        )
    }

    /// The centre of cell (x, y) in the world.
    pub fn center_of(&self, x: usize, y: usize) -> Point {
        [
            self.origin[0] + (x as f64 + 0.5) * self.resolution,
            self.origin[1] + (y as f64 + 0.5) * self.resolution,
        ]
    }

    /// The cost of cell (x, y).
    #[inline]
    pub fn cost(&self, x: usize, y: usize) -> u8 {
        self.costs[y * self.cells + x]
    }

    /// The cost at signed cell coordinates, `None` outside the map.
    #[inline]
    pub fn cost_at(&self, x: i64, y: i64) -> Option<u8> {
        let n = self.cells as i64;
        (x >= 0 && y >= 0 && x < n && y < n).then(|| self.costs[(y * n + x) as usize])
    }

    /// Every cell's cost, row by row from cell (0, 0).
    pub fn costs(&self) -> &[u8] {
        &self.costs
    }

    /// The version of the costs: it grows with every recomputation.
    pub fn version(&self) -> u64 {
        self.version
    }

    /// The cells whose costs changed since `version`, as one window (lo, hi),
    /// or `None` when the map no longer knows (then read it whole).
    pub fn changed_since(&self, version: u64) -> Option<Option<([i64; 2], [i64; 2])>> {
        if version == self.version {
            return Some(None);
        }
        let oldest = self.windows.front().map_or(self.version + 1, |w| w.0);
        if version + 1 < oldest {
            return None;
        }
        let mut window: Option<([i64; 2], [i64; 2])> = None;
        for &(v, lo, hi) in &self.windows {
            if v > version {
                window = Some(match window {
                    None => (lo, hi),
                    Some((a, b)) => (
                        [a[0].min(lo[0]), a[1].min(lo[1])],
                        [b[0].max(hi[0]), b[1].max(hi[1])],
                    ),
                });
            }
        }
        Some(window)
    }

    /// Whether every cell in [x0, x1] x [y0, y1] (inside the map) costs
    /// nothing; `None` when the map keeps no table to say it fast.
    pub fn all_free(&self, x0: usize, y0: usize, x1: usize, y1: usize) -> Option<bool> {
        if self.occupied_sums.is_empty() {
            return None;
        }
        let w = self.cells + 1;
        let s = &self.occupied_sums;
        let sum =
            s[(y1 + 1) * w + x1 + 1] + s[y0 * w + x0] - s[y0 * w + x1 + 1] - s[(y1 + 1) * w + x0];
        Some(sum == 0)
    }

    fn sum_occupied(&mut self) {
        let n = self.cells;
        let w = n + 1;
        self.occupied_sums.resize(w * w, 0);
        for y in 0..n {
            let mut row = 0u32;
            for x in 0..n {
                row += u32::from(self.costs[y * n + x] != FREE);
                self.occupied_sums[(y + 1) * w + x + 1] = self.occupied_sums[y * w + x + 1] + row;
            }
        }
    }

    /// The map's inscribed radius (m).
    pub fn inscribed_radius(&self) -> f64 {
        self.cfg.inscribed_radius
    }

    /// One update from `scan`, with the robot at `pose` (x, y, θ) and its
    /// padded `footprint` (corners in the robot's frame).
    pub fn update(&mut self, scan: &Scan, pose: [f64; 3], footprint: &[Point]) {
        if self.cfg.rolling {
            self.roll_to([pose[0], pose[1]]);
        }
        let Some((sx, sy)) = self.cell_of(scan.origin) else {
            // ROS skips an observation whose origin is off the map.
            self.clear_footprint(pose, footprint);
            self.inflate_all();
            return;
        };
        let (mut lo, mut hi) = ([sx as i64, sy as i64], [sx as i64, sy as i64]);
        let max_cells = (self.cfg.raytrace_range / self.resolution).ceil();
        let mut ends = Vec::with_capacity(scan.ranges.len());
        for (d, r) in scan.directions.iter().zip(&scan.ranges) {
            let Some(r) = *r else { continue };
            if r <= 0.0 {
                continue;
            }
            let end = [scan.origin[0] + d[0] * r, scan.origin[1] + d[1] * r];
            ends.push((end, r));
            let clipped = self.clip_to_map(scan.origin, end);
            let (ex, ey) = self.cell_coords(clipped);
            let n = self.cells as i64 - 1;
            let (ex, ey) = (ex.clamp(0, n), ey.clamp(0, n));
            self.raytrace(
                (sx as i64, sy as i64),
                (ex, ey),
                max_cells,
                &mut lo,
                &mut hi,
            );
        }
        let range2 = self.cfg.obstacle_range * self.cfg.obstacle_range;
        for (end, r) in ends {
            if r * r >= range2 {
                continue;
            }
            if let Some((x, y)) = self.cell_of(end) {
                self.obstacles[y * self.cells + x] = LETHAL;
                lo = [lo[0].min(x as i64), lo[1].min(y as i64)];
                hi = [hi[0].max(x as i64), hi[1].max(y as i64)];
            }
        }
        let (flo, fhi) = self.clear_footprint(pose, footprint);
        lo = [lo[0].min(flo[0]), lo[1].min(flo[1])];
        hi = [hi[0].max(fhi[0]), hi[1].max(fhi[1])];
        if self.cfg.rolling {
            self.inflate_all();
        } else {
            self.inflate_window(lo, hi);
        }
    }

    /// Clears the obstacle layer outside the square of side `reset_distance`
    /// centred on `center` (move_base's costmap resets), and re-inflates.
    pub fn clear_outside(&mut self, center: Point, reset_distance: f64) {
        let half = 0.5 * reset_distance;
        let (x0, y0) = self.cell_coords([center[0] - half, center[1] - half]);
        let (x1, y1) = self.cell_coords([center[0] + half, center[1] + half]);
        for y in 0..self.cells as i64 {
            for x in 0..self.cells as i64 {
                if x < x0 || x > x1 || y < y0 || y > y1 {
                    self.obstacles[(y * self.cells as i64 + x) as usize] = FREE;
                }
            }
        }
        self.inflate_all();
    }

    /// Moves a rolling window so that `p` is at its centre (by whole cells,
    /// keeping what the old and new windows share).
    fn roll_to(&mut self, p: Point) {
        let half = 0.5 * self.cells as f64 * self.resolution;
        let want = [p[0] - half, p[1] - half];
        if !self.placed {
            self.origin = want;
            self.placed = true;
            return;
        }
        let dx = ((want[0] - self.origin[0]) / self.resolution) as i64;
        let dy = ((want[1] - self.origin[1]) / self.resolution) as i64;
        if dx == 0 && dy == 0 {
            return;
        }
        let n = self.cells as i64;
        let mut moved = vec![FREE; self.obstacles.len()];
        for y in 0..n {
            let oy = y + dy;
            if oy < 0 || oy >= n {
                continue;
            }
            for x in 0..n {
                let ox = x + dx;
                if ox >= 0 && ox < n {
                    moved[(y * n + x) as usize] = self.obstacles[(oy * n + ox) as usize];
                }
            }
        }
        self.obstacles = moved;
        self.origin = [
            self.origin[0] + dx as f64 * self.resolution,
            self.origin[1] + dy as f64 * self.resolution,
        ];
    }

    /// `end`, moved back along the ray from `from` onto the map's edge if it
    /// lies outside (costmap_2d scales the ray, not the point).
    fn clip_to_map(&self, from: Point, end: Point) -> Point {
        let size = self.cells as f64 * self.resolution;
        let lo = self.origin;
        let hi = [lo[0] + size - 1e-9, lo[1] + size - 1e-9];
        let (mut x, mut y) = (end[0], end[1]);
        let (a, b) = (end[0] - from[0], end[1] - from[1]);
        if x < lo[0] {
            let t = (lo[0] - from[0]) / a;
            x = lo[0];
            y = from[1] + b * t;
        }
        if y < lo[1] {
            let t = (lo[1] - from[1]) / b;
            x = from[0] + a * t;
            y = lo[1];
        }
        if x > hi[0] {
            let t = (hi[0] - from[0]) / a;
            x = hi[0];
            y = from[1] + b * t;
        }
        if y > hi[1] {
            let t = (hi[1] - from[1]) / b;
            x = from[0] + a * t;
            y = hi[1];
        }
        [x, y]
    }

    /// Clears the cells on the line from `from` toward `to`, at most
    /// `max_cells` long, both ends included (the end cell of a return is marked
    /// again afterwards).
    fn raytrace(
        &mut self,
        from: (i64, i64),
        to: (i64, i64),
        max_cells: f64,
        lo: &mut [i64; 2],
        hi: &mut [i64; 2],
    ) {
        let (dx, dy) = (to.0 - from.0, to.1 - from.1);
        let length = (dx as f64).hypot(dy as f64);
        let scale = if length == 0.0 {
            1.0
        } else {
            (max_cells / length).min(1.0)
        };
        // costmap_2d cuts the line along its major axis.
        let steps = (scale * dx.abs().max(dy.abs()) as f64) as usize;
        // The first `steps + 1` cells of `line_cells(from, to)`, walked by
        // index: both ends are on the map, so is every cell between.
        let n = self.cells as i64;
        let (ax, ay) = (dx.abs(), dy.abs());
        let (along, across, major, minor) = if ax >= ay {
            (dx.signum(), dy.signum() * n, ax, ay)
        } else {
            (dy.signum() * n, dx.signum(), ay, ax)
        };
        let cells = (steps as i64).min(major) + 1;
        let mut at = from.1 * n + from.0;
        let mut err = major / 2;
        for k in 0..cells {
            self.obstacles[at as usize] = FREE;
            if k + 1 < cells {
                at += along;
                err += minor;
                if err >= major {
                    at += across;
                    err -= major;
                }
            }
        }
        let last = (at % n, at / n);
        *lo = [lo[0].min(last.0), lo[1].min(last.1)];
        *hi = [hi[0].max(last.0), hi[1].max(last.1)];
    }

    /// Clears the obstacle cells under the footprint at `pose`; returns the
    /// cell bounds it touched.
    fn clear_footprint(&mut self, pose: [f64; 3], footprint: &[Point]) -> ([i64; 2], [i64; 2]) {
        let corners = oriented(footprint, pose);
        let (mut lo, mut hi) = ([i64::MAX; 2], [i64::MIN; 2]);
        for c in &corners {
            let (x, y) = self.cell_coords(*c);
            lo = [lo[0].min(x), lo[1].min(y)];
            hi = [hi[0].max(x), hi[1].max(y)];
        }
        let n = self.cells as i64;
        for y in lo[1].max(0)..=hi[1].min(n - 1) {
            for x in lo[0].max(0)..=hi[0].min(n - 1) {
                let c = self.center_of(x as usize, y as usize);
                if inside(&corners, c) {
                    self.obstacles[(y * n + x) as usize] = FREE;
                }
            }
        }
        // The outline's cells too, as costmap_2d rasterises the polygon.
        for i in 0..corners.len() {
            let a = self.cell_coords(corners[i]);
            let b = self.cell_coords(corners[(i + 1) % corners.len()]);
            for (x, y) in line_cells(a, b) {
                if x >= 0 && y >= 0 && x < n && y < n {
                    self.obstacles[(y * n + x) as usize] = FREE;
                }
            }
        }
        (lo, hi)
    }

    fn inflate_all(&mut self) {
        let n = self.cells as i64 - 1;
        self.inflate_window([0, 0], [n, n]);
        if self.cfg.rolling {
            self.sum_occupied();
        }
    }

    /// Recomputes the costs of the cells in [lo, hi] grown by the inflation
    /// radius, from the lethal cells that can reach them.
    fn inflate_window(&mut self, lo: [i64; 2], hi: [i64; 2]) {
        let n = self.cells as i64;
        let r = i64::from(self.kernel_radius);
        let (x0, y0) = ((lo[0] - r).max(0), (lo[1] - r).max(0));
        let (x1, y1) = ((hi[0] + r).min(n - 1), (hi[1] + r).min(n - 1));
        if x0 > x1 || y0 > y1 {
            return;
        }
        self.version += 1;
        self.windows.push_back((self.version, [x0, y0], [x1, y1]));
        if self.windows.len() > WINDOWS_KEPT {
            self.windows.pop_front();
        }
        for y in y0..=y1 {
            let row = (y * n) as usize;
            self.costs[row + x0 as usize..=row + x1 as usize].fill(FREE);
        }
        // Each lethal cell raises the costs of the window's cells under its
        // kernel to the kernel's; a row of the kernel at a time, a span of
        // bytes the compiler's vector maximum takes whole (the maximum does
        // not depend on the order the cells are visited in).
        for y in (y0 - r).max(0)..=(y1 + r).min(n - 1) {
            let (lx0, lx1) = ((x0 - r).max(0), (x1 + r).min(n - 1));
            let row = &self.obstacles[(y * n + lx0) as usize..=(y * n + lx1) as usize];
            for (offset, _) in row.iter().enumerate().filter(|(_, &o)| o == LETHAL) {
                let x = lx0 + offset as i64;
                let (cx0, cx1) = ((x - r).max(x0), (x + r).min(x1));
                for (dy, profile) in
                    (-r..=r).zip(self.kernel_rows.chunks_exact((2 * r + 1) as usize))
                {
                    let cy = y + dy;
                    if cy < y0 || cy > y1 {
                        continue;
                    }
                    let at = (cy * n) as usize;
                    let cells = &mut self.costs[at + cx0 as usize..=at + cx1 as usize];
                    let profile = &profile[(cx0 - (x - r)) as usize..=(cx1 - (x - r)) as usize];
                    for (cell, &cost) in cells.iter_mut().zip(profile) {
                        *cell = (*cell).max(cost);
                    }
                }
            }
        }
    }
}

/// The footprint's corners at `pose` (x, y, θ), in the world.
pub fn oriented(footprint: &[Point], pose: [f64; 3]) -> smallvec::SmallVec<[Point; 8]> {
    footprint
        .iter()
        .map(|&p| corner(p, [pose[0], pose[1]], pose[2].sin_cos()))
        .collect()
}

/// A footprint corner `p` (robot frame) in the world, the robot at `at`
/// with heading sine and cosine `(s, c)`.
#[inline]
pub fn corner(p: Point, at: Point, (s, c): (f64, f64)) -> Point {
    [at[0] + c * p[0] - s * p[1], at[1] + s * p[0] + c * p[1]]
}

/// Whether `p` lies inside the convex polygon `poly` (either winding).
fn inside(poly: &[Point], p: Point) -> bool {
    let mut sign = 0.0f64;
    for i in 0..poly.len() {
        let (a, b) = (poly[i], poly[(i + 1) % poly.len()]);
        let cross = (b[0] - a[0]) * (p[1] - a[1]) - (b[1] - a[1]) * (p[0] - a[0]);
        if cross != 0.0 {
            if sign != 0.0 && cross.signum() != sign {
                return false;
            }
            sign = cross.signum();
        }
    }
    true
}

/// The cells of a Bresenham line from `a` to `b`, both included.
pub fn line_cells(a: (i64, i64), b: (i64, i64)) -> impl Iterator<Item = (i64, i64)> {
    let (dx, dy) = ((b.0 - a.0).abs(), (b.1 - a.1).abs());
    let (sx, sy) = ((b.0 - a.0).signum(), (b.1 - a.1).signum());
    let steps = dx.max(dy);
    let (mut x, mut y) = a;
    let mut err = if dx >= dy { dx / 2 } else { dy / 2 };
    (0..=steps).map(move |i| {
        let here = (x, y);
        if i < steps {
            if dx >= dy {
                x += sx;
                err += dy;
                if err >= dx {
                    y += sy;
                    err -= dx;
                }
            } else {
                y += sy;
                err += dx;
                if err >= dy {
                    x += sx;
                    err -= dy;
                }
            }
        }
        here
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn config(rolling: bool) -> CostmapConfig {
        CostmapConfig {
            resolution: 0.05,
            size: 4.0,
            rolling,
            obstacle_range: 2.5,
            raytrace_range: 3.0,
            inflation_radius: 0.30,
            cost_scaling_factor: 10.0,
            inscribed_radius: 0.265,
        }
    }

    fn scan(origin: Point, hits: &[(Point, Option<f64>)]) -> Scan {
        Scan {
            origin,
            heading: 0.0,
            full_circle: true,
            directions: hits.iter().map(|h| h.0).collect(),
            ranges: hits.iter().map(|h| h.1).collect(),
        }
    }

    /// A return marks its cell lethal and inflates around it as the inflation
    /// layer's formula says; a later beam through the cell clears it; a return
    /// beyond the obstacle range marks nothing.
    #[test]
    fn marks_inflates_and_clears() {
        let mut map = Costmap::new(
            CostmapConfig {
                obstacle_range: 1.5,
                ..config(false)
            },
            [0.0, 0.0],
        );
        let fp = [[-0.01, -0.01], [0.01, -0.01], [0.01, 0.01], [-0.01, 0.01]];
        map.update(
            &scan([0.0, 0.0], &[([1.0, 0.0], Some(1.0125))]),
            [0.0, 0.0, 0.0],
            &fp,
        );
        let (x, y) = map.cell_of([1.0125, 0.0]).unwrap();
        assert_eq!(map.cost(x, y), LETHAL);
        // 5 cells away: 0.25 m <= 0.265 (inscribed); 6 cells: 0.30 m.
        assert_eq!(map.cost(x, y + 5), INSCRIBED);
        let expect = (252.0 * (-10.0f64 * (0.30 - 0.265)).exp()) as u8;
        assert_eq!(map.cost(x, y + 6), expect);
        assert_eq!(map.cost(x, y + 7), FREE);
        map.update(
            &scan([0.0, 0.0], &[([1.0, 0.0], Some(1.8))]),
            [0.0, 0.0, 0.0],
            &fp,
        );
        assert_eq!(map.cost(x, y), FREE, "the beam through it did not clear it");
        map.update(
            &scan([0.0, 0.0], &[([0.0, 1.0], Some(2.6))]),
            [0.0, 0.0, 0.0],
            &fp,
        );
        assert!(map.costs().iter().all(|&c| c == FREE));
    }

    /// A rolling window keeps what it saw when it moves by whole cells.
    #[test]
    fn a_rolling_window_keeps_what_it_shares() {
        let mut map = Costmap::new(config(true), [0.0, 0.0]);
        let fp = [[-0.01, -0.01], [0.01, -0.01], [0.01, 0.01], [-0.01, 0.01]];
        map.update(
            &scan([0.0, 0.0], &[([1.0, 0.0], Some(1.0125))]),
            [0.0, 0.0, 0.0],
            &fp,
        );
        map.update(&scan([0.5, 0.0], &[]), [0.5, 0.0, 0.0], &fp);
        let (x, y) = map.cell_of([1.0125, 0.0]).unwrap();
        assert_eq!(map.cost(x, y), LETHAL);
        assert!((map.origin[0] - -1.5).abs() < 1e-9, "{:?}", map.origin);
    }
}
