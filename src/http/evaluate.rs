//! `POST /v1/evaluate`: stateless evaluation.

use axum::Json;
use axum::extract::State;
use axum::http::HeaderMap;
use axum::response::{IntoResponse, Response};

use super::AppState;
use super::bag::{BagText, EvaluateBody, EvaluateQuery};
use super::error::{ApiError, EvaluateBodyErrors, ServerErrors};
use super::extract::flag;
use super::pictures::{self, Answer};
use crate::api::Problem;
use crate::api::evaluate::{EvaluateRequest, EvaluateResponse};

/// Evaluates a QBAF (cyclic graphs allowed, solved iteratively) or, with `options`, a MUP-QBAF with a
/// MUPCR decision; optionally with explanations. A `text/plain` body is a QBAF in Uncertainpy's
/// `.bag` format (`arg(a, 0.5).`, `att(a, b).`, `sup(a, b).`, one per line), evaluated as the JSON
/// body of the same arguments and relations with the semantics of `?semantics=`.
///
/// With `Accept: image/svg+xml` (or `text/vnd.graphviz`) the answer is the picture of the evaluated
/// framework that `GET /v1/sessions/{id}/graph.svg` draws, its edges coloured by the explanation of
/// the decision (`Accept` is negotiated with q-values and wildcards; OpenAPI describes it by the
/// response's media types, not as a parameter).
#[utoipa::path(post, operation_id = "evaluate", path = "/v1/evaluate", tag = "evaluate",
    params(EvaluateQuery),
    request_body(content(
        (EvaluateRequest = "application/json"),
        (BagText = "text/plain", example = "arg(r, 0.5).\narg(not_r, 0.5).\narg(CR3, 0.5).\natt(CR3, r).\nsup(CR3, not_r).\n")
    )),
    responses(
        (status = 200, description = "Strengths, and the decision when options were given; or, by `Accept`, the picture (SVG or DOT).",
            content((EvaluateResponse = "application/json"), (String = "image/svg+xml"), (String = "text/vnd.graphviz"))),
        (status = 406, description = "`Accept` names none of application/json, image/svg+xml, text/vnd.graphviz (`not-acceptable`).", body = crate::api::Problem, content_type = "application/problem+json"),
        EvaluateBodyErrors, ServerErrors
    ))]
pub async fn evaluate(
    State(state): State<AppState>,
    headers: HeaderMap,
    EvaluateBody(req, query): EvaluateBody,
) -> Result<Response, ApiError> {
    let answer = pictures::negotiate(&headers)?;
    let all = flag(query.all.as_deref(), "all")?;
    state.config().limits.check_evaluate(&req)?;
    if let Answer::Picture(format) = answer {
        return pictures::evaluate(&state, req, format, all).await;
    }
    if query.all.is_some() {
        return Err(Problem::new(
            422,
            "invalid-query",
            "Invalid query parameter",
            "`all` is for picture answers (Accept: image/svg+xml or text/vnd.graphviz)",
        )
        .with_field("all")
        .into());
    }
    // Off the async workers, stopped at the deadline or when the client goes away; its cost is
    // estimated once it is validated: heavy work waits its turn in the heavy-work queue, work
    // that cannot finish before the deadline is refused at once.
    let response = state
        .app()
        .compute_estimated(
            move || Ok(req.estimated()?),
            |parsed| Ok(crate::api::evaluate::evaluate_parsed(&parsed)?),
        )
        .await?;
    if let Some(d) = &response.decision {
        state.metrics().observe_decision(d.status);
    }
    Ok(Json(response).into_response())
}
