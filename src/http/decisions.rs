//! Past decisions: `GET /v1/decisions/{decision_id}` finds a decision by its id in the event log
//! and, when asked, explains the state of its version rebuilt from the log, with the numbers the
//! current-state decision gave at that version.

use crate::api::views::decisions::PastDecisionView;

use axum::Json;
use axum::extract::{Path, State};

use super::AppState;
use super::common::explain_level;
use super::error::{ApiError, NotFoundError, QueryErrors, ServerErrors};
use super::extract::ApiQuery;
use super::sessions::DecisionQuery;
use crate::api::unknowns::extras;
use crate::api::wire::Explanation;
use crate::explain::cost as units;

/// A decision by its `decision_id` (the one `X-Decision-Id` and the event log carry): its
/// session, version and time. `explain=true` rebuilds the state of that version from the event
/// log (the checkpoint at or before it, or the creation, and the events up to it) and explains
/// it; the numbers are those `GET /v1/sessions/{id}/decision` gave at that version. An erased
/// session's decisions are gone with it (404).
#[utoipa::path(get, operation_id = "getPastDecision", path = "/v1/decisions/{decision_id}", tag = "sessions",
    params(("decision_id" = uuid::Uuid, Path, description = "The decision's decision_id"), DecisionQuery),
    responses(
        (status = 200, description = "The decision and the version it was taken at.", body = PastDecisionView),
        NotFoundError, QueryErrors, ServerErrors
    ))]
pub async fn get(
    State(state): State<AppState>,
    Path(decision_id): Path<String>,
    ApiQuery(q): ApiQuery<DecisionQuery>,
) -> Result<Json<PastDecisionView>, ApiError> {
    let explain = explain_level(&q)?;
    // The unknowns' answer at that version, through the function the decision read uses.
    let (past, (result, extras)) = state
        .app()
        .past_decision_with(
            &decision_id,
            move |session| {
                let q = session.framework().qbaf();
                let unknowns = session.unknown().ids.len();
                (
                    explain,
                    units::unknowns(q.len(), q.relations().len(), unknowns, false),
                )
            },
            |session, result| {
                let u = session.unknown_indices();
                let unknown =
                    (!u.is_empty()).then(|| (&u[..], session.unknown().p_active.as_deref()));
                let evaluation = session.evaluate();
                let f = session.framework();
                let extras = extras(f, session.state(), &evaluation, unknown, false, false);
                (result, extras)
            },
        )
        .await?;
    let extras = extras?;
    Ok(Json(PastDecisionView {
        session_id: past.session_id,
        version: past.version,
        time: past.time,
        decision: (&result.decision).into(),
        strengths: result.strengths,
        explanation: result.explanation.as_ref().map(Explanation::from),
        determined: extras.determined,
        outcomes: extras.outcomes,
        relevant: extras.relevant,
    }))
}
