//! base_local_planner's TrajectoryPlanner with `dwa: true`, as BARN configures
//! it (docs/movebase.md): velocities sampled in the window the acceleration limits
//! reach in one control period, each simulated for `sim_time` from the robot's
//! measured velocity, the padded footprint's outline tested against the local
//! costmap along it, and the legal ones scored by (meter scoring) the distance
//! from the global path, the distance to the local goal and the highest cost
//! under the footprint, all three at the trajectory's end (the cost over the
//! whole of it), scaled by the cell size.
//!
//! When no forward trajectory is better, it rotates in place toward the side
//! whose look-ahead point is nearer the goal, not back toward a side it has
//! just tried (the oscillation flags, reset after `oscillation_reset_dist`);
//! when nothing is legal it backs up at `escape_vel`, and then does not drive
//! forward again until it has moved `escape_reset_dist` or turned
//! `escape_reset_theta`.
//!
//! Within `xy_goal_tolerance` of the goal (TrajectoryPlannerROS's goal
//! check) it stops sampling: if the goal's heading is met it commands zero
//! and reports the goal reached; else it brakes at the acceleration limits
//! until stopped and then turns in place to the heading, each command tested
//! for legality like a trajectory.

use super::costmap::{corner, line_cells, Costmap, INSCRIBED, LETHAL, NO_INFORMATION};
use crate::geometry::Point;
use crate::sim::robot::wrap_angle;

/// The local planner's parameters; the defaults are BARN's (docs/movebase.md).
#[derive(Clone, Debug, PartialEq)]
pub struct TrajectoryConfig {
    /// Fastest forward speed (m/s).
    pub max_vel_x: f64,
    /// Slowest forward speed sampled (m/s).
    pub min_vel_x: f64,
    /// Fastest turn (rad/s); the slowest is its negative.
    pub max_vel_theta: f64,
    /// Slowest turn in place (rad/s).
    pub min_in_place_vel_theta: f64,
    /// Linear acceleration limit (m/s²).
    pub acc_lim_x: f64,
    /// Angular acceleration limit (rad/s²).
    pub acc_lim_theta: f64,
    /// Speed of backing up when nothing else is legal (m/s, negative).
    pub escape_vel: f64,
    /// Time each trajectory is simulated for (s).
    pub sim_time: f64,
    /// Step along a trajectory (m).
    pub sim_granularity: f64,
    /// Step of heading along a trajectory (rad).
    pub angular_sim_granularity: f64,
    /// Forward speeds sampled.
    pub vx_samples: usize,
    /// Turn rates sampled.
    pub vtheta_samples: usize,
    /// Control rate (Hz): the window is what one period's acceleration reaches.
    pub controller_frequency: f64,
    /// Weight of the distance from the global path.
    pub pdist_scale: f64,
    /// Weight of the distance to the local goal.
    pub gdist_scale: f64,
    /// Weight of the costmap cost under the footprint.
    pub occdist_scale: f64,
    /// Scales the three weights by the cell size.
    pub meter_scoring: bool,
    /// Look-ahead of a rotation's end when choosing its side (m).
    pub heading_lookahead: f64,
    /// Distance that resets the oscillation flags (m).
    pub oscillation_reset_dist: f64,
    /// Distance that ends an escape (m).
    pub escape_reset_dist: f64,
    /// Turn that ends an escape (rad).
    pub escape_reset_theta: f64,
    /// Distance to the goal at which it counts as reached (m).
    pub xy_goal_tolerance: f64,
    /// Heading error at which the goal's heading counts as reached (rad).
    pub yaw_goal_tolerance: f64,
    /// Whether, once within `xy_goal_tolerance`, the position stays reached
    /// while the robot turns to the goal's heading.
    pub latch_xy_goal_tolerance: bool,
    /// Below this speed the robot counts as stopped (m/s).
    pub trans_stopped_vel: f64,
    /// Below this turn rate the robot counts as stopped (rad/s).
    pub rot_stopped_vel: f64,
}

impl Default for TrajectoryConfig {
    fn default() -> Self {
        TrajectoryConfig {
            max_vel_x: 0.5,
            min_vel_x: 0.1,
            max_vel_theta: 1.57,
            min_in_place_vel_theta: 0.314,
            acc_lim_x: 10.0,
            acc_lim_theta: 20.0,
            escape_vel: -0.5,
            sim_time: 2.0,
            sim_granularity: 0.02,
            angular_sim_granularity: 0.02,
            vx_samples: 6,
            vtheta_samples: 20,
            controller_frequency: 20.0,
            pdist_scale: 0.75,
            gdist_scale: 1.0,
            occdist_scale: 0.1,
            meter_scoring: true,
            heading_lookahead: 0.325,
            oscillation_reset_dist: 0.05,
            escape_reset_dist: 0.1,
            escape_reset_theta: 0.1,
            xy_goal_tolerance: 0.25,
            yaw_goal_tolerance: 0.157,
            latch_xy_goal_tolerance: false,
            trans_stopped_vel: 0.1,
            rot_stopped_vel: 0.1,
        }
    }
}

/// A trajectory's verdict: its cost (>= 0 legal; -1 hits something or leaves
/// the map; -2 has no way to the path or the goal).
#[derive(Clone, Copy, Debug, PartialEq)]
struct Scored {
    v: f64,
    w: f64,
    cost: f64,
    end: [f64; 3],
}

impl Scored {
    /// Whether this trajectory is legal and cheaper than `best` (or `best` is
    /// not legal).
    fn beats(&self, best: &Scored) -> bool {
        self.cost >= 0.0 && (self.cost < best.cost || best.cost < 0.0)
    }
}

/// The planner's state between control steps.
#[derive(Clone, Debug)]
pub struct TrajectoryPlanner {
    cfg: TrajectoryConfig,
    path_dist: Vec<u32>,
    goal_dist: Vec<u32>,
    queue: Vec<(u32, u32)>,
    rotating_left: bool,
    rotating_right: bool,
    stuck_left: bool,
    stuck_right: bool,
    prev: Point,
    escaping: bool,
    escape: [f64; 3],
    xy_latched: bool,
    rotating_to_goal: bool,
    reached: bool,
    /// Trajectories simulated, over the run.
    pub rollouts: u64,
}

impl TrajectoryPlanner {
    /// A planner with no history.
    pub fn new(cfg: TrajectoryConfig) -> TrajectoryPlanner {
        TrajectoryPlanner {
            cfg,
            path_dist: Vec::new(),
            goal_dist: Vec::new(),
            queue: Vec::new(),
            rotating_left: false,
            rotating_right: false,
            stuck_left: false,
            stuck_right: false,
            prev: [0.0, 0.0],
            escaping: false,
            escape: [0.0; 3],
            xy_latched: false,
            rotating_to_goal: false,
            reached: false,
            rollouts: 0,
        }
    }

    /// The parameters.
    pub fn config(&self) -> &TrajectoryConfig {
        &self.cfg
    }

    /// Whether the last command was the goal's: within both tolerances.
    pub fn goal_reached(&self) -> bool {
        self.reached
    }

    /// The command for this control step (TrajectoryPlannerROS's
    /// `computeVelocityCommands`): the goal check, then [`Self::best_velocity`].
    /// `goal_yaw` is the goal's heading, `None` when any heading will do.
    /// `None` when nothing legal was found.
    #[allow(clippy::too_many_arguments)]
    pub fn compute_velocity(
        &mut self,
        map: &Costmap,
        plan: &[Point],
        pose: [f64; 3],
        vel: [f64; 2],
        footprint: &[Point],
        goal: Point,
        goal_yaw: Option<f64>,
    ) -> Option<[f64; 2]> {
        let c = &self.cfg;
        let goal_dist = (goal[0] - pose[0]).hypot(goal[1] - pose[1]);
        if !(self.xy_latched || goal_dist <= c.xy_goal_tolerance) {
            return self.best_velocity(map, plan, pose, vel, footprint, goal);
        }
        if c.latch_xy_goal_tolerance {
            self.xy_latched = true;
        }
        let yaw_error = goal_yaw.map_or(0.0, |yaw| wrap_angle(yaw - pose[2]));
        if yaw_error.abs() <= c.yaw_goal_tolerance {
            self.rotating_to_goal = false;
            self.xy_latched = false;
            self.reached = true;
            return Some([0.0, 0.0]);
        }
        let period = 1.0 / c.controller_frequency;
        let stopped = vel[0].abs() <= c.trans_stopped_vel && vel[1].abs() <= c.rot_stopped_vel;
        let target = if !self.rotating_to_goal && !stopped {
            // Brake as hard as the limits allow.
            let slower = |v: f64, acc: f64| v.signum() * (v.abs() - acc * period).max(0.0);
            [slower(vel[0], c.acc_lim_x), slower(vel[1], c.acc_lim_theta)]
        } else {
            self.rotating_to_goal = true;
            [0.0, self.turn_to_goal(yaw_error, vel[1])]
        };
        self.legal(map, pose, vel, target, footprint)
            .then_some(target)
    }

    /// TrajectoryPlannerROS's `rotateToGoal`: a turn rate toward the heading
    /// `yaw_error` away, within the window, slow enough to stop on it, and
    /// never below `min_in_place_vel_theta`.
    fn turn_to_goal(&self, yaw_error: f64, w: f64) -> f64 {
        let c = &self.cfg;
        let period = 1.0 / c.controller_frequency;
        let in_place = |rate: f64| {
            if rate > 0.0 {
                rate.max(c.min_in_place_vel_theta).min(c.max_vel_theta)
            } else {
                rate.min(-c.min_in_place_vel_theta).max(-c.max_vel_theta)
            }
        };
        let sample = in_place(yaw_error);
        let (low, high) = (
            w.abs() - c.acc_lim_theta * period,
            w.abs() + c.acc_lim_theta * period,
        );
        let windowed = sample.abs().max(low).min(high);
        let to_stop = (2.0 * c.acc_lim_theta * yaw_error.abs()).sqrt();
        in_place(sample.signum() * windowed.min(to_stop))
    }

    /// Whether the command `target` keeps the footprint off lethal cells and
    /// on the map for `sim_time` (the goal branch's `checkTrajectory`).
    fn legal(
        &mut self,
        map: &Costmap,
        pose: [f64; 3],
        vel: [f64; 2],
        target: [f64; 2],
        footprint: &[Point],
    ) -> bool {
        self.simulate(map, pose, vel, target, footprint, false).cost >= 0.0
    }

    /// The velocity for this control step, or `None` when no trajectory is
    /// legal (the rollout planner "failed to find a valid plan").
    ///
    /// `plan` is the global plan (world points from the robot on), `pose` the
    /// robot's (x, y, θ), `vel` its measured (v, ω), `footprint` the padded
    /// footprint's corners in the robot's frame, `goal` the final goal.
    pub fn best_velocity(
        &mut self,
        map: &Costmap,
        plan: &[Point],
        pose: [f64; 3],
        vel: [f64; 2],
        footprint: &[Point],
        goal: Point,
    ) -> Option<[f64; 2]> {
        let local = local_plan(map, plan, pose);
        if local.is_empty() {
            return None;
        }
        self.distances(map, &local, pose, vel[0]);
        let best = self.create_trajectories(map, pose, vel, footprint, goal);
        (best.cost >= 0.0).then_some([best.v, best.w])
    }

    /// Fills the path and goal distance grids (BFS, 4-connected, through cells
    /// below the inscribed cost).
    /// Fills the path and goal distance grids (BFS, 4-connected, through cells
    /// below the inscribed cost) over the cells a trajectory of this step can
    /// reach: each search stops once every cell of the square around the
    /// robot that holds them all has its distance (exact there: a BFS settles
    /// a cell when it first reaches it).
    fn distances(&mut self, map: &Costmap, local: &[(usize, usize)], pose: [f64; 3], speed: f64) {
        let cells = map.cells * map.cells;
        let unreachable = cells as u32 + 1;
        let c = &self.cfg;
        let reach = speed.abs().max(c.max_vel_x.abs()).max(c.escape_vel.abs()) * c.sim_time
            + c.heading_lookahead;
        let r = (reach / map.resolution).ceil() as i64 + 2;
        let (rx, ry) = map.cell_coords([pose[0], pose[1]]);
        let last = map.cells as i64 - 1;
        let square = [
            (rx - r).clamp(0, last) as usize,
            (ry - r).clamp(0, last) as usize,
            (rx + r).clamp(0, last) as usize,
            (ry + r).clamp(0, last) as usize,
        ];
        self.path_dist.clear();
        self.path_dist.resize(cells, unreachable);
        self.goal_dist.clear();
        self.goal_dist.resize(cells, unreachable);
        let mut grid = std::mem::take(&mut self.path_dist);
        self.bfs(map, local, square, &mut grid);
        self.path_dist = grid;
        let mut grid = std::mem::take(&mut self.goal_dist);
        let goal = [*local.last().expect("non-empty")];
        self.bfs(map, &goal, square, &mut grid);
        self.goal_dist = grid;
    }

    /// A breadth-first search from `seeds` until every cell of `square` has
    /// its distance. A cell is settled when first reached, so `grid` (all
    /// `unreachable` on entry) says which cells are: the queue holds cell
    /// coordinates, sparing a division per cell.
    fn bfs(
        &mut self,
        map: &Costmap,
        seeds: &[(usize, usize)],
        square: [usize; 4],
        grid: &mut [u32],
    ) {
        let n = map.cells;
        let obstacle = (n * n) as u32;
        let unreachable = obstacle + 1;
        let mut queue = std::mem::take(&mut self.queue);
        queue.clear();
        let [sx0, sy0, sx1, sy1] = square;
        let in_square = |x: usize, y: usize| x >= sx0 && x <= sx1 && y >= sy0 && y <= sy1;
        let mut remaining = (sx1 - sx0 + 1) * (sy1 - sy0 + 1);
        for &(x, y) in seeds {
            let i = y * n + x;
            if grid[i] == unreachable {
                remaining -= usize::from(in_square(x, y));
                queue.push((x as u32, y as u32));
            }
            grid[i] = 0;
        }
        let costs = map.costs();
        let mut head = 0;
        while head < queue.len() && remaining > 0 {
            let (x, y) = (queue[head].0 as usize, queue[head].1 as usize);
            head += 1;
            let d = grid[y * n + x] + 1;
            let neighbours = [
                (x > 0, x.wrapping_sub(1), y),
                (x + 1 < n, x + 1, y),
                (y > 0, x, y.wrapping_sub(1)),
                (y + 1 < n, x, y + 1),
            ];
            for (inside, kx, ky) in neighbours {
                if !inside {
                    continue;
                }
                let k = ky * n + kx;
                if grid[k] != unreachable {
                    continue;
                }
                remaining -= usize::from(in_square(kx, ky));
                if costs[k] >= INSCRIBED {
                    // Inscribed, lethal or unknown: a wall to the distances.
                    grid[k] = obstacle;
                    continue;
                }
                grid[k] = d;
                queue.push((kx as u32, ky as u32));
            }
        }
        self.queue = queue;
    }

    fn create_trajectories(
        &mut self,
        map: &Costmap,
        pose: [f64; 3],
        vel: [f64; 2],
        footprint: &[Point],
        goal: Point,
    ) -> Scored {
        let c = &self.cfg;
        let period = 1.0 / c.controller_frequency;
        let goal_dist = (goal[0] - pose[0]).hypot(goal[1] - pose[1]);
        let max_x = c.max_vel_x.min(goal_dist / c.sim_time);
        let max_vel_x = max_x.min(vel[0] + c.acc_lim_x * period).max(c.min_vel_x);
        let min_vel_x = c.min_vel_x.max(vel[0] - c.acc_lim_x * period);
        let max_vel_theta = c.max_vel_theta.min(vel[1] + c.acc_lim_theta * period);
        let min_vel_theta = (-c.max_vel_theta).max(vel[1] - c.acc_lim_theta * period);
        let dvx = (max_vel_x - min_vel_x) / (c.vx_samples.max(2) - 1) as f64;
        let dvtheta = (max_vel_theta - min_vel_theta) / (c.vtheta_samples.max(2) - 1) as f64;
        let (vx_samples, vtheta_samples) = (c.vx_samples, c.vtheta_samples);
        let min_in_place = c.min_in_place_vel_theta;
        let lookahead = c.heading_lookahead;
        let escape_vel = c.escape_vel;
        let mut best = Scored {
            v: 0.0,
            w: 0.0,
            cost: -1.0,
            end: pose,
        };
        if !self.escaping {
            let mut vx = min_vel_x;
            for _ in 0..vx_samples {
                let t = self.trajectory(map, pose, vel, [vx, 0.0], footprint);
                if t.beats(&best) {
                    best = t;
                }
                let mut vtheta = min_vel_theta;
                for _ in 0..vtheta_samples.saturating_sub(1) {
                    let t = self.trajectory(map, pose, vel, [vx, vtheta], footprint);
                    if t.beats(&best) {
                        best = t;
                    }
                    vtheta += dvtheta;
                }
                vx += dvx;
            }
        }
        // Rotations in place, toward open space.
        let mut heading_dist = f64::INFINITY;
        let mut vtheta = min_vel_theta;
        for _ in 0..vtheta_samples {
            let limited = if vtheta > 0.0 {
                vtheta.max(min_in_place)
            } else {
                vtheta.min(-min_in_place)
            };
            let t = self.trajectory(map, pose, vel, [0.0, limited], footprint);
            let better = t.cost >= 0.0 && (t.cost <= best.cost || best.cost < 0.0);
            if better && (vtheta > dvtheta || vtheta < -dvtheta) {
                let ahead = [
                    t.end[0] + lookahead * t.end[2].cos(),
                    t.end[1] + lookahead * t.end[2].sin(),
                ];
                if let Some((x, y)) = map.cell_of(ahead) {
                    let ahead_dist = f64::from(self.goal_dist[y * map.cells + x]);
                    if ahead_dist < heading_dist {
                        // Not back toward a side just tried.
                        let allowed = (vtheta < 0.0 && !self.stuck_left)
                            || (vtheta > 0.0 && !self.stuck_right);
                        if allowed {
                            best = t;
                            heading_dist = ahead_dist;
                        }
                    }
                }
            }
            vtheta += dvtheta;
        }
        let here = [pose[0], pose[1]];
        if best.cost >= 0.0 {
            if best.v <= 0.0 {
                if best.w < 0.0 {
                    if self.rotating_right {
                        self.stuck_right = true;
                    }
                    self.rotating_left = true;
                } else if best.w > 0.0 {
                    if self.rotating_left {
                        self.stuck_left = true;
                    }
                    self.rotating_right = true;
                }
                self.prev = here;
            }
            self.reset_flags_if_moved(here);
            self.end_escape_if_left(pose);
            return best;
        }
        // Nothing legal: back up slowly, even into what the map shows blocked.
        let mut back = self.trajectory(map, pose, vel, [escape_vel, 0.0], footprint);
        self.reset_flags_if_moved(here);
        if !self.escaping && back.cost > -2.0 {
            self.escape = pose;
            self.escaping = true;
        }
        self.end_escape_if_left(pose);
        if back.cost == -1.0 {
            back.cost = 1.0;
        }
        back
    }

    fn reset_flags_if_moved(&mut self, here: Point) {
        if (here[0] - self.prev[0]).hypot(here[1] - self.prev[1]) > self.cfg.oscillation_reset_dist
        {
            self.rotating_left = false;
            self.rotating_right = false;
            self.stuck_left = false;
            self.stuck_right = false;
        }
    }

    fn end_escape_if_left(&mut self, pose: [f64; 3]) {
        let moved = (pose[0] - self.escape[0]).hypot(pose[1] - self.escape[1]);
        let turned = wrap_angle(pose[2] - self.escape[2]).abs();
        if moved > self.cfg.escape_reset_dist || turned > self.cfg.escape_reset_theta {
            self.escaping = false;
        }
    }

    /// Simulates the sample `target` (v, ω) from `pose` at measured `vel`, and
    /// scores it.
    fn trajectory(
        &mut self,
        map: &Costmap,
        pose: [f64; 3],
        vel: [f64; 2],
        target: [f64; 2],
        footprint: &[Point],
    ) -> Scored {
        self.simulate(map, pose, vel, target, footprint, true)
    }

    /// [`Self::trajectory`]; without `score`, only the footprint's legality
    /// is tested (the cost is 0 when legal).
    fn simulate(
        &mut self,
        map: &Costmap,
        pose: [f64; 3],
        vel: [f64; 2],
        target: [f64; 2],
        footprint: &[Point],
        score: bool,
    ) -> Scored {
        self.rollouts += 1;
        let c = &self.cfg;
        let steps = ((target[0].abs() * c.sim_time / c.sim_granularity)
            .max(target[1].abs() / c.angular_sim_granularity)
            + 0.5) as usize;
        let steps = steps.max(1);
        let dt = c.sim_time / steps as f64;
        let scale = if c.meter_scoring { map.resolution } else { 1.0 };
        let impossible = (map.cells * map.cells) as u32;
        let (mut x, mut y, mut th) = (pose[0], pose[1], pose[2]);
        let (mut v, mut w) = (vel[0], vel[1]);
        let (mut path_dist, mut goal_dist, mut occ) = (0u32, 0u32, 0.0f64);
        let invalid = |cost: f64, end: [f64; 3]| Scored {
            v: target[0],
            w: target[1],
            cost,
            end,
        };
        for _ in 0..steps {
            let Some((cx, cy)) = map.cell_of([x, y]) else {
                return invalid(-1.0, [x, y, th]);
            };
            let heading = th.sin_cos();
            let Some(fp) = footprint_cost_at(map, [x, y], heading, footprint) else {
                return invalid(-1.0, [x, y, th]);
            };
            occ = occ.max(fp).max(f64::from(map.cost(cx, cy)));
            if score {
                let i = cy * map.cells + cx;
                path_dist = self.path_dist[i];
                goal_dist = self.goal_dist[i];
                if path_dist >= impossible || goal_dist >= impossible {
                    return invalid(-2.0, [x, y, th]);
                }
            }
            v = next_velocity(target[0], v, c.acc_lim_x, dt);
            w = next_velocity(target[1], w, c.acc_lim_theta, dt);
            x += v * heading.1 * dt;
            y += v * heading.0 * dt;
            th += w * dt;
        }
        if !score {
            occ = 0.0;
        }
        let cost = scale
            * (c.pdist_scale * f64::from(path_dist)
                + c.gdist_scale * f64::from(goal_dist)
                + c.occdist_scale * occ);
        Scored {
            v: target[0],
            w: target[1],
            cost,
            end: [x, y, th],
        }
    }
}

/// base_local_planner's velocity update: toward the sample within the
/// acceleration limit.
fn next_velocity(goal: f64, v: f64, acc: f64, dt: f64) -> f64 {
    if goal >= v {
        goal.min(v + acc * dt)
    } else {
        goal.max(v - acc * dt)
    }
}

/// The highest cost on the outline of the footprint at `pose`, or `None` when
/// it touches a lethal or unknown cell or leaves the map (CostmapModel's
/// polygon test: the outline only, each edge a line of cells).
pub fn footprint_cost(map: &Costmap, pose: [f64; 3], footprint: &[Point]) -> Option<f64> {
    footprint_cost_at(map, [pose[0], pose[1]], pose[2].sin_cos(), footprint)
}

/// [`footprint_cost`] with the heading given as its sine and cosine (the
/// trajectory's step has them already).
fn footprint_cost_at(
    map: &Costmap,
    at: Point,
    heading: (f64, f64),
    footprint: &[Point],
) -> Option<f64> {
    // Called for every step of every sampled trajectory: the corners' cells
    // stay on the stack.
    let cells: smallvec::SmallVec<[(i64, i64); 8]> = footprint
        .iter()
        .map(|&p| map.cell_coords(corner(p, at, heading)))
        .collect();
    let (mut lo, mut hi) = ((i64::MAX, i64::MAX), (i64::MIN, i64::MIN));
    for &(x, y) in &cells {
        lo = (lo.0.min(x), lo.1.min(y));
        hi = (hi.0.max(x), hi.1.max(y));
    }
    let n = map.cells as i64;
    if lo.0 >= 0 && lo.1 >= 0 && hi.0 < n && hi.1 < n {
        // The outline lies in its corners' box: nothing there, nothing on it.
        let free = map.all_free(lo.0 as usize, lo.1 as usize, hi.0 as usize, hi.1 as usize);
        if free == Some(true) {
            return Some(0.0);
        }
    }
    let mut worst = 0u8;
    for i in 0..cells.len() {
        let (a, b) = (cells[i], cells[(i + 1) % cells.len()]);
        // An edge lies in its ends' box: nothing there, nothing on it (and
        // a free edge adds nothing to the worst cost).
        let (x0, x1) = (a.0.min(b.0), a.0.max(b.0));
        let (y0, y1) = (a.1.min(b.1), a.1.max(b.1));
        if x0 >= 0
            && y0 >= 0
            && x1 < n
            && y1 < n
            && map.all_free(x0 as usize, y0 as usize, x1 as usize, y1 as usize) == Some(true)
        {
            continue;
        }
        for (x, y) in line_cells(a, b) {
            let c = map.cost_at(x, y)?;
            if c == LETHAL || c == NO_INFORMATION {
                return None;
            }
            worst = worst.max(c);
        }
    }
    Some(f64::from(worst))
}

/// The global plan's points within the local map (from the first within half
/// the map's size of the robot, while they stay within it), as cells, with
/// points added wherever two are more than a cell apart. Cells of unknown cost
/// end it.
fn local_plan(map: &Costmap, plan: &[Point], pose: [f64; 3]) -> Vec<(usize, usize)> {
    let threshold = 0.5 * map.cells as f64 * map.resolution;
    let near = |p: &Point| (p[0] - pose[0]).hypot(p[1] - pose[1]) <= threshold;
    let Some(first) = plan.iter().position(near) else {
        return Vec::new();
    };
    let kept: Vec<Point> = plan[first..]
        .iter()
        .take_while(|p| near(p))
        .copied()
        .collect();
    let mut dense = Vec::with_capacity(kept.len() * 2);
    for (k, p) in kept.iter().enumerate() {
        if k > 0 {
            let q = kept[k - 1];
            let gap = (p[0] - q[0]).hypot(p[1] - q[1]);
            let extra = (gap / map.resolution).ceil() as usize;
            for j in 1..extra {
                let t = j as f64 / extra as f64;
                dense.push([q[0] + t * (p[0] - q[0]), q[1] + t * (p[1] - q[1])]);
            }
        }
        dense.push(*p);
    }
    let mut cells = Vec::with_capacity(dense.len());
    let mut started = false;
    for p in dense {
        match map.cell_of(p) {
            Some((x, y)) if map.cost(x, y) != NO_INFORMATION => {
                started = true;
                if cells.last() != Some(&(x, y)) {
                    cells.push((x, y));
                }
            }
            _ if started => break,
            _ => {}
        }
    }
    cells
}
