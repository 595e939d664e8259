//! Helpers every resource's handlers share: the caller's name, `If-Match` as a precondition, the
//! version headers of a session, label selectors and status filters of lists, the explanation level
//! of decision reads (the registry server's `controllers/helpers`).

use super::AppState;
use super::auth::Principal;
use super::error::ApiError;
use super::extract::{check_if_match, etag, flag, if_match_allows};
use super::sessions::{Chose, DecisionQuery, MAX_LABEL_SELECTORS, X_DECISION_ID};
use crate::api::Problem;
use crate::api::session::resolve_labels;
use crate::app::Explain;
use crate::mup::DecisionStatus;
use axum::Extension;
use axum::http::{HeaderMap, HeaderValue, header};
use std::collections::BTreeMap;

/// `label=key=value` selectors (at most [`MAX_LABEL_SELECTORS`]), each checked by the labels'
/// own rules; 422 naming `label`.
pub(crate) fn label_selectors(selectors: &[String]) -> Result<Vec<(String, String)>, Problem> {
    if selectors.len() > MAX_LABEL_SELECTORS {
        return Err(Problem::invalid(
            "label",
            format!("at most {MAX_LABEL_SELECTORS} label selectors"),
        ));
    }
    selectors
        .iter()
        .map(|selector| {
            let (key, value) = selector.split_once('=').ok_or_else(|| {
                Problem::invalid(
                    "label",
                    format!("a label selector is key=value, not {selector:?}"),
                )
            })?;
            // The same rules as the labels themselves: a selector that breaks them is a
            // mistake, not a filter that matches nothing.
            let change = BTreeMap::from([(key.to_string(), Some(value.to_string()))]);
            resolve_labels(&BTreeMap::new(), &change).map_err(|mut p| {
                p.field = Some("label".into());
                p
            })?;
            Ok((key.to_string(), value.to_string()))
        })
        .collect()
}

/// `status=resolved|tie`; 422 naming `status`.
pub(crate) fn status_filter(raw: Option<&str>) -> Result<Option<DecisionStatus>, Problem> {
    match raw {
        None => Ok(None),
        Some("resolved") => Ok(Some(DecisionStatus::Resolved)),
        Some("tie") => Ok(Some(DecisionStatus::Tie)),
        Some(other) => Err(Problem::invalid(
            "status",
            format!("status is resolved or tie, not {other:?}"),
        )),
    }
}

/// The explanation `?explain=&counterfactuals=` asks for.
pub(crate) fn explain_level(q: &DecisionQuery) -> Result<Explain, Problem> {
    let counterfactuals = flag(q.counterfactuals.as_deref(), "counterfactuals")?;
    Ok(
        match (flag(q.explain.as_deref(), "explain")?, counterfactuals) {
            (_, true) => Explain::WithCounterfactuals,
            (true, false) => Explain::Relations,
            (false, false) => Explain::None,
        },
    )
}

/// `ETag` and `X-Decision-Id` (and `Location` when given).
pub(crate) fn session_headers(
    version: i64,
    decision_id: &str,
    location: Option<&str>,
) -> HeaderMap {
    let mut h = HeaderMap::new();
    if let Ok(v) = HeaderValue::from_str(&etag(version)) {
        h.insert(header::ETAG, v);
    }
    if let Ok(v) = HeaderValue::from_str(decision_id) {
        h.insert(X_DECISION_ID, v);
    }
    if let Some(v) = location.and_then(|l| HeaderValue::from_str(l).ok()) {
        h.insert(header::LOCATION, v);
    }
    h
}

/// Who acts and for whom: with API keys on, the key's name is the actor and the `actor` the
/// request named is whom it acted for (as for changes); without, the named actor. The named one
/// is checked (422 naming `actor`).
pub(crate) fn acting(
    principal: &Option<Extension<Principal>>,
    actor: Option<String>,
) -> Result<(Option<String>, Option<String>), ApiError> {
    if let Some(a) = &actor {
        crate::api::session::validate_actor(a)?;
    }
    Ok(match name(principal) {
        Some(key) => (Some(key.to_string()), actor),
        None => (actor, None),
    })
}

/// The authenticated caller's name (API keys on).
pub(crate) fn name(principal: &Option<Extension<Principal>>) -> Option<&str> {
    principal.as_ref().map(|Extension(p)| p.name.as_str())
}

/// The `If-Match` precondition of a request, when it has one. One that is not an entity tag is a
/// 400 saying so, with the session's current `ETag` (so the client can fix it without a re-read).
pub(crate) async fn if_match<'a>(
    state: &AppState,
    id: &str,
    headers: &'a HeaderMap,
) -> Result<Option<impl Fn(i64) -> bool + Send + Sync + 'a>, ApiError> {
    if let Err(p) = check_if_match(headers) {
        let current = state.app().get(id).await?.meta.version;
        return Err(ApiError::Unmatchable(p, current));
    }
    Ok(headers
        .contains_key(header::IF_MATCH)
        .then_some(move |version| if_match_allows(headers, version)))
}

/// The [`Chose`] of a recorded decision (what an event's change explanation link depends on).
pub(crate) fn outcome(d: &crate::app::session::SessionDecision) -> Chose {
    (d.decision.selected.clone(), d.decision.status)
}
