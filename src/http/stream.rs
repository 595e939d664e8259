//! Accepted changes as Server-Sent Events: `GET /v1/sessions/{id}/stream` for one session (SSE
//! `id` = its version), `GET /v1/stream` for every session matching the list's filters (a ward's
//! tablet; SSE `id` = the whole log's sequence number), `GET /v1/interactions/{id}/stream` for
//! one interaction's own log (SSE `id` = the interaction's version).
//!
//! Streams that want the same events share one reader ([`Hub`]): one task per session or
//! interaction followed, and one per ward filter, subscribes to the live feed (`app::live`), reads
//! the log once per notice after the last entry it read and broadcasts the rendered frames to its
//! followers. The frames carry whatever the log holds, each rendered as its listing renders it. A
//! write publishes one notice whatever the number of streams; the reads and the rendering happen
//! once per change, off the write path, and a follower only copies bytes to its socket.
//!
//! Nothing is missed or repeated: a follower joins its reader (whose start was read before it
//! joined), then reads its own backlog from where it resumes (`Last-Event-ID`, the query, or now)
//! to the end of the log, then takes the reader's frames, skipping those it already sent. Every
//! frame broadcast before it joined was read from the log before its own read, so its read covers
//! them; every later one reaches it. Streams are bounded (`--max-streams`, every kind together),
//! end when the server starts shutting down, and end (with a `lagged` event) when their client
//! falls [`FANOUT_CAPACITY`] frames behind.

use crate::api::views::interactions::InteractionStreamEvent;
use crate::api::views::stream::{StreamEvent, WardErasure, WardEvent};
use std::collections::{HashMap, VecDeque};
use std::convert::Infallible;
use std::sync::{Arc, Mutex};
use std::time::Duration;

use axum::body::{Body, Bytes};
use axum::extract::{Path, State};
use axum::http::{HeaderMap, HeaderValue, header};
use axum::response::{IntoResponse, Response};
use serde::{Deserialize, Serialize};
use tokio::sync::broadcast::error::RecvError;
use tokio::sync::{OwnedSemaphorePermit, broadcast, watch};

use super::AppState;
use super::common::{label_selectors, outcome, status_filter};
use super::error::{ApiError, NotFoundError, ServerErrors, problem_response};
use super::extract::{ApiQuery, version_bound};
use super::interactions::event_view;
use super::sessions::Chose;
use crate::api::Problem;
use crate::api::session::EventView;
use crate::app::AppError;
use crate::app::live::Notice;
use crate::app::session::Event;
use crate::app::store::{EventWindow, InteractionEvent, LogEntry, LogFilter};

/// Events read from the log per store round trip.
const BATCH: u32 = 100;
/// Comment lines that keep idle streams open through proxies.
const HEARTBEAT: Duration = Duration::from_secs(15);
/// Frames a shared reader keeps for its slowest follower; one further behind is ended (`lagged`).
pub const FANOUT_CAPACITY: usize = 1024;
/// How often a reader with no notice checks whether anyone still follows it.
const UNFOLLOWED_CHECK: Duration = Duration::from_secs(30);

/// `?after_version=` (the same as `Last-Event-ID`).
#[derive(Debug, Deserialize, utoipa::IntoParams)]
#[serde(deny_unknown_fields)]
#[into_params(parameter_in = Query)]
pub struct StreamQuery {
    /// Send the events after this version first (default: the current version, i.e. only new
    /// changes). `Last-Event-ID` takes precedence.
    #[param(value_type = Option<u64>, minimum = 0)]
    pub after_version: Option<String>,
}

/// Streams the session's accepted changes: one SSE event `change` per change set, its `id` the
/// session version and its data a [`StreamEvent`]. Reconnect with `Last-Event-ID` (browsers'
/// `EventSource` does) to resume exactly after the last event received. Comment lines every 15 s
/// keep the connection open. The stream ends with an event `deleted` when the session is erased,
/// `lagged` when the client fell too far behind (reconnect to resume), or `shutdown`.
#[utoipa::path(get, operation_id = "streamSession", path = "/v1/sessions/{id}/stream", tag = "sessions",
    params(
        ("id" = uuid::Uuid, Path, description = "Session id (UUID v7)"),
        ("Last-Event-ID" = Option<u64>, Header, description = "The last version received; the stream resumes after it"),
        StreamQuery
    ),
    responses(
        (status = 200, description = "An SSE stream of `change` events (data: StreamEvent).",
            content_type = "text/event-stream", body = String),
        (status = 422, description = "`Last-Event-ID` or `after_version` is not a version, or `after_version` is ahead of the session; `field` names it. (A `Last-Event-ID` ahead of the session resumes from now.)",
            content_type = "application/problem+json", body = Problem),
        NotFoundError, ServerErrors
    ))]
pub async fn session_stream(
    State(state): State<AppState>,
    Path(id): Path<String>,
    headers: HeaderMap,
    ApiQuery(q): ApiQuery<StreamQuery>,
) -> Result<Response, ApiError> {
    let resume = resume_after(&headers, q.after_version.as_deref(), "after_version")?;
    open(&state, Follows::Session { id, previous: None }, resume).await
}

/// `GET /v1/interactions/{id}/stream` (documented with its handler in `super::interactions`):
/// the interaction's changes from after `resume`, through its shared reader.
pub(super) async fn interaction_stream(
    state: &AppState,
    id: String,
    resume: Resume<'_>,
) -> Result<Response, ApiError> {
    open(state, Follows::Interaction { id }, resume).await
}

/// Opens a stream of `follows`: a `--max-streams` slot, its topic's reader joined, then the
/// position to resume after (read after joining, so no change slips between the two).
async fn open(
    state: &AppState,
    follows: Follows,
    resume: Resume<'_>,
) -> Result<Response, ApiError> {
    let Ok(permit) = state.streams().clone().try_acquire_owned() else {
        return Ok(too_many_streams(state.config().max_streams));
    };
    let app = state.app();
    let (topic, filter) = match &follows {
        Follows::Session { id, .. } => (Topic::Session(id.clone()), None),
        Follows::Ward { filter } => (Topic::ward(filter), Some(filter.clone())),
        Follows::Interaction { id } => (Topic::Interaction(id.clone()), None),
    };
    let frames = state.hub().join(state, topic, filter).await?;
    let last = match &follows {
        Follows::Session { id, .. } => resume.point(app.get(id).await?.meta.version, "the session"),
        Follows::Ward { .. } => resume.point(app.last_seq().await?, "the log"),
        Follows::Interaction { id } => {
            resume.point(app.interaction_record(id).await?.version, "the interaction")
        }
    }?;
    Ok(Follower::new(state, follows, last, frames, permit).respond())
}

/// Where a client asked a stream to resume: after `Last-Event-ID` if sent, else after the
/// query's parameter.
pub(super) struct Resume<'a> {
    after: Option<i64>,
    /// Named by the query parameter `name` (not the header a browser resends by itself).
    asked: Option<&'a str>,
}

/// Reads where a stream resumes (see [`Resume`]); malformed values are 422s naming them.
pub(super) fn resume_after<'a>(
    headers: &HeaderMap,
    query: Option<&str>,
    name: &'a str,
) -> Result<Resume<'a>, Problem> {
    Ok(match headers.get("last-event-id") {
        Some(v) => Resume {
            after: version_bound(Some(v.to_str().unwrap_or("")), "Last-Event-ID")?,
            asked: None,
        },
        None => Resume {
            after: version_bound(query, name)?,
            asked: query.map(|_| name),
        },
    })
}

impl Resume<'_> {
    /// The position to resume after, given the log's `current` end (of `what`): without a
    /// position, now. A `Last-Event-ID` beyond the end comes from another history (a restored
    /// database): the stream resumes from now rather than wait for numbers it already passed; a
    /// query parameter beyond it is a mistake, a 422 naming it.
    pub(super) fn point(&self, current: i64, what: &str) -> Result<i64, Problem> {
        match (self.after, self.asked) {
            (None, _) => Ok(current),
            (Some(after), Some(name)) if after > current => Err(Problem::invalid(
                name,
                format!("{name} {after} is ahead of {what}, which is at {current}"),
            )),
            (Some(after), _) => Ok(after.min(current)),
        }
    }
}

pub(super) fn too_many_streams(max: usize) -> Response {
    let mut res = problem_response(
        &Problem::new(
            503,
            "too-many-streams",
            "Service unavailable",
            format!(
                "the server has {max} live streams open, its limit (--max-streams); retry later"
            ),
        )
        .with_limit("max_streams", max as u64),
    );
    res.headers_mut()
        .insert(header::RETRY_AFTER, HeaderValue::from_static("5"));
    res
}

/// The filters of `GET /v1/stream` (those of `GET /v1/sessions` that a change can be matched on)
/// and where to start.
#[derive(Debug, Deserialize, utoipa::IntoParams)]
#[serde(deny_unknown_fields)]
#[into_params(parameter_in = Query)]
pub struct WardQuery {
    /// Only sessions of this framework.
    pub framework: Option<String>,
    /// `key=value`: only sessions carrying this label with this value right before or right
    /// after the change (so the change that removes it is sent too). Repeat the parameter for
    /// several: all must match; at most 16.
    #[serde(default)]
    #[param(style = Form, explode, example = json!(["room=3B"]))]
    pub label: Vec<String>,
    /// Only changes whose decision has this status.
    #[param(value_type = Option<crate::mup::DecisionStatus>)]
    pub status: Option<String>,
    /// Only changes whose decision selected this option.
    pub selected: Option<String>,
    /// Send the log's entries after this sequence number first (default: the last one, i.e. only
    /// new changes). `Last-Event-ID` takes precedence.
    #[param(value_type = Option<u64>, minimum = 0)]
    pub after_seq: Option<String>,
}

/// Streams the accepted changes of every session matching the filters (a ward's tablet): one
/// SSE event `change` per change set (data: WardEvent) and one `erased` per erasure (data:
/// WardErasure), in the order the log took them; each `id` is the entry's number in the whole
/// log's sequence, durable across restarts. Reconnect with `Last-Event-ID` to resume exactly after
/// the last event received. Comment lines every 15 s keep the connection open. The stream ends
/// with `lagged` when the client fell too far behind (reconnect to resume) or `shutdown`.
#[utoipa::path(get, operation_id = "streamSessions", path = "/v1/stream", tag = "sessions",
    params(
        ("Last-Event-ID" = Option<u64>, Header, description = "The last sequence number received; the stream resumes after it"),
        WardQuery
    ),
    responses(
        (status = 200, description = "An SSE stream of `change` (data: WardEvent) and `erased` (data: WardErasure) events.",
            content_type = "text/event-stream", body = String),
        (status = 422, description = "A filter, `Last-Event-ID` or `after_seq` is malformed, or `after_seq` is ahead of the log; `field` names it. (A `Last-Event-ID` ahead of the log resumes from now.)",
            content_type = "application/problem+json", body = Problem),
        ServerErrors
    ))]
pub async fn ward_stream(
    State(state): State<AppState>,
    headers: HeaderMap,
    ApiQuery(q): ApiQuery<WardQuery>,
) -> Result<Response, ApiError> {
    let filter = LogFilter {
        framework: q.framework.clone(),
        labels: label_selectors(&q.label)?,
        status: status_filter(q.status.as_deref())?,
        selected: q.selected.clone(),
    };
    let resume = resume_after(&headers, q.after_seq.as_deref(), "after_seq")?;
    open(&state, Follows::Ward { filter }, resume).await
}

/// One SSE event as sent: `id` (when it has one), `event`, one `data` line (JSON has no newline).
fn sse_frame(event: &str, id: Option<i64>, data: &str) -> Bytes {
    let mut out = String::with_capacity(data.len() + event.len() + 32);
    if let Some(id) = id {
        out.push_str("id: ");
        out.push_str(&id.to_string());
        out.push('\n');
    }
    out.push_str("event: ");
    out.push_str(event);
    out.push_str("\ndata: ");
    out.push_str(data);
    out.push_str("\n\n");
    Bytes::from(out)
}

/// [`sse_frame`] of a serialisable value (an `error` event should it not serialise).
fn json_frame(event: &str, id: Option<i64>, data: &impl Serialize) -> Bytes {
    match serde_json::to_string(data) {
        Ok(json) => sse_frame(event, id, &json),
        Err(_) => sse_frame("error", None, "{}"),
    }
}

/// A session stream's `change` event; `linked`: it links its change explanation (its decision
/// differs from the previous event's sent, or that is unknown).
fn session_change(id: &str, event: &Event, line: String, linked: bool) -> Bytes {
    let view = EventView::new(event, line);
    let data = StreamEvent {
        session_id: id.to_string(),
        event: if linked { view.linked(id) } else { view },
    };
    json_frame("change", Some(event.version), &data)
}

/// An interaction stream's `change` event: its own log's entry as `GET .../events` lists it.
fn interaction_change(id: &str, event: &InteractionEvent) -> Bytes {
    let data = InteractionStreamEvent {
        interaction_id: id.to_string(),
        event: event_view(event),
    };
    json_frame("change", Some(event.version), &data)
}

/// A ward stream's `change` or `erased` event.
fn ward_event(entry: LogEntry, line: Option<String>) -> Bytes {
    match entry {
        LogEntry::Change {
            seq,
            session_id,
            framework,
            event,
        } => json_frame(
            "change",
            Some(seq),
            &WardEvent {
                seq,
                event: EventView::new(&event, line.unwrap_or_default()).linked(&session_id),
                session_id,
                framework,
            },
        ),
        LogEntry::Erased {
            seq,
            session_id,
            framework,
            at,
        } => json_frame(
            "erased",
            Some(seq),
            &WardErasure {
                seq,
                session_id,
                framework,
                time: at,
            },
        ),
    }
}

/// What a shared reader follows.
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub(super) enum Topic {
    /// One session's changes.
    Session(String),
    /// One interaction's own log.
    Interaction(String),
    /// The whole log through one filter (its canonical form: streams with the same filters in
    /// another order share the reader).
    Ward(String),
}

impl Topic {
    fn ward(filter: &LogFilter) -> Self {
        let mut labels = filter.labels.clone();
        labels.sort();
        labels.dedup();
        let canonical = serde_json::json!({
            "framework": filter.framework,
            "labels": labels,
            "status": filter.status,
            "selected": filter.selected,
        });
        Topic::Ward(canonical.to_string())
    }
}

/// What a shared reader broadcasts.
#[derive(Clone)]
enum Msg {
    Frame(Arc<Frame>),
    /// The stream ends with this event (`deleted`, `error`, `shutdown`); each follower renders it
    /// with its own position.
    End(&'static str),
}

/// One log entry, rendered once for every follower.
struct Frame {
    /// The session version (session streams) or the log's sequence number (ward streams).
    number: i64,
    /// The event as sent; a session stream's links its change explanation.
    linked: Bytes,
    /// Session streams: the same event without the link, and the decision it records (the link
    /// is sent when that differs from the follower's previous event's).
    unlinked: Option<(Bytes, Chose)>,
}

/// The shared readers of this server, one per topic followed.
#[derive(Default)]
pub struct Hub {
    topics: Mutex<HashMap<Topic, broadcast::Sender<Msg>>>,
}

impl Hub {
    fn topics(&self) -> std::sync::MutexGuard<'_, HashMap<Topic, broadcast::Sender<Msg>>> {
        self.topics.lock().unwrap_or_else(|e| e.into_inner())
    }

    /// Shared readers running now (for tests and the benchmark's accounting).
    pub fn readers(&self) -> usize {
        self.topics().len()
    }

    /// Follows `topic`: the frames of its reader from now on, starting the reader if none runs.
    /// A new reader subscribes to the live feed, then reads where the log ends, before anyone
    /// joins it (the guarantee in the module documentation rests on that order).
    async fn join(
        &self,
        state: &AppState,
        topic: Topic,
        filter: Option<LogFilter>,
    ) -> Result<broadcast::Receiver<Msg>, AppError> {
        if let Some(tx) = self.topics().get(&topic) {
            return Ok(tx.subscribe());
        }
        let notices = state.app().live().subscribe();
        let start = match &topic {
            Topic::Session(id) => state.app().get(id).await?.meta.version,
            Topic::Interaction(id) => state.app().interaction_record(id).await?.version,
            Topic::Ward(_) => state.app().last_seq().await?,
        };
        let mut topics = self.topics();
        if let Some(tx) = topics.get(&topic) {
            // Another stream started it meanwhile.
            return Ok(tx.subscribe());
        }
        let (tx, rx) = broadcast::channel(FANOUT_CAPACITY);
        topics.insert(topic.clone(), tx.clone());
        drop(topics);
        let reader = Reader {
            state: state.clone(),
            topic,
            filter: filter.unwrap_or_default(),
            tx,
            notices,
            last: start,
        };
        tokio::spawn(reader.run());
        Ok(rx)
    }

    /// Forgets `tx`'s topic when nobody follows it (under the lock [`Hub::join`] subscribes
    /// under, so no one joins a reader that is stopping); true when the reader should stop.
    fn leave_if_unfollowed(&self, topic: &Topic, tx: &broadcast::Sender<Msg>) -> bool {
        let mut topics = self.topics();
        if tx.receiver_count() > 0 {
            return false;
        }
        if topics.get(topic).is_some_and(|t| t.same_channel(tx)) {
            topics.remove(topic);
        }
        true
    }

    /// Forgets `tx`'s topic (its reader ends); later streams start a new reader.
    fn remove(&self, topic: &Topic, tx: &broadcast::Sender<Msg>) {
        let mut topics = self.topics();
        if topics.get(topic).is_some_and(|t| t.same_channel(tx)) {
            topics.remove(topic);
        }
    }
}

/// The task reading the log for every follower of one topic.
struct Reader {
    state: AppState,
    topic: Topic,
    filter: LogFilter,
    tx: broadcast::Sender<Msg>,
    notices: broadcast::Receiver<Notice>,
    /// The last version (session) or sequence number (ward) read.
    last: i64,
}

impl Reader {
    async fn run(mut self) {
        let mut stopping = self.state.stopping();
        loop {
            if let Some(why) = self.read().await {
                self.finish(why);
                return;
            }
            loop {
                let (topic, last) = (&self.topic, self.last);
                tokio::select! {
                    notice = self.notices.recv() => match notice {
                        Ok(n) if moves(topic, last, &n) => break,
                        Ok(_) => {}
                        // Notices were missed: the log says what moved.
                        Err(RecvError::Lagged(_)) => break,
                        Err(RecvError::Closed) => return self.finish("shutdown"),
                    },
                    _ = stopping.wait_for(|stop| *stop) => return self.finish("shutdown"),
                    () = tokio::time::sleep(UNFOLLOWED_CHECK) => {}
                }
                if self.state.hub().leave_if_unfollowed(&self.topic, &self.tx) {
                    return;
                }
            }
            // One read answers the notices queued meanwhile too.
            while !matches!(
                self.notices.try_recv(),
                Err(broadcast::error::TryRecvError::Empty | broadcast::error::TryRecvError::Closed)
            ) {}
        }
    }

    /// Broadcasts the end and forgets the topic.
    fn finish(&self, why: &'static str) {
        let _ = self.tx.send(Msg::End(why));
        self.state.hub().remove(&self.topic, &self.tx);
    }

    /// Reads and broadcasts every entry after `last`; `Some(why)` when the stream must end.
    async fn read(&mut self) -> Option<&'static str> {
        loop {
            match self.batch().await {
                Ok((frames, more)) => {
                    for frame in frames {
                        let _ = self.tx.send(Msg::Frame(Arc::new(frame)));
                    }
                    if !more {
                        return None;
                    }
                }
                // A session or interaction gone; a ward's log has no such end.
                Err(AppError::NotFound { .. }) if !matches!(self.topic, Topic::Ward(_)) => {
                    return Some("deleted");
                }
                Err(e) => {
                    tracing::error!(error = %super::error::error_chain(&e), "stream read failed");
                    return Some("error");
                }
            }
        }
    }

    /// The entries after `last` (one store round trip), rendered, with `last` moved past them,
    /// and whether more may follow.
    async fn batch(&mut self) -> Result<(Vec<Frame>, bool), AppError> {
        let app = self.state.app();
        let frames: Vec<Frame> = match &self.topic {
            Topic::Session(id) => {
                let window = EventWindow {
                    after: self.last,
                    before: None,
                    descending: false,
                };
                let events = app.described_events(id, window, BATCH).await?;
                let frames = events.into_iter().map(|(event, line)| Frame {
                    number: event.version,
                    linked: session_change(id, &event, line.clone(), true),
                    unlinked: Some((
                        session_change(id, &event, line, false),
                        outcome(&event.decision),
                    )),
                });
                frames.collect()
            }
            Topic::Interaction(id) => {
                let events = app.interaction_events(id, self.last, BATCH).await?;
                let frames = events.iter().map(|event| Frame {
                    number: event.version,
                    linked: interaction_change(id, event),
                    unlinked: None,
                });
                frames.collect()
            }
            Topic::Ward(_) => {
                // `last` moves to where the read ended, past entries the filter left out.
                let (entries, read) = app.described_log(self.last, &self.filter, BATCH).await?;
                let more = read > self.last;
                self.last = read;
                let frames = entries.into_iter().map(|(entry, line)| Frame {
                    number: entry.seq(),
                    linked: ward_event(entry, line),
                    unlinked: None,
                });
                return Ok((frames.collect(), more));
            }
        };
        let more = frames.len() >= BATCH as usize;
        self.last = frames.last().map_or(self.last, |f| f.number);
        Ok((frames, more))
    }
}

/// Whether a notice may move a reader of `topic` that read up to `last`.
fn moves(topic: &Topic, last: i64, n: &Notice) -> bool {
    match topic {
        Topic::Session(id) | Topic::Interaction(id) => *n.session_id == **id && n.version > last,
        Topic::Ward(_) => true,
    }
}

/// What a follower follows, with what its events depend on.
enum Follows {
    Session {
        id: String,
        /// What the last event sent decided (unknown before the first: its change is linked).
        previous: Option<Chose>,
    },
    Ward {
        filter: LogFilter,
    },
    Interaction {
        id: String,
    },
}

/// What a follower's wait ended with.
enum Got {
    Msg(Result<Msg, RecvError>),
    Stop,
    /// Nothing for a heartbeat interval.
    Quiet,
}

/// One open stream: its backlog read by itself, then its reader's frames.
struct Follower {
    state: AppState,
    follows: Follows,
    /// The last version (session) or sequence number (ward) sent or read past.
    last: i64,
    frames: broadcast::Receiver<Msg>,
    stopping: watch::Receiver<bool>,
    pending: VecDeque<Bytes>,
    /// Still reading its own backlog (up to the log's end).
    catching_up: bool,
    done: bool,
    _permit: OwnedSemaphorePermit,
}

impl Follower {
    fn new(
        state: &AppState,
        follows: Follows,
        last: i64,
        frames: broadcast::Receiver<Msg>,
        permit: OwnedSemaphorePermit,
    ) -> Self {
        Follower {
            state: state.clone(),
            follows,
            last,
            frames,
            stopping: state.stopping(),
            pending: VecDeque::new(),
            catching_up: true,
            done: false,
            _permit: permit,
        }
    }

    /// The SSE answer: the follower's frames, with heartbeats.
    fn respond(self) -> Response {
        let events = futures_util::stream::unfold(self, Follower::next);
        (
            [
                (header::CONTENT_TYPE, "text/event-stream"),
                (header::CACHE_CONTROL, "no-cache"),
            ],
            Body::from_stream(events),
        )
            .into_response()
    }

    async fn next(mut self) -> Option<(Result<Bytes, Infallible>, Self)> {
        loop {
            if let Some(bytes) = self.pending.pop_front() {
                return Some((Ok(bytes), self));
            }
            if self.done {
                return None;
            }
            if self.catching_up {
                self.catch_up().await;
                continue;
            }
            let got = tokio::select! {
                msg = self.frames.recv() => Got::Msg(msg),
                _ = self.stopping.wait_for(|stop| *stop) => Got::Stop,
                () = tokio::time::sleep(HEARTBEAT) => Got::Quiet,
            };
            match got {
                Got::Msg(Ok(Msg::Frame(frame))) if frame.number > self.last => {
                    self.last = frame.number;
                    let bytes = self.choose(&frame);
                    return Some((Ok(self.with_queued(bytes)), self));
                }
                // Sent already, from its own backlog read.
                Got::Msg(Ok(Msg::Frame(_))) => {}
                Got::Msg(Ok(Msg::End(why))) => self.end(why),
                Got::Msg(Err(RecvError::Lagged(_))) => self.end("lagged"),
                Got::Msg(Err(RecvError::Closed)) => self.end("error"),
                Got::Stop => self.end("shutdown"),
                Got::Quiet => return Some((Ok(Bytes::from_static(b":\n\n")), self)),
            }
        }
    }

    /// The frame's bytes for this follower (a session stream links a change whose decision
    /// differs from the one it sent last).
    fn choose(&mut self, frame: &Frame) -> Bytes {
        match (&mut self.follows, &frame.unlinked) {
            (Follows::Session { previous, .. }, Some((unlinked, now))) => {
                if previous.as_ref() != Some(now) {
                    *previous = Some(now.clone());
                    frame.linked.clone()
                } else {
                    unlinked.clone()
                }
            }
            _ => frame.linked.clone(),
        }
    }

    /// `first` and the frames already queued for this follower, as one chunk: a follower woken
    /// late (the server busy) writes its socket once, not once per frame. An end or a lag found
    /// here is queued after them.
    fn with_queued(&mut self, first: Bytes) -> Bytes {
        let mut chunk: Option<Vec<u8>> = None;
        loop {
            match self.frames.try_recv() {
                Ok(Msg::Frame(frame)) if frame.number > self.last => {
                    self.last = frame.number;
                    let bytes = self.choose(&frame);
                    chunk
                        .get_or_insert_with(|| first.to_vec())
                        .extend_from_slice(&bytes);
                }
                Ok(Msg::Frame(_)) => {}
                Ok(Msg::End(why)) => {
                    self.end(why);
                    break;
                }
                Err(broadcast::error::TryRecvError::Lagged(_)) => {
                    self.end("lagged");
                    break;
                }
                Err(_) => break,
            }
        }
        chunk.map_or(first, Bytes::from)
    }

    /// Reads one batch of the backlog after `last`; an empty one ends the catching up.
    async fn catch_up(&mut self) {
        let app = self.state.app();
        match &mut self.follows {
            Follows::Session { id, previous } => {
                let window = EventWindow {
                    after: self.last,
                    before: None,
                    descending: false,
                };
                match app.described_events(id, window, BATCH).await {
                    Ok(events) if events.is_empty() => self.catching_up = false,
                    Ok(events) => {
                        for (event, line) in events {
                            let now = outcome(&event.decision);
                            let changed = previous.as_ref() != Some(&now);
                            *previous = Some(now);
                            self.last = event.version;
                            self.pending
                                .push_back(session_change(id, &event, line, changed));
                        }
                    }
                    Err(AppError::NotFound { .. }) => self.end("deleted"),
                    Err(e) => {
                        tracing::error!(error = %super::error::error_chain(&e), "stream read failed");
                        self.end("error");
                    }
                }
            }
            Follows::Interaction { id } => match app.interaction_events(id, self.last, BATCH).await
            {
                Ok(events) if events.is_empty() => self.catching_up = false,
                Ok(events) => {
                    for event in events {
                        self.last = event.version;
                        self.pending.push_back(interaction_change(id, &event));
                    }
                }
                Err(AppError::NotFound { .. }) => self.end("deleted"),
                Err(e) => {
                    tracing::error!(error = %super::error::error_chain(&e), "stream read failed");
                    self.end("error");
                }
            },
            Follows::Ward { filter } => match app.described_log(self.last, filter, BATCH).await {
                Ok((entries, read)) if read > self.last => {
                    // `last` moves on at the read, since the entries go next (an entry of a
                    // session erased meanwhile is skipped, its erasure follows).
                    self.last = read;
                    self.pending
                        .extend(entries.into_iter().map(|(e, line)| ward_event(e, line)));
                }
                Ok(_) => self.catching_up = false,
                Err(e) => {
                    tracing::error!(error = %super::error::error_chain(&e), "stream read failed");
                    self.end("error");
                }
            },
        }
    }

    /// Queues the last event of the stream, saying why it ends and where to resume.
    fn end(&mut self, why: &str) {
        self.done = true;
        let data = match self.follows {
            Follows::Session { .. } | Follows::Interaction { .. } => {
                serde_json::json!({"reason": why, "last_version": self.last})
            }
            Follows::Ward { .. } => serde_json::json!({"reason": why, "last_seq": self.last}),
        };
        self.pending
            .push_back(sse_frame(why, None, &data.to_string()));
    }
}
