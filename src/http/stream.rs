//! `GET /v1/sessions/{id}/stream`: a session's accepted changes as Server-Sent Events.
//!
//! A stream reads the event log from the last version it sent whenever the live feed
//! (`app::live`) says the session moved, so it can neither miss nor repeat an event, and resuming
//! with `Last-Event-ID` is the same read. It subscribes before its first read, so a change accepted
//! between the two is seen. Streams are bounded (`--max-streams`), end when the server starts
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
use crate::app::AppError;
use crate::app::live::Notice;
use crate::app::store::EventWindow;
use crate::service::Problem;
use crate::service::session::EventView;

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
        (status = 422, description = "`Last-Event-ID` or `after_version` is not a version; `field` names it.",
            content_type = "application/problem+json", body = Problem),
        NotFoundError, ServerErrors
    ))]
pub async fn session_stream(
    State(state): State<AppState>,
    Path(id): Path<String>,
    headers: HeaderMap,
    ApiQuery(q): ApiQuery<StreamQuery>,
) -> Result<Response, ApiError> {
    let resume = match headers.get("last-event-id") {
        Some(v) => version_bound(Some(v.to_str().unwrap_or("")), "Last-Event-ID")?,
        None => version_bound(q.after_version.as_deref(), "after_version")?,
    };
    let Ok(permit) = state.streams().clone().try_acquire_owned() else {
        return Ok(too_many_streams(state.config().max_streams));
    };
    // Subscribe before reading anything, so no change slips between the read and the wait.
    let notices = state.app().live().subscribe();
    let current = state.app().get(&id).await?.meta.version;
    let tail = Tail {
        last: resume.unwrap_or(current),
        state: state.clone(),
        id,
        notices,
        stopping: state.stopping(),
        pending: VecDeque::new(),
        done: false,
        _permit: permit,
    };
    let events = futures_util::stream::unfold(tail, Tail::next);
    Ok(axum::response::sse::Sse::new(events)
        .keep_alive(KeepAlive::new().interval(HEARTBEAT))
        .into_response())
}

fn too_many_streams(max: usize) -> Response {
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
    notices: broadcast::Receiver<Notice>,
    stopping: watch::Receiver<bool>,
    pending: VecDeque<(crate::app::session::Event, String)>,
    done: bool,
    _permit: OwnedSemaphorePermit,
}

type Item = Result<Sse, Infallible>;

impl Tail {
    async fn next(mut self) -> Option<(Item, Self)> {
        loop {
            if self.done {
                return None;
            }
            if let Some((event, line)) = self.pending.pop_front() {
                self.last = event.version;
                return Some((Ok(self.change(&event, line)), self));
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
            let ending = loop {
                tokio::select! {
                    notice = self.notices.recv() => match notice {
                        Ok(n) if *n.session_id == *self.id && n.version > self.last => break None,
                        Ok(_) => {}
                        Err(RecvError::Lagged(_)) => break Some("lagged"),
                        Err(RecvError::Closed) => return None,
                    },
                    _ = self.stopping.wait_for(|stop| *stop) => break Some("shutdown"),
                }
            };
            if let Some(why) = ending {
                return Some(self.end(why));
            }
        }
    }

    fn change(&self, event: &crate::app::session::Event, line: String) -> Sse {
        let data = StreamEvent {
            session_id: self.id.clone(),
            event: EventView::new(event, line),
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
