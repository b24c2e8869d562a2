//! Experiments: submit (validate, store with every run queued, wake the workers),
//! look up, list a page at a time, cancel, watch.

use super::{
    ApiError, ErrorKind, ExperimentPage, ExperimentQuery, ExperimentSpec, ExperimentView, Progress,
    RunFailure, Service, PAGE,
};
use crate::job::{ProgressEvent, MAX_PRIORITY};
use crate::store::{CancelOutcome, ExperimentFilter, ExperimentRow, NewExperiment};

impl Service {
    /// Validates an experiment, stores it with all its runs pending, wakes the
    /// workers.
    pub async fn submit(&self, spec: ExperimentSpec) -> Result<ExperimentView, ApiError> {
        self.accepting()?;
        let mut worlds = Vec::with_capacity(spec.worlds.len());
        // Duplicates, like every other check of the experiment's shape, are
        // Experiment::validate's (below), so the CLI refuses them the same way.
        for (i, id) in spec.worlds.iter().enumerate() {
            match self.world(id).await {
                Ok(e) => worlds.push(e.world),
                Err(e) if e.kind == ErrorKind::NotFound => {
                    return Err(ApiError::invalid(format!(
                        "worlds[{i}]: no world with id {id:?} (GET /v1/worlds lists them)"
                    )))
                }
                Err(e) => return Err(e),
            }
        }
        if spec.priority > MAX_PRIORITY {
            return Err(ApiError::invalid(format!(
                "priority: {} is above the highest, {MAX_PRIORITY}",
                spec.priority
            )));
        }
        if let Some(seeds) = &spec.seeds {
            if seeds.is_empty() {
                return Err(ApiError::invalid(
                    "seeds must not be empty (leave it out to use seed)",
                ));
            }
            pathlab_core::experiment::check_seeds(seeds)
                .map_err(|e| ApiError::invalid(e.to_string()))?;
        }
        check_external(&spec)?;
        let experiment = spec.experiment(worlds);
        let total = experiment.total_runs();
        if total > self.limits.runs_per_experiment {
            return Err(ApiError::invalid(format!(
                "worlds x planners x runs x seeds = {total} runs; the limit per experiment is {}",
                self.limits.runs_per_experiment
            )));
        }
        experiment
            .validate_beside(&spec.external)
            .map_err(|e| ApiError::invalid(e.to_string()))?;
        let id = new_id();
        let new = NewExperiment {
            id: id.clone(),
            spec,
            worlds: experiment.worlds,
        };
        if let Err(queued) = self
            .store
            .insert_experiment(&new, self.limits.queued_runs)
            .await?
        {
            return Err(ApiError::new(
                ErrorKind::QueueFull,
                format!(
                    "the queue holds {queued} runs; {} more would pass its limit of {}; \
                     try again when some have finished",
                    total, self.limits.queued_runs
                ),
            )
            // Runs take seconds each: the queue drains slowly.
            .retry_after(30));
        }
        tracing::info!(experiment = %id, runs = total, "experiment submitted");
        self.signals.wake.notify_waiters();
        self.experiment(&id).await
    }

    /// An experiment's status and progress.
    pub async fn experiment(&self, id: &str) -> Result<ExperimentView, ApiError> {
        let row = self
            .store
            .experiment(id)
            .await?
            .ok_or_else(|| ApiError::not_found(format!("no experiment with id {id:?}")))?;
        let failures = if row.failed > 0 {
            self.store
                .run_errors(id, 10)
                .await?
                .into_iter()
                .map(|f| RunFailure {
                    world: f.claim.world,
                    planner: f.claim.planner,
                    run_index: f.claim.run_index,
                    error: f.error,
                })
                .collect()
        } else {
            Vec::new()
        };
        Ok(view(row, failures))
    }

    /// One page of experiments, newest first.
    pub async fn experiments(&self, q: &ExperimentQuery) -> Result<ExperimentPage, ApiError> {
        let limit = page_limit(q.limit)?;
        let before = q.cursor.as_deref().map(parse_cursor).transpose()?;
        let since = q.since.as_deref().map(normalise_time).transpose()?;
        let filter = ExperimentFilter {
            before,
            status: q.status,
            since,
            limit: Some(limit + 1),
        };
        let mut rows = self.store.experiments(&filter).await?;
        let next = if rows.len() > limit as usize {
            rows.truncate(limit as usize);
            rows.last().map(|r| format!("{}_{}", r.created_at, r.id))
        } else {
            None
        };
        Ok(ExperimentPage {
            experiments: rows.into_iter().map(|r| view(r, Vec::new())).collect(),
            next,
        })
    }

    /// Cancels an unfinished experiment.
    pub async fn cancel(&self, id: &str) -> Result<ExperimentView, ApiError> {
        self.accepting()?;
        match self.store.cancel(id).await? {
            CancelOutcome::Cancelled => {
                tracing::info!(experiment = %id, "experiment cancelled");
                self.signals.progress.publish(id);
                self.experiment(id).await
            }
            CancelOutcome::NotFound => {
                Err(ApiError::not_found(format!("no experiment with id {id:?}")))
            }
            CancelOutcome::AlreadyFinal => {
                let v = self.experiment(id).await?;
                Err(ApiError::new(
                    ErrorKind::Conflict,
                    format!("experiment {id} is already {}", v.status.name()),
                ))
            }
        }
    }

    /// The experiment now, then each time it changes, until it is final or the
    /// server shuts down.
    pub async fn watch(
        &self,
        id: &str,
    ) -> Result<impl futures_core::Stream<Item = ProgressEvent> + Send + 'static, ApiError> {
        // A bounded number of streams at once: each reads the store every second.
        let permit = self.streams.enter()?;
        // Subscribe before the first read, so that no change falls between them.
        let mut changes = self.signals.progress.subscribe();
        let first = self.experiment(id).await?.progress_event();
        let service = self.clone();
        let id = id.to_string();
        let shutdown = self.signals.shutdown.clone();
        Ok(async_stream::stream! {
            let _permit = permit;
            let mut last = first.clone();
            yield first;
            while !last.is_final() && !shutdown.started() {
                tokio::select! {
                    msg = changes.recv() => match msg {
                        Ok(changed) if changed != id => continue,
                        Ok(_) | Err(tokio::sync::broadcast::error::RecvError::Lagged(_)) => {}
                        Err(tokio::sync::broadcast::error::RecvError::Closed) => break,
                    },
                    _ = shutdown.wait() => break,
                    // Progress stored by another process whose notification
                    // was lost still shows within a second.
                    _ = tokio::time::sleep(std::time::Duration::from_secs(1)) => {}
                }
                match service.experiment(&id).await.map(|v| v.progress_event()) {
                    Ok(now) if now != last => {
                        last = now.clone();
                        yield now;
                    }
                    Ok(_) => {}
                    Err(_) => break,
                }
            }
        })
    }
}

/// A page size: the default, or 1 to the largest page.
pub(super) fn page_limit(limit: Option<u32>) -> Result<u32, ApiError> {
    let limit = limit.unwrap_or(PAGE.0);
    if limit == 0 || limit > PAGE.1 {
        return Err(ApiError::bad_request(format!(
            "limit {limit} must be between 1 and {}",
            PAGE.1
        )));
    }
    Ok(limit)
}

/// Splits an experiment page cursor, the last experiment's submission time and id
/// (`2026-01-31T12:00:00.000Z_0123456789abcdef`, the pattern the OpenAPI document
/// gives), into (created_at, id). A cursor is a position, so any well-formed one
/// is good.
fn parse_cursor(c: &str) -> Result<(String, String), ApiError> {
    let refuse =
        || ApiError::bad_request(format!("cursor {c:?} is not a cursor this server gave out"));
    let (time, id) = c.split_once('_').ok_or_else(refuse)?;
    let digit = |b: u8| b.is_ascii_digit();
    let time_ok = time.len() == 24
        && time.bytes().enumerate().all(|(i, b)| match i {
            4 | 7 => b == b'-',
            10 => b == b'T',
            13 | 16 => b == b':',
            19 => b == b'.',
            23 => b == b'Z',
            _ => digit(b),
        });
    let id_ok = id.len() == 16 && id.bytes().all(|b| matches!(b, b'0'..=b'9' | b'a'..=b'f'));
    if !(time_ok && id_ok) {
        return Err(refuse());
    }
    Ok((time.to_string(), id.to_string()))
}

/// An RFC 3339 time as the store writes times (UTC, milliseconds), rounded up to
/// the next millisecond so that `created_at >= since` keeps its meaning.
fn normalise_time(text: &str) -> Result<String, ApiError> {
    use time::format_description::well_known::Rfc3339;
    let t = time::OffsetDateTime::parse(text, &Rfc3339).map_err(|e| {
        ApiError::bad_request(format!(
            "since {text:?} is not an RFC 3339 time such as 2026-01-31T12:00:00Z: {e}"
        ))
    })?;
    let utc = t.to_offset(time::UtcOffset::UTC);
    let nanos = utc.nanosecond();
    let ms_up = utc
        .replace_nanosecond(0)
        .map_err(|e| ApiError::bad_request(format!("since {text:?}: {e}")))?
        + time::Duration::milliseconds(i64::from(nanos.div_ceil(1_000_000)));
    let format = time::macros::format_description!(
        "[year]-[month]-[day]T[hour]:[minute]:[second].[subsecond digits:3]Z"
    );
    ms_up
        .format(&format)
        .map_err(|e| ApiError::bad_request(format!("since {text:?}: {e}")))
}

fn view(row: ExperimentRow, failures: Vec<RunFailure>) -> ExperimentView {
    ExperimentView {
        status: row.status(),
        progress: Progress {
            planned: row.planned,
            done: row.done,
            failed: row.failed,
        },
        id: row.id,
        spec: row.spec,
        created_at: row.created_at,
        started_at: row.started_at,
        finished_at: row.finished_at,
        cancelled_at: row.cancelled_at,
        failures,
    }
}

/// A new experiment id: 16 random hex digits (ids need no determinism; runs do).
fn new_id() -> String {
    format!("{:016x}", rand::random::<u64>())
}

/// The most external planners an experiment may have.
pub const MAX_EXTERNAL: usize = 16;

/// An experiment's external planners: each a label, none a planner pathlab
/// runs (which would make two kinds of run one name), none among `planners`.
fn check_external(spec: &ExperimentSpec) -> Result<(), ApiError> {
    if spec.external.len() > MAX_EXTERNAL {
        return Err(ApiError::invalid(format!(
            "external: {} planners; at most {MAX_EXTERNAL}",
            spec.external.len()
        )));
    }
    for (i, label) in spec.external.iter().enumerate() {
        if !crate::job::is_planner_label(label) {
            return Err(ApiError::invalid(format!(
                "external[{i}] {label:?} must be 1 to 64 letters, digits, '.', '_', '+' or '-', \
                 starting with a letter or digit"
            )));
        }
        if pathlab_core::planners::names().any(|n| n == label) {
            return Err(ApiError::invalid(format!(
                "external[{i}] {label:?} is a planner pathlab runs: list it in planners, or \
                 label yours otherwise"
            )));
        }
        if spec.planners.contains(label) || spec.external[..i].contains(label) {
            return Err(ApiError::invalid(format!(
                "external[{i}] {label:?} is listed twice"
            )));
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::{normalise_time, parse_cursor};

    #[test]
    fn since_is_normalised_to_the_stores_form() {
        assert_eq!(
            normalise_time("2026-01-31T12:00:00Z").unwrap(),
            "2026-01-31T12:00:00.000Z"
        );
        assert_eq!(
            normalise_time("2026-01-31T13:30:00.0001+01:30").unwrap(),
            "2026-01-31T12:00:00.001Z"
        );
        assert_eq!(
            parse_cursor("2026-01-31T12:00:00.000Z_0123456789abcdef").unwrap(),
            (
                "2026-01-31T12:00:00.000Z".to_string(),
                "0123456789abcdef".to_string()
            )
        );
        for bad in [
            "",
            "0123456789abcdef",
            "2026-01-31T12:00:00Z_0123456789abcdef",
        ] {
            assert!(parse_cursor(bad).is_err(), "{bad}");
        }
        assert!(normalise_time("yesterday")
            .unwrap_err()
            .message
            .contains("since"));
    }
}
