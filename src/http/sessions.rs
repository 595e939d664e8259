//! Sessions: create, list, get, PATCH change sets (with `ETag`/`If-Match`), delete, the current
//! decision (optionally explained) and the event log. Each handler extracts, calls the session
//! service (`app::sessions`) and maps the result to a status, headers and a body.

use super::common::{
    acting, explain_level, if_match, label_selectors, name, outcome, session_headers, status_filter,
};
use crate::api::views::sessions::{DecisionView, EventList, SessionList, SessionSummary};
use std::collections::BTreeMap;

use axum::body::Bytes;
use axum::extract::{Path, State};
use axum::http::{HeaderMap, HeaderName, HeaderValue, StatusCode, header};
use axum::response::{IntoResponse, Response};
use axum::{Extension, Json};
use serde::Deserialize;

use super::AppState;
use super::auth::Principal;
use super::error::{
    ApiError, ConditionalBodyErrors, FeatureChangeErrors, FeatureDeleteConflict, IdempotencyErrors,
    JsonBodyErrors, NotFoundError, PreconditionError, QueryErrors, ServerErrors,
};
use super::extract::{
    ApiJsonBytes, ApiQuery, decode_cursor, encode_cursor, filter_fingerprint, flag, foreign_cursor,
    limit, not_modified, page, version_bound,
};
use super::idempotency::{self, IdempotencyKeyHeader, start_session, write};
use crate::api::Problem;
use crate::api::picture::plain_summary;
use crate::api::session::{ChangeSet, CreateSession, EventView, SessionView};
use crate::api::unknowns::extras;
use crate::api::wire::Explanation;
use crate::app::Rejection;
use crate::app::session::Session;
use crate::app::sessions::Precondition;
use crate::app::store::{EventWindow, ListCursor, ListOrder, SessionFilter};
use crate::app::{Committing, DecisionResult, Entry, Explain, Outcome};
use crate::explain::cost as units;
use crate::mup::DecisionStatus;
use std::sync::Arc;

/// The header repeating the decision's `decision_id`.
pub const X_DECISION_ID: HeaderName = HeaderName::from_static("x-decision-id");

/// The order of `GET /v1/sessions`, newest first.
#[derive(Clone, Copy, Debug, Deserialize, utoipa::ToSchema)]
#[serde(rename_all = "snake_case")]
pub enum SessionOrder {
    /// By creation time.
    Created,
    /// By the time of the latest change.
    Updated,
}

/// What `include` adds to each list item.
#[derive(Clone, Copy, Debug, Deserialize, utoipa::ToSchema)]
#[serde(rename_all = "snake_case")]
pub enum SessionInclude {
    /// The decision's summary sentence.
    Summary,
}

/// The filters, order and page of `GET /v1/sessions`; every filter given must hold.
#[derive(Debug, Deserialize, utoipa::IntoParams)]
#[serde(deny_unknown_fields)]
#[into_params(parameter_in = Query)]
pub struct SessionQuery {
    /// Only sessions of this framework.
    pub framework: Option<String>,
    /// With `framework`: only sessions running on this revision of it (e.g. those not yet
    /// migrated).
    #[param(value_type = Option<u64>, minimum = 1)]
    pub framework_revision: Option<String>,
    /// `key=value`: only sessions carrying this label with this value. Repeat the parameter for
    /// several (`label=room=3B&label=robot=tiago-2`): all must match; at most 16.
    #[serde(default)]
    #[param(style = Form, explode, example = json!(["room=3B"]))]
    pub label: Vec<String>,
    /// Only sessions whose current decision has this status.
    #[param(value_type = Option<DecisionStatus>)]
    pub status: Option<String>,
    /// Only sessions whose current decision selected this option.
    pub selected: Option<String>,
    /// Only sessions changed strictly after this instant (RFC 3339; millisecond precision).
    #[param(value_type = Option<String>, format = DateTime)]
    pub updated_after: Option<String>,
    /// Only sessions changed strictly before this instant (RFC 3339; millisecond precision).
    #[param(value_type = Option<String>, format = DateTime)]
    pub updated_before: Option<String>,
    /// `created` (default) or `updated`: newest first by creation or by latest change, ties by id.
    #[param(value_type = Option<SessionOrder>, inline)]
    pub order: Option<String>,
    /// `summary` adds each decision's summary sentence (computed once per session version).
    #[param(value_type = Option<SessionInclude>, inline)]
    pub include: Option<String>,
    /// Items per page: default 100, larger than 1000 clamped to 1000.
    #[param(value_type = Option<u128>, minimum = 1)]
    pub limit: Option<String>,
    /// The `next` of the previous page, with the same filters and order (another's is a 422).
    pub cursor: Option<String>,
}

/// Most `label` selectors of one list request.
pub const MAX_LABEL_SELECTORS: usize = 16;

impl SessionQuery {
    /// The store's filter, each parameter checked (422 naming it).
    fn filter(&self) -> Result<SessionFilter, Problem> {
        let labels = label_selectors(&self.label)?;
        let status = status_filter(self.status.as_deref())?;
        let order = match self.order.as_deref() {
            None | Some("created") => ListOrder::Created,
            Some("updated") => ListOrder::Updated,
            Some(other) => {
                return Err(Problem::invalid(
                    "order",
                    format!("order is created or updated, not {other:?}"),
                ));
            }
        };
        let framework_revision = match self.framework_revision.as_deref() {
            None => None,
            Some(_) if self.framework.is_none() => {
                return Err(Problem::invalid(
                    "framework_revision",
                    "framework_revision needs framework: revisions are numbered per framework",
                ));
            }
            Some(raw) => Some(raw.parse::<i64>().ok().filter(|&n| n >= 1).ok_or_else(|| {
                Problem::invalid(
                    "framework_revision",
                    format!("framework_revision is a whole number from 1, not {raw:?}"),
                )
            })?),
        };
        Ok(SessionFilter {
            framework: self.framework.clone(),
            framework_revision,
            labels,
            status,
            selected: self.selected.clone(),
            updated_after_ms: instant(self.updated_after.as_deref(), "updated_after")?,
            updated_before_ms: instant(self.updated_before.as_deref(), "updated_before")?,
            order,
        })
    }

    fn summary(&self) -> Result<bool, Problem> {
        match self.include.as_deref() {
            None | Some("") => Ok(false),
            Some("summary") => Ok(true),
            Some(other) => Err(Problem::invalid(
                "include",
                format!("include takes summary, not {other:?}"),
            )),
        }
    }
}

/// An RFC 3339 instant as milliseconds since the epoch.
fn instant(raw: Option<&str>, field: &str) -> Result<Option<i64>, Problem> {
    let Some(raw) = raw else { return Ok(None) };
    let t = time::OffsetDateTime::parse(raw, &time::format_description::well_known::Rfc3339)
        .map_err(|e| {
            Problem::invalid(
                field,
                format!("{field} must be an RFC 3339 date-time such as 2026-12-15T09:30:00Z ({e})"),
            )
        })?;
    Ok(Some(
        i64::try_from(t.unix_timestamp_nanos().div_euclid(1_000_000)).unwrap_or(i64::MAX),
    ))
}

/// What a list cursor is bound to: the order and a fingerprint of the filter, so a cursor is
/// only ever read by the list that made it (positions of another order or filter mean nothing).
/// `None` for the lists 0.1.0 had (by creation, at most a framework): their cursors stay the
/// `created_ms.id` of 0.1.0, so cursors that clients hold keep working across the upgrade.
fn cursor_scope(filter: &SessionFilter) -> Option<String> {
    let legacy = SessionFilter {
        framework: filter.framework.clone(),
        ..SessionFilter::default()
    };
    if *filter == legacy {
        return None;
    }
    let mut canonical = serde_json::json!([
        filter.framework,
        filter.labels,
        // As the store names them, so cursors made before keep their scope.
        filter.status.map(|s| match s {
            DecisionStatus::Resolved => "resolved",
            DecisionStatus::Tie => "tie",
        }),
        filter.selected,
        filter.updated_after_ms,
        filter.updated_before_ms,
    ]);
    // Appended only when given, so cursors made before it keep their scope.
    if let (Some(r), Some(list)) = (filter.framework_revision, canonical.as_array_mut()) {
        list.push(serde_json::json!({ "framework_revision": r }));
    }
    let order = match filter.order {
        ListOrder::Created => 'c',
        ListOrder::Updated => 'u',
    };
    Some(format!("{order}{}", filter_fingerprint(&canonical)))
}

/// The position in a list cursor: `(key, id)` after the scope check.
fn cursor_position(cursor: &str, scope: Option<&str>) -> Result<ListCursor, Problem> {
    let invalid = || Problem::invalid("cursor", "cursor is not one this list returned");
    let pos = decode_cursor('s', cursor)?;
    let parts: Vec<&str> = pos.splitn(3, '.').collect();
    let (found, ms, id) = match parts[..] {
        [ms, id] => (None, ms, id),
        [s, ms, id] => (Some(s), ms, id),
        _ => return Err(invalid()),
    };
    if found != scope {
        return Err(foreign_cursor());
    }
    let ms = ms.parse::<i64>().map_err(|_| invalid())?;
    Ok((ms, id.to_string()))
}

/// `?order=&after_version=&before_version=&limit=&cursor=` of the event log.
#[derive(Debug, Deserialize, utoipa::IntoParams)]
#[serde(deny_unknown_fields)]
#[into_params(parameter_in = Query)]
pub struct EventQuery {
    /// `asc` (default: oldest first) or `desc` (newest first).
    #[param(value_type = Option<String>, pattern = "^(asc|desc)$")]
    pub order: Option<String>,
    /// Only events with a version greater than this.
    #[param(value_type = Option<i64>, minimum = 0)]
    pub after_version: Option<String>,
    /// Only events with a version less than this.
    #[param(value_type = Option<i64>, minimum = 1)]
    pub before_version: Option<String>,
    /// Items per page: default 100, larger than 1000 clamped to 1000.
    #[param(value_type = Option<u128>, minimum = 1)]
    pub limit: Option<String>,
    /// The `next` of the previous page.
    pub cursor: Option<String>,
}

/// `?explain=&counterfactuals=`.
#[derive(Debug, Deserialize, utoipa::IntoParams)]
#[serde(deny_unknown_fields)]
#[into_params(parameter_in = Query)]
pub struct DecisionQuery {
    /// Include Relation Attribution Explanations for the options.
    #[param(value_type = Option<bool>)]
    pub explain: Option<String>,
    /// Include counterfactuals (implies `explain`).
    #[param(value_type = Option<bool>)]
    pub counterfactuals: Option<String>,
}

/// `GET /v1/sessions/{id}/decision`'s query: the explanation's, plus what to check next and the
/// margin.
#[derive(Debug, Deserialize, utoipa::IntoParams)]
#[serde(deny_unknown_fields)]
#[into_params(parameter_in = Query)]
pub struct SessionDecisionQuery {
    /// Include Relation Attribution Explanations for the options.
    #[param(value_type = Option<bool>)]
    pub explain: Option<String>,
    /// Include counterfactuals (implies `explain`).
    #[param(value_type = Option<bool>)]
    pub counterfactuals: Option<String>,
    /// Add `next`: the session's relevant unknowns ranked by how much observing each settles the
    /// decision (with `determined`, `outcomes` and `relevant`, also for a session without
    /// unknowns, which is determined).
    #[param(value_type = Option<bool>)]
    pub next: Option<String>,
    /// Add the decision's `margin`.
    #[param(value_type = Option<bool>)]
    pub robustness: Option<String>,
}

fn view(entry: &Entry) -> SessionView {
    SessionView::new(&entry.meta, &entry.session, &entry.decision)
}

/// `ETag`, `X-Decision-Id` and `Location` of a created session.
fn created_headers(entry: &Entry) -> HeaderMap {
    session_headers(
        entry.meta.version,
        &entry.decision.decision_id,
        Some(&format!("/v1/sessions/{}", entry.meta.id)),
    )
}

/// Starts a session of a framework: the body is validated like a change set applied to the
/// template's initial state (nothing active, everyone indifferent) and recorded as version 1.
/// With `Idempotency-Key`, a retry answers the session the first request created.
#[utoipa::path(post, operation_id = "createSession", path = "/v1/sessions", tag = "sessions",
    params(IdempotencyKeyHeader),
    request_body = CreateSession,
    responses(
        (status = 201, description = "Created; the body is the session view.", body = SessionView,
            headers(
                ("Location" = String, description = "/v1/sessions/{id}"),
                ("ETag" = String, description = "The version, quoted: \"1\""),
                ("X-Decision-Id" = String, description = "The decision's decision_id"),
                ("Idempotent-Replayed" = String, description = "`true` when this repeats the remembered outcome of an earlier request with the same Idempotency-Key")
            )),
        JsonBodyErrors, IdempotencyErrors, ServerErrors
    ))]
pub async fn create(
    State(state): State<AppState>,
    headers: HeaderMap,
    principal: Option<Extension<Principal>>,
    committing: Option<Extension<Committing>>,
    ApiJsonBytes(req, body): ApiJsonBytes<CreateSession>,
) -> Result<Response, ApiError> {
    let app = state.app();
    let who = principal.as_ref().map(|Extension(p)| p);
    // Creates have no session yet: their keys are scoped by the collection (and the caller).
    let keyed = idempotency::keyed(&headers, "/v1/sessions", who, "POST /v1/sessions", &body)?;
    let answer =
        |e: &Entry| idempotency::stored(StatusCode::CREATED, &created_headers(e), &view(e));
    let _claim = match start_session(app, &keyed, answer).await? {
        Ok(claim) => claim,
        Err(replay) => return Ok(replay),
    };
    let template = app
        .frameworks()
        .template(&req.framework)
        .await?
        .ok_or_else(|| {
            Problem::invalid(
                "framework",
                format!("no framework with id {:?}", req.framework),
            )
        })?;
    let resolved = req.resolve(&template)?.by(name(&principal));
    let respond = |e: &Entry| idempotency::stored_from_log(StatusCode::CREATED, e);
    let entry = match app
        .create_with(&template, resolved, write(keyed, &respond, committing))
        .await?
    {
        Outcome::Done(entry) => entry,
        Outcome::Replayed(record) => return idempotency::replay_session(app, record, answer).await,
    };
    state
        .metrics()
        .observe_decision(entry.decision.decision.status);
    Ok((
        StatusCode::CREATED,
        created_headers(&entry),
        Json(view(&entry)),
    )
        .into_response())
}

/// Lists sessions matching every filter given, newest first by creation (or, with
/// `order=updated`, by latest change), ties broken by id. Pages are stable while sessions are
/// created and changed: a walk with `cursor` sees every session that existed when it started and
/// did not change during it exactly once (a session that changes moves to the front of
/// `order=updated`, before the cursor).
#[utoipa::path(get, operation_id = "listSessions", path = "/v1/sessions", tag = "sessions",
    params(SessionQuery),
    responses((status = 200, description = "A page of sessions.", body = SessionList), QueryErrors, ServerErrors))]
pub async fn list(
    State(state): State<AppState>,
    ApiQuery(q): ApiQuery<SessionQuery>,
) -> Result<Json<SessionList>, ApiError> {
    let n = limit(q.limit.as_deref())?;
    let filter = q.filter()?;
    let with_summary = q.summary()?;
    let scope = cursor_scope(&filter);
    let after = q
        .cursor
        .as_deref()
        .map(|c| cursor_position(c, scope.as_deref()))
        .transpose()?;
    let app = state.app();
    let mut records = app.list(&filter, after, n + 1).await?;
    let next = if records.len() > n as usize {
        records.truncate(n as usize);
        records.last().map(|r| {
            let key = match filter.order {
                ListOrder::Created => r.meta.created_ms,
                ListOrder::Updated => r.meta.updated_ms,
            };
            let position = match &scope {
                Some(scope) => format!("{scope}.{key}.{}", r.meta.id),
                None => format!("{key}.{}", r.meta.id),
            };
            encode_cursor('s', &position)
        })
    } else {
        None
    };
    let mut items: Vec<SessionSummary> = records.iter().map(SessionSummary::from).collect();
    if with_summary {
        for item in &mut items {
            item.summary = summary(&state, &item.id, item.version).await?;
        }
    }
    Ok(Json(SessionList { items, next }))
}

/// The summary sentence of a session's decision, memoised per version with the cached session
/// (as the decision endpoint's bodies are); `None` when the session is no longer at `version`.
async fn summary(state: &AppState, id: &str, version: i64) -> Result<Option<String>, ApiError> {
    struct Summary(Option<String>);
    let app = state.app();
    let entry = match app.get(id).await {
        Ok(entry) => entry,
        Err(crate::app::AppError::NotFound { .. }) => return Ok(None),
        Err(e) => return Err(e.into()),
    };
    if entry.meta.version != version {
        return Ok(None);
    }
    let explained = app
        .decision(&entry, Explain::Relations, |r| {
            Summary(r.explanation.as_ref().map(|e| e.summary.clone()))
        })
        .await;
    match explained {
        Ok(text) => Ok(text.0.clone()),
        // Too costly to explain now (queue full, deadline, or estimated beyond it): the
        // sentence without the relations that moved it, as an unexplained picture has.
        Err(e) if crate::app::compute::is_cut(&e) => {
            let session = &entry.session;
            let summary = plain_summary(session.framework(), &session.evaluate());
            Ok(Some(summary))
        }
        Err(e) => Err(e.into()),
    }
}

/// The session view.
#[utoipa::path(get, operation_id = "getSession", path = "/v1/sessions/{id}", tag = "sessions",
    params(("id" = uuid::Uuid, Path, description = "Session id (UUID v7)"),
        ("If-None-Match" = Option<String>, Header, description = "An ETag held by the client: 304 when still current")),
    responses(
        (status = 200, description = "The session.", body = SessionView,
            headers(("ETag" = String, description = "The version, quoted"),
                    ("X-Decision-Id" = String, description = "The current decision's decision_id"))),
        (status = 304, description = "Not modified: the version in If-None-Match is current."),
        NotFoundError, ServerErrors
    ))]
pub async fn get(
    State(state): State<AppState>,
    Path(id): Path<String>,
    request_headers: HeaderMap,
) -> Result<Response, ApiError> {
    let entry = state.app().get(&id).await?;
    let headers = session_headers(entry.meta.version, &entry.decision.decision_id, None);
    if not_modified(&request_headers, entry.meta.version) {
        return Ok((StatusCode::NOT_MODIFIED, headers).into_response());
    }
    Ok((headers, Json(view(&entry))).into_response())
}

/// Applies one change set atomically and records it as one event; the version increases by one.
/// With `If-Match: "<version>"` the change is made only if the session is still at that version.
/// With `Idempotency-Key`, a retry answers the first outcome and applies nothing. A change handed
/// to the commit answers its real outcome even past the request timeout (never a 503 for a
/// committed change).
#[utoipa::path(patch, operation_id = "changeSession", path = "/v1/sessions/{id}", tag = "sessions",
    params(
        ("id" = uuid::Uuid, Path, description = "Session id (UUID v7)"),
        ("If-Match" = Option<String>, Header, nullable = false, pattern = r#"^\s*(\*|(W/)?"[^"]*"(\s*,\s*(W/)?"[^"]*")*)\s*$"#,
            example = json!("\"1\""),
            description = "The ETag the change is based on, quoted as sent: \"3\""),
        IdempotencyKeyHeader
    ),
    request_body = ChangeSet,
    responses(
        (status = 200, description = "The session after the change.", body = SessionView,
            headers(("ETag" = String, description = "The new version, quoted"),
                    ("X-Decision-Id" = String, description = "The new decision's decision_id"),
                    ("Idempotent-Replayed" = String, description = "`true` when this repeats the remembered outcome of an earlier request with the same Idempotency-Key"))),
        NotFoundError, JsonBodyErrors, ConditionalBodyErrors, IdempotencyErrors,
        FeatureChangeErrors, ServerErrors
    ))]
pub async fn patch(
    State(state): State<AppState>,
    Path(id): Path<String>,
    headers: HeaderMap,
    principal: Option<Extension<Principal>>,
    committing: Option<Extension<Committing>>,
    ApiJsonBytes(change, body): ApiJsonBytes<ChangeSet>,
) -> Result<Response, ApiError> {
    let app = state.app();
    let who = principal.as_ref().map(|Extension(p)| p);
    let keyed = idempotency::keyed(&headers, &id, who, "PATCH /v1/sessions/{id}", &body)?;
    let precondition = if_match(&state, &id, &headers).await?;
    // What the answer is made of: stored as its version, rebuilt from it for a replay.
    let answer = |e: &Entry| {
        let headers = session_headers(e.meta.version, &e.decision.decision_id, None);
        idempotency::stored(StatusCode::OK, &headers, &view(e))
    };
    let _claim = match start_session(app, &keyed, answer).await? {
        Ok(claim) => claim,
        Err(replay) => return Ok(replay),
    };
    let respond = |e: &Entry| idempotency::stored_from_log(StatusCode::OK, e);
    let outcome = app
        .change(
            &id,
            precondition.as_ref().map(|p| p as Precondition<'_>),
            &change,
            name(&principal),
            write(keyed, &respond, committing),
        )
        .await?;
    let entry = match outcome {
        Outcome::Done(entry) => entry,
        Outcome::Replayed(record) => return idempotency::replay_session(app, record, answer).await,
    };
    state
        .metrics()
        .observe_decision(entry.decision.decision.status);
    let headers = session_headers(entry.meta.version, &entry.decision.decision_id, None);
    Ok((headers, Json(view(&entry))).into_response())
}

/// Deletes a session and its event log. With `If-Match`, only if the session is still at that
/// version.
#[utoipa::path(delete, operation_id = "deleteSession", path = "/v1/sessions/{id}", tag = "sessions",
    params(
        ("id" = uuid::Uuid, Path, description = "Session id (UUID v7)"),
        ("If-Match" = Option<String>, Header, nullable = false, pattern = r#"^\s*(\*|(W/)?"[^"]*"(\s*,\s*(W/)?"[^"]*")*)\s*$"#,
            example = json!("\"1\""),
            description = "The ETag the deletion is based on, quoted as sent: \"3\""),
        DeleteQuery
    ),
    responses((status = 204, description = "Erased; an erasure record is written (`GET /v1/erasures`)."), NotFoundError, PreconditionError, QueryErrors, FeatureDeleteConflict, ServerErrors))]
pub async fn delete(
    State(state): State<AppState>,
    Path(id): Path<String>,
    headers: HeaderMap,
    principal: Option<Extension<Principal>>,
    ApiQuery(q): ApiQuery<DeleteQuery>,
) -> Result<StatusCode, ApiError> {
    let precondition = if_match(&state, &id, &headers).await?;
    let (actor, on_behalf_of) = acting(&principal, q.actor)?;
    state
        .app()
        .delete_by(
            &id,
            precondition.as_ref().map(|p| p as Precondition<'_>),
            actor,
            on_behalf_of,
        )
        .await?;
    Ok(StatusCode::NO_CONTENT)
}

/// `?actor=` of a deletion.
#[derive(Debug, Deserialize, utoipa::IntoParams)]
#[serde(deny_unknown_fields)]
#[into_params(parameter_in = Query)]
pub struct DeleteQuery {
    /// Who erases the session (recorded in the erasure record; with API keys on, as whom the
    /// key's holder acted).
    #[param(max_length = 128, min_length = 1)]
    pub actor: Option<String>,
}

/// The decision of the current state with every active argument's strength.
#[utoipa::path(get, operation_id = "getDecision", path = "/v1/sessions/{id}/decision", tag = "sessions",
    params(("id" = uuid::Uuid, Path, description = "Session id (UUID v7)"), SessionDecisionQuery,
        ("If-None-Match" = Option<String>, Header, description = "An ETag held by the client: 304 when still current")),
    responses(
        (status = 200, description = "The current decision.", body = DecisionView,
            headers(("ETag" = String, description = "The session version, quoted"),
                    ("X-Decision-Id" = String, description = "The decision's decision_id"))),
        (status = 304, description = "Not modified: the version in If-None-Match is current."),
        NotFoundError, QueryErrors, ServerErrors
    ))]
pub async fn decision(
    State(state): State<AppState>,
    Path(id): Path<String>,
    request_headers: HeaderMap,
    ApiQuery(q): ApiQuery<SessionDecisionQuery>,
) -> Result<Response, ApiError> {
    let explain = explain_level(&DecisionQuery {
        explain: q.explain.clone(),
        counterfactuals: q.counterfactuals.clone(),
    })?;
    let next = flag(q.next.as_deref(), "next")?;
    let robustness = flag(q.robustness.as_deref(), "robustness")?;
    let app = state.app();
    let entry = app.get(&id).await?;
    let mut headers = session_headers(entry.meta.version, &entry.decision.decision_id, None);
    if not_modified(&request_headers, entry.meta.version) {
        return Ok((StatusCode::NOT_MODIFIED, headers).into_response());
    }
    headers.insert(
        header::CONTENT_TYPE,
        HeaderValue::from_static("application/json"),
    );
    if !(next || robustness || !entry.session.unknown().is_empty()) {
        let body = app.decision(&entry, explain, render_decision).await?;
        return Ok((headers, Bytes::clone(&body.0)).into_response());
    }
    let cost = extras_cost(&entry.session, next, robustness);
    // Each combination of the flags is its own body type, so each is memoised on its own.
    let body = match (next, robustness) {
        (false, false) => extended::<false, false>(app, &entry, explain, cost).await?,
        (true, false) => extended::<true, false>(app, &entry, explain, cost).await?,
        (false, true) => extended::<false, true>(app, &entry, explain, cost).await?,
        (true, true) => extended::<true, true>(app, &entry, explain, cost).await?,
    };
    Ok((headers, body).into_response())
}

/// What the unknowns' completions (and the ranking of what to check next) and the margin of a
/// session cost, estimated as `POST /v1/evaluate` estimates them.
fn extras_cost(session: &Session, next: bool, robustness: bool) -> units::Cost {
    let q = session.framework().qbaf();
    let (n, m) = (q.len(), q.relations().len());
    let completions = units::unknowns(n, m, session.unknown().ids.len(), next);
    if robustness {
        let active = session.evaluate().active.iter().filter(|&&a| a).count();
        completions.plus(units::margin(n, m, active))
    } else {
        completions
    }
}

/// A serialised decision body with the issue-25 parts, memoised per version and flags.
struct ExtendedBody<const NEXT: bool, const MARGIN: bool>(Result<Bytes, Rejection>);

async fn extended<const NEXT: bool, const MARGIN: bool>(
    app: &crate::app::Service,
    entry: &Arc<Entry>,
    explain: Explain,
    cost: units::Cost,
) -> Result<Bytes, ApiError> {
    let body = app
        .decision_drawn(
            entry,
            explain,
            move |_| cost,
            |session, result| {
                ExtendedBody::<NEXT, MARGIN>(render_extended(session, result, NEXT, MARGIN))
            },
        )
        .await?;
    match &body.0 {
        Ok(bytes) => Ok(bytes.clone()),
        Err(rejection) => Err(rejection.clone().into()),
    }
}

/// The decision view of `result` with the unknowns' answer (when the session has unknowns or
/// `next` is asked), `next` and the margin, through the same function as `POST /v1/evaluate`.
fn render_extended(
    session: &Session,
    result: &DecisionResult,
    next: bool,
    margin: bool,
) -> Result<Bytes, Rejection> {
    let f = session.framework();
    let evaluation = session.evaluate();
    let u = session.unknown_indices();
    let unknown = (next || !u.is_empty()).then(|| (&u[..], session.unknown().p_active.as_deref()));
    let e = extras(f, session.state(), &evaluation, unknown, next, margin)?;
    let view = decision_view(result).with_extras(e);
    Ok(Bytes::from(serde_json::to_vec(&view).unwrap_or_default()))
}

/// A serialised decision body (memoised by the session service per version).
struct DecisionBody(Bytes);

fn render_decision(result: &DecisionResult) -> DecisionBody {
    // A view of plain strings, numbers and maps always serialises.
    DecisionBody(Bytes::from(
        serde_json::to_vec(&decision_view(result)).unwrap_or_default(),
    ))
}

fn decision_view(result: &DecisionResult) -> DecisionView {
    DecisionView {
        version: result.version,
        decision: (&result.decision).into(),
        strengths: result.strengths.clone(),
        explanation: result.explanation.as_ref().map(Explanation::from),
        determined: None,
        outcomes: None,
        relevant: None,
        next: None,
        margin: None,
    }
}

/// The change log, oldest first (`order=desc`: newest first), optionally only the versions
/// between `after_version` and `before_version` (both exclusive): each accepted change set with
/// its time, actor, the decision it led to and a line in words (version 1 is the creation). The
/// cursor continues in the order it was made for.
#[utoipa::path(get, operation_id = "listEvents", path = "/v1/sessions/{id}/events", tag = "sessions",
    params(("id" = uuid::Uuid, Path, description = "Session id (UUID v7)"), EventQuery),
    responses((status = 200, description = "A page of events.", body = EventList), NotFoundError, QueryErrors, ServerErrors))]
pub async fn events(
    State(state): State<AppState>,
    Path(id): Path<String>,
    ApiQuery(q): ApiQuery<EventQuery>,
) -> Result<Json<EventList>, ApiError> {
    let n = limit(q.limit.as_deref())?;
    let descending = match q.order.as_deref() {
        None | Some("asc") => false,
        Some("desc") => true,
        Some(other) => {
            return Err(Problem::invalid(
                "order",
                format!("order must be asc or desc, not {other:?}"),
            )
            .into());
        }
    };
    // A cursor belongs to one order: `e` ascending, `d` descending.
    let kind = if descending { 'd' } else { 'e' };
    let mut window = EventWindow {
        after: version_bound(q.after_version.as_deref(), "after_version")?.unwrap_or(0),
        before: match version_bound(q.before_version.as_deref(), "before_version")? {
            // Versions start at 1: "before 0" names nothing a log can hold.
            Some(0) => {
                return Err(Problem::invalid(
                    "before_version",
                    "before_version must be a positive integer (versions start at 1)",
                )
                .into());
            }
            other => other,
        },
        descending,
    };
    if let Some(c) = q.cursor.as_deref() {
        let at = decode_cursor(kind, c)?
            .parse::<i64>()
            .map_err(|_| Problem::invalid("cursor", "cursor is not one this list returned"))?;
        if descending {
            window.before = Some(window.before.map_or(at, |b| b.min(at)));
        } else {
            window.after = window.after.max(at);
        }
    }
    let events = state.app().described_events(&id, window, n + 1).await?;
    let (events, next) = page(events, n, kind, |(e, _)| e.version.to_string());
    // Link the changes whose decision differs from the previous event's; a predecessor that is
    // not on the page is read (one event).
    let mut previous: BTreeMap<i64, Chose> = events
        .iter()
        .map(|(e, _)| (e.version, outcome(&e.decision)))
        .collect();
    let first = events.iter().map(|(e, _)| e.version).min().unwrap_or(0);
    if first >= 2 && !previous.contains_key(&(first - 1)) {
        let before = EventWindow {
            after: first - 2,
            before: Some(first),
            descending: false,
        };
        for e in state.app().events_in(&id, before, 1).await? {
            previous.insert(e.version, outcome(&e.decision));
        }
    }
    let items = events
        .into_iter()
        .map(|(e, line)| {
            let changed = previous
                .get(&(e.version - 1))
                .is_some_and(|p| *p != outcome(&e.decision));
            let view = EventView::new(&e, line);
            if changed { view.linked(&id) } else { view }
        })
        .collect();
    Ok(Json(EventList { items, next }))
}

/// What a decision chose: the selected option and whether it was a tie.
pub(super) type Chose = (Option<String>, DecisionStatus);
