//! Views of stream: the response shapes of its routes.

use crate::api::session::EventView;
use serde::{Deserialize, Serialize};

/// One SSE `change` event's data: the event as the event log lists it, with its session.
#[derive(Clone, Debug, Serialize, Deserialize, utoipa::ToSchema)]
pub struct StreamEvent {
    pub session_id: String,
    #[serde(flatten)]
    pub event: EventView,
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
