//! Group commit, written once for every backend and queue: sessions' appends and interactions'
//! changes, on SQLite and PostgreSQL.
//!
//! Every transaction costs an `fsync` (a WAL flush on PostgreSQL), so committing each write alone
//! queues requests behind each other's flushes. A queue's one task takes every job waiting in it
//! (up to [`MAX_BATCH`]) and has its backend write them, in arrival order, in one transaction:
//! one flush for the batch. Each job is still checked on its own (its expected version, its
//! idempotency key); one that is refused writes nothing and does not affect the others. The
//! documents a job writes are serialised by its requester before it is queued ([`Encoded`]), so
//! a batch holds the write lock only for the writes.
//!
//! A job type ([`SessionJob`], [`InteractionJob`]) names its outcome and its queue ([`Job`]); a
//! backend says how it writes a batch of them by implementing [`CommitBatch`] for its pool;
//! [`Queue::start`] runs the loop, [`Queue::submit`] queues a job and waits for its outcome, and [`Fullness`] keeps
//! the outcome of the last write for the readiness probe.

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

use async_trait::async_trait;
use tokio::sync::{mpsc, oneshot};
use tracing::Instrument;

use super::format;
use crate::app::session::{Event, Labels, SessionDecision};
use crate::app::store::{
    Append, Commit, InteractionAppend, InteractionEvent, Remember, SessionAppend, StoreError,
};

/// Most jobs committed in one transaction.
pub(super) const MAX_BATCH: usize = 64;

/// Jobs a queue holds before submitters wait for room.
const QUEUE_LENGTH: usize = 1024;

/// What one request asks a group commit to write.
pub(super) trait Job: Send + Sync + 'static {
    /// What became of it.
    type Outcome: Send + 'static;
    /// Its queue's name in log lines.
    const QUEUE: &'static str;
    /// What it is about (a session or an interaction id), for the log line of a failure.
    fn subject(&self) -> &str;
}

/// How a backend writes a batch of jobs `J` in one transaction.
#[async_trait]
pub(super) trait CommitBatch<J: Job>: Send + Sync + 'static {
    /// Writes `jobs` in one transaction: each job's outcome, in order. An error fails the whole
    /// batch (nothing of it was written).
    async fn commit_batch(&self, jobs: &[J]) -> Result<Vec<J::Outcome>, StoreError>;
}

/// A job waiting in a queue, with where its outcome goes.
struct Pending<J: Job> {
    job: J,
    /// The request's span, so the batch's log lines name the requests they serve.
    span: tracing::Span,
    reply: oneshot::Sender<Result<J::Outcome, Arc<StoreError>>>,
}

/// The sending end of a group-commit queue; its task ends when every sender is gone.
pub(super) struct Queue<J: Job> {
    jobs: mpsc::Sender<Pending<J>>,
}

impl<J: Job> Clone for Queue<J> {
    fn clone(&self) -> Self {
        Self {
            jobs: self.jobs.clone(),
        }
    }
}

impl<J: Job> std::fmt::Debug for Queue<J> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Queue").field("queue", &J::QUEUE).finish()
    }
}

impl<J: Job> Queue<J> {
    /// Starts the commit task of `batches` (inside a Tokio runtime), recording each batch's
    /// outcome in `full`.
    pub(super) fn start(batches: impl CommitBatch<J>, full: Fullness) -> Self {
        let (jobs, queue) = mpsc::channel(QUEUE_LENGTH);
        tokio::spawn(commit_loop(batches, queue, full));
        Self { jobs }
    }

    /// Queues `job` and waits for its outcome. A requester that goes away (a timeout) does not
    /// take its job back: once queued, it is committed or fails with its batch.
    pub(super) async fn submit(&self, job: J) -> Result<J::Outcome, StoreError> {
        let (reply, answer) = oneshot::channel();
        let pending = Pending {
            job,
            span: tracing::Span::current(),
            reply,
        };
        self.jobs
            .send(pending)
            .await
            .map_err(|_| StoreError::Stopped)?;
        match answer.await {
            Ok(outcome) => outcome.map_err(shared),
            Err(_) => Err(StoreError::Stopped),
        }
    }
}

/// The group-commit task: takes every job waiting (up to [`MAX_BATCH`]) and has `batches` write
/// them in one transaction.
async fn commit_loop<J: Job>(
    batches: impl CommitBatch<J>,
    mut queue: mpsc::Receiver<Pending<J>>,
    full: Fullness,
) {
    while let Some(first) = queue.recv().await {
        let mut waiting = vec![first];
        while waiting.len() < MAX_BATCH {
            match queue.try_recv() {
                Ok(next) => waiting.push(next),
                Err(_) => break,
            }
        }
        // The jobs go to the backend as one slice; the replies stay here, in the same order.
        let (jobs, replies): (Vec<_>, Vec<_>) = waiting
            .into_iter()
            .map(|p| (p.job, (p.span, p.reply)))
            .unzip();
        let span = tracing::debug_span!("group_commit", queue = J::QUEUE, batch = jobs.len());
        match full.track(batches.commit_batch(&jobs).instrument(span).await) {
            Ok(outcomes) => {
                for ((_, reply), outcome) in replies.into_iter().zip(outcomes) {
                    // The requester may have gone (timeout); its change is committed regardless.
                    let _ = reply.send(Ok(outcome));
                }
            }
            Err(e) => {
                let e = Arc::new(e);
                for (job, (span, reply)) in jobs.iter().zip(replies) {
                    // Each waiting request logs the failure with its own error; one that has gone
                    // (timed out) is logged here, in its span, so no failure goes unrecorded.
                    if let Err(Err(e)) = reply.send(Err(e.clone())) {
                        span.in_scope(|| {
                            tracing::error!(
                                error = %e, queue = J::QUEUE, subject = %job.subject(),
                                "group commit failed"
                            );
                        });
                    }
                }
            }
        }
    }
}

/// A batch's failure as the error of each of its requests (each reports the cause).
fn shared(e: Arc<StoreError>) -> StoreError {
    if matches!(*e, StoreError::Full(_)) {
        StoreError::Full(Box::new(SharedError(e)))
    } else {
        StoreError::Backend(Box::new(SharedError(e)))
    }
}

/// A batch failure shared by every request of the batch.
#[derive(Debug)]
struct SharedError(Arc<StoreError>);

impl std::fmt::Display for SharedError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "committing the batch failed: {}", self.0)
    }
}

impl std::error::Error for SharedError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        Some(self.0.as_ref())
    }
}

/// Whether the last write found the disk full (shared by the pool's users and the commit tasks).
#[derive(Clone, Debug, Default)]
pub(super) struct Fullness(Arc<AtomicBool>);

impl Fullness {
    /// Records a write's outcome and passes it on.
    pub(super) fn track<T>(&self, result: Result<T, StoreError>) -> Result<T, StoreError> {
        match &result {
            Ok(_) => self.0.store(false, Ordering::Release),
            Err(StoreError::Full(_)) => {
                if !self.0.swap(true, Ordering::AcqRel) {
                    tracing::error!("the database's disk is full: changes are refused (507)");
                }
            }
            Err(_) => {}
        }
        result
    }

    /// The readiness probe's answer while the last write found the disk full.
    pub(super) fn check(&self) -> Result<(), StoreError> {
        if self.0.load(Ordering::Acquire) {
            return Err(StoreError::Full(
                "the last write found the disk full".into(),
            ));
        }
        Ok(())
    }
}

/// One session's append waiting for the sessions' group commit.
pub(super) struct SessionJob {
    pub(super) id: String,
    pub(super) expected_version: i64,
    pub(super) commit: Encoded,
}

impl Job for SessionJob {
    type Outcome = Append;
    const QUEUE: &'static str = "sessions";
    fn subject(&self) -> &str {
        &self.id
    }
}

impl Job for InteractionJob {
    type Outcome = InteractionAppend;
    const QUEUE: &'static str = "interactions";
    fn subject(&self) -> &str {
        &self.id
    }
}

impl SessionJob {
    /// Serialises `commit`'s documents (in the requester's task, not the commit task's).
    pub(super) fn new(id: &str, expected_version: i64, commit: &Commit) -> Self {
        let commit = Encoded::new(commit);
        tracing::debug!(bytes = commit.bytes(), "append");
        Self {
            id: id.to_string(),
            expected_version,
            commit,
        }
    }
}

/// One interaction change waiting for the interactions' group commit, its documents serialised.
pub(super) struct InteractionJob {
    pub(super) id: String,
    pub(super) expected_version: i64,
    pub(super) event: InteractionEvent,
    /// Each session's append: id, expected version, commit.
    pub(super) sessions: Vec<(String, i64, Encoded)>,
    pub(super) remember: Option<Remember>,
}

impl InteractionJob {
    pub(super) fn new(
        id: &str,
        expected_version: i64,
        event: &InteractionEvent,
        sessions: &[SessionAppend],
        remember: Option<&Remember>,
    ) -> Self {
        Self {
            id: id.to_string(),
            expected_version,
            event: event.clone(),
            sessions: sessions
                .iter()
                .map(|s| (s.id.clone(), s.expected_version, Encoded::new(&s.commit)))
                .collect(),
            remember: remember.cloned(),
        }
    }

    /// The interaction row's `updated_ms`: its sessions' (they change at one instant).
    pub(super) fn updated_ms(&self) -> i64 {
        self.sessions.first().map_or(0, |s| s.2.updated_ms)
    }
}

/// A commit with its documents serialised (before the write transaction, off the commit task).
/// Both backends write the same documents.
pub(super) struct Encoded {
    pub(super) checkpoint: Option<String>,
    pub(super) decision: String,
    pub(super) searched: Searched,
    pub(super) updated_at: String,
    pub(super) updated_ms: i64,
    /// All labels after the change, when it changed them.
    pub(super) labels: Option<Labels>,
    /// The same as `events.labels` (JSON), when the change changed them.
    pub(super) labels_json: Option<String>,
    /// All preference rows after the change (JSON), when it changed them.
    pub(super) preferences: Option<String>,
    /// The framework revision the change moves the session onto (a migration).
    pub(super) framework_revision: Option<i64>,
    pub(super) event: EncodedEvent,
    pub(super) remember: Option<Remember>,
}

impl Encoded {
    pub(super) fn new(c: &Commit) -> Self {
        let event = EncodedEvent::new(&c.event);
        Self {
            checkpoint: c.checkpoint.as_ref().map(format::encode_snapshot),
            decision: event.decision.clone(),
            searched: Searched::new(&c.event.decision),
            updated_at: c.updated_at.clone(),
            updated_ms: c.updated_ms,
            labels: c.labels.clone(),
            labels_json: c.labels.as_ref().map(format::encode_labels),
            preferences: c.preferences.as_ref().map(format::encode_preferences),
            framework_revision: c.event.change.revision.as_ref().map(|r| r.to),
            event,
            remember: c.remember.clone(),
        }
    }

    /// The bytes of documents this commit writes (the measure of BENCHMARKS.md).
    pub(super) fn bytes(&self) -> usize {
        self.checkpoint.as_ref().map_or(0, String::len)
            + self.decision.len()
            + self.event.change.len()
            + self.event.decision.len()
            + self
                .remember
                .as_ref()
                .map_or(0, |r| r.record.response.body.len())
    }

    /// Its event's columns at `version` (the session's new version).
    pub(super) fn event_at(&self, version: i64) -> EncodedEvent {
        EncodedEvent {
            version,
            ..self.event.clone()
        }
    }
}

/// The columns of `sessions` the list filters on, from the current decision (migration 0005).
pub(super) struct Searched {
    pub(super) status: &'static str,
    pub(super) selected: Option<String>,
}

impl Searched {
    pub(super) fn new(d: &SessionDecision) -> Self {
        Self {
            status: format::status_text(d.decision.status),
            selected: d.decision.selected.clone(),
        }
    }
}

/// An event's columns, serialised.
#[derive(Clone)]
pub(super) struct EncodedEvent {
    pub(super) version: i64,
    pub(super) time: String,
    pub(super) actor: Option<String>,
    pub(super) change: String,
    pub(super) decision: String,
    pub(super) decision_id: String,
}

impl EncodedEvent {
    pub(super) fn new(e: &Event) -> Self {
        Self {
            version: e.version,
            time: e.time.clone(),
            actor: e.actor.clone(),
            change: format::encode_event_change(e),
            decision: format::encode_decision(&e.decision),
            decision_id: e.decision.decision_id.clone(),
        }
    }
}
