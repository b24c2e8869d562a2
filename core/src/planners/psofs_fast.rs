//! `psofs-fast`: the hybrid PSO global planner (`psofs+`, unchanged) joined to
//! a local layer that drives at the robot's full limits, never faster than it
//! can stop, given how late it reacts, before what it has not seen or cannot
//! pass.
//!
//! It steers itself (a [`Controller`]): it keeps its own map from the scans it
//! is handed, asks `psofs+` for the next turning point on that map (again when
//! the map shows the way blocked, as the run loop does for waypoint planners),
//! and drives toward it with the shared waypoint controller
//! ([`crate::sim::robot::Robot::command_toward`]), its speed capped each step
//! by the least of:
//! - **what it has seen**: `sqrt(2 a (d - v τ))`, with `d` the free distance
//!   along its heading that its map shows seen and clear of the inflated zone
//!   (a cell never observed, an occupied one, or one within the footprint and
//!   safety margin of one ends it; toward a turning point it is heading for,
//!   the way to it counts if all of it is seen and clear), `a` the
//!   deceleration it can count on ([`crate::sim::SimConfig::braking`]: the
//!   acceleration limit, or the tyres' grip when the robot's dynamics are
//!   on), `τ` its reaction time: it can always stop before what it has not
//!   seen or cannot pass;
//! - **the turn ahead**: `planner.fast_corner_speed` (0.3 m/s) at the turning
//!   point, braked to at the acceleration limit, when the heading must change
//!   there by more than `turn_in_place` (it will stop and turn); the way on
//!   from the turning point is taken toward the goal, since the next one is
//!   not chosen yet.
//!
//! Never below `planner.fast_crawl_speed` (0.1 m/s), so that it does not
//! stall where the way ahead is nearly closed (the waypoint controller still
//! turns it in place first). The way to the turning point counts as free
//! distance when the heading is within `planner.fast_heading_tolerance`
//! (0.1 rad) of it.
//!
//! Never faster than its grip allows in a turn either: `v |w|` at most the
//! deceleration it counts on (the sideways acceleration the tyres must give;
//! it binds only with the dynamics on). Nor does it ask to speed up faster
//! than that grip: spun wheels would put its odometry, and so its pose,
//! ahead of the robot (with the dynamics on only).
//!
//! Where `psofs+` finds no way (its disc, covering the body, does not fit),
//! it plans with the rectangle it drives ([`super::oriented`]: the body and
//! the safety margin, turned as it goes) and drives that route leg by leg:
//! turned in place to face the next turning point (within
//! `fast_heading_tolerance`), then straight, no faster than it can stop in
//! what its rectangle has seen clear ahead, stopping at each turning point. A
//! scan that puts an obstacle in the way of a leg still ahead ends the route
//! and it plans again, disc first. A disc robot has no such fallback. Its map
//! inflates by the disc that covers the body it collides with: the profile's
//! footprint, or the body's circumradius when that is larger (a rectangle
//! given as the wheels' outline, or grown by `body_margin`).
//!
//! `τ` is the robot's own latency: `command_latency + scan_latency + 2 dt` (a
//! command's age when it acts, a scan's when it arrives, and the step that
//! reads it). Everything else comes from the robot's figures; the three
//! parameters' defaults were set once, before any BARN run, and are not tuned
//! per world.

use super::oriented::{self, Rect};
use super::{
    psofs, Control, ControlContext, Controller, CreateError, Decision, PlanContext, Planner,
    PlannerConfig,
};
use crate::geometry::{dist, Point};
use crate::sim::footprint::Body;
use crate::sim::lidar::Scan;
use crate::sim::map::KnownMap;
use crate::sim::robot::{wrap_angle, Robot};
use crate::world::{Bounds, World};

/// The registry's factory.
pub fn new(world: &World, cfg: &PlannerConfig) -> Result<Box<dyn Planner>, CreateError> {
    Ok(Box::new(Fast {
        global: psofs::new_plus(world, cfg)?,
        bounds: world.bounds,
        map: None,
        pending: Vec::new(),
        waypoint: None,
        route: Vec::new(),
        rect: None,
        tuning: Tuning::of(cfg),
    }))
}

/// The local layer's parameters (`planner.fast_*`).
#[derive(Clone, Copy, Debug)]
struct Tuning {
    corner_speed: f64,
    crawl_speed: f64,
    heading_tolerance: f64,
}

impl Tuning {
    fn of(cfg: &PlannerConfig) -> Tuning {
        Tuning {
            corner_speed: cfg.fast_corner_speed,
            crawl_speed: cfg.fast_crawl_speed,
            heading_tolerance: cfg.fast_heading_tolerance,
        }
    }
}

struct Fast {
    tuning: Tuning,
    global: Box<dyn Planner>,
    bounds: Bounds,
    map: Option<KnownMap>,
    pending: Vec<Scan>,
    waypoint: Option<Point>,
    /// The rectangle's route (see [`oriented`]) while it drives one: the
    /// turning points still ahead, the goal last. Empty while it drives
    /// `psofs+`'s turning points.
    route: Vec<Point>,
    /// The rectangle it plans with where the disc finds no way: the body and
    /// the safety margin (`None` for a disc robot: no such fallback).
    rect: Option<Rect>,
}

impl Planner for Fast {
    fn decide(&mut self, _ctx: &mut PlanContext) -> Decision {
        // Never asked: the run loop steers through `controller`.
        Decision::NoPath
    }

    fn controller(&mut self) -> Option<&mut dyn Controller> {
        Some(self)
    }
}

impl Fast {
    fn integrate(&mut self, scan: &Scan, here: Point) -> bool {
        let Some(map) = &mut self.map else {
            return false;
        };
        let changed = map.integrate(scan);
        if changed && !self.route.is_empty() {
            let legs = std::iter::once(here).zip(self.route.iter().copied());
            let clear = self.rect.is_some_and(|body| {
                legs.chain(self.route.windows(2).map(|w| (w[0], w[1])))
                    .all(|(a, b)| oriented::drive_clear(map, a, b, body))
            });
            if !clear {
                self.route.clear();
                return true;
            }
        }
        if changed {
            if let Some(wp) = self.waypoint {
                if !map.segment_clear(here, wp) || self.global.plan_invalidated(map, here) {
                    self.waypoint = None;
                    return true;
                }
            }
        }
        false
    }
}

impl Controller for Fast {
    fn observe(&mut self, scan: &Scan, robot: &Robot, _t: f64) {
        if self.map.is_none() {
            self.pending.push(scan.clone());
        } else {
            self.integrate(scan, robot.position());
        }
    }

    fn control(&mut self, ctx: &mut ControlContext) -> Control {
        let here = ctx.robot.position();
        if self.map.is_none() {
            // Its map's disc covers the body it collides with: the profile's
            // footprint, or the body's circumradius when that is larger (a
            // Jackal told its wheels' outline).
            let sim = ctx.sim;
            let body = sim.body();
            let planning = crate::sim::SimConfig {
                footprint: sim.footprint.max(body.circumradius()),
                ..sim.clone()
            };
            self.map = Some(KnownMap::new(&self.bounds, &planning));
            self.rect = match body {
                Body::Rect {
                    half_length,
                    half_width,
                } => Some(Rect {
                    half_length: half_length + sim.safety_margin,
                    half_width: half_width + sim.safety_margin,
                }),
                Body::Disc(_) => None,
            };
            for scan in std::mem::take(&mut self.pending) {
                if self.integrate(&scan, here) {
                    ctx.stats.replans += 1;
                }
            }
        }
        // On the rectangle's route: its next turning point, the reached ones
        // dropped; at its end, back to `psofs+`.
        while self
            .route
            .first()
            .is_some_and(|&p| dist(here, p) <= ctx.sim.waypoint_tolerance)
        {
            self.route.remove(0);
        }
        if let Some(&wp) = self.route.first() {
            return self.follow_route(ctx, wp);
        }
        // The next turning point: asked again when reached (a few at most in
        // one step, as the run loop would).
        for _ in 0..8 {
            if let Some(wp) = self.waypoint {
                if dist(here, wp) > ctx.sim.waypoint_tolerance {
                    break;
                }
                self.waypoint = None;
            }
            if ctx.stats.decisions >= ctx.sim.max_decisions {
                return Control::Abort;
            }
            let map = self.map.as_ref().expect("made above");
            let mut plan = PlanContext {
                robot: ctx.robot,
                goal: ctx.goal,
                map,
                sim: ctx.sim,
                rng: &mut *ctx.rng,
                stats: &mut *ctx.stats,
            };
            match self.global.decide(&mut plan) {
                Decision::Waypoint(p) => self.waypoint = Some(p),
                Decision::NoPath => {
                    // The disc finds no way: the rectangle, turned as it
                    // drives, may.
                    let Some(body) = self.rect else {
                        return Control::Abort;
                    };
                    let sim = ctx.sim;
                    let route = oriented::plan(
                        map,
                        here,
                        ctx.robot.theta,
                        ctx.goal,
                        body,
                        sim.max_speed / sim.max_turn_rate.max(1e-6),
                    );
                    ctx.stats.grid_searches += 1;
                    let Some(route) = route else {
                        return Control::Abort;
                    };
                    ctx.stats.expansions += route.expanded as u64;
                    self.route = route.points;
                    let wp = self.route[0];
                    return self.follow_route(ctx, wp);
                }
            }
        }
        let Some(wp) = self.waypoint else {
            return Control::Velocity(0.0, 0.0);
        };
        let (v, w) = ctx.robot.command_toward(wp, ctx.sim);
        let cap = self.speed_cap(ctx, wp);
        Control::Velocity(within_grip(ctx.sim, ctx.robot.v, v.min(cap), w), w)
    }
}

/// `v` no faster than the grip holds the turn at `w` ([`turning_cap`]), and
/// raised above the robot's `v_now` by no more than its grip gives in a
/// control period: with the dynamics on, a speed the tyres cannot follow
/// spins the wheels, and the wheel odometry the robot's pose is estimated
/// from runs ahead of where it is (the controller's own limit, 20 m/s² on
/// the Jackal, is four times the grip; in MuJoCo the planner then stopped
/// believing itself at the goal a metre short of it). Braking is left as
/// asked: the stopping distances already count on the grip, and a braking
/// ramp behind the robot's latency stopped it too late (41.6% collisions on
/// the calibration worlds against 2.4%). Without the dynamics, nothing
/// changes.
fn within_grip(sim: &crate::sim::SimConfig, v_now: f64, v: f64, w: f64) -> f64 {
    let v = v.min(turning_cap(sim, w));
    if sim.traction > 0.0 {
        v.min(v_now + sim.braking() * sim.dt)
    } else {
        v
    }
}

/// The fastest the robot may go turning at `w` with the grip it can count
/// on: `v |w|` is the sideways acceleration the tyres must give
/// ([`crate::sim::SimConfig::braking`]; never binding for the kinematic
/// Jackal, whose 2 m/s at 4 rad/s needs 8 m/s² of its 20).
fn turning_cap(sim: &crate::sim::SimConfig, w: f64) -> f64 {
    if w == 0.0 {
        f64::INFINITY
    } else {
        sim.braking() / w.abs()
    }
}

impl Fast {
    /// Toward the rectangle's next turning point `wp`: turned to face it
    /// first (its route was checked for straight legs only), then no faster
    /// than it can stop in the distance its rectangle has seen clear ahead,
    /// and stopped at `wp`, where the next leg turns.
    fn follow_route(&self, ctx: &ControlContext, wp: Point) -> Control {
        let sim = ctx.sim;
        let robot = ctx.robot;
        let (mut v, w) = robot.command_toward(wp, sim);
        let bearing = (wp[1] - robot.y).atan2(wp[0] - robot.x);
        if wrap_angle(bearing - robot.theta).abs() > self.tuning.heading_tolerance {
            v = 0.0;
        }
        let (Some(map), Some(body)) = (self.map.as_ref(), self.rect) else {
            return Control::Velocity(0.0, 0.0);
        };
        let here = robot.position();
        let to_wp = dist(here, wp);
        let step = sim.map_resolution.max(0.01);
        let heading = [robot.theta.cos(), robot.theta.sin()];
        let mut free = 0.0;
        while free < to_wp {
            let d = (free + step).min(to_wp);
            let p = [here[0] + heading[0] * d, here[1] + heading[1] * d];
            let seen = map.log_odds_at(p).is_some_and(|l| l != 0.0);
            if !seen || !oriented::pose_clear(map, p, robot.theta, body) {
                break;
            }
            free = d;
        }
        let tau = sim.command_latency + sim.scan_latency + 2.0 * sim.dt;
        let a = sim.braking().max(1e-6);
        let cap = (2.0 * a * (free - robot.v.abs() * tau).max(0.0))
            .sqrt()
            .min(sim.max_speed)
            .max(self.tuning.crawl_speed.min(sim.max_speed));
        Control::Velocity(within_grip(sim, robot.v, v.min(cap), w), w)
    }

    /// The fastest the robot may go now (see the module's comment).
    fn speed_cap(&self, ctx: &ControlContext, wp: Point) -> f64 {
        let sim = ctx.sim;
        let map = self.map.as_ref().expect("made before control");
        let robot = ctx.robot;
        let tau = sim.command_latency + sim.scan_latency + 2.0 * sim.dt;
        // What the robot can brake at: with the dynamics on, the tyres' grip.
        let a = sim.braking().max(1e-6);
        let v_now = robot.v.abs();
        let reach = sim.range_max.max(1.0);
        // What it has seen: known-free distance along the heading.
        let heading = [robot.theta.cos(), robot.theta.sin()];
        let here = robot.position();
        let step = sim.map_resolution.max(0.01);
        let seen = |p: Point| map.log_odds_at(p).is_some_and(|l| l != 0.0);
        let mut free = 0.0;
        while free < reach {
            let p = [
                here[0] + heading[0] * (free + step),
                here[1] + heading[1] * (free + step),
            ];
            if !seen(p) || !map.segment_clear(here, p) {
                break;
            }
            free += step;
        }
        // Toward a turning point the robot will turn at, the way to it counts,
        // if all of it has been seen.
        let to_wp = dist(here, wp);
        let bearing = (wp[1] - robot.y).atan2(wp[0] - robot.x);
        if to_wp > free
            && wrap_angle(bearing - robot.theta).abs() < self.tuning.heading_tolerance
            && map.segment_clear(here, wp)
        {
            let n = (to_wp / step).ceil() as usize;
            let all_seen = (1..=n).all(|k| {
                let f = (k as f64 / n as f64).min(1.0);
                seen([
                    here[0] + (wp[0] - here[0]) * f,
                    here[1] + (wp[1] - here[1]) * f,
                ])
            });
            if all_seen {
                free = to_wp;
            }
        }
        let stoppable = (2.0 * a * (free - v_now * tau).max(0.0)).sqrt();
        // The turn ahead, when the next turn is one in place.
        let mut by_turn = f64::INFINITY;
        let after = dist(wp, ctx.goal) > sim.waypoint_tolerance;
        if after {
            let into = (wp[1] - robot.y).atan2(wp[0] - robot.x);
            let onward = (ctx.goal[1] - wp[1]).atan2(ctx.goal[0] - wp[0]);
            if wrap_angle(onward - into).abs() > sim.turn_in_place {
                let corner = self.tuning.corner_speed;
                by_turn = (corner * corner + 2.0 * a * (to_wp - v_now * tau).max(0.0)).sqrt();
            }
        }
        stoppable
            .min(by_turn)
            .min(sim.max_speed)
            .max(self.tuning.crawl_speed.min(sim.max_speed))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::planners::PlannerStats;
    use crate::profile::RobotProfile;
    use crate::sim::lidar::Lidar;

    /// Before it has seen anything it only crawls; once a scan shows the way
    /// ahead clear it may go faster, and never past the robot's limit.
    #[test]
    fn it_crawls_into_the_unseen_and_speeds_up_in_what_it_has_seen() {
        let world = crate::world::builtin("easy").unwrap();
        let params = RobotProfile::JackalKinematic.params();
        let sim = &params.sim;
        let mut fast = Fast {
            global: psofs::new_plus(&world, &params.planner).unwrap(),
            bounds: world.bounds,
            map: Some(KnownMap::new(&world.bounds, sim)),
            pending: Vec::new(),
            waypoint: None,
            route: Vec::new(),
            rect: None,
            tuning: Tuning::of(&params.planner),
        };
        let heading = (world.goal[1] - world.start[1]).atan2(world.goal[0] - world.start[0]);
        let robot = Robot::at(world.start, heading);
        let mut rng = crate::seed::run_rng(1, "easy", "psofs-fast", 0);
        let mut stats = PlannerStats::default();
        let wp = [world.start[0] + 1.5, world.start[1] + 1.5];
        let cap = |fast: &Fast, rng: &mut crate::seed::RunRng, stats: &mut PlannerStats| {
            let ctx = ControlContext {
                robot,
                goal: world.goal,
                t: 0.0,
                sim,
                stats,
                rng,
            };
            fast.speed_cap(&ctx, wp)
        };
        assert_eq!(
            cap(&fast, &mut rng, &mut stats),
            params.planner.fast_crawl_speed
        );
        // The crawl is the parameter's, not a constant.
        fast.tuning.crawl_speed = 0.25;
        assert_eq!(cap(&fast, &mut rng, &mut stats), 0.25);
        fast.tuning = Tuning::of(&params.planner);
        let scan = Lidar::new(&world, sim).scan(world.start, heading, &mut rng);
        fast.integrate(&scan, world.start);
        let seen = cap(&fast, &mut rng, &mut stats);
        assert!(seen > 1.0 && seen <= sim.max_speed, "{seen}");
    }

    /// Where the Jackal's planning disc finds no way but its rectangle does
    /// (a gap 0.56 m wide: the disc needs 0.64, the rectangle with its margin
    /// 0.43), a disc planner ends `no_path` and `psofs-fast` drives through,
    /// never touching a post; through a gap the rectangle cannot pass either,
    /// it too ends `no_path`.
    #[test]
    fn it_drives_the_rectangle_through_a_gap_the_disc_cannot_pass() {
        use crate::run::{execute, Outcome};
        let params = RobotProfile::JackalKinematic.params();
        let world = super::super::oriented::posts_with_gap(0.56);
        let disc = execute(&world, "astar", 1, 0, &params, None).unwrap();
        assert_eq!(disc.outcome, Outcome::NoPath);
        for run in 0..3 {
            let fast = execute(&world, "psofs-fast", 1, run, &params, None).unwrap();
            assert_eq!(fast.outcome, Outcome::Reached, "run {run}");
            assert!(fast.stats.planner.grid_searches > 0);
        }
        let narrow = super::super::oriented::posts_with_gap(0.38);
        let fast = execute(&narrow, "psofs-fast", 1, 0, &params, None).unwrap();
        assert_eq!(fast.outcome, Outcome::NoPath);
    }

    /// BARN's robot speeds up no faster than its tyres' grip (μ g a control
    /// period) and brakes as its stopping model says; the kinematic Jackal,
    /// whose controller's limit is the whole story, is left as asked.
    #[test]
    fn it_speeds_up_within_the_grip_and_brakes_as_asked() {
        let barn = RobotProfile::Jackal.params().sim;
        let step = 0.5 * crate::sim::dynamics::G * barn.dt;
        assert!((within_grip(&barn, 1.0, 2.0, 0.0) - (1.0 + step)).abs() < 1e-12);
        assert_eq!(within_grip(&barn, 1.0, 1.1, 0.0), 1.1);
        assert_eq!(within_grip(&barn, 1.0, 0.0, 0.0), 0.0);
        let kinematic = RobotProfile::JackalKinematic.params().sim;
        assert_eq!(within_grip(&kinematic, 0.0, 2.0, 0.0), 2.0);
    }
}
