//! NavFn, move_base's global planner as BARN runs it: a navigation function
//! (an interpolated Dijkstra potential) over the global costmap, spread from
//! the robot's cell until it reaches the goal's, and the path found by
//! descending its gradient from the goal back to the robot.
//!
//! Costs translate as navfn's ROS adapter does: a costmap cost c below the
//! inscribed value costs `50 + 0.8 c` (at most 253), inscribed and lethal cells
//! are walls, unknown cells (with `allow_unknown`) cost 253, and the seven
//! cells along the map's edge are walls. A cell's potential comes from its
//! lowest neighbour across each axis with the planar-wave update: `ta + h` when
//! the two differ by at least the cell's cost h, else `ta + h (-0.2301 q² +
//! 0.5307 q + 0.704)` with `q = (tc - ta) / h`. Cells are taken in bands of
//! potential 100 wide (twice the neutral cost), the order navfn uses.
//!
//! The wave is order-dependent (a cell's update reads its neighbours as the
//! pass has left them so far), so its speed comes from memory, not from
//! skipping work: each cell's potential, cost and queued flag sit together in
//! eight bytes, so the wave touches three cache lines per update where three
//! arrays made it touch nine, and the queues hold 32-bit indices.
//! `reference.rs` keeps the implementation before that change, and the tests
//! hold every plan of this one to it, bit for bit.

use super::costmap::{Costmap, INSCRIBED, NO_INFORMATION};
use crate::geometry::Point;

/// The cost of a free cell.
pub const NEUTRAL: u8 = 50;
/// The share of a costmap cost a cell adds.
pub const FACTOR: f32 = 0.8;
/// A wall.
pub const OBSTACLE: u8 = 254;
/// The potential of a cell not reached.
const POT_HIGH: f32 = 1.0e10;
/// Cells along each edge that are walls.
const BORDER: usize = 7;
/// A step of the gradient descent (cells).
const PATH_STEP: f64 = 0.5;

#[cfg(test)]
mod reference;

/// What a plan is made from: robot cell, goal cell, costmap version.
type PlanKey = (usize, usize, u64);

/// One cell of the navigation function.
#[derive(Clone, Copy, Debug)]
struct Cell {
    /// The potential (`POT_HIGH` until reached).
    pot: f32,
    /// navfn's cost, a whole number as navfn keeps it.
    cost: u8,
    /// Whether the cell waits in a queue.
    pending: bool,
}

/// Cell indices, with a slot for every cell of the map from the start: the
/// wave pushes without growing a vector, and keeps the length in a register
/// through a pass (see [`wave_pass`]).
#[derive(Clone, Debug, Default)]
struct Queue {
    slots: Vec<u32>,
    len: usize,
}

impl Queue {
    fn with_room(cells: usize) -> Queue {
        Queue {
            slots: vec![0; cells],
            len: 0,
        }
    }

    fn push(&mut self, i: usize) {
        self.slots[self.len] = i as u32;
        self.len += 1;
    }

    fn as_slice(&self) -> &[u32] {
        &self.slots[..self.len]
    }

    fn is_empty(&self) -> bool {
        self.len == 0
    }

    fn clear(&mut self) {
        self.len = 0;
    }
}

/// A planner's buffers, kept between plans (same map size each time).
#[derive(Clone, Debug, Default)]
pub struct NavFn {
    n: usize,
    cells: Vec<Cell>,
    /// The cells of this pass; a cell is queued in one place at a time, so
    /// none of the queues outgrows the map.
    current: Queue,
    /// The cells for the next pass: below the band's threshold, and above.
    bands: [Queue; 2],
    /// Cells the wave gave a potential (to reset before the next).
    touched: Queue,
    /// The costmap version `cost` was translated from.
    version: Option<u64>,
    /// The last plan and what it was made from (robot cell, goal cell,
    /// costmap version): the same inputs give the same plan.
    last: Option<(PlanKey, Option<Vec<Point>>)>,
    /// Cells whose potential was expanded by the last plan.
    pub expanded: usize,
    /// The implementation before issue 33, run beside this one on every
    /// plan in the tests.
    #[cfg(test)]
    reference: Box<reference::NavFn>,
}

/// Plans held to the reference so far, by every test of the crate.
#[cfg(test)]
static CHECKED: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);

impl NavFn {
    /// A planner with no buffers yet.
    pub fn new() -> NavFn {
        NavFn::default()
    }

    /// The plan from `start` to `goal` over `map` (world points, the goal
    /// last), or `None` when navfn finds none.
    pub fn plan(
        &mut self,
        map: &Costmap,
        start: Point,
        goal: Point,
        allow_unknown: bool,
    ) -> Option<Vec<Point>> {
        let plan = self.plan_fast(map, start, goal, allow_unknown);
        #[cfg(test)]
        {
            let want = self.reference.plan(map, start, goal, allow_unknown);
            let bits = |p: &Option<Vec<Point>>| {
                p.as_ref()
                    .map(|p| p.iter().map(|q| q.map(f64::to_bits)).collect::<Vec<_>>())
            };
            assert_eq!(
                bits(&plan),
                bits(&want),
                "NavFn's plan left the reference's"
            );
            assert_eq!(self.expanded, self.reference.expanded, "expansions differ");
            CHECKED.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        }
        plan
    }

    fn plan_fast(
        &mut self,
        map: &Costmap,
        start: Point,
        goal: Point,
        allow_unknown: bool,
    ) -> Option<Vec<Point>> {
        let n = map.cells;
        let (sx, sy) = map.cell_of(start)?;
        let (gx, gy) = map.cell_of(goal)?;
        // On the map's edge rows navfn's walls are everywhere around: no plan
        // (and no neighbour lookups past the edge).
        let inner = |x: usize, y: usize| x >= 1 && y >= 1 && x + 1 < n && y + 1 < n;
        if !inner(sx, sy) || !inner(gx, gy) {
            return None;
        }
        let key = (sy * n + sx, gy * n + gx, map.version());
        self.expanded = 0;
        if let Some((k, plan)) = &self.last {
            if *k == key && self.n == n {
                return plan.as_ref().map(|p| {
                    let mut p = p.clone();
                    *p.last_mut().expect("a plan ends at its goal") = goal;
                    p
                });
            }
        }
        let plan = self.compute(map, (sx, sy), (gx, gy), goal, allow_unknown);
        self.last = Some((key, plan.clone()));
        plan
    }

    fn compute(
        &mut self,
        map: &Costmap,
        (sx, sy): (usize, usize),
        (gx, gy): (usize, usize),
        goal: Point,
        allow_unknown: bool,
    ) -> Option<Vec<Point>> {
        let n = map.cells;
        self.prepare(map, allow_unknown);
        // The robot's own cell is cleared first, as NavfnROS does (for this
        // plan only: the translated copy is kept for the next).
        let robot = sy * n + sx;
        let robot_cost = self.cells[robot].cost;
        self.cells[robot].cost = NEUTRAL;
        let target = gy * n + gx;
        if self.cells[target].cost >= OBSTACLE {
            self.cells[robot].cost = robot_cost;
            return None;
        }
        self.propagate(robot, target);
        let path = if self.cells[target].pot >= POT_HIGH {
            None
        } else {
            self.descend(target, robot)
        };
        self.cells[robot].cost = robot_cost;
        let mut path = path?;
        path.reverse();
        let mut out: Vec<Point> = path
            .into_iter()
            .map(|[x, y]| {
                [
                    map.origin[0] + (x + 0.5) * map.resolution,
                    map.origin[1] + (y + 0.5) * map.resolution,
                ]
            })
            .collect();
        out.push(goal);
        Some(out)
    }

    /// Resets the potential and brings the translated costs up to the map's
    /// version (only the cells that changed, when the map can say which).
    fn prepare(&mut self, map: &Costmap, allow_unknown: bool) {
        let n = map.cells;
        let window = if self.n != n {
            self.n = n;
            let wall = Cell {
                pot: POT_HIGH,
                cost: OBSTACLE,
                pending: false,
            };
            self.cells = vec![wall; n * n];
            self.current = Queue::with_room(n * n);
            self.bands = [Queue::with_room(n * n), Queue::with_room(n * n)];
            self.touched = Queue::with_room(n * n);
            self.version = None;
            None
        } else {
            // Only what the last wave reached (a cell it queued but never
            // reached stays queued: navfn as pathlab has always run it).
            for &i in self.touched.as_slice() {
                let cell = &mut self.cells[i as usize];
                cell.pot = POT_HIGH;
                cell.pending = false;
            }
            self.touched.clear();
            match self.version.and_then(|v| map.changed_since(v)) {
                Some(None) => return,
                Some(Some(w)) => Some(w),
                None => None,
            }
        };
        self.version = Some(map.version());
        let last = n as i64 - 1;
        let ([x0, y0], [x1, y1]) = window.unwrap_or(([0, 0], [last, last]));
        let (x0, y0) = (x0.clamp(0, last) as usize, y0.clamp(0, last) as usize);
        let (x1, y1) = (x1.clamp(0, last) as usize, y1.clamp(0, last) as usize);
        // navfn's cost of each costmap cost, once per plan instead of once
        // per cell.
        let translated: [u8; 256] = std::array::from_fn(|c| {
            let c = c as u8;
            if c < INSCRIBED {
                // Truncated to a whole cost, as navfn stores it.
                ((f32::from(NEUTRAL) + FACTOR * f32::from(c)) as u8).min(OBSTACLE - 1)
            } else if c == NO_INFORMATION && allow_unknown {
                OBSTACLE - 1
            } else {
                OBSTACLE
            }
        });
        let costs = map.costs();
        for y in y0..=y1 {
            let row = y * n;
            let cells = &mut self.cells[row + x0..=row + x1];
            let costs = &costs[row + x0..=row + x1];
            if y < BORDER || y + BORDER >= n {
                cells.iter_mut().for_each(|cell| cell.cost = OBSTACLE);
                continue;
            }
            for (x, (cell, &c)) in (x0..).zip(cells.iter_mut().zip(costs)) {
                cell.cost = if x < BORDER || x + BORDER >= n {
                    OBSTACLE
                } else {
                    translated[usize::from(c)]
                };
            }
        }
    }

    /// Spreads the potential from `from` until `until` has one (or nothing is
    /// left to spread).
    fn propagate(&mut self, from: usize, until: usize) {
        let n = self.n;
        let mut current = std::mem::take(&mut self.current);
        let mut bands = std::mem::take(&mut self.bands);
        current.clear();
        bands[0].clear();
        bands[1].clear();
        self.cells[from].pot = 0.0;
        self.touched.push(from);
        for k in [from - 1, from + 1, from - n, from + n] {
            let cell = &mut self.cells[k];
            if !cell.pending && cell.cost < OBSTACLE {
                cell.pending = true;
                current.push(k);
            }
        }
        let increment = 2.0 * f32::from(NEUTRAL);
        let mut threshold = f32::from(OBSTACLE);
        let mut expanded = 0;
        let max_cycles = (n * n / 20).max(2 * n);
        for _ in 0..max_cycles {
            if current.is_empty() && bands[1].is_empty() {
                break;
            }
            for &i in current.as_slice() {
                self.cells[i as usize].pending = false;
            }
            expanded += current.len;
            let [below, above] = &mut bands;
            wave_pass(
                &mut self.cells,
                n,
                current.as_slice(),
                threshold,
                [below, above],
                &mut self.touched,
            );
            current.clear();
            std::mem::swap(&mut current, &mut bands[0]);
            if current.is_empty() {
                threshold += increment;
                std::mem::swap(&mut current, &mut bands[1]);
            }
            if self.cells[until].pot < POT_HIGH {
                break;
            }
        }
        self.expanded = expanded;
        self.current = current;
        self.bands = bands;
    }

    /// The normalised downhill gradient at cell `i` (zero where flat or unreached).
    fn gradient(&self, i: usize) -> [f64; 2] {
        let n = self.n;
        let p = |k: usize| self.cells[k].pot;
        let here = p(i);
        let (mut dx, mut dy) = (0.0f64, 0.0f64);
        let reached = |k: usize| p(k) < POT_HIGH;
        if here >= POT_HIGH {
            // Off the reached region: point toward any reached neighbour.
            if reached(i - 1) {
                dx = -f64::from(OBSTACLE);
            } else if reached(i + 1) {
                dx = f64::from(OBSTACLE);
            }
            if reached(i - n) {
                dy = -f64::from(OBSTACLE);
            } else if reached(i + n) {
                dy = f64::from(OBSTACLE);
            }
        } else {
            if reached(i - 1) {
                dx += f64::from(p(i - 1) - here);
            }
            if reached(i + 1) {
                dx += f64::from(here - p(i + 1));
            }
            if reached(i - n) {
                dy += f64::from(p(i - n) - here);
            }
            if reached(i + n) {
                dy += f64::from(here - p(i + n));
            }
        }
        let norm = dx.hypot(dy);
        if norm > 0.0 {
            [dx / norm, dy / norm]
        } else {
            [0.0, 0.0]
        }
    }

    /// Descends the potential from cell `from` to cell `to`: half-cell steps
    /// along the interpolated gradient, or a step to the lowest of the eight
    /// neighbours where a neighbour is unreached or the path turns back on
    /// itself. Points are in cell units (cell x's centre at x).
    fn descend(&self, from: usize, to: usize) -> Option<Vec<[f64; 2]>> {
        let n = self.n;
        let max_steps = 4 * n;
        let mut pos = [(from % n) as f64, (from / n) as f64];
        let target = [(to % n) as f64, (to / n) as f64];
        let mut path = Vec::new();
        for _ in 0..max_steps {
            let (cx, cy) = (pos[0].round() as usize, pos[1].round() as usize);
            let nearest = cy * n + cx;
            if nearest == to || self.cells[nearest].pot < f32::from(NEUTRAL) {
                path.push(target);
                return Some(path);
            }
            if cx < 1 || cy < 1 || cx + 2 > n || cy + 2 > n {
                return None;
            }
            path.push(pos);
            let (bx, by) = (pos[0].floor() as usize, pos[1].floor() as usize);
            let base = by * n + bx;
            let corners = [base, base + 1, base + n, base + n + 1];
            let ring = [
                nearest - n - 1,
                nearest - n,
                nearest - n + 1,
                nearest - 1,
                nearest + 1,
                nearest + n - 1,
                nearest + n,
                nearest + n + 1,
            ];
            let oscillating = path.len() > 2 && {
                let k = path.len();
                (path[k - 1][0] - path[k - 3][0]).abs() < 1e-6
                    && (path[k - 1][1] - path[k - 3][1]).abs() < 1e-6
            };
            let unreached = corners
                .iter()
                .chain(&ring)
                .any(|&k| self.cells[k].pot >= POT_HIGH);
            let (fx, fy) = (pos[0] - bx as f64, pos[1] - by as f64);
            let g = corners.map(|k| self.gradient(k));
            let gx = (1.0 - fy) * ((1.0 - fx) * g[0][0] + fx * g[1][0])
                + fy * ((1.0 - fx) * g[2][0] + fx * g[3][0]);
            let gy = (1.0 - fy) * ((1.0 - fx) * g[0][1] + fx * g[1][1])
                + fy * ((1.0 - fx) * g[2][1] + fx * g[3][1]);
            let norm = gx.hypot(gy);
            // navfn gives up on a flat gradient (a ridge where two wavefronts
            // meet exactly); this steps to the lowest neighbour instead.
            if unreached || oscillating || norm < 1e-9 {
                let best = ring
                    .iter()
                    .copied()
                    .min_by(|&a, &b| self.cells[a].pot.total_cmp(&self.cells[b].pot))
                    .expect("eight neighbours");
                if self.cells[best].pot >= POT_HIGH {
                    return None;
                }
                pos = [(best % n) as f64, (best / n) as f64];
                continue;
            }
            pos = [
                pos[0] + PATH_STEP * gx / norm,
                pos[1] + PATH_STEP * gy / norm,
            ];
        }
        None
    }
}

/// One pass of the wave over `current`: the planar-wave update of each cell
/// in turn (each reading its neighbours as the pass has left them), the
/// neighbours it lowers enough queued in the band below `threshold` or
/// above it, the cells reached for the first time in `touched`. The
/// queues' lengths stay in registers. (Each update reads what the one
/// before it wrote, so the pass runs at the latency of one update's
/// arithmetic. The queue pushes are branch-free (1.09x on the stacks); a
/// wholly branch-free pass was slower, and so were a branch-free choice of
/// the update's form and of the band: those branches are predicted well
/// enough to let the processor run ahead of the chain.)
fn wave_pass(
    cells: &mut [Cell],
    n: usize,
    current: &[u32],
    threshold: f32,
    [below, above]: [&mut Queue; 2],
    touched: &mut Queue,
) {
    let (mut below_len, mut above_len, mut touched_len) = (below.len, above.len, touched.len);
    let (below_slots, above_slots, touched_slots) =
        (&mut below.slots, &mut above.slots, &mut touched.slots);
    let inv_sqrt2 = std::f32::consts::FRAC_1_SQRT_2;
    for &i in current {
        let i = i as usize;
        let here = cells[i];
        if here.cost >= OBSTACLE {
            continue;
        }
        let h = f32::from(here.cost);
        let (l, r, u, d) = (
            cells[i - 1].pot,
            cells[i + 1].pot,
            cells[i - n].pot,
            cells[i + n].pot,
        );
        let tc = l.min(r);
        let ta = u.min(d);
        let (low, gap) = if tc < ta {
            (tc, ta - tc)
        } else {
            (ta, tc - ta)
        };
        let pot = if gap >= h {
            low + h
        } else {
            let q = gap / h;
            low + h * (-0.2301 * q * q + 0.5307 * q + 0.7040)
        };
        if pot >= here.pot {
            continue;
        }
        touched_slots[touched_len] = i as u32;
        touched_len += usize::from(here.pot >= POT_HIGH);
        cells[i].pot = pot;
        let (slots, len) = if pot < threshold {
            (&mut *below_slots, &mut below_len)
        } else {
            (&mut *above_slots, &mut above_len)
        };
        // Whether each neighbour is queued is a coin toss to a branch
        // predictor, so it is computed, not branched on: the index is written
        // at the queue's end every time and the length grows only if queued.
        // (A queue never fills: the border cells are never queued.)
        for (k, neighbour) in [(i - 1, l), (i + 1, r), (i - n, u), (i + n, d)] {
            let cell = &mut cells[k];
            let queue = (neighbour > pot + inv_sqrt2 * f32::from(cell.cost))
                & !cell.pending
                & (cell.cost < OBSTACLE);
            cell.pending |= queue;
            slots[*len] = k as u32;
            *len += usize::from(queue);
        }
    }
    below.len = below_len;
    above.len = above_len;
    touched.len = touched_len;
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::polyline_length;
    use crate::movebase::costmap::CostmapConfig;
    use crate::sim::lidar::Scan;

    fn map() -> Costmap {
        Costmap::new(
            CostmapConfig {
                resolution: 0.05,
                size: 10.0,
                rolling: false,
                obstacle_range: 2.5,
                raytrace_range: 3.0,
                inflation_radius: 0.30,
                cost_scaling_factor: 10.0,
                inscribed_radius: 0.265,
            },
            [0.0, 0.0],
        )
    }

    /// On an empty map the navigation function is close to Euclidean: the
    /// path is nearly straight and its length nearly the distance.
    #[test]
    fn an_open_map_gives_a_straight_path() {
        let mut nav = NavFn::new();
        let (a, b) = ([-3.0, -2.0], [3.0, 2.5]);
        let path = nav.plan(&map(), a, b, true).unwrap();
        let straight = crate::geometry::dist(a, b);
        let length = polyline_length(&path);
        assert!(length < straight * 1.03, "{length} vs {straight}");
        for p in &path {
            let t = ((p[0] - a[0]) * (b[0] - a[0]) + (p[1] - a[1]) * (b[1] - a[1]))
                / (straight * straight);
            let on = [a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])];
            assert!(
                crate::geometry::dist(*p, on) < 0.15,
                "{p:?} strays from the line"
            );
        }
    }

    /// Random maps, built as the stack builds them (scans from random places,
    /// with returns and misses, some walls beyond the obstacle range), and
    /// random plans on them from one planner, its buffers kept from plan to
    /// plan as in a run: every plan and expansion count is the reference's
    /// (`plan` compares them in the tests), and plans are made at all.
    #[test]
    fn random_maps_plan_as_the_reference_does() {
        use proptest::prelude::*;
        use proptest::test_runner::{Config, TestRunner};
        let mut runner = TestRunner::new(Config {
            cases: 24,
            ..Config::default()
        });
        let point = || (-4.9f64..4.9, -4.9f64..4.9).prop_map(|(x, y)| [x, y]);
        let scan = (
            point(),
            prop::collection::vec((0.0f64..6.3, prop::option::of(0.05f64..3.5)), 1..200),
        );
        let plans = prop::collection::vec((point(), point(), any::<bool>()), 1..6);
        let script = prop::collection::vec((scan, plans), 1..8);
        let made = std::sync::atomic::AtomicUsize::new(0);
        runner
            .run(&script, |script| {
                let mut m = map();
                let mut nav = NavFn::new();
                let fp = [[-0.1, -0.1], [0.1, -0.1], [0.1, 0.1], [-0.1, 0.1]];
                for ((origin, beams), plans) in script {
                    let s = Scan {
                        origin,
                        heading: 0.0,
                        full_circle: true,
                        directions: beams.iter().map(|b| [b.0.cos(), b.0.sin()]).collect(),
                        ranges: beams.iter().map(|b| b.1).collect(),
                    };
                    m.update(&s, [origin[0], origin[1], 0.0], &fp);
                    for (a, b, unknown) in plans {
                        if nav.plan(&m, a, b, unknown).is_some() {
                            made.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                        }
                    }
                }
                Ok(())
            })
            .unwrap();
        assert!(
            made.into_inner() > 20,
            "too few of the random plans succeed"
        );
    }

    /// Both stacks' runs in a paper world, every global plan held to the
    /// reference's (the recorded costmaps of real runs).
    #[test]
    fn the_stacks_plan_as_the_reference_does() {
        use std::sync::atomic::Ordering;
        let world = crate::world::builtin("medium").unwrap();
        let params = crate::run::Params::default();
        for planner in ["dwa", "mppi"] {
            let before = CHECKED.load(Ordering::Relaxed);
            let run = crate::run::execute(&world, planner, 1, 0, &params, None).unwrap();
            let checked = CHECKED.load(Ordering::Relaxed) - before;
            assert!(
                run.stats.planner.expansions > 0,
                "{planner}: {:?}",
                run.stats
            );
            assert!(checked >= 20, "{planner}: {checked} plans checked");
        }
    }

    /// A start or goal off the map, or on its edge, has no plan (and no panic).
    #[test]
    fn the_edge_has_no_plan() {
        let mut nav = NavFn::new();
        let m = map();
        for (a, b) in [
            ([-4.99, 0.0], [3.0, 0.0]),
            ([0.0, 0.0], [4.99, 4.99]),
            ([0.0, 0.0], [7.0, 0.0]),
            ([-4.8, 0.0], [3.0, 0.0]),
        ] {
            assert_eq!(nav.plan(&m, a, b, true), None, "{a:?} -> {b:?}");
        }
    }

    /// A wall the scan marks is gone around, keeping clear of its inflation;
    /// a goal walled in has no plan.
    #[test]
    fn a_wall_is_gone_around() {
        let mut m = map();
        // A wall along x = 0 from y = -2 to y = 2, seen from (-1, 0).
        let ys: Vec<f64> = (0..=80).map(|k| -2.0 + 0.05 * f64::from(k)).collect();
        let directions: Vec<Point> = ys
            .iter()
            .map(|&y| {
                let d = (1.0f64).hypot(y);
                [1.0 / d, y / d]
            })
            .collect();
        let ranges = ys.iter().map(|&y| Some((1.0f64).hypot(y))).collect();
        let scan = Scan {
            origin: [-1.0, 0.0],
            heading: 0.0,
            full_circle: true,
            directions,
            ranges,
        };
        let fp = [[-0.01, -0.01], [0.01, -0.01], [0.01, 0.01], [-0.01, 0.01]];
        m.update(&scan, [-1.0, 0.0, 0.0], &fp);
        let mut nav = NavFn::new();
        let path = nav.plan(&m, [-1.0, 0.0], [1.0, 0.0], true).unwrap();
        assert!(
            path.iter().any(|p| p[1].abs() > 2.0),
            "the path does not go round the wall"
        );
        for p in &path {
            let (x, y) = m.cell_of(*p).unwrap();
            assert!(
                m.cost(x, y) < INSCRIBED,
                "{p:?} is inside the inflated wall"
            );
        }
        assert!(polyline_length(&path) > 4.0);
    }
}
