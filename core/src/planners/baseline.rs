//! The grid baselines `astar`, `fringe` and `dstar-lite`: an optimal grid path on
//! the known inflated map, shortened by line of sight; the next turning point is its
//! first corner. The plan is kept and the planner replans when a map change blocks
//! any of its remaining segments. `dstar-lite` repairs its previous search
//! incrementally; the others search afresh.

use super::{
    grid_path, next_turning_point, shorten, Decision, IncrementalSearch, PlanContext, Planner,
    PlannerConfig,
};
use crate::geometry::Point;
use crate::search::Algorithm;
use crate::sim::map::KnownMap;

pub(super) struct GridPlanner {
    algo: Algorithm,
    slack: f64,
    plan: Vec<Point>,
    incremental: IncrementalSearch,
}

impl GridPlanner {
    pub(super) fn new(algo: Algorithm, cfg: &PlannerConfig) -> Self {
        GridPlanner {
            algo,
            slack: cfg.fringe_slack,
            plan: vec![],
            incremental: IncrementalSearch::default(),
        }
    }
}

impl Planner for GridPlanner {
    fn decide(&mut self, ctx: &mut PlanContext) -> Decision {
        ctx.stats.decisions += 1;
        let here = ctx.robot.position();
        let path = match self.algo {
            Algorithm::DStarLite => self.incremental.path(ctx),
            other => grid_path(ctx, other, self.slack),
        };
        let Some(mut path) = path else {
            self.plan.clear();
            return Decision::NoPath;
        };
        let next = next_turning_point(ctx.map, here, &path, 2.0 * ctx.sim.waypoint_tolerance);
        path.insert(0, here);
        self.plan = shorten(ctx.map, &path);
        match next {
            Some(p) => {
                // Keep the plan consistent with where the robot is actually going.
                if self.plan.get(1) != Some(&p) {
                    self.plan = vec![here, p];
                    self.plan.extend(
                        shorten(ctx.map, &path)
                            .into_iter()
                            .skip_while(|q| *q != p)
                            .skip(1),
                    );
                }
                Decision::Waypoint(p)
            }
            None => Decision::NoPath,
        }
    }

    fn plan_invalidated(&mut self, map: &KnownMap, robot: Point) -> bool {
        if self.plan.len() < 2 {
            return false;
        }
        // The robot is on its way to plan[1]; check from where it is now.
        let mut rest = vec![robot];
        rest.extend_from_slice(&self.plan[1..]);
        rest.windows(2).any(|w| !map.segment_clear(w[0], w[1]))
    }
}
