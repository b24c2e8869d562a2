//! The two bidirectional sessions (`Paths/Session`, `Drive/Session`) against a
//! client that may be broken or hostile: each session is bounded by itself,
//! never by the connection it shares with others, and every end says why.
//!
//! * Inbound, a task of the session's own reads the client's messages as they
//!   arrive, into a queue of [`PENDING`]: HTTP/2 never holds a session's unread
//!   DATA frames (they count against the connection's window and h2's
//!   connection-wide budget of small frames, whose exhaustion closes the whole
//!   connection with ENHANCE_YOUR_CALM). A client more than [`PENDING`]
//!   messages ahead of its answers ends its own session with
//!   RESOURCE_EXHAUSTED; after any end the task goes on reading and dropping
//!   until the response is over, so a client that floods on never touches the
//!   connection's budget.
//! * The first message (the open) must come within `--session-open-seconds`;
//!   then one within the idle deadline of the last.
//! * Outbound, each answer is handed over with the idle deadline, and the
//!   client says in every message which answer it has read (`answered`): an
//!   answer not read within the idle deadline ends the session with
//!   DEADLINE_EXCEEDED, however much the client's HTTP/2 window absorbs.
//! * The end is the stream's last item whatever the answers before it: an
//!   answer not yet sent is dropped for it, so a session never ends in OK
//!   because its status could not be queued.

use crate::api::Service;
use std::collections::VecDeque;
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};
use tokio::sync::{mpsc, Notify};
use tonic::Status;

/// The most messages a client may send ahead of their answers (a control
/// loop sends one and waits for its answer).
pub(super) const PENDING: usize = 16;

/// What a session is and the deadlines it keeps.
#[derive(Clone, Debug)]
pub(super) struct Rules {
    /// "drive session", "path session": for messages and logs.
    pub(super) what: &'static str,
    /// The metric's kind label: "drive", "path".
    pub(super) kind: &'static str,
    /// For the next message, and for the client to read an answer.
    pub(super) idle: Duration,
    /// For the first message.
    pub(super) open: Duration,
    /// The end when shutdown starts.
    pub(super) shutting_down: &'static str,
    /// The largest message, in bytes (as the server's decoder is set).
    pub(super) max_message: usize,
}

/// Why a session ended, as `/metrics` counts it (a bounded set).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum End {
    /// The session's own end (arrived, failed, the client closed its side).
    Completed,
    /// Refused at admission.
    Refused,
    /// No open message within the open deadline.
    NoOpen,
    /// No message within the idle deadline.
    Idle,
    /// An answer not read within the idle deadline.
    Unread,
    /// More than [`PENDING`] messages ahead of their answers.
    Flooded,
    /// A message over the size limit.
    TooLarge,
    /// A malformed message, or the request failed otherwise.
    Invalid,
    /// Shutdown started.
    Shutdown,
    /// The client went away.
    Gone,
}

impl End {
    pub(super) fn label(self) -> &'static str {
        match self {
            End::Completed => "completed",
            End::Refused => "refused",
            End::NoOpen => "no_open",
            End::Idle => "idle",
            End::Unread => "unread",
            End::Flooded => "flooded",
            End::TooLarge => "too_large",
            End::Invalid => "invalid",
            End::Shutdown => "shutdown",
            End::Gone => "gone",
        }
    }

    /// The reason of an end by status `s`.
    fn of(s: &Status) -> End {
        match s.code() {
            tonic::Code::ResourceExhausted => End::Refused,
            tonic::Code::Unavailable => End::Shutdown,
            tonic::Code::DeadlineExceeded => End::Idle,
            _ => End::Invalid,
        }
    }
}

/// A session's end, set once by whoever sees it first: the session, its
/// reader or its hand-over.
#[derive(Debug, Default)]
pub(super) struct Ending {
    end: Mutex<Option<(End, Option<Status>)>>,
    set: Notify,
    /// The response is over (its stream dropped): the reader may stop.
    over: Notify,
}

impl Ending {
    /// Ends the session with `status` (or none: the stream ends in OK), unless
    /// it ended already; whether this call ended it.
    fn end(&self, end: End, status: Option<Status>) -> bool {
        let mut slot = self.end.lock().expect("not poisoned");
        if slot.is_some() {
            return false;
        }
        if let Some(status) = &status {
            tracing::info!(reason = end.label(), "session ended: {}", status.message());
        }
        *slot = Some((end, status));
        drop(slot);
        // Wakes every `wait`, whose Notified was made before it looked.
        self.set.notify_waiters();
        true
    }

    fn ended(&self) -> bool {
        self.end.lock().expect("not poisoned").is_some()
    }

    /// The status to send last, once.
    fn take_status(&self) -> Option<Status> {
        self.end
            .lock()
            .expect("not poisoned")
            .as_mut()
            .and_then(|(_, s)| s.take())
    }

    fn reason(&self) -> Option<End> {
        self.end.lock().expect("not poisoned").as_ref().map(|e| e.0)
    }

    async fn wait(&self) {
        loop {
            let notified = self.set.notified();
            if self.ended() {
                return;
            }
            notified.await;
        }
    }
}

/// The client's side of a session: its messages as the reader queued them,
/// and which answers it has read.
pub(super) struct Inbound<T> {
    rx: mpsc::Receiver<Result<T, Status>>,
    ending: Arc<Ending>,
    service: Service,
    rules: Rules,
    /// Answers sent and not yet read: (sequence, when).
    unread: VecDeque<(u64, Instant)>,
    last_sent: u64,
    last_message: Instant,
}

impl<T: Send + 'static> Inbound<T> {
    /// Starts reading `stream` in a task of its own; the session's end, for
    /// [`respond`], with it.
    pub(super) fn start(
        mut stream: tonic::Streaming<T>,
        service: Service,
        rules: Rules,
    ) -> (Inbound<T>, Arc<Ending>) {
        let ending = Arc::new(Ending::default());
        let (tx, rx) = mpsc::channel(PENDING);
        let reader = ending.clone();
        let (what, max_message) = (rules.what, rules.max_message);
        tokio::spawn(async move {
            let mut queue = Some(tx);
            loop {
                let next = tokio::select! {
                    next = stream.message() => next,
                    _ = reader.over.notified() => break,
                };
                let Some(tx) = queue.as_ref().filter(|_| !reader.ended()) else {
                    // Ended: read on and drop, until the response is over or
                    // the client closes its side.
                    match next {
                        Ok(Some(_)) => continue,
                        _ => break,
                    }
                };
                match next {
                    Ok(Some(m)) => match tx.try_send(Ok(m)) {
                        Ok(()) => {}
                        Err(mpsc::error::TrySendError::Full(_)) => {
                            tracing::info!("{what} closed: its client sent more than {PENDING} messages ahead of their answers");
                            reader.end(
                                End::Flooded,
                                Some(Status::resource_exhausted(format!(
                                    "the {what} was sent more than {PENDING} messages ahead of \
                                     their answers and was closed; send one, read its answer, \
                                     then send the next"
                                ))),
                            );
                            queue = None;
                        }
                        Err(mpsc::error::TrySendError::Closed(_)) => queue = None,
                    },
                    Ok(None) => break,
                    Err(status) => {
                        let (end, status) = decode_error(status, what, max_message);
                        reader.end(end, Some(status));
                        queue = None;
                    }
                }
            }
        });
        let inbound = Inbound {
            rx,
            ending: ending.clone(),
            service,
            rules,
            unread: VecDeque::new(),
            last_sent: 0,
            last_message: Instant::now(),
        };
        (inbound, ending)
    }

    /// The first message, within the open deadline.
    pub(super) async fn open(&mut self) -> Result<T, Status> {
        let open = self.rules.open;
        match self.wait_for(open).await {
            Ok(Some(m)) => Ok(m),
            Ok(None) => Err(Status::invalid_argument(
                "the stream ended before its open message",
            )),
            Err(e) if e.code() == tonic::Code::DeadlineExceeded => {
                let status = Status::deadline_exceeded(format!(
                    "the {} sent no open message within {} s (--session-open-seconds) and was \
                     closed; send the open first, at once",
                    self.rules.what,
                    open.as_secs_f64()
                ));
                self.ending.end(End::NoOpen, Some(status.clone()));
                Err(status)
            }
            Err(e) => Err(e),
        }
    }

    /// The next message (`None` once the client has closed its side) within
    /// the idle deadline of the last, and of the oldest answer not read.
    pub(super) async fn next(&mut self) -> Result<Option<T>, Status> {
        let idle = self.rules.idle;
        let now = Instant::now();
        let mut deadline = self.last_message + idle;
        if let Some(&(_, sent)) = self.unread.front() {
            deadline = deadline.min(sent + idle);
        }
        let m = self
            .wait_for(deadline.saturating_duration_since(now))
            .await
            .map_err(|e| {
                if e.code() != tonic::Code::DeadlineExceeded {
                    return e;
                }
                // The oldest answer not read was sent before the last
                // message: the client wrote on without reading.
                let unread = self
                    .unread
                    .front()
                    .is_some_and(|&(_, sent)| sent < self.last_message);
                let (end, message) = if unread {
                    (End::Unread, self.unread_message())
                } else {
                    (
                        End::Idle,
                        format!(
                            "the {} had no message for {} s and was closed; open a new one",
                            self.rules.what,
                            idle.as_secs()
                        ),
                    )
                };
                let status = Status::deadline_exceeded(message);
                self.ending.end(end, Some(status.clone()));
                status
            })?;
        self.last_message = Instant::now();
        Ok(m)
    }

    fn unread_message(&self) -> String {
        let first = self.unread.front().map_or(0, |u| u.0);
        format!(
            "the {}'s client read no answer from sequence {first} on (its messages' answered \
             field) for {} s and the session was closed; read each answer, and say so in the \
             next message",
            self.rules.what,
            self.rules.idle.as_secs()
        )
    }

    async fn wait_for(&mut self, wait: Duration) -> Result<Option<T>, Status> {
        tokio::select! {
            biased;
            next = tokio::time::timeout(wait, self.rx.recv()) => match next {
                Ok(Some(m)) => m.map(Some),
                Ok(None) => match self.ending.reason() {
                    // The reader ended the session: its status goes last.
                    Some(_) => Err(Status::cancelled("ended")),
                    None => Ok(None),
                },
                Err(_) => Err(Status::deadline_exceeded("")),
            },
            _ = self.ending.wait() => Err(Status::cancelled("ended")),
            _ = self.service.shutdown_started() => Err(Status::unavailable(self.rules.shutting_down)),
        }
    }

    /// An answer with `sequence` was sent now.
    pub(super) fn sent(&mut self, sequence: u64) {
        self.last_sent = sequence;
        self.unread.push_back((sequence, Instant::now()));
    }

    /// The client says it has read every answer up to `answered` (its
    /// message's `field`); DEADLINE_EXCEEDED if one it has not read was sent
    /// more than the idle deadline ago.
    pub(super) fn answered(&mut self, answered: u64, field: &str) -> Result<(), Status> {
        if answered > self.last_sent {
            return Err(Status::invalid_argument(format!(
                "{field} is {answered}, but the last answer sent is {}",
                self.last_sent
            )));
        }
        while self.unread.front().is_some_and(|u| u.0 <= answered) {
            self.unread.pop_front();
        }
        if let Some(&(_, sent)) = self.unread.front() {
            if sent.elapsed() > self.rules.idle {
                let status = Status::deadline_exceeded(self.unread_message());
                self.ending.end(End::Unread, Some(status.clone()));
                return Err(status);
            }
        }
        Ok(())
    }
}

/// A decoding error of the client's stream as the session's end: a message
/// over the limit is RESOURCE_EXHAUSTED naming it (tonic says OUT_OF_RANGE).
fn decode_error(status: Status, what: &str, limit: usize) -> (End, Status) {
    if let Some(found) = oversize(&status) {
        return (
            End::TooLarge,
            Status::resource_exhausted(format!(
                "a message of {found} bytes is over the {what}'s limit of {limit} bytes \
                 (--max-body-bytes)"
            )),
        );
    }
    if status.code() == tonic::Code::Cancelled || status.code() == tonic::Code::Unknown {
        return (End::Gone, status);
    }
    (End::Invalid, status)
}

/// The size tonic's decoder found, when `status` is its refusal of a message
/// over the limit.
pub(super) fn oversize(status: &Status) -> Option<u64> {
    if status.code() != tonic::Code::OutOfRange {
        return None;
    }
    let rest = status
        .message()
        .strip_prefix("Error, decoded message length too large: found ")?;
    rest.split(' ').next()?.parse().ok()
}

/// The response of a session: `answers` (the session's own stream) handed
/// over one at a time with the idle deadline, then the end. Counts the
/// session's end in `/metrics` when it is over.
pub(super) fn respond<T: Send + 'static>(
    answers: impl tokio_stream::Stream<Item = Result<T, Status>> + Send + 'static,
    service: Service,
    rules: Rules,
    ending: Arc<Ending>,
) -> Answers<T> {
    let (tx, rx) = mpsc::channel(1);
    let handing = ending.clone();
    tokio::spawn(async move {
        let idle = rules.idle;
        let mut answers = std::pin::pin!(answers);
        loop {
            let item = tokio::select! {
                biased;
                _ = handing.wait() => break,
                item = tokio_stream::StreamExt::next(&mut answers) => item,
            };
            let Some(item) = item else {
                handing.end(End::Completed, None);
                break;
            };
            let answer = match item {
                Ok(answer) => answer,
                Err(status) => {
                    // A status the session made for an end set elsewhere
                    // (the reader's, a deadline's) is already the end.
                    if !handing.ended() {
                        let end = End::of(&status);
                        handing.end(end, Some(status));
                    }
                    break;
                }
            };
            tokio::select! {
                biased;
                sent = tokio::time::timeout(idle, tx.send(answer)) => match sent {
                    Ok(Ok(())) => {}
                    Ok(Err(_)) => {
                        handing.end(End::Gone, None);
                        break;
                    }
                    Err(_) => {
                        tracing::info!(idle_s = idle.as_secs(), "{} closed: its client took no answer", rules.what);
                        handing.end(
                            End::Unread,
                            Some(Status::deadline_exceeded(format!(
                                "the {}'s client took no answer for {} s and the session was \
                                 closed; read each answer as it comes",
                                rules.what,
                                idle.as_secs()
                            ))),
                        );
                        break;
                    }
                },
                _ = handing.wait() => break,
                _ = service.shutdown_started() => {
                    handing.end(End::Shutdown, Some(Status::unavailable(rules.shutting_down)));
                    break;
                }
            }
        }
        let end = handing.reason().unwrap_or(End::Completed);
        service.telemetry().session_ended(rules.kind, end.label());
    });
    Answers {
        rx,
        ending,
        done: false,
    }
}

/// The stream tonic sends: the answers handed over, then the end's status.
pub(super) struct Answers<T> {
    rx: mpsc::Receiver<T>,
    ending: Arc<Ending>,
    done: bool,
}

impl<T> tokio_stream::Stream for Answers<T> {
    type Item = Result<T, Status>;

    fn poll_next(
        mut self: std::pin::Pin<&mut Self>,
        cx: &mut std::task::Context<'_>,
    ) -> std::task::Poll<Option<Self::Item>> {
        use std::task::Poll;
        if self.done {
            return Poll::Ready(None);
        }
        // An end goes before any answer not yet sent.
        if let Some(status) = self.ending.take_status() {
            self.done = true;
            return Poll::Ready(Some(Err(status)));
        }
        match self.rx.poll_recv(cx) {
            Poll::Ready(Some(answer)) => Poll::Ready(Some(Ok(answer))),
            Poll::Ready(None) => {
                self.done = true;
                Poll::Ready(self.ending.take_status().map(Err))
            }
            Poll::Pending => Poll::Pending,
        }
    }
}

impl<T> Drop for Answers<T> {
    fn drop(&mut self) {
        // The response is over (sent, or the client reset the stream): the
        // reader stops reading.
        self.ending.over.notify_one();
    }
}
