//! Exact shortest paths for a disc robot among boxes and circles: the oracle (docs/planners.md).
//!
//! Grown by the clearance r, a circle of radius R becomes a disc of radius R + r, and
//! a box becomes a rounded rectangle: the convex hull of four discs of radius r at its
//! corners. The boundary of the free space is therefore made of arcs of these discs
//! and of straight pieces that are common tangents of two of them, and a shortest
//! path is a chain of tangent segments and arcs (a *tangent graph*): it leaves the
//! start along a tangent to some disc, follows that disc's arc in one sense (clockwise
//! or counter-clockwise), leaves along a common tangent that keeps the sense, and so
//! on, until a tangent reaches the goal.
//!
//! A* runs over the tangent points (with their sense), generating edges lazily as a
//! point is expanded: arc on the current disc to where a tangent leaves, then the
//! tangent. An edge is kept only if both pieces keep the clearance from every shape
//! (exact tests: closed forms for arcs against discs and rectangles, parry2d-backed
//! distances for segments) and stay inside the bounds shrunk by r. A uniform grid over
//! the shapes keeps each test to the shapes near it, which matters for BARN's few
//! hundred cylinders.
//!
//! The length is exact. The polyline handed to a driver replaces each arc by the
//! tangent lines of a circumscribed polygon (at most [`ARC_STEP`] per side), so a
//! robot following it keeps the clearance; its length exceeds the exact one by
//! about 0.08% of each arc.

use crate::geometry::{dist, point_segment_distance, Point, Shape};
use crate::world::{Bounds, World};
use std::cmp::Reverse;
use std::collections::hash_map::Entry;
use std::collections::{BinaryHeap, HashMap};
use std::f64::consts::{FRAC_PI_2, PI, TAU};

/// Largest angle one side of the polyline replaces along an arc.
pub const ARC_STEP: f64 = PI / 32.0;

const EPS: f64 = 1e-9;

/// The oracle's answer: the exact length and a polyline that drives it.
#[derive(Clone, Debug, PartialEq)]
pub struct ShortestPath {
    /// Exact length of the shortest path (m): tangent segments plus arcs.
    pub length: f64,
    /// Start, the tangent points and the circumscribed arc vertices, goal.
    pub waypoints: Vec<Point>,
}

/// A grown disc: a circle obstacle grown by r, or a box corner with radius r.
#[derive(Clone, Copy, Debug)]
struct Disc {
    center: Point,
    radius: f64,
}

impl Disc {
    fn at(&self, theta: f64) -> Point {
        [
            self.center[0] + self.radius * theta.cos(),
            self.center[1] + self.radius * theta.sin(),
        ]
    }

    fn angle_of(&self, p: Point) -> f64 {
        (p[1] - self.center[1]).atan2(p[0] - self.center[0])
    }
}

/// The signed arc angle from `theta` to `leave` going round in `sense` (+1
/// counter-clockwise), in [0, 2π) times the sense; a hair short of a full turn
/// (rounding of a zero arc) counts as zero.
fn sweep_between(theta: f64, leave: f64, sense: i8) -> f64 {
    let mut s = ((leave - theta) * f64::from(sense)).rem_euclid(TAU);
    if s > TAU - 1e-9 {
        s = 0.0;
    }
    s * f64::from(sense)
}

/// Whether angle `phi` lies on the arc from `theta0` sweeping `sweep` (signed).
fn on_arc(phi: f64, theta0: f64, sweep: f64) -> bool {
    ((phi - theta0) * sweep.signum()).rem_euclid(TAU) <= sweep.abs()
}

/// The least distance from a point of the arc to `q`, in closed form: the circle's
/// nearest point to `q` if the arc holds it, else the nearer end.
fn arc_point_distance(d: &Disc, theta0: f64, sweep: f64, q: Point) -> f64 {
    let to_q = dist(d.center, q);
    if to_q > 0.0 && on_arc(d.angle_of(q), theta0, sweep) || to_q == 0.0 {
        return (to_q - d.radius).abs();
    }
    dist(d.at(theta0), q).min(dist(d.at(theta0 + sweep), q))
}

/// Whether the arc (in a frame where the rectangle is axis-aligned, centred at the
/// origin, half sizes `hx`, `hy`) meets the rectangle's open interior.
fn arc_meets_rect(center: Point, radius: f64, theta0: f64, sweep: f64, hx: f64, hy: f64) -> bool {
    let inside = |p: Point| p[0].abs() < hx && p[1].abs() < hy;
    let at = |t: f64| [center[0] + radius * t.cos(), center[1] + radius * t.sin()];
    if inside(at(theta0)) || inside(at(theta0 + sweep)) {
        return true;
    }
    // Otherwise the arc enters through an edge: intersect the circle with each edge
    // line and keep the crossings on both the edge and the arc.
    let edges = [
        ([-hx, -hy], [hx, -hy]),
        ([hx, -hy], [hx, hy]),
        ([hx, hy], [-hx, hy]),
        ([-hx, hy], [-hx, -hy]),
    ];
    edges.iter().any(|&(a, b)| {
        let d = [b[0] - a[0], b[1] - a[1]];
        let f = [a[0] - center[0], a[1] - center[1]];
        let qa = d[0] * d[0] + d[1] * d[1];
        let qb = 2.0 * (f[0] * d[0] + f[1] * d[1]);
        let qc = f[0] * f[0] + f[1] * f[1] - radius * radius;
        let disc = qb * qb - 4.0 * qa * qc;
        if disc <= 0.0 {
            // Missing or grazing the edge's line never enters the interior.
            return false;
        }
        let root = disc.sqrt();
        [(-qb - root) / (2.0 * qa), (-qb + root) / (2.0 * qa)]
            .iter()
            .any(|&t| {
                (0.0..=1.0).contains(&t) && {
                    let p = [a[0] + t * d[0], a[1] + t * d[1]];
                    on_arc((p[1] - center[1]).atan2(p[0] - center[0]), theta0, sweep)
                }
            })
    })
}

/// The shapes in a uniform grid of square cells, each cell listing the shapes whose
/// bounding box grown by the clearance overlaps it.
struct ShapeGrid<'a> {
    shapes: &'a [Shape],
    clearance: f64,
    bounds: Bounds,
    origin: Point,
    cell: f64,
    nx: usize,
    ny: usize,
    cells: Vec<Vec<u32>>,
    /// Per shape, the query that last tested it (each query tests a shape once).
    seen: Vec<u32>,
    query: u32,
}

impl<'a> ShapeGrid<'a> {
    fn new(shapes: &'a [Shape], clearance: f64, bounds: Bounds) -> Self {
        let extent = (bounds.max[0] - bounds.min[0]).max(bounds.max[1] - bounds.min[1]);
        let mean_reach = if shapes.is_empty() {
            extent
        } else {
            shapes.iter().map(|s| s.circumradius()).sum::<f64>() / shapes.len() as f64 + clearance
        };
        // About one grown shape per cell, but never finer than 1/256 of the world.
        let cell = (2.0 * mean_reach).clamp(extent / 256.0, extent.max(1e-6));
        let origin = bounds.min;
        let nx = ((bounds.max[0] - origin[0]) / cell).ceil().max(1.0) as usize;
        let ny = ((bounds.max[1] - origin[1]) / cell).ceil().max(1.0) as usize;
        let mut grid = ShapeGrid {
            shapes,
            clearance,
            bounds,
            origin,
            cell,
            nx,
            ny,
            cells: vec![vec![]; nx * ny],
            seen: vec![0; shapes.len()],
            query: 0,
        };
        for (i, s) in shapes.iter().enumerate() {
            let (lo, hi) = s.aabb();
            let grow = clearance + 1e-6;
            let (x0, y0) = grid.cell_of([lo[0] - grow, lo[1] - grow]);
            let (x1, y1) = grid.cell_of([hi[0] + grow, hi[1] + grow]);
            for y in y0..=y1 {
                for x in x0..=x1 {
                    grid.cells[y * nx + x].push(i as u32);
                }
            }
        }
        grid
    }

    /// The cell holding `p`, clamped to the grid.
    fn cell_of(&self, p: Point) -> (usize, usize) {
        let f = |v: f64, o: f64, n: usize| ((v - o) / self.cell).floor().clamp(0.0, (n - 1) as f64);
        (
            f(p[0], self.origin[0], self.nx) as usize,
            f(p[1], self.origin[1], self.ny) as usize,
        )
    }

    fn inside(&self, p: Point) -> bool {
        self.bounds.contains(p, self.clearance - EPS)
    }

    fn next_query(&mut self) -> u32 {
        self.query = self.query.wrapping_add(1);
        if self.query == 0 {
            self.seen.fill(0);
            self.query = 1;
        }
        self.query
    }

    /// Whether a point keeps the clearance from every shape and the bounds.
    fn point_free(&self, p: Point) -> bool {
        let (x, y) = self.cell_of(p);
        self.inside(p)
            && self.cells[y * self.nx + x].iter().all(|&i| {
                self.shapes[i as usize].signed_distance_to_point(p) >= self.clearance - EPS
            })
    }

    /// Whether the segment keeps the clearance from every shape and the bounds.
    /// The cells are walked along the segment (Amanatides and Woo's traversal).
    fn segment_free(&mut self, a: Point, b: Point) -> bool {
        if !self.inside(a) || !self.inside(b) {
            return false;
        }
        let q = self.next_query();
        let (mut cx, mut cy) = self.cell_of(a);
        let end = self.cell_of(b);
        let d = [b[0] - a[0], b[1] - a[1]];
        let axis = |v: f64, o: f64, c: usize, dv: f64| -> (i64, f64, f64) {
            if dv > 0.0 {
                let next = o + (c + 1) as f64 * self.cell;
                (1, (next - v) / dv, self.cell / dv)
            } else if dv < 0.0 {
                let next = o + c as f64 * self.cell;
                (-1, (next - v) / dv, -self.cell / dv)
            } else {
                (0, f64::INFINITY, f64::INFINITY)
            }
        };
        let (sx, mut tx, dtx) = axis(a[0], self.origin[0], cx, d[0]);
        let (sy, mut ty, dty) = axis(a[1], self.origin[1], cy, d[1]);
        for _ in 0..(self.nx + self.ny + 2) {
            for &i in &self.cells[cy * self.nx + cx] {
                let i = i as usize;
                if self.seen[i] == q {
                    continue;
                }
                self.seen[i] = q;
                let s = &self.shapes[i];
                // Cheap acceptance by the circumscribed circle first.
                if point_segment_distance(s.center(), a, b) - s.circumradius() < self.clearance
                    && s.distance_to_segment(a, b) < self.clearance - EPS
                {
                    return false;
                }
            }
            if (cx, cy) == end {
                break;
            }
            let step_x = tx < ty;
            let (nx, ny) = if step_x {
                tx += dtx;
                (cx as i64 + sx, cy as i64)
            } else {
                ty += dty;
                (cx as i64, cy as i64 + sy)
            };
            if nx < 0 || ny < 0 || nx >= self.nx as i64 || ny >= self.ny as i64 {
                break;
            }
            (cx, cy) = (nx as usize, ny as usize);
        }
        true
    }

    /// Whether the arc of `d` from `theta0` sweeping `sweep` keeps the clearance
    /// from every shape (its own included: a corner's arc is free only where the
    /// corner is the box's nearest point) and the bounds.
    fn arc_free(&mut self, d: &Disc, theta0: f64, sweep: f64) -> bool {
        if !self.inside(d.at(theta0)) || !self.inside(d.at(theta0 + sweep)) {
            return false;
        }
        for k in 0..4 {
            let extreme = k as f64 * FRAC_PI_2;
            if on_arc(extreme, theta0, sweep) && !self.inside(d.at(extreme)) {
                return false;
            }
        }
        let q = self.next_query();
        let r = self.clearance - EPS;
        let (x0, y0) = self.cell_of([d.center[0] - d.radius, d.center[1] - d.radius]);
        let (x1, y1) = self.cell_of([d.center[0] + d.radius, d.center[1] + d.radius]);
        for y in y0..=y1 {
            for x in x0..=x1 {
                for &i in &self.cells[y * self.nx + x] {
                    let i = i as usize;
                    if self.seen[i] == q {
                        continue;
                    }
                    self.seen[i] = q;
                    if !arc_clear_of(&self.shapes[i], d, theta0, sweep, r) {
                        return false;
                    }
                }
            }
        }
        true
    }
}

/// Whether every point of the arc is at least `r` from the shape.
fn arc_clear_of(s: &Shape, d: &Disc, theta0: f64, sweep: f64, r: f64) -> bool {
    match s {
        Shape::Circle(c) => arc_point_distance(d, theta0, sweep, c.center) - c.radius >= r,
        Shape::Box(b) => {
            if b.corners()
                .iter()
                .any(|&corner| arc_point_distance(d, theta0, sweep, corner) < r)
            {
                return false;
            }
            // The rest of the grown box: the box stretched by r along either axis.
            let (sin, cos) = b.yaw.sin_cos();
            let rel = [d.center[0] - b.center[0], d.center[1] - b.center[1]];
            let local = [cos * rel[0] + sin * rel[1], -sin * rel[0] + cos * rel[1]];
            let t0 = theta0 - b.yaw;
            let (hx, hy) = (0.5 * b.size[0], 0.5 * b.size[1]);
            !arc_meets_rect(local, d.radius, t0, sweep, hx + r, hy)
                && !arc_meets_rect(local, d.radius, t0, sweep, hx, hy + r)
        }
    }
}

/// The grown discs whose arcs a shortest path can follow.
fn grown_discs(shapes: &[Shape], clearance: f64) -> Vec<Disc> {
    let mut discs = vec![];
    for s in shapes {
        match s {
            Shape::Box(b) => discs.extend(b.corners().map(|center| Disc {
                center,
                radius: clearance,
            })),
            Shape::Circle(c) => discs.push(Disc {
                center: c.center,
                radius: c.radius + clearance,
            }),
        }
    }
    discs
}

/// The tangents from point `p` to disc `d`, as (tangent point, sense on the disc)
/// for a path that comes from `p`; a path leaving the disc toward `p` uses the same
/// points with the sense reversed. Sense +1 is counter-clockwise.
fn point_tangents(p: Point, d: &Disc) -> Option<[(Point, i8); 2]> {
    let to_p = dist(p, d.center);
    if to_p <= d.radius {
        return None;
    }
    let phi = d.angle_of(p);
    let alpha = (d.radius / to_p).acos();
    Some([(d.at(phi + alpha), 1), (d.at(phi - alpha), -1)])
}

/// The directed common tangents from disc `a` to disc `b`: (leaving point on `a`,
/// sense on `a`, arriving point on `b`, sense on `b`). Up to four: two outer (same
/// sense) and two inner (opposite senses).
fn bitangents(a: &Disc, b: &Disc) -> impl Iterator<Item = (Point, i8, Point, i8)> {
    let d = [b.center[0] - a.center[0], b.center[1] - a.center[1]];
    let len = (d[0] * d[0] + d[1] * d[1]).sqrt();
    let mut out = [None; 4];
    if len > 0.0 {
        let u = [d[0] / len, d[1] / len];
        let mut k = 0;
        for side in [1.0f64, -1.0] {
            // The line n·x = k is at signed distance radius_a from a's centre and
            // side * radius_b from b's; so n·d = (side * rb - ra) / |d| * |d|.
            let h = (side * b.radius - a.radius) / len;
            if h.abs() > 1.0 {
                k += 2;
                continue;
            }
            let w = (1.0 - h * h).sqrt();
            for perp in [1.0, -1.0] {
                let n = [h * u[0] - perp * w * u[1], h * u[1] + perp * w * u[0]];
                let ta = [a.center[0] - a.radius * n[0], a.center[1] - a.radius * n[1]];
                let tb = [
                    b.center[0] - side * b.radius * n[0],
                    b.center[1] - side * b.radius * n[1],
                ];
                let travel = [tb[0] - ta[0], tb[1] - ta[1]];
                let along = n[0] * travel[1] - n[1] * travel[0];
                if along.abs() > 1e-12 {
                    let s = along.signum();
                    out[k] = Some((ta, -s as i8, tb, (-side * s) as i8));
                }
                k += 1;
            }
        }
    }
    out.into_iter().flatten()
}

/// One point of the search: a tangent point on a disc with the sense the path
/// follows the disc in, or the start or the goal.
struct Node {
    point: Point,
    /// Index into the discs, or `NONE` for start and goal.
    disc: u32,
    theta: f64,
    sense: i8,
    g: f64,
    parent: u32,
    /// Angle on the parent's disc where the segment to this node leaves it.
    leave: f64,
    closed: bool,
    /// Whether the segment into this node was tested and found free.
    segment_ok: Option<bool>,
}

/// A candidate edge out of the node being expanded: the arc on its disc, then the
/// segment from `leave_at` to `to`.
struct Edge {
    /// The node reached (see `index` in [`shortest_path`]); `None` for the goal.
    key: Option<(u32, u32, u8)>,
    /// Signed arc angle on the current disc (0 from the start).
    sweep: f64,
    /// Angle on the current disc where the segment leaves.
    leave: f64,
    leave_at: Point,
    to: Point,
    /// Disc reached and the sense it is followed in (for the goal: the sense left).
    disc: u32,
    sense: i8,
}

impl Edge {
    fn straight(key: Option<(u32, u32, u8)>, from: Point, to: Point, disc: u32, sense: i8) -> Self {
        Edge {
            key,
            sweep: 0.0,
            leave: 0.0,
            leave_at: from,
            to,
            disc,
            sense,
        }
    }
}

const NONE: u32 = u32::MAX;
const START: usize = 0;
const GOAL: usize = 1;

/// The shortest path from `start` to `goal` keeping `clearance` (> 0) from every shape
/// and from the bounds, or `None` if there is none, an endpoint is too close, or the
/// clearance is not a positive finite number. (With zero clearance a segment could
/// cross a box between two of its corners unnoticed, since distances are unsigned.)
///
/// ```
/// use pathlab_core::geometry::Circle;
/// use pathlab_core::world::{Bounds, World};
/// let world = World {
///     name: "one".into(),
///     bounds: Bounds { min: [-5.0, -5.0], max: [5.0, 5.0] },
///     start: [-3.0, 0.0],
///     goal: [3.0, 0.0],
///     obstacles: vec![Circle { center: [0.0, 0.0], radius: 1.0 }.into()],
///     walls: vec![],
///     reference_path: vec![],
/// };
/// // Grown to 1.5 m: two tangents of √(3² − 1.5²) and an arc of 60°.
/// let p = pathlab_core::visibility::shortest_path(&world, 0.5, world.start, world.goal).unwrap();
/// let exact = 2.0 * (9.0f64 - 2.25).sqrt() + 1.5 * std::f64::consts::PI / 3.0;
/// assert!((p.length - exact).abs() < 1e-9);
/// ```
pub fn shortest_path(
    world: &World,
    clearance: f64,
    start: Point,
    goal: Point,
) -> Option<ShortestPath> {
    if !(clearance.is_finite() && clearance > 0.0) {
        return None;
    }
    let shapes: Vec<Shape> = world.shapes().copied().collect();
    let mut grid = ShapeGrid::new(&shapes, clearance, world.bounds);
    if !grid.point_free(start) || !grid.point_free(goal) {
        return None;
    }
    let discs = grown_discs(&shapes, clearance);
    let endpoint = |point| Node {
        point,
        disc: NONE,
        theta: 0.0,
        sense: 0,
        g: f64::INFINITY,
        parent: NONE,
        leave: 0.0,
        closed: false,
        segment_ok: None,
    };
    let mut nodes = vec![endpoint(start), endpoint(goal)];
    nodes[START].g = 0.0;
    // A node's key: (disc left, disc reached, which tangent), so a tangent's segment
    // is tested once however many paths reach its start.
    let mut index: HashMap<(u32, u32, u8), u32> = HashMap::new();
    let mut goal_segment: HashMap<(u32, i8), bool> = HashMap::new();
    let mut open = BinaryHeap::new();
    open.push(Reverse((dist(start, goal).to_bits(), START as u32)));
    while let Some(Reverse((_, u))) = open.pop() {
        let u = u as usize;
        if nodes[u].closed {
            continue;
        }
        nodes[u].closed = true;
        if u == GOAL {
            return Some(trace(&nodes, &discs));
        }
        let (here, g_u, from) = (nodes[u].point, nodes[u].g, nodes[u].disc);
        let mut relax = |nodes: &mut Vec<Node>,
                         grid: &mut ShapeGrid,
                         open: &mut BinaryHeap<Reverse<(u64, u32)>>,
                         e: Edge| {
            let arc = if from == NONE {
                0.0
            } else {
                discs[from as usize].radius * e.sweep.abs()
            };
            let g = g_u + arc + dist(e.leave_at, e.to);
            let v = match e.key {
                None => GOAL,
                Some(key) => match index.entry(key) {
                    Entry::Occupied(slot) => *slot.get() as usize,
                    Entry::Vacant(slot) => {
                        nodes.push(Node {
                            disc: e.disc,
                            theta: discs[e.disc as usize].angle_of(e.to),
                            sense: e.sense,
                            ..endpoint(e.to)
                        });
                        slot.insert(nodes.len() as u32 - 1);
                        nodes.len() - 1
                    }
                },
            };
            if nodes[v].closed || g >= nodes[v].g {
                return;
            }
            let segment_ok = match e.key {
                None => *goal_segment
                    .entry((from, e.sense))
                    .or_insert_with(|| grid.segment_free(e.leave_at, e.to)),
                Some(_) => *nodes[v]
                    .segment_ok
                    .get_or_insert_with(|| grid.segment_free(e.leave_at, e.to)),
            };
            let arc_ok = from == NONE
                || e.sweep == 0.0
                || grid.arc_free(&discs[from as usize], nodes[u].theta, e.sweep);
            if segment_ok && arc_ok {
                let n = &mut nodes[v];
                n.g = g;
                n.parent = u as u32;
                n.leave = e.leave;
                open.push(Reverse(((g + dist(e.to, goal)).to_bits(), v as u32)));
            }
        };
        if from == NONE {
            relax(
                &mut nodes,
                &mut grid,
                &mut open,
                Edge::straight(None, here, goal, NONE, 0),
            );
            for (j, d) in discs.iter().enumerate() {
                for (k, (t, sense)) in point_tangents(here, d).into_iter().flatten().enumerate() {
                    let key = Some((NONE, j as u32, k as u8));
                    relax(
                        &mut nodes,
                        &mut grid,
                        &mut open,
                        Edge::straight(key, here, t, j as u32, sense),
                    );
                }
            }
            continue;
        }
        let (d, theta, sense) = (&discs[from as usize], nodes[u].theta, nodes[u].sense);
        // The arc from here, in this node's sense, to the angle a tangent leaves at.
        let sweep_to = |leave: f64| sweep_between(theta, leave, sense);
        if let Some(tangents) = point_tangents(goal, d) {
            for (t, s) in tangents {
                // Reversed: leaving the disc toward the goal.
                if -s == sense {
                    let leave = d.angle_of(t);
                    let edge = Edge {
                        key: None,
                        sweep: sweep_to(leave),
                        leave,
                        leave_at: t,
                        to: goal,
                        disc: NONE,
                        sense,
                    };
                    relax(&mut nodes, &mut grid, &mut open, edge);
                }
            }
        }
        for (j, other) in discs.iter().enumerate() {
            if j == from as usize {
                continue;
            }
            for (k, (ta, sa, tb, sb)) in bitangents(d, other).enumerate() {
                if sa != sense {
                    continue;
                }
                let leave = d.angle_of(ta);
                let edge = Edge {
                    key: Some((from, j as u32, k as u8)),
                    sweep: sweep_to(leave),
                    leave,
                    leave_at: ta,
                    to: tb,
                    disc: j as u32,
                    sense: sb,
                };
                relax(&mut nodes, &mut grid, &mut open, edge);
            }
        }
    }
    None
}

/// The path to the goal, as its exact length and a drivable polyline.
fn trace(nodes: &[Node], discs: &[Disc]) -> ShortestPath {
    let mut chain = vec![GOAL];
    while *chain.last().unwrap() != START {
        chain.push(nodes[*chain.last().unwrap()].parent as usize);
    }
    chain.reverse();
    let mut waypoints = vec![nodes[START].point];
    for pair in chain.windows(2) {
        let (u, v) = (&nodes[pair[0]], &nodes[pair[1]]);
        if u.disc != NONE {
            let d = &discs[u.disc as usize];
            let sweep = sweep_between(u.theta, v.leave, u.sense);
            let sides = (sweep.abs() / ARC_STEP).ceil() as usize;
            if sides > 0 {
                // Vertices where consecutive tangent lines meet, outside the arc.
                let step = sweep / sides as f64;
                let radius = d.radius / (0.5 * step).cos();
                for k in 0..sides {
                    let a = u.theta + (k as f64 + 0.5) * step;
                    waypoints.push([
                        d.center[0] + radius * a.cos(),
                        d.center[1] + radius * a.sin(),
                    ]);
                }
                waypoints.push(d.at(v.leave));
            }
        }
        waypoints.push(v.point);
    }
    waypoints.dedup();
    ShortestPath {
        length: nodes[GOAL].g,
        waypoints,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::geometry::polyline_length;
    use crate::geometry::{Circle, OrientedBox};

    fn world(obstacles: Vec<Shape>, start: Point, goal: Point) -> World {
        World {
            name: "t".into(),
            bounds: Bounds {
                min: [-5.0, -5.0],
                max: [5.0, 5.0],
            },
            start,
            goal,
            obstacles,
            walls: vec![],
            reference_path: vec![],
        }
    }

    /// The drivable polyline keeps the clearance and is at most 0.1% longer.
    fn check_polyline(w: &World, clearance: f64, p: &ShortestPath) {
        let clear = crate::metrics::clearance(w.shapes(), &w.bounds, &p.waypoints);
        assert!(clear >= clearance - 1e-6, "clearance {clear} < {clearance}");
        let l = polyline_length(&p.waypoints);
        assert!(
            l >= p.length - 1e-9 && l <= p.length * 1.001,
            "{l} vs {}",
            p.length
        );
    }

    #[test]
    fn around_one_box_in_closed_form() {
        let w = world(
            vec![OrientedBox::axis_aligned([0.0, 0.0], [2.0, 2.0]).into()],
            [-3.0, 0.0],
            [3.0, 0.0],
        );
        assert!(shortest_path(&w, 0.0, w.start, w.goal).is_none());
        // A tangent from the start to the corner disc at (−1, 1), its arc up to the
        // top face, the face, and the same mirrored.
        for r in [1e-6, 0.3, 0.9] {
            let p = shortest_path(&w, r, w.start, w.goal).unwrap();
            let d2 = 5.0f64;
            let arc = 0.5f64.atan() + (r / d2.sqrt()).asin();
            let expect = 2.0 * ((d2 - r * r).sqrt() + r * arc) + 2.0;
            assert!(
                (p.length - expect).abs() < 1e-9,
                "{r}: {} vs {expect}",
                p.length
            );
            check_polyline(&w, r, &p);
        }
    }

    #[test]
    fn around_a_rotated_box_and_circles() {
        // A 45° box: the path passes over its top corner's disc.
        let b = OrientedBox {
            center: [0.0, 0.0],
            size: [2.0, 2.0],
            yaw: PI / 4.0,
        };
        let w = world(vec![b.into()], [-3.0, 0.0], [3.0, 0.0]);
        let r = 0.4;
        let p = shortest_path(&w, r, w.start, w.goal).unwrap();
        // Corner at (0, √2), disc radius r: tangents from (±3, 0) and the arc between.
        let c = [0.0, 2f64.sqrt()];
        let d = dist(c, w.start);
        let tangent = (d * d - r * r).sqrt();
        // Heading of the start's tangent minus the mirror heading.
        let heading = (c[1] / 3.0).atan() + (r / d).asin();
        let expect = 2.0 * tangent + r * 2.0 * heading;
        assert!((p.length - expect).abs() < 1e-9, "{} vs {expect}", p.length);
        check_polyline(&w, r, &p);
        // Two overlapping circles act as one obstacle: around both, never between.
        let w = world(
            vec![
                Circle {
                    center: [0.0, -0.6],
                    radius: 0.5,
                }
                .into(),
                Circle {
                    center: [0.0, 0.6],
                    radius: 0.5,
                }
                .into(),
            ],
            [-3.0, 0.0],
            [3.0, 0.0],
        );
        let p = shortest_path(&w, 0.2, w.start, w.goal).unwrap();
        let rho = 0.7;
        let d = dist([0.0, 0.6], w.start);
        let heading = (0.6f64 / 3.0).atan() + (rho / d).asin();
        let expect = 2.0 * (d * d - rho * rho).sqrt() + rho * 2.0 * heading;
        assert!((p.length - expect).abs() < 1e-9, "{} vs {expect}", p.length);
        check_polyline(&w, 0.2, &p);
    }

    #[test]
    fn walled_in_or_too_close_has_no_path() {
        // A ring of circles around the goal, closer than twice the clearance.
        let ring: Vec<Shape> = (0..16)
            .map(|k| {
                let a = k as f64 * TAU / 16.0;
                Circle {
                    center: [2.0 + a.cos(), a.sin()],
                    radius: 0.15,
                }
                .into()
            })
            .collect();
        let w = world(ring, [-3.0, 0.0], [2.0, 0.0]);
        assert!(shortest_path(&w, 0.1, w.start, w.goal).is_none());
        // The gaps (2 sin(π/16) − 0.3 = 0.09 m between rims) let 0.04 m through,
        // beside the circle that faces the start.
        let p = shortest_path(&w, 0.04, w.start, w.goal).unwrap();
        check_polyline(&w, 0.04, &p);
        let reference = polygon_reference(&w, 0.04, 256).unwrap();
        assert!(p.length > 5.0 && p.length <= reference && reference - p.length < 1e-3);
        assert!(shortest_path(&w, 0.046, w.start, w.goal).is_none());
        assert!(polygon_reference(&w, 0.046, 64).is_none());
        // A start inside the grown shape, or out of bounds.
        assert!(shortest_path(&w, 0.05, [2.0, 0.9], w.goal).is_none());
        assert!(shortest_path(&w, 0.05, [-4.99, 0.0], w.goal).is_none());
        assert!(shortest_path(&w, f64::NAN, w.start, w.goal).is_none());
    }

    /// The visibility graph this oracle replaced: grown shapes as circumscribed
    /// polygons of `sides` per circle, vertices joined by straight segments that keep
    /// the clearance. Its paths are valid, so its length bounds the exact one from
    /// above, and it converges to it as the polygons refine.
    fn polygon_reference(w: &World, clearance: f64, sides: usize) -> Option<f64> {
        let shapes: Vec<Shape> = w.shapes().copied().collect();
        let step = TAU / sides as f64;
        let mut nodes = vec![w.start, w.goal];
        for (i, s) in shapes.iter().enumerate() {
            let mut ring = vec![];
            match s {
                Shape::Box(b) => {
                    let radius = clearance / (0.5 * step).cos();
                    for (k, corner) in b.corners().iter().enumerate() {
                        let start = b.yaw + PI + k as f64 * FRAC_PI_2;
                        for j in 0..=sides / 4 {
                            let a = start + j as f64 * step;
                            ring.push([corner[0] + radius * a.cos(), corner[1] + radius * a.sin()]);
                        }
                    }
                }
                Shape::Circle(c) => {
                    let radius = (c.radius + clearance) / (0.5 * step).cos();
                    for j in 0..sides {
                        let a = j as f64 * step;
                        ring.push([
                            c.center[0] + radius * a.cos(),
                            c.center[1] + radius * a.sin(),
                        ]);
                    }
                }
            }
            for p in ring {
                let notch = shapes
                    .iter()
                    .enumerate()
                    .any(|(j, o)| j != i && o.signed_distance_to_point(p) < clearance + 1e-6);
                if w.bounds.contains(p, clearance - EPS) && !notch {
                    nodes.push(p);
                }
            }
        }
        let ok = |a: Point, b: Point| {
            shapes
                .iter()
                .all(|s| s.distance_to_segment(a, b) >= clearance - EPS)
        };
        let n = nodes.len();
        let mut g = vec![f64::INFINITY; n];
        let mut closed = vec![false; n];
        g[0] = 0.0;
        loop {
            let u = (0..n)
                .filter(|&i| !closed[i] && g[i].is_finite())
                .min_by(|&a, &b| g[a].total_cmp(&g[b]))?;
            if u == 1 {
                return Some(g[1]);
            }
            closed[u] = true;
            for v in 0..n {
                let gv = g[u] + dist(nodes[u], nodes[v]);
                if !closed[v] && gv < g[v] && ok(nodes[u], nodes[v]) {
                    g[v] = gv;
                }
            }
        }
    }

    /// Random worlds of boxes and circles: the exact length is at most the fine
    /// polygon graph's and within its approximation error (about δ²/12 of each arc),
    /// and the polyline keeps the clearance.
    #[test]
    fn agrees_with_a_fine_polygon_graph_on_random_worlds() {
        let mut next = {
            let mut s = 0x9e37_79b9_7f4a_7c15u64;
            move || {
                s ^= s << 13;
                s ^= s >> 7;
                s ^= s << 17;
                (s >> 11) as f64 / (1u64 << 53) as f64
            }
        };
        let mut found = 0;
        for case in 0..12 {
            let shapes: Vec<Shape> = (0..5)
                .map(|k| {
                    let center = [-3.0 + 6.0 * next(), -3.0 + 6.0 * next()];
                    if (k + case) % 2 == 0 {
                        Circle {
                            center,
                            radius: 0.2 + 0.8 * next(),
                        }
                        .into()
                    } else {
                        OrientedBox {
                            center,
                            size: [0.3 + 2.0 * next(), 0.3 + 2.0 * next()],
                            yaw: PI * next(),
                        }
                        .into()
                    }
                })
                .collect();
            let w = world(
                shapes,
                [-4.5, -4.0 + 8.0 * next()],
                [4.5, -4.0 + 8.0 * next()],
            );
            let r = 0.05 + 0.3 * next();
            let exact = shortest_path(&w, r, w.start, w.goal);
            let reference = polygon_reference(&w, r, 256);
            match (exact, reference) {
                (Some(p), Some(l)) => {
                    found += 1;
                    assert!(p.length <= l + 1e-9, "case {case}: {} > {l}", p.length);
                    assert!(l - p.length < 1e-3, "case {case}: {} vs {l}", p.length);
                    check_polyline(&w, r, &p);
                }
                (None, None) => {}
                (e, r) => panic!("case {case}: exact {e:?}, polygons {r:?}"),
            }
        }
        assert!(found >= 8, "{found}");
    }
}
