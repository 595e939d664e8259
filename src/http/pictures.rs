//! Pictures of a framework as evaluated: `GET /v1/sessions/{id}/graph.svg|.dot` (the current
//! state), `GET /v1/decisions/{decision_id}/graph.svg|.dot` (the state of that version), and
//! `POST /v1/evaluate` with `Accept: image/svg+xml` or `text/vnd.graphviz`.
//!
//! Edges are coloured by their RAE contribution to the selected option, computed as the explain
//! endpoints compute it (same workers, same heavy-work queue). A picture whose explanation is
//! refused (queue full) or takes more than half the request timeout is drawn without colouring,
//! says so in its description, and carries no `ETag` (it is not the picture of that version a
//! cache should keep).

use std::marker::PhantomData;
use std::sync::Arc;

use axum::body::Bytes;
use axum::extract::{Path, State};
use axum::http::{HeaderMap, HeaderName, HeaderValue, StatusCode, header};
use axum::response::{IntoResponse, Response};
use serde::Deserialize;

use super::AppState;
use super::common::session_headers;
use super::error::{ApiError, NotFoundError, QueryErrors, ServerErrors};
use super::extract::{ApiQuery, flag, not_modified};
use crate::api::Problem;
use crate::api::evaluate::EvaluateRequest;
use crate::api::picture::{
    Format, drawing_cost, evaluate_picture, framework_picture, too_many_relations,
};
use crate::app::rejection::Rejection;
use crate::app::session::Session;
use crate::app::{AppError, DecisionResult, Explain};
use crate::explain::cost as units;

/// Why a picture is drawn without contributions when its explanation was cut or refused.
const CUT: &str = "the explanation did not finish in time (the server is busy or the framework \
                   is large); the decision's explain=true computes it";

/// The header naming the session a past decision belongs to.
pub const X_SESSION_ID: HeaderName = HeaderName::from_static("x-session-id");

/// A format as a type, so the SVG and DOT drawings of a session are memoised apart.
pub trait Kind: Send + Sync + 'static {
    const FORMAT: Format;
}

pub struct Svg;
pub struct Dot;

impl Kind for Svg {
    const FORMAT: Format = Format::Svg;
}

impl Kind for Dot {
    const FORMAT: Format = Format::Dot;
}

/// How much of the framework a picture draws, as a type, so the focused and the whole drawings
/// of a session are memoised apart.
pub trait Reach: Send + Sync + 'static {
    const ALL: bool;
}

/// The picture a reader needs (the default): see [`Format::draw`].
pub struct Focused;
/// Every argument (`?all=true`).
pub struct Whole;

impl Reach for Focused {
    const ALL: bool = false;
}

impl Reach for Whole {
    const ALL: bool = true;
}

/// `?all=`: draw every argument instead of the focused picture.
#[derive(Debug, Deserialize, utoipa::IntoParams)]
#[serde(deny_unknown_fields)]
#[into_params(parameter_in = Query)]
pub struct PictureQuery {
    /// Draw every argument; by default the picture is focused (the options and the active
    /// arguments with paths to them, and beyond 60 of them the most influential relations), with
    /// a note saying what was left out. A whole SVG beyond the
    /// server's size limit (20 MB) is refused (422 `limit-exceeded`, field `all`).
    #[param(value_type = Option<bool>)]
    pub all: Option<String>,
}

/// A drawn picture, or why it is refused (memoised with the session entry, like the decision
/// bodies).
struct Drawing<K, A>(Result<Bytes, Rejection>, PhantomData<(K, A)>);

/// Draws `session` with `result`'s explanation, or without one for `why`.
fn draw<K: Kind, A: Reach>(
    title: &str,
    session: &Session,
    result: &DecisionResult,
    why: Option<&str>,
) -> Drawing<K, A> {
    let evaluation = session.evaluate();
    let rae = match (why, &result.explanation) {
        (Some(why), _) => Err(why.to_string()),
        (None, Some(e)) => Ok(e),
        (None, None) => Err("no explanation was computed".to_string()),
    };
    let picture = framework_picture(
        title,
        session.framework(),
        session.state(),
        &evaluation,
        &result.decision.decision,
        rae,
    );
    Drawing(
        K::FORMAT.draw(&picture, A::ALL).map(Bytes::from),
        PhantomData,
    )
}

/// What drawing `session` at reach `A` costs (the explanation's cost is added by the caller).
fn drawing<A: Reach>(session: &Session) -> units::Cost {
    let q = session.framework().qbaf();
    drawing_cost(q.len(), q.relations().len(), A::ALL)
}

fn with_type(mut headers: HeaderMap, format: Format, body: Bytes) -> Response {
    headers.insert(
        header::CONTENT_TYPE,
        HeaderValue::from_static(format.content_type()),
    );
    (headers, body).into_response()
}

/// The body of a drawing, or its refusal.
fn drawn_body(result: &Result<Bytes, Rejection>) -> Result<Bytes, ApiError> {
    result
        .clone()
        .map_err(|r| ApiError::from(AppError::Rejected(r)))
}

async fn session_picture<K: Kind>(
    state: AppState,
    id: String,
    request_headers: HeaderMap,
    query: PictureQuery,
) -> Result<Response, ApiError> {
    if flag(query.all.as_deref(), "all")? {
        session_picture_at::<K, Whole>(state, id, request_headers).await
    } else {
        session_picture_at::<K, Focused>(state, id, request_headers).await
    }
}

async fn session_picture_at<K: Kind, A: Reach>(
    state: AppState,
    id: String,
    request_headers: HeaderMap,
) -> Result<Response, ApiError> {
    let app = state.app();
    let entry = app.get(&id).await?;
    let mut headers = session_headers(entry.meta.version, &entry.decision.decision_id, None);
    if not_modified(&request_headers, entry.meta.version) {
        return Ok((StatusCode::NOT_MODIFIED, headers).into_response());
    }
    let title: Arc<str> = format!(
        "Session {} ({}), version {}",
        entry.meta.id, entry.meta.framework, entry.meta.version
    )
    .into();
    let relations = entry.session.framework().qbaf().relations().len();
    let without = |why: String| {
        let title = title.clone();
        move |s: &Session, r: &DecisionResult| draw::<K, A>(&title, s, r, Some(&why))
    };
    let drawing = match too_many_relations(relations) {
        Some(why) => {
            app.decision_drawn(&entry, Explain::None, drawing::<A>, without(why))
                .await?
        }
        None => {
            let t = title.clone();
            let explained =
                app.decision_drawn(&entry, Explain::Relations, drawing::<A>, move |s, r| {
                    draw::<K, A>(&t, s, r, None)
                });
            let drawn = app
                .with_fallback(explained, || {
                    app.decision_drawn(
                        &entry,
                        Explain::None,
                        drawing::<A>,
                        without(CUT.to_string()),
                    )
                })
                .await?;
            // A picture drawn without its explanation is not the picture of that version.
            if !drawn.is_full() {
                headers.remove(header::ETAG);
            }
            drawn.into_inner()
        }
    };
    Ok(with_type(headers, K::FORMAT, drawn_body(&drawing.0)?))
}

async fn past_picture<K: Kind>(
    state: AppState,
    decision_id: String,
    query: PictureQuery,
) -> Result<Response, ApiError> {
    if flag(query.all.as_deref(), "all")? {
        past_picture_at::<K, Whole>(state, decision_id).await
    } else {
        past_picture_at::<K, Focused>(state, decision_id).await
    }
}

async fn past_picture_at<K: Kind, A: Reach>(
    state: AppState,
    decision_id: String,
) -> Result<Response, ApiError> {
    let app = state.app();
    let id = decision_id.clone();
    let attempt = app.past_decision_with(
        &decision_id,
        |session| {
            let relations = session.framework().qbaf().relations().len();
            let explain = if too_many_relations(relations).is_some() {
                Explain::None
            } else {
                Explain::Relations
            };
            (explain, drawing::<A>(session))
        },
        move |session, result| {
            let title = format!("Decision {id} (version {})", result.version);
            let relations = session.framework().qbaf().relations().len();
            let why = too_many_relations(relations);
            draw::<K, A>(&title, session, &result, why.as_deref())
        },
    );
    let (past, drawing) = app
        .with_fallback(attempt, || {
            let id = decision_id.clone();
            app.past_decision_with(
                &decision_id,
                |session| (Explain::None, drawing::<A>(session)),
                move |session, result| {
                    let title = format!("Decision {id} (version {})", result.version);
                    draw::<K, A>(&title, session, &result, Some(CUT))
                },
            )
        })
        .await?
        .into_inner();
    let mut headers = HeaderMap::new();
    if let Ok(v) = HeaderValue::from_str(&past.session_id) {
        headers.insert(X_SESSION_ID, v);
    }
    Ok(with_type(headers, K::FORMAT, drawn_body(&drawing.0)?))
}

/// The framework of a session as an SVG picture: options at the bottom, their attackers and
/// supporters above (a layered layout with few crossings); each node with its id, label, base
/// score τ and strength σ; attacks solid, supports dashed, inactive arguments grey, the selected
/// option highlighted; edge colour and width by the relation's RAE contribution to the selected
/// option (blue towards, red against), with a legend above the drawing. `<title>`/`<desc>` give
/// a text alternative. The same state always gives the same bytes.
#[utoipa::path(get, operation_id = "getSessionGraphSvg", path = "/v1/sessions/{id}/graph.svg", tag = "sessions",
    params(("id" = uuid::Uuid, Path, description = "Session id (UUID v7)"), PictureQuery,
        ("If-None-Match" = Option<String>, Header, description = "An ETag held by the client: 304 when still current")),
    responses(
        (status = 200, description = "The picture. Without an `ETag` when its explanation did not finish within half the request timeout or the heavy-work queue was full: it is then drawn without contribution colouring, and its `<desc>` says so.",
            body = String, content_type = "image/svg+xml",
            headers(("ETag" = String, description = "The session version, quoted"),
                    ("X-Decision-Id" = String, description = "The decision's decision_id"))),
        (status = 304, description = "Not modified: the version in If-None-Match is current."),
        NotFoundError, QueryErrors, ServerErrors
    ))]
pub async fn session_svg(
    State(state): State<AppState>,
    Path(id): Path<String>,
    ApiQuery(query): ApiQuery<PictureQuery>,
    headers: HeaderMap,
) -> Result<Response, ApiError> {
    session_picture::<Svg>(state, id, headers, query).await
}

/// The picture of `graph.svg` as a Graphviz DOT digraph (`dot -Tsvg` draws it), with the same
/// labels, styles, colours and tooltips as far as DOT has them.
#[utoipa::path(get, operation_id = "getSessionGraphDot", path = "/v1/sessions/{id}/graph.dot", tag = "sessions",
    params(("id" = uuid::Uuid, Path, description = "Session id (UUID v7)"), PictureQuery,
        ("If-None-Match" = Option<String>, Header, description = "An ETag held by the client: 304 when still current")),
    responses(
        (status = 200, description = "The DOT text. Without an `ETag` when drawn without contribution colouring because its explanation did not finish in time.",
            body = String, content_type = "text/vnd.graphviz",
            headers(("ETag" = String, description = "The session version, quoted"),
                    ("X-Decision-Id" = String, description = "The decision's decision_id"))),
        (status = 304, description = "Not modified: the version in If-None-Match is current."),
        NotFoundError, QueryErrors, ServerErrors
    ))]
pub async fn session_dot(
    State(state): State<AppState>,
    Path(id): Path<String>,
    ApiQuery(query): ApiQuery<PictureQuery>,
    headers: HeaderMap,
) -> Result<Response, ApiError> {
    session_picture::<Dot>(state, id, headers, query).await
}

/// The picture of a past decision: the state of its version rebuilt from the event log (as
/// `GET /v1/decisions/{decision_id}?explain=true` rebuilds it) and drawn as `graph.svg` draws
/// the current state.
#[utoipa::path(get, operation_id = "getPastDecisionGraphSvg", path = "/v1/decisions/{decision_id}/graph.svg", tag = "sessions",
    params(("decision_id" = uuid::Uuid, Path, description = "The decision's decision_id"), PictureQuery),
    responses(
        (status = 200, description = "The picture of that version.", body = String, content_type = "image/svg+xml",
            headers(("X-Session-Id" = String, description = "The session the decision belongs to"))),
        NotFoundError, QueryErrors, ServerErrors
    ))]
pub async fn decision_svg(
    State(state): State<AppState>,
    Path(decision_id): Path<String>,
    ApiQuery(query): ApiQuery<PictureQuery>,
) -> Result<Response, ApiError> {
    past_picture::<Svg>(state, decision_id, query).await
}

/// The picture of a past decision as Graphviz DOT.
#[utoipa::path(get, operation_id = "getPastDecisionGraphDot", path = "/v1/decisions/{decision_id}/graph.dot", tag = "sessions",
    params(("decision_id" = uuid::Uuid, Path, description = "The decision's decision_id"), PictureQuery),
    responses(
        (status = 200, description = "The DOT text of that version.", body = String, content_type = "text/vnd.graphviz",
            headers(("X-Session-Id" = String, description = "The session the decision belongs to"))),
        NotFoundError, QueryErrors, ServerErrors
    ))]
pub async fn decision_dot(
    State(state): State<AppState>,
    Path(decision_id): Path<String>,
    ApiQuery(query): ApiQuery<PictureQuery>,
) -> Result<Response, ApiError> {
    past_picture::<Dot>(state, decision_id, query).await
}

/// What `POST /v1/evaluate` answers, by `Accept` (RFC 9110 §12.5.1: the highest q of the most
/// specific matching range; JSON on a tie and without the header).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Answer {
    Json,
    Picture(Format),
}

/// The answer `Accept` asks for among JSON, SVG and DOT; 406 when it accepts none of them.
pub fn negotiate(headers: &HeaderMap) -> Result<Answer, Problem> {
    let offers = [
        ("application", "json", Answer::Json),
        ("image", "svg+xml", Answer::Picture(Format::Svg)),
        ("text", "vnd.graphviz", Answer::Picture(Format::Dot)),
    ];
    let values: Vec<&str> = headers
        .get_all(header::ACCEPT)
        .iter()
        .filter_map(|v| v.to_str().ok())
        .collect();
    if values.is_empty() {
        return Ok(Answer::Json);
    }
    // (type, subtype, q) of every range.
    let ranges: Vec<(String, String, f64)> = values
        .iter()
        .flat_map(|v| v.split(','))
        .filter_map(|range| {
            let mut parts = range.split(';');
            let media = parts.next()?.trim().to_ascii_lowercase();
            if media.is_empty() {
                return None;
            }
            let (t, s) = media.split_once('/')?;
            let q = parts
                .filter_map(|p| p.split_once('='))
                .find(|(k, _)| k.trim().eq_ignore_ascii_case("q"))
                .map_or(1.0, |(_, v)| v.trim().parse::<f64>().unwrap_or(0.0));
            Some((t.trim().to_string(), s.trim().to_string(), q))
        })
        .collect();
    let quality = |t: &str, s: &str| {
        let exact = ranges.iter().find(|r| r.0 == t && r.1 == s);
        let by_type = ranges.iter().find(|r| r.0 == t && r.1 == "*");
        let any = ranges.iter().find(|r| r.0 == "*" && r.1 == "*");
        exact.or(by_type).or(any).map_or(0.0, |r| r.2)
    };
    let mut best: Option<(f64, Answer)> = None;
    for (t, s, answer) in offers {
        let q = quality(t, s);
        if q > 0.0 && best.is_none_or(|(b, _)| q > b) {
            best = Some((q, answer));
        }
    }
    best.map(|(_, a)| a).ok_or_else(|| {
        Problem::new(
            406,
            "not-acceptable",
            "Not acceptable",
            format!(
                "Accept: {} names no type this endpoint answers: application/json (the \
                 default), image/svg+xml or text/vnd.graphviz",
                values.join(", ")
            ),
        )
        .with_field("Accept")
    })
}

/// `POST /v1/evaluate` answered with a picture: the request evaluated and, with options, its
/// decision explained (as `"explain": true` would), admitted by its estimate with the drawing's
/// cost; when the explanation is refused or too slow, drawn without it.
pub async fn evaluate(
    state: &AppState,
    req: EvaluateRequest,
    format: Format,
    all: bool,
) -> Result<Response, ApiError> {
    const TITLE: &str = "POST /v1/evaluate";
    let app = state.app();
    let req = Arc::new(req);
    // With options the picture colours the decision's explanation; a plain QBAF's picture has
    // none to draw, so its topics are not explained either.
    let explained_req = match req.options {
        Some(_) => EvaluateRequest {
            explain: Some(true),
            counterfactuals: None,
            ..(*req).clone()
        },
        None => EvaluateRequest {
            explain: None,
            topics: None,
            counterfactuals: None,
            ..(*req).clone()
        },
    };
    let explained = app.compute_estimated(
        move || {
            let (parsed, estimate) = explained_req.estimated()?;
            let (n, m) = (parsed.qbaf.len(), parsed.qbaf.relations().len());
            Ok((parsed, estimate.plus(drawing_cost(n, m, all))))
        },
        move |parsed| {
            let picture = evaluate_picture(&parsed, TITLE, Ok(()))?;
            Ok(format.draw(&picture, all)?)
        },
    );
    let body = app
        .with_fallback(explained, || {
            let plain = EvaluateRequest {
                explain: None,
                topics: None,
                counterfactuals: None,
                ..(*req).clone()
            };
            app.compute_estimated(
                move || {
                    let (parsed, estimate) = plain.estimated()?;
                    let (n, m) = (parsed.qbaf.len(), parsed.qbaf.relations().len());
                    Ok((parsed, estimate.plus(drawing_cost(n, m, all))))
                },
                move |parsed| {
                    let picture = evaluate_picture(&parsed, TITLE, Err(CUT.to_string()))?;
                    Ok(format.draw(&picture, all)?)
                },
            )
        })
        .await?
        .into_inner();
    Ok(with_type(HeaderMap::new(), format, Bytes::from(body)))
}
