//! Sensitivity analysis of a session (SPEC §7): every activation pattern of the free arguments,
//! optionally over a grid of one base score. The session is not modified.

use axum::Json;
use axum::extract::{Path, State as Extract};

use super::AppState;
use super::error::{ApiError, JsonBodyErrors, NotFoundError, ServerErrors};
use super::extract::ApiJson;
use crate::api::analysis::{
    AnalysisLimits, CombinationsRequest, CombinationsResponse, SweepRequest, SweepResponse,
};
use crate::app::Rejection;
use crate::app::work::Cost;
use crate::mup::{MupFramework, State};

/// Runs an analysis of session `id` as heavy work (it may enumerate millions of patterns) with the
/// server's limits.
async fn run<T: Send + 'static>(
    state: &AppState,
    id: &str,
    analysis: impl FnOnce(&MupFramework, &State, &AnalysisLimits) -> Result<T, Rejection>
    + Send
    + 'static,
) -> Result<Json<T>, ApiError> {
    let session = state.app().get(id).await?.session.clone();
    let limits = AnalysisLimits::new(state.config().max_patterns, state.config().max_points);
    let result = state
        .app()
        .compute(Cost::Heavy, move || {
            analysis(session.framework(), session.state(), &limits)
        })
        .await?;
    Ok(Json(result))
}

/// Enumerates every activation pattern of the free arguments (default: every non-option,
/// non-derived argument with a path to an option) under the session's preferences, base scores and
/// semantics, and counts the selected options and ties. Requests above the server's pattern limit
/// (`--max-patterns`, default 2^24) are refused with 422.
#[utoipa::path(post, operation_id = "analyzeCombinations", path = "/v1/sessions/{id}/analysis/combinations", tag = "sessions",
    params(("id" = uuid::Uuid, Path, description = "Session id (UUID v7)")),
    request_body = CombinationsRequest,
    responses(
        (status = 200, description = "Exact counts over all patterns.", body = CombinationsResponse),
        NotFoundError, JsonBodyErrors, ServerErrors
    ))]
pub async fn combinations(
    Extract(state): Extract<AppState>,
    Path(id): Path<String>,
    ApiJson(req): ApiJson<CombinationsRequest>,
) -> Result<Json<CombinationsResponse>, ApiError> {
    run(&state, &id, move |f, s, limits| {
        crate::api::analysis::combinations(f, s, &req, limits)
    })
    .await
}

/// The combination analysis repeated while one argument's base score runs over a grid
/// (`from + k·step` up to and including `to`). Refused with 422 above the pattern or point limits.
#[utoipa::path(post, operation_id = "analyzeSweep", path = "/v1/sessions/{id}/analysis/sweep", tag = "sessions",
    params(("id" = uuid::Uuid, Path, description = "Session id (UUID v7)")),
    request_body = SweepRequest,
    responses(
        (status = 200, description = "One exact combination analysis per grid point.", body = SweepResponse),
        NotFoundError, JsonBodyErrors, ServerErrors
    ))]
pub async fn sweep(
    Extract(state): Extract<AppState>,
    Path(id): Path<String>,
    ApiJson(req): ApiJson<SweepRequest>,
) -> Result<Json<SweepResponse>, ApiError> {
    run(&state, &id, move |f, s, limits| {
        crate::api::analysis::sweep(f, s, &req, limits)
    })
    .await
}
