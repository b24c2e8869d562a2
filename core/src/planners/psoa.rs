//! PSOA (paper, Algorithm 1): attractive-repulsive PSO switched on swarm diversity;
//! when a known obstacle is within `obstacle_near` of the robot, A* continues the
//! path (the farthest visible point along the A* path).

use super::pso::{turning_point, Fitness, Update};
use super::psofs::swarm;
use super::{grid_path, next_turning_point, Decision, PlanContext, Planner, PlannerConfig};
use crate::search::Algorithm;
use crate::world::World;

pub(super) struct Psoa {
    cfg: PlannerConfig,
}

pub(super) fn new(_: &World, cfg: &PlannerConfig) -> Result<Box<dyn Planner>, super::CreateError> {
    Ok(Box::new(Psoa { cfg: cfg.clone() }))
}

impl Planner for Psoa {
    fn decide(&mut self, ctx: &mut PlanContext) -> Decision {
        ctx.stats.decisions += 1;
        let here = ctx.robot.position();
        let near = ctx
            .map
            .nearest_occupied(here, self.cfg.obstacle_near)
            .is_some();
        let mut proposal = None;
        if !near {
            let radius = self.cfg.search_radius.unwrap_or(ctx.sim.range_max);
            let update = Update::Diversity {
                low: self.cfg.diversity_low,
                high: self.cfg.diversity_high,
            };
            proposal = turning_point(
                ctx,
                &swarm(&self.cfg),
                radius,
                update,
                Fitness::DistanceToGoal,
            );
            if let Some(p) = proposal {
                return Decision::Waypoint(p);
            }
        }
        ctx.stats.fallbacks += 1;
        let min_step = 2.0 * ctx.sim.waypoint_tolerance;
        match grid_path(ctx, Algorithm::AStar, 0.0)
            .and_then(|path| next_turning_point(ctx.map, here, &path, min_step))
        {
            Some(p) => Decision::Waypoint(p),
            None => proposal.map_or(Decision::NoPath, Decision::Waypoint),
        }
    }
}
