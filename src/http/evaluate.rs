//! `POST /v1/evaluate`: stateless evaluation.

use axum::Json;
use axum::extract::State;

use super::AppState;
use super::error::{ApiError, JsonBodyErrors, ServerErrors};
use super::extract::ApiJson;
use crate::app::AppError;
use crate::service::evaluate::{EvaluateRequest, EvaluateResponse};

/// Evaluates a QBAF (cyclic graphs allowed, solved iteratively) or, with `options`, a MUP-QBAF with a
/// MUPCR decision; optionally with explanations.
#[utoipa::path(post, operation_id = "evaluate", path = "/v1/evaluate", tag = "evaluate",
    request_body = EvaluateRequest,
    responses(
        (status = 200, description = "Strengths, and the decision when options were given.", body = EvaluateResponse),
        JsonBodyErrors, ServerErrors
    ))]
pub async fn evaluate(
    State(state): State<AppState>,
    ApiJson(req): ApiJson<EvaluateRequest>,
) -> Result<Json<EvaluateResponse>, ApiError> {
    state.config().limits.check_evaluate(&req)?;
    // Off the async workers, stopped at the deadline or when the client goes away; large or
    // explained requests wait their turn in the heavy-work queue.
    let response = state
        .app()
        .workers()
        .run(req.cost(), move || crate::service::evaluate::evaluate(&req))
        .await
        .map_err(AppError::from)??;
    if let Some(d) = &response.decision {
        state.metrics().observe_decision(d.status);
    }
    Ok(Json(response))
}
