//! Frameworks (templates): create, list, get.

use axum::extract::{Path, State};
use axum::http::{HeaderMap, HeaderValue, StatusCode, header};
use axum::response::{IntoResponse, Response};
use axum::{Extension, Json};
use serde::{Deserialize, Serialize};

use super::AppState;
use super::auth::Principal;
use super::error::{
    ApiError, ConflictError, IdempotencyErrors, JsonBodyErrors, NotFoundError, QueryErrors,
    ServerErrors,
};
use super::extract::{ApiJsonBytes, ApiQuery, decode_cursor, encode_cursor, limit};
use super::idempotency::{self, IdempotencyKeyHeader, start, write};
use crate::api::dto::{ArgumentDto, RelationDto};
use crate::api::framework::{FrameworkSpec, UserDto};
use crate::app::store::FrameworkRecord;
use crate::app::{Committing, Outcome};
use crate::mup::TiePolicy;
use crate::qbaf::SemanticsKind;

/// A stored framework: its specification, as created, plus where it came from. Every list is
/// sent (empty when the framework has none); optional settings only when they were given.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
pub struct FrameworkView {
    #[schema(example = "frailty-repeat")]
    pub id: String,
    pub name: String,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(nullable = false)]
    pub description: Option<String>,
    /// Default semantics of its sessions (quadratic_energy when absent).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(nullable = false)]
    pub semantics: Option<SemanticsKind>,
    /// Default tie policy of its sessions (`report` when absent).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(nullable = false)]
    pub tie_policy: Option<TiePolicy>,
    /// Option arguments, in option order.
    pub options: Vec<ArgumentDto>,
    pub users: Vec<UserDto>,
    /// Every non-option argument that may occur in a session.
    pub arguments: Vec<ArgumentDto>,
    pub relations: Vec<RelationDto>,
    /// Shipped with the server (e.g. `frailty-repeat`).
    pub builtin: bool,
    /// RFC 3339, UTC.
    #[schema(format = DateTime)]
    pub created_at: String,
}

/// A page of frameworks, in id order.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
pub struct FrameworkList {
    pub items: Vec<FrameworkView>,
    /// Cursor of the next page; null on the last.
    #[schema(required = true)]
    pub next: Option<String>,
}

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

impl From<FrameworkRecord> for FrameworkView {
    fn from(r: FrameworkRecord) -> Self {
        let spec = FrameworkSpec::from(&r.def);
        FrameworkView {
            id: spec.id,
            name: spec.name,
            description: spec.description,
            semantics: spec.semantics,
            tie_policy: spec.tie_policy,
            options: spec.options,
            users: spec.users,
            arguments: spec.arguments,
            relations: spec.relations,
            builtin: r.builtin,
            created_at: r.created_at,
        }
    }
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
