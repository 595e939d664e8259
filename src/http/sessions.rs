//! Sessions: create, list, get, PATCH change sets (with `ETag`/`If-Match`), delete, the current
//! decision (optionally explained) and the event log. Each handler extracts, calls the session
//! service (`app::sessions`) and maps the result to a status, headers and a body.

use std::collections::BTreeMap;

use axum::body::Bytes;
use axum::extract::{Path, State};
use axum::http::{HeaderMap, HeaderName, HeaderValue, StatusCode, header};
use axum::response::{IntoResponse, Response};
use axum::{Extension, Json};
use serde::{Deserialize, Serialize};

use super::AppState;
use super::auth::Principal;
use super::error::{
    ApiError, ConditionalBodyErrors, IdempotencyErrors, JsonBodyErrors, NotFoundError,
    PreconditionError, QueryErrors, ServerErrors,
};
use super::extract::{
    ApiJsonBytes, ApiQuery, check_if_match, decode_cursor, encode_cursor, etag, flag,
    if_match_allows, limit, not_modified, page,
};
use super::idempotency::{self, IdempotencyKeyHeader, start, write};
use crate::app::sessions::Precondition;
use crate::app::store::{EventWindow, SessionSummaryRecord};
use crate::app::{Committing, DecisionResult, Entry, Explain, Outcome};
use crate::service::Problem;
use crate::service::session::{
    ChangeSet, CreateSession, EventView, SessionDecision, SessionView, resolve_patch,
    validate_actor,
};
use crate::service::wire::Explanation;

/// The header repeating the decision's `decision_id`.
pub const X_DECISION_ID: HeaderName = HeaderName::from_static("x-decision-id");

/// A session in a list: its identity, version and current decision.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
pub struct SessionSummary {
    #[schema(format = Uuid)]
    pub id: String,
    pub framework: String,
    pub version: i64,
    #[schema(format = DateTime)]
    pub created_at: String,
    #[schema(format = DateTime)]
    pub updated_at: String,
    pub decision: SessionDecision,
}

/// A page of sessions, newest first.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
pub struct SessionList {
    pub items: Vec<SessionSummary>,
    /// Cursor of the next page; null on the last.
    #[schema(required = true)]
    pub next: Option<String>,
}

/// A page of a session's events, in the order asked for.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
pub struct EventList {
    pub items: Vec<EventView>,
    /// Cursor of the next page; null on the last.
    #[schema(required = true)]
    pub next: Option<String>,
}

/// `GET /v1/sessions/{id}/decision`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
pub struct DecisionView {
    /// The session version this decision belongs to (the `ETag`).
    pub version: i64,
    /// The decision of the current state, as recorded in the event log.
    pub decision: SessionDecision,
    /// σ of every active argument, options included.
    pub strengths: BTreeMap<String, f64>,
    /// Relation Attribution Explanations of the options (with `explain=true`), and counterfactuals
    /// (with `counterfactuals=true`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(nullable = false)]
    pub explanation: Option<Explanation>,
}

/// `?framework=&limit=&cursor=`.
#[derive(Debug, Deserialize, utoipa::IntoParams)]
#[serde(deny_unknown_fields)]
#[into_params(parameter_in = Query)]
pub struct SessionQuery {
    /// Only sessions of this framework.
    pub framework: Option<String>,
    /// Items per page: default 100, larger than 1000 clamped to 1000.
    #[param(value_type = Option<u128>, minimum = 1)]
    pub limit: Option<String>,
    /// The `next` of the previous page.
    pub cursor: Option<String>,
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

/// The explanation `?explain=&counterfactuals=` asks for.
pub fn explain_level(q: &DecisionQuery) -> Result<Explain, Problem> {
    let counterfactuals = flag(q.counterfactuals.as_deref(), "counterfactuals")?;
    Ok(
        match (flag(q.explain.as_deref(), "explain")?, counterfactuals) {
            (_, true) => Explain::WithCounterfactuals,
            (true, false) => Explain::Relations,
            (false, false) => Explain::None,
        },
    )
}

/// `ETag` and `X-Decision-Id` (and `Location` when given).
fn session_headers(version: i64, decision_id: &str, location: Option<&str>) -> HeaderMap {
    let mut h = HeaderMap::new();
    if let Ok(v) = HeaderValue::from_str(&etag(version)) {
        h.insert(header::ETAG, v);
    }
    if let Ok(v) = HeaderValue::from_str(decision_id) {
        h.insert(X_DECISION_ID, v);
    }
    if let Some(v) = location.and_then(|l| HeaderValue::from_str(l).ok()) {
        h.insert(header::LOCATION, v);
    }
    h
}

/// The authenticated caller's name (API keys on).
fn name(principal: &Option<Extension<Principal>>) -> Option<&str> {
    principal.as_ref().map(|Extension(p)| p.name.as_str())
}

fn view(entry: &Entry) -> SessionView {
    SessionView::new(&entry.meta, &entry.session, &entry.decision)
}

/// The `If-Match` precondition of a request, when it has one. One that is not an entity tag is a
/// 400 saying so, with the session's current `ETag` (so the client can fix it without a re-read).
async fn if_match<'a>(
    state: &AppState,
    id: &str,
    headers: &'a HeaderMap,
) -> Result<Option<impl Fn(i64) -> bool + Send + Sync + 'a>, ApiError> {
    if let Err(p) = check_if_match(headers) {
        let current = state.app().get(id).await?.meta.version;
        return Err(ApiError::Unmatchable(p, current));
    }
    Ok(headers
        .contains_key(header::IF_MATCH)
        .then_some(move |version| if_match_allows(headers, version)))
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
    let _claim = match start(app, &keyed).await? {
        Ok(claim) => claim,
        Err(replay) => return Ok(replay),
    };
    // After the replay check, so the retry of a creation that counted is answered, not refused.
    if let Some(max) = state.config().limits.max_sessions
        && app
            .store()
            .count()
            .await
            .map_err(crate::app::AppError::from)?
            >= max
    {
        return Err(crate::service::limits::too_many_sessions(max).into());
    }
    let template = app.template(&req.framework).await?.ok_or_else(|| {
        Problem::invalid(
            "framework",
            format!("no framework with id {:?}", req.framework),
        )
    })?;
    let resolved = req.resolve(&template)?.by(name(&principal));
    let respond =
        |e: &Entry| idempotency::stored(StatusCode::CREATED, &created_headers(e), &view(e));
    let entry = match app
        .create_with(&template, resolved, write(keyed, &respond, committing))
        .await?
    {
        Outcome::Done(entry) => entry,
        Outcome::Replayed(record) => return Ok(idempotency::replay(record)),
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

/// Lists sessions, newest first (ties broken by id), optionally of one framework.
#[utoipa::path(get, operation_id = "listSessions", path = "/v1/sessions", tag = "sessions",
    params(SessionQuery),
    responses((status = 200, description = "A page of sessions.", body = SessionList), QueryErrors, ServerErrors))]
pub async fn list(
    State(state): State<AppState>,
    ApiQuery(q): ApiQuery<SessionQuery>,
) -> Result<Json<SessionList>, ApiError> {
    let n = limit(q.limit.as_deref())?;
    let after = match q.cursor.as_deref() {
        None => None,
        Some(c) => {
            let pos = decode_cursor('s', c)?;
            let (ms, id) = pos
                .split_once('.')
                .and_then(|(ms, id)| Some((ms.parse::<i64>().ok()?, id.to_string())))
                .ok_or_else(|| {
                    Problem::invalid("cursor", "cursor is not one this list returned")
                })?;
            Some((ms, id))
        }
    };
    let mut records = state
        .app()
        .list(q.framework.as_deref(), after, n + 1)
        .await?;
    let next = if records.len() > n as usize {
        records.truncate(n as usize);
        records
            .last()
            .map(|r| encode_cursor('s', &format!("{}.{}", r.meta.created_ms, r.meta.id)))
    } else {
        None
    };
    let items = records.iter().map(SessionSummary::from).collect();
    Ok(Json(SessionList { items, next }))
}

impl From<&SessionSummaryRecord> for SessionSummary {
    fn from(r: &SessionSummaryRecord) -> Self {
        SessionSummary {
            id: r.meta.id.clone(),
            framework: r.meta.framework.clone(),
            version: r.meta.version,
            created_at: r.meta.created_at.clone(),
            updated_at: r.meta.updated_at.clone(),
            decision: (&r.decision).into(),
        }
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
        NotFoundError, JsonBodyErrors, ConditionalBodyErrors, IdempotencyErrors, ServerErrors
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
    let _claim = match start(app, &keyed).await? {
        Ok(claim) => claim,
        Err(replay) => return Ok(replay),
    };
    let respond = |e: &Entry| {
        let headers = session_headers(e.meta.version, &e.decision.decision_id, None);
        idempotency::stored(StatusCode::OK, &headers, &view(e))
    };
    let outcome = app
        .apply_with(
            &id,
            precondition.as_ref().map(|p| p as Precondition<'_>),
            |session| {
                let limits = &state.config().limits;
                limits.check_growth(session, &change)?;
                resolve_patch(session, &change).map(|r| r.by(name(&principal)))
            },
            write(keyed, &respond, committing),
        )
        .await?;
    let entry = match outcome {
        Outcome::Done(entry) => entry,
        Outcome::Replayed(record) => return Ok(idempotency::replay(record)),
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
    responses((status = 204, description = "Erased; an erasure record is written (`GET /v1/erasures`)."), NotFoundError, PreconditionError, QueryErrors, ServerErrors))]
pub async fn delete(
    State(state): State<AppState>,
    Path(id): Path<String>,
    headers: HeaderMap,
    principal: Option<Extension<Principal>>,
    ApiQuery(q): ApiQuery<DeleteQuery>,
) -> Result<StatusCode, ApiError> {
    let precondition = if_match(&state, &id, &headers).await?;
    if let Some(a) = &q.actor {
        validate_actor(a)?;
    }
    let actor = q.actor;
    // As for changes: with API keys on the key's name is the actor, the named one whom it acted for.
    let (actor, on_behalf_of) = match name(&principal) {
        Some(key) => (Some(key.to_string()), actor),
        None => (actor, None),
    };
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
    params(("id" = uuid::Uuid, Path, description = "Session id (UUID v7)"), DecisionQuery,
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
    ApiQuery(q): ApiQuery<DecisionQuery>,
) -> Result<Response, ApiError> {
    let explain = explain_level(&q)?;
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
    let body = app.decision(&entry, explain, render_decision).await?;
    Ok((headers, Bytes::clone(&body.0)).into_response())
}

/// A serialised decision body (memoised by the session service per version).
struct DecisionBody(Bytes);

fn render_decision(result: &DecisionResult) -> DecisionBody {
    let view = DecisionView {
        version: result.version,
        decision: (&result.decision).into(),
        strengths: result.strengths.clone(),
        explanation: result.explanation.as_ref().map(Explanation::from),
    };
    // A view of plain strings, numbers and maps always serialises.
    DecisionBody(Bytes::from(serde_json::to_vec(&view).unwrap_or_default()))
}

/// A version bound of the event log: a non-negative integer.
fn version_bound(raw: Option<&str>, name: &str) -> Result<Option<i64>, Problem> {
    raw.map(|r| {
        r.parse::<i64>().ok().filter(|v| *v >= 0).ok_or_else(|| {
            Problem::invalid(
                name,
                format!("{name} must be a non-negative integer, not {r:?}"),
            )
        })
    })
    .transpose()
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
        before: version_bound(q.before_version.as_deref(), "before_version")?,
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
    let items = events
        .into_iter()
        .map(|(e, line)| EventView::new(&e, line))
        .collect();
    Ok(Json(EventList { items, next }))
}
