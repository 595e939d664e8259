//! Views of migrations (issue 24 item 4): a session moved onto another framework revision, and a
//! batch of them.

use serde::{Deserialize, Serialize};

use crate::api::Problem;
use crate::api::session::{SessionDecision, SessionView};

/// Body of `POST /v1/sessions/{id}/migrate`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
#[serde(deny_unknown_fields)]
#[schema(example = json!({"revision": 1, "actor": "nurse-station-3"}))]
pub struct MigrateRequest {
    /// The revision of the session's framework to move it onto.
    #[schema(minimum = 1)]
    pub revision: u64,
    /// Who asks (with API keys on, the key's name is the actor and this whom it acted for).
    #[serde(
        default,
        skip_serializing_if = "Option::is_none",
        deserialize_with = "crate::api::dto::present"
    )]
    #[schema(nullable = false)]
    pub actor: Option<String>,
}

/// A session after `POST /v1/sessions/{id}/migrate`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
pub struct MigrationView {
    /// False when the session ran on that revision already (nothing was written).
    pub migrated: bool,
    /// The revision it ran on.
    pub from: i64,
    /// The revision it runs on now.
    pub to: i64,
    /// Arguments the session had activated that the revision no longer has: deactivated.
    pub deactivated: Vec<String>,
    /// The decision before the migration (the same as `decision_after` when nothing moved).
    pub decision_before: SessionDecision,
    pub decision_after: SessionDecision,
    /// Whether the selected option or the status changed.
    pub decision_changed: bool,
    /// The migration event's change explanation (sufficient, counterfactual and necessary
    /// sets, before on the old revision and after on the new), when one was written.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(
        nullable = false,
        example = "/v1/sessions/0193a5b2-7c1d-7e4f-9a8b-0c1d2e3f4a5b/events/4/explanation"
    )]
    pub explanation: Option<String>,
    /// The session as it is now.
    pub session: SessionView,
}

/// Body of `POST /v1/frameworks/{id}/migrate`: one bounded batch.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
#[serde(deny_unknown_fields)]
#[schema(example = json!({"from": 1, "to": 1, "label": ["room=3B"], "limit": 100}))]
pub struct MigrateBatchRequest {
    /// The revision the sessions to move run on.
    #[schema(minimum = 1)]
    pub from: u64,
    /// The revision to move them onto.
    #[schema(minimum = 1)]
    pub to: u64,
    /// `key=value` label selectors, as `GET /v1/sessions?label=` takes them: all must match.
    #[serde(default)]
    pub label: Vec<String>,
    /// Sessions per batch: default 100, at most 1000.
    #[serde(
        default,
        skip_serializing_if = "Option::is_none",
        deserialize_with = "crate::api::dto::present"
    )]
    #[schema(minimum = 1, maximum = 1000, nullable = false)]
    pub limit: Option<u32>,
    /// The `next` of the previous batch.
    #[serde(
        default,
        skip_serializing_if = "Option::is_none",
        deserialize_with = "crate::api::dto::present"
    )]
    #[schema(nullable = false)]
    pub cursor: Option<String>,
    #[serde(
        default,
        skip_serializing_if = "Option::is_none",
        deserialize_with = "crate::api::dto::present"
    )]
    #[schema(nullable = false)]
    pub actor: Option<String>,
}

/// A session a batch moved.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
pub struct MigratedSession {
    #[schema(format = Uuid)]
    pub id: String,
    /// Its version after the migration event.
    pub version: i64,
}

/// A session a batch could not move, and why (the problem its own migration would answer).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
pub struct RefusedMigration {
    #[schema(format = Uuid)]
    pub id: String,
    pub problem: Problem,
}

/// One batch of `POST /v1/frameworks/{id}/migrate`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
pub struct MigrationBatchView {
    pub migrated: Vec<MigratedSession>,
    pub refused: Vec<RefusedMigration>,
    /// Give it as `cursor` for the next batch; null when none remains.
    #[schema(required = true)]
    pub next: Option<String>,
}

/// Body of `POST /v1/interactions/{id}/migrate`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
#[serde(deny_unknown_fields)]
#[schema(example = json!({"revisions": {"repeat": 1, "speed": 1}}))]
pub struct MigrateInteractionRequest {
    /// Feature → the revision of its framework to move its session onto (features not named
    /// stay).
    pub revisions: std::collections::BTreeMap<String, u64>,
    #[serde(
        default,
        skip_serializing_if = "Option::is_none",
        deserialize_with = "crate::api::dto::present"
    )]
    #[schema(nullable = false)]
    pub actor: Option<String>,
}
