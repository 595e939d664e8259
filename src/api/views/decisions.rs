//! Views of decisions: the response shapes of its routes.

use crate::api::session::SessionDecision;
use crate::api::wire::Explanation;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// `GET /v1/decisions/{decision_id}`: a decision, where and when it was taken.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
pub struct PastDecisionView {
    /// The session the decision belongs to.
    #[schema(format = Uuid)]
    pub session_id: String,
    /// The session version it was taken at.
    pub version: i64,
    /// When it was taken (its event's time), RFC 3339.
    #[schema(format = DateTime)]
    pub time: String,
    /// The decision as recorded in the event log.
    pub decision: SessionDecision,
    /// σ of every active argument at that version, options included.
    pub strengths: BTreeMap<String, f64>,
    /// With `explain=true` (and `counterfactuals=true`): the explanation of that version's state.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(nullable = false)]
    pub explanation: Option<Explanation>,
    /// When the session had unknown observations at that version (issue 25): whether the
    /// decision was settled whatever they were, as the decision read reported it then.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(nullable = false)]
    pub determined: Option<bool>,
    /// With unknowns: the possible outcomes and how many completions led to each.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(nullable = false)]
    pub outcomes: Option<Vec<crate::api::unknowns::OutcomeView>>,
    /// With unknowns: the relevant ones.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(nullable = false)]
    pub relevant: Option<Vec<String>>,
}
