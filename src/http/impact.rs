//! `POST /v1/frameworks/{id}/impact`: which stored decisions a framework revision would change,
//! and how many patterns of its observations. Extract, parse, call `app::impact`, view.

use std::sync::Arc;

use axum::Json;
use axum::extract::{Path, State};
use serde::Deserialize;

use super::AppState;
use super::common::label_selectors;
use super::error::{ApiError, JsonBodyErrors, NotFoundError, ServerErrors};
use super::extract::{
    ApiJson, ApiQuery, decode_cursor, encode_cursor, filter_fingerprint, foreign_cursor, limit,
};
use crate::api::Problem;
use crate::api::change::explain_what_if;
use crate::api::impact::{Compare, ImpactRequest, ImpactView};
use crate::app::AppError;
use crate::app::impact::ImpactQuery as Query;
use crate::app::session::Template;
use crate::app::store::{ListCursor, SessionFilter};

/// `?label=&limit=&cursor=`: which stored sessions, a page at a time.
#[derive(Debug, Deserialize, utoipa::IntoParams)]
#[serde(deny_unknown_fields)]
#[into_params(parameter_in = Query)]
pub struct ImpactQuery {
    /// `key=value`: only sessions carrying this label with this value, as `GET /v1/sessions`
    /// takes it (repeat for several; all must match; at most 16).
    #[serde(default)]
    #[param(style = Form, explode, example = json!(["room=3B"]))]
    pub label: Vec<String>,
    /// Sessions per page: default 100, larger than 1000 clamped to 1000.
    #[param(value_type = Option<u128>, minimum = 1)]
    pub limit: Option<String>,
    /// The `next` of the previous page, with the same body and filters (another's is a 422).
    pub cursor: Option<String>,
}

/// Over the stored sessions of framework `id` on revision `from` (newest first, a page at a
/// time, optionally only those with the given labels): each one's decision now and carried onto
/// `to` (or the candidate), whether it changes and, when it does, the change explanation and
/// its sentence; sessions whose state cannot be carried are listed with the problem a migration
/// would answer. The first page also compares every activation pattern of the observations on
/// both revisions (unless `patterns` is false). Nothing is written.
#[utoipa::path(post, operation_id = "frameworkImpact", path = "/v1/frameworks/{id}/impact", tag = "frameworks",
    params(("id" = String, Path, description = "Framework id"), ImpactQuery),
    request_body = ImpactRequest,
    responses(
        (status = 200, description = "The impact on a page of sessions and, on the first page, on every pattern.", body = ImpactView),
        NotFoundError, JsonBodyErrors, ServerErrors
    ))]
pub async fn impact(
    State(state): State<AppState>,
    Path(id): Path<String>,
    ApiQuery(q): ApiQuery<ImpactQuery>,
    ApiJson(req): ApiJson<ImpactRequest>,
) -> Result<Json<ImpactView>, ApiError> {
    if let Some(spec) = &req.candidate {
        state
            .config()
            .limits
            .check_framework(spec)
            .map_err(|mut r| {
                r.field = r.field.map(|f| format!("candidate.{f}"));
                r
            })?;
    }
    let compare = req.compare(&id)?;
    let labels = label_selectors(&q.label)?;
    let n = limit(q.limit.as_deref())?;
    let app = state.app();
    let latest = app
        .frameworks()
        .template(&id)
        .await?
        .ok_or_else(|| AppError::NotFound {
            what: "framework",
            id: id.clone(),
        })?;
    let (from, to, revisions) = match compare {
        // A candidate is what the next revision would be.
        Compare::Candidate(t) => {
            let next = t.at_revision(latest.revision + 1);
            let from = wire_revision(latest.revision);
            (latest, Arc::new(next), (from, None))
        }
        Compare::Revisions { from, to: to_n } => (
            revision(app, &id, from, "from").await?,
            revision(app, &id, to_n, "to").await?,
            (from, Some(to_n)),
        ),
    };
    let scope = filter_fingerprint(&serde_json::json!([id, labels, revisions.0, revisions.1]));
    let after = q
        .cursor
        .as_deref()
        .map(|c| cursor_position(c, &scope))
        .transpose()?;
    let first_page = after.is_none();
    let query = Query {
        from,
        to,
        filter: SessionFilter {
            labels,
            ..SessionFilter::default()
        },
        after,
        limit: n,
        patterns: req.patterns() && first_page,
    };
    let impact = app.impact(query, explain_what_if).await?;
    let next = impact
        .next
        .map(|(key, sid)| encode_cursor('i', &format!("{scope}.{key}.{sid}")));
    Ok(Json(ImpactView::new(
        &id,
        revisions,
        impact.sessions,
        impact.patterns.as_ref(),
        next,
    )))
}

/// A stored revision number as the wire writes it (revisions count from 1).
fn wire_revision(n: i64) -> u64 {
    u64::try_from(n).unwrap_or(0)
}

/// Revision `n` of framework `id`; 422 naming `field` when the framework has no such revision.
async fn revision(
    app: &crate::app::Service,
    id: &str,
    n: u64,
    field: &str,
) -> Result<Arc<Template>, ApiError> {
    let missing = || Problem::invalid(field, format!("framework {id:?} has no revision {n}"));
    let n_stored = i64::try_from(n).map_err(|_| missing())?;
    match app.frameworks().template_at(id, n_stored).await {
        Ok(t) => Ok(t),
        Err(AppError::MissingFramework(_) | AppError::NotFound { .. }) => Err(missing().into()),
        Err(e) => Err(e.into()),
    }
}

/// The `(key, id)` after which a page starts, from a cursor this request's scope made.
fn cursor_position(cursor: &str, scope: &str) -> Result<ListCursor, Problem> {
    let invalid = || Problem::invalid("cursor", "cursor is not one this report returned");
    let pos = decode_cursor('i', cursor)?;
    let mut parts = pos.splitn(3, '.');
    let (Some(found), Some(key), Some(sid)) = (parts.next(), parts.next(), parts.next()) else {
        return Err(invalid());
    };
    if found != scope {
        return Err(foreign_cursor());
    }
    let key = key.parse::<i64>().map_err(|_| invalid())?;
    Ok((key, sid.to_string()))
}
