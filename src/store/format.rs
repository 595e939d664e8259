//! The stored format: the documents the database holds, separate from the API's wire types so the
//! API can change without the database noticing. Each document carries `"format": 1`; readers
//! ignore fields they do not know, and a document of an unknown format is an error, not a guess.
//!
//! Format 1 is the layout 0.1.0 wrote, made explicit (migration 0002 tagged the existing rows). The
//! enum values are the paper's names (`"+"`, `"C.1"`, `"quadratic_energy"`, `"prefer:r"`, …); the
//! golden test below fails if any of them changes.

use std::collections::BTreeMap;

use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};

use crate::app::session::{
    ArgumentDef, Change, Event, FrameworkDef, Labels, PreferenceRows, RelationDef, RevisionSwitch,
    SessionDecision, Snapshot, Unknowns, UserDef,
};
use crate::app::store::{InteractionEvent, StoreError};
use crate::mup::{Activation, Case, Decision, DecisionStatus, Sign, TiePolicy, Warning};
use crate::qbaf::{RelationKind, SemanticsKind};

/// The format this build writes.
pub const FORMAT: u32 = 1;

fn format_v1() -> u32 {
    FORMAT
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct StoredArgumentV1 {
    pub id: String,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub base_score: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub label: Option<String>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub owner: Option<String>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub description: Option<String>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub activation: Option<Activation>,
}

#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct StoredRelationV1 {
    #[serde(rename = "type")]
    pub kind: RelationKind,
    pub from: String,
    pub to: String,
}

#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct StoredUserV1 {
    pub id: String,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub label: Option<String>,
}

/// `frameworks.spec`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct StoredFrameworkV1 {
    #[serde(default = "format_v1")]
    pub format: u32,
    pub id: String,
    pub name: String,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub description: Option<String>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub semantics: Option<SemanticsKind>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tie_policy: Option<TiePolicy>,
    pub options: Vec<StoredArgumentV1>,
    #[serde(default)]
    pub users: Vec<StoredUserV1>,
    #[serde(default)]
    pub arguments: Vec<StoredArgumentV1>,
    #[serde(default)]
    pub relations: Vec<StoredRelationV1>,
}

/// `checkpoints.snapshot` (`sessions.snapshot` before migration 0003): the state as a change from
/// the template's initial state.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct StoredSnapshotV1 {
    #[serde(default = "format_v1")]
    pub format: u32,
    pub explicit: Vec<String>,
    pub base_scores: BTreeMap<String, f64>,
    pub preferences: BTreeMap<String, BTreeMap<String, Sign>>,
    #[serde(default)]
    pub added_arguments: Vec<StoredArgumentV1>,
    #[serde(default)]
    pub added_relations: Vec<StoredRelationV1>,
    pub semantics: SemanticsKind,
    pub tie_policy: TiePolicy,
    /// Added with labels (migration 0005): absent in older documents, which have none.
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    pub labels: BTreeMap<String, String>,
    /// Added with unknown observations (issue 25): absent in older documents, which have none.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub unknown: Vec<String>,
    /// P(active) of each of `unknown`, when priors were given.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub p_active: Option<Vec<f64>>,
    /// Added with framework revisions (migration 0011): absent when 1, as in every older
    /// document.
    #[serde(default = "first_revision", skip_serializing_if = "is_first_revision")]
    pub framework_revision: i64,
}

fn first_revision() -> i64 {
    1
}

fn is_first_revision(r: &i64) -> bool {
    *r == 1
}

/// `events.change.revision`: a session's move onto a framework revision.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub struct StoredRevisionSwitchV1 {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub from: Option<i64>,
    pub to: i64,
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub deactivated: Vec<String>,
}

/// `events.change`: the accepted change, resolved (the actor is a column of its own).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct StoredChangeV1 {
    #[serde(default = "format_v1")]
    pub format: u32,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub add_arguments: Option<Vec<StoredArgumentV1>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub add_relations: Option<Vec<StoredRelationV1>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub deactivate: Option<Vec<String>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub activate: Option<Vec<String>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub base_scores: Option<BTreeMap<String, f64>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub preferences: Option<BTreeMap<String, BTreeMap<String, Sign>>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub semantics: Option<SemanticsKind>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub tie_policy: Option<TiePolicy>,
    /// Labels set (a string) or removed (`null`); added with labels (migration 0005).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub labels: Option<BTreeMap<String, Option<String>>>,
    /// The event's "acting for" (API keys on); kept with the change so the events table keeps
    /// its 0.1.0 columns.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub on_behalf_of: Option<String>,
    /// The unknown observations set by the change (issue 25; absent in older documents).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub unknown: Option<Vec<String>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub p_active: Option<Vec<f64>>,
    /// The preference orders the change gave, as given (user → order); the base scores they led
    /// to are in `base_scores`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub orders: Option<BTreeMap<String, String>>,
    /// The extraction function of `orders`, as named.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub extraction: Option<String>,
    /// Added with framework revisions (migration 0011): a creation on a revision other than 1,
    /// or a migration.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub revision: Option<StoredRevisionSwitchV1>,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct StoredWarningV1 {
    pub kind: String,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub user: Option<String>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub option: Option<String>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub preference: Option<Sign>,
    pub message: String,
}

/// `sessions.decision` and `events.decision`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct StoredDecisionV1 {
    #[serde(default = "format_v1")]
    pub format: u32,
    pub decision_id: String,
    pub status: DecisionStatus,
    pub selected: Option<String>,
    #[serde(default)]
    pub tied: Vec<String>,
    pub case: Case,
    #[serde(default)]
    pub cases: Vec<Case>,
    #[serde(default)]
    pub warnings: Vec<StoredWarningV1>,
    #[serde(default)]
    pub candidates: Vec<String>,
    pub strengths: BTreeMap<String, f64>,
    pub tie_policy: TiePolicy,
}

/// A stored document: its format tag and its conversions to and from the domain.
trait Document: Serialize + DeserializeOwned {
    type Domain;
    const WHAT: &'static str;
    fn format(&self) -> u32;
    fn from_domain(value: &Self::Domain) -> Self;
    fn into_domain(self) -> Self::Domain;
}

/// Serialises a domain value as its stored document (format [`FORMAT`]).
fn encode<D: Document>(value: &D::Domain) -> String {
    // Plain structs of strings, numbers and maps with string keys always serialise.
    serde_json::to_string(&D::from_domain(value)).unwrap_or_default()
}

/// Reads a stored document of a known format into its domain value.
fn decode<D: Document>(id: &str, json: &str) -> Result<D::Domain, StoreError> {
    decode_document::<D>(id, json).map(D::into_domain)
}

/// Reads a stored document of a known format.
fn decode_document<D: Document>(id: &str, json: &str) -> Result<D, StoreError> {
    let fail = |source| StoreError::Format {
        what: D::WHAT,
        id: id.to_string(),
        source,
    };
    let doc: D = serde_json::from_str(json).map_err(fail)?;
    if doc.format() != FORMAT {
        return Err(fail(serde::de::Error::custom(format!(
            "unknown format {} (this build reads format {FORMAT})",
            doc.format()
        ))));
    }
    Ok(doc)
}

macro_rules! codec {
    ($encode:ident, $decode:ident, $doc:ty, $domain:ty) => {
        pub fn $encode(value: &$domain) -> String {
            encode::<$doc>(value)
        }
        /// `id` names the row in errors.
        pub fn $decode(id: &str, json: &str) -> Result<$domain, StoreError> {
            decode::<$doc>(id, json)
        }
    };
}

codec!(
    encode_framework,
    decode_framework,
    StoredFrameworkV1,
    FrameworkDef
);
codec!(encode_snapshot, decode_snapshot, StoredSnapshotV1, Snapshot);
codec!(encode_change, decode_change, StoredChangeV1, Change);
codec!(
    encode_decision,
    decode_decision,
    StoredDecisionV1,
    SessionDecision
);

impl From<&ArgumentDef> for StoredArgumentV1 {
    fn from(a: &ArgumentDef) -> Self {
        Self {
            id: a.id.clone(),
            base_score: a.base_score,
            label: a.label.clone(),
            owner: a.owner.clone(),
            description: a.description.clone(),
            activation: a.activation,
        }
    }
}

impl From<StoredArgumentV1> for ArgumentDef {
    fn from(a: StoredArgumentV1) -> Self {
        Self {
            id: a.id,
            base_score: a.base_score,
            label: a.label,
            owner: a.owner,
            description: a.description,
            activation: a.activation,
        }
    }
}

impl From<&RelationDef> for StoredRelationV1 {
    fn from(r: &RelationDef) -> Self {
        Self {
            kind: r.kind,
            from: r.from.clone(),
            to: r.to.clone(),
        }
    }
}

impl From<StoredRelationV1> for RelationDef {
    fn from(r: StoredRelationV1) -> Self {
        Self {
            kind: r.kind,
            from: r.from,
            to: r.to,
        }
    }
}

fn to_stored<'a, T: 'a, S: From<&'a T>>(items: &'a [T]) -> Vec<S> {
    items.iter().map(S::from).collect()
}

fn to_domain<S, T: From<S>>(items: Vec<S>) -> Vec<T> {
    items.into_iter().map(T::from).collect()
}

impl Document for StoredFrameworkV1 {
    type Domain = FrameworkDef;
    const WHAT: &'static str = "framework";
    fn format(&self) -> u32 {
        self.format
    }
    fn from_domain(f: &FrameworkDef) -> Self {
        Self {
            format: FORMAT,
            id: f.id.clone(),
            name: f.name.clone(),
            description: f.description.clone(),
            semantics: f.semantics,
            tie_policy: f.tie_policy.clone(),
            options: to_stored(&f.options),
            users: f
                .users
                .iter()
                .map(|u| StoredUserV1 {
                    id: u.id.clone(),
                    label: u.label.clone(),
                })
                .collect(),
            arguments: to_stored(&f.arguments),
            relations: to_stored(&f.relations),
        }
    }
    fn into_domain(self) -> FrameworkDef {
        FrameworkDef {
            id: self.id,
            name: self.name,
            description: self.description,
            semantics: self.semantics,
            tie_policy: self.tie_policy,
            options: to_domain(self.options),
            users: self
                .users
                .into_iter()
                .map(|u| UserDef {
                    id: u.id,
                    label: u.label,
                })
                .collect(),
            arguments: to_domain(self.arguments),
            relations: to_domain(self.relations),
        }
    }
}

impl Document for StoredSnapshotV1 {
    type Domain = Snapshot;
    const WHAT: &'static str = "snapshot";
    fn format(&self) -> u32 {
        self.format
    }
    fn from_domain(s: &Snapshot) -> Self {
        Self {
            format: FORMAT,
            explicit: s.explicit.clone(),
            base_scores: s.base_scores.clone(),
            preferences: s.preferences.clone(),
            added_arguments: to_stored(&s.added_arguments),
            added_relations: to_stored(&s.added_relations),
            semantics: s.semantics,
            tie_policy: s.tie_policy.clone(),
            labels: s.labels.clone(),
            unknown: s.unknown.ids.clone(),
            p_active: s.unknown.p_active.clone(),
            framework_revision: s.framework_revision,
        }
    }
    fn into_domain(self) -> Snapshot {
        Snapshot {
            explicit: self.explicit,
            base_scores: self.base_scores,
            preferences: self.preferences,
            added_arguments: to_domain(self.added_arguments),
            added_relations: to_domain(self.added_relations),
            semantics: self.semantics,
            tie_policy: self.tie_policy,
            labels: self.labels,
            unknown: Unknowns {
                ids: self.unknown,
                p_active: self.p_active,
            },
            framework_revision: self.framework_revision,
        }
    }
}

impl Document for StoredChangeV1 {
    type Domain = Change;
    const WHAT: &'static str = "change";
    fn format(&self) -> u32 {
        self.format
    }
    fn from_domain(c: &Change) -> Self {
        Self {
            format: FORMAT,
            add_arguments: c.add_arguments.as_deref().map(to_stored),
            add_relations: c.add_relations.as_deref().map(to_stored),
            deactivate: c.deactivate.clone(),
            activate: c.activate.clone(),
            base_scores: c.base_scores.clone(),
            preferences: c.preferences.clone(),
            semantics: c.semantics,
            tie_policy: c.tie_policy.clone(),
            labels: c.labels.clone(),
            on_behalf_of: None,
            unknown: c.unknown.clone(),
            p_active: c.p_active.clone(),
            orders: c.orders.clone(),
            extraction: c.extraction.clone(),
            revision: c.revision.as_ref().map(|r| StoredRevisionSwitchV1 {
                from: r.from,
                to: r.to,
                deactivated: r.deactivated.clone(),
            }),
        }
    }
    fn into_domain(self) -> Change {
        Change {
            add_arguments: self.add_arguments.map(to_domain),
            add_relations: self.add_relations.map(to_domain),
            deactivate: self.deactivate,
            activate: self.activate,
            base_scores: self.base_scores,
            preferences: self.preferences,
            semantics: self.semantics,
            tie_policy: self.tie_policy,
            labels: self.labels,
            unknown: self.unknown,
            p_active: self.p_active,
            orders: self.orders,
            extraction: self.extraction,
            revision: self.revision.map(|r| RevisionSwitch {
                from: r.from,
                to: r.to,
                deactivated: r.deactivated,
            }),
        }
    }
}

impl Document for StoredDecisionV1 {
    type Domain = SessionDecision;
    const WHAT: &'static str = "decision";
    fn format(&self) -> u32 {
        self.format
    }
    fn from_domain(s: &SessionDecision) -> Self {
        let d = &s.decision;
        Self {
            format: FORMAT,
            decision_id: s.decision_id.clone(),
            status: d.status,
            selected: d.selected.clone(),
            tied: d.tied.clone(),
            case: d.case,
            cases: d.cases.clone(),
            warnings: d
                .warnings
                .iter()
                .map(|w| StoredWarningV1 {
                    kind: w.kind.clone(),
                    user: w.user.clone(),
                    option: w.option.clone(),
                    preference: w.preference,
                    message: w.message.clone(),
                })
                .collect(),
            candidates: d.candidates.clone(),
            strengths: d.strengths.clone(),
            tie_policy: d.tie_policy.clone(),
        }
    }
    fn into_domain(self) -> SessionDecision {
        SessionDecision {
            decision_id: self.decision_id,
            decision: Decision {
                status: self.status,
                selected: self.selected,
                tied: self.tied,
                case: self.case,
                cases: self.cases,
                warnings: self
                    .warnings
                    .into_iter()
                    .map(|w| Warning {
                        kind: w.kind,
                        user: w.user,
                        option: w.option,
                        preference: w.preference,
                        message: w.message,
                    })
                    .collect(),
                candidates: self.candidates,
                strengths: self.strengths,
                tie_policy: self.tie_policy,
            },
        }
    }
}

/// `sessions.status` (migration 0005): the decision's status as the list filters on it.
pub fn status_text(status: DecisionStatus) -> &'static str {
    match status {
        DecisionStatus::Resolved => "resolved",
        DecisionStatus::Tie => "tie",
    }
}

/// `sessions.preferences` (migration 0005): the current rows, user → option → sign. A plain map
/// (not a tagged document): it is derived from the snapshot and events, which are the record.
pub fn encode_preferences(rows: &PreferenceRows) -> String {
    // A map of strings always serialises.
    serde_json::to_string(rows).unwrap_or_else(|_| "{}".into())
}

/// Reads `sessions.preferences`; `id` names the row in errors.
pub fn decode_preferences(id: &str, json: &str) -> Result<PreferenceRows, StoreError> {
    plain(id, "preferences", json)
}

/// A session's labels as `events.labels` keeps them (migration 0008): a plain JSON object.
pub fn encode_labels(labels: &Labels) -> String {
    // A map of strings always serialises.
    serde_json::to_string(labels).unwrap_or_else(|_| "{}".into())
}

/// Reads the labels of a session as `json_group_object(key, value)` gives them.
pub fn decode_labels(id: &str, json: &str) -> Result<Labels, StoreError> {
    plain(id, "labels", json)
}

fn plain<T: DeserializeOwned>(id: &str, what: &'static str, json: &str) -> Result<T, StoreError> {
    serde_json::from_str(json).map_err(|source| StoreError::Format {
        what,
        id: id.to_string(),
        source,
    })
}

/// An event's `change` document: its change and whom its actor acted for.
pub fn encode_event_change(e: &Event) -> String {
    let mut doc = StoredChangeV1::from_domain(&e.change);
    doc.on_behalf_of = e.on_behalf_of.clone();
    serde_json::to_string(&doc).unwrap_or_default()
}

/// Decodes an event's stored columns.
pub fn decode_event(
    session_id: &str,
    version: i64,
    time: String,
    actor: Option<String>,
    change: &str,
    decision: &str,
) -> Result<Event, StoreError> {
    let row = format!("{session_id} v{version}");
    let mut doc = decode_document::<StoredChangeV1>(&row, change)?;
    Ok(Event {
        version,
        time,
        actor,
        on_behalf_of: doc.on_behalf_of.take(),
        change: doc.into_domain(),
        decision: decode_decision(&row, decision)?,
    })
}

/// An interaction event's `change` document: the shared change and whom its actor acted for
/// (the same document as a session event's `change`).
pub fn encode_interaction_change(e: &InteractionEvent) -> String {
    let mut doc = StoredChangeV1::from_domain(&e.change);
    doc.on_behalf_of = e.on_behalf_of.clone();
    serde_json::to_string(&doc).unwrap_or_default()
}

/// An interaction event's `sessions` document: feature → the session version it produced.
pub fn encode_interaction_sessions(e: &InteractionEvent) -> String {
    serde_json::to_string(&e.sessions).unwrap_or_default()
}

/// Decodes an interaction event's stored columns.
pub fn decode_interaction_event(
    interaction_id: &str,
    version: i64,
    time: String,
    actor: Option<String>,
    change: &str,
    sessions: &str,
) -> Result<InteractionEvent, StoreError> {
    let row = format!("interaction {interaction_id} v{version}");
    let mut doc = decode_document::<StoredChangeV1>(&row, change)?;
    Ok(InteractionEvent {
        version,
        time,
        actor,
        on_behalf_of: doc.on_behalf_of.take(),
        change: doc.into_domain(),
        sessions: plain(&row, "interaction event", sessions)?,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The stored format is forever: this document must keep reading (and writing) as it does.
    const DECISION: &str = r#"{"format":1,"decision_id":"0193","status":"tie","selected":null,"tied":["r","not_r"],"case":"NC.3","cases":["C.1","NC.3"],"warnings":[{"kind":"inconsistent_user","user":"u","option":"r","preference":"+","message":"m"}],"candidates":["r","not_r"],"strengths":{"not_r":0.5,"r":0.5},"tie_policy":"prefer:r"}"#;
    const SNAPSHOT: &str = r#"{"format":1,"explicit":["X"],"base_scores":{"X":0.25},"preferences":{"u":{"r":"-"}},"added_arguments":[{"id":"X","base_score":0.25,"owner":"u","activation":"any_supporter"}],"added_relations":[{"type":"support","from":"X","to":"r"}],"semantics":"df_quad","tie_policy":"first"}"#;

    #[test]
    fn golden_documents_round_trip_byte_for_byte() {
        let d = decode_decision("s", DECISION).unwrap();
        assert_eq!(d.decision.case, Case::NC3);
        assert_eq!(d.decision.tie_policy, TiePolicy::Prefer("r".into()));
        assert_eq!(encode_decision(&d), DECISION);
        let s = decode_snapshot("s", SNAPSHOT).unwrap();
        assert_eq!(s.semantics, SemanticsKind::DfQuad);
        assert_eq!(
            s.added_arguments[0].activation,
            Some(Activation::AnySupporter)
        );
        assert_eq!(encode_snapshot(&s), SNAPSHOT);
    }

    #[test]
    fn unknown_fields_are_ignored_and_unknown_formats_refused() {
        let extra = SNAPSHOT.replacen("{\"format\":1,", "{\"format\":1,\"future\":[1,2],", 1);
        assert!(decode_snapshot("s", &extra).is_ok());
        let newer = SNAPSHOT.replacen("\"format\":1", "\"format\":2", 1);
        let e = decode_snapshot("s", &newer).unwrap_err();
        assert!(
            matches!(
                e,
                StoreError::Format {
                    what: "snapshot",
                    ..
                }
            ),
            "{e:?}"
        );
        // Labels are optional: older documents have none, and a labelled one round-trips.
        assert!(decode_snapshot("s", SNAPSHOT).unwrap().labels.is_empty());
        let labelled = format!(
            r#"{},"labels":{{"room":"3B"}}}}"#,
            &SNAPSHOT[..SNAPSHOT.len() - 1]
        );
        let s = decode_snapshot("s", &labelled).unwrap();
        assert_eq!(s.labels["room"], "3B");
        assert_eq!(encode_snapshot(&s), labelled);
        let relabel = r#"{"format":1,"labels":{"robot":null,"room":"4A"}}"#;
        let c = decode_change("s", relabel).unwrap();
        assert_eq!(c.labels.as_ref().unwrap()["robot"], None);
        assert_eq!(encode_change(&c), relabel);
        let change = decode_change("s", r#"{"format":1,"activate":["T3"],"actor":"x"}"#).unwrap();
        assert_eq!(change.activate, Some(vec!["T3".to_string()]));
        assert_eq!(encode_change(&change), r#"{"format":1,"activate":["T3"]}"#);
    }
}
