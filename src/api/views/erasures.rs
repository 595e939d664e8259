//! Views of erasures: the response shapes of its routes.

use crate::app::store::ErasureRecord;
use serde::{Deserialize, Serialize};

/// One erased session.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
pub struct ErasureView {
    /// The erased session's id.
    #[schema(format = Uuid)]
    pub session_id: String,
    pub framework: String,
    /// The keys of the session's labels (never their values).
    pub label_keys: Vec<String>,
    /// How many events were erased with the session.
    pub events: i64,
    /// Who erased it: the API key's name, or the `actor` the request named.
    #[schema(required = true)]
    pub actor: Option<String>,
    /// With API keys on, the `actor` the request named.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(nullable = false)]
    pub on_behalf_of: Option<String>,
    /// RFC 3339, UTC.
    #[schema(format = DateTime)]
    pub erased_at: String,
    /// The interaction the session was a feature of, when it was erased with it
    /// (`DELETE /v1/interactions/{id}`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(nullable = false, format = Uuid)]
    pub interaction: Option<String>,
}

/// A page of erasure records, newest first.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
pub struct ErasureList {
    pub items: Vec<ErasureView>,
    /// Cursor of the next page; null on the last.
    #[schema(required = true)]
    pub next: Option<String>,
}

impl From<ErasureRecord> for ErasureView {
    fn from(r: ErasureRecord) -> Self {
        ErasureView {
            session_id: r.session_id,
            framework: r.framework,
            label_keys: r.label_keys,
            events: r.events,
            actor: r.by.actor,
            on_behalf_of: r.by.on_behalf_of,
            erased_at: r.by.at,
            interaction: r.interaction,
        }
    }
}
