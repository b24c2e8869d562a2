//! `dwa`: BARN's baseline, move_base with NavFn and base_local_planner's DWA
//! (docs/movebase.md), steering the robot itself at the control rate
//! ([`crate::movebase`]). The footprint is the robot's rectangle
//! (`sim.footprint_length` x `sim.footprint_width`) when it has one, else a
//! 16-sided polygon around the disc of radius `sim.footprint`; every other
//! setting is docs/movebase.md's. The stack ends the run itself when it holds the goal
//! reached (0.25 m, any heading: pathlab's goals are points), judged by the
//! run's `goal_tolerance`: within BARN's 1 m the run ends before; with the
//! Burger's 0.1 m, `dwa` ends `missed`, as move_base configured so would.
//!
//! Counters: `decisions` counts control steps, `grid_searches` global plans,
//! `expansions` NavFn's cells, `fallbacks` control steps with no legal
//! trajectory, `replans` recovery behaviours.

use super::{
    Control, ControlContext, Controller, CreateError, Decision, PlanContext, Planner, PlannerConfig,
};
use crate::geometry::Point;
use crate::movebase::{Command, MoveBase, MoveBaseConfig};
use crate::sim::lidar::Scan;
use crate::sim::robot::Robot;
use crate::sim::SimConfig;
use crate::world::World;

/// The registry's factory.
pub fn new(_world: &World, _cfg: &PlannerConfig) -> Result<Box<dyn Planner>, CreateError> {
    Ok(Box::new(Stack::new(|ctx| {
        MoveBase::new(config_for(ctx.sim), ctx.robot.position(), ctx.goal)
    })))
}

/// A move_base stack as a planner (this one's and `mppi`'s): built at the
/// first control step (when the robot's body and the goal are known), then
/// handed every scan and asked a velocity each step.
pub(crate) struct Stack {
    stack: Option<MoveBase>,
    scan: Option<Scan>,
    counted: crate::movebase::StackStats,
    build: fn(&mut ControlContext) -> MoveBase,
}

impl Stack {
    pub(crate) fn new(build: fn(&mut ControlContext) -> MoveBase) -> Stack {
        Stack {
            stack: None,
            scan: None,
            counted: Default::default(),
            build,
        }
    }
}

/// The stack's settings for a robot: docs/movebase.md's, but for the
/// robot's own limits where they are lower (the Burger's 0.22 m/s, 2.84
/// rad/s, 2.5 m/s², 3.2 rad/s²; the Jackal's are all above BARN's
/// configuration, which it keeps as it is), so that the stack plans what
/// the robot can do and never commands more.
pub fn config_for(sim: &SimConfig) -> MoveBaseConfig {
    let mut cfg = MoveBaseConfig::default();
    let t = &mut cfg.trajectory;
    t.max_vel_x = t.max_vel_x.min(sim.max_speed);
    t.min_vel_x = t.min_vel_x.min(t.max_vel_x);
    t.escape_vel = t.escape_vel.max(-sim.max_speed);
    t.max_vel_theta = t.max_vel_theta.min(sim.max_turn_rate);
    t.min_in_place_vel_theta = t.min_in_place_vel_theta.min(t.max_vel_theta);
    t.acc_lim_x = t.acc_lim_x.min(sim.max_accel);
    t.acc_lim_theta = t.acc_lim_theta.min(sim.max_turn_accel);
    cfg.rotate_max_vel = cfg.rotate_max_vel.min(sim.max_turn_rate);
    cfg.rotate_min_vel = cfg.rotate_min_vel.min(cfg.rotate_max_vel);
    cfg.rotate_acc_lim = cfg.rotate_acc_lim.min(sim.max_turn_accel);
    // The costmaps' footprint: the navigation setting where there is one
    // (BARN's chassis), else the body.
    let (length, width) = if sim.costmap_footprint_length > 0.0 {
        (sim.costmap_footprint_length, sim.costmap_footprint_width)
    } else {
        (sim.footprint_length, sim.footprint_width)
    };
    if length > 0.0 && width > 0.0 {
        let (hl, hw) = (0.5 * length, 0.5 * width);
        cfg.footprint = vec![[-hl, -hw], [-hl, hw], [hl, hw], [hl, -hw]];
    } else {
        let r = sim.footprint;
        cfg.footprint = (0..16)
            .map(|k| {
                let a = f64::from(k) * std::f64::consts::TAU / 16.0;
                [r * a.cos(), r * a.sin()]
            })
            .collect::<Vec<Point>>();
    }
    cfg
}

impl Planner for Stack {
    fn decide(&mut self, _ctx: &mut PlanContext) -> Decision {
        // Never asked: the run loop steers through `controller`.
        Decision::NoPath
    }

    fn controller(&mut self) -> Option<&mut dyn Controller> {
        Some(self)
    }
}

impl Controller for Stack {
    fn observe(&mut self, scan: &Scan, _robot: &Robot, _t: f64) {
        match &mut self.stack {
            Some(stack) => stack.observe(scan),
            None => self.scan = Some(scan.clone()),
        }
    }

    fn control(&mut self, ctx: &mut ControlContext) -> Control {
        if self.stack.is_none() {
            let mut stack = (self.build)(ctx);
            if let Some(scan) = self.scan.take() {
                stack.observe(&scan);
            }
            self.stack = Some(stack);
        }
        let stack = self.stack.as_mut().expect("built above");
        let command = stack.step(&ctx.robot, ctx.t);
        let now = stack.stats;
        let s = &mut ctx.stats;
        s.grid_searches += now.plans - self.counted.plans;
        s.expansions += now.expansions - self.counted.expansions;
        s.fallbacks += now.failed_controls - self.counted.failed_controls;
        s.replans += now.recoveries - self.counted.recoveries;
        self.counted = now;
        match command {
            Command::Velocity(v, w) => {
                s.decisions += 1;
                Control::Velocity(v, w)
            }
            Command::Nothing => Control::Hold,
            Command::Aborted => Control::Abort,
            Command::Reached => Control::Arrived,
        }
    }

    fn recovering(&self) -> bool {
        self.stack
            .as_ref()
            .is_some_and(|s| s.state() == crate::movebase::State::Clearing)
    }
}
