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
//! Goal, PathAlign, PathFollow, PathAngle (forward preference), PreferForward.
//! GoalAngle is left out: pathlab's goals are points, with no heading to hold.
//! The goal check is Nav2's `SimpleGoalChecker` (0.25 m); the local path is
//! the global plan from its point nearest the robot, pruned at
//! `prune_distance` along it.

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

/// The optimizer's state between control steps.
#[derive(Clone, Debug)]
pub struct Mppi {
    cfg: MppiConfig,
    /// The optimal sequence (speed, turn rate per step).
    vx: Vec<f64>,
    wz: Vec<f64>,
    /// The fixed noise, `batch_size x time_steps` each.
    noise_vx: Vec<f64>,
    noise_wz: Vec<f64>,
    /// The last four commands (oldest first), for the smoothing filter.
    history: [[f64; 2]; 4],
    // Work arrays, `batch_size x time_steps` each.
    cvx: Vec<f64>,
    cwz: Vec<f64>,
    svx: Vec<f64>,
    swz: Vec<f64>,
    x: Vec<f64>,
    y: Vec<f64>,
    yaw: Vec<f64>,
    costs: Vec<f64>,
    reached: bool,
    /// The noise's own stream (from the run's).
    rng: RunRng,
    /// Trajectories simulated, over the run.
    pub rollouts: u64,
}

impl Mppi {
    /// A controller at rest, its noise drawn from `rng`.
    pub fn new(cfg: MppiConfig, rng: RunRng) -> Mppi {
        let n = cfg.batch_size * cfg.time_steps;
        let mut m = Mppi {
            vx: vec![0.0; cfg.time_steps],
            wz: vec![0.0; cfg.time_steps],
            noise_vx: vec![0.0; n],
            noise_wz: vec![0.0; n],
            history: [[0.0; 2]; 4],
            cvx: vec![0.0; n],
            cwz: vec![0.0; n],
            svx: vec![0.0; n],
            swz: vec![0.0; n],
            x: vec![0.0; n],
            y: vec![0.0; n],
            yaw: vec![0.0; n],
            costs: vec![0.0; cfg.batch_size],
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
        let vx = Normal::new(0.0, self.cfg.vx_std.max(1e-9)).expect("a finite std");
        let wz = Normal::new(0.0, self.cfg.wz_std.max(1e-9)).expect("a finite std");
        for k in 0..self.noise_vx.len() {
            self.noise_vx[k] = vx.sample(&mut self.rng);
            self.noise_wz[k] = wz.sample(&mut self.rng);
        }
    }

    /// The command for this control step, or `None` when every trajectory
    /// collided after the retries (the controller failed). `plan` is the
    /// global plan, `pose` the robot's (x, y, θ), `vel` its measured (v, ω).
    pub fn compute_velocity(
        &mut self,
        map: &Costmap,
        plan: &[Point],
        pose: [f64; 3],
        vel: [f64; 2],
        goal: Point,
    ) -> Option<[f64; 2]> {
        let to_goal = (goal[0] - pose[0]).hypot(goal[1] - pose[1]);
        if to_goal <= self.cfg.xy_goal_tolerance {
            self.reached = true;
            return Some([0.0, 0.0]);
        }
        let path = local_path(plan, pose, self.cfg.prune_distance);
        if path.is_empty() {
            return None;
        }
        let mut attempts = 0;
        loop {
            if self.optimize(map, &path, pose, vel, goal) {
                break;
            }
            self.reset();
            attempts += 1;
            if attempts > self.cfg.retry_attempt_limit {
                return None;
            }
        }
        self.smooth();
        let command = [self.vx[1], self.wz[1]];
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
    ) -> bool {
        self.rollout(pose, vel);
        self.costs.iter_mut().for_each(|c| *c = 0.0);
        let free = self.score(map, path, pose, goal);
        let c = &self.cfg;
        let (b, t) = (c.batch_size, c.time_steps);
        // The control cost: gamma / std² · Σ u · (u + ε − u).
        let (gx, gw) = (
            c.gamma / (c.vx_std * c.vx_std),
            c.gamma / (c.wz_std * c.wz_std),
        );
        for k in 0..b {
            let mut sum = 0.0;
            for i in 0..t {
                let j = k * t + i;
                sum += gx * self.vx[i] * (self.cvx[j] - self.vx[i])
                    + gw * self.wz[i] * (self.cwz[j] - self.wz[i]);
            }
            self.costs[k] += sum;
        }
        let least = self.costs.iter().copied().fold(f64::INFINITY, f64::min);
        let mut weights: Vec<f64> = self
            .costs
            .iter()
            .map(|&cost| (-(cost - least) / c.temperature).exp())
            .collect();
        let total: f64 = weights.iter().sum();
        weights.iter_mut().for_each(|w| *w /= total);
        for i in 0..t {
            let (mut v, mut w) = (0.0, 0.0);
            for (k, weight) in weights.iter().enumerate() {
                v += weight * self.cvx[k * t + i];
                w += weight * self.cwz[k * t + i];
            }
            self.vx[i] = v.clamp(c.vx_min, c.vx_max);
            self.wz[i] = w.clamp(-c.wz_max, c.wz_max);
        }
        free
    }

    /// Noised sequences, their velocities by the diff-drive model (within the
    /// acceleration limits, from the measured velocity) and their poses.
    fn rollout(&mut self, pose: [f64; 3], vel: [f64; 2]) {
        let c = &self.cfg;
        let (b, t, dt) = (c.batch_size, c.time_steps, c.model_dt);
        let (dv, dw) = (c.ax_max * dt, c.az_max * dt);
        for k in 0..b {
            let row = k * t;
            let (mut v, mut w) = (vel[0], vel[1]);
            let (mut x, mut y, mut yaw) = (pose[0], pose[1], pose[2]);
            for i in 0..t {
                let j = row + i;
                self.cvx[j] = (self.vx[i] + self.noise_vx[j]).clamp(c.vx_min, c.vx_max);
                self.cwz[j] = (self.wz[i] + self.noise_wz[j]).clamp(-c.wz_max, c.wz_max);
                if i > 0 {
                    v = self.cvx[j - 1].clamp(v - dv, v + dv);
                    w = self.cwz[j - 1].clamp(w - dw, w + dw);
                }
                self.svx[j] = v;
                self.swz[j] = w;
                // The heading of the step before moves it (Nav2's integration).
                x += v * yaw.cos() * dt;
                y += v * yaw.sin() * dt;
                yaw += w * dt;
                self.x[j] = x;
                self.y[j] = y;
                self.yaw[j] = yaw;
            }
        }
        self.rollouts += b as u64;
    }

    /// Every critic's cost added to `costs`; false when all trajectories collide.
    fn score(&mut self, map: &Costmap, path: &[Point], pose: [f64; 3], goal: Point) -> bool {
        let c = self.cfg.clone();
        let (b, t) = (c.batch_size, c.time_steps);
        let dt = c.model_dt;
        let to_goal = (goal[0] - pose[0]).hypot(goal[1] - pose[1]);
        let last = *path.last().expect("non-empty");
        let to_path_end = (last[0] - pose[0]).hypot(last[1] - pose[1]);
        // Constraint: speeds beyond the limits, integrated over the horizon.
        for k in 0..b {
            let over: f64 = self.svx[k * t..(k + 1) * t]
                .iter()
                .map(|&v| ((v - c.vx_max).max(0.0) + (c.vx_min - v).max(0.0)) * dt)
                .sum();
            self.costs[k] += c.constraint_weight * over;
        }
        // Cost: the costmap at the centre, every `cost_point_step`-th point.
        let near_goal = to_goal < c.near_goal_distance;
        let mut any_free = false;
        let evaluated = t.div_ceil(c.cost_point_step.max(1));
        for k in 0..b {
            let mut repulsive = 0.0;
            let mut collides = false;
            for i in (0..t).step_by(c.cost_point_step.max(1)) {
                let j = k * t + i;
                let Some((cx, cy)) = map.cell_of([self.x[j], self.y[j]]) else {
                    collides = true;
                    break;
                };
                let cost = map.cost(cx, cy);
                if cost == 0 {
                    continue;
                }
                if cost == LETHAL || cost == INSCRIBED {
                    collides = true;
                    break;
                }
                if !near_goal {
                    repulsive += f64::from(cost);
                }
            }
            let cost = if collides {
                c.collision_cost
            } else {
                any_free = true;
                repulsive
            };
            self.costs[k] += c.cost_weight / 254.0 * cost / evaluated as f64;
        }
        // Goal: the mean distance to the goal, once near it.
        if to_path_end < c.goal_threshold {
            for k in 0..b {
                let mean: f64 = (0..t)
                    .map(|i| {
                        let j = k * t + i;
                        (self.x[j] - last[0]).hypot(self.y[j] - last[1])
                    })
                    .sum::<f64>()
                    / t as f64;
                self.costs[k] += c.goal_weight * mean;
            }
        }
        // The path point nearest the end of the trajectory that gets furthest.
        let furthest = (0..b)
            .map(|k| {
                let j = k * t + t - 1;
                nearest(path, [self.x[j], self.y[j]])
            })
            .max()
            .unwrap_or(0);
        let valid: Vec<bool> = path
            .iter()
            .map(|&p| {
                map.cell_of(p)
                    .is_some_and(|(x, y)| map.cost(x, y) < INSCRIBED)
            })
            .collect();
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
                let mut along = vec![0.0; segments];
                for i in 1..segments {
                    along[i] = along[i - 1]
                        + (path[i][0] - path[i - 1][0]).hypot(path[i][1] - path[i - 1][1]);
                }
                let step = c.path_align_point_step.max(1);
                for k in 0..b {
                    let row = k * t;
                    let (mut px, mut py) = (self.x[row], self.y[row]);
                    let (mut travelled, mut at, mut sum, mut n) = (0.0, 0usize, 0.0, 0usize);
                    for i in (step..t).step_by(step) {
                        let (qx, qy) = (self.x[row + i], self.y[row + i]);
                        travelled += (qx - px).hypot(qy - py);
                        (px, py) = (qx, qy);
                        while at + 1 < segments
                            && (along[at + 1] - travelled).abs() <= (along[at] - travelled).abs()
                        {
                            at += 1;
                        }
                        if valid[at] {
                            sum += (path[at][0] - qx).hypot(path[at][1] - qy);
                            n += 1;
                        }
                    }
                    if n > 0 {
                        self.costs[k] += c.path_align_weight * sum / n as f64;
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
            let target = path[at];
            for k in 0..b {
                let j = k * t + t - 1;
                self.costs[k] +=
                    c.path_follow_weight * (self.x[j] - target[0]).hypot(self.y[j] - target[1]);
            }
        }
        // PathAngle: headings away from the path point ahead, when the robot is.
        if to_path_end >= c.path_angle_threshold {
            let target = path[(furthest + c.path_angle_offset).min(path.len() - 1)];
            let bearing = (target[1] - pose[1]).atan2(target[0] - pose[0]);
            if wrap_angle(bearing - pose[2]).abs() >= c.max_angle_to_furthest {
                for k in 0..b {
                    let mean: f64 = (0..t)
                        .map(|i| {
                            let j = k * t + i;
                            let to = (target[1] - self.y[j]).atan2(target[0] - self.x[j]);
                            wrap_angle(to - self.yaw[j]).abs()
                        })
                        .sum::<f64>()
                        / t as f64;
                    self.costs[k] += c.path_angle_weight * mean;
                }
            }
        }
        // PreferForward: backing up, integrated over the horizon.
        if to_path_end >= c.prefer_forward_threshold {
            for k in 0..b {
                let back: f64 = self.svx[k * t..(k + 1) * t]
                    .iter()
                    .map(|&v| (-v).max(0.0) * dt)
                    .sum();
                self.costs[k] += c.prefer_forward_weight * back;
            }
        }
        any_free
    }

    /// The 9-point quadratic Savitzky-Golay filter over the sequence, the
    /// last four commands before it and its last value repeated after.
    fn smooth(&mut self) {
        const TAPS: [f64; 9] = [-21.0, 14.0, 39.0, 54.0, 59.0, 54.0, 39.0, 14.0, -21.0];
        let t = self.cfg.time_steps;
        if t < 21 {
            return;
        }
        for axis in 0..2 {
            let seq = if axis == 0 { &self.vx } else { &self.wz };
            let value = |i: isize| -> f64 {
                if i < 0 {
                    self.history[(4 + i) as usize][axis]
                } else {
                    seq[(i as usize).min(t - 1)]
                }
            };
            // Nav2 smooths the first t - 1 entries and leaves the last.
            let smoothed: Vec<f64> = (0..t - 1)
                .map(|i| {
                    let i = i as isize;
                    TAPS.iter()
                        .enumerate()
                        .map(|(k, tap)| {
                            let at = (i + k as isize - 4).min(t as isize - 2);
                            tap * value(at)
                        })
                        .sum::<f64>()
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
        assert!(m.vx.iter().all(|v| (v - 0.4).abs() < 1e-12), "{:?}", m.vx);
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
