//! Progress across processes. On PostgreSQL every process LISTENs to the store's
//! two channels: an experiment id on [`PROGRESS_CHANNEL`] (sent in the
//! transaction that stored a run or cancelled the experiment) goes to this
//! process's progress broadcast, which the SSE and gRPC Watch streams follow; a
//! message on [`QUEUE_CHANNEL`] wakes this process's idle workers. A lost
//! connection is reopened with backoff; the streams also look again every second
//! (see `Service::watch`), so a notification lost meanwhile delays an event by
//! at most that. SQLite has one process per file, whose own broadcast suffices.

use crate::signals::Signals;
use crate::store::{Store, PROGRESS_CHANNEL, QUEUE_CHANNEL};
use sqlx::postgres::PgListener;
use std::time::Duration;
use tokio::task::JoinHandle;

/// Starts following the other processes, if the store is shared.
pub fn follow(store: &Store, signals: &Signals) -> Option<JoinHandle<()>> {
    let url = store.postgres_url()?.to_string();
    let signals = signals.clone();
    Some(tokio::spawn(async move {
        let mut wait = Duration::from_millis(100);
        loop {
            match listen(&url, &signals).await {
                Ok(()) => return,
                Err(e) => {
                    tracing::warn!(error = %e, "lost the database's notifications; reconnecting");
                    tokio::time::sleep(wait).await;
                    wait = (wait * 2).min(Duration::from_secs(5));
                }
            }
        }
    }))
}

/// Forwards notifications until shutdown (Ok) or a connection error.
async fn listen(url: &str, signals: &Signals) -> Result<(), sqlx::Error> {
    let mut listener = PgListener::connect(url).await?;
    listener
        .listen_all([PROGRESS_CHANNEL, QUEUE_CHANNEL])
        .await?;
    // Whatever happened while no one listened: look again.
    signals.wake.notify_waiters();
    loop {
        tokio::select! {
            n = listener.recv() => {
                let n = n?;
                if n.channel() == QUEUE_CHANNEL {
                    signals.wake.notify_waiters();
                } else {
                    signals.progress.publish(n.payload());
                }
            }
            _ = signals.shutdown.wait() => return Ok(()),
        }
    }
}
