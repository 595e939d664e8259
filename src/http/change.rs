//! Why did the robot change its mind? `POST /v1/evaluate/change` (two evaluate bodies), a session
//! event's change explanation, and what-if (a change set's decision, explanation and change
//! explanation, written nowhere).

use axum::Json;
use axum::extract::{Path, State as Extract};
use axum::http::HeaderMap;

use super::AppState;
use super::error::{
    ApiError, ConditionalBodyErrors, EvaluateBodyErrors, JsonBodyErrors, NotFoundError,
    ServerErrors, WhatIfConflict,
};
use super::extract::ApiJson;
use crate::api::change::{
    ChangeExplanationView, ChangeRequest, WhatIfView, explain_sessions, parse_change, what_if_view,
};
use crate::api::session::ChangeSet;
use crate::app::AppError;
use crate::app::sessions::Precondition;

/// Explains why the decision of `after` differs from that of `before` (two `POST /v1/evaluate`
/// bodies with the same options and semantics): both decisions, whether the options' order
/// changed, and the minimal sufficient, counterfactual and necessary sets of arguments
/// (Kampik, Čyras & Ruiz Alarcón 2024), each counterfactual with a sentence.
///
/// A change explanation reads each state as the QBAF of its present arguments: an argument a
/// framework declares but a session has not activated is the same as one a request leaves out, so
/// `POST /v1/evaluate/change`, a session event's explanation and what-if give the same sets for the
/// same change. Undoing an argument restores its presence, base score and relations into arguments
/// the earlier state has; a relation into an argument only the new state has belongs to that new
/// argument, and a relation into an argument only the earlier state had comes back only when both
/// its ends are undone. This is the reversal of the authors' library QBAF-Py: a new argument `n`
/// that `a` supports is explained by `{n}` alone, because the support arrived with `n`; undoing the
/// withdrawal of `n` needs both `n` and `a`'s support of it (sufficient `{a}`, `{n}`, counterfactual
/// `{a, n}`). The search checks subsets by increasing size within a 2 s time budget, is exact while
/// the budget lasts, and reports what it covered in `search`.
#[utoipa::path(post, operation_id = "evaluateChange", path = "/v1/evaluate/change", tag = "evaluate",
    request_body = ChangeRequest,
    responses(
        (status = 200, description = "Both decisions and the explanations of the change.", body = ChangeExplanationView),
        EvaluateBodyErrors, ServerErrors
    ))]
pub async fn evaluate(
    Extract(state): Extract<AppState>,
    ApiJson(req): ApiJson<ChangeRequest>,
) -> Result<Json<ChangeExplanationView>, ApiError> {
    let limits = &state.config().limits;
    limits.check_evaluate(&req.before)?;
    limits.check_evaluate(&req.after)?;
    let view = state
        .app()
        .compute_estimated(
            move || {
                let sides = parse_change(&req)?;
                let estimate = sides.estimate();
                Ok((sides, estimate))
            },
            |sides| Ok(sides.explain()),
        )
        .await?;
    Ok(Json(view))
}

/// Why the decision at `version` is what it is, against `version − 1`: the change explanation of
/// the event at `version`, both states rebuilt from the event log (as for past decisions); the
/// creation (version 1) against the framework's initial state. Events whose decision differs
/// from the previous one link here (`explanation`). 404 for versions the session does not have.
#[utoipa::path(get, operation_id = "getEventExplanation", path = "/v1/sessions/{id}/events/{version}/explanation", tag = "sessions",
    params(
        ("id" = uuid::Uuid, Path, description = "Session id (UUID v7)"),
        ("version" = i64, Path, description = "The event's version (1 = the creation)", example = 1)
    ),
    responses(
        (status = 200, description = "The change from version − 1 to version, explained.", body = ChangeExplanationView),
        NotFoundError, ServerErrors
    ))]
pub async fn event_explanation(
    Extract(state): Extract<AppState>,
    Path((id, version)): Path<(String, String)>,
) -> Result<Json<ChangeExplanationView>, ApiError> {
    // A version that is not a number names no event (404, like an unknown session).
    let Ok(version) = version.parse::<i64>() else {
        return Err(AppError::NotFound {
            what: "change at version",
            id: format!("{id}/events/{version}"),
        }
        .into());
    };
    let view = state
        .app()
        .change_at(&id, version, |before, after| {
            explain_sessions(before, after)
        })
        .await?;
    Ok(Json(view))
}

/// Tries a change set (the body of `PATCH /v1/sessions/{id}`) on the session's current state and
/// answers the decision, explanation and change explanation it would lead to. Writes nothing: no
/// new version, no event, no stream notice. Invalid change sets are refused with 422 as `PATCH`
/// refuses them, and a change a feature of an interaction may not make on its own with 409.
#[utoipa::path(post, operation_id = "whatIf", path = "/v1/sessions/{id}/what-if", tag = "sessions",
    params(
        ("id" = uuid::Uuid, Path, description = "Session id (UUID v7)"),
        ("If-Match" = Option<String>, Header, nullable = false, pattern = r#"^\s*(\*|(W/)?"[^"]*"(\s*,\s*(W/)?"[^"]*")*)\s*$"#,
            example = json!("\"1\""),
            description = "The ETag the change set is meant for, quoted: 412 when the session has moved on since")
    ),
    request_body = ChangeSet,
    responses(
        (status = 200, description = "What the change set would lead to.", body = WhatIfView),
        NotFoundError, JsonBodyErrors, ConditionalBodyErrors, WhatIfConflict, ServerErrors
    ))]
pub async fn what_if(
    Extract(state): Extract<AppState>,
    Path(id): Path<String>,
    headers: HeaderMap,
    ApiJson(change): ApiJson<ChangeSet>,
) -> Result<Json<WhatIfView>, ApiError> {
    let precondition = super::common::if_match(&state, &id, &headers).await?;
    let view = state
        .app()
        .what_if(
            &id,
            precondition.as_ref().map(|p| p as Precondition<'_>),
            &change,
            what_if_view,
        )
        .await?;
    Ok(Json(view))
}
