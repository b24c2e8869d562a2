//! Planning with the robot's rectangle, turned with it, for where the disc
//! that covers it finds no way (`psofs-fast`): A* over (cell, heading) on the
//! known map, then the plan's turning points pulled straight.
//!
//! The robot is its rectangle grown by the safety margin. A map cell is in its
//! way when the cell is occupied and its centre lies within that rectangle
//! grown by half a cell (an occupied cell is the obstacle, centre to centre,
//! as the map's inflation discs count it), or when the rectangle leaves the
//! map. Unknown cells are free (the freespace assumption, as for the disc).
//!
//! A state is a cell and one of 16 headings: those of the steps to the 16
//! nearest cells around ((1,0), (2,1), (1,1), (1,2), ...), so that driving
//! along a heading goes from cell centre to cell centre. A move is one such
//! step (cost: its length; the cells it passes beside must be clear too); a
//! turn in place goes to the next heading either way (cost: the metres the
//! robot would drive in the time it takes, at `max_speed` over
//! `max_turn_rate`, plus one cell, so that the plan does not wiggle), allowed
//! when the rectangle is clear at both headings and halfway between. For the
//! search the rectangle's cells are laid out once per heading and half
//! heading (32 masks of the map, each the occupied cells dilated by the
//! rectangle at that angle); the pulled route is checked exactly, pose by
//! pose, at the angles it drives and turns through.

use crate::geometry::{dist, Point};
use crate::grid::Cell;
use crate::sim::map::KnownMap;
use crate::sim::robot::wrap_angle;
use std::cmp::Reverse;
use std::collections::BinaryHeap;

/// The rectangle planned with: half its length along the heading, half its
/// width (m), margin included.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Rect {
    pub(crate) half_length: f64,
    pub(crate) half_width: f64,
}

/// A route for the rectangle: its turning points after the robot's position,
/// the goal last, and the states the search expanded.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Route {
    pub(crate) points: Vec<Point>,
    pub(crate) expanded: usize,
}

/// The 16 steps, in order of angle.
const STEPS: [(i32, i32); 16] = [
    (1, 0),
    (2, 1),
    (1, 1),
    (1, 2),
    (0, 1),
    (-1, 2),
    (-1, 1),
    (-2, 1),
    (-1, 0),
    (-2, -1),
    (-1, -1),
    (-1, -2),
    (0, -1),
    (1, -2),
    (1, -1),
    (2, -1),
];
const HEADINGS: usize = STEPS.len();

fn heading_angle(h: usize) -> f64 {
    let (dx, dy) = STEPS[h % HEADINGS];
    f64::from(dy).atan2(f64::from(dx))
}

/// Angle `k` of the 32 masks: heading `k / 2`, or halfway to the next one.
fn mask_angle(k: usize) -> f64 {
    let h = k / 2;
    let a = heading_angle(h);
    if k.is_multiple_of(2) {
        a
    } else {
        a + 0.5 * wrap_angle(heading_angle(h + 1) - a)
    }
}

/// The cells (relative to the robot's) in the way of the rectangle at `angle`.
fn footprint(angle: f64, body: Rect, res: f64) -> Vec<(i32, i32)> {
    let (hl, hw) = (body.half_length + 0.5 * res, body.half_width + 0.5 * res);
    let n = (hl.hypot(hw) / res).ceil() as i32;
    let (s, c) = angle.sin_cos();
    let mut out = vec![];
    for dy in -n..=n {
        for dx in -n..=n {
            let (x, y) = (f64::from(dx) * res, f64::from(dy) * res);
            if (c * x + s * y).abs() <= hl && (-s * x + c * y).abs() <= hw {
                out.push((dx, dy));
            }
        }
    }
    out
}

/// Whether the rectangle (not grown) at `p`, its heading's (cos, sin), lies
/// on the grid.
pub(crate) fn on_map(g: &crate::grid::Grid, p: Point, [c, s]: [f64; 2], body: Rect) -> bool {
    let res = g.resolution();
    let o = g.origin();
    let (w, h) = (g.width() as f64 * res, g.height() as f64 * res);
    [(1.0, 1.0), (1.0, -1.0), (-1.0, 1.0), (-1.0, -1.0)]
        .iter()
        .all(|&(a, b)| {
            let x = p[0] + c * a * body.half_length - s * b * body.half_width - o[0];
            let y = p[1] + s * a * body.half_length + c * b * body.half_width - o[1];
            x >= 0.0 && y >= 0.0 && x <= w && y <= h
        })
}

/// Whether the rectangle at `p` facing `theta` is clear of every occupied cell
/// of `map` (and within it): the exact check, for any pose.
pub(crate) fn pose_clear(map: &KnownMap, p: Point, theta: f64, body: Rect) -> bool {
    let (s, c) = theta.sin_cos();
    clear(map, p, [c, s], body)
}

/// [`pose_clear`] with the heading as its (cos, sin).
pub(crate) fn clear(map: &KnownMap, p: Point, heading: [f64; 2], body: Rect) -> bool {
    let g = map.planning();
    if !on_map(g, p, heading, body) {
        return false;
    }
    let near = Near::of(g, p, heading, body);
    let occupied = map.occupied_mask();
    for y in near.rows() {
        for x in near.columns() {
            if occupied[y * g.width() + x] && near.hits(x, y) {
                return false;
            }
        }
    }
    true
}

/// The cells around a pose that the rectangle can reach, and the exact test
/// of one: its centre within the rectangle grown by half a cell.
struct Near<'a> {
    g: &'a crate::grid::Grid,
    p: Point,
    heading: [f64; 2],
    /// The grown half length and half width.
    half: [f64; 2],
    /// The box of cells within the grown rectangle's reach, inclusive.
    cells: [usize; 4],
}

impl<'a> Near<'a> {
    fn of(g: &'a crate::grid::Grid, p: Point, heading: [f64; 2], body: Rect) -> Near<'a> {
        let res = g.resolution();
        let (hl, hw) = (body.half_length + 0.5 * res, body.half_width + 0.5 * res);
        let o = g.origin();
        // Past rounding: a cell more in the box is only one more tested.
        let reach = (hl * hl + hw * hw).sqrt() + 1e-9;
        let cell = |v: f64, o: f64, n: usize| {
            (((v - o) / res).floor().max(0.0) as usize).min(n.saturating_sub(1))
        };
        Near {
            g,
            p,
            heading,
            half: [hl, hw],
            cells: [
                cell(p[0] - reach, o[0], g.width()),
                cell(p[1] - reach, o[1], g.height()),
                cell(p[0] + reach, o[0], g.width()),
                cell(p[1] + reach, o[1], g.height()),
            ],
        }
    }

    fn rows(&self) -> std::ops::RangeInclusive<usize> {
        self.cells[1]..=self.cells[3]
    }

    fn columns(&self) -> std::ops::RangeInclusive<usize> {
        self.cells[0]..=self.cells[2]
    }

    #[inline]
    fn hits(&self, x: usize, y: usize) -> bool {
        let q = self.g.center(Cell::new(x as u32, y as u32));
        let (dx, dy) = (q[0] - self.p[0], q[1] - self.p[1]);
        let [c, s] = self.heading;
        (c * dx + s * dy).abs() <= self.half[0] && (-s * dx + c * dy).abs() <= self.half[1]
    }
}

/// A map's occupied cells as bits, 64 to a word, row by row: [`clear`]'s
/// test reads a row's cells near the robot in a word or two and tests only
/// those occupied, where the mask is read a cell at a time.
#[derive(Default)]
pub(crate) struct OccupiedBits {
    words: Vec<u64>,
    /// Words a row.
    stride: usize,
}

impl OccupiedBits {
    /// Made again from the map's mask.
    pub(crate) fn update(&mut self, map: &KnownMap) {
        let g = map.planning();
        let (w, h) = (g.width(), g.height());
        self.stride = w.div_ceil(64);
        self.words.clear();
        self.words.resize(self.stride * h, 0);
        for (row, bits) in map
            .occupied_mask()
            .chunks_exact(w.max(1))
            .zip(self.words.chunks_exact_mut(self.stride.max(1)))
        {
            for (word, cells) in bits.iter_mut().zip(row.chunks(64)) {
                *word = cells
                    .iter()
                    .enumerate()
                    .fold(0, |a, (k, &o)| a | (u64::from(o) << k));
            }
        }
    }

    /// The bits of cells `x0..=x1` of row `y` (at most 64 of them), from bit 0.
    fn span(&self, y: usize, x0: usize, x1: usize) -> u64 {
        let row = &self.words[y * self.stride..(y + 1) * self.stride];
        let (k, b) = (x0 / 64, x0 % 64);
        let mut bits = row[k] >> b;
        if b > 0 && k + 1 < row.len() {
            bits |= row[k + 1] << (64 - b);
        }
        let n = x1 - x0 + 1;
        if n < 64 {
            bits &= (1 << n) - 1;
        }
        bits
    }

    /// [`clear`], with the map's occupied cells as these bits (made from
    /// it since it last changed): the same answer.
    pub(crate) fn clear(&self, map: &KnownMap, p: Point, heading: [f64; 2], body: Rect) -> bool {
        let g = map.planning();
        if !on_map(g, p, heading, body) {
            return false;
        }
        let near = Near::of(g, p, heading, body);
        let [x0, _, x1, _] = near.cells;
        if x1 - x0 >= 64 {
            // Wider than a word: cell by cell.
            return clear(map, p, heading, body);
        }
        for y in near.rows() {
            let mut bits = self.span(y, x0, x1);
            while bits != 0 {
                let x = x0 + bits.trailing_zeros() as usize;
                if near.hits(x, y) {
                    return false;
                }
                bits &= bits - 1;
            }
        }
        true
    }
}

/// Whether the rectangle can drive straight from `a` to `b`, facing `b`,
/// checked every half cell.
pub(crate) fn drive_clear(map: &KnownMap, a: Point, b: Point, body: Rect) -> bool {
    let theta = (b[1] - a[1]).atan2(b[0] - a[0]);
    let step = 0.5 * map.planning().resolution();
    let n = (dist(a, b) / step).ceil().max(1.0) as usize;
    (0..=n).all(|k| {
        let f = k as f64 / n as f64;
        pose_clear(
            map,
            [a[0] + (b[0] - a[0]) * f, a[1] + (b[1] - a[1]) * f],
            theta,
            body,
        )
    })
}

/// Whether the rectangle can turn in place at `p` from `from` to `to` the
/// short way (as the waypoint controller turns), checked every 0.05 rad.
pub(crate) fn turn_clear(map: &KnownMap, p: Point, from: f64, to: f64, body: Rect) -> bool {
    let delta = wrap_angle(to - from);
    let n = (delta.abs() / 0.05).ceil().max(1.0) as usize;
    (0..=n).all(|k| pose_clear(map, p, from + delta * k as f64 / n as f64, body))
}

/// The rectangle's route from `from` (facing `heading`) to `goal` on `map`,
/// or `None` when it has none either. `metres_per_radian` prices a turn in
/// place (see the module's comment).
pub(crate) fn plan(
    map: &KnownMap,
    from: Point,
    heading: f64,
    goal: Point,
    body: Rect,
    metres_per_radian: f64,
) -> Option<Route> {
    let g = map.planning();
    let res = g.resolution();
    let (w, h) = (g.width(), g.height());
    let n = w * h;
    let start = g.cell_at(from)?;
    let target = g.cell_at(goal)?;
    // blocked[k * n + i]: the rectangle at mask angle k on cell i is in the way.
    let occupied = map.occupied_mask();
    let mut blocked = vec![false; 2 * HEADINGS * n];
    for k in 0..2 * HEADINGS {
        let cells = footprint(mask_angle(k), body, res);
        let mask = &mut blocked[k * n..(k + 1) * n];
        // The map's edges: a cell whose rectangle reaches past one.
        let lo_x = cells.iter().map(|c| c.0).min().unwrap_or(0);
        let hi_x = cells.iter().map(|c| c.0).max().unwrap_or(0);
        let lo_y = cells.iter().map(|c| c.1).min().unwrap_or(0);
        let hi_y = cells.iter().map(|c| c.1).max().unwrap_or(0);
        for (i, b) in mask.iter_mut().enumerate() {
            let (x, y) = ((i % w) as i32, (i / w) as i32);
            *b = x + lo_x < 0 || y + lo_y < 0 || x + hi_x >= w as i32 || y + hi_y >= h as i32;
        }
        for (i, _) in occupied.iter().enumerate().filter(|(_, o)| **o) {
            let (ox, oy) = ((i % w) as i32, (i / w) as i32);
            for &(dx, dy) in &cells {
                let (x, y) = (ox - dx, oy - dy);
                if x >= 0 && y >= 0 && (x as usize) < w && (y as usize) < h {
                    mask[y as usize * w + x as usize] = true;
                }
            }
        }
    }
    let free = |k: usize, x: i32, y: i32| {
        x >= 0
            && y >= 0
            && (x as usize) < w
            && (y as usize) < h
            && !blocked[(k % (2 * HEADINGS)) * n + y as usize * w + x as usize]
    };
    let turn_cost: Vec<f64> = (0..HEADINGS)
        .map(|h| {
            wrap_angle(heading_angle(h + 1) - heading_angle(h)).abs() * metres_per_radian + res
        })
        .collect();
    let tc = g.center(target);
    let heuristic = |i: usize| dist(g.center(g.cell(i)), tc);
    let h0 = (0..HEADINGS)
        .min_by(|&a, &b| {
            let da = wrap_angle(heading_angle(a) - heading).abs();
            let db = wrap_angle(heading_angle(b) - heading).abs();
            da.total_cmp(&db)
        })
        .unwrap_or(0);
    let s0 = g.index(start) * HEADINGS + h0;
    let mut cost = vec![f64::INFINITY; n * HEADINGS];
    let mut parent = vec![u32::MAX; n * HEADINGS];
    let mut open = BinaryHeap::new();
    cost[s0] = 0.0;
    open.push(Reverse((heuristic(g.index(start)).to_bits(), s0)));
    let mut expanded = 0;
    let mut reached = None;
    while let Some(Reverse((_, s))) = open.pop() {
        let (i, hd) = (s / HEADINGS, s % HEADINGS);
        if i == g.index(target) {
            reached = Some(s);
            break;
        }
        let here = cost[s];
        if here.is_infinite() {
            continue;
        }
        expanded += 1;
        let (x, y) = ((i % w) as i32, (i / w) as i32);
        let mut relax = |next: usize, c: f64, open: &mut BinaryHeap<_>| {
            if c < cost[next] {
                cost[next] = c;
                parent[next] = s as u32;
                let f = c + heuristic(next / HEADINGS);
                open.push(Reverse((f.to_bits(), next)));
            }
        };
        // Drive one step along the heading.
        let (dx, dy) = STEPS[hd];
        let k = 2 * hd;
        let beside: &[(i32, i32)] = match (dx.abs(), dy.abs()) {
            (1, 1) => &[(dx, 0), (0, dy)],
            (2, 1) => &[(dx.signum(), 0), (dx.signum(), dy)],
            (1, 2) => &[(0, dy.signum()), (dx, dy.signum())],
            _ => &[],
        };
        if free(k, x + dx, y + dy) && beside.iter().all(|&(bx, by)| free(k, x + bx, y + by)) {
            let next = ((y + dy) as usize * w + (x + dx) as usize) * HEADINGS + hd;
            let len = f64::from(dx).hypot(f64::from(dy)) * res;
            relax(next, here + len, &mut open);
        }
        // Turn in place to the next heading either way.
        let left = (hd + 1) % HEADINGS;
        if free(2 * hd + 1, x, y) && free(2 * left, x, y) {
            relax(i * HEADINGS + left, here + turn_cost[hd], &mut open);
        }
        let right = (hd + HEADINGS - 1) % HEADINGS;
        if free(2 * right + 1, x, y) && free(2 * right, x, y) {
            relax(i * HEADINGS + right, here + turn_cost[right], &mut open);
        }
        // Stale heap entries are skipped by cost: a state popped again with a
        // larger f is expanded once more at most, harmlessly.
    }
    let end = reached?;
    // The states back to the start; a turning point wherever the heading changes.
    let mut states = vec![end];
    let mut s = end;
    while s != s0 {
        s = parent[s] as usize;
        if s == u32::MAX as usize {
            return None;
        }
        states.push(s);
    }
    states.reverse();
    let mut turns = vec![];
    for pair in states.windows(2) {
        let (a, b) = (pair[0] / HEADINGS, pair[1] / HEADINGS);
        let c = g.center(g.cell(a));
        if a == b && a != g.index(start) && turns.last() != Some(&c) {
            turns.push(c);
        }
    }
    turns.push(goal);
    Some(Route {
        points: pull(map, from, heading, &turns, body),
        expanded,
    })
}

/// String pulling for the rectangle: from each kept point (the robot's first),
/// on to the farthest later turning point it can turn toward and drive to
/// straight, exactly checked; the next one when none can be (the search's own
/// check then stands).
fn pull(map: &KnownMap, from: Point, heading: f64, turns: &[Point], body: Rect) -> Vec<Point> {
    let mut out = vec![];
    let (mut at, mut facing) = (from, heading);
    let mut i = 0;
    while i < turns.len() {
        let mut j = i;
        for k in (i..turns.len()).rev() {
            let bearing = (turns[k][1] - at[1]).atan2(turns[k][0] - at[0]);
            if turn_clear(map, at, facing, bearing, body) && drive_clear(map, at, turns[k], body) {
                j = k;
                break;
            }
        }
        facing = (turns[j][1] - at[1]).atan2(turns[j][0] - at[0]);
        at = turns[j];
        out.push(at);
        i = j + 1;
    }
    out
}

/// A room with a wall of touching posts across it at x = 2 and one gap of
/// `gap` metres between post surfaces, the only way from the start to the goal.
#[cfg(test)]
pub(crate) fn posts_with_gap(gap: f64) -> crate::world::World {
    use crate::geometry::{Circle, Shape};
    let r = 0.05;
    let mut obstacles = vec![];
    let mut y = 0.5 * gap + r;
    while y < 3.2 {
        for s in [1.0, -1.0] {
            obstacles.push(Shape::Circle(Circle {
                center: [2.0, s * y],
                radius: r,
            }));
        }
        y += 0.1;
    }
    crate::world::World {
        name: "gap".into(),
        bounds: crate::world::Bounds {
            min: [-1.0, -3.0],
            max: [5.0, 3.0],
        },
        start: [0.0, 0.3],
        goal: [4.0, -0.4],
        obstacles,
        walls: vec![],
        reference_path: vec![],
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::profile::RobotProfile;
    use crate::sim::footprint::Body;
    use crate::sim::lidar::Lidar;
    use crate::world::World;

    /// The gap world, mapped from a few scans.
    fn gap_world(gap: f64) -> (World, KnownMap) {
        let world = posts_with_gap(gap);
        let sim = RobotProfile::JackalKinematic.sim();
        let mut map = KnownMap::new(&world.bounds, &sim);
        let lidar = Lidar::new(&world, &sim);
        let mut rng = crate::seed::run_rng(1, "gap", "test", 0);
        for p in [[0.0, 0.3], [1.0, 0.0], [1.0, 0.5], [1.0, -0.5]] {
            map.integrate(&lidar.scan(p, 0.0, &mut rng));
        }
        (world, map)
    }

    fn jackal_with_margin() -> Rect {
        let sim = RobotProfile::JackalKinematic.sim();
        Rect {
            half_length: 0.5 * sim.footprint_length + sim.safety_margin,
            half_width: 0.5 * sim.footprint_width + sim.safety_margin,
        }
    }

    /// A gap the Jackal passes head on, narrower than its planning disc: the
    /// disc's grid has no way through; the rectangle's route goes through it,
    /// and driven as the controller drives it (turn in place, then straight)
    /// the true body touches no post.
    #[test]
    fn the_rectangle_passes_where_the_disc_cannot() {
        // 0.56 m between post surfaces: the Jackal with its 0.05 m margin is
        // 0.43 m wide, its planning disc 0.64 m across.
        let (world, map) = gap_world(0.56);
        let grid = map.planning();
        let (s, t) = (
            grid.cell_at(world.start).unwrap(),
            grid.cell_at(world.goal).unwrap(),
        );
        assert!(crate::search::astar(grid, s, t).unwrap().path.is_none());
        let body = jackal_with_margin();
        let route = plan(&map, world.start, 0.0, world.goal, body, 0.5).expect("a route");
        assert_eq!(*route.points.last().unwrap(), world.goal);
        assert!(route.expanded > 0);
        let true_body = Body::of(&RobotProfile::JackalKinematic.sim());
        let (mut at, mut facing) = (world.start, 0.0);
        for &p in &route.points {
            let bearing = (p[1] - at[1]).atan2(p[0] - at[0]);
            for k in 0..=20 {
                let th = facing + wrap_angle(bearing - facing) * f64::from(k) / 20.0;
                assert!(!true_body.collides(at, th, &world.obstacles, &world.bounds));
            }
            for k in 0..=100 {
                let f = f64::from(k) / 100.0;
                let q = [at[0] + (p[0] - at[0]) * f, at[1] + (p[1] - at[1]) * f];
                assert!(
                    !true_body.collides(q, bearing, &world.obstacles, &world.bounds),
                    "{q:?} facing {bearing}"
                );
            }
            (at, facing) = (p, bearing);
        }
        // Turned across the gap, the rectangle is not clear in it.
        assert!(pose_clear(&map, [2.0, 0.0], 0.0, body));
        assert!(!pose_clear(
            &map,
            [2.0, 0.0],
            std::f64::consts::FRAC_PI_2,
            body
        ));
    }

    /// A gap narrower than the rectangle with its margin: no route, whichever
    /// way the robot faces.
    #[test]
    fn no_route_through_a_gap_narrower_than_the_rectangle() {
        let (world, map) = gap_world(0.38);
        for heading in [0.0, 3.0] {
            let route = plan(
                &map,
                world.start,
                heading,
                world.goal,
                jackal_with_margin(),
                0.5,
            );
            assert_eq!(route, None);
        }
        // Off the map, or from or to outside it: none either.
        assert_eq!(
            plan(&map, [9.0, 0.0], 0.0, world.goal, jackal_with_margin(), 0.5),
            None
        );
    }
}
