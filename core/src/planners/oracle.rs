//! The oracle: the exact shortest path on the true world for a disc robot keeping
//! `oracle_clearance` (visibility graph, [`crate::visibility`]). It is the lower
//! bound that every planner's length is measured against; as a planner it simply
//! drives its vertices in turn.

use super::{CreateError, Decision, PlanContext, Planner, PlannerConfig};
use crate::geometry::{dist, Point};
use crate::visibility::shortest_path;
use crate::world::World;

pub(super) struct Oracle {
    path: Vec<Point>,
    next: usize,
}

pub(super) fn new(world: &World, cfg: &PlannerConfig) -> Result<Box<dyn Planner>, CreateError> {
    let path = shortest_path(world, cfg.oracle_clearance, world.start, world.goal)
        .ok_or_else(|| CreateError::NoOraclePath {
            world: world.name.clone(),
            clearance: cfg.oracle_clearance,
        })?
        .waypoints;
    Ok(Box::new(Oracle { path, next: 1 }))
    // `next` indexes the vertex being driven to; it advances only on arrival.
}

impl Planner for Oracle {
    fn decide(&mut self, ctx: &mut PlanContext) -> Decision {
        ctx.stats.decisions += 1;
        let here = ctx.robot.position();
        while self.next < self.path.len()
            && dist(self.path[self.next], here) <= ctx.sim.waypoint_tolerance
        {
            self.next += 1;
        }
        // The first vertex not yet reached: asked again after a stop, the oracle
        // resumes toward the same corner rather than cutting it.
        Decision::Waypoint(self.path.get(self.next).copied().unwrap_or(ctx.goal))
    }
}
