//! Views of interactions: the response shapes of its routes.

use crate::api::interaction::InteractionChange;
use crate::api::session::SessionDecision;
use crate::api::wire::Explanation;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// One feature of an interaction: its session and that session's current decision.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
pub struct FeatureView {
    /// The feature's session (a full session: `GET /v1/sessions/{id}`).
    #[schema(format = Uuid)]
    pub session: String,
    /// The session's framework; absent when the session is missing (see `erased`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(nullable = false)]
    pub framework: Option<String>,
    /// The session's version; absent when the session is missing (see `erased`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(nullable = false)]
    pub version: Option<i64>,
    /// The session's current decision; absent when the session is missing (see `erased`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(nullable = false)]
    pub decision: Option<SessionDecision>,
    /// With `explain=true`: Relation Attribution Explanations of the feature's options.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(nullable = false)]
    pub explanation: Option<Explanation>,
    /// With `explain=true`: the decision in a sentence for people.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(nullable = false)]
    pub summary: Option<String>,
    /// True when the feature's session is missing from the store. A feature's session is not
    /// erased on its own (`DELETE /v1/sessions/{id}` refuses it with 409); this reports a store
    /// that lost one rather than failing the whole interaction.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub erased: bool,
    /// When the feature's session has unknown observations (issue 25): whether its decision is
    /// settled whatever they are, as its decision read says.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(nullable = false)]
    pub determined: Option<bool>,
    /// With unknowns: the possible outcomes and how many completions lead to each.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(nullable = false)]
    pub outcomes: Option<Vec<crate::api::unknowns::OutcomeView>>,
    /// With unknowns: the relevant ones.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(nullable = false)]
    pub relevant: Option<Vec<String>>,
}

/// One observation (task argument) of an interaction, listed once with the features it
/// affects: shared task arguments are one fact.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
pub struct ObservationView {
    #[schema(example = "T1")]
    pub id: String,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(nullable = false)]
    pub label: Option<String>,
    /// Effectively active (explicitly, or through an active supporter).
    pub active: bool,
    /// Activated explicitly.
    pub explicit: bool,
    pub base_score: f64,
    /// The features whose frameworks have it.
    pub features: Vec<String>,
}

/// An interaction in a list.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
pub struct InteractionSummary {
    #[schema(format = Uuid)]
    pub id: String,
    pub version: i64,
    #[schema(format = DateTime)]
    pub created_at: String,
    #[schema(format = DateTime)]
    pub updated_at: String,
    pub labels: BTreeMap<String, String>,
    /// Feature → its session's id.
    pub features: BTreeMap<String, String>,
}

/// A page of interactions, newest first.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
pub struct InteractionList {
    pub items: Vec<InteractionSummary>,
    /// Cursor of the next page; null on the last.
    #[schema(required = true)]
    pub next: Option<String>,
}

/// One entry of an interaction's own log.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
pub struct InteractionEventView {
    /// The interaction version this change produced (1 = creation).
    pub version: i64,
    #[schema(format = DateTime)]
    pub time: String,
    #[schema(required = true)]
    pub actor: Option<String>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(nullable = false)]
    pub on_behalf_of: Option<String>,
    /// `created` (version 1) or `changed`.
    #[schema(example = "changed")]
    pub kind: String,
    /// The shared change (for version 1, the observations the interaction was created with).
    pub change: InteractionChange,
    /// Feature → the version of its session this change produced (the features it moved).
    pub sessions: BTreeMap<String, i64>,
}

/// A page of an interaction's events, oldest first.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
pub struct InteractionEventList {
    pub items: Vec<InteractionEventView>,
    /// Cursor of the next page; null on the last.
    #[schema(required = true)]
    pub next: Option<String>,
}

/// One SSE `change` event of `GET /v1/interactions/{id}/stream`.
#[derive(Clone, Debug, Serialize, Deserialize, utoipa::ToSchema)]
pub struct InteractionStreamEvent {
    pub interaction_id: String,
    #[serde(flatten)]
    pub event: InteractionEventView,
}
