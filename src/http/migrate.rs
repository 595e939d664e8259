//! Audited migration (issue 24 item 4): `POST /v1/sessions/{id}/migrate` moves one session onto
//! another revision of its framework; `POST /v1/frameworks/{id}/migrate` moves a bounded batch of
//! the sessions on one revision. Handlers extract, call `app`, and render.

use axum::extract::{Path, State};
use axum::http::HeaderMap;
use axum::response::{IntoResponse, Response};
use axum::{Extension, Json};

use super::AppState;
use super::auth::Principal;
use super::common::{acting, if_match, label_selectors, session_headers};
use super::error::{
    ApiError, ConditionalBodyErrors, InteractionChangeErrors, JsonBodyErrors, MigrationConflict,
    NotFoundError, ServerErrors,
};
use super::extract::{ApiJson, decode_cursor, encode_cursor};
use super::interactions;
use crate::api::Problem;
use crate::api::session::SessionView;
use crate::api::views::migrations::{
    MigrateBatchRequest, MigrateInteractionRequest, MigrateRequest, MigratedSession,
    MigrationBatchView, MigrationView, RefusedMigration,
};
use crate::app::impact::decision_changed;
use crate::app::sessions::Precondition;
use crate::app::sessions::migrate::{BatchQuery, Migration, Migrator};

/// Who asks ([`acting`]).
fn migrator(
    principal: &Option<Extension<Principal>>,
    actor: Option<String>,
) -> Result<Migrator, ApiError> {
    let (actor, on_behalf_of) = acting(principal, actor)?;
    Ok(Migrator {
        actor,
        on_behalf_of,
    })
}

fn revision_number(n: u64, field: &str) -> Result<i64, ApiError> {
    i64::try_from(n).ok().filter(|&n| n >= 1).ok_or_else(|| {
        Problem::invalid(field, format!("{field} is a revision number from 1")).into()
    })
}

/// Moves the session onto `revision` of its framework as one event of its log ("framework
/// revised r1 → r2", with the decision it leads to and a change explanation of the move, before
/// on the old revision and after on the new). Arguments the revision no longer has are
/// deactivated and named in the event. A state that cannot be carried (a preference on a
/// removed option, an added argument the revision declares differently, …) is a 422 naming why,
/// and nothing changes; a feature of an interaction is a 409 (its features move together).
/// Migrating onto the revision the session runs on writes nothing (200, `migrated: false`).
/// With `If-Match: "<version>"`, only if the session is still at that version.
#[utoipa::path(post, operation_id = "migrateSession", path = "/v1/sessions/{id}/migrate", tag = "sessions",
    params(
        ("id" = uuid::Uuid, Path, description = "Session id (UUID v7)"),
        ("If-Match" = Option<String>, Header, nullable = false, pattern = r#"^\s*(\*|(W/)?"[^"]*"(\s*,\s*(W/)?"[^"]*")*)\s*$"#,
            example = json!("\"1\""),
            description = "The ETag the migration is based on, quoted as sent: \"3\"")
    ),
    request_body = MigrateRequest,
    responses(
        (status = 200, description = "The session on its new revision, with the decision before and after.", body = MigrationView,
            headers(("ETag" = String, description = "The session's version, quoted"))),
        NotFoundError, JsonBodyErrors, ConditionalBodyErrors, MigrationConflict, ServerErrors
    ))]
pub async fn migrate_session(
    State(state): State<AppState>,
    Path(id): Path<String>,
    headers: HeaderMap,
    principal: Option<Extension<Principal>>,
    ApiJson(req): ApiJson<MigrateRequest>,
) -> Result<Response, ApiError> {
    let revision = revision_number(req.revision, "revision")?;
    let who = migrator(&principal, req.actor)?;
    let precondition = if_match(&state, &id, &headers).await?;
    let app = state.app();
    let migration = app
        .migrate(
            &id,
            revision,
            &who,
            precondition.as_ref().map(|p| p as Precondition<'_>),
        )
        .await?;
    let (after, before, migrated, deactivated) = match migration {
        Migration::AlreadyOn(entry) => (entry.clone(), entry, false, Vec::new()),
        Migration::Moved {
            entry,
            before,
            deactivated,
        } => (entry, before, true, deactivated),
    };
    let view = MigrationView {
        migrated,
        from: before.session.revision(),
        to: after.session.revision(),
        deactivated,
        decision_before: (&before.decision).into(),
        decision_after: (&after.decision).into(),
        decision_changed: decision_changed(&before.decision.decision, &after.decision.decision),
        explanation: migrated.then(|| {
            format!(
                "/v1/sessions/{id}/events/{}/explanation",
                after.meta.version
            )
        }),
        session: SessionView::new(&after.meta, &after.session, &after.decision),
    };
    let headers = session_headers(after.meta.version, &after.decision.decision_id, None);
    Ok((headers, Json(view)).into_response())
}

/// Moves one bounded batch of the framework's sessions running on revision `from` (optionally
/// only those with the given labels) onto `to`, each as its own audited event (as
/// `POST /v1/sessions/{id}/migrate`). Idempotent: moved sessions no longer run on `from`; give
/// `next` as `cursor` for the next batch (it passes the refused ones), until it is null.
#[utoipa::path(post, operation_id = "migrateFramework", path = "/v1/frameworks/{id}/migrate", tag = "frameworks",
    params(("id" = String, Path, description = "Framework id")),
    request_body = MigrateBatchRequest,
    responses(
        (status = 200, description = "The batch: sessions moved, sessions refused with why, and where the next batch starts.", body = MigrationBatchView),
        NotFoundError, JsonBodyErrors, ServerErrors
    ))]
pub async fn migrate_framework(
    State(state): State<AppState>,
    Path(id): Path<String>,
    principal: Option<Extension<Principal>>,
    ApiJson(req): ApiJson<MigrateBatchRequest>,
) -> Result<Json<MigrationBatchView>, ApiError> {
    let from = revision_number(req.from, "from")?;
    let to = revision_number(req.to, "to")?;
    let labels = label_selectors(&req.label)?;
    let limit = match req.limit {
        None => 100,
        Some(n @ 1..=1000) => n,
        Some(_) => return Err(Problem::invalid("limit", "limit is from 1 to 1000").into()),
    };
    let after = req
        .cursor
        .as_deref()
        .map(|c| {
            let pos = decode_cursor('m', c)?;
            pos.split_once('.')
                .and_then(|(ms, sid)| Some((ms.parse::<i64>().ok()?, sid.to_string())))
                .ok_or_else(|| Problem::invalid("cursor", "cursor is not one a batch returned"))
        })
        .transpose()?;
    let who = migrator(&principal, req.actor)?;
    let batch = state
        .app()
        .migrate_batch(
            BatchQuery {
                framework: id,
                from,
                to,
                labels,
                after,
                limit,
            },
            &who,
        )
        .await?;
    Ok(Json(MigrationBatchView {
        migrated: batch
            .migrated
            .iter()
            .map(|e| MigratedSession {
                id: e.meta.id.clone(),
                version: e.meta.version,
            })
            .collect(),
        refused: batch
            .refused
            .into_iter()
            .map(|(id, e)| RefusedMigration {
                id,
                problem: ApiError::from(e).problem(),
            })
            .collect(),
        next: batch
            .next
            .map(|(ms, sid)| encode_cursor('m', &format!("{ms}.{sid}"))),
    }))
}

/// An interaction after `POST /v1/interactions/{id}/migrate`.
#[derive(Clone, Debug, serde::Serialize, utoipa::ToSchema)]
pub struct InteractionMigrationView {
    /// False when every named feature ran on its revision already (nothing was written).
    pub migrated: bool,
    pub interaction: interactions::InteractionView,
}

/// Moves features of an interaction onto revisions of their frameworks in one transaction: each
/// named feature's session gets its migration event (as `POST /v1/sessions/{id}/migrate`), and
/// the interaction one event naming the sessions' new versions; when one feature cannot be
/// carried, nothing moves (422 naming `revisions.<feature>` and why). Naming only features that
/// already run on their revisions writes nothing (`migrated: false`). With `If-Match` on the
/// interaction's version.
#[utoipa::path(post, operation_id = "migrateInteraction", path = "/v1/interactions/{id}/migrate", tag = "interactions",
    params(
        ("id" = uuid::Uuid, Path, description = "Interaction id (UUID v7)"),
        ("If-Match" = Option<String>, Header, nullable = false, pattern = r#"^\s*(\*|(W/)?"[^"]*"(\s*,\s*(W/)?"[^"]*")*)\s*$"#,
            example = json!("\"1\""),
            description = "The interaction ETag the migration is based on, quoted as sent: \"3\"")
    ),
    request_body = MigrateInteractionRequest,
    responses(
        (status = 200, description = "The interaction with its features on their revisions.", body = InteractionMigrationView,
            headers(("ETag" = String, description = "The interaction's version, quoted"))),
        NotFoundError, JsonBodyErrors, ConditionalBodyErrors, InteractionChangeErrors, ServerErrors
    ))]
pub async fn migrate_interaction(
    State(state): State<AppState>,
    Path(id): Path<String>,
    headers: HeaderMap,
    principal: Option<Extension<Principal>>,
    ApiJson(req): ApiJson<MigrateInteractionRequest>,
) -> Result<Response, ApiError> {
    let mut revisions = std::collections::BTreeMap::new();
    for (feature, &n) in &req.revisions {
        revisions.insert(
            feature.clone(),
            revision_number(n, &format!("revisions.{feature}"))?,
        );
    }
    if revisions.is_empty() {
        return Err(
            Problem::invalid("revisions", "name at least one feature and its revision").into(),
        );
    }
    let who = migrator(&principal, req.actor)?;
    let precondition = if_match(&state, &id, &headers).await?;
    let app = state.app();
    let moved = app
        .migrate_interaction(
            &id,
            &revisions,
            &who,
            precondition.as_ref().map(|p| p as Precondition<'_>),
        )
        .await?;
    let (st, migrated) = match moved {
        Some(st) => (st, true),
        None => (app.interaction(&id).await?, false),
    };
    let view = InteractionMigrationView {
        migrated,
        interaction: interactions::plain_view(&st),
    };
    Ok((interactions::headers(st.record.version, None), Json(view)).into_response())
}
