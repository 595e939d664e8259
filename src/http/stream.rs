//! Accepted changes as Server-Sent Events: `GET /v1/sessions/{id}/stream` for one session (SSE
//! `id` = its version), `GET /v1/stream` for every session matching the list's filters (a ward's
//! tablet; SSE `id` = the whole log's sequence number).
//!
//! A stream reads the log from the last entry it sent whenever the live feed (`app::live`) says
//! something moved, so it can neither miss nor repeat an entry, and resuming with `Last-Event-ID`
//! is the same read. It subscribes before its first read, so a change accepted between the two is
//! seen. Streams are bounded (`--max-streams`, both kinds together), end when the server starts
//! shutting down, and end (with a `lagged` event) when their client falls too far behind.

use std::collections::VecDeque;
use std::convert::Infallible;
use std::time::Duration;

use axum::extract::{Path, State};
use axum::http::{HeaderMap, HeaderValue, header};
use axum::response::sse::{Event as Sse, KeepAlive};
use axum::response::{IntoResponse, Response};
use serde::{Deserialize, Serialize};
use tokio::sync::broadcast::error::RecvError;
use tokio::sync::{OwnedSemaphorePermit, broadcast, watch};

use super::AppState;
use super::error::{ApiError, NotFoundError, ServerErrors, problem_response};
use super::extract::{ApiQuery, version_bound};
use super::sessions::{label_selectors, status_filter};
use crate::api::Problem;
use crate::api::session::EventView;
use crate::app::AppError;
use crate::app::live::Notice;
use crate::app::store::{EventWindow, LogEntry, LogFilter};

/// Events read from the log per store round trip.
const BATCH: u32 = 100;
/// Comment lines that keep idle streams open through proxies.
const HEARTBEAT: Duration = Duration::from_secs(15);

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

/// One SSE `change` event's data: the event as the event log lists it, with its session.
#[derive(Clone, Debug, Serialize, Deserialize, utoipa::ToSchema)]
pub struct StreamEvent {
    pub session_id: String,
    #[serde(flatten)]
    pub event: EventView,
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
    let Ok(permit) = state.streams().clone().try_acquire_owned() else {
        return Ok(too_many_streams(state.config().max_streams));
    };
    // Subscribe before reading anything, so no change slips between the read and the wait.
    let wait = Waiter::subscribe(&state);
    let current = state.app().get(&id).await?.meta.version;
    let tail = Tail {
        last: resume.point(current, "the session")?,
        state: state.clone(),
        id,
        wait,
        pending: VecDeque::new(),
        previous: None,
        done: false,
        _permit: permit,
    };
    Ok(respond(futures_util::stream::unfold(tail, Tail::next)))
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

/// The SSE answer, with heartbeats.
pub(super) fn respond(events: impl futures_util::Stream<Item = Item> + Send + 'static) -> Response {
    axum::response::sse::Sse::new(events)
        .keep_alive(KeepAlive::new().interval(HEARTBEAT))
        .into_response()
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

/// A stream's position: the last version sent, and events read but not sent yet.
struct Tail {
    state: AppState,
    id: String,
    last: i64,
    wait: Waiter,
    pending: VecDeque<(crate::app::session::Event, String)>,
    /// What the last event sent decided (unknown before the first: its change is linked).
    previous: Option<super::sessions::Chose>,
    done: bool,
    _permit: OwnedSemaphorePermit,
}

pub(super) type Item = Result<Sse, Infallible>;

impl Tail {
    async fn next(mut self) -> Option<(Item, Self)> {
        loop {
            if self.done {
                return None;
            }
            if let Some((event, line)) = self.pending.pop_front() {
                self.last = event.version;
                let now = super::sessions::outcome(&event.decision);
                let changed = self.previous.as_ref() != Some(&now);
                self.previous = Some(now);
                return Some((Ok(self.change(&event, line, changed)), self));
            }
            let window = EventWindow {
                after: self.last,
                before: None,
                descending: false,
            };
            match self
                .state
                .app()
                .described_events(&self.id, window, BATCH)
                .await
            {
                Ok(events) if !events.is_empty() => {
                    self.pending.extend(events);
                    continue;
                }
                Ok(_) => {}
                Err(AppError::NotFound { .. }) => return Some(self.end("deleted")),
                Err(e) => {
                    tracing::error!(error = %super::error::error_chain(&e), "stream read failed");
                    return Some(self.end("error"));
                }
            }
            // Up to date: wait until this session moves past `last`.
            let (id, last) = (self.id.clone(), self.last);
            let woken = self
                .wait
                .until(|n| *n.session_id == *id && n.version > last)
                .await;
            match woken {
                Wake::Read => {}
                Wake::End(why) => return Some(self.end(why)),
                Wake::Closed => return None,
            }
        }
    }

    /// The SSE event of a change; `changed`: its decision differs from the previous event's (or
    /// that is unknown), so it links its change explanation.
    fn change(&self, event: &crate::app::session::Event, line: String, changed: bool) -> Sse {
        let view = EventView::new(event, line);
        let data = StreamEvent {
            session_id: self.id.clone(),
            event: if changed { view.linked(&self.id) } else { view },
        };
        let sse = Sse::default().id(event.version.to_string()).event("change");
        match sse.json_data(&data) {
            Ok(sse) => sse,
            Err(_) => Sse::default().event("error").data("{}"),
        }
    }

    /// The last event of a stream, saying why it ends and where to resume.
    fn end(mut self, why: &str) -> (Item, Self) {
        self.done = true;
        let data = serde_json::json!({"reason": why, "last_version": self.last}).to_string();
        (Ok(Sse::default().event(why).data(data)), self)
    }
}

/// Why a stream's wait ended.
pub(super) enum Wake {
    /// Something it follows moved: read the log.
    Read,
    /// End the stream with this event (`lagged`, `shutdown`).
    End(&'static str),
    /// The feed is gone (the service is being dropped).
    Closed,
}

/// A stream's wait for the live feed or the shutdown.
pub(super) struct Waiter {
    notices: broadcast::Receiver<Notice>,
    stopping: watch::Receiver<bool>,
}

impl Waiter {
    /// Notices from now on, and the shutdown.
    pub(super) fn subscribe(state: &AppState) -> Self {
        Waiter {
            notices: state.app().live().subscribe(),
            stopping: state.stopping(),
        }
    }

    /// Waits for a notice that `moves` the stream, then takes the notices already queued as well
    /// (one read answers them all), or for the shutdown. Falling [`crate::app::live::CAPACITY`]
    /// notices behind means the client does not read: the stream ends rather than buffer.
    pub(super) async fn until(&mut self, moves: impl Fn(&Notice) -> bool) -> Wake {
        loop {
            tokio::select! {
                notice = self.notices.recv() => match notice {
                    Ok(n) if moves(&n) => break,
                    Ok(_) => {}
                    Err(RecvError::Lagged(_)) => return Wake::End("lagged"),
                    Err(RecvError::Closed) => return Wake::Closed,
                },
                _ = self.stopping.wait_for(|stop| *stop) => return Wake::End("shutdown"),
            }
        }
        loop {
            match self.notices.try_recv() {
                Ok(_) => {}
                Err(broadcast::error::TryRecvError::Lagged(_)) => return Wake::End("lagged"),
                Err(_) => return Wake::Read,
            }
        }
    }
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

/// One `change` event of `GET /v1/stream`: the event as the session's event log lists it, with
/// its session, framework and place in the whole log.
#[derive(Clone, Debug, Serialize, Deserialize, utoipa::ToSchema)]
pub struct WardEvent {
    /// Its number in the whole log's sequence (also the SSE `id`).
    pub seq: i64,
    pub session_id: String,
    pub framework: String,
    #[serde(flatten)]
    pub event: EventView,
}

/// One `erased` event of `GET /v1/stream`: a session was erased with its log (see
/// `GET /v1/erasures`). Sent to every stream of its framework whatever the other filters, since
/// the erased session's labels and decision are gone with it.
#[derive(Clone, Debug, Serialize, Deserialize, utoipa::ToSchema)]
pub struct WardErasure {
    pub seq: i64,
    pub session_id: String,
    pub framework: String,
    /// When it was erased (RFC 3339).
    #[schema(format = DateTime)]
    pub time: String,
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
    let Ok(permit) = state.streams().clone().try_acquire_owned() else {
        return Ok(too_many_streams(state.config().max_streams));
    };
    let wait = Waiter::subscribe(&state);
    let last = resume.point(state.app().last_seq().await?, "the log")?;
    let tail = WardTail {
        state: state.clone(),
        filter,
        last,
        wait,
        pending: VecDeque::new(),
        done: false,
        _permit: permit,
    };
    Ok(respond(futures_util::stream::unfold(tail, WardTail::next)))
}

/// A ward stream's position: the last sequence number read, and entries read but not sent yet.
struct WardTail {
    state: AppState,
    filter: LogFilter,
    last: i64,
    wait: Waiter,
    pending: VecDeque<(LogEntry, Option<String>)>,
    done: bool,
    _permit: OwnedSemaphorePermit,
}

impl WardTail {
    async fn next(mut self) -> Option<(Item, Self)> {
        loop {
            if self.done {
                return None;
            }
            if let Some((entry, line)) = self.pending.pop_front() {
                return Some((Ok(ward_event(entry, line)), self));
            }
            match self
                .state
                .app()
                .described_log(self.last, &self.filter, BATCH)
                .await
            {
                Ok((entries, read)) if read > self.last => {
                    // Sent in order; `last` moves on at the read, since the entries go next
                    // (an entry of a session erased meanwhile is skipped, its erasure follows).
                    self.last = read;
                    self.pending.extend(entries);
                    continue;
                }
                Ok(_) => {}
                Err(e) => {
                    tracing::error!(error = %super::error::error_chain(&e), "stream read failed");
                    return Some(self.end("error"));
                }
            }
            match self.wait.until(|_| true).await {
                Wake::Read => {}
                Wake::End(why) => return Some(self.end(why)),
                Wake::Closed => return None,
            }
        }
    }

    /// The last event of a stream, saying why it ends and where to resume.
    fn end(mut self, why: &str) -> (Item, Self) {
        self.done = true;
        let data = serde_json::json!({"reason": why, "last_seq": self.last}).to_string();
        (Ok(Sse::default().event(why).data(data)), self)
    }
}

fn ward_event(entry: LogEntry, line: Option<String>) -> Sse {
    let seq = entry.seq();
    let sse = match entry {
        LogEntry::Change {
            seq,
            session_id,
            framework,
            event,
        } => Sse::default().event("change").json_data(WardEvent {
            seq,
            event: EventView::new(&event, line.unwrap_or_default()).linked(&session_id),
            session_id,
            framework,
        }),
        LogEntry::Erased {
            seq,
            session_id,
            framework,
            at,
        } => Sse::default().event("erased").json_data(WardErasure {
            seq,
            session_id,
            framework,
            time: at,
        }),
    };
    match sse {
        Ok(sse) => sse.id(seq.to_string()),
        Err(_) => Sse::default().event("error").data("{}"),
    }
}
