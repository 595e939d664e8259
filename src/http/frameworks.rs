//! Frameworks (templates): create, list, get.

use std::sync::Arc;

use crate::api::Problem;
use crate::api::suite::{framework_tests, stored_tests};
use crate::api::views::frameworks::{
    FrameworkList, FrameworkView, RevisionChanges, RevisionList, RevisionView, SuiteReportView,
};
use axum::extract::{Path, State};
use axum::http::{HeaderMap, HeaderValue, StatusCode, header};
use axum::response::{IntoResponse, Response};
use axum::{Extension, Json};
use serde::Deserialize;

use super::AppState;
use super::auth::Principal;
use super::error::{
    ApiError, IdempotencyErrors, JsonBodyErrors, NotFoundError, QueryErrors,
    RevisionPreconditionErrors, ServerErrors,
};
use super::extract::{
    ApiJsonBytes, ApiQuery, check_if_match, decode_cursor, encode_cursor, etag, if_match_allows,
    limit,
};
use super::idempotency::{self, IdempotencyKeyHeader, start, write};
use crate::api::framework::FrameworkSpec;
use crate::app::compute::Estimate;
use crate::app::frameworks::{Candidate, Precondition, Published};
use crate::app::store::FrameworkRecord;
use crate::app::{Committing, Outcome, RejectKind, Rejection};

/// `?limit=&cursor=`.
#[derive(Debug, Deserialize, utoipa::IntoParams)]
#[serde(deny_unknown_fields)]
#[into_params(parameter_in = Query)]
pub struct PageQuery {
    /// Items per page: default 100, larger than 1000 clamped to 1000.
    #[param(value_type = Option<u128>, minimum = 1)]
    pub limit: Option<String>,
    /// The `next` of the previous page.
    pub cursor: Option<String>,
}

/// `Location` and `ETag` of a framework revision.
fn revision_headers(record: &FrameworkRecord) -> HeaderMap {
    let mut headers = HeaderMap::new();
    if let Ok(v) = HeaderValue::from_str(&format!("/v1/frameworks/{}", record.def.id)) {
        headers.insert(header::LOCATION, v);
    }
    if let Ok(v) = HeaderValue::from_str(&etag(record.revision)) {
        headers.insert(header::ETAG, v);
    }
    headers
}

/// Creates a framework, or a new revision of an existing one (issue 24), after checking ids,
/// scores and the MUP-QBAF structure rules and running the test cases the body carries.
///
/// - A new id makes revision 1 (201).
/// - An existing id makes revision n + 1 (201), unless the body (framework and tests; the
///   `note` aside) is the latest revision's: then nothing is written and the latest is answered
///   (200).
/// - `If-Match: "n"` makes it conditional on the latest revision being n (412 otherwise, with the
///   current `ETag`; on an id with no framework every tag fails).
/// - A body carrying `tests` is refused (422 `test-failed`, `field` naming `tests[i]`) unless all
///   of them pass on the body's framework.
///
/// Sessions keep running on the revision they were created on until migrated. With
/// `Idempotency-Key`, a retry answers the first outcome.
#[utoipa::path(post, operation_id = "createFramework", path = "/v1/frameworks", tag = "frameworks",
    params(IdempotencyKeyHeader,
        ("If-Match" = Option<String>, Header, nullable = false, pattern = r#"^\s*(\*|(W/)?"[^"]*"(\s*,\s*(W/)?"[^"]*")*)\s*$"#,
            example = json!("\"1\""),
            description = "The revision the framework must be at, quoted (`\"2\"`): the `ETag` of `GET /v1/frameworks/{id}`")),
    request_body = FrameworkSpec,
    responses(
        (status = 201, description = "A new framework (revision 1) or a new revision.", body = FrameworkView,
            headers(("Location" = String, description = "/v1/frameworks/{id}"),
                    ("ETag" = String, description = "The revision, quoted"),
                    ("Idempotent-Replayed" = String, description = "`true` when this repeats the remembered outcome of an earlier request with the same Idempotency-Key"))),
        (status = 200, description = "The body is the latest revision's already: nothing was written.", body = FrameworkView,
            headers(("ETag" = String, description = "The revision, quoted"))),
        JsonBodyErrors, IdempotencyErrors, RevisionPreconditionErrors, ServerErrors
    ))]
pub async fn create(
    State(state): State<AppState>,
    headers: HeaderMap,
    principal: Option<Extension<Principal>>,
    committing: Option<Extension<Committing>>,
    ApiJsonBytes(spec, body): ApiJsonBytes<FrameworkSpec>,
) -> Result<Response, ApiError> {
    state.config().limits.check_framework(&spec)?;
    check_if_match(&headers)?;
    let app = state.app();
    let who = principal.as_ref().map(|Extension(p)| p);
    let keyed = idempotency::keyed(
        &headers,
        "/v1/frameworks",
        who,
        "POST /v1/frameworks",
        &body,
    )?;
    let _claim = match start(app, &keyed).await? {
        Ok(claim) => claim,
        Err(replay) => return Ok(replay),
    };
    let template = spec.template()?;
    if let Some(tests) = &spec.tests {
        let cases = framework_tests(&template, tests)?;
        let report = app.run_suite(Arc::new(template.clone()), cases).await?;
        if let Some(refusal) = report.refusal() {
            return Err(refusal.into());
        }
    }
    let candidate = Candidate {
        template,
        tests: spec.tests_text(),
        actor: who.map(|p| p.name.clone()),
        note: spec.note.clone(),
    };
    let conditional = headers.contains_key(header::IF_MATCH);
    // `*` and tags match an existing revision only (RFC 9110 §13.1.1).
    let precondition =
        move |latest: Option<i64>| latest.is_some_and(|r| if_match_allows(&headers, r));
    let respond = |p: &Published| {
        idempotency::stored(
            StatusCode::CREATED,
            &revision_headers(&p.record),
            &FrameworkView::from(p.record.clone()),
        )
    };
    let published = match app
        .frameworks()
        .publish(
            candidate,
            conditional.then_some(&precondition as Precondition<'_>),
            write(keyed, &respond, committing),
        )
        .await?
    {
        Outcome::Done(published) => published,
        Outcome::Replayed(record) => return Ok(idempotency::replay(record)),
    };
    let status = if published.created {
        StatusCode::CREATED
    } else {
        StatusCode::OK
    };
    let headers = revision_headers(&published.record);
    Ok((status, headers, Json(FrameworkView::from(published.record))).into_response())
}

/// Lists frameworks in id order.
#[utoipa::path(get, operation_id = "listFrameworks", path = "/v1/frameworks", tag = "frameworks",
    params(PageQuery),
    responses((status = 200, description = "A page of frameworks.", body = FrameworkList), QueryErrors, ServerErrors))]
pub async fn list(
    State(state): State<AppState>,
    ApiQuery(q): ApiQuery<PageQuery>,
) -> Result<Json<FrameworkList>, ApiError> {
    let n = limit(q.limit.as_deref())?;
    let after = q
        .cursor
        .as_deref()
        .map(|c| decode_cursor('f', c))
        .transpose()?;
    let mut records = state
        .app()
        .frameworks()
        .list(after.as_deref(), n + 1)
        .await?;
    let next = if records.len() > n as usize {
        records.truncate(n as usize);
        records.last().map(|r| encode_cursor('f', &r.def.id))
    } else {
        None
    };
    let items = records.into_iter().map(Into::into).collect();
    Ok(Json(FrameworkList { items, next }))
}

/// `?revision=` of a framework read.
#[derive(Debug, Deserialize, utoipa::IntoParams)]
#[serde(deny_unknown_fields)]
#[into_params(parameter_in = Query)]
pub struct RevisionQuery {
    /// A revision number; the latest when absent.
    #[param(value_type = Option<u64>, minimum = 1)]
    pub revision: Option<String>,
}

/// `?revision=` read as a number ≥ 1.
fn revision_param(raw: Option<&str>) -> Result<Option<i64>, ApiError> {
    raw.map(|r| {
        r.parse::<i64>().ok().filter(|&n| n >= 1).ok_or_else(|| {
            ApiError::from(
                Rejection::new(
                    RejectKind::InvalidQuery,
                    format!("revision must be a whole number from 1, not {r:?}"),
                )
                .with_field("revision"),
            )
        })
    })
    .transpose()
}

/// The revision a request names (the latest when none).
async fn record_at(
    state: &AppState,
    id: &str,
    revision: Option<i64>,
) -> Result<FrameworkRecord, ApiError> {
    let frameworks = state.app().frameworks();
    Ok(match revision {
        Some(n) => frameworks.get_at(id, n).await?,
        None => frameworks.get(id).await?,
    })
}

/// One framework: its latest revision, or `?revision=n`. The `ETag` is the revision.
#[utoipa::path(get, operation_id = "getFramework", path = "/v1/frameworks/{id}", tag = "frameworks",
    params(("id" = String, Path, description = "Framework id"), RevisionQuery),
    responses((status = 200, description = "The framework at that revision.", body = FrameworkView,
            headers(("ETag" = String, description = "The revision, quoted"))),
        QueryErrors, NotFoundError, ServerErrors))]
pub async fn get(
    State(state): State<AppState>,
    Path(id): Path<String>,
    ApiQuery(q): ApiQuery<RevisionQuery>,
) -> Result<Response, ApiError> {
    let record = record_at(&state, &id, revision_param(q.revision.as_deref())?).await?;
    let mut headers = HeaderMap::new();
    if let Ok(v) = HeaderValue::from_str(&etag(record.revision)) {
        headers.insert(header::ETAG, v);
    }
    Ok((headers, Json(FrameworkView::from(record))).into_response())
}

/// A framework's revisions, oldest first: who made each, when, its note and what it changed of
/// the one before.
#[utoipa::path(get, operation_id = "listFrameworkRevisions", path = "/v1/frameworks/{id}/revisions", tag = "frameworks",
    params(("id" = String, Path, description = "Framework id"), PageQuery),
    responses((status = 200, description = "A page of revisions.", body = RevisionList),
        QueryErrors, NotFoundError, ServerErrors))]
pub async fn revisions(
    State(state): State<AppState>,
    Path(id): Path<String>,
    ApiQuery(q): ApiQuery<PageQuery>,
) -> Result<Json<RevisionList>, ApiError> {
    let n = limit(q.limit.as_deref())?;
    let after = match q.cursor.as_deref() {
        Some(c) => decode_cursor('r', c)?.parse::<i64>().map_err(|_| {
            Problem::invalid("cursor", "cursor is not one this list returned as `next`")
        })?,
        None => 0,
    };
    let frameworks = state.app().frameworks();
    let mut records = frameworks.revisions(&id, after, n + 1).await?;
    let next = if records.len() > n as usize {
        records.truncate(n as usize);
        records
            .last()
            .map(|r| encode_cursor('r', &r.revision.to_string()))
    } else {
        None
    };
    // The first item's changes are of the revision before it.
    let mut previous: Option<FrameworkRecord> = match records.first() {
        Some(first) if first.revision > 1 => {
            Some(frameworks.get_at(&id, first.revision - 1).await?)
        }
        _ => None,
    };
    // Each diff is linear in its two revisions: off the async workers, admitted by that size
    // like every computation that grows with its input.
    let items = state
        .app()
        .compute_estimated(
            move || {
                let size = records.iter().chain(&previous).fold(
                    crate::explain::cost::Cost(0),
                    |total, r| {
                        let d = &r.def;
                        let arguments = d.options.len() + d.arguments.len() + d.users.len();
                        total.plus(crate::explain::cost::pass(arguments, d.relations.len()))
                    },
                );
                let estimate = Estimate::new(
                    size.plus(size),
                    "limit",
                    "ask for fewer revisions per page (limit)",
                );
                Ok(((previous.take(), records), estimate))
            },
            |(mut previous, records)| Ok(revision_views(&mut previous, records)),
        )
        .await?;
    Ok(Json(RevisionList { items, next }))
}

/// The views of `records` (in order), each with what changed of the one before it (`previous`
/// for the first).
fn revision_views(
    previous: &mut Option<FrameworkRecord>,
    records: Vec<FrameworkRecord>,
) -> Vec<RevisionView> {
    let mut items = Vec::with_capacity(records.len());
    for record in records {
        let changes = previous.as_ref().map(|p| {
            let diff = crate::app::revisions::diff(&p.def, &record.def);
            (
                diff.sentence(),
                RevisionChanges::new(diff, p.tests != record.tests),
            )
        });
        let summary = match &changes {
            Some((sentence, _)) => sentence.clone(),
            None => "The first revision.".to_string(),
        };
        items.push(RevisionView {
            revision: record.revision,
            created_at: record.created_at.clone(),
            actor: record.actor.clone(),
            note: record.note.clone(),
            changes: changes.map(|(_, c)| c),
            summary,
        });
        *previous = Some(record);
    }
    items
}

/// Runs the test cases a framework carries (its latest revision's, or `?revision=n`'s) on the
/// server: each case's outcome and the suite's coverage, the report `mupqbaf test --json` gives.
/// A revision without tests is a 422 naming `tests`.
#[utoipa::path(post, operation_id = "runFrameworkTests", path = "/v1/frameworks/{id}/tests", tag = "frameworks",
    params(("id" = String, Path, description = "Framework id"), RevisionQuery),
    responses((status = 200, description = "Every case's outcome and the coverage (`failed` > 0 when a case fails).", body = SuiteReportView),
        QueryErrors, NotFoundError, ServerErrors))]
pub async fn tests(
    State(state): State<AppState>,
    Path(id): Path<String>,
    ApiQuery(q): ApiQuery<RevisionQuery>,
) -> Result<Json<SuiteReportView>, ApiError> {
    let revision = revision_param(q.revision.as_deref())?;
    let record = record_at(&state, &id, revision).await?;
    let Some(text) = record.tests.as_deref() else {
        return Err(Problem::invalid(
            "tests",
            format!(
                "framework {id:?} revision {} carries no test cases: give them as `tests` in a \
                 new revision (POST /v1/frameworks)",
                record.revision
            ),
        )
        .into());
    };
    let cases = stored_tests(text).map_err(|e| ApiError::Internal(Box::new(e)))?;
    let app = state.app();
    let template = app.frameworks().template_at(&id, record.revision).await?;
    let resolved = framework_tests(&template, &cases)?;
    let report = app.run_suite(template, resolved).await?;
    Ok(Json(SuiteReportView::new(report, record.revision)))
}
