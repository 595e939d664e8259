//! Views of frameworks: the response shapes of its routes.

use std::collections::BTreeMap;

use crate::api::dto::{ArgumentDto, RelationDto};
use crate::api::framework::{FrameworkSpec, UserDto};
use crate::api::suite::{CaseFile, stored_tests};
use crate::app::revisions::{FrameworkDiff, IdChanges};
use crate::app::store::FrameworkRecord;
use crate::app::suite::SuiteReport;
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
    /// Test cases the framework carries (run on every revision that carries them).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(nullable = false)]
    pub tests: Option<Vec<CaseFile>>,
    /// Shipped with the server (e.g. `frailty-repeat`).
    pub builtin: bool,
    /// This revision's number (1, 2, …); also the `ETag` of `GET /v1/frameworks/{id}`.
    #[schema(minimum = 1, example = 1)]
    pub revision: i64,
    /// When this revision was made, RFC 3339, UTC.
    #[schema(format = DateTime)]
    pub created_at: String,
    /// Who made this revision (the API key's name), when known.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(nullable = false)]
    pub actor: Option<String>,
    /// The one-line note given with this revision.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(nullable = false)]
    pub note: Option<String>,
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
            // Written by this server from a parsed body, so they read back.
            tests: r.tests.as_deref().and_then(|t| stored_tests(t).ok()),
            builtin: r.builtin,
            revision: r.revision,
            created_at: r.created_at,
            actor: r.actor,
            note: r.note,
        }
    }
}

/// Ids added, removed and changed in one list of a framework.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
pub struct IdChangesView {
    pub added: Vec<String>,
    pub removed: Vec<String>,
    pub changed: Vec<String>,
}

impl From<IdChanges> for IdChangesView {
    fn from(c: IdChanges) -> Self {
        Self {
            added: c.added,
            removed: c.removed,
            changed: c.changed,
        }
    }
}

/// A base score before and after a revision.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
pub struct ScoreChange {
    pub before: f64,
    pub after: f64,
}

/// What a revision changed of the one before it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
pub struct RevisionChanges {
    pub options: IdChangesView,
    pub users: IdChangesView,
    /// Non-option arguments (an argument whose base score alone changed is also in
    /// `base_scores`).
    pub arguments: IdChangesView,
    /// Relations as `"attack a -> b"` / `"support a -> b"`: added and removed.
    pub relations: IdChangesView,
    /// Arguments (and options) in both revisions whose base score differs.
    pub base_scores: BTreeMap<String, ScoreChange>,
    /// Settings that differ: `name`, `description`, `semantics`, `tie_policy`.
    pub settings: Vec<String>,
    /// Whether its test cases differ.
    pub tests: bool,
}

impl RevisionChanges {
    pub fn new(diff: FrameworkDiff, tests_changed: bool) -> Self {
        Self {
            options: diff.options.into(),
            users: diff.users.into(),
            arguments: diff.arguments.into(),
            relations: diff.relations.into(),
            base_scores: diff
                .base_scores
                .into_iter()
                .map(|(id, (before, after))| (id, ScoreChange { before, after }))
                .collect(),
            settings: diff.settings.into_iter().map(String::from).collect(),
            tests: tests_changed,
        }
    }
}

/// One revision in a framework's revision list.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
pub struct RevisionView {
    #[schema(minimum = 1)]
    pub revision: i64,
    #[schema(format = DateTime)]
    pub created_at: String,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(nullable = false)]
    pub actor: Option<String>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(nullable = false)]
    pub note: Option<String>,
    /// What changed from the revision before; null for revision 1.
    #[schema(required = true)]
    pub changes: Option<RevisionChanges>,
    /// A sentence: what changed, in words.
    pub summary: String,
}

/// A page of a framework's revisions, oldest first.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
pub struct RevisionList {
    pub items: Vec<RevisionView>,
    /// Cursor of the next page; null on the last.
    #[schema(required = true)]
    pub next: Option<String>,
}

/// A relation by its ends.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
pub struct RelationEnds {
    pub from: String,
    pub to: String,
}

/// What one case's decision was.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
pub struct ObservedView {
    pub status: crate::mup::DecisionStatus,
    #[schema(required = true)]
    pub selected: Option<String>,
    pub tied: Vec<String>,
    #[schema(required = true)]
    pub most_influential_relation: Option<RelationEnds>,
    #[schema(required = true)]
    pub most_influential_argument: Option<String>,
    pub summary: String,
}

/// One case's outcome: passed when `failures` is empty.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
pub struct CaseReportView {
    pub name: String,
    pub passed: bool,
    /// One sentence per expectation not met.
    pub failures: Vec<String>,
    pub observed: ObservedView,
}

/// Which arguments and relations the suite exercised (reached an option with a non-zero
/// attribution in some case).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
pub struct CoverageView {
    pub arguments: usize,
    pub arguments_exercised: usize,
    pub relations: usize,
    pub relations_exercised: usize,
    /// Exercised over all, in percent.
    pub percent: f64,
    pub unexercised_arguments: Vec<String>,
    pub unexercised_relations: Vec<RelationEnds>,
}

/// A framework's test suite run on the server: the same report as `mupqbaf test --json`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
pub struct SuiteReportView {
    pub framework: String,
    /// The revision whose cases ran.
    pub revision: i64,
    pub passed: usize,
    pub failed: usize,
    pub cases: Vec<CaseReportView>,
    pub coverage: CoverageView,
}

impl SuiteReportView {
    pub fn new(r: SuiteReport, revision: i64) -> Self {
        let ends = |r: crate::app::suite::RelationRef| RelationEnds {
            from: r.from,
            to: r.to,
        };
        Self {
            framework: r.framework,
            revision,
            passed: r.passed,
            failed: r.failed,
            cases: r
                .cases
                .into_iter()
                .map(|c| CaseReportView {
                    name: c.name,
                    passed: c.passed,
                    failures: c.failures,
                    observed: ObservedView {
                        status: c.observed.status,
                        selected: c.observed.selected,
                        tied: c.observed.tied,
                        most_influential_relation: c.observed.most_influential_relation.map(ends),
                        most_influential_argument: c.observed.most_influential_argument,
                        summary: c.observed.summary,
                    },
                })
                .collect(),
            coverage: CoverageView {
                arguments: r.coverage.arguments,
                arguments_exercised: r.coverage.arguments_exercised,
                relations: r.coverage.relations,
                relations_exercised: r.coverage.relations_exercised,
                percent: r.coverage.percent,
                unexercised_arguments: r.coverage.unexercised_arguments,
                unexercised_relations: r
                    .coverage
                    .unexercised_relations
                    .into_iter()
                    .map(ends)
                    .collect(),
            },
        }
    }
}
