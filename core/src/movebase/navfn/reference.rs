//! NavFn as it was before issue 33 made it fast (commit 238733f), kept
//! verbatim for the tests: the fast one must give the same plan, to the bit,
//! and expand the same cells, on every call.

#![allow(dead_code)]

use super::{FACTOR, NEUTRAL, OBSTACLE};
use crate::geometry::Point;
use crate::movebase::costmap::{Costmap, INSCRIBED, NO_INFORMATION};

/// The potential of a cell not reached.
const POT_HIGH: f32 = 1.0e10;
/// Cells along each edge that are walls.
const BORDER: usize = 7;
/// A step of the gradient descent (cells).
const PATH_STEP: f64 = 0.5;

/// What a plan is made from: robot cell, goal cell, costmap version.
type PlanKey = (usize, usize, u64);

/// A planner's buffers, kept between plans (same map size each time).
#[derive(Clone, Debug, Default)]
pub struct NavFn {
    n: usize,
    /// navfn's cell costs, whole numbers as navfn keeps them (a byte each).
    cost: Vec<u8>,
    current: Vec<usize>,
    next: Vec<usize>,
    over: Vec<usize>,
    pot: Vec<f32>,
    pending: Vec<bool>,
    touched: Vec<usize>,
    /// The costmap version `cost` was translated from.
    version: Option<u64>,
    /// The last plan and what it was made from (robot cell, goal cell,
    /// costmap version): the same inputs give the same plan.
    last: Option<(PlanKey, Option<Vec<Point>>)>,
    /// Cells whose potential was expanded by the last plan.
    pub expanded: usize,
}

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
        let robot_cost = self.cost[robot];
        self.cost[robot] = NEUTRAL;
        let target = gy * n + gx;
        if self.cost[target] >= OBSTACLE {
            self.cost[robot] = robot_cost;
            return None;
        }
        self.propagate(robot, target);
        let path = if self.pot[target] >= POT_HIGH {
            None
        } else {
            self.descend(target, robot)
        };
        self.cost[robot] = robot_cost;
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
            self.cost = vec![OBSTACLE; n * n];
            self.pot = vec![POT_HIGH; n * n];
            self.pending = vec![false; n * n];
            self.touched.clear();
            self.version = None;
            None
        } else {
            for &i in &self.touched {
                self.pot[i] = POT_HIGH;
                self.pending[i] = false;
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
        let costs = map.costs();
        for y in y0..=y1 {
            let row = y * n;
            for x in x0..=x1 {
                let i = row + x;
                self.cost[i] = if y < BORDER || y + BORDER >= n || x < BORDER || x + BORDER >= n {
                    OBSTACLE
                } else {
                    let c = costs[i];
                    if c < INSCRIBED {
                        // Truncated to a whole cost, as navfn stores it.
                        ((f32::from(NEUTRAL) + FACTOR * f32::from(c)) as u8).min(OBSTACLE - 1)
                    } else if c == NO_INFORMATION && allow_unknown {
                        OBSTACLE - 1
                    } else {
                        OBSTACLE
                    }
                };
            }
        }
    }

    /// Spreads the potential from `from` until `until` has one (or nothing is
    /// left to spread).
    fn propagate(&mut self, from: usize, until: usize) {
        let n = self.n;
        let mut current = std::mem::take(&mut self.current);
        let mut next = std::mem::take(&mut self.next);
        let mut over = std::mem::take(&mut self.over);
        current.clear();
        next.clear();
        over.clear();
        self.pot[from] = 0.0;
        self.touched.push(from);
        for k in [from - 1, from + 1, from - n, from + n] {
            self.push(k, &mut current);
        }
        let increment = 2.0 * f32::from(NEUTRAL);
        let mut threshold = f32::from(OBSTACLE);
        let mut expanded = 0;
        let max_cycles = (n * n / 20).max(2 * n);
        for _ in 0..max_cycles {
            if current.is_empty() && over.is_empty() {
                break;
            }
            for &i in &current {
                self.pending[i] = false;
            }
            for &i in &current {
                expanded += 1;
                self.update(i, threshold, &mut next, &mut over);
            }
            current.clear();
            std::mem::swap(&mut current, &mut next);
            if current.is_empty() {
                threshold += increment;
                std::mem::swap(&mut current, &mut over);
            }
            if self.pot[until] < POT_HIGH {
                break;
            }
        }
        self.expanded = expanded;
        self.current = current;
        self.next = next;
        self.over = over;
    }

    #[inline]
    fn push(&mut self, i: usize, into: &mut Vec<usize>) {
        if !self.pending[i] && self.cost[i] < OBSTACLE {
            self.pending[i] = true;
            into.push(i);
        }
    }

    /// The planar-wave update of cell `i`; neighbours it lowers enough are
    /// queued in the band below `threshold` or above it.
    #[inline]
    fn update(&mut self, i: usize, threshold: f32, next: &mut Vec<usize>, over: &mut Vec<usize>) {
        let n = self.n;
        if self.cost[i] >= OBSTACLE {
            return;
        }
        let h = f32::from(self.cost[i]);
        let (l, r, u, d) = (
            self.pot[i - 1],
            self.pot[i + 1],
            self.pot[i - n],
            self.pot[i + n],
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
        if pot >= self.pot[i] {
            return;
        }
        if self.pot[i] >= POT_HIGH {
            self.touched.push(i);
        }
        self.pot[i] = pot;
        let into = if pot < threshold { next } else { over };
        let inv_sqrt2 = std::f32::consts::FRAC_1_SQRT_2;
        for (k, neighbour) in [(i - 1, l), (i + 1, r), (i - n, u), (i + n, d)] {
            if neighbour > pot + inv_sqrt2 * f32::from(self.cost[k]) {
                self.push(k, into);
            }
        }
    }

    /// The normalised downhill gradient at cell `i` (zero where flat or unreached).
    fn gradient(&self, i: usize) -> [f64; 2] {
        let n = self.n;
        let p = &self.pot;
        let here = p[i];
        let (mut dx, mut dy) = (0.0f64, 0.0f64);
        let reached = |k: usize| p[k] < POT_HIGH;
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
                dx += f64::from(p[i - 1] - here);
            }
            if reached(i + 1) {
                dx += f64::from(here - p[i + 1]);
            }
            if reached(i - n) {
                dy += f64::from(p[i - n] - here);
            }
            if reached(i + n) {
                dy += f64::from(here - p[i + n]);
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
            if nearest == to || self.pot[nearest] < f32::from(NEUTRAL) {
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
                .any(|&k| self.pot[k] >= POT_HIGH);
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
                    .min_by(|&a, &b| self.pot[a].total_cmp(&self.pot[b]))
                    .expect("eight neighbours");
                if self.pot[best] >= POT_HIGH {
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
