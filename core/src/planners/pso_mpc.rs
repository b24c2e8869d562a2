//! `pso-mpc`: the paper's PSO carried from turning points to motion. Each
//! control step it chooses the robot's velocities by rolling candidate
//! control sequences out through a model of the robot's motion and scoring
//! the trajectories against a cost-to-go over its map; the candidates are a
//! lattice of arcs, refined by PSO.
//!
//! It steers itself (a [`Controller`]), from its own map of the scans it is
//! handed (in the belief's frame, as every planner's):
//! - **The route**: the cost to go from every cell to the goal (Dijkstra from
//!   the goal over the map's cells, 8-connected), over the cells where the
//!   robot's centre can be when it is turned to pass: farther than its half
//!   width plus [`MARGIN`] from every occupied cell, unknown cells free. A
//!   metre near an obstacle costs up to twice a metre in the open, so that
//!   the route goes down the middle of a gap. It is made again at most every
//!   [`ROUTE_PERIOD`] while the map changes.
//! - **The candidates**: a control sequence is a speed held for
//!   [`HORIZON`] seconds with one turn rate for the first [`TURN_SPLIT`] and a
//!   second after (three numbers); the lattice spans the robot's limits
//!   (backing up at most [`REVERSE`]), and PSO (the paper's inertia and
//!   coefficients, its population) moves the best of them for [`ITERATIONS`]
//!   iterations.
//! - **The model** each is rolled out through, at the control period: the
//!   commands already sent and not yet acting (`command_latency`) first,
//!   then the candidate's; speed and turn rate follow the command within the
//!   deceleration the robot can count on (`sim.braking()`: the tyres' grip,
//!   μ g, when the dynamics are on) and `max_turn_accel`; a turn rate is
//!   held to a share of what the grip keeps sideways ([`LATERAL_GRIP`]);
//!   then a stop at that deceleration, so that what it commits to can
//!   always end safely.
//! - **What rules a trajectory out**: any pose of it, the stop included,
//!   where the robot's outline grown by [`MARGIN`] (and by the model's error,
//!   [`GROWTH`]) meets an occupied cell or leaves the map, or where the
//!   centre is on a cell never seen (beyond a robot length of where it
//!   starts): it drives only where it has looked.
//! - **The score**, the time to the goal it promises: the horizon's seconds
//!   (or those to the goal, where it arrives within them), plus the cost to
//!   go from where it ends at full speed, averaged with that from a point
//!   [`LOOK_AHEAD`] ahead of it (so that it ends facing the way on), plus a
//!   penalty for each second spent within [`CLEAR_SOFT`] of an obstacle's
//!   reach.
//!
//! Where the pose's drift has put the margin into an obstacle, smaller
//! margins are tried ([`ESCAPE`]); where every candidate is ruled out, it
//! stops (counted as a fallback). Where it stalls, it tries the gap without
//! its margin, then closes the gap to the route ([`STALL`]). Where the route
//! finds no way, the bare outline's route is tried; where that fails too, it
//! gives up (`no_path`).
//!
//! Counters: `decisions` control steps, `pso_iterations` PSO iterations,
//! `rollouts` trajectories rolled out, `grid_searches` routes made,
//! `expansions` cells the routes settled, `fallbacks` steps with no safe
//! candidate, `replans` stalls.

use super::oriented::{self, Rect};
use super::{
    Control, ControlContext, Controller, CreateError, Decision, PlanContext, Planner, PlannerConfig,
};
use crate::geometry::{dist, Point};
use crate::grid::Grid;
use crate::sim::footprint::Body;
use crate::sim::lidar::Scan;
use crate::sim::map::KnownMap;
use crate::sim::robot::{wrap_angle, Robot};
use crate::sim::SimConfig;
use crate::world::{Bounds, World};
use rand::Rng;
use std::collections::VecDeque;

/// How far ahead a candidate plans (s): time to brake from the Jackal's full
/// 2 m/s at its grip (0.41 s) and to swerve around the obstacle after,
/// with its 0.25 s of latency.
pub(crate) const HORIZON: f64 = 1.5;
/// How long a candidate holds its first turn rate (s).
pub(crate) const TURN_SPLIT: f64 = 0.5;
/// The fastest it backs up (m/s): backing up is blind (the LiDAR looks
/// forward), so only slowly, to get out of a corner.
pub(crate) const REVERSE: f64 = 0.3;
/// What the outline is grown by (m): the pose's error that builds up while
/// an obstacle is out of the LiDAR's view, about a second as the robot
/// passes it: the IMU's heading drift (0.005 rad) over the metre to it, and
/// the wheels' slip within the grip, about a centimetre.
pub(crate) const MARGIN: f64 = 0.02;
/// Where the pose's drift has already put the margin into an obstacle: the
/// margins tried after it, down to none and past it by a map cell, so that
/// the robot can always move away but never closer.
const ESCAPE: [f64; 7] = [MARGIN, 0.0, -0.01, -0.02, -0.03, -0.04, -0.05];
/// How fast the model's error grows along a trajectory (m per metre the
/// outline's corners travel, driving and turning), up to [`GROWTH_TIME`]:
/// the skid-steer slides out of a fast arc and answers a turn late, 2-6 cm
/// after 0.3 s at 1-2 m/s in pathlab's own dynamics (docs/planners.md). The
/// outline is grown by it, so that a gap is taken fast, or a turn swung
/// fast, only where there is room.
const GROWTH: f64 = 0.1;
/// The time the model's error grows for (s): after it, the trajectory is a
/// plan that later steps will make again from a new pose.
const GROWTH_TIME: f64 = 0.5;
/// Within this of the outline's reach (its circumradius) an obstacle costs
/// (m).
pub(crate) const CLEAR_SOFT: f64 = 0.15;
/// What a second with an obstacle at the outline's reach costs (s).
pub(crate) const CLEAR_WEIGHT: f64 = 1.0;
/// How far ahead of a trajectory's end its heading is judged (m).
pub(crate) const LOOK_AHEAD: f64 = 0.3;
/// How often the route is made again while the map changes (s): the
/// trajectories are checked against the map of every step; the route only
/// guides them.
const ROUTE_PERIOD: f64 = 0.25;
/// Where the cost to go has not fallen by [`PROGRESS`] of what full speed
/// covers in [`STALL`] seconds (0.25 m for the Jackal), the robot first
/// tries the gap ahead without its margin; stalled again, the gap is one the
/// outline does not pass (the route counts only the half width): the
/// route's next metre (from [`TABU_FROM`] on, [`TABU_RADIUS`] around) is
/// closed to it and it is made again; all closed cells open again where
/// that leaves no way. A turn in place of half a circle takes the Jackal
/// 0.8 s: a second without progress is not turning.
const STALL: f64 = 1.0;
const PROGRESS: f64 = 0.125;
const TABU_FROM: f64 = 0.3;
const TABU_TO: f64 = 1.0;
const TABU_RADIUS: f64 = 0.1;
/// The clearance is kept exact up to this (m): past the farthest anything
/// reads it at (the outline's reach, [`CLEAR_SOFT`] and a cell).
const CLEARANCE_EXACT: f64 = 0.8;
/// The share of the grip a turn may ask sideways (`v |w|`): a skid-steer
/// slides its axles sideways to turn at all, and what that leaves holds
/// the arc (MuJoCo's Jackal slid 0.4-0.8 m/s sideways at 2.5-3 m/s² asked).
const LATERAL_GRIP: f64 = 0.5;
/// How far from the robot (m, in each axis) the clearance is kept up at
/// every step: past what a trajectory and its stop reach (2 m/s for 1.5 s,
/// 0.4 m to stop, the outline, and a clearance's 0.8 m from beyond); the
/// rest is brought up when a route is made.
const CLEARANCE_LOCAL: f64 = 5.0;
/// PSO iterations a control step.
pub(crate) const ITERATIONS: usize = 8;

/// The registry's factory.
pub fn new(world: &World, cfg: &PlannerConfig) -> Result<Box<dyn Planner>, CreateError> {
    Ok(Box::new(PsoMpc::of(world, cfg)))
}

impl PsoMpc {
    fn of(world: &World, cfg: &PlannerConfig) -> PsoMpc {
        PsoMpc {
            bounds: world.bounds,
            swarm: Swarm {
                population: cfg.population.clamp(1, 64),
                w: cfg.inertia,
                c1: cfg.cognitive,
                c2: cfg.social,
            },
            state: None,
            pending: Vec::new(),
            sent: VecDeque::new(),
            best: None,
        }
    }
}

#[derive(Clone, Copy, Debug)]
struct Swarm {
    population: usize,
    w: f64,
    c1: f64,
    c2: f64,
}

struct PsoMpc {
    bounds: Bounds,
    swarm: Swarm,
    state: Option<State>,
    pending: Vec<Scan>,
    /// The commands sent within the last `command_latency`, oldest first.
    sent: VecDeque<(f64, f64)>,
    /// The last step's best candidate.
    best: Option<[f64; 3]>,
}

/// The robot's shape as checked: its outline grown by a margin.
#[derive(Clone, Copy, Debug)]
enum Shape {
    Rect(Rect),
    Disc(f64),
}

impl Shape {
    fn of(body: Body, margin: f64) -> Shape {
        match body {
            Body::Rect {
                half_length,
                half_width,
            } => Shape::Rect(Rect {
                half_length: half_length + margin,
                half_width: half_width + margin,
            }),
            Body::Disc(r) => Shape::Disc(r + margin),
        }
    }

    fn inscribed(self) -> f64 {
        match self {
            Shape::Rect(r) => r.half_width.min(r.half_length),
            Shape::Disc(r) => r,
        }
    }

    fn reach(self) -> f64 {
        match self {
            // Not `hypot`, which costs several times more, a pose at a time.
            Shape::Rect(r) => (r.half_length * r.half_length + r.half_width * r.half_width).sqrt(),
            Shape::Disc(r) => r,
        }
    }
}

/// The map and what is derived from it.
struct State {
    map: KnownMap,
    /// The robot's outline.
    body: Body,
    /// Its top speed (m/s).
    max_speed: f64,
    /// Per cell: metres from its centre to the nearest occupied cell's
    /// centre (`f32::INFINITY` with none).
    clearance: Vec<f32>,
    /// The occupied cells the clearance is of.
    occupied: Vec<bool>,
    /// The map's occupied cells as bits, for the outline's check, and
    /// whether a scan has been folded in since they were made.
    bits: oriented::OccupiedBits,
    bits_stale: bool,
    /// Whether cells have changed that the clearance has not taken yet.
    stale: bool,
    scratch: Scratch,
    /// Per cell: the cost to go (m), `f32::INFINITY` where there is none.
    cost: Vec<f32>,
    /// The margin the route was made for ([`MARGIN`], or 0 where that has
    /// none), or `None` where neither has one.
    route_margin: Option<f64>,
    /// (planning-grid changes, occupied cells) when the clearance was last
    /// derived, and when the route was.
    stamp: Option<(usize, usize)>,
    route_stamp: Option<(usize, usize)>,
    /// When the route was made (s).
    route_at: f64,
    /// Cells closed to the route (see [`STALL`]).
    tabu: Vec<bool>,
    /// The least cost to go the robot has been at, and since when (s).
    progress: (f64, f64),
    /// Whether, stalled, it tries the gap without the margin.
    squeeze: bool,
}

impl Planner for PsoMpc {
    fn decide(&mut self, _ctx: &mut PlanContext) -> Decision {
        // Never asked: the run loop steers through `controller`.
        Decision::NoPath
    }

    fn controller(&mut self) -> Option<&mut dyn Controller> {
        Some(self)
    }
}

impl Controller for PsoMpc {
    fn observe(&mut self, scan: &Scan, _robot: &Robot, _t: f64) {
        match &mut self.state {
            Some(state) => {
                state.map.integrate(scan);
                state.bits_stale = true;
            }
            None => self.pending.push(scan.clone()),
        }
    }

    fn control(&mut self, ctx: &mut ControlContext) -> Control {
        let sim = ctx.sim;
        let state = self.state.get_or_insert_with(|| {
            let body = sim.body();
            // The map's own inflation is unused here; the smallest keeps its
            // upkeep cheap.
            let cfg = SimConfig {
                footprint: Shape::of(body, 0.0).inscribed(),
                safety_margin: 0.0,
                ..sim.clone()
            };
            State {
                map: KnownMap::new(&self.bounds, &cfg),
                body,
                max_speed: sim.max_speed,
                clearance: Vec::new(),
                occupied: Vec::new(),
                bits: oriented::OccupiedBits::default(),
                bits_stale: true,
                stale: false,
                scratch: Scratch::default(),
                cost: Vec::new(),
                route_margin: None,
                stamp: None,
                route_stamp: None,
                route_at: 0.0,
                tabu: Vec::new(),
                progress: (f64::INFINITY, 0.0),
                squeeze: false,
            }
        });
        for scan in self.pending.drain(..) {
            state.map.integrate(&scan);
        }
        if state.bits_stale {
            state.bits.update(&state.map);
            state.bits_stale = false;
        }
        state.derive(ctx.goal, ctx.robot.position(), ctx.t, ctx.stats);
        state.watch(ctx.robot.position(), ctx.t, ctx.stats);
        if state.route_margin.is_none() {
            return Control::Abort;
        }
        ctx.stats.decisions += 1;
        // Where the commands already sent will have put it.
        let model = Model::of(sim);
        let mut start = Motion::of(&ctx.robot);
        for &(v, w) in &self.sent {
            model.advance(&mut start, v, w);
        }
        let judge = Judge {
            state,
            model,
            goal: ctx.goal,
            from: start.position(),
            arrival: sim.arrival(),
        };
        let mut chosen = None;
        for margin in ESCAPE.into_iter().filter(|&m| !state.squeeze || m <= 0.0) {
            if !state.pose_clear(Shape::of(state.body, margin), start.position(), start.theta) {
                continue;
            }
            if let Some(best) = self.swarm.search(&judge, margin, start, self.best, ctx) {
                chosen = Some(best);
                break;
            }
        }
        let (v, w) = match chosen {
            Some(p) => {
                self.best = Some(p);
                model.command(start.v, p[0], p[1])
            }
            None => {
                ctx.stats.fallbacks += 1;
                self.best = None;
                (0.0, 0.0)
            }
        };
        self.sent.push_back((v, w));
        while self.sent.len() > sim.steps_of(sim.command_latency) {
            self.sent.pop_front();
        }
        Control::Velocity(v, w)
    }
}

impl State {
    /// The clearance and the route, made again when the map has changed.
    fn derive(&mut self, goal: Point, here: Point, t: f64, stats: &mut super::PlannerStats) {
        let stamp = (self.map.change_count(), self.map.occupied_count());
        let grid = self.map.planning();
        if self.tabu.len() != grid.width() * grid.height() {
            self.tabu = vec![false; grid.width() * grid.height()];
        }
        let due = self.route_margin.is_none() || t - self.route_at >= ROUTE_PERIOD - 1e-9;
        // Near the robot at every step; all over the map for a route.
        if due && (self.stamp != Some(stamp) || self.stale) {
            self.update_clearance(None);
        } else if self.stamp != Some(stamp) {
            self.update_clearance(Some(here));
        }
        self.stamp = Some(stamp);
        if self.route_stamp == Some(stamp) || !due {
            return;
        }
        self.route_stamp = Some(stamp);
        self.route_at = t;
        self.route_margin = None;
        for reopen in [false, true] {
            if reopen {
                if !self.tabu.iter().any(|&b| b) {
                    return;
                }
                self.tabu.fill(false);
            }
            for margin in [MARGIN, 0.0] {
                let shape = Shape::of(self.body, margin);
                let grid = self.map.planning();
                let res = grid.resolution();
                let pass = shape.inscribed() + 0.5 * res;
                let soft = shape.reach() + CLEAR_SOFT;
                let settled = cost_to_go(
                    grid,
                    &self.clearance,
                    &self.tabu,
                    goal,
                    pass,
                    soft,
                    &mut self.cost,
                    &mut self.scratch.weights,
                    &mut self.scratch.queue,
                );
                stats.grid_searches += 1;
                stats.expansions += settled as u64;
                if self.cost_at(here).is_some() {
                    self.route_margin = Some(margin);
                    return;
                }
            }
        }
    }

    /// The clearance for the map's occupied cells now: the transform made
    /// again over the box of the cells that changed, grown by
    /// [`CLEARANCE_EXACT`] (and read from a box twice as grown), so that
    /// every value up to it is exact; farther values may stay high, and
    /// nothing reads them exactly.
    ///
    /// With `near`, only the cells that changed within [`CLEARANCE_LOCAL`] of
    /// it (in each axis) count, and the rest are left for later (`stale`).
    fn update_clearance(&mut self, near: Option<Point>) {
        let grid = self.map.planning();
        let now = self.map.occupied_mask();
        let (w, h) = (grid.width(), grid.height());
        if self.occupied.len() != now.len() {
            clearance_into(
                grid,
                now,
                [0, 0, w, h],
                [0, h],
                &mut self.scratch,
                &mut self.clearance,
            );
            self.occupied.clear();
            self.occupied.extend_from_slice(now);
            self.stale = false;
        } else {
            let res = grid.resolution();
            let local = near.and_then(|p| grid.cell_at(p)).map(|c| {
                let r = (CLEARANCE_LOCAL / res).ceil() as usize;
                let (x, y) = (c.x as usize, c.y as usize);
                [
                    x.saturating_sub(r),
                    y.saturating_sub(r),
                    x + r + 1,
                    y + r + 1,
                ]
            });
            let mut bbox: Option<[usize; 4]> = None;
            let mut skipped = false;
            for (i, (&was, &is)) in self.occupied.iter().zip(now).enumerate() {
                if was != is {
                    let (x, y) = (i % w, i / w);
                    if local.is_some_and(|[x0, y0, x1, y1]| x < x0 || y < y0 || x >= x1 || y >= y1)
                    {
                        skipped = true;
                        continue;
                    }
                    let b = bbox.get_or_insert([x, y, x + 1, y + 1]);
                    *b = [b[0].min(x), b[1].min(y), b[2].max(x + 1), b[3].max(y + 1)];
                }
            }
            if let Some([x0, y0, x1, y1]) = bbox {
                let r = (CLEARANCE_EXACT / grid.resolution()).ceil() as usize;
                let outer = [
                    x0.saturating_sub(2 * r),
                    y0.saturating_sub(2 * r),
                    (x1 + 2 * r).min(w),
                    (y1 + 2 * r).min(h),
                ];
                let mut part = std::mem::take(&mut self.scratch.part);
                // Only the rows kept need the transform's second pass.
                let rows = [y0.saturating_sub(r), (y1 + r).min(h)];
                clearance_into(grid, now, outer, rows, &mut self.scratch, &mut part);
                let ow = outer[2] - outer[0];
                for y in rows[0]..rows[1] {
                    for x in x0.saturating_sub(r)..(x1 + r).min(w) {
                        self.clearance[y * w + x] = part[(y - outer[1]) * ow + (x - outer[0])];
                    }
                }
                self.scratch.part = part;
                // What the transform now stands for: the changes it took.
                for y in y0..y1 {
                    self.occupied[y * w + x0..y * w + x1]
                        .copy_from_slice(&now[y * w + x0..y * w + x1]);
                }
            }
            self.stale = skipped;
        }
    }

    /// Watches the progress along the route (see [`STALL`]).
    fn watch(&mut self, here: Point, t: f64, stats: &mut super::PlannerStats) {
        let Some(now) = self.cost_at(here) else {
            return;
        };
        if !self.progress.0.is_finite() {
            self.progress = (now, t);
            return;
        }
        if now < self.progress.0 - PROGRESS * self.max_speed * STALL {
            self.progress = (now, t);
            self.squeeze = false;
            return;
        }
        if t - self.progress.1 < STALL {
            return;
        }
        stats.replans += 1;
        // First without the margin; then the gap is closed.
        if !self.squeeze {
            self.squeeze = true;
            self.progress.1 = t;
            return;
        }
        self.squeeze = false;
        self.progress = (f64::INFINITY, t);
        // The route's next metre, by steepest descent.
        let g = self.map.planning();
        let (w, h) = (g.width() as i64, g.height() as i64);
        let Some(mut c) = g.cell_at(here) else {
            return;
        };
        let res = g.resolution();
        let mut along = 0.0;
        let mut closed = Vec::new();
        while along < TABU_TO {
            let i = g.index(c);
            let mut next = None;
            let mut best = self.cost[i];
            for dy in -1..=1i64 {
                for dx in -1..=1i64 {
                    let (x, y) = (i64::from(c.x) + dx, i64::from(c.y) + dy);
                    if (dx, dy) == (0, 0) || x < 0 || y < 0 || x >= w || y >= h {
                        continue;
                    }
                    let n = crate::grid::Cell::new(x as u32, y as u32);
                    let k = self.cost[g.index(n)];
                    if k < best {
                        best = k;
                        next = Some((n, (dx as f64).hypot(dy as f64) * res));
                    }
                }
            }
            let Some((n, step)) = next else {
                break;
            };
            along += step;
            c = n;
            if along >= TABU_FROM {
                closed.push(g.center(c));
            }
        }
        let disc = crate::grid::disc_offsets(TABU_RADIUS / res);
        for p in closed {
            let Some(c) = g.cell_at(p) else { continue };
            for &(dx, dy) in &disc {
                let (x, y) = (i64::from(c.x) + dx as i64, i64::from(c.y) + dy as i64);
                if x >= 0 && y >= 0 && x < w && y < h {
                    self.tabu[(y * w + x) as usize] = true;
                }
            }
        }
        // Made again at the next step.
        self.route_stamp = None;
        self.route_at = f64::NEG_INFINITY;
    }

    /// The cost to go from `p`: the least over its cell and the eight around
    /// of their cost plus the way to their centre.
    fn cost_at(&self, p: Point) -> Option<f64> {
        let g = self.map.planning();
        let c = g.cell_at(p)?;
        let (w, h) = (g.width() as i64, g.height() as i64);
        let mut best = f64::INFINITY;
        for dy in -1..=1 {
            for dx in -1..=1 {
                let (x, y) = (i64::from(c.x) + dx, i64::from(c.y) + dy);
                if x < 0 || y < 0 || x >= w || y >= h {
                    continue;
                }
                let n = crate::grid::Cell::new(x as u32, y as u32);
                let k = f64::from(self.cost[g.index(n)]);
                if k.is_finite() {
                    best = best.min(k + dist(p, g.center(n)));
                }
            }
        }
        best.is_finite().then_some(best)
    }

    /// Whether `shape` at `p` facing `theta` is clear of every occupied cell
    /// and on the map.
    fn pose_clear(&self, shape: Shape, p: Point, theta: f64) -> bool {
        let (s, c) = theta.sin_cos();
        self.clear(shape, p, [c, s])
    }

    /// Whether the two discs that cover the rectangle's halves (each of
    /// radius `hypot(l / 4, w / 2)`, grown by `slack`) are clear of every
    /// occupied cell: a tighter cover than the one disc round it.
    fn two_discs_clear(&self, rect: Rect, p: Point, [c, s]: [f64; 2], slack: f64) -> bool {
        let g = self.map.planning();
        let res = g.resolution();
        let (hl, hw) = (rect.half_length + 0.5 * res, rect.half_width + 0.5 * res);
        let r = (0.25 * hl * hl + hw * hw).sqrt() + slack - 0.5 * res * std::f64::consts::SQRT_2;
        [0.5 * hl, -0.5 * hl].iter().all(|&d| {
            g.cell_at([p[0] + c * d, p[1] + s * d])
                .is_some_and(|q| f64::from(self.clearance[g.index(q)]) > r)
        })
    }

    /// [`State::pose_clear`] with the heading as its (cos, sin).
    fn clear(&self, shape: Shape, p: Point, heading: [f64; 2]) -> bool {
        let g = self.map.planning();
        g.cell_at(p)
            .is_some_and(|c| self.clear_in(shape, p, heading, g.index(c)))
    }

    /// [`State::clear`], `p` being in cell `i`.
    fn clear_in(&self, shape: Shape, p: Point, heading: [f64; 2], i: usize) -> bool {
        let g = self.map.planning();
        let res = g.resolution();
        let near = f64::from(self.clearance[i]);
        // An occupied cell counts as its whole square: its centre within the
        // shape grown by half a cell. The inscribed disc rules out most poses
        // (read from the cell `p` is in, so by up to half its diagonal more
        // than the exact check would), the circumscribed one clears most of
        // the rest.
        if near <= shape.inscribed() + 0.5 * res {
            return false;
        }
        match shape {
            // Clear by the cell's clearance only beyond half its diagonal;
            // nearer, the exact distance from `p`.
            Shape::Disc(r) => {
                near > r + 0.5 * res * (1.0 + std::f64::consts::SQRT_2)
                    || self.map.nearest_occupied(p, r + 0.5 * res).is_none()
            }
            Shape::Rect(rect) => {
                // Half a cell's diagonal for the cell a point is in, half for
                // an occupied cell's square.
                let slack = res * std::f64::consts::SQRT_2;
                if near > shape.reach() + slack || self.two_discs_clear(rect, p, heading, slack) {
                    // No occupied cell within reach; on the map still?
                    return oriented::on_map(g, p, heading, rect);
                }
                self.bits.clear(&self.map, p, heading, rect)
            }
        }
    }
}

/// Per cell of the box `[x0, y0, x1, y1)` of `grid` (row-major within it),
/// metres from its centre to the nearest occupied cell's centre in the box:
/// the exact Euclidean distance transform (Felzenszwalb and Huttenlocher's
/// lower envelope of parabolas, by columns then by rows).
#[cfg(test)]
fn clearance(grid: &Grid, occupied: &[bool], bbox: [usize; 4]) -> Vec<f32> {
    let mut out = Vec::new();
    clearance_into(
        grid,
        occupied,
        bbox,
        [bbox[1], bbox[3]],
        &mut Scratch::default(),
        &mut out,
    );
    out
}

/// Buffers reused from step to step (a fresh 200 kB a step costs more in
/// page faults than the transform itself).
#[derive(Default)]
struct Scratch {
    d2: Vec<i64>,
    /// Per column, the row of the nearest occupied cell swept past.
    nearest: Vec<usize>,
    out: Vec<i64>,
    envelope: (Vec<usize>, Vec<(i64, i64)>),
    part: Vec<f32>,
    /// The route's cost of a metre per cell.
    weights: Vec<f64>,
    queue: Buckets,
}

/// Dijkstra's queue for the route (Dial's buckets): a key goes into the
/// bucket of its multiple of [`Buckets::width`], half a cell. Every step
/// of the route costs at least a cell, so no cell in the bucket being
/// emptied can lower another's cost: taking them in any order settles the
/// same costs as a heap (to the bit) and the same number of cells, in time
/// that does not grow with the queue.
#[derive(Default)]
struct Buckets {
    /// 1 / the buckets' width.
    per_width: f64,
    ring: Vec<Vec<(f32, usize)>>,
    /// The bucket being emptied (counted from 0, not wrapped).
    current: usize,
    len: usize,
}

impl Buckets {
    /// Empties it for keys in buckets of `width`, which the keys in the
    /// queue at any time span no more than `span` of: the ring holds that
    /// many buckets and a few more.
    fn reset(&mut self, width: f64, span: f64) {
        self.per_width = 1.0 / width;
        let n = ((span / width).ceil() as usize + 4).next_power_of_two();
        self.ring.resize_with(n, Vec::new);
        self.ring.iter_mut().for_each(Vec::clear);
        self.current = 0;
        self.len = 0;
    }

    fn push(&mut self, key: f32, i: usize) {
        let n = self.ring.len();
        let b = ((f64::from(key) * self.per_width) as usize).max(self.current);
        debug_assert!(b < self.current + n, "{b} {} {n}", self.current);
        self.ring[b & (n - 1)].push((key, i));
        self.len += 1;
    }

    fn pop(&mut self) -> Option<(f32, usize)> {
        if self.len == 0 {
            return None;
        }
        loop {
            let n = self.ring.len();
            if let Some(e) = self.ring[self.current & (n - 1)].pop() {
                self.len -= 1;
                return Some(e);
            }
            self.current += 1;
        }
    }
}

/// [`clearance`] into `result`, with `scratch`'s buffers, for the rows
/// `rows` (of the grid) only: the others are left infinite.
fn clearance_into(
    grid: &Grid,
    occupied: &[bool],
    [x0, y0, x1, y1]: [usize; 4],
    rows: [usize; 2],
    scratch: &mut Scratch,
    result: &mut Vec<f32>,
) {
    let full = grid.width();
    let (w, h) = (x1 - x0, y1 - y0);
    // Squared distances in cells, exact in integers.
    let big = ((w * w + h * h) as i64) * 4 + 1;
    let Scratch {
        d2,
        out,
        envelope: env,
        nearest,
        ..
    } = scratch;
    d2.clear();
    d2.resize(w * h, big);
    // By columns: the squared distance to the nearest occupied cell above or
    // below, in two sweeps down the rows (what the lower envelope gives on a
    // map of 0 and `big`, in row order).
    const NONE: usize = usize::MAX;
    nearest.clear();
    nearest.resize(w, NONE);
    for y in 0..h {
        let row = &occupied[(y + y0) * full + x0..(y + y0) * full + x1];
        for (x, &o) in row.iter().enumerate() {
            if o {
                nearest[x] = y;
            }
            if nearest[x] != NONE {
                let d = (y - nearest[x]) as i64;
                d2[y * w + x] = d * d;
            }
        }
    }
    nearest.fill(NONE);
    for y in (0..h).rev() {
        let row = &occupied[(y + y0) * full + x0..(y + y0) * full + x1];
        for (x, &o) in row.iter().enumerate() {
            if o {
                nearest[x] = y;
            }
            if nearest[x] != NONE {
                let d = (nearest[x] - y) as i64;
                let cell = &mut d2[y * w + x];
                *cell = (*cell).min(d * d);
            }
        }
    }
    // By rows, those asked for; a row with nothing above or below any cell
    // stays `big`.
    let (r0, r1) = (rows[0].clamp(y0, y1) - y0, rows[1].clamp(y0, y1) - y0);
    let res = grid.resolution();
    result.clear();
    result.resize(w * h, f32::INFINITY);
    if w == 0 {
        return;
    }
    for y in r0..r1.max(r0) {
        let row = &mut d2[y * w..(y + 1) * w];
        if row.iter().all(|&d| d >= big) {
            continue;
        }
        envelope(row, out, env);
        for (r, &d) in result[y * w..(y + 1) * w].iter_mut().zip(out.iter()) {
            if d < big {
                *r = ((d as f64).sqrt() * res) as f32;
            }
        }
    }
}

/// One dimension of the distance transform: `out[q] = min_p (q - p)² + f[p]`
/// (Felzenszwalb and Huttenlocher's lower envelope of parabolas), in
/// integers: where two parabolas meet is kept as a fraction and compared by
/// cross-multiplying, so no rounding can pick the wrong one.
fn envelope(f: &[i64], out: &mut Vec<i64>, (v, z): &mut (Vec<usize>, Vec<(i64, i64)>)) {
    let n = f.len();
    out.clear();
    out.resize(n, 0);
    if n == 0 {
        return;
    }
    // The parabolas of the lower envelope (`v`) and where each takes over
    // (`z`, as numerator and a denominator >= 0: (±1, 0) is ±infinity).
    const BELOW: (i64, i64) = (-1, 0);
    const ABOVE: (i64, i64) = (1, 0);
    let le = |(a, b): (i64, i64), (c, d): (i64, i64)| a * d <= c * b;
    v.clear();
    v.resize(n, 0);
    z.clear();
    z.resize(n + 1, ABOVE);
    let mut k = 0usize;
    z[0] = BELOW;
    let meet = |q: usize, p: usize| {
        let (qi, pi) = (q as i64, p as i64);
        ((f[q] + qi * qi) - (f[p] + pi * pi), 2 * (qi - pi))
    };
    for q in 1..n {
        let mut s = meet(q, v[k]);
        while le(s, z[k]) {
            k -= 1;
            s = meet(q, v[k]);
        }
        k += 1;
        v[k] = q;
        z[k] = s;
        z[k + 1] = ABOVE;
    }
    let mut k = 0;
    for (q, o) in out.iter_mut().enumerate() {
        // z[k + 1] < q
        while !le((q as i64, 1), z[k + 1]) {
            k += 1;
        }
        let d = q as i64 - v[k] as i64;
        *o = d * d + f[v[k]];
    }
}

/// The cost to go to `goal` from every cell whose clearance is more than
/// `pass`, and how many cells were settled: a metre costs `1 + s`, with `s`
/// rising from 0 at clearance `soft` to 1 at `pass`.
#[allow(clippy::too_many_arguments)]
fn cost_to_go(
    grid: &Grid,
    clearance: &[f32],
    tabu: &[bool],
    goal: Point,
    pass: f64,
    soft: f64,
    cost: &mut Vec<f32>,
    weights: &mut Vec<f64>,
    queue: &mut Buckets,
) -> usize {
    let n = grid.width() * grid.height();
    cost.clear();
    cost.resize(n, f32::INFINITY);
    let res = grid.resolution();
    // The keys span the goal's cells (up to `soft` from it), then a step of
    // at most a diagonal at twice the cost.
    queue.reset(0.5 * res, soft + 2.0 * std::f64::consts::SQRT_2 * res);
    let Some(gc) = grid.cell_at(goal) else {
        return 0;
    };
    // Per cell, what a metre through it costs; infinite where it is closed.
    let span = (soft - pass).max(1e-9);
    weights.clear();
    weights.extend(clearance.iter().zip(tabu).map(|(&c, &closed)| {
        let c = f64::from(c);
        if c > pass && !closed {
            1.0 + ((soft - c) / span).clamp(0.0, 1.0)
        } else {
            f64::INFINITY
        }
    }));
    let weights = &weights[..];
    let open = |i: usize| weights[i].is_finite();
    // The goal's cell, or the nearest open one within a robot's reach.
    let reach = (soft / res).ceil() as i64;
    let (w, h) = (grid.width() as i64, grid.height() as i64);
    for dy in -reach..=reach {
        for dx in -reach..=reach {
            let (x, y) = (i64::from(gc.x) + dx, i64::from(gc.y) + dy);
            if x < 0 || y < 0 || x >= w || y >= h {
                continue;
            }
            let i = (y * w + x) as usize;
            let d = (dx as f64).hypot(dy as f64) * res;
            if open(i) && d <= soft {
                let k = d as f32;
                if k < cost[i] {
                    cost[i] = k;
                    queue.push(k, i);
                }
            }
        }
    }
    // The open cells form the graph: a plain grid of them (diagonals with
    // both sides open).
    let mut settled = 0;
    let (straight, diagonal) = (res, std::f64::consts::SQRT_2 * res);
    while let Some((k, i)) = queue.pop() {
        if k > cost[i] {
            continue;
        }
        settled += 1;
        let here = weights[i];
        let (x, y) = ((i as i64) % w, (i as i64) / w);
        let free =
            |x: i64, y: i64| x >= 0 && y >= 0 && x < w && y < h && open((y * w + x) as usize);
        // The four sides first: a diagonal needs both of its.
        let sides = [
            free(x + 1, y),
            free(x - 1, y),
            free(x, y + 1),
            free(x, y - 1),
        ];
        let mut relax = |j: usize, step: f64| {
            let nk = (f64::from(k) + step * 0.5 * (here + weights[j])) as f32;
            if nk < cost[j] {
                cost[j] = nk;
                queue.push(nk, j);
            }
        };
        for (d, &(dx, dy)) in [(1, 0), (-1, 0), (0, 1), (0, -1)].iter().enumerate() {
            if sides[d] {
                relax(((y + dy) * w + x + dx) as usize, straight);
            }
        }
        for (dx, dy, a, b) in [(1, 1, 0, 2), (1, -1, 0, 3), (-1, 1, 1, 2), (-1, -1, 1, 3)] {
            if sides[a] && sides[b] && free(x + dx, y + dy) {
                relax(((y + dy) * w + x + dx) as usize, diagonal);
            }
        }
    }
    settled
}

/// The robot's motion as the model keeps it.
#[derive(Clone, Copy, Debug)]
struct Motion {
    x: f64,
    y: f64,
    theta: f64,
    /// The heading's (cos, sin), kept beside it.
    heading: [f64; 2],
    v: f64,
    w: f64,
}

impl Motion {
    fn of(r: &Robot) -> Motion {
        Motion {
            x: r.x,
            y: r.y,
            theta: r.theta,
            heading: [r.theta.cos(), r.theta.sin()],
            v: r.v,
            w: r.w,
        }
    }

    fn position(&self) -> Point {
        [self.x, self.y]
    }
}

/// The motion model: the robot's limits, at the control period.
#[derive(Clone, Copy, Debug)]
struct Model {
    dt: f64,
    accel: f64,
    turn_accel: f64,
    max_speed: f64,
    max_turn: f64,
}

impl Model {
    fn of(sim: &SimConfig) -> Model {
        Model {
            dt: sim.dt,
            accel: sim.braking().max(1e-6),
            turn_accel: sim.max_turn_accel,
            max_speed: sim.max_speed,
            max_turn: sim.max_turn_rate,
        }
    }

    /// The command for a candidate's (v, w) at speed `v_now`: the speed no
    /// more than a period's acceleration away (a bigger step would only
    /// spin the wheels and put the odometry ahead), the turn rate within
    /// what the grip holds sideways at the speed.
    fn command(&self, v_now: f64, v: f64, w: f64) -> (f64, f64) {
        let step = self.accel * self.dt;
        let v = if v > v_now && v > 0.0 {
            v.min(v_now.max(0.0) + step)
        } else if v < v_now && v < 0.0 {
            v.max(v_now.min(0.0) - step)
        } else {
            v
        }
        .clamp(-self.max_speed, self.max_speed);
        let lateral = LATERAL_GRIP * self.accel / v.abs().max(1e-6);
        (
            v,
            w.clamp(-lateral, lateral)
                .clamp(-self.max_turn, self.max_turn),
        )
    }

    /// One control period under the command (v, w).
    fn advance(&self, m: &mut Motion, v: f64, w: f64) {
        let dt = self.dt;
        let (v, w) = self.command(m.v, v, w);
        m.v += (v - m.v).clamp(-self.accel * dt, self.accel * dt);
        m.w += (w - m.w).clamp(-self.turn_accel * dt, self.turn_accel * dt);
        // The turn of one period, by its Taylor series (at most 0.2 rad on
        // the Jackal: the error is below 1e-8), and the arc exactly.
        let phi = m.w * dt;
        let p2 = phi * phi;
        let sin = phi * (1.0 - p2 / 6.0 * (1.0 - p2 / 20.0 * (1.0 - p2 / 42.0)));
        let cos = 1.0 - p2 / 2.0 * (1.0 - p2 / 12.0 * (1.0 - p2 / 30.0));
        let [c, s] = m.heading;
        let (c2, s2) = (c * cos - s * sin, s * cos + c * sin);
        if m.w.abs() < 1e-9 {
            m.x += m.v * dt * c;
            m.y += m.v * dt * s;
        } else {
            let r = m.v / m.w;
            m.x += r * (s2 - s);
            m.y -= r * (c2 - c);
        }
        m.heading = [c2, s2];
        m.theta = wrap_angle(m.theta + phi);
    }
}

/// The squared distance (no square root in the rollouts' inner loop).
fn dist2(a: Point, b: Point) -> f64 {
    let (dx, dy) = (a[0] - b[0], a[1] - b[1]);
    dx * dx + dy * dy
}

/// What scores a candidate.
struct Judge<'a> {
    state: &'a State,
    model: Model,
    goal: Point,
    from: Point,
    arrival: f64,
}

impl Judge<'_> {
    /// The time to the goal candidate `p` promises, the outline grown by
    /// `margin` (and by the model's error, [`GROWTH`]); `None` where it is
    /// ruled out.
    fn score(&self, margin: f64, start: Motion, p: [f64; 3]) -> Option<f64> {
        let st = self.state;
        let shape = Shape::of(st.body, margin);
        let model = self.model;
        let dt = model.dt;
        let steps = (HORIZON / dt).round() as usize;
        let split = (TURN_SPLIT / dt).round() as usize;
        let blind = shape.reach() * 2.0;
        let reach = shape.reach();
        let soft = shape.reach() + CLEAR_SOFT;
        let mut m = start;
        let mut penalty = 0.0;
        let mut driven = 0.0;
        let growth_steps = (GROWTH_TIME / dt).round() as usize;
        let ok = |m: &Motion, driven: f64, penalty: &mut f64| -> bool {
            let here = m.position();
            let g = st.map.planning();
            let Some(c) = g.cell_at(here) else {
                return false;
            };
            let i = g.index(c);
            let shape = Shape::of(st.body, margin + GROWTH * driven);
            if !st.clear_in(shape, here, m.heading, i) {
                return false;
            }
            if dist2(here, self.from) > blind * blind && st.map.log_odds()[i] == 0.0 {
                return false;
            }
            let near = f64::from(st.clearance[i]);
            let x = ((soft - near) / CLEAR_SOFT).clamp(0.0, 1.0);
            *penalty += CLEAR_WEIGHT * x * x * dt;
            true
        };
        for k in 0..steps {
            let w = if k < split { p[1] } else { p[2] };
            model.advance(&mut m, p[0], w);
            if k < growth_steps {
                driven += (m.v.abs() + reach * m.w.abs()) * dt;
            }
            if !ok(&m, driven, &mut penalty) {
                return None;
            }
            if dist2(m.position(), self.goal) <= self.arrival * self.arrival {
                return Some((k + 1) as f64 * dt + penalty);
            }
        }
        let end = m;
        // The stop it can always fall back on.
        for _ in 0..steps {
            if m.v.abs() < 1e-3 && m.w.abs() < 1e-3 {
                break;
            }
            model.advance(&mut m, 0.0, 0.0);
            if !ok(&m, driven, &mut penalty) {
                return None;
            }
        }
        let here = st.cost_at(end.position())?;
        let ahead = [
            end.x + LOOK_AHEAD * end.heading[0],
            end.y + LOOK_AHEAD * end.heading[1],
        ];
        let there = st.cost_at(ahead).unwrap_or(here + LOOK_AHEAD);
        Some(steps as f64 * dt + 0.5 * (here + there) / model.max_speed + penalty)
    }
}

impl Swarm {
    /// The best candidate with `margin` from `start`, or `None` where all
    /// are ruled out: the lattice (with the last step's best), then PSO from
    /// the best of it.
    fn search(
        &self,
        judge: &Judge,
        margin: f64,
        start: Motion,
        last: Option<[f64; 3]>,
        ctx: &mut ControlContext,
    ) -> Option<[f64; 3]> {
        let model = judge.model;
        let (vmax, wmax) = (model.max_speed, model.max_turn);
        let lo = [-REVERSE.min(vmax), -wmax, -wmax];
        let hi = [vmax, wmax, wmax];
        let mut scored: Vec<(f64, [f64; 3])> = Vec::new();
        let mut rollouts = 0u64;
        let eval = |p: [f64; 3], rollouts: &mut u64| {
            *rollouts += 1;
            judge.score(margin, start, p).unwrap_or(f64::INFINITY)
        };
        let speeds = [
            -REVERSE.min(vmax),
            0.0,
            0.25 * vmax,
            0.5 * vmax,
            0.75 * vmax,
            vmax,
        ];
        let turns = [-1.0, -0.5, -0.25, -0.1, 0.0, 0.1, 0.25, 0.5, 1.0];
        for &v in &speeds {
            for &a in &turns {
                let w1 = a * wmax;
                let seconds: &[f64] = if a == 0.0 { &[0.0] } else { &[w1, 0.0, -w1] };
                for &w2 in seconds {
                    let p = [v, w1, w2];
                    scored.push((eval(p, &mut rollouts), p));
                }
            }
        }
        if let Some(p) = last {
            scored.push((eval(p, &mut rollouts), p));
        }
        scored.sort_by(|a, b| a.0.total_cmp(&b.0));
        if !scored[0].0.is_finite() {
            ctx.stats.rollouts += rollouts;
            return None;
        }
        // The swarm: the best of the lattice, each its own best so far.
        let n = self.population.min(scored.len());
        let mut x: Vec<[f64; 3]> = scored[..n].iter().map(|s| s.1).collect();
        let mut pbest: Vec<(f64, [f64; 3])> = scored[..n].to_vec();
        let mut gbest = scored[0];
        let mut vel = vec![[0.0; 3]; n];
        for _ in 0..ITERATIONS {
            for i in 0..n {
                for d in 0..3 {
                    let (r1, r2): (f64, f64) = (ctx.rng.random(), ctx.rng.random());
                    let span = hi[d] - lo[d];
                    vel[i][d] = (self.w * vel[i][d]
                        + self.c1 * r1 * (pbest[i].1[d] - x[i][d])
                        + self.c2 * r2 * (gbest.1[d] - x[i][d]))
                        .clamp(-0.5 * span, 0.5 * span);
                    x[i][d] = (x[i][d] + vel[i][d]).clamp(lo[d], hi[d]);
                }
                let f = eval(x[i], &mut rollouts);
                if f < pbest[i].0 {
                    pbest[i] = (f, x[i]);
                    if f < gbest.0 {
                        gbest = (f, x[i]);
                    }
                }
            }
            ctx.stats.pso_iterations += 1;
        }
        ctx.stats.rollouts += rollouts;
        Some(gbest.1)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The distance transform against brute force on a scattered map.
    #[test]
    fn the_clearance_is_the_distance_to_the_nearest_occupied_cell() {
        let (w, h) = (23, 17);
        let grid = Grid::from_blocked(w, h, vec![false; w * h], [0.0, 0.0], 0.05);
        let occupied: Vec<bool> = (0..w * h).map(|i| (i * 7919) % 31 == 0).collect();
        let got = clearance(&grid, &occupied, [0, 0, w, h]);
        for y in 0..h {
            for x in 0..w {
                let mut best = f64::INFINITY;
                for (j, &o) in occupied.iter().enumerate() {
                    if o {
                        let (ox, oy) = ((j % w) as f64, (j / w) as f64);
                        best = best.min((x as f64 - ox).hypot(y as f64 - oy) * 0.05);
                    }
                }
                let g = f64::from(got[y * w + x]);
                assert!((g - best).abs() < 1e-5, "({x}, {y}): {g} vs {best}");
            }
        }
        let none = clearance(&grid, &vec![false; w * h], [0, 0, w, h]);
        // A box of it: its own occupied cells only.
        let part = clearance(&grid, &occupied, [3, 2, 20, 9]);
        assert_eq!(part.len(), 17 * 7);
        assert!(none.iter().all(|d| d.is_infinite()));
    }

    /// Kept up over a run, the clearance is the whole transform's wherever
    /// anything reads it (within `CLEARANCE_EXACT`, near the robot), and the
    /// counters count.
    #[test]
    fn the_kept_clearance_matches_the_whole_transform() {
        use crate::profile::RobotProfile;
        let params = RobotProfile::Jackal.params();
        let sim = &params.sim;
        let world = crate::world::builtin("medium").unwrap();
        let mut mpc = PsoMpc::of(&world, &params.planner);
        let mut rng = crate::seed::run_rng(1, "medium", "pso-mpc", 0);
        let lidar = crate::sim::lidar::Lidar::new(&world, sim);
        let mut stats = crate::planners::PlannerStats::default();
        let mut robot = Robot::at(world.start, 0.0);
        for k in 0..60 {
            let t = k as f64 * sim.dt;
            let scan = lidar.scan(robot.position(), robot.theta, &mut rng);
            mpc.observe(&scan, &robot, t);
            let mut ctx = ControlContext {
                robot,
                goal: world.goal,
                t,
                sim,
                stats: &mut stats,
                rng: &mut rng,
            };
            if let Control::Velocity(v, w) = mpc.control(&mut ctx) {
                robot.step(v, w, sim);
            }
        }
        let state = mpc.state.as_ref().unwrap();
        let grid = state.map.planning();
        let whole = clearance(
            grid,
            state.map.occupied_mask(),
            [0, 0, grid.width(), grid.height()],
        );
        let mut compared = 0;
        let near = |i: usize| {
            let q = grid.center(grid.cell(i));
            let d = (q[0] - robot.x).abs().max((q[1] - robot.y).abs());
            d < CLEARANCE_LOCAL - CLEARANCE_EXACT
        };
        for (i, (kept, exact)) in state.clearance.iter().zip(&whole).enumerate() {
            if near(i) && f64::from(kept.min(*exact)) < CLEARANCE_EXACT - 1e-6 {
                assert!((kept - exact).abs() < 1e-6, "{kept} vs {exact}");
                compared += 1;
            }
        }
        assert!(compared > 1000, "{compared}");
        assert!(stats.rollouts > 0 && stats.pso_iterations > 0 && stats.decisions == 60);
        assert!(dist(robot.position(), world.start) > 0.5, "it drove");
    }

    /// Through a gap BARN's Jackal's disc does not pass but its outline does
    /// (0.66 m between posts: the disc with its margin needs 0.72, the
    /// outline with its margin 0.46), `astar` ends `no_path` and `pso-mpc`
    /// drives through, touching nothing; through one the outline cannot
    /// pass either (0.38 m) it ends `no_path`.
    #[test]
    fn it_turns_the_outline_through_a_gap_the_disc_cannot_pass() {
        use crate::profile::RobotProfile;
        use crate::run::{execute, Outcome};
        let params = RobotProfile::Jackal.params();
        let world = super::super::oriented::posts_with_gap(0.66);
        let disc = execute(&world, "astar", 1, 0, &params, None).unwrap();
        assert_eq!(disc.outcome, Outcome::NoPath);
        for run in 0..3 {
            let r = execute(&world, "pso-mpc", 1, run, &params, None).unwrap();
            // Reached: the referee found the outline touching nothing.
            assert_eq!(r.outcome, Outcome::Reached, "run {run}");
        }
        let narrow = super::super::oriented::posts_with_gap(0.38);
        let r = execute(&narrow, "pso-mpc", 1, 0, &params, None).unwrap();
        assert_eq!(r.outcome, Outcome::NoPath);
    }
}
