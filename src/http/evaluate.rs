//! `POST /v1/evaluate`: stateless evaluation.

use axum::Json;
use axum::extract::State;

use super::AppState;
use super::error::{ApiError, JsonBodyErrors, ServerErrors};
use super::extract::ApiJson;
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
    // Explanations can take milliseconds to seconds: keep them off the async workers.
    let span = tracing::Span::current();
    let response = tokio::task::spawn_blocking(move || {
        span.in_scope(|| crate::service::evaluate::evaluate(&req))
    })
    .await
    .map_err(crate::app::AppError::Task)??;
    if let Some(d) = &response.decision {
        state.metrics().observe_decision(d.status);
    }
    Ok(Json(response))
}
