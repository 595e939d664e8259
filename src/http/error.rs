//! One error type for every handler, rendered as RFC 9457 `application/problem+json`; a middleware
//! that gives the same shape to responses axum and tower produce themselves (405, 404, timeouts); and
//! the OpenAPI descriptions of those errors.

use std::collections::BTreeMap;

use axum::extract::Request;
use axum::http::{HeaderValue, Method, StatusCode, header};
use axum::middleware::Next;
use axum::response::{IntoResponse, Response};
use utoipa::openapi::{ContentBuilder, Ref, RefOr, ResponseBuilder, response::Response as Doc};

use super::extract::etag;
use crate::api::Problem;
use crate::app::AppError;
use crate::app::store::StoreError;
use crate::app::work::WorkError;

/// The media type of problem documents.
pub const PROBLEM_JSON: &str = "application/problem+json";

/// Why a request failed.
// Errors travel once per failed request; boxing the problem would buy nothing.
#[allow(clippy::large_enum_variant)]
#[derive(Debug, thiserror::Error)]
pub enum ApiError {
    /// The client's fault, or a documented refusal (404, 409, 412, 422 ...).
    #[error("{0}")]
    Problem(Problem),
    /// The server failed (the database, a bug, an impossible state): logged once with its causes,
    /// answered with a 500 that reveals nothing internal.
    #[error("internal error")]
    Internal(#[source] Box<dyn std::error::Error + Send + Sync>),
    /// 412: the session is at `current`; the response carries its `ETag` so the client can
    /// re-read or rebase without another round trip.
    #[error("the session is at version {0}")]
    Stale(i64),
    /// 400 for an `If-Match` that is not an entity tag, with the current `ETag`.
    #[error("{0}")]
    Unmatchable(Problem, i64),
    /// A problem with `Retry-After` (seconds): the heavy-work queue is full (503), or a change
    /// kept losing the race for its session (409 `contended`).
    #[error("{0}")]
    Busy(Problem, u64),
}

impl From<Problem> for ApiError {
    fn from(p: Problem) -> Self {
        ApiError::Problem(p)
    }
}

impl From<crate::app::Rejection> for ApiError {
    fn from(r: crate::app::Rejection) -> Self {
        ApiError::Problem(Problem::from(&r))
    }
}

impl From<AppError> for ApiError {
    fn from(e: AppError) -> Self {
        match e {
            AppError::Rejected(r) => ApiError::Problem(Problem::from(&r)),
            AppError::NotFound { what, id } => ApiError::Problem(Problem::not_found(what, &id)),
            AppError::Stale { current } => ApiError::Stale(current),
            AppError::Exists(id) => ApiError::Problem(
                Problem::new(
                    409,
                    "framework-exists",
                    "Framework exists",
                    format!("a framework with id {id:?} exists already"),
                )
                .with_field("id"),
            ),
            AppError::Contended { what, id } => ApiError::Busy(
                Problem::new(
                    409,
                    "contended",
                    "Conflict",
                    format!(
                        "{what} {id} kept changing while this change was applied (other \
                         replicas' changes won every race for 5 s); nothing was written: retry"
                    ),
                ),
                1,
            ),
            AppError::KeyInFlight => ApiError::Problem(
                Problem::new(
                    409,
                    "idempotency-key-in-flight",
                    "Conflict",
                    "a request with this Idempotency-Key is still being processed; retry once it \
                     has completed to receive its outcome",
                )
                .with_field("Idempotency-Key"),
            ),
            AppError::KeyReused => ApiError::Problem(
                Problem::new(
                    422,
                    "idempotency-key-reused",
                    "Idempotency-Key reused",
                    "this Idempotency-Key was used for another request (another body, session or \
                     If-Match); use a new key for a new request",
                )
                .with_field("Idempotency-Key"),
            ),
            AppError::Store(StoreError::Full(source)) => {
                tracing::error!(error = %error_chain(source.as_ref()), "write refused: disk full");
                ApiError::Problem(Problem::new(
                    507,
                    "storage-full",
                    "Insufficient storage",
                    "the server's disk is full, so nothing was written; retry once space is freed \
                     (GET /readyz answers 200 again after the next successful write)",
                ))
            }
            AppError::Work(WorkError::Busy {
                retry_after,
                waiting,
            }) => ApiError::Busy(
                Problem::new(
                    503,
                    "busy",
                    "Service unavailable",
                    format!(
                        "the server is busy with {waiting} heavy computations (explanations, \
                         counterfactuals, analyses, large or cyclic graphs); retry after \
                         {retry_after} s"
                    ),
                ),
                retry_after,
            ),
            AppError::Work(WorkError::TimedOut(limit)) => ApiError::Problem(Problem::new(
                503,
                "timeout",
                "Service unavailable",
                format!(
                    "the computation took longer than {} s and was stopped; ask for less (fewer \
                     arguments, no counterfactuals, an explanation with `samples`, a coarser sweep)",
                    limit.as_secs()
                ),
            )),
            AppError::Work(WorkError::ShuttingDown) => ApiError::Problem(Problem::new(
                503,
                "shutting-down",
                "Service unavailable",
                "the server is shutting down and stopped this computation; retry on another \
                 replica or once it is back",
            )),
            other => ApiError::Internal(Box::new(other)),
        }
    }
}

/// 412: `If-Match` names another version than the current one.
fn stale(version: i64) -> Problem {
    Problem::new(
        412,
        "stale-version",
        "Precondition failed",
        format!(
            "If-Match does not match the current version {version} (ETag {})",
            etag(version)
        ),
    )
}

impl ApiError {
    pub fn not_found(what: &str, id: &str) -> Self {
        ApiError::Problem(Problem::not_found(what, id))
    }

    /// The problem document this error is shown as.
    pub fn problem(&self) -> Problem {
        match self {
            ApiError::Problem(p) => p.clone(),
            ApiError::Stale(current) => stale(*current),
            ApiError::Unmatchable(p, _) | ApiError::Busy(p, _) => p.clone(),
            ApiError::Internal(_) => Problem::new(
                500,
                "internal",
                "Internal server error",
                "the server could not complete the request; it has been logged",
            ),
        }
    }
}

/// An error and its causes, `outer: inner: innermost`.
pub fn error_chain(e: &(dyn std::error::Error + 'static)) -> String {
    let mut out = e.to_string();
    let mut cause = e.source();
    while let Some(c) = cause {
        out.push_str(": ");
        out.push_str(&c.to_string());
        cause = c.source();
    }
    out
}

impl IntoResponse for ApiError {
    fn into_response(self) -> Response {
        if let ApiError::Internal(e) = &self {
            // The one place an internal error is logged, inside the request's span.
            tracing::error!(error = %error_chain(e.as_ref()), "request failed");
        }
        let mut res = problem_response(&self.problem());
        if let ApiError::Stale(current) | ApiError::Unmatchable(_, current) = self
            && let Ok(v) = HeaderValue::from_str(&etag(current))
        {
            res.headers_mut().insert(header::ETAG, v);
        }
        if let ApiError::Busy(_, seconds) = self {
            res.headers_mut()
                .insert(header::RETRY_AFTER, HeaderValue::from(seconds));
        }
        res
    }
}

/// A problem document as a response with its status.
pub fn problem_response(p: &Problem) -> Response {
    let status = StatusCode::from_u16(p.status).unwrap_or(StatusCode::INTERNAL_SERVER_ERROR);
    let body = serde_json::to_vec(p).unwrap_or_default();
    (
        status,
        [(header::CONTENT_TYPE, HeaderValue::from_static(PROBLEM_JSON))],
        body,
    )
        .into_response()
}

/// Unknown routes: a 404 problem.
pub async fn unknown_route(method: Method, uri: axum::http::Uri) -> ApiError {
    Problem::new(
        404,
        "unknown-route",
        "Not found",
        format!("no route {method} {}", uri.path()),
    )
    .into()
}

/// Turns every error response that is not a problem document yet (axum's 405 with `Allow`, tower's
/// timeouts, rejected preflights) into one, keeping its status and headers.
pub async fn problem_for_bare_errors(req: Request, next: Next) -> Response {
    let limit = req.extensions().get::<super::extract::BodyLimit>().copied();
    let method = req.method().clone();
    let path = req.uri().path().to_string();
    let mut res = next.run(req).await;
    let status = res.status();
    let is_problem = res
        .headers()
        .get(header::CONTENT_TYPE)
        .is_some_and(|v| v.as_bytes().starts_with(PROBLEM_JSON.as_bytes()));
    if !(status.is_client_error() || status.is_server_error()) || is_problem {
        return res;
    }
    let title = status.canonical_reason().unwrap_or("Error");
    let (slug, detail) = match status {
        // axum adds the `Allow` header outside this layer; the detail points to it.
        StatusCode::METHOD_NOT_ALLOWED => (
            "method-not-allowed",
            format!(
                "{method} is not allowed on {path}; the Allow header lists the methods that are"
            ),
        ),
        StatusCode::SERVICE_UNAVAILABLE | StatusCode::REQUEST_TIMEOUT => (
            "timeout",
            format!("{method} {path} did not complete within the request timeout"),
        ),
        StatusCode::PAYLOAD_TOO_LARGE => ("too-large", super::extract::too_large(limit).detail),
        _ => ("http-error", format!("{method} {path}: {title}")),
    };
    let problem = Problem::new(status.as_u16(), slug, title, detail);
    let mut headers = std::mem::take(res.headers_mut());
    headers.remove(header::CONTENT_LENGTH);
    let mut out = problem_response(&problem);
    for (name, value) in headers.iter() {
        if name != header::CONTENT_TYPE {
            out.headers_mut().insert(name.clone(), value.clone());
        }
    }
    out
}

fn doc(description: &str) -> RefOr<Doc> {
    ResponseBuilder::new()
        .description(description)
        .content(
            PROBLEM_JSON,
            ContentBuilder::new()
                .schema(Some(Ref::from_schema_name("Problem")))
                .build(),
        )
        .build()
        .into()
}

fn responses(list: &[(&str, &str)]) -> BTreeMap<String, RefOr<Doc>> {
    list.iter()
        .map(|(status, description)| {
            let response = match *status {
                "412" => stale_doc(description),
                "400" if description.contains("invalid-if-match") => stale_doc(description),
                "503" => busy_doc(description),
                "409" if description.contains("`contended`") => doc_with_header(
                    description,
                    "Retry-After",
                    "Seconds to wait before retrying; sent with `contended`.",
                ),
                _ => doc(description),
            };
            (status.to_string(), response)
        })
        .collect()
}

/// A 412 also carries the current version as its `ETag`.
fn stale_doc(description: &str) -> RefOr<Doc> {
    doc_with_header(
        description,
        "ETag",
        "The session's current version, quoted: \"4\"",
    )
}

/// A 503 may carry `Retry-After`.
fn busy_doc(description: &str) -> RefOr<Doc> {
    doc_with_header(
        description,
        "Retry-After",
        "Seconds to wait before retrying; sent when the heavy-work queue is full (`busy`).",
    )
}

fn doc_with_header(description: &str, name: &str, meaning: &str) -> RefOr<Doc> {
    let mut header = utoipa::openapi::header::Header::default();
    header.description = Some(meaning.into());
    ResponseBuilder::new()
        .description(description)
        .header(name, header)
        .content(
            PROBLEM_JSON,
            ContentBuilder::new()
                .schema(Some(Ref::from_schema_name("Problem")))
                .build(),
        )
        .build()
        .into()
}

/// Errors of an endpoint that reads a JSON body.
pub struct JsonBodyErrors;

impl utoipa::IntoResponses for JsonBodyErrors {
    fn responses() -> BTreeMap<String, RefOr<Doc>> {
        responses(&[
            ("400", "The body is not well-formed JSON."),
            (
                "413",
                "The body exceeds the configured limit (default 2 MiB).",
            ),
            ("415", "The Content-Type is not application/json."),
            (
                "422",
                "The JSON is well-formed but a value is invalid; `field` names it (and `argument`, \
                 `arguments` or `relation` the ids at fault). A list or text above a server limit \
                 is `limit-exceeded`, with `limit` naming the limit and its value.",
            ),
        ])
    }
}

/// Errors of `POST /v1/evaluate`, which reads a JSON body or a `.bag` text body.
pub struct EvaluateBodyErrors;

impl utoipa::IntoResponses for EvaluateBodyErrors {
    fn responses() -> BTreeMap<String, RefOr<Doc>> {
        responses(&[
            (
                "400",
                "The body is not well-formed JSON, or not a well-formed `.bag` (`malformed-bag`, \
                 with `line` and `column`).",
            ),
            (
                "413",
                "The body exceeds the configured limit (default 2 MiB).",
            ),
            (
                "415",
                "The Content-Type is neither application/json nor text/plain.",
            ),
            (
                "422",
                "The body is well-formed but a value is invalid; `field` names it (and `argument`, \
                 `arguments` or `relation` the ids at fault; in a `.bag`, `line` and `column` the \
                 token and `field` the equivalent JSON path). A list or text above a server limit \
                 is `limit-exceeded`, with `limit` naming the limit and its value. Also a query \
                 parameter that is invalid or given with a JSON body (`invalid-query`).",
            ),
        ])
    }
}

/// Errors of an endpoint that validates query parameters.
pub struct QueryErrors;

impl utoipa::IntoResponses for QueryErrors {
    fn responses() -> BTreeMap<String, RefOr<Doc>> {
        responses(&[(
            "422",
            "A query parameter is invalid (unknown name, `limit` not a positive integer, a cursor \
             not from this list); `field` names it.",
        )])
    }
}

/// An id in the path names nothing.
pub struct NotFoundError;

impl utoipa::IntoResponses for NotFoundError {
    fn responses() -> BTreeMap<String, RefOr<Doc>> {
        responses(&[("404", "No resource has this id.")])
    }
}

/// The id exists already (listed after [`IdempotencyErrors`], whose 409 it extends).
pub struct ConflictError;

impl utoipa::IntoResponses for ConflictError {
    fn responses() -> BTreeMap<String, RefOr<Doc>> {
        responses(&[(
            "409",
            "A framework with this id exists already (`framework-exists`), or a request with this \
             Idempotency-Key is still in flight (`idempotency-key-in-flight`).",
        )])
    }
}

/// The refusals of a direct change to a session that is a feature of an interaction (listed
/// after [`IdempotencyErrors`], whose 409 it extends).
pub struct FeatureChangeErrors;

impl utoipa::IntoResponses for FeatureChangeErrors {
    fn responses() -> BTreeMap<String, RefOr<Doc>> {
        responses(&[(
            "409",
            "A request with this Idempotency-Key is still in flight (`idempotency-key-in-flight`); \
             or, without If-Match, other replicas' changes won every race for the session for 5 s \
             (`contended`, with `Retry-After`; nothing was written); or the session is a feature \
             of an interaction and the change would move an \
             observation other features share (`shared-observation`, `field` and `argument` \
             name it: change it with `PATCH /v1/interactions/{id}`), add an argument under an id \
             another feature has or a relation into a shared argument, or change the `interaction` or `feature` label \
             (`interaction-label`).",
        )])
    }
}

/// The refusal of `POST /v1/sessions/{id}/what-if` on a feature of an interaction.
pub struct WhatIfConflict;

impl utoipa::IntoResponses for WhatIfConflict {
    fn responses() -> BTreeMap<String, RefOr<Doc>> {
        responses(&[(
            "409",
            "The session is a feature of an interaction and the change set is one its own PATCH \
             refuses (`shared-observation`, `interaction-label`; `field` names it).",
        )])
    }
}

/// The refusal of erasing a session that is a feature of an interaction on its own.
pub struct FeatureDeleteConflict;

impl utoipa::IntoResponses for FeatureDeleteConflict {
    fn responses() -> BTreeMap<String, RefOr<Doc>> {
        responses(&[(
            "409",
            "The session is a feature of an interaction (`interaction-feature`): erase the \
             interaction, which erases all its sessions.",
        )])
    }
}

/// The refusals of a session's migration beyond its body's.
pub struct MigrationConflict;

impl utoipa::IntoResponses for MigrationConflict {
    fn responses() -> BTreeMap<String, RefOr<Doc>> {
        responses(&[(
            "409",
            "The session is a feature of an interaction (`interaction-feature`): migrate the \
             interaction (`POST /v1/interactions/{id}/migrate`), which moves its features \
             together; or other changes kept winning the race for the session (`contended`).",
        )])
    }
}

/// The refusals of `PATCH /v1/interactions/{id}` beyond its body's (listed after
/// [`IdempotencyErrors`], whose 409 it extends).
pub struct InteractionChangeErrors;

impl utoipa::IntoResponses for InteractionChangeErrors {
    fn responses() -> BTreeMap<String, RefOr<Doc>> {
        responses(&[(
            "409",
            "A request with this Idempotency-Key is still in flight (`idempotency-key-in-flight`); \
             or, without If-Match, other replicas' changes won every race for the interaction's \
             sessions for 5 s (`contended`, with `Retry-After`; nothing was written).",
        )])
    }
}

/// `If-Match` names an older version, or is malformed.
pub struct PreconditionError;

const STALE: &str = "`If-Match` does not match the session's current version: another change came \
    first (`stale-version`). The response's `ETag` header is the current version; re-read the \
    session and retry.";

const UNMATCHABLE: &str = "`If-Match` is not an entity tag (`invalid-if-match`): tags are quoted, \
    `If-Match: \"3\"`, as the `ETag` header sends them. The response's `ETag` header is the current \
    version.";

impl utoipa::IntoResponses for PreconditionError {
    fn responses() -> BTreeMap<String, RefOr<Doc>> {
        responses(&[("400", UNMATCHABLE), ("412", STALE)])
    }
}

/// The refusals of a framework revision beyond its body's: `If-Match` on the latest revision,
/// an existing id when a revision is conditional, and failing test cases.
pub struct RevisionPreconditionErrors;

impl utoipa::IntoResponses for RevisionPreconditionErrors {
    fn responses() -> BTreeMap<String, RefOr<Doc>> {
        responses(&[
            (
                "412",
                "`If-Match` does not name the framework's latest revision (`stale-version`; the \
                 response's `ETag` is the latest), or names one of an id with no framework.",
            ),
            (
                "409",
                "A request with this Idempotency-Key is still in flight \
                 (`idempotency-key-in-flight`), or other revisions kept taking the next number \
                 (`contended`).",
            ),
        ])
    }
}

/// [`PreconditionError`] of an endpoint that also reads a JSON body (listed after
/// [`JsonBodyErrors`], whose 400 it extends).
pub struct ConditionalBodyErrors;

impl utoipa::IntoResponses for ConditionalBodyErrors {
    fn responses() -> BTreeMap<String, RefOr<Doc>> {
        responses(&[
            (
                "400",
                &format!("The body is not well-formed JSON, or {UNMATCHABLE}"),
            ),
            ("412", STALE),
        ])
    }
}

/// The refusals of a write made with an `Idempotency-Key`.
pub struct IdempotencyErrors;

impl utoipa::IntoResponses for IdempotencyErrors {
    fn responses() -> BTreeMap<String, RefOr<Doc>> {
        responses(&[
            (
                "400",
                "The body is not well-formed JSON, or the Idempotency-Key header is not a quoted \
                 string of 1-255 visible ASCII characters (`invalid-idempotency-key`).",
            ),
            (
                "409",
                "A request with this Idempotency-Key is still in flight \
                 (`idempotency-key-in-flight`); retry once it has completed.",
            ),
            (
                "422",
                "The JSON is well-formed but a value is invalid; `field` names it (and `argument`, \
                 `arguments` or `relation` the ids at fault). Or the Idempotency-Key was used for \
                 another request (`idempotency-key-reused`, `field` is `Idempotency-Key`).",
            ),
        ])
    }
}

/// The refusals of an operation that needs a key when API keys are on (operations that list
/// [`ServerErrors`] have them already).
pub struct AuthErrors;

const UNAUTHORIZED: (&str, &str) = (
    "401",
    "With API keys on (`--api-keys`): no key, or a key the server does not know. \
     `WWW-Authenticate` says how to authenticate.",
);
const FORBIDDEN: (&str, &str) = (
    "403",
    "With API keys on: the key's role may not do this (robot < clinician < admin).",
);

impl utoipa::IntoResponses for AuthErrors {
    fn responses() -> BTreeMap<String, RefOr<Doc>> {
        responses(&[UNAUTHORIZED, FORBIDDEN])
    }
}

/// What every path can answer: a method it does not support (405, with `Allow`), a request head
/// over the limits (414, 431), and a connection beyond `--max-connections` (503).
pub struct MethodError;

const METHOD: (&str, &str) = (
    "405",
    "The path does not support this method; the `Allow` header lists those it does.",
);
const URI_TOO_LONG: (&str, &str) = (
    "414",
    "The request target (path and query) is longer than 8 KiB (`uri-too-long`, `limit` \
     `max_uri_bytes`).",
);
const HEADERS_TOO_LARGE: (&str, &str) = (
    "431",
    "The header section is larger than 16 KiB (names, values and 4 bytes per field; limit \
     `max_header_bytes`) or has more than 100 fields (`max_header_fields`): \
     `headers-too-large`. One beyond 64 KiB is refused without a body.",
);
const OVERLOADED: &str = "The server is at its connection limit (`too-many-connections`, \
    `--max-connections`; `Retry-After` and `Connection: close`).";

impl utoipa::IntoResponses for MethodError {
    fn responses() -> BTreeMap<String, RefOr<Doc>> {
        responses(&[METHOD, URI_TOO_LONG, HEADERS_TOO_LARGE, ("503", OVERLOADED)])
    }
}

/// Failures any endpoint can answer with.
pub struct ServerErrors;

impl utoipa::IntoResponses for ServerErrors {
    fn responses() -> BTreeMap<String, RefOr<Doc>> {
        responses(&[
            METHOD,
            URI_TOO_LONG,
            HEADERS_TOO_LARGE,
            UNAUTHORIZED,
            FORBIDDEN,
            (
                "500",
                "The server failed (e.g. the database); details are in its log, under the \
                 problem's `instance` (the request id).",
            ),
            (
                "507",
                "The server's disk is full: nothing was written (`storage-full`); `/readyz` is \
                 503 until a write succeeds again.",
            ),
            (
                "503",
                "The request did not complete within the request timeout (default 30 s; its \
                 computation was stopped and nothing was written: `timeout`; a change already \
                 handed to the commit is answered with its outcome instead, however long the \
                 commit takes), the heavy-work queue is full (`busy`, with `Retry-After`), the \
                 server is shutting down (`shutting-down`), or it is at its connection limit \
                 (`too-many-connections`, `--max-connections`; `Retry-After` and \
                 `Connection: close`).",
            ),
        ])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_full_disk_is_a_507_problem_and_other_store_errors_stay_internal() {
        let full = AppError::Store(StoreError::Full("disk".into()));
        let p = ApiError::from(full).problem();
        assert_eq!((p.status, p.type_.ends_with("storage-full")), (507, true));
        let other = AppError::Store(StoreError::Backend("io".into()));
        let e = ApiError::from(other);
        assert!(matches!(e, ApiError::Internal(_)));
        assert_eq!(e.problem().status, 500);
        // The internal cause stays out of the document.
        assert!(!e.problem().detail.contains("io"));
    }
}
