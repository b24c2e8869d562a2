//! The job queue over the `runs` table (the module comment of [`super`] gives
//! the rules): claim, renew, finish, retry, release, and the start-up release of
//! a dead process's runs.

use super::tx::{retry_conflicts, WriteKind};
use super::{Backend, Result, Store, PROGRESS_CHANNEL};
use pathlab_core::run::RunRecord;
use sqlx::any::AnyRow;
use sqlx::{AnyConnection, Row};
use std::time::Duration;

/// A run a worker has claimed.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Claim {
    /// The run's row id.
    pub id: i64,
    /// Which claim of the run this is (1 for the first): the fencing token.
    pub attempt: i64,
    /// Its experiment.
    pub experiment_id: String,
    /// World id (= name).
    pub world: String,
    /// Planner name.
    pub planner: String,
    /// Run index.
    pub run_index: u32,
}

/// How a worker process claims: its lease length, batch size and attempt limit.
#[derive(Clone, Debug)]
pub struct LeasePolicy {
    /// How long a claim holds a run without a renewal.
    pub ttl: Duration,
    /// Runs taken per claim.
    pub batch: u32,
    /// Started attempts of one run before it ends `failed` (a panic, or a
    /// lost lease or a dead process after the run started, each spends one; a
    /// claim that lapses before its run starts spends nothing).
    pub max_attempts: u32,
}

impl Default for LeasePolicy {
    fn default() -> Self {
        LeasePolicy {
            ttl: Duration::from_secs(30),
            batch: 2,
            max_attempts: 3,
        }
    }
}

/// What [`Store::release_running`] did with a dead process's runs.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Released {
    /// Pending again.
    pub requeued: u64,
    /// Started on their last attempt: ended `failed`.
    pub failed: u64,
}

/// What returning a failed attempt to the queue did.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Retry {
    /// Pending again, for another attempt.
    Requeued,
    /// That was its last attempt: the run ended `failed`.
    Failed,
    /// The claim no longer held the run (reclaimed or cancelled).
    Lost,
}

impl Store {
    /// Number of runs waiting or running, over all experiments.
    pub async fn queued_runs(&self) -> Result<u64> {
        let n: i64 =
            sqlx::query_scalar("SELECT COUNT(*) FROM runs WHERE state IN ('pending', 'running')")
                .fetch_one(&self.pool)
                .await?;
        Ok(n as u64)
    }

    /// Returns the runs a previous process left claimed to the queue; SQLite
    /// only, whose file only this process can have open (on PostgreSQL other
    /// processes may hold them: their leases decide). A run that never started
    /// gets its attempt back; one that started keeps it spent (it may be what
    /// killed the process), and one that started on its last attempt ends
    /// `failed`, so a run that crashes every process that tries it still ends.
    pub async fn release_running(&self, max_attempts: u32) -> Result<Released> {
        if self.backend == Backend::Postgres {
            return Ok(Released::default());
        }
        retry_conflicts(|| {
            self.write(WriteKind::InPlace, async |conn| {
                let last = sqlx::query(
                    "SELECT id, experiment_id, spent, error FROM runs
                 WHERE state = 'running' AND started = 1 AND spent >= $1",
                )
                .bind(i64::from(max_attempts))
                .fetch_all(&mut *conn)
                .await?;
                for r in &last {
                    let spent: i64 = r.get("spent");
                    let earlier: Option<String> = r.get("error");
                    let error = format!(
                        "gave up after {spent} attempts: the process running it stopped \
                     before it finished (killed, crashed, or cut off at shutdown){}",
                        earlier
                            .map(|e| format!(" (an earlier attempt: {e})"))
                            .unwrap_or_default()
                    );
                    self.end_failed(
                        conn,
                        r.get("id"),
                        &r.get::<String, _>("experiment_id"),
                        &error,
                    )
                    .await?;
                }
                let requeued = sqlx::query(
                    "UPDATE runs SET state = 'pending', started = 0,
                     attempts = CASE WHEN started = 1 THEN attempts
                                     ELSE MAX(attempts - 1, 0) END,
                     lease_owner = NULL, lease_expires = NULL
                 WHERE state = 'running'",
                )
                .execute(&mut *conn)
                .await?
                .rows_affected();
                Ok(Released {
                    requeued,
                    failed: last.len() as u64,
                })
            })
        })
        .await
    }

    /// Marks a claimed run as started, just before it executes: from here on
    /// its attempt is spent even if the process dies. False if the claim no
    /// longer holds the run (cancelled, or claimed again).
    pub async fn start(&self, claim: &Claim) -> Result<bool> {
        retry_conflicts(|| {
            self.write(WriteKind::InPlace, async |conn| {
                Ok(sqlx::query(
                    "UPDATE runs SET started = 1, spent = spent + 1
                 WHERE id = $1 AND state = 'running' AND attempts = $2 AND started = 0",
                )
                .bind(claim.id)
                .bind(claim.attempt)
                .execute(&mut *conn)
                .await?
                .rows_affected()
                    == 1)
            })
        })
        .await
    }

    /// Claims up to `policy.batch` runs for `owner`, by the scheduling rule in the
    /// module comment. Runs whose lease expired after their last attempt end
    /// `failed` here instead.
    pub async fn claim(&self, owner: &str, policy: &LeasePolicy) -> Result<Vec<Claim>> {
        let batch = i64::from(policy.batch.max(1));
        let ttl_ms = policy.ttl.as_millis().min(i64::MAX as u128) as i64;
        retry_conflicts(|| {
            self.write(WriteKind::Adds, async |conn| {
                // Lost leases first: their runs have waited longest.
                let mut runs = self.take_expired(conn, batch, policy.max_attempts).await?;
                if runs.is_empty() {
                    runs = self.next_pending(conn, batch).await?;
                }
                self.lease(conn, owner, ttl_ms, &runs).await
            })
        })
        .await
    }

    /// Up to `batch` runs whose lease expired, as (run, experiment); those that
    /// have spent their last attempt end `failed` instead.
    async fn take_expired(
        &self,
        conn: &mut AnyConnection,
        batch: i64,
        max_attempts: u32,
    ) -> Result<Vec<(i64, String)>> {
        let expired = sqlx::query(&format!(
            "SELECT id, experiment_id, spent, error FROM runs
             WHERE state = 'running' AND lease_expires < {now_ms}
             ORDER BY lease_expires LIMIT $1 {skip}",
            now_ms = self.now_ms(),
            skip = self.skip_locked()
        ))
        .bind(batch)
        .fetch_all(&mut *conn)
        .await?;
        let mut runs = Vec::new();
        for r in &expired {
            let id: i64 = r.get("id");
            let experiment: String = r.get("experiment_id");
            // A lapsed claim whose run never started spent nothing.
            let spent: i64 = r.get("spent");
            if spent >= i64::from(max_attempts) {
                let last: Option<String> = r.get("error");
                let error = format!(
                    "gave up after {spent} attempts: the worker running it stopped \
                     renewing its lease{}",
                    last.map(|e| format!(" (an earlier attempt: {e})"))
                        .unwrap_or_default()
                );
                self.end_failed(conn, id, &experiment, &error).await?;
            } else {
                runs.push((id, experiment));
            }
        }
        Ok(runs)
    }

    /// Up to `batch` pending runs, in plan order, of the open experiment the
    /// scheduling rule picks (highest priority, then the one claimed least
    /// recently).
    async fn next_pending(
        &self,
        conn: &mut AnyConnection,
        batch: i64,
    ) -> Result<Vec<(i64, String)>> {
        let open: Vec<String> = sqlx::query_scalar(
            "SELECT id FROM experiments
             WHERE cancelled_at IS NULL AND finished_at IS NULL
               AND EXISTS (SELECT 1 FROM runs
                           WHERE runs.experiment_id = experiments.id
                             AND runs.state = 'pending')
             ORDER BY priority DESC, claim_seq, created_at, id LIMIT 16",
        )
        .fetch_all(&mut *conn)
        .await?;
        for experiment in open {
            let pending: Vec<i64> = sqlx::query_scalar(&format!(
                "SELECT id FROM runs WHERE experiment_id = $1 AND state = 'pending'
                 ORDER BY id LIMIT $2 {}",
                self.skip_locked()
            ))
            .bind(&experiment)
            .bind(batch)
            .fetch_all(&mut *conn)
            .await?;
            // Another claimer may hold this experiment's pending runs (SKIP
            // LOCKED): try the next one.
            if !pending.is_empty() {
                return Ok(pending
                    .into_iter()
                    .map(|id| (id, experiment.clone()))
                    .collect());
            }
        }
        Ok(Vec::new())
    }

    /// Puts `runs` under a lease of `owner` for `ttl_ms` (a new attempt each),
    /// and marks their experiments claimed now (the round-robin's turn).
    async fn lease(
        &self,
        conn: &mut AnyConnection,
        owner: &str,
        ttl_ms: i64,
        runs: &[(i64, String)],
    ) -> Result<Vec<Claim>> {
        let mut claims = Vec::with_capacity(runs.len());
        let mut experiments: Vec<&str> = Vec::new();
        for (id, experiment) in runs {
            let row = sqlx::query(&format!(
                "UPDATE runs SET state = 'running', attempts = attempts + 1, started = 0,
                     lease_owner = $1, lease_expires = {} + $2
                 WHERE id = $3
                 RETURNING id, attempts, experiment_id, world, planner, run_index",
                self.now_ms()
            ))
            .bind(owner)
            .bind(ttl_ms)
            .bind(*id)
            .fetch_one(&mut *conn)
            .await?;
            claims.push(claim_row(&row));
            if !experiments.contains(&experiment.as_str()) {
                experiments.push(experiment);
            }
        }
        // One order for every claimer: two claims that lock two experiments
        // in opposite orders would deadlock (PostgreSQL aborts one).
        experiments.sort_unstable();
        for experiment in experiments {
            sqlx::query(&format!(
                "UPDATE experiments SET
                     claim_seq = (SELECT COALESCE(MAX(claim_seq), 0) + 1 FROM experiments),
                     started_at = COALESCE(started_at, {})
                 WHERE id = $1",
                self.now()
            ))
            .bind(experiment)
            .execute(&mut *conn)
            .await?;
        }
        Ok(claims)
    }

    /// Ends a run `failed` with `error` and counts it in its experiment.
    async fn end_failed(
        &self,
        conn: &mut AnyConnection,
        id: i64,
        experiment: &str,
        error: &str,
    ) -> Result<()> {
        sqlx::query(&format!(
            "UPDATE runs SET state = 'failed', error = $1, finished_at = {},
                 lease_owner = NULL, lease_expires = NULL
             WHERE id = $2",
            self.now()
        ))
        .bind(error)
        .bind(id)
        .execute(&mut *conn)
        .await?;
        self.count_finished(conn, experiment, false).await
    }

    /// Adds one finished run to an experiment's counters.
    pub(super) async fn count_finished(
        &self,
        conn: &mut AnyConnection,
        experiment: &str,
        done: bool,
    ) -> Result<()> {
        let (done, failed) = if done { (1i64, 0i64) } else { (0, 1) };
        sqlx::query(&format!(
            "UPDATE experiments SET done = done + $1, failed = failed + $2,
                 finished_at = CASE WHEN done + failed + 1 >= planned THEN {}
                                    ELSE finished_at END
             WHERE id = $3",
            self.now()
        ))
        .bind(done)
        .bind(failed)
        .bind(experiment)
        .execute(&mut *conn)
        .await?;
        self.notify(conn, PROGRESS_CHANNEL, experiment).await
    }

    /// Extends the lease of every run `owner` holds; returns how many it holds.
    pub async fn renew(&self, owner: &str, ttl: Duration) -> Result<u64> {
        let ttl_ms = ttl.as_millis().min(i64::MAX as u128) as i64;
        retry_conflicts(|| self.write(WriteKind::InPlace, async |conn| {
            Ok(sqlx::query(&format!(
                "UPDATE runs SET lease_expires = {} + $1 WHERE lease_owner = $2 AND state = 'running'",
                self.now_ms()
            ))
            .bind(ttl_ms)
            .bind(owner)
            .execute(&mut *conn)
            .await
            .map(|r| r.rows_affected())?)
        }))
        .await
    }

    /// Stores a claimed run's result if the claim still holds the run (not
    /// cancelled, not claimed again after its lease expired, not already
    /// stored); returns whether it was stored.
    pub async fn finish(
        &self,
        claim: &Claim,
        result: &std::result::Result<RunRecord, String>,
    ) -> Result<bool> {
        let (state, outcome, record, trajectory, error) = match result {
            Ok(r) => {
                let (record, trajectory) = record_columns(r);
                (
                    "done",
                    Some(r.outcome.name()),
                    Some(record),
                    Some(trajectory),
                    None,
                )
            }
            Err(e) => ("failed", None, None, None, Some(e.as_str())),
        };
        retry_conflicts(|| {
            self.write(WriteKind::Adds, async |conn| {
                let updated = sqlx::query(&format!(
                    "UPDATE runs SET state = $1, outcome = $2, record_json = $3,
                     trajectory_json = $4, error = $5, finished_at = {},
                     lease_owner = NULL, lease_expires = NULL
                 WHERE id = $6 AND state = 'running' AND attempts = $7",
                    self.now()
                ))
                .bind(state)
                .bind(outcome)
                .bind(record.as_deref())
                .bind(trajectory.as_deref())
                .bind(error)
                .bind(claim.id)
                .bind(claim.attempt)
                .execute(&mut *conn)
                .await?;
                if updated.rows_affected() == 0 {
                    return Ok(false);
                }
                self.count_finished(conn, &claim.experiment_id, result.is_ok())
                    .await?;
                Ok(true)
            })
        })
        .await
    }

    /// Ends a claimed run's attempt in `error` (a panic): pending again for
    /// another attempt, or `failed` with the error once it has spent
    /// `max_attempts`.
    pub async fn retry(&self, claim: &Claim, error: &str, max_attempts: u32) -> Result<Retry> {
        retry_conflicts(|| {
            self.write(WriteKind::InPlace, async |conn| {
                let spent: Option<i64> = sqlx::query_scalar(
                    "SELECT spent FROM runs WHERE id = $1 AND state = 'running' AND attempts = $2",
                )
                .bind(claim.id)
                .bind(claim.attempt)
                .fetch_optional(&mut *conn)
                .await?;
                let Some(spent) = spent else {
                    return Ok(Retry::Lost);
                };
                if spent >= i64::from(max_attempts) {
                    let error = format!("gave up after {spent} attempts: {error}");
                    self.end_failed(conn, claim.id, &claim.experiment_id, &error)
                        .await?;
                    return Ok(Retry::Failed);
                }
                sqlx::query(
                    "UPDATE runs SET state = 'pending', error = $1, started = 0,
                     lease_owner = NULL, lease_expires = NULL
                 WHERE id = $2",
                )
                .bind(error)
                .bind(claim.id)
                .execute(&mut *conn)
                .await?;
                Ok(Retry::Requeued)
            })
        })
        .await
    }

    /// Returns claimed runs that never started to the queue, without spending
    /// their attempt (a worker shutting down with a batch half done).
    pub async fn release(&self, claims: &[Claim]) -> Result<()> {
        if claims.is_empty() {
            return Ok(());
        }
        retry_conflicts(|| {
            self.write(WriteKind::InPlace, async |conn| {
                for c in claims {
                    sqlx::query(
                        "UPDATE runs SET state = 'pending', attempts = attempts - 1,
                         lease_owner = NULL, lease_expires = NULL
                     WHERE id = $1 AND state = 'running' AND attempts = $2
                       AND started = 0",
                    )
                    .bind(c.id)
                    .bind(c.attempt)
                    .execute(&mut *conn)
                    .await?;
                }
                Ok(())
            })
        })
        .await
    }
}

fn claim_row(r: &AnyRow) -> Claim {
    Claim {
        id: r.get("id"),
        attempt: r.get("attempts"),
        experiment_id: r.get("experiment_id"),
        world: r.get("world"),
        planner: r.get("planner"),
        run_index: r.get::<i64, _>("run_index") as u32,
    }
}

/// A record as its row keeps it: the record without its trajectory, and the
/// trajectory (apart, so that pages of runs need not read it).
pub(super) fn record_columns(r: &RunRecord) -> (String, String) {
    let mut without = r.clone();
    let trajectory = std::mem::take(&mut without.trajectory);
    (
        serde_json::to_string(&without).expect("records serialise"),
        serde_json::to_string(&trajectory).expect("trajectories serialise"),
    )
}

#[cfg(test)]
mod tests {
    use super::super::tests::rt;
    use super::super::*;
    use crate::job::{ExperimentSpec, Status};

    #[test]
    fn queue_claims_in_order_and_stores_each_run_once() {
        rt().block_on(async {
            let s = Store::open("sqlite::memory:").await.unwrap();
            let one = LeasePolicy {
                batch: 1,
                ..LeasePolicy::default()
            };
            let new = |id: &str| NewExperiment {
                id: id.into(),
                spec: ExperimentSpec::new(vec!["easy".into()], vec!["astar".into()], 3),
                worlds: vec![pathlab_core::world::builtin("easy").unwrap()],
            };
            s.insert_experiment(&new("e1"), 10).await.unwrap().unwrap();
            // Over the queue limit: nothing stored.
            assert_eq!(s.insert_experiment(&new("e2"), 5).await.unwrap(), Err(3));
            assert!(s.experiment("e2").await.unwrap().is_none());
            let c0 = s.claim("w", &one).await.unwrap().remove(0);
            assert_eq!((c0.run_index, c0.attempt), (0, 1));
            assert_eq!(
                s.experiment("e1").await.unwrap().unwrap().status(),
                Status::Running
            );
            assert!(s.finish(&c0, &Err("boom".into())).await.unwrap());
            // A second store of the same claim is refused.
            assert!(!s.finish(&c0, &Err("again".into())).await.unwrap());
            let c1 = s.claim("w", &one).await.unwrap().remove(0);
            assert_eq!(c1.run_index, 1);
            // A crash leaves c1 claimed but not started; the next start returns
            // it to the queue without spending an attempt.
            let released = s.release_running(3).await.unwrap();
            assert_eq!((released.requeued, released.failed), (1, 0));
            let again = s.claim("w", &one).await.unwrap().remove(0);
            assert_eq!((again.run_index, again.attempt), (1, 1));
            // Started, then the process died: the attempt stays spent, and the
            // third start that dies ends the run failed (it came back pending
            // with one attempt fewer each time before).
            for attempt in 1..=3 {
                let c = if attempt == 1 {
                    again.clone()
                } else {
                    s.claim("w", &one).await.unwrap().remove(0)
                };
                assert_eq!((c.run_index, c.attempt), (1, attempt));
                assert!(s.start(&c).await.unwrap());
                let released = s.release_running(3).await.unwrap();
                let expected = if attempt < 3 { (1, 0) } else { (0, 1) };
                assert_eq!((released.requeued, released.failed), expected);
            }
            let errors = s.run_errors("e1", 5).await.unwrap();
            assert!(
                errors.iter().any(|e| e.error.starts_with(
                    "gave up after 3 attempts: the process running it stopped before it finished"
                )),
                "{errors:?}"
            );
            let row = s.experiment("e1").await.unwrap().unwrap();
            assert_eq!((row.planned, row.done, row.failed), (3, 0, 2));
            assert_eq!(s.cancel("e1").await.unwrap(), CancelOutcome::Cancelled);
            assert_eq!(s.cancel("e1").await.unwrap(), CancelOutcome::AlreadyFinal);
            assert_eq!(s.cancel("nope").await.unwrap(), CancelOutcome::NotFound);
            assert!(s.claim("w", &one).await.unwrap().is_empty());
            assert_eq!(s.duplicate_runs("e1").await.unwrap(), 0);
            assert!(s.writable());
            assert_eq!(s.write_failures(), 0);
        });
    }
}
