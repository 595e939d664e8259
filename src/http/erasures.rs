//! The erasure log: `GET /v1/erasures` lists the records `DELETE /v1/sessions/{id}` leaves
//! (which session went, of which framework, its label keys, who, when, how many events).

use crate::api::views::erasures::{ErasureList, ErasureView};
use axum::Json;
use axum::extract::State;
use serde::Deserialize;

use super::AppState;
use super::error::{ApiError, QueryErrors, ServerErrors};
use super::extract::{ApiQuery, decode_cursor, limit, page};
use crate::api::Problem;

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
