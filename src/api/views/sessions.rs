//! Views of sessions: the response shapes of its routes.

use crate::api::dto::Preferences;
use crate::api::session::{EventView, SessionDecision};
use crate::api::unknowns::{Extras, MarginView, NextView, OutcomeView};
use crate::api::wire::Explanation;
use crate::app::store::SessionSummaryRecord;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// A session in a list: its identity, version, labels, every declared user's preferences and the
/// current decision (what one line of a ward's screen shows).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
pub struct SessionSummary {
    #[schema(format = Uuid)]
    pub id: String,
    pub framework: String,
    /// The revision of `framework` the session runs on.
    #[schema(minimum = 1)]
    pub framework_revision: i64,
    pub version: i64,
    #[schema(format = DateTime)]
    pub created_at: String,
    #[schema(format = DateTime)]
    pub updated_at: String,
    /// The session's labels.
    pub labels: BTreeMap<String, String>,
    /// p̂: every declared user's sign for every option.
    pub preferences: Preferences,
    pub decision: SessionDecision,
    /// With `include=summary`: the decision in a sentence for people (the explanation's
    /// `summary`). Absent when the session changed or went while the page was read.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(nullable = false)]
    pub summary: Option<String>,
}

/// A page of sessions, newest first.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
pub struct SessionList {
    pub items: Vec<SessionSummary>,
    /// Cursor of the next page; null on the last.
    #[schema(required = true)]
    pub next: Option<String>,
}

/// A page of a session's events, in the order asked for.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
pub struct EventList {
    pub items: Vec<EventView>,
    /// Cursor of the next page; null on the last.
    #[schema(required = true)]
    pub next: Option<String>,
}

/// `GET /v1/sessions/{id}/decision`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
pub struct DecisionView {
    /// The session version this decision belongs to (the `ETag`).
    pub version: i64,
    /// The decision of the current state, as recorded in the event log.
    pub decision: SessionDecision,
    /// σ of every active argument, options included.
    pub strengths: BTreeMap<String, f64>,
    /// Relation Attribution Explanations of the options (with `explain=true`), and counterfactuals
    /// (with `counterfactuals=true`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(nullable = false)]
    pub explanation: Option<Explanation>,
    /// With unknown observations (or `next=true`): whether every completion of the session's
    /// unknowns gives the same outcome, as `POST /v1/evaluate` reports it. The `decision` is the
    /// one with every unknown inactive.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(nullable = false)]
    pub determined: Option<bool>,
    /// With unknown observations: the possible outcomes, the likeliest first (with `p_active`),
    /// then most completions.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(nullable = false)]
    pub outcomes: Option<Vec<OutcomeView>>,
    /// With unknown observations: the unknowns two completions differing only in which decide
    /// differently.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(nullable = false)]
    pub relevant: Option<Vec<String>>,
    /// With `next=true`: what to check next, best first (empty when the decision is determined).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(nullable = false)]
    pub next: Option<Vec<NextView>>,
    /// With `robustness=true`: the margin of the decision.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(nullable = false)]
    pub margin: Option<MarginView>,
}

impl DecisionView {
    /// With the issue-25 parts of the decision.
    pub fn with_extras(mut self, e: Extras) -> Self {
        self.determined = e.determined;
        self.outcomes = e.outcomes;
        self.relevant = e.relevant;
        self.next = e.next;
        self.margin = e.margin;
        self
    }
}

impl From<&SessionSummaryRecord> for SessionSummary {
    fn from(r: &SessionSummaryRecord) -> Self {
        SessionSummary {
            id: r.meta.id.clone(),
            framework: r.meta.framework.clone(),
            framework_revision: r.meta.framework_revision,
            version: r.meta.version,
            created_at: r.meta.created_at.clone(),
            updated_at: r.meta.updated_at.clone(),
            labels: r.labels.clone(),
            preferences: Preferences(r.preferences.clone()),
            decision: (&r.decision).into(),
            summary: None,
        }
    }
}
