//! Views of frameworks: the response shapes of its routes.

use crate::api::dto::{ArgumentDto, RelationDto};
use crate::api::framework::{FrameworkSpec, UserDto};
use crate::app::store::FrameworkRecord;
use crate::mup::TiePolicy;
use crate::qbaf::SemanticsKind;
use serde::{Deserialize, Serialize};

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
