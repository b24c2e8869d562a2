//! Plots as SVG: a world's map, and an experiment's paths, Pareto projections and
//! box plots, drawn from its stored runs.

use super::{blocking, ApiError, PlotRequest, Service};
use crate::plots::PlotError;
use crate::store::{RunFilter, StoreError};
use pathlab_core::experiment::MetricSet;
use pathlab_core::run::RunRecord;

impl Service {
    /// A world's map as SVG.
    pub async fn map_svg(&self, id: &str) -> Result<String, ApiError> {
        let world = self.world(id).await?.world;
        render(move || crate::plots::map_svg(&world)).await
    }

    /// One of an experiment's plots as SVG, from its stored runs.
    pub async fn plot_svg(
        &self,
        id: &str,
        plot: PlotRequest,
        set: MetricSet,
    ) -> Result<String, ApiError> {
        let view = self.experiment(id).await?;
        let world_id = match &plot {
            PlotRequest::Paths { world, .. }
            | PlotRequest::Pareto { world, .. }
            | PlotRequest::Metrics { world, .. } => world.clone(),
        };
        if !view.spec.worlds.contains(&world_id) {
            return Err(ApiError::not_found(format!(
                "world {world_id:?} is not in experiment {id} (its worlds: {})",
                view.spec.worlds.join(", ")
            )));
        }
        let planner = match &plot {
            PlotRequest::Paths { planner, .. } => planner.clone(),
            PlotRequest::Pareto { planner, .. } => Some(planner.clone()),
            PlotRequest::Metrics { .. } => None,
        };
        if let Some(p) = &planner {
            let planners = view.spec.all_planners();
            if !planners.contains(p) {
                return Err(ApiError::not_found(format!(
                    "planner {p:?} is not in experiment {id} (its planners: {})",
                    planners.join(", ")
                )));
            }
        }
        let trajectory = matches!(
            plot,
            PlotRequest::Paths {
                trajectory: true,
                ..
            }
        );
        let filter = RunFilter {
            world: Some(world_id.clone()),
            planner: planner.clone(),
            trajectory,
            ..RunFilter::default()
        };
        let runs: Vec<RunRecord> = self
            .store
            .runs(id, &filter)
            .await?
            .into_iter()
            .map(|r| r.record)
            .collect();
        let world = self
            .store
            .experiment_worlds(id)
            .await?
            .unwrap_or_default()
            .into_iter()
            .find(|w| w.name == world_id)
            .ok_or_else(|| StoreError::Corrupt(format!("experiment {id} lost world {world_id}")))?;
        render(move || match plot {
            PlotRequest::Paths { trajectory, .. } => {
                crate::plots::paths_svg(&world, &runs, set, trajectory)
            }
            PlotRequest::Pareto { world, planner } => {
                crate::plots::pareto_svg(&runs, &world, &planner, set)
            }
            PlotRequest::Metrics { world, metric } => {
                let oracle = runs.iter().find_map(|r| r.oracle_length);
                crate::plots::metrics_svg(&runs, &world, metric, set, oracle)
            }
        })
        .await
    }
}

/// Renders off the async runtime; nothing to draw yet is a 404, a metric the
/// plots do not know a 400, a drawing failure internal.
async fn render(
    f: impl FnOnce() -> Result<String, PlotError> + Send + 'static,
) -> Result<String, ApiError> {
    match blocking("plotting", f).await? {
        Ok(svg) => Ok(svg),
        Err(e @ PlotError::NothingToPlot(_)) => Err(ApiError::not_found(e.to_string())),
        Err(e @ PlotError::Draw(_)) => Err(ApiError::internal(e.to_string())),
    }
}
