//! External planners' runs: the slot of an experiment a simulation episode
//! fills, and its record stored there.

use super::experiments::EXTERNAL;
use super::queue::record_columns;
use super::tx::{retry_conflicts, WriteKind};
use super::{Result, Store};
use pathlab_core::run::RunRecord;

/// Where an external planner's run stands.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SlotState {
    /// Waiting for its episode.
    Waiting,
    /// Stored already, or cancelled with its experiment.
    Taken,
    /// The experiment keeps no such run for an external planner.
    Missing,
}

impl Store {
    /// Where run `run_index` of external planner `planner` in world `world`
    /// of experiment `id` stands.
    pub async fn episode_slot(
        &self,
        id: &str,
        world: &str,
        planner: &str,
        run_index: u32,
    ) -> Result<SlotState> {
        let state: Option<String> = sqlx::query_scalar(
            "SELECT state FROM runs
             WHERE experiment_id = $1 AND world = $2 AND planner = $3 AND run_index = $4",
        )
        .bind(id)
        .bind(world)
        .bind(planner)
        .bind(i64::from(run_index))
        .fetch_optional(&self.pool)
        .await?;
        Ok(match state.as_deref() {
            None => SlotState::Missing,
            Some(EXTERNAL) => SlotState::Waiting,
            Some(_) => SlotState::Taken,
        })
    }

    /// Stores an episode's record in experiment `id`'s run of the record's
    /// world, planner and run index, if that run still waits for it (not
    /// stored by another episode meanwhile, not cancelled); whether it did.
    pub async fn store_episode(&self, id: &str, record: &RunRecord) -> Result<bool> {
        self.room_for_new_data()?;
        let (json, trajectory) = record_columns(record);
        retry_conflicts(|| {
            self.write(WriteKind::Adds, async |conn| {
                let updated = sqlx::query(&format!(
                    "UPDATE runs SET state = 'done', outcome = $1, record_json = $2,
                     trajectory_json = $3, finished_at = {now}, started = 1
                 WHERE experiment_id = $4 AND world = $5 AND planner = $6 AND run_index = $7
                     AND state = '{EXTERNAL}'",
                    now = self.now()
                ))
                .bind(record.outcome.name())
                .bind(&json)
                .bind(&trajectory)
                .bind(id)
                .bind(&record.world)
                .bind(&record.planner)
                .bind(i64::from(record.run_index))
                .execute(&mut *conn)
                .await?;
                if updated.rows_affected() == 0 {
                    return Ok(false);
                }
                sqlx::query(&format!(
                    "UPDATE experiments SET started_at = COALESCE(started_at, {}) WHERE id = $1",
                    self.now()
                ))
                .bind(id)
                .execute(&mut *conn)
                .await?;
                self.count_finished(conn, id, true).await?;
                Ok(true)
            })
        })
        .await
    }
}
