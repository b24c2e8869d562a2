//! PSOFS, the paper's proposed planner (Algorithm 3): the PSO step proposes the
//! turning point; if it lies closer than `obstacle_near` to a known obstacle (or
//! PSO finds no feasible point that makes progress), Fringe Search from the robot
//! to the goal picks a safer one instead: the farthest visible point along its path.

use super::pso::{turning_point, Fitness, Swarm, Update};
use super::{grid_path, next_turning_point, Decision, PlanContext, Planner, PlannerConfig};
use crate::search::Algorithm;
use crate::world::World;

pub(super) struct Psofs {
    cfg: PlannerConfig,
    /// How PSO scores a point: the paper's distance to goal, or `psofs+`'s
    /// two-segment path length.
    fitness: Fitness,
}

pub(super) fn new(_: &World, cfg: &PlannerConfig) -> Result<Box<dyn Planner>, super::CreateError> {
    Ok(Box::new(Psofs {
        cfg: cfg.clone(),
        fitness: Fitness::DistanceToGoal,
    }))
}

/// `psofs+`: PSOFS whose PSO step scores a point by the length of the path through
/// it (robot → point → goal, penalised when the second leg is known to be blocked)
/// instead of its distance to the goal alone; everything else, the 1 m rule and the
/// Fringe Search fallback included, is PSOFS. The paper's score is greedy: the disc
/// point nearest the goal wins even when reaching it costs a detour, which is where
/// PSOFS's extra length comes from (see docs/experiment.md's results).
pub(super) fn new_plus(
    _: &World,
    cfg: &PlannerConfig,
) -> Result<Box<dyn Planner>, super::CreateError> {
    Ok(Box::new(Psofs {
        cfg: cfg.clone(),
        fitness: Fitness::ViaPoint,
    }))
}

pub(super) fn swarm(cfg: &PlannerConfig) -> Swarm {
    Swarm {
        population: cfg.population,
        iterations: cfg.iterations,
        w: cfg.inertia,
        c1: cfg.cognitive,
        c2: cfg.social,
    }
}

impl Planner for Psofs {
    fn decide(&mut self, ctx: &mut PlanContext) -> Decision {
        ctx.stats.decisions += 1;
        let radius = self.cfg.search_radius.unwrap_or(ctx.sim.range_max);
        let proposal = turning_point(
            ctx,
            &swarm(&self.cfg),
            radius,
            Update::Standard,
            self.fitness,
        );
        if let Some(p) = proposal {
            if p == ctx.goal
                || ctx
                    .map
                    .nearest_occupied(p, self.cfg.obstacle_near)
                    .is_none()
            {
                return Decision::Waypoint(p);
            }
        }
        ctx.stats.fallbacks += 1;
        let here = ctx.robot.position();
        let min_step = 2.0 * ctx.sim.waypoint_tolerance;
        match grid_path(ctx, Algorithm::Fringe, self.cfg.fringe_slack)
            .and_then(|path| next_turning_point(ctx.map, here, &path, min_step))
        {
            Some(p) => Decision::Waypoint(p),
            None => proposal.map_or(Decision::NoPath, Decision::Waypoint),
        }
    }
}
