//! Synchronous planning: one run now (`plan`), and scoring a given path
//! (`evaluate`). Plans are bounded in number, not queued: a saturated server says
//! so at once.

use super::{blocking, ApiError, PlanRequest, Service, WorldRef};
use pathlab_core::geometry::Point;
use pathlab_core::metrics::Metrics;
use pathlab_core::run::RunRecord;

impl Service {
    /// A permit to plan now (`/v1/plan` and path queries). A bounded number of
    /// plans compute at once; more are refused, not queued, so that a caller
    /// learns at once that the server is saturated.
    pub(crate) fn plan_permit(&self) -> Result<tokio::sync::OwnedSemaphorePermit, ApiError> {
        self.plans.enter()
    }

    /// One run, now.
    pub async fn plan(&self, req: PlanRequest) -> Result<RunRecord, ApiError> {
        self.accepting()?;
        let mut world = self.resolve(req.world).await?;
        if let Some(s) = req.start {
            world.start = s;
        }
        if let Some(g) = req.goal {
            world.goal = g;
        }
        super::worlds::check_world(&world)?;
        req.params
            .validate()
            .map_err(|e| ApiError::invalid(format!("params: {e}")))?;
        if !pathlab_core::planners::names().any(|n| n == req.planner) {
            return Err(ApiError::invalid(format!(
                "planner {:?} is not a planner; expected one of {}",
                req.planner,
                pathlab_core::planners::names()
                    .collect::<Vec<_>>()
                    .join(", ")
            )));
        }
        let permit = self.plan_permit()?;
        let run = blocking("the run", move || {
            let _permit = permit;
            let oracle = pathlab_core::run::oracle_length(&world, &req.params.planner);
            pathlab_core::run::execute(
                &world,
                &req.planner,
                req.seed,
                req.run_index,
                &req.params,
                oracle,
            )
        })
        .await?;
        run.map_err(|e| ApiError::invalid(e.to_string()))
    }

    /// Both metric sets of a path.
    pub async fn evaluate(&self, world: WorldRef, path: Vec<Point>) -> Result<Metrics, ApiError> {
        let world = self.resolve(world).await?;
        if let Some(i) = path
            .iter()
            .position(|p| !p[0].is_finite() || !p[1].is_finite())
        {
            return Err(ApiError::invalid(format!("path[{i}] must be finite")));
        }
        let m = blocking("the evaluation", move || {
            pathlab_core::metrics::evaluate(&world, &path)
        })
        .await?
        .map_err(|e| ApiError::invalid(format!("path: {e}")))?;
        // Finite coordinates far apart can still overflow a length or a distance.
        let e = m.exact;
        let p = m.paper;
        let values = [
            p.length,
            p.smoothness,
            p.safety.unwrap_or(0.0),
            e.length,
            e.smoothness,
            e.max_turn,
            e.clearance,
            e.margin,
        ];
        if values.iter().any(|v| !v.is_finite()) {
            return Err(ApiError::invalid(
                "path: its metrics overflow (coordinates too far apart); give a path in metres \
                 within the world",
            ));
        }
        Ok(m)
    }
}
