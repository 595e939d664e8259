//! Frameworks (templates): create, list, get.

use crate::api::views::frameworks::{FrameworkList, FrameworkView};
use axum::extract::{Path, State};
use axum::http::{HeaderMap, HeaderValue, StatusCode, header};
use axum::response::{IntoResponse, Response};
use axum::{Extension, Json};
use serde::Deserialize;

use super::AppState;
use super::auth::Principal;
use super::error::{
    ApiError, ConflictError, IdempotencyErrors, JsonBodyErrors, NotFoundError, QueryErrors,
    ServerErrors,
};
use super::extract::{ApiJsonBytes, ApiQuery, decode_cursor, encode_cursor, limit};
use super::idempotency::{self, IdempotencyKeyHeader, start, write};
use crate::api::framework::FrameworkSpec;
use crate::app::store::FrameworkRecord;
use crate::app::{Committing, Outcome};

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

/// `Location` of a created framework.
fn created_headers(record: &FrameworkRecord) -> HeaderMap {
    let mut headers = HeaderMap::new();
    if let Ok(v) = HeaderValue::from_str(&format!("/v1/frameworks/{}", record.def.id)) {
        headers.insert(header::LOCATION, v);
    }
    headers
}

/// Creates a framework after checking ids, scores and the MUP-QBAF structure rules. With
/// `Idempotency-Key`, a retry answers the first outcome (not a 409 for its own framework).
#[utoipa::path(post, operation_id = "createFramework", path = "/v1/frameworks", tag = "frameworks",
    params(IdempotencyKeyHeader),
    request_body = FrameworkSpec,
    responses(
        (status = 201, description = "Created.", body = FrameworkView,
            headers(("Location" = String, description = "/v1/frameworks/{id}"),
                    ("Idempotent-Replayed" = String, description = "`true` when this repeats the remembered outcome of an earlier request with the same Idempotency-Key"))),
        JsonBodyErrors, IdempotencyErrors, ConflictError, ServerErrors
    ))]
pub async fn create(
    State(state): State<AppState>,
    headers: HeaderMap,
    principal: Option<Extension<Principal>>,
    committing: Option<Extension<Committing>>,
    ApiJsonBytes(spec, body): ApiJsonBytes<FrameworkSpec>,
) -> Result<Response, ApiError> {
    state.config().limits.check_framework(&spec)?;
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
    let respond = |r: &FrameworkRecord| {
        idempotency::stored(
            StatusCode::CREATED,
            &created_headers(r),
            &FrameworkView::from(r.clone()),
        )
    };
    let record = match app
        .frameworks()
        .create_with(spec.template()?, write(keyed, &respond, committing))
        .await?
    {
        Outcome::Done(record) => record,
        Outcome::Replayed(record) => return Ok(idempotency::replay(record)),
    };
    let headers = created_headers(&record);
    Ok((
        StatusCode::CREATED,
        headers,
        Json(FrameworkView::from(record)),
    )
        .into_response())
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

/// One framework.
#[utoipa::path(get, operation_id = "getFramework", path = "/v1/frameworks/{id}", tag = "frameworks",
    params(("id" = String, Path, description = "Framework id")),
    responses((status = 200, description = "The framework.", body = FrameworkView), NotFoundError, ServerErrors))]
pub async fn get(
    State(state): State<AppState>,
    Path(id): Path<String>,
) -> Result<Json<FrameworkView>, ApiError> {
    Ok(Json(state.app().frameworks().get(&id).await?.into()))
}
