//! Path queries on an occupancy map (issue 13): what fleet software asks many times
//! a second on a map it already has.
//!
//! A query's map is first turned into a planning grid once per (map, radius,
//! threshold, unknown rule), which callers cache ([`Inflated`]): cells at or above
//! the occupied threshold are obstacles (unknown cells too, if asked), and a cell is
//! blocked when an obstacle cell's centre lies within the robot's radius of its
//! centre, by an exact Euclidean distance transform (Felzenszwalb and Huttenlocher,
//! "Distance Transforms of Sampled Functions", 2012: two passes of a 1-D lower
//! envelope of parabolas, linear in the cells). The query then runs one of the grid
//! searches (optimal octile paths without corner cutting) between the cells of start
//! and goal, and shortens the cell path by line of sight on that grid.
//!
//! [`PathSession`] (in `session`) keeps one robot's query alive as the map changes:
//! the grid is updated where a change reaches and D* Lite repairs the path.

use crate::geometry::{polyline_length, Point};
use crate::grid::{Cell, Grid};
use crate::occupancy::OccupancyMap;
use crate::search::Algorithm;

mod session;
pub use session::{CellChange, PathSession, UpdateError};

/// How unknown cells (-1) count.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
#[cfg_attr(feature = "schema", derive(utoipa::ToSchema))]
#[serde(rename_all = "snake_case")]
pub enum Unknown {
    /// As free space (optimistic, as exploration does).
    Free,
    /// As obstacles.
    Blocked,
}

/// Why a query has no answer; each names what was wrong.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum QueryError {
    /// The robot radius is negative or not a number.
    #[error("robot_radius must be a finite number >= 0 (got {0})")]
    Radius(f64),
    /// The occupied threshold is outside 1..100.
    #[error("occupied_threshold must be 1..100 (got {0})")]
    Threshold(i64),
    /// Start or goal lies outside the map.
    #[error("{which} ({}, {}) is off the map (x {} to {}, y {} to {})", point[0], point[1], bounds[0], bounds[2], bounds[1], bounds[3])]
    OffMap {
        /// `start` or `goal`.
        which: &'static str,
        /// The point asked for (m).
        point: Point,
        /// x min, y min, x max, y max of the map (m).
        bounds: [f64; 4],
    },
    /// Start or goal is an obstacle or within the robot's radius of one.
    #[error("{which} ({}, {}) is inside an obstacle or within robot_radius of one", point[0], point[1])]
    Blocked {
        /// `start` or `goal`.
        which: &'static str,
        /// The point asked for (m).
        point: Point,
    },
    /// A session's radius spans more cells than its incremental updates allow.
    #[error("robot_radius {radius} m is {cells:.1} cells of this map; a session allows at most {max} cells (an update costs the radius in cells to the fourth power)")]
    SessionRadius {
        /// The radius asked for (m).
        radius: f64,
        /// The radius in cells of the map.
        cells: f64,
        /// The most cells a session's radius may span.
        max: f64,
    },
    /// Start and goal are not connected on the inflated grid.
    #[error("no path from start to goal: they are not connected once obstacles are inflated by robot_radius")]
    NoPath,
}

/// A map made ready for queries: its planning grid for one radius, threshold and
/// unknown rule.
#[derive(Clone, Debug)]
pub struct Inflated {
    /// Blocked cells: obstacles and every cell within the radius of one.
    pub grid: Grid,
}

/// The exact squared Euclidean distance transform of a `width` x `height` mask:
/// per cell, the squared distance in cells to the nearest `true` cell's centre.
pub fn distance_transform(width: usize, height: usize, obstacle: &[bool]) -> Vec<f64> {
    let mut d: Vec<f64> = obstacle
        .iter()
        .map(|&o| if o { 0.0 } else { f64::INFINITY })
        .collect();
    let mut scratch = Scratch::new(width.max(height));
    // Columns, then rows.
    let mut column = vec![0.0; height];
    for x in 0..width {
        for y in 0..height {
            column[y] = d[y * width + x];
        }
        scratch.transform(&mut column);
        for y in 0..height {
            d[y * width + x] = column[y];
        }
    }
    for row in d.chunks_mut(width) {
        scratch.transform(row);
    }
    d
}

/// Buffers for the 1-D transform.
struct Scratch {
    v: Vec<usize>,
    z: Vec<f64>,
    out: Vec<f64>,
}

impl Scratch {
    fn new(n: usize) -> Scratch {
        Scratch {
            v: vec![0; n],
            z: vec![0.0; n + 1],
            out: vec![0.0; n],
        }
    }

    /// f(q) = min over p of (q − p)² + f(p), in place: the lower envelope of the
    /// parabolas rooted at the finite samples.
    fn transform(&mut self, f: &mut [f64]) {
        let n = f.len();
        let Some(first) = f.iter().position(|v| v.is_finite()) else {
            return; // nothing to measure from: all stay infinite
        };
        let (v, z) = (&mut self.v, &mut self.z);
        let mut k = 0;
        v[0] = first;
        z[0] = f64::NEG_INFINITY;
        z[1] = f64::INFINITY;
        for q in first + 1..n {
            if !f[q].is_finite() {
                continue;
            }
            loop {
                let p = v[k];
                let s =
                    ((f[q] + (q * q) as f64) - (f[p] + (p * p) as f64)) / (2.0 * (q - p) as f64);
                if s <= z[k] && k > 0 {
                    k -= 1;
                    continue;
                }
                if s <= z[k] {
                    // k == 0 and the new parabola hides the first everywhere.
                    v[0] = q;
                    z[1] = f64::INFINITY;
                } else {
                    k += 1;
                    v[k] = q;
                    z[k] = s;
                    z[k + 1] = f64::INFINITY;
                }
                break;
            }
        }
        let out = &mut self.out;
        let mut k = 0;
        for (q, slot) in out.iter_mut().enumerate().take(n) {
            while z[k + 1] < q as f64 {
                k += 1;
            }
            let p = v[k];
            let dq = q as f64 - p as f64;
            *slot = dq * dq + f[p];
        }
        f.copy_from_slice(&out[..n]);
    }
}

/// A map's obstacles for one threshold and unknown rule, with their exact
/// distance transform: the costly part of a planning grid, shared by every
/// radius (each radius's grid is then one pass over it, [`Clearance::inflate`]).
#[derive(Clone, Debug)]
pub struct Clearance {
    width: usize,
    height: usize,
    origin: Point,
    resolution: f64,
    /// Per cell, the squared distance in cells to the nearest obstacle's centre
    /// (an integer, exact in f64; infinite without obstacles).
    distance_squared: Vec<f64>,
}

impl Clearance {
    /// The obstacles of `map`: cells with a value at or above
    /// `occupied_threshold`, unknown ones too if `unknown` is [`Unknown::Blocked`].
    pub fn new(
        map: &OccupancyMap,
        occupied_threshold: i64,
        unknown: Unknown,
    ) -> Result<Clearance, QueryError> {
        if !(1..=100).contains(&occupied_threshold) {
            return Err(QueryError::Threshold(occupied_threshold));
        }
        let obstacle: Vec<bool> = map
            .data
            .iter()
            .map(|&v| is_obstacle(v, occupied_threshold, unknown))
            .collect();
        Ok(Clearance {
            width: map.width,
            height: map.height,
            origin: [map.origin[0], map.origin[1]],
            resolution: map.resolution,
            distance_squared: distance_transform(map.width, map.height, &obstacle),
        })
    }

    /// Bytes this holds (for cache weights).
    pub fn bytes(&self) -> usize {
        self.distance_squared.len() * std::mem::size_of::<f64>()
    }

    /// Which grid a robot of `radius` metres gets: radii of one class give the
    /// same grid, so a cache keyed by class holds each grid once, however many
    /// radii ask for it. A cell is blocked when its squared distance (an
    /// integer) is at most (radius in cells)², that is at most that square's
    /// floor; past the map's diagonal every radius blocks the same cells.
    pub fn radius_class(&self, radius: f64) -> Result<u64, QueryError> {
        if !(radius.is_finite() && radius >= 0.0) {
            return Err(QueryError::Radius(radius));
        }
        let r = radius / self.resolution;
        let (w, h) = ((self.width - 1) as f64, (self.height - 1) as f64);
        let diagonal = w * w + h * h;
        Ok((r * r).min(diagonal + 1.0).floor() as u64)
    }

    /// The planning grid for a robot of `radius` metres: obstacles and every
    /// cell within the radius of one.
    pub fn inflate(&self, radius: f64) -> Result<Inflated, QueryError> {
        if !(radius.is_finite() && radius >= 0.0) {
            return Err(QueryError::Radius(radius));
        }
        let r = radius / self.resolution;
        let blocked = self
            .distance_squared
            .iter()
            .map(|&d2| crate::grid::within_radius(d2, r))
            .collect();
        Ok(Inflated {
            grid: Grid::from_blocked(
                self.width,
                self.height,
                blocked,
                self.origin,
                self.resolution,
            ),
        })
    }
}

impl Inflated {
    /// The planning grid of `map` for a robot of `radius` metres: cells with a
    /// value at or above `occupied_threshold` are obstacles, unknown ones too if
    /// `unknown` is [`Unknown::Blocked`].
    pub fn new(
        map: &OccupancyMap,
        radius: f64,
        occupied_threshold: i64,
        unknown: Unknown,
    ) -> Result<Inflated, QueryError> {
        if !(radius.is_finite() && radius >= 0.0) {
            return Err(QueryError::Radius(radius));
        }
        Clearance::new(map, occupied_threshold, unknown)?.inflate(radius)
    }

    /// Whether the straight segment between two points crosses only free cells.
    pub fn visible(&self, a: Point, b: Point) -> bool {
        visible(&self.grid, a, b)
    }
}

/// Whether a cell of value `v` is an obstacle.
fn is_obstacle(v: i8, occupied_threshold: i64, unknown: Unknown) -> bool {
    match v {
        v if v < 0 => unknown == Unknown::Blocked,
        v => i64::from(v) >= occupied_threshold,
    }
}

/// Whether the straight segment between two points crosses only free cells of
/// `grid`.
pub(crate) fn visible(grid: &Grid, a: Point, b: Point) -> bool {
    // The walk passes on-grid indices only: read the mask by index (the cell's
    // coordinates would cost a division each).
    let mask = grid.blocked_mask();
    let free = |i: usize| !mask[i];
    grid.cell_at(a).is_some() && grid.cell_at(b).is_some() && grid.walk(a, b, free)
}

/// A query's answer.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
#[cfg_attr(feature = "schema", derive(utoipa::ToSchema))]
pub struct PathAnswer {
    /// From start to goal (m): the shortened path's turning points.
    #[cfg_attr(feature = "schema", schema(value_type = Vec<crate::schema::PointSchema>))]
    pub path: Vec<Point>,
    /// Its length (m).
    pub length: f64,
    /// The optimal octile grid path's length before shortening (m).
    pub grid_length: f64,
    /// Nodes the search expanded.
    pub expanded: usize,
}

/// An optimal grid path from `start` to `goal` on `map`, shortened by line of
/// sight: the first and last points are start and goal themselves.
pub fn plan(
    map: &Inflated,
    start: Point,
    goal: Point,
    algorithm: Algorithm,
) -> Result<PathAnswer, QueryError> {
    let g = &map.grid;
    let (s, t) = (free_cell(g, "start", start)?, free_cell(g, "goal", goal)?);
    let found = algorithm
        .run(g, s, t)
        .expect("both endpoints were checked on the grid and free");
    answer(g, start, goal, found)
}

/// The free cell of `grid` under `p`, or why there is none.
pub(crate) fn free_cell(grid: &Grid, which: &'static str, p: Point) -> Result<Cell, QueryError> {
    let o = grid.origin();
    let bounds = [
        o[0],
        o[1],
        o[0] + grid.width() as f64 * grid.resolution(),
        o[1] + grid.height() as f64 * grid.resolution(),
    ];
    let c = grid.cell_at(p).ok_or(QueryError::OffMap {
        which,
        point: p,
        bounds,
    })?;
    if grid.is_blocked(c) {
        return Err(QueryError::Blocked { which, point: p });
    }
    Ok(c)
}

/// A search's path from `start` to `goal` on `grid`, shortened by line of sight;
/// the exact start and goal stand in for their cells' centres.
pub(crate) fn answer(
    grid: &Grid,
    start: Point,
    goal: Point,
    found: crate::search::Search,
) -> Result<PathAnswer, QueryError> {
    let path = found.path.ok_or(QueryError::NoPath)?;
    let mut points: Vec<Point> = path.cells.iter().map(|&c: &Cell| grid.center(c)).collect();
    points[0] = start;
    *points.last_mut().expect("a path holds its start") = goal;
    let shortened = crate::planners::shorten_by(&points, |a, b| visible(grid, a, b));
    let length = polyline_length(&shortened);
    Ok(PathAnswer {
        path: shortened,
        length,
        grid_length: path.cost * grid.resolution(),
        expanded: found.expanded,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn lcg(mut s: u64) -> impl FnMut() -> u64 {
        move || {
            s = s
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            s >> 33
        }
    }

    #[test]
    fn the_distance_transform_is_exact() {
        let mut next = lcg(7);
        for (w, h, percent) in [
            (17, 11, 10),
            (30, 30, 2),
            (1, 9, 30),
            (12, 1, 30),
            (8, 8, 0),
        ] {
            let mask: Vec<bool> = (0..w * h).map(|_| next() % 100 < percent).collect();
            let d = distance_transform(w, h, &mask);
            for y in 0..h {
                for x in 0..w {
                    let brute = (0..w * h)
                        .filter(|&i| mask[i])
                        .map(|i| {
                            let (ox, oy) = ((i % w) as f64, (i / w) as f64);
                            (x as f64 - ox).powi(2) + (y as f64 - oy).powi(2)
                        })
                        .fold(f64::INFINITY, f64::min);
                    assert_eq!(d[y * w + x], brute, "{w}x{h} at ({x}, {y})");
                }
            }
        }
    }

    fn room() -> OccupancyMap {
        // 20 x 10 cells of 0.1 m, origin (-1, -0.5); a wall at column 10 with a gap
        // of 3 cells at rows 7..10; an unknown block at columns 3..5, rows 0..3.
        let (w, h) = (20, 10);
        let mut data = vec![0i8; w * h];
        for y in 0..7 {
            data[y * w + 10] = 100;
        }
        for y in 0..3 {
            for x in 3..5 {
                data[y * w + x] = -1;
            }
        }
        OccupancyMap {
            name: "room".into(),
            resolution: 0.1,
            origin: [-1.0, -0.5, 0.0],
            width: w,
            height: h,
            data,
        }
    }

    #[test]
    fn queries_go_through_the_gap_and_errors_name_the_endpoint() {
        let m = room();
        let inflated = Inflated::new(&m, 0.1, 65, Unknown::Free).unwrap();
        let (s, t) = ([-0.75, -0.35], [0.75, -0.35]);
        for algo in Algorithm::ALL {
            let a = plan(&inflated, s, t, algo).unwrap();
            assert_eq!((a.path[0], *a.path.last().unwrap()), (s, t));
            // Every shortened leg is visible, and shortening never lengthens.
            assert!(a.path.windows(2).all(|w| inflated.visible(w[0], w[1])));
            assert!(a.length <= a.grid_length + 2.0 * 0.1, "{algo}: {a:?}");
            let astar = plan(&inflated, s, t, Algorithm::AStar).unwrap();
            assert!((a.grid_length - astar.grid_length).abs() < 1e-9, "{algo}");
        }
        // At 0.35 m every cell of the 3-cell gap is within the radius of the wall's
        // end (the map's edge is no obstacle, so 0.25 m still passes at the top row).
        let wide = Inflated::new(&m, 0.35, 65, Unknown::Free).unwrap();
        let narrower = Inflated::new(&m, 0.25, 65, Unknown::Free).unwrap();
        assert!(plan(&narrower, s, t, Algorithm::Jps).is_ok());
        assert_eq!(plan(&wide, s, t, Algorithm::Jps), Err(QueryError::NoPath));
        // Radii of one class give one grid; the next class a different one.
        let clearance = Clearance::new(&m, 65, Unknown::Free).unwrap();
        for radius in [0.0, 0.05, 0.1, 0.1414, 0.2, 0.25, 0.35, 3.0, 1e9] {
            let class = clearance.radius_class(radius).unwrap();
            let grid = clearance.inflate(radius).unwrap().grid;
            assert_eq!(
                grid,
                Inflated::new(&m, radius, 65, Unknown::Free).unwrap().grid
            );
            for other in [radius * 0.999, radius * 1.001, radius + 0.01] {
                let same_class = clearance.radius_class(other).unwrap() == class;
                let same_grid = clearance.inflate(other).unwrap().grid == grid;
                assert!(
                    !same_class || same_grid,
                    "{radius} and {other}: one class, two grids"
                );
            }
        }
        assert_eq!(
            clearance.radius_class(1e9).unwrap(),
            clearance.radius_class(1e300).unwrap(),
            "past the diagonal, one class"
        );
        assert!(clearance.radius_class(f64::NAN).is_err());
        let blocked = Inflated::new(&m, 0.0, 65, Unknown::Blocked).unwrap();
        let e = plan(&blocked, [-0.65, -0.45], t, Algorithm::AStar).unwrap_err();
        assert_eq!(
            e,
            QueryError::Blocked {
                which: "start",
                point: [-0.65, -0.45]
            }
        );
        let e = plan(&inflated, s, [1.5, 0.0], Algorithm::AStar).unwrap_err();
        assert!(
            e.to_string()
                .starts_with("goal (1.5, 0) is off the map (x -1 to 1"),
            "{e}"
        );
        assert_eq!(
            Inflated::new(&m, -1.0, 65, Unknown::Free).unwrap_err(),
            QueryError::Radius(-1.0)
        );
        assert_eq!(
            Inflated::new(&m, 0.1, 0, Unknown::Free).unwrap_err(),
            QueryError::Threshold(0)
        );
    }
}
