//! The erasure log: `GET /v1/erasures` lists the records `DELETE /v1/sessions/{id}` leaves
//! (which session went, of which framework, its label keys, who, when, how many events).

use axum::Json;
use axum::extract::State;
use serde::{Deserialize, Serialize};

use super::AppState;
use super::error::{ApiError, QueryErrors, ServerErrors};
use super::extract::{ApiQuery, decode_cursor, limit, page};
use crate::api::Problem;
use crate::app::store::ErasureRecord;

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

/// `?limit=&cursor=`.
#[derive(Debug, Deserialize, utoipa::IntoParams)]
#[serde(deny_unknown_fields)]
#[into_params(parameter_in = Query)]
pub struct ErasureQuery {
    /// Items per page: default 100, larger than 1000 clamped to 1000.
    #[param(value_type = Option<u128>, minimum = 1)]
    pub limit: Option<String>,
    /// The `next` of the previous page.
    pub cursor: Option<String>,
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

/// Erased sessions, newest first: the audit trail of erasures (kept when the session's data is
/// gone; docs/GUIDE.md "Audit trail, past decisions and retention").
#[utoipa::path(get, operation_id = "listErasures", path = "/v1/erasures", tag = "sessions",
    params(ErasureQuery),
    responses((status = 200, description = "A page of erasure records.", body = ErasureList), QueryErrors, ServerErrors))]
pub async fn list(
    State(state): State<AppState>,
    ApiQuery(q): ApiQuery<ErasureQuery>,
) -> Result<Json<ErasureList>, ApiError> {
    let n = limit(q.limit.as_deref())?;
    let before = match q.cursor.as_deref() {
        None => None,
        Some(c) => Some(
            decode_cursor('x', c)?
                .parse::<i64>()
                .map_err(|_| Problem::invalid("cursor", "cursor is not one this list returned"))?,
        ),
    };
    let records = state.app().erasures(before, n + 1).await?;
    let (records, next) = page(records, n, 'x', |r| r.seq.to_string());
    let items = records.into_iter().map(ErasureView::from).collect();
    Ok(Json(ErasureList { items, next }))
}
