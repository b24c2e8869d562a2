//! Nav2's MPPI controller (`nav2_mppi_controller`), as its documentation
//! describes it, in the place of the DWA inside the stack: the same costmaps,
//! the same NavFn plan.
//!
//! Each control step: `batch_size` control sequences of `time_steps` steps of
//! `model_dt` are the current optimal sequence plus Gaussian noise (`vx_std`,
//! `wz_std`; drawn once at the start and at each reset, as with
//! `regenerate_noises: false`); the diff-drive model turns them into
//! velocities within the acceleration limits, starting from the measured
//! velocity, and integrates them into poses. The critics score every
//! trajectory; the new sequence is the softmax-weighted mean of the noised
//! ones (`temperature`), with the control-cost term `gamma / std²` of
//! information-theoretic MPPI, clipped to the limits and smoothed by the
//! 9-point Savitzky-Golay filter over the last four commands. The command is
//! the sequence's second element (the controller period equals `model_dt`, so
//! the sequence is shifted by one each step). When every trajectory collides
//! the optimizer resets and tries again, once (`retry_attempt_limit`); then it
//! reports failure, and move_base's patience and recoveries take over.
//!
//! Critics (Nav2's default set, defaults from its parameter tables):
//! Constraint, Cost (point cost at the centre, `consider_footprint: false`),
//! Goal, GoalAngle, PathAlign, PathFollow, PathAngle (forward preference),
//! PreferForward. GoalAngle acts only when the goal has a heading
//! ([`super::MoveBase::with_goal_yaw`]); pathlab's goals are points, so by
//! default it never does. The goal check is Nav2's stateful
//! `SimpleGoalChecker` (within 0.25 m, latched; then, with a goal heading,
//! within 0.25 rad of it); the local path is the global plan from its point
//! nearest the robot, pruned at `prune_distance` along it.

use super::costmap::{Costmap, INSCRIBED, LETHAL};
use crate::geometry::Point;
use crate::seed::RunRng;
use crate::sim::robot::wrap_angle;
use rand_distr::{Distribution, Normal};

/// The controller's parameters; Nav2's documented defaults, but for the
/// robot's own limits (`vx_max`, `wz_max`, the accelerations), which the
/// stack's builder sets from the robot.
#[derive(Clone, Debug, PartialEq)]
pub struct MppiConfig {
    /// Sampled sequences per step.
    pub batch_size: usize,
    /// Steps per sequence.
    pub time_steps: usize,
    /// Step of the model (s), the controller period.
    pub model_dt: f64,
    /// Sampling standard deviation of the speed (m/s).
    pub vx_std: f64,
    /// Sampling standard deviation of the turn rate (rad/s).
    pub wz_std: f64,
    /// Fastest forward speed (m/s).
    pub vx_max: f64,
    /// Fastest backward speed (m/s, negative).
    pub vx_min: f64,
    /// Fastest turn (rad/s).
    pub wz_max: f64,
    /// Linear acceleration limit of the motion model (m/s²).
    pub ax_max: f64,
    /// Angular acceleration limit of the motion model (rad/s²).
    pub az_max: f64,
    /// Softmax temperature.
    pub temperature: f64,
    /// Weight of the control cost.
    pub gamma: f64,
    /// Resets and retries after all trajectories collided, before failing.
    pub retry_attempt_limit: usize,
    /// How far along the global plan the local path reaches (m).
    pub prune_distance: f64,
    /// Distance to the goal that counts as reached (m).
    pub xy_goal_tolerance: f64,
    /// ConstraintCritic's weight.
    pub constraint_weight: f64,
    /// CostCritic's weight (divided by 254 as Nav2 does).
    pub cost_weight: f64,
    /// CostCritic's cost of a point within the inscribed radius.
    pub critical_cost: f64,
    /// CostCritic's cost of a colliding trajectory.
    pub collision_cost: f64,
    /// Within this of the goal CostCritic drops its preferential term (m).
    pub near_goal_distance: f64,
    /// CostCritic's stride along a trajectory.
    pub cost_point_step: usize,
    /// GoalCritic's weight.
    pub goal_weight: f64,
    /// GoalCritic acts within this of the goal (m).
    pub goal_threshold: f64,
    /// GoalAngleCritic's weight.
    pub goal_angle_weight: f64,
    /// GoalAngleCritic acts within this of the goal (m), when it has a heading.
    pub goal_angle_threshold: f64,
    /// The goal checker's heading tolerance, when the goal has a heading (rad).
    pub yaw_goal_tolerance: f64,
    /// PathAlignCritic's weight.
    pub path_align_weight: f64,
    /// PathAlignCritic's largest share of blocked path points.
    pub max_path_occupancy_ratio: f64,
    /// PathAlignCritic acts once the furthest path point reached is this far in.
    pub path_align_offset: usize,
    /// PathAlignCritic's stride along a trajectory.
    pub path_align_point_step: usize,
    /// PathAlignCritic acts beyond this of the goal (m).
    pub path_align_threshold: f64,
    /// PathFollowCritic's weight.
    pub path_follow_weight: f64,
    /// PathFollowCritic's point: this many past the furthest reached.
    pub path_follow_offset: usize,
    /// PathFollowCritic acts beyond this of the goal (m).
    pub path_follow_threshold: f64,
    /// PathAngleCritic's weight.
    pub path_angle_weight: f64,
    /// PathAngleCritic's point: this many past the furthest reached.
    pub path_angle_offset: usize,
    /// PathAngleCritic acts beyond this of the goal (m).
    pub path_angle_threshold: f64,
    /// PathAngleCritic acts when the robot is turned away from its point by more (rad).
    pub max_angle_to_furthest: f64,
    /// PreferForwardCritic's weight.
    pub prefer_forward_weight: f64,
    /// PreferForwardCritic acts beyond this of the goal (m).
    pub prefer_forward_threshold: f64,
}

impl Default for MppiConfig {
    fn default() -> Self {
        MppiConfig {
            batch_size: 1000,
            time_steps: 56,
            model_dt: 0.05,
            vx_std: 0.2,
            wz_std: 0.4,
            vx_max: 0.5,
            vx_min: -0.35,
            wz_max: 1.9,
            ax_max: 3.0,
            az_max: 3.5,
            temperature: 0.3,
            gamma: 0.015,
            retry_attempt_limit: 1,
            prune_distance: 1.7,
            xy_goal_tolerance: 0.25,
            constraint_weight: 4.0,
            cost_weight: 3.81,
            critical_cost: 300.0,
            collision_cost: 1_000_000.0,
            near_goal_distance: 0.5,
            cost_point_step: 2,
            goal_weight: 5.0,
            goal_threshold: 1.4,
            goal_angle_weight: 3.0,
            goal_angle_threshold: 0.5,
            yaw_goal_tolerance: 0.25,
            path_align_weight: 10.0,
            max_path_occupancy_ratio: 0.07,
            path_align_offset: 20,
            path_align_point_step: 4,
            path_align_threshold: 0.5,
            path_follow_weight: 5.0,
            path_follow_offset: 6,
            path_follow_threshold: 1.4,
            path_angle_weight: 2.2,
            path_angle_offset: 4,
            path_angle_threshold: 0.5,
            max_angle_to_furthest: std::f64::consts::FRAC_PI_4,
            prefer_forward_weight: 5.0,
            prefer_forward_threshold: 0.5,
        }
    }
}

/// The optimizer's state between control steps. Like Nav2's (xtensor of
/// `float`), it computes in single precision; the parameters stay `f64`.
#[derive(Clone, Debug)]
pub struct Mppi {
    cfg: MppiConfig,
    /// The optimal sequence (speed, turn rate per step).
    vx: Vec<f32>,
    wz: Vec<f32>,
    /// The fixed noise, step-major (`time_steps` rows of `stride`).
    noise_vx: Vec<f32>,
    noise_wz: Vec<f32>,
    /// The last four commands (oldest first), for the smoothing filter.
    history: [[f32; 2]; 4],
    // The trajectories' poses, step-major like the noise; the noised
    // controls are recomputed where needed rather than stored (the arrays
    // then fit the cache).
    x: Vec<f32>,
    y: Vec<f32>,
    yaw: Vec<f32>,
    costs: Vec<f32>,
    /// Per trajectory, the index of the path point nearest its end.
    reach: Vec<usize>,
    /// The batch padded to whole chunks of `LANES`: the row length of the
    /// step-major arrays (the padding's noise stays zero, its costs unread).
    stride: usize,
    /// The goal checker's position held (stateful: once within tolerance).
    position_reached: bool,
    reached: bool,
    /// The noise's own stream (from the run's).
    rng: RunRng,
    /// Trajectories simulated, over the run.
    pub rollouts: u64,
}

/// The parameters the inner loops read, in the optimizer's precision.
struct Limits {
    dt: f32,
    vx_min: f32,
    vx_max: f32,
    wz_max: f32,
    dv: f32,
    dw: f32,
}

impl Limits {
    /// A speed within `vx_min..=vx_max`.
    #[inline]
    fn clip_vx(&self, v: f32) -> f32 {
        v.max(self.vx_min).min(self.vx_max)
    }

    /// A turn rate within `±wz_max`.
    #[inline]
    fn clip_wz(&self, w: f32) -> f32 {
        w.max(-self.wz_max).min(self.wz_max)
    }

    fn of(c: &MppiConfig) -> Limits {
        Limits {
            dt: c.model_dt as f32,
            vx_min: c.vx_min as f32,
            vx_max: c.vx_max as f32,
            wz_max: c.wz_max as f32,
            dv: (c.ax_max * c.model_dt) as f32,
            dw: (c.az_max * c.model_dt) as f32,
        }
    }
}

impl Mppi {
    /// A controller at rest, its noise drawn from `rng`.
    pub fn new(cfg: MppiConfig, rng: RunRng) -> Mppi {
        let stride = cfg.batch_size.div_ceil(LANES) * LANES;
        let n = stride * cfg.time_steps;
        let mut m = Mppi {
            vx: vec![0.0; cfg.time_steps],
            wz: vec![0.0; cfg.time_steps],
            noise_vx: vec![0.0; n],
            noise_wz: vec![0.0; n],
            history: [[0.0; 2]; 4],
            x: vec![0.0; n],
            y: vec![0.0; n],
            yaw: vec![0.0; n],
            costs: vec![0.0; cfg.batch_size],
            reach: vec![0; cfg.batch_size],
            stride,
            position_reached: false,
            reached: false,
            rng,
            rollouts: 0,
            cfg,
        };
        m.reset();
        m
    }

    /// The parameters.
    pub fn config(&self) -> &MppiConfig {
        &self.cfg
    }

    /// Whether the goal checker holds the goal reached.
    pub fn goal_reached(&self) -> bool {
        self.reached
    }

    /// Back to rest: a zero sequence, no history, fresh noise.
    fn reset(&mut self) {
        self.vx.iter_mut().for_each(|v| *v = 0.0);
        self.wz.iter_mut().for_each(|v| *v = 0.0);
        self.history = [[0.0; 2]; 4];
        let vx = Normal::new(0.0, (self.cfg.vx_std as f32).max(1e-9)).expect("a finite std");
        let wz = Normal::new(0.0, (self.cfg.wz_std as f32).max(1e-9)).expect("a finite std");
        for i in 0..self.cfg.time_steps {
            for k in i * self.stride..i * self.stride + self.cfg.batch_size {
                self.noise_vx[k] = vx.sample(&mut self.rng);
                self.noise_wz[k] = wz.sample(&mut self.rng);
            }
        }
    }

    /// The command for this control step, or `None` when every trajectory
    /// collided after the retries (the controller failed). `plan` is the
    /// global plan, `pose` the robot's (x, y, θ), `vel` its measured (v, ω),
    /// `goal_yaw` the heading to end in, if any.
    pub fn compute_velocity(
        &mut self,
        map: &Costmap,
        plan: &[Point],
        pose: [f64; 3],
        vel: [f64; 2],
        goal: Point,
        goal_yaw: Option<f64>,
    ) -> Option<[f64; 2]> {
        let to_goal = (goal[0] - pose[0]).hypot(goal[1] - pose[1]);
        if to_goal <= self.cfg.xy_goal_tolerance {
            self.position_reached = true;
        }
        let aligned = goal_yaw
            .is_none_or(|yaw| wrap_angle(pose[2] - yaw).abs() <= self.cfg.yaw_goal_tolerance);
        if self.position_reached && aligned {
            self.reached = true;
            return Some([0.0, 0.0]);
        }
        let path = local_path(plan, pose, self.cfg.prune_distance);
        if path.is_empty() {
            return None;
        }
        let mut attempts = 0;
        loop {
            if self.optimize(map, &path, pose, vel, goal, goal_yaw) {
                break;
            }
            self.reset();
            attempts += 1;
            if attempts > self.cfg.retry_attempt_limit {
                return None;
            }
        }
        self.smooth();
        let command = [f64::from(self.vx[1]), f64::from(self.wz[1])];
        self.shift();
        Some(command)
    }

    /// One MPPI iteration; false when every trajectory collides.
    fn optimize(
        &mut self,
        map: &Costmap,
        path: &[Point],
        pose: [f64; 3],
        vel: [f64; 2],
        goal: Point,
        goal_yaw: Option<f64>,
    ) -> bool {
        let free = self.rollout_and_score(map, path, pose, vel, goal);
        self.score_against_the_path(map, path, pose);
        if let Some(yaw) = goal_yaw {
            self.score_the_goal_heading(pose, goal, yaw);
        }
        let c = &self.cfg;
        let lim = Limits::of(c);
        let (b, t) = (c.batch_size, c.time_steps);
        let least = self.costs.iter().copied().fold(f32::INFINITY, f32::min);
        let temperature = c.temperature as f32;
        let mut weights: Vec<f32> = self
            .costs
            .iter()
            .map(|&cost| (-(cost - least) / temperature).exp())
            .collect();
        let total = lane_sum(&weights);
        weights.iter_mut().for_each(|w| *w /= total);
        // The weighted mean of the noised sequences, step by step.
        let mut noised = vec![0.0f32; b];
        for i in 0..t {
            let row = i * self.stride..i * self.stride + b;
            let (u, nv) = (self.vx[i], &self.noise_vx[row.clone()]);
            for (out, &n) in noised.iter_mut().zip(nv) {
                *out = lim.clip_vx(u + n);
            }
            let v = lane_dot(&weights, &noised);
            let (u, nw) = (self.wz[i], &self.noise_wz[row]);
            for (out, &n) in noised.iter_mut().zip(nw) {
                *out = lim.clip_wz(u + n);
            }
            let w = lane_dot(&weights, &noised);
            self.vx[i] = lim.clip_vx(v);
            self.wz[i] = lim.clip_wz(w);
        }
        free
    }

    /// Each noised sequence through the diff-drive model (within the
    /// acceleration limits, from the measured velocity) into poses, and the
    /// critics that need only the trajectory itself (Constraint, Cost, Goal,
    /// PreferForward) with the control cost, into `costs`. Also each
    /// trajectory's nearest path point to its end. False when all collide.
    ///
    /// The arrays are step-major (element `i * stride + k` is step `i` of
    /// trajectory `k`, the stride the batch padded to whole chunks) and
    /// trajectories go through in chunks of `LANES`, their state in local
    /// arrays, so that the arithmetic vectorizes; the heading's cosine and
    /// sine are carried and turned by each step's small angle rather than
    /// recomputed.
    fn rollout_and_score(
        &mut self,
        map: &Costmap,
        path: &[Point],
        pose: [f64; 3],
        vel: [f64; 2],
        goal: Point,
    ) -> bool {
        let c = &self.cfg;
        let lim = Limits::of(c);
        let (b, t, dt) = (c.batch_size, c.time_steps, lim.dt);
        let stride = self.stride;
        let to_goal = (goal[0] - pose[0]).hypot(goal[1] - pose[1]);
        let last = *path.last().expect("non-empty");
        let to_path_end = (last[0] - pose[0]).hypot(last[1] - pose[1]);
        let near_goal = to_goal < c.near_goal_distance;
        let goal_active = to_path_end < c.goal_threshold;
        let forward_active = to_path_end >= c.prefer_forward_threshold;
        let point_step = c.cost_point_step.max(1);
        let evaluated = t.div_ceil(point_step) as f32;
        let (lx, ly) = (last[0] as f32, last[1] as f32);
        // The control cost: gamma / std² · Σ u · (u + ε − u).
        let gx = (c.gamma / (c.vx_std * c.vx_std)) as f32;
        let gw = (c.gamma / (c.wz_std * c.wz_std)) as f32;
        let constraint_weight = c.constraint_weight as f32;
        let cost_weight = (c.cost_weight / 254.0) as f32;
        let collision_cost = c.collision_cost as f32;
        let goal_weight = c.goal_weight as f32;
        let forward_weight = c.prefer_forward_weight as f32;
        let turn = SmallTurn::for_angles_up_to((c.wz_max * c.model_dt) as f32);
        let (sin0, cos0) = (pose[2] as f32).sin_cos();
        let mut any_free = false;
        for k0 in (0..stride).step_by(LANES) {
            let lane = |v: f64| [v as f32; LANES];
            let (mut v, mut w) = (lane(vel[0]), lane(vel[1]));
            let (mut cvx, mut cwz) = (v, w);
            let (mut x, mut y, mut yaw) = (lane(pose[0]), lane(pose[1]), lane(pose[2]));
            let (mut cos, mut sin) = ([cos0; LANES], [sin0; LANES]);
            let zero = [0.0f32; LANES];
            let (mut control, mut over, mut back) = (zero, zero, zero);
            let (mut to_end, mut repulsive) = (zero, zero);
            let mut collides = [false; LANES];
            for i in 0..t {
                let j = i * stride + k0;
                let (u, uw) = (self.vx[i], self.wz[i]);
                let nv: &[f32; LANES] = self.noise_vx[j..j + LANES].try_into().expect("a chunk");
                let nw: &[f32; LANES] = self.noise_wz[j..j + LANES].try_into().expect("a chunk");
                for l in 0..LANES {
                    let ncvx = lim.clip_vx(u + nv[l]);
                    let ncwz = lim.clip_wz(uw + nw[l]);
                    control[l] += gx * u * (ncvx - u) + gw * uw * (ncwz - uw);
                    // The command of the step before, within the acceleration
                    // limits (at step 0 that is the measured velocity itself).
                    v[l] = cvx[l].max(v[l] - lim.dv).min(v[l] + lim.dv);
                    w[l] = cwz[l].max(w[l] - lim.dw).min(w[l] + lim.dw);
                    cvx[l] = ncvx;
                    cwz[l] = ncwz;
                    over[l] += ((v[l] - lim.vx_max).max(0.0) + (lim.vx_min - v[l]).max(0.0)) * dt;
                    back[l] += (-v[l]).max(0.0) * dt;
                    // The heading of the step before moves it (Nav2's integration).
                    x[l] += v[l] * cos[l] * dt;
                    y[l] += v[l] * sin[l] * dt;
                    yaw[l] += w[l] * dt;
                    let (dx, dy) = (x[l] - lx, y[l] - ly);
                    to_end[l] += (dx * dx + dy * dy).sqrt();
                }
                let mut angle = w;
                angle.iter_mut().for_each(|a| *a *= dt);
                let (ts, tc) = turn.sin_cos(&angle);
                for l in 0..LANES {
                    (cos[l], sin[l]) = (
                        cos[l] * tc[l] - sin[l] * ts[l],
                        sin[l] * tc[l] + cos[l] * ts[l],
                    );
                }
                self.x[j..j + LANES].copy_from_slice(&x);
                self.y[j..j + LANES].copy_from_slice(&y);
                self.yaw[j..j + LANES].copy_from_slice(&yaw);
                // Cost: the costmap at the centre, every `cost_point_step`-th point.
                if i % point_step == 0 {
                    for l in 0..LANES {
                        if collides[l] {
                            continue;
                        }
                        match map.cell_of([f64::from(x[l]), f64::from(y[l])]) {
                            None => collides[l] = true,
                            Some((cx, cy)) => match map.cost(cx, cy) {
                                LETHAL | INSCRIBED => collides[l] = true,
                                cost if !near_goal => repulsive[l] += f32::from(cost),
                                _ => {}
                            },
                        }
                    }
                }
            }
            for l in 0..LANES.min(b.saturating_sub(k0)) {
                let obstacle = if collides[l] {
                    collision_cost
                } else {
                    any_free = true;
                    repulsive[l]
                };
                let mut cost =
                    constraint_weight * over[l] + cost_weight * obstacle / evaluated + control[l];
                if goal_active {
                    cost += goal_weight * to_end[l] / t as f32;
                }
                if forward_active {
                    cost += forward_weight * back[l];
                }
                self.costs[k0 + l] = cost;
                self.reach[k0 + l] = nearest(path, [f64::from(x[l]), f64::from(y[l])]);
            }
        }
        self.rollouts += b as u64;
        any_free
    }

    /// The critics that follow the path from the furthest point any
    /// trajectory reaches (PathAlign, PathFollow, PathAngle), into `costs`.
    fn score_against_the_path(&mut self, map: &Costmap, path: &[Point], pose: [f64; 3]) {
        let c = &self.cfg;
        let (b, t) = (c.batch_size, c.time_steps);
        let last = *path.last().expect("non-empty");
        let to_path_end = (last[0] - pose[0]).hypot(last[1] - pose[1]);
        let furthest = self.reach.iter().copied().max().unwrap_or(0);
        let path32: Vec<[f32; 2]> = path.iter().map(|p| [p[0] as f32, p[1] as f32]).collect();
        let valid: Vec<bool> = path
            .iter()
            .map(|&p| {
                map.cell_of(p)
                    .is_some_and(|(x, y)| map.cost(x, y) < INSCRIBED)
            })
            .collect();
        let dist = |a: [f32; 2], (qx, qy): (f32, f32)| {
            ((a[0] - qx) * (a[0] - qx) + (a[1] - qy) * (a[1] - qy)).sqrt()
        };
        // PathAlign: the mean distance from the path, point by point along it.
        if to_path_end >= c.path_align_threshold && furthest >= c.path_align_offset {
            let segments = furthest;
            let mut blocked = 0.0;
            let mut skip = false;
            for &ok in &valid[..segments] {
                if !ok {
                    blocked += 1.0;
                }
                if blocked / segments as f64 > c.max_path_occupancy_ratio && blocked > 2.0 {
                    skip = true;
                    break;
                }
            }
            if !skip {
                let mut along = vec![0.0f32; segments];
                for i in 1..segments {
                    along[i] = along[i - 1] + dist(path32[i], (path32[i - 1][0], path32[i - 1][1]));
                }
                let step = c.path_align_point_step.max(1);
                let weight = c.path_align_weight as f32;
                for k in 0..b {
                    let (mut px, mut py) = (self.x[k], self.y[k]);
                    let (mut travelled, mut at, mut sum, mut n) = (0.0f32, 0usize, 0.0f32, 0usize);
                    for i in (step..t).step_by(step) {
                        let (qx, qy) = (self.x[i * self.stride + k], self.y[i * self.stride + k]);
                        travelled += ((qx - px) * (qx - px) + (qy - py) * (qy - py)).sqrt();
                        (px, py) = (qx, qy);
                        while at + 1 < segments
                            && (along[at + 1] - travelled).abs() <= (along[at] - travelled).abs()
                        {
                            at += 1;
                        }
                        if valid[at] {
                            sum += dist(path32[at], (qx, qy));
                            n += 1;
                        }
                    }
                    if n > 0 {
                        self.costs[k] += weight * sum / n as f32;
                    }
                }
            }
        }
        // PathFollow: the last point to the path `path_follow_offset` past the furthest.
        if path.len() >= 2 && to_path_end >= c.path_follow_threshold {
            let end = path.len() - 1;
            let mut at = (furthest + c.path_follow_offset).min(end);
            while at + 1 < end && !valid[at] {
                at += 1;
            }
            let weight = c.path_follow_weight as f32;
            let row = (t - 1) * self.stride;
            for k in 0..b {
                self.costs[k] += weight * dist(path32[at], (self.x[row + k], self.y[row + k]));
            }
        }
        // PathAngle: headings away from the path point ahead, when the robot is.
        if to_path_end >= c.path_angle_threshold {
            let target = path[(furthest + c.path_angle_offset).min(path.len() - 1)];
            let bearing = (target[1] - pose[1]).atan2(target[0] - pose[0]);
            if wrap_angle(bearing - pose[2]).abs() >= c.max_angle_to_furthest {
                let (tx, ty) = (target[0] as f32, target[1] as f32);
                let mut sum = vec![0.0f32; b];
                for i in 0..t {
                    let row = i * self.stride;
                    for (k, total) in sum.iter_mut().enumerate() {
                        let j = row + k;
                        let to = (ty - self.y[j]).atan2(tx - self.x[j]);
                        *total += wrap_angle32(to - self.yaw[j]).abs();
                    }
                }
                let weight = c.path_angle_weight as f32;
                for (cost, total) in self.costs.iter_mut().zip(&sum) {
                    *cost += weight * total / t as f32;
                }
            }
        }
    }

    /// GoalAngle: near the goal, the mean heading error against the goal's.
    fn score_the_goal_heading(&mut self, pose: [f64; 3], goal: Point, goal_yaw: f64) {
        let c = &self.cfg;
        if (goal[0] - pose[0]).hypot(goal[1] - pose[1]) >= c.goal_angle_threshold {
            return;
        }
        let (b, t) = (c.batch_size, c.time_steps);
        let yaw = goal_yaw as f32;
        let mut sum = vec![0.0f32; b];
        for i in 0..t {
            let row = &self.yaw[i * self.stride..i * self.stride + b];
            for (total, &y) in sum.iter_mut().zip(row) {
                *total += wrap_angle32(y - yaw).abs();
            }
        }
        let weight = c.goal_angle_weight as f32;
        for (cost, total) in self.costs.iter_mut().zip(&sum) {
            *cost += weight * total / t as f32;
        }
    }

    /// The 9-point quadratic Savitzky-Golay filter over the sequence, the
    /// last four commands before it and its last value repeated after.
    fn smooth(&mut self) {
        const TAPS: [f32; 9] = [-21.0, 14.0, 39.0, 54.0, 59.0, 54.0, 39.0, 14.0, -21.0];
        let t = self.cfg.time_steps;
        if t < 21 {
            return;
        }
        for axis in 0..2 {
            let seq = if axis == 0 { &self.vx } else { &self.wz };
            let value = |i: isize| -> f32 {
                if i < 0 {
                    self.history[(4 + i) as usize][axis]
                } else {
                    seq[(i as usize).min(t - 1)]
                }
            };
            // Nav2 smooths the first t - 1 entries and leaves the last.
            let smoothed: Vec<f32> = (0..t - 1)
                .map(|i| {
                    let i = i as isize;
                    TAPS.iter()
                        .enumerate()
                        .map(|(k, tap)| {
                            let at = (i + k as isize - 4).min(t as isize - 2);
                            tap * value(at)
                        })
                        .sum::<f32>()
                        / 231.0
                })
                .collect();
            let seq = if axis == 0 {
                &mut self.vx
            } else {
                &mut self.wz
            };
            seq[..t - 1].copy_from_slice(&smoothed);
        }
        self.history.rotate_left(1);
        self.history[3] = [self.vx[1], self.wz[1]];
    }

    /// The sequence one step on: each element moves up, the last repeats.
    fn shift(&mut self) {
        let t = self.cfg.time_steps;
        self.vx.copy_within(1.., 0);
        self.wz.copy_within(1.., 0);
        self.vx[t - 1] = self.vx[t - 2];
        self.wz[t - 1] = self.wz[t - 2];
    }
}

/// An angle into (−π, π], in single precision.
fn wrap_angle32(a: f32) -> f32 {
    use std::f32::consts::{PI, TAU};
    let a = a.rem_euclid(TAU);
    if a > PI {
        a - TAU
    } else {
        a
    }
}

/// Trajectories rolled out together (two SSE registers of `f32`).
const LANES: usize = 8;

/// The sine and cosine of a step's turn, an angle no larger than a known
/// bound: a Taylor polynomial on the angle halved until it is within 0.25 rad
/// (error below 1e-9 there), then doubled back. Pure arithmetic, so the
/// rollout's loop vectorizes; at the defaults (4 rad/s x 0.05 s) no halving.
struct SmallTurn {
    /// 2^-halvings.
    scale: f32,
    halvings: u32,
}

impl SmallTurn {
    fn for_angles_up_to(bound: f32) -> SmallTurn {
        let (mut halvings, mut scale) = (0, 1.0f32);
        while bound.abs() * scale > 0.25 && halvings < 16 {
            scale *= 0.5;
            halvings += 1;
        }
        SmallTurn { scale, halvings }
    }

    /// Sines and cosines of `angles`, lane by lane.
    #[inline]
    fn sin_cos(&self, angles: &[f32; LANES]) -> ([f32; LANES], [f32; LANES]) {
        let (mut s, mut c) = ([0.0f32; LANES], [0.0f32; LANES]);
        for l in 0..LANES {
            let a = angles[l] * self.scale;
            let a2 = a * a;
            s[l] = a
                * (1.0 - a2 * (1.0 / 6.0) * (1.0 - a2 * (1.0 / 20.0) * (1.0 - a2 * (1.0 / 42.0))));
            c[l] = 1.0
                - a2 * 0.5
                    * (1.0
                        - a2 * (1.0 / 12.0)
                            * (1.0 - a2 * (1.0 / 30.0) * (1.0 - a2 * (1.0 / 56.0))));
        }
        for _ in 0..self.halvings {
            for l in 0..LANES {
                (s[l], c[l]) = (2.0 * s[l] * c[l], c[l] * c[l] - s[l] * s[l]);
            }
        }
        (s, c)
    }
}

/// A sum in eight lanes (a fixed order, so the same bytes every time).
fn lane_sum(a: &[f32]) -> f32 {
    let mut acc = [0.0f32; 8];
    let chunks = a.chunks_exact(8);
    let rest: f32 = chunks.remainder().iter().sum();
    for chunk in chunks {
        for (s, v) in acc.iter_mut().zip(chunk) {
            *s += v;
        }
    }
    acc.iter().sum::<f32>() + rest
}

/// A dot product in eight lanes.
fn lane_dot(a: &[f32], b: &[f32]) -> f32 {
    let mut acc = [0.0f32; 8];
    let (ca, cb) = (a.chunks_exact(8), b.chunks_exact(8));
    let rest: f32 = ca
        .remainder()
        .iter()
        .zip(cb.remainder())
        .map(|(x, y)| x * y)
        .sum();
    for (x, y) in ca.zip(cb) {
        for l in 0..8 {
            acc[l] += x[l] * y[l];
        }
    }
    acc.iter().sum::<f32>() + rest
}

/// Index of the point of `path` nearest `p`.
fn nearest(path: &[Point], p: Point) -> usize {
    let mut best = (f64::INFINITY, 0);
    for (i, q) in path.iter().enumerate() {
        let d = (q[0] - p[0]).powi(2) + (q[1] - p[1]).powi(2);
        if d < best.0 {
            best = (d, i);
        }
    }
    best.1
}

/// The global plan from its point nearest the robot, up to `prune` metres
/// along it (Nav2's path handler).
fn local_path(plan: &[Point], pose: [f64; 3], prune: f64) -> Vec<Point> {
    if plan.is_empty() {
        return Vec::new();
    }
    let start = nearest(plan, [pose[0], pose[1]]);
    let mut out = vec![plan[start]];
    let mut along = 0.0;
    for w in plan[start..].windows(2) {
        along += (w[1][0] - w[0][0]).hypot(w[1][1] - w[0][1]);
        if along > prune {
            break;
        }
        out.push(w[1]);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn test_rng() -> RunRng {
        crate::seed::run_rng(7, "test", "mppi", 0)
    }

    #[test]
    fn the_filter_keeps_a_constant_sequence() {
        let mut m = Mppi::new(
            MppiConfig {
                batch_size: 4,
                ..MppiConfig::default()
            },
            test_rng(),
        );
        m.vx.iter_mut().for_each(|v| *v = 0.4);
        m.history = [[0.4, 0.0]; 4];
        m.smooth();
        assert!(m.vx.iter().all(|v| (v - 0.4).abs() < 1e-6), "{:?}", m.vx);
    }

    #[test]
    fn the_small_turn_matches_the_library_sine_and_cosine() {
        for bound in [0.2f32, 0.25, 1.0, 3.0] {
            let turn = SmallTurn::for_angles_up_to(bound);
            let mut angles = [0.0f32; LANES];
            for (l, a) in angles.iter_mut().enumerate() {
                *a = bound * (l as f32 / (LANES - 1) as f32 * 2.0 - 1.0);
            }
            let (s, c) = turn.sin_cos(&angles);
            for l in 0..LANES {
                let (ws, wc) = f64::from(angles[l]).sin_cos();
                assert!(
                    (f64::from(s[l]) - ws).abs() < 1e-6,
                    "sin {} at bound {bound}",
                    angles[l]
                );
                assert!(
                    (f64::from(c[l]) - wc).abs() < 1e-6,
                    "cos {} at bound {bound}",
                    angles[l]
                );
            }
        }
    }

    #[test]
    fn the_lane_sums_are_the_sums() {
        let a: Vec<f32> = (0..1003).map(|i| (i % 7) as f32 * 0.5).collect();
        let b: Vec<f32> = (0..1003).map(|i| (i % 3) as f32).collect();
        let sum: f64 = a.iter().map(|&x| f64::from(x)).sum();
        let dot: f64 = a.iter().zip(&b).map(|(&x, &y)| f64::from(x * y)).sum();
        assert!((f64::from(lane_sum(&a)) - sum).abs() < 1e-3 * sum);
        assert!((f64::from(lane_dot(&a, &b)) - dot).abs() < 1e-3 * dot);
    }

    #[test]
    fn the_local_path_is_pruned_along_the_plan() {
        let plan: Vec<Point> = (0..100).map(|i| [f64::from(i) * 0.05, 0.0]).collect();
        let path = local_path(&plan, [1.0, 0.1, 0.0], 1.7);
        assert_eq!(path.first(), Some(&[1.0, 0.0]));
        // 1.7 m along, give or take the sums' last bit: 2.65 or 2.7.
        let end = path.last().unwrap()[0];
        assert!((2.65 - 1e-9..=2.7 + 1e-9).contains(&end), "{end}");
        assert!(path.iter().all(|p| p[0] >= 1.0));
    }
}
