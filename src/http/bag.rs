//! Uncertainpy's `.bag` format over HTTP: `POST /v1/evaluate` with `Content-Type: text/plain`, and
//! `GET /v1/sessions/{id}/framework.bag`.

use axum::extract::{FromRequest, FromRequestParts, Path, Request, State};
use axum::http::{HeaderMap, HeaderValue, StatusCode, header};
use axum::response::{IntoResponse, Response};
use serde::Deserialize;

use super::AppState;
use super::error::{ApiError, NotFoundError, ServerErrors};
use super::extract::{ApiJson, ApiQuery, body_bytes, etag, media_type, not_modified};
use crate::api::Problem;
use crate::api::bag;
use crate::api::evaluate::EvaluateRequest;
use crate::qbaf::SemanticsKind;

/// The media type of a `.bag`, request and response.
pub const BAG_TEXT: &str = "text/plain; charset=utf-8";

/// Query parameters of `POST /v1/evaluate`, for a `.bag` body (which cannot say them itself).
#[derive(Debug, Default, Deserialize, utoipa::IntoParams)]
#[serde(deny_unknown_fields)]
#[into_params(parameter_in = Query)]
pub struct EvaluateQuery {
    /// With a `text/plain` (`.bag`) body only: the gradual semantics (default `quadratic_energy`).
    /// A JSON body names it in its `semantics` field instead.
    pub semantics: Option<SemanticsKind>,
    /// With an image `Accept` only: draw every argument (`true`) instead of the focused picture
    /// (the options and the active arguments with paths to them, at most 60) drawn by default.
    #[param(value_type = Option<bool>)]
    pub all: Option<String>,
}

/// A QBAF in Uncertainpy's `.bag` format, UTF-8: `arg(NAME, SCORE)`, `att(FROM, TO)` and
/// `sup(FROM, TO)`, one statement per line, each optionally ended by `.`; `%` starts a comment.
// Declared a binary string so generated clients send it as is (openapi-python-client has no
// plain-text body type).
#[derive(utoipa::ToSchema)]
#[schema(value_type = String, format = Binary)]
pub struct BagText(#[allow(dead_code)] String);

/// The body of `POST /v1/evaluate`: JSON (the default), or a `.bag` when the `Content-Type` is
/// `text/plain`, read into the JSON body of the same QBAF with the semantics of `?semantics=`.
pub struct EvaluateBody(pub EvaluateRequest, pub EvaluateQuery);

impl FromRequest<AppState> for EvaluateBody {
    type Rejection = ApiError;

    async fn from_request(req: Request, state: &AppState) -> Result<Self, ApiError> {
        let (mut parts, body) = req.into_parts();
        let ApiQuery(query) =
            ApiQuery::<EvaluateQuery>::from_request_parts(&mut parts, state).await?;
        let req = Request::from_parts(parts, body);
        if media_type(req.headers()) != "text/plain" {
            if query.semantics.is_some() {
                return Err(Problem::new(
                    422,
                    "invalid-query",
                    "Invalid query parameter",
                    "`semantics` in the query is for text/plain (.bag) bodies; a JSON body names it in its `semantics` field",
                )
                .with_field("semantics")
                .into());
            }
            let ApiJson(json) = ApiJson::from_request(req, state).await?;
            return Ok(Self(json, query));
        }
        let bytes = body_bytes(req, state).await?;
        let mut parsed = bag::parse_bytes(&bytes)?;
        parsed.semantics = query.semantics;
        Ok(Self(parsed, query))
    }
}

/// The session's current QBAF in Uncertainpy's `.bag` format: the active arguments (options
/// always) with their current base scores, and the relations between them. Inactive arguments are
/// left out with their relations (they take no part in the evaluation), and so are labels, users,
/// preferences and the semantics, which the format cannot carry: `POST /v1/evaluate` of this body
/// (with `?semantics=` the session's) gives the session's strengths.
#[utoipa::path(get, operation_id = "getSessionBag", path = "/v1/sessions/{id}/framework.bag", tag = "sessions",
    params(("id" = uuid::Uuid, Path, description = "Session id (UUID v7)"),
        ("If-None-Match" = Option<String>, Header, description = "An ETag held by the client: 304 when still current")),
    responses(
        (status = 200, description = "The session's QBAF as a `.bag`.", content_type = "text/plain", body = String,
            headers(("ETag" = String, description = "The session version, quoted")),
            example = "arg(r, 0.5).\narg(not_r, 0.5).\narg(CG1, 0.9).\natt(CG1, r).\nsup(CG1, not_r).\n"),
        (status = 304, description = "Not modified: the version in If-None-Match is current."),
        NotFoundError, ServerErrors
    ))]
pub async fn session_bag(
    State(state): State<AppState>,
    Path(id): Path<String>,
    request_headers: HeaderMap,
) -> Result<Response, ApiError> {
    let entry = state.app().get(&id).await?;
    let mut headers = HeaderMap::new();
    if let Ok(v) = HeaderValue::from_str(&etag(entry.meta.version)) {
        headers.insert(header::ETAG, v);
    }
    if not_modified(&request_headers, entry.meta.version) {
        return Ok((StatusCode::NOT_MODIFIED, headers).into_response());
    }
    headers.insert(header::CONTENT_TYPE, HeaderValue::from_static(BAG_TEXT));
    let text = bag::write(&bag::session_request(&entry.session));
    Ok((headers, text).into_response())
}
