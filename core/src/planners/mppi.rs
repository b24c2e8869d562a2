//! `mppi`: Nav2's MPPI controller ([`crate::movebase::mppi`]) in the DWA's
//! place inside BARN's stack: the same costmaps, NavFn plan, patiences and
//! recoveries as `dwa`, so that the two differ only in the local planner.
//! Nav2's documented defaults throughout, but for the robot's own limits:
//! `vx_max` is `sim.max_speed`, `wz_max` `sim.max_turn_rate`, the motion
//! model's accelerations `sim.max_accel` and `sim.max_turn_accel` (for the
//! Jackal 2.0 m/s, 4.0 rad/s, 20 m/s², 25 rad/s²; `vx_min` stays Nav2's
//! -0.35 m/s, within it). The noise comes from the run's seeded stream.
//!
//! Counters as for `dwa`: `decisions` control steps, `grid_searches` global
//! plans, `expansions` NavFn's cells, `fallbacks` control steps where every
//! trajectory collided, `replans` recovery behaviours.

use super::dwa::{config_for, Stack};
use super::{CreateError, Planner, PlannerConfig};
use crate::movebase::mppi::{Mppi, MppiConfig};
use crate::movebase::{Local, MoveBase};
use crate::seed::RunRng;
use crate::sim::SimConfig;
use crate::world::World;
use rand::SeedableRng;

/// The registry's factory.
pub fn new(_world: &World, _cfg: &PlannerConfig) -> Result<Box<dyn Planner>, CreateError> {
    Ok(Box::new(Stack::new(|ctx| {
        let mppi = Mppi::new(mppi_config_for(ctx.sim), RunRng::from_rng(&mut *ctx.rng));
        let local = Local::Mppi(Box::new(mppi));
        MoveBase::with_local(config_for(ctx.sim), ctx.robot.position(), ctx.goal, local)
    })))
}

/// The controller's settings for a robot: Nav2's defaults at its limits.
pub fn mppi_config_for(sim: &SimConfig) -> MppiConfig {
    MppiConfig {
        vx_max: sim.max_speed,
        vx_min: (-0.35f64).max(-sim.max_speed),
        wz_max: sim.max_turn_rate,
        ax_max: sim.max_accel,
        az_max: sim.max_turn_accel,
        ..MppiConfig::default()
    }
}
