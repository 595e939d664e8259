//! Interactions: one robot deciding several features at once, each feature a session of its own
//! framework. Create, list, get (every feature's decision: the robot's action parameters, and
//! with `explain=true` each feature's explanation), PATCH one shared change set (applied to
//! every feature that knows its arguments, atomically), the interaction's own event log, its
//! live stream, and delete (with its sessions, each erasure recorded). Handlers extract, call
//! `app::Service` and map the result.

use crate::api::views::interactions::{
    FeatureView, InteractionEventList, InteractionEventView, InteractionList, InteractionSummary,
    ObservationView,
};
use std::collections::BTreeMap;

use axum::extract::{Path, State};
use axum::http::{HeaderMap, HeaderValue, StatusCode, header};
use axum::response::{IntoResponse, Response};
use axum::{Extension, Json};
use serde::{Deserialize, Serialize};

use super::AppState;
use super::auth::Principal;
use super::common::{acting, explain_level, label_selectors, name};
use super::error::{
    ApiError, ConditionalBodyErrors, IdempotencyErrors, InteractionChangeErrors, JsonBodyErrors,
    NotFoundError, PreconditionError, QueryErrors, ServerErrors,
};
use super::extract::{
    ApiJsonBytes, ApiQuery, check_if_match, decode_cursor, etag, filter_fingerprint,
    foreign_cursor, if_match_allows, limit, page, version_bound,
};
use super::idempotency::{self, IdempotencyKeyHeader, start, write};
use super::sessions::{DecisionQuery, DeleteQuery};
use super::stream::resume_after;
use crate::api::Problem;
use crate::api::interaction::{CreateInteraction, InteractionChange, resolve_interaction_change};
use crate::api::unknowns::extras;
use crate::api::wire::Explanation;
use crate::app::Rejection;
use crate::app::sessions::{InteractionState, NewFeature, Precondition};
use crate::app::store::{InteractionEvent, InteractionRecord};
use crate::app::{Committing, Explain, Outcome, Service};
use crate::explain::cost as units;

/// `GET /v1/interactions/{id}`: the interaction with every feature's decision.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
#[schema(example = json!({"id": "01930c4e-8f5a-7b3c-9d2e-4f6a8b0c1d2e", "version": 2,
    "created_at": "2026-12-15T09:30:00.000Z", "updated_at": "2026-12-15T09:31:00.000Z",
    "labels": {"room": "3B"}, "decisions": {"repeat": "not_r", "speed": "very_slow"},
    "features": {}, "observations": []}))]
pub struct InteractionView {
    #[schema(format = Uuid)]
    pub id: String,
    /// Accepted change sets of the interaction (1 = just created); the `ETag` repeats it.
    pub version: i64,
    #[schema(format = DateTime)]
    pub created_at: String,
    #[schema(format = DateTime)]
    pub updated_at: String,
    pub labels: BTreeMap<String, String>,
    /// Feature → the selected option: the robot's action parameters (null on a reported tie
    /// or for a feature whose session was erased).
    pub decisions: BTreeMap<String, Option<String>>,
    pub features: BTreeMap<String, FeatureView>,
    /// Every task argument of the features' frameworks, once, with the features it affects.
    pub observations: Vec<ObservationView>,
}

/// `?label=&limit=&cursor=` of the interaction list.
#[derive(Debug, Deserialize, utoipa::IntoParams)]
#[serde(deny_unknown_fields)]
#[into_params(parameter_in = Query)]
pub struct InteractionQuery {
    /// `key=value`: only interactions carrying this label with this value. Repeat for several
    /// (all must match); at most 16.
    #[serde(default)]
    #[param(style = Form, explode, example = json!(["room=3B"]))]
    pub label: Vec<String>,
    /// Items per page: default 100, larger than 1000 clamped to 1000.
    #[param(value_type = Option<u128>, minimum = 1)]
    pub limit: Option<String>,
    /// The `next` of the previous page, with the same filters.
    pub cursor: Option<String>,
}

/// `?after_version=&limit=&cursor=` of the interaction's events.
#[derive(Debug, Deserialize, utoipa::IntoParams)]
#[serde(deny_unknown_fields)]
#[into_params(parameter_in = Query)]
pub struct InteractionEventQuery {
    /// Only events with a version greater than this.
    #[param(value_type = Option<i64>, minimum = 0)]
    pub after_version: Option<String>,
    /// Items per page: default 100, larger than 1000 clamped to 1000.
    #[param(value_type = Option<u128>, minimum = 1)]
    pub limit: Option<String>,
    /// The `next` of the previous page.
    pub cursor: Option<String>,
}

/// `?after_version=` of the interaction's stream (the same as `Last-Event-ID`).
#[derive(Debug, Deserialize, utoipa::IntoParams)]
#[serde(deny_unknown_fields)]
#[into_params(parameter_in = Query)]
pub struct InteractionStreamQuery {
    /// Send the events after this interaction version first (default: the current version).
    /// `Last-Event-ID` takes precedence.
    #[param(value_type = Option<u64>, minimum = 0)]
    pub after_version: Option<String>,
}

pub(crate) fn headers(version: i64, location: Option<&str>) -> HeaderMap {
    let mut h = HeaderMap::new();
    if let Ok(v) = HeaderValue::from_str(&etag(version)) {
        h.insert(header::ETAG, v);
    }
    if let Some(v) = location.and_then(|l| HeaderValue::from_str(l).ok()) {
        h.insert(header::LOCATION, v);
    }
    h
}

/// A feature's explanation, memoised with its session's cached entry.
struct Explained(Option<Explanation>);

/// The view of `st` without explanations (what a change answers, rendered before its commit
/// when the request has an idempotency key).
pub(crate) fn plain_view(st: &InteractionState) -> InteractionView {
    let mut decisions = BTreeMap::new();
    let mut features = BTreeMap::new();
    for (feature, session) in &st.record.features {
        let view = match st.features.get(feature).cloned().flatten() {
            Some(entry) => FeatureView {
                session: entry.meta.id.clone(),
                framework: Some(entry.meta.framework.clone()),
                version: Some(entry.meta.version),
                decision: Some((&entry.decision).into()),
                explanation: None,
                summary: None,
                erased: false,
                determined: None,
                outcomes: None,
                relevant: None,
            },
            None => FeatureView {
                session: session.clone(),
                framework: None,
                version: None,
                decision: None,
                explanation: None,
                summary: None,
                erased: true,
                determined: None,
                outcomes: None,
                relevant: None,
            },
        };
        let selected = view
            .decision
            .as_ref()
            .and_then(|d| d.decision.selected.clone());
        decisions.insert(feature.clone(), selected);
        features.insert(feature.clone(), view);
    }
    InteractionView {
        id: st.record.id.clone(),
        version: st.record.version,
        created_at: st.record.created_at.clone(),
        updated_at: st.record.updated_at.clone(),
        labels: st.record.labels.clone(),
        decisions,
        features,
        observations: observations(st),
    }
}

/// The view of `st`, each feature explained as `explain` asks.
async fn view(
    state: &AppState,
    st: &InteractionState,
    explain: Explain,
) -> Result<InteractionView, ApiError> {
    let mut view = plain_view(st);
    unknowns(state, st, &mut view).await?;
    if explain == Explain::None {
        return Ok(view);
    }
    for (feature, entry) in &st.features {
        let (Some(entry), Some(f)) = (entry, view.features.get_mut(feature)) else {
            continue;
        };
        let explained = state
            .app()
            .decision(entry, explain, |r| {
                Explained(r.explanation.as_ref().map(Explanation::from))
            })
            .await?;
        f.summary = explained.0.as_ref().map(|e| e.summary.clone());
        f.explanation = explained.0.clone();
    }
    Ok(view)
}

/// The unknowns' answer of a feature's decision, memoised with its session's cached entry.
struct Unknowns(Result<crate::api::unknowns::Extras, Rejection>);

/// Each feature with unknown observations reports what its decision read reports for them,
/// through the same function, admitted by the same estimate.
async fn unknowns(
    state: &AppState,
    st: &InteractionState,
    view: &mut InteractionView,
) -> Result<(), ApiError> {
    for (feature, entry) in &st.features {
        let (Some(entry), Some(f)) = (entry, view.features.get_mut(feature)) else {
            continue;
        };
        if entry.session.unknown().ids.is_empty() {
            continue;
        }
        let answer = state
            .app()
            .decision_drawn(
                entry,
                Explain::None,
                |session| {
                    let q = session.framework().qbaf();
                    let k = session.unknown().ids.len();
                    units::unknowns(q.len(), q.relations().len(), k, false)
                },
                |session, _| {
                    let u = session.unknown_indices();
                    let p = session.unknown().p_active.as_deref();
                    let evaluation = session.evaluate();
                    let (fw, at) = (session.framework(), session.state());
                    Unknowns(extras(fw, at, &evaluation, Some((&u[..], p)), false, false))
                },
            )
            .await?;
        let extras = answer.0.clone()?;
        f.determined = extras.determined;
        f.outcomes = extras.outcomes;
        f.relevant = extras.relevant;
    }
    Ok(())
}

/// Every task argument of the features, once per distinct fact (id, activation, base score):
/// shared arguments agree, so each is listed once with all the features that have it.
fn observations(st: &InteractionState) -> Vec<ObservationView> {
    let mut out: Vec<ObservationView> = Vec::new();
    for (feature, entry) in &st.features {
        let Some(entry) = entry else { continue };
        let s = &entry.session;
        let f = s.framework();
        let (active, explicit, scores) = (s.active_ids(), s.explicit_ids(), s.base_scores());
        for i in 0..f.qbaf().len() {
            let info = f.info(i);
            if info.owner.as_deref() != Some("task") {
                continue;
            }
            let id = f.qbaf().id(i).to_string();
            let fact = ObservationView {
                active: active.contains(&id),
                explicit: explicit.contains(&id),
                base_score: scores.get(&id).copied().unwrap_or_default(),
                label: info.label.clone(),
                features: vec![feature.clone()],
                id,
            };
            let same = out.iter_mut().find(|o| {
                (&o.id, o.active, o.explicit, o.base_score)
                    == (&fact.id, fact.active, fact.explicit, fact.base_score)
            });
            match same {
                Some(o) => o.features.push(feature.clone()),
                None => out.push(fact),
            }
        }
    }
    out.sort_by(|a, b| a.id.cmp(&b.id));
    out
}

pub(super) fn event_view(e: &InteractionEvent) -> InteractionEventView {
    InteractionEventView {
        version: e.version,
        time: e.time.clone(),
        actor: e.actor.clone(),
        on_behalf_of: e.on_behalf_of.clone(),
        kind: if e.version == 1 { "created" } else { "changed" }.into(),
        change: InteractionChange::from_change(&e.change, e.actor.clone()),
        sessions: e.sessions.clone(),
    }
}

fn summary(r: &InteractionRecord) -> InteractionSummary {
    InteractionSummary {
        id: r.id.clone(),
        version: r.version,
        created_at: r.created_at.clone(),
        updated_at: r.updated_at.clone(),
        labels: r.labels.clone(),
        features: r.features.clone(),
    }
}

/// The `If-Match` precondition on the interaction's version, when the request has one.
async fn if_match<'a>(
    state: &AppState,
    id: &str,
    headers: &'a HeaderMap,
) -> Result<Option<impl Fn(i64) -> bool + Send + Sync + 'a>, ApiError> {
    if let Err(p) = check_if_match(headers) {
        let current = state.app().interaction(id).await?.record.version;
        return Err(ApiError::Unmatchable(p, current));
    }
    Ok(headers
        .contains_key(header::IF_MATCH)
        .then_some(move |version| if_match_allows(headers, version)))
}

fn observe(state: &AppState, st: &InteractionState) {
    for entry in st.features.values().flatten() {
        state
            .metrics()
            .observe_decision(entry.decision.decision.status);
    }
}

/// Creates an interaction: one session per feature, each from its framework (a full session with
/// its own log, labelled `interaction=<id>` and `feature=<name>` beside the interaction's
/// labels), with the shared observations `active` and `base_scores` applied to every feature
/// that has them; all in one transaction.
#[utoipa::path(post, operation_id = "createInteraction", path = "/v1/interactions", tag = "interactions",
    params(IdempotencyKeyHeader),
    request_body = CreateInteraction,
    responses(
        (status = 201, description = "Created; the body is the interaction view.", body = InteractionView,
            headers(("Location" = String, description = "/v1/interactions/{id}"),
                    ("ETag" = String, description = "The version, quoted: \"1\""),
                    ("Idempotent-Replayed" = String, description = "`true` when this repeats the remembered outcome of an earlier request with the same Idempotency-Key"))),
        JsonBodyErrors, IdempotencyErrors, ServerErrors
    ))]
pub async fn create(
    State(state): State<AppState>,
    request_headers: HeaderMap,
    principal: Option<Extension<Principal>>,
    committing: Option<Extension<Committing>>,
    ApiJsonBytes(req, body): ApiJsonBytes<CreateInteraction>,
) -> Result<Response, ApiError> {
    let app = state.app();
    let principal_ref = principal.as_ref().map(|Extension(p)| p);
    // Creates have no interaction yet: their keys are scoped by the collection (and the caller).
    let keyed = idempotency::keyed(
        &request_headers,
        "/v1/interactions",
        principal_ref,
        "POST /v1/interactions",
        &body,
    )?;
    let _claim = match start(app, &keyed).await? {
        Ok(claim) => claim,
        Err(replay) => return Ok(replay),
    };
    let mut templates = BTreeMap::new();
    for (feature, spec) in &req.features {
        let template = app
            .frameworks()
            .template(&spec.framework)
            .await?
            .ok_or_else(|| {
                Problem::invalid(
                    format!("features.{feature}.framework"),
                    format!("no framework with id {:?}", spec.framework),
                )
            })?;
        templates.insert(feature.clone(), template);
    }
    let id = Service::interaction_id();
    let new = req.resolve(&id, &templates)?;
    let who = name(&principal);
    let features = new
        .features
        .into_iter()
        .filter_map(|(feature, resolved)| {
            let template = templates.get(&feature)?.clone();
            Some(NewFeature {
                name: feature,
                template,
                resolved: resolved.by(who),
            })
        })
        .collect();
    let respond = |st: &InteractionState| {
        idempotency::stored(StatusCode::CREATED, &created_headers(st), &plain_view(st))
    };
    let outcome = app
        .create_interaction(
            id,
            features,
            new.labels,
            new.creation.by(who),
            write(keyed, &respond, committing),
        )
        .await?;
    let st = match outcome {
        Outcome::Done(st) => st,
        Outcome::Replayed(record) => return Ok(idempotency::replay(record)),
    };
    observe(&state, &st);
    Ok((
        StatusCode::CREATED,
        created_headers(&st),
        Json(plain_view(&st)),
    )
        .into_response())
}

/// `ETag` and `Location` of a created interaction.
fn created_headers(st: &InteractionState) -> HeaderMap {
    let location = format!("/v1/interactions/{}", st.record.id);
    headers(st.record.version, Some(&location))
}

/// Lists interactions carrying every label given, newest first by creation.
#[utoipa::path(get, operation_id = "listInteractions", path = "/v1/interactions", tag = "interactions",
    params(InteractionQuery),
    responses((status = 200, description = "A page of interactions.", body = InteractionList), QueryErrors, ServerErrors))]
pub async fn list(
    State(state): State<AppState>,
    ApiQuery(q): ApiQuery<InteractionQuery>,
) -> Result<Json<InteractionList>, ApiError> {
    let n = limit(q.limit.as_deref())?;
    let labels = label_selectors(&q.label)?;
    // A cursor is bound to the label filter it was made for (`<fingerprint>.<ms>.<id>`).
    let mut sorted = labels.clone();
    sorted.sort();
    let scope = filter_fingerprint(&serde_json::json!(sorted));
    let after = q
        .cursor
        .as_deref()
        .map(|c| {
            let invalid = || Problem::invalid("cursor", "cursor is not one this list returned");
            let pos = decode_cursor('i', c)?;
            let mut parts = pos.splitn(3, '.');
            let (Some(found), Some(ms), Some(id)) = (parts.next(), parts.next(), parts.next())
            else {
                return Err(invalid());
            };
            if found != scope {
                return Err(foreign_cursor());
            }
            let ms = ms.parse::<i64>().map_err(|_| invalid())?;
            Ok::<_, Problem>((ms, id.to_string()))
        })
        .transpose()?;
    let records = state.app().interactions(&labels, after, n + 1).await?;
    let (records, next) = page(records, n, 'i', |r| {
        format!("{scope}.{}.{}", r.created_ms, r.id)
    });
    let items = records.iter().map(summary).collect();
    Ok(Json(InteractionList { items, next }))
}

/// The interaction with every feature's decision: `decisions` are the robot's action
/// parameters (`{"repeat": "not_r", "speed": "slow"}`); with `explain=true` each feature's
/// explanation and summary too.
#[utoipa::path(get, operation_id = "getInteraction", path = "/v1/interactions/{id}", tag = "interactions",
    params(("id" = uuid::Uuid, Path, description = "Interaction id (UUID v7)"), DecisionQuery),
    responses(
        (status = 200, description = "The interaction.", body = InteractionView,
            headers(("ETag" = String, description = "The interaction's version, quoted"))),
        NotFoundError, QueryErrors, ServerErrors
    ))]
pub async fn get(
    State(state): State<AppState>,
    Path(id): Path<String>,
    ApiQuery(q): ApiQuery<DecisionQuery>,
) -> Result<Response, ApiError> {
    let explain = explain_level(&q)?;
    let st = state.app().interaction(&id).await?;
    let body = view(&state, &st, explain).await?;
    Ok((headers(st.record.version, None), Json(body)).into_response())
}

/// Applies one change set of observations and scores to every feature whose framework has the
/// named arguments, atomically (one transaction: every feature's event and the interaction's,
/// or nothing). An argument no feature has is a 422 naming it; a change one feature refuses
/// changes none; a change that would leave a shared observation different between features is
/// a 422 (`observation-conflict`). With `If-Match: "<version>"` only at that interaction version.
#[utoipa::path(patch, operation_id = "changeInteraction", path = "/v1/interactions/{id}", tag = "interactions",
    params(
        ("id" = uuid::Uuid, Path, description = "Interaction id (UUID v7)"),
        ("If-Match" = Option<String>, Header, nullable = false, pattern = r#"^\s*(\*|(W/)?"[^"]*"(\s*,\s*(W/)?"[^"]*")*)\s*$"#,
            example = json!("\"1\""),
            description = "The interaction ETag the change is based on, quoted as sent: \"3\""),
        IdempotencyKeyHeader
    ),
    request_body = InteractionChange,
    responses(
        (status = 200, description = "The interaction after the change.", body = InteractionView,
            headers(("ETag" = String, description = "The new version, quoted"),
                    ("Idempotent-Replayed" = String, description = "`true` when this repeats the remembered outcome of an earlier request with the same Idempotency-Key"))),
        NotFoundError, JsonBodyErrors, ConditionalBodyErrors, IdempotencyErrors,
        InteractionChangeErrors, ServerErrors
    ))]
pub async fn patch(
    State(state): State<AppState>,
    Path(id): Path<String>,
    request_headers: HeaderMap,
    principal: Option<Extension<Principal>>,
    committing: Option<Extension<Committing>>,
    ApiJsonBytes(change, body): ApiJsonBytes<InteractionChange>,
) -> Result<Response, ApiError> {
    let app = state.app();
    let principal_ref = principal.as_ref().map(|Extension(p)| p);
    let keyed = idempotency::keyed(
        &request_headers,
        &id,
        principal_ref,
        "PATCH /v1/interactions/{id}",
        &body,
    )?;
    let precondition = if_match(&state, &id, &request_headers).await?;
    let _claim = match start(app, &keyed).await? {
        Ok(claim) => claim,
        Err(replay) => return Ok(replay),
    };
    let respond = |st: &InteractionState| {
        idempotency::stored(
            StatusCode::OK,
            &headers(st.record.version, None),
            &plain_view(st),
        )
    };
    let outcome = app
        .apply_interaction(
            &id,
            precondition.as_ref().map(|p| p as Precondition<'_>),
            |st| {
                let sessions = st
                    .features
                    .iter()
                    .filter_map(|(f, e)| e.as_ref().map(|e| (f.clone(), &*e.session)))
                    .collect();
                resolve_interaction_change(&sessions, &change).map(|r| r.by(name(&principal)))
            },
            write(keyed, &respond, committing),
        )
        .await?;
    let st = match outcome {
        Outcome::Done(st) => st,
        Outcome::Replayed(record) => return Ok(idempotency::replay(record)),
    };
    observe(&state, &st);
    Ok((headers(st.record.version, None), Json(plain_view(&st))).into_response())
}

/// Deletes an interaction, its log and every session of it; each session's erasure is recorded
/// (`GET /v1/erasures`, naming the interaction). With `If-Match`, only at that version.
#[utoipa::path(delete, operation_id = "deleteInteraction", path = "/v1/interactions/{id}", tag = "interactions",
    params(
        ("id" = uuid::Uuid, Path, description = "Interaction id (UUID v7)"),
        ("If-Match" = Option<String>, Header, nullable = false, pattern = r#"^\s*(\*|(W/)?"[^"]*"(\s*,\s*(W/)?"[^"]*")*)\s*$"#,
            example = json!("\"1\""),
            description = "The interaction ETag the deletion is based on, quoted as sent: \"3\""),
        DeleteQuery
    ),
    responses((status = 204, description = "Erased with its sessions; an erasure record per session is written."),
        NotFoundError, PreconditionError, QueryErrors, ServerErrors))]
pub async fn delete(
    State(state): State<AppState>,
    Path(id): Path<String>,
    request_headers: HeaderMap,
    principal: Option<Extension<Principal>>,
    ApiQuery(q): ApiQuery<DeleteQuery>,
) -> Result<StatusCode, ApiError> {
    let precondition = if_match(&state, &id, &request_headers).await?;
    let (actor, on_behalf_of) = acting(&principal, q.actor)?;
    state
        .app()
        .delete_interaction(
            &id,
            precondition.as_ref().map(|p| p as Precondition<'_>),
            actor,
            on_behalf_of,
        )
        .await?;
    Ok(StatusCode::NO_CONTENT)
}

/// The interaction's own log, oldest first: each accepted change with the session versions it
/// produced (version 1 is the creation).
#[utoipa::path(get, operation_id = "listInteractionEvents", path = "/v1/interactions/{id}/events", tag = "interactions",
    params(("id" = uuid::Uuid, Path, description = "Interaction id (UUID v7)"), InteractionEventQuery),
    responses((status = 200, description = "A page of events.", body = InteractionEventList), NotFoundError, QueryErrors, ServerErrors))]
pub async fn events(
    State(state): State<AppState>,
    Path(id): Path<String>,
    ApiQuery(q): ApiQuery<InteractionEventQuery>,
) -> Result<Json<InteractionEventList>, ApiError> {
    let n = limit(q.limit.as_deref())?;
    let mut after = version_bound(q.after_version.as_deref(), "after_version")?.unwrap_or(0);
    if let Some(c) = q.cursor.as_deref() {
        let at = decode_cursor('v', c)?
            .parse::<i64>()
            .map_err(|_| Problem::invalid("cursor", "cursor is not one this list returned"))?;
        after = after.max(at);
    }
    let events = state.app().interaction_events(&id, after, n + 1).await?;
    let (events, next) = page(events, n, 'v', |e| e.version.to_string());
    let items = events.iter().map(event_view).collect();
    Ok(Json(InteractionEventList { items, next }))
}

/// Streams the interaction's accepted changes: one SSE event `change` per change (its `id` the
/// interaction version, its data an InteractionStreamEvent). Reconnect with `Last-Event-ID` to
/// resume after the last event received. Ends with `deleted` when the interaction is erased,
/// `lagged` when the client fell too far behind, or `shutdown`. Each feature's session has its
/// own stream too (`GET /v1/sessions/{id}/stream`).
#[utoipa::path(get, operation_id = "streamInteraction", path = "/v1/interactions/{id}/stream", tag = "interactions",
    params(
        ("id" = uuid::Uuid, Path, description = "Interaction id (UUID v7)"),
        ("Last-Event-ID" = Option<u64>, Header, description = "The last version received; the stream resumes after it"),
        InteractionStreamQuery
    ),
    responses(
        (status = 200, description = "An SSE stream of `change` events (data: InteractionStreamEvent).",
            content_type = "text/event-stream", body = String),
        (status = 422, description = "`Last-Event-ID` or `after_version` is not a version, or `after_version` is ahead of the interaction; `field` names it. (A `Last-Event-ID` ahead of it resumes from now.)",
            content_type = "application/problem+json", body = Problem),
        NotFoundError, ServerErrors
    ))]
pub async fn stream(
    State(state): State<AppState>,
    Path(id): Path<String>,
    request_headers: HeaderMap,
    ApiQuery(q): ApiQuery<InteractionStreamQuery>,
) -> Result<Response, ApiError> {
    let resume = resume_after(
        &request_headers,
        q.after_version.as_deref(),
        "after_version",
    )?;
    super::stream::interaction_stream(&state, id, resume).await
}
