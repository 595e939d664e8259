//! Sessions at the edge (API.md "Sessions"): the wire shapes of creating and changing a session
//! and of its views, and the resolution of a request against the current session into a domain
//! [`Change`] (ids, scores and preferences checked, errors naming the field from the start). The
//! use cases themselves are `app::sessions`.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

use crate::app::Resolved;
use crate::app::session::{
    self as domain, ApplyError, ArgumentDef, Change, Event, RelationDef, Session, SessionMeta,
    Template,
};
use crate::app::sessions::DirectChange;
use crate::mup::{TiePolicy, activation};
use crate::qbaf::{BaseScore, SemanticsKind};

use super::dto::{ArgumentDto, Preferences, RelationDto, parse_preferences, present};
use super::unknowns::{check_unknowns, needs_unknown, order_base_scores, unknown_indices};
use super::wire::Decision;
use crate::app::rejection::{RejectKind, Rejection};

/// Most unknown observations a session holds: every decision read enumerates their completions
/// (2^20 at most), whatever the state they are then read in.
pub const MAX_SESSION_UNKNOWNS: usize = crate::analysis::unknown::MAX_ENUMERATED;

/// Longest accepted `actor`.
pub const MAX_ACTOR_LEN: usize = 128;

/// Most labels a session carries.
pub const MAX_LABELS: usize = 16;
/// Longest label key (a DNS label's length).
pub const MAX_LABEL_KEY_LEN: usize = 63;
/// Longest label value, in characters.
pub const MAX_LABEL_VALUE_LEN: usize = 256;

/// Body of `POST /v1/sessions`.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
#[serde(deny_unknown_fields)]
#[schema(example = json!({"framework": "frailty-repeat", "active": ["CG4", "CG5", "CR3"], "preferences": {"caregiver": {"r": "+", "not_r": "-"}, "care_recipient": {"r": "-", "not_r": "+"}}, "actor": "tablet"}))]
pub struct CreateSession {
    /// Framework (template) id.
    #[schema(nullable = false)]
    #[schema(example = "frailty-repeat")]
    pub framework: String,
    /// user → option → sign, for the framework's declared users (missing options mean `"0"`).
    #[serde(
        default,
        skip_serializing_if = "Option::is_none",
        deserialize_with = "present"
    )]
    #[schema(nullable = false)]
    pub preferences: Option<Preferences>,
    /// Arguments to activate (options are always active and cannot be listed).
    #[serde(
        default,
        skip_serializing_if = "Option::is_none",
        deserialize_with = "present"
    )]
    #[schema(nullable = false)]
    #[schema(example = json!(["CG4", "CG5", "CR3"]))]
    pub active: Option<Vec<String>>,
    /// Base scores τ overriding the template's, by argument id.
    #[serde(
        default,
        skip_serializing_if = "Option::is_none",
        deserialize_with = "present"
    )]
    #[schema(nullable = false)]
    pub base_scores: Option<BTreeMap<String, f64>>,
    /// Overrides the framework's semantics.
    #[serde(
        default,
        skip_serializing_if = "Option::is_none",
        deserialize_with = "present"
    )]
    #[schema(nullable = false)]
    pub semantics: Option<SemanticsKind>,
    /// Overrides the framework's tie policy.
    #[serde(
        default,
        skip_serializing_if = "Option::is_none",
        deserialize_with = "present"
    )]
    #[schema(nullable = false)]
    pub tie_policy: Option<TiePolicy>,
    /// What the session is about, as key → value (`{"subject": "p-0042", "room": "3B"}`): at most
    /// 16 labels; keys 1-63 characters of `a-z 0-9 _ . - /`; values 1-256 characters without
    /// control characters. `GET /v1/sessions?label=key=value` finds sessions by them.
    #[serde(
        default,
        skip_serializing_if = "Option::is_none",
        deserialize_with = "present"
    )]
    #[schema(nullable = false)]
    #[schema(example = json!({"subject": "p-0042", "room": "3B", "robot": "tiago-2"}))]
    pub labels: Option<BTreeMap<String, String>>,
    /// Arguments whose activation the robot does not know (issue 25), replacing the session's
    /// earlier unknowns (`[]` clears them): read as `POST /v1/evaluate` reads `unknown` (never
    /// active, not options, not derived). Activating or deactivating an unknown later observes it
    /// and takes it out of the set. The decision read then reports `determined`, `outcomes` and
    /// `relevant`; at most 20 unknowns per session.
    #[serde(
        default,
        skip_serializing_if = "Option::is_none",
        deserialize_with = "present"
    )]
    #[schema(nullable = false)]
    #[schema(example = json!(["T2", "T4"]))]
    pub unknown: Option<Vec<String>>,
    /// Prior probability that each of `unknown` is active, in its order (needs `unknown`).
    #[serde(
        default,
        skip_serializing_if = "Option::is_none",
        deserialize_with = "present"
    )]
    #[schema(nullable = false)]
    pub p_active: Option<Vec<f64>>,
    /// Preference orders instead of base scores: user → order over the user's own arguments
    /// (`"CG1 > CG4 = CG5 >> CG3"`), turned into base scores by `extraction` and recorded in the
    /// event with the scores they gave. An ordered argument must not also be in `base_scores`.
    #[serde(
        default,
        skip_serializing_if = "Option::is_none",
        deserialize_with = "present"
    )]
    #[schema(nullable = false)]
    #[schema(example = json!({"caregiver": "CG4 > CG5"}))]
    pub orders: Option<BTreeMap<String, String>>,
    /// The base score extraction function for `orders` (default `from_rank_edged`), named as in
    /// `POST /v1/evaluate`.
    #[serde(
        default,
        skip_serializing_if = "Option::is_none",
        deserialize_with = "present"
    )]
    #[schema(nullable = false)]
    pub extraction: Option<String>,
    /// Who created the session (recorded in the creation event).
    #[serde(
        default,
        skip_serializing_if = "Option::is_none",
        deserialize_with = "present"
    )]
    #[schema(nullable = false)]
    pub actor: Option<String>,
}

/// Body of `PATCH /v1/sessions/{id}`: one change set, applied atomically (all or nothing). Within a
/// change set, added arguments and relations come first (so the other fields may name them), then
/// deactivations, activations, base scores, preferences, semantics and tie policy.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
#[serde(deny_unknown_fields)]
#[schema(example = json!({"activate": ["T3"], "actor": "robot-1"}))]
pub struct ChangeSet {
    /// Arguments to activate explicitly (options are always active and cannot be named here).
    #[serde(
        default,
        skip_serializing_if = "Option::is_none",
        deserialize_with = "present"
    )]
    #[schema(nullable = false)]
    pub activate: Option<Vec<String>>,
    /// Arguments to deactivate. Options cannot be deactivated, nor an `any_supporter` argument while
    /// one of its supporters stays active (422 naming them).
    #[serde(
        default,
        skip_serializing_if = "Option::is_none",
        deserialize_with = "present"
    )]
    #[schema(nullable = false)]
    pub deactivate: Option<Vec<String>>,
    /// New base scores τ, by argument id (finite, in [0, 1]).
    #[serde(
        default,
        skip_serializing_if = "Option::is_none",
        deserialize_with = "present"
    )]
    #[schema(nullable = false)]
    pub base_scores: Option<BTreeMap<String, f64>>,
    /// Replaces the preferences of each named user (options missing from a user's row become `"0"`);
    /// users not named keep theirs.
    #[serde(
        default,
        skip_serializing_if = "Option::is_none",
        deserialize_with = "present"
    )]
    #[schema(nullable = false)]
    pub preferences: Option<Preferences>,
    /// New arguments for this session only (inactive until activated; the template is unchanged).
    /// A session adds at most `--max-session-added-arguments` (default 1000) over all its change
    /// sets.
    #[serde(
        default,
        skip_serializing_if = "Option::is_none",
        deserialize_with = "present"
    )]
    #[schema(nullable = false)]
    pub add_arguments: Option<Vec<ArgumentDto>>,
    /// New relations for this session only; the structure rules are re-checked. A session adds at
    /// most `--max-session-added-relations` (default 5000) over all its change sets.
    #[serde(
        default,
        skip_serializing_if = "Option::is_none",
        deserialize_with = "present"
    )]
    #[schema(nullable = false)]
    pub add_relations: Option<Vec<RelationDto>>,
    /// New semantics for the session.
    #[serde(
        default,
        skip_serializing_if = "Option::is_none",
        deserialize_with = "present"
    )]
    #[schema(nullable = false)]
    pub semantics: Option<SemanticsKind>,
    /// New tie policy for the session.
    #[serde(
        default,
        skip_serializing_if = "Option::is_none",
        deserialize_with = "present"
    )]
    #[schema(nullable = false)]
    pub tie_policy: Option<TiePolicy>,
    /// Labels to set (a string) or remove (`null`); labels not named keep their values
    /// (`{"room": "4A", "robot": null}`). The same rules as at creation hold for the labels the
    /// session has afterwards. In the event log, only the labels that changed are listed.
    #[serde(
        default,
        skip_serializing_if = "Option::is_none",
        deserialize_with = "present"
    )]
    #[schema(nullable = false)]
    #[schema(example = json!({"room": "4A", "robot": null}))]
    pub labels: Option<BTreeMap<String, Option<String>>>,
    /// Arguments whose activation the robot does not know (issue 25), replacing the session's
    /// earlier unknowns (`[]` clears them): read as `POST /v1/evaluate` reads `unknown` (never
    /// active, not options, not derived). Activating or deactivating an unknown later observes it
    /// and takes it out of the set. The decision read then reports `determined`, `outcomes` and
    /// `relevant`; at most 20 unknowns per session.
    #[serde(
        default,
        skip_serializing_if = "Option::is_none",
        deserialize_with = "present"
    )]
    #[schema(nullable = false)]
    #[schema(example = json!(["T2", "T4"]))]
    pub unknown: Option<Vec<String>>,
    /// Prior probability that each of `unknown` is active, in its order (needs `unknown`).
    #[serde(
        default,
        skip_serializing_if = "Option::is_none",
        deserialize_with = "present"
    )]
    #[schema(nullable = false)]
    pub p_active: Option<Vec<f64>>,
    /// Preference orders instead of base scores: user → order over the user's own arguments
    /// (`"CG1 > CG4 = CG5 >> CG3"`), turned into base scores by `extraction` and recorded in the
    /// event with the scores they gave. An ordered argument must not also be in `base_scores`.
    #[serde(
        default,
        skip_serializing_if = "Option::is_none",
        deserialize_with = "present"
    )]
    #[schema(nullable = false)]
    #[schema(example = json!({"caregiver": "CG4 > CG5"}))]
    pub orders: Option<BTreeMap<String, String>>,
    /// The base score extraction function for `orders` (default `from_rank_edged`), named as in
    /// `POST /v1/evaluate`.
    #[serde(
        default,
        skip_serializing_if = "Option::is_none",
        deserialize_with = "present"
    )]
    #[schema(nullable = false)]
    pub extraction: Option<String>,
    /// Who made the change (robot, app, clinician), recorded in the event.
    #[serde(
        default,
        skip_serializing_if = "Option::is_none",
        deserialize_with = "present"
    )]
    #[schema(nullable = false)]
    #[schema(example = "robot-1")]
    pub actor: Option<String>,
}

/// A session decision: the MUPCR decision plus the id the event log and `X-Decision-Id` repeat.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
pub struct SessionDecision {
    /// UUID v7: unique and sortable by time.
    #[schema(format = Uuid, example = "01930c4e-8f5a-7b3c-9d2e-4f6a8b0c1d2e")]
    pub decision_id: String,
    #[serde(flatten)]
    pub decision: Decision,
}

impl From<&domain::SessionDecision> for SessionDecision {
    fn from(d: &domain::SessionDecision) -> Self {
        Self {
            decision_id: d.decision_id.clone(),
            decision: (&d.decision).into(),
        }
    }
}

/// A session as `GET /v1/sessions/{id}` shows it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
pub struct SessionView {
    /// UUID v7.
    #[schema(format = Uuid)]
    pub id: String,
    /// The framework (template) id.
    pub framework: String,
    /// The revision of `framework` the session runs on (it keeps it until migrated).
    #[schema(minimum = 1)]
    pub framework_revision: i64,
    /// Accepted change sets so far (1 = just created); the `ETag` repeats it.
    pub version: i64,
    /// RFC 3339, UTC.
    #[schema(format = DateTime)]
    pub created_at: String,
    /// RFC 3339, UTC: time of the latest change set.
    #[schema(format = DateTime)]
    pub updated_at: String,
    pub semantics: SemanticsKind,
    pub tie_policy: TiePolicy,
    /// p̂: every declared user's sign for every option.
    pub preferences: Preferences,
    /// The effectively active non-option arguments, in framework order: explicitly activated ones and
    /// `any_supporter` ones with an active supporter. Options are always active and not listed.
    pub active: Vec<String>,
    /// The explicitly activated non-option arguments, in framework order.
    pub explicit: Vec<String>,
    /// The current base score τ of every argument (options, template and added arguments).
    pub base_scores: BTreeMap<String, f64>,
    /// Arguments added to this session by change sets.
    pub added_arguments: Vec<ArgumentDto>,
    /// Relations added to this session by change sets.
    pub added_relations: Vec<RelationDto>,
    /// The session's labels.
    pub labels: BTreeMap<String, String>,
    /// The unknown observations (issue 25), in their order; absent when there are none.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub unknown: Vec<String>,
    /// P(active) of each of `unknown`, when priors were given.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(nullable = false)]
    pub p_active: Option<Vec<f64>>,
    /// The decision of the current state.
    pub decision: SessionDecision,
}

/// One entry of `GET /v1/sessions/{id}/events`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
pub struct EventView {
    /// The session version this change set produced (1 = creation).
    pub version: i64,
    /// RFC 3339, UTC.
    #[schema(format = DateTime)]
    pub time: String,
    /// Who made the change, when given.
    #[schema(required = true)]
    pub actor: Option<String>,
    /// With API keys on, `actor` is the key's name and this is the actor the request named.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(nullable = false)]
    pub on_behalf_of: Option<String>,
    /// `created` (version 1) or `changed`.
    #[schema(example = "changed")]
    pub kind: String,
    /// The accepted change set (the creation body as a change set for version 1).
    pub change: ChangeSet,
    /// The decision it led to.
    pub decision: SessionDecision,
    /// The change in words, one line, with argument labels and user names (computed when served).
    #[schema(
        example = "observed: Lost balance in the SPPB standing-balance test; Caregiver now prefers Repeat the test"
    )]
    pub description: String,
    /// The change explanation of this event (`/v1/sessions/{id}/events/{version}/explanation`),
    /// on changes whose decision differs from the previous event's (on a session stream, also on
    /// the first change it sends; on the ward stream, on every change).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(
        nullable = false,
        example = "/v1/sessions/0193a5b2-7c1d-7e4f-9a8b-0c1d2e3f4a5b/events/2/explanation"
    )]
    pub explanation: Option<String>,
}

impl SessionView {
    /// The view of `session` at the version `meta` describes.
    pub fn new(meta: &SessionMeta, session: &Session, decision: &domain::SessionDecision) -> Self {
        let state = session.state();
        SessionView {
            id: meta.id.clone(),
            framework: meta.framework.clone(),
            framework_revision: session.revision(),
            version: meta.version,
            created_at: meta.created_at.clone(),
            updated_at: meta.updated_at.clone(),
            semantics: state.semantics,
            tie_policy: state.tie_policy.clone(),
            preferences: Preferences(session.preferences()),
            active: session.active_ids(),
            explicit: session.explicit_ids(),
            base_scores: session.base_scores(),
            added_arguments: session
                .added_arguments()
                .iter()
                .map(ArgumentDto::from)
                .collect(),
            added_relations: session
                .added_relations()
                .iter()
                .map(RelationDto::from)
                .collect(),
            labels: session.labels().clone(),
            unknown: session.unknown().ids.clone(),
            p_active: session.unknown().p_active.clone(),
            decision: decision.into(),
        }
    }
}

impl EventView {
    /// The view of `e` with its line in words.
    pub fn new(e: &Event, description: String) -> Self {
        EventView {
            version: e.version,
            time: e.time.clone(),
            actor: e.actor.clone(),
            on_behalf_of: e.on_behalf_of.clone(),
            kind: if e.version == 1 { "created" } else { "changed" }.into(),
            change: ChangeSet::from_change(&e.change, e.actor.clone()),
            decision: (&e.decision).into(),
            description,
            explanation: None,
        }
    }

    /// With the link to this event's change explanation (nothing for the creation).
    pub fn linked(mut self, session_id: &str) -> Self {
        if self.version >= 2 {
            self.explanation = Some(format!(
                "/v1/sessions/{session_id}/events/{}/explanation",
                self.version
            ));
        }
        self
    }
}

impl ChangeSet {
    /// A recorded change as the change set it amounts to.
    pub fn from_change(c: &Change, actor: Option<String>) -> Self {
        ChangeSet {
            activate: c.activate.clone(),
            deactivate: c.deactivate.clone(),
            base_scores: c.base_scores.clone(),
            preferences: c.preferences.clone().map(Preferences),
            add_arguments: c
                .add_arguments
                .as_ref()
                .map(|l| l.iter().map(ArgumentDto::from).collect()),
            add_relations: c
                .add_relations
                .as_ref()
                .map(|l| l.iter().map(RelationDto::from).collect()),
            semantics: c.semantics,
            tie_policy: c.tie_policy.clone(),
            labels: c.labels.clone(),
            unknown: c.unknown.clone(),
            p_active: c.p_active.clone(),
            orders: c.orders.clone(),
            extraction: c.extraction.clone(),
            actor,
        }
    }
}

impl CreateSession {
    /// The creation as the first change set of the session's log (version 1).
    pub fn as_change_set(&self) -> ChangeSet {
        ChangeSet {
            activate: self.active.clone(),
            base_scores: self.base_scores.clone(),
            preferences: self.preferences.clone(),
            semantics: self.semantics,
            tie_policy: self.tie_policy.clone(),
            labels: self.labels.as_ref().map(|l| {
                l.iter()
                    .map(|(k, v)| (k.clone(), Some(v.clone())))
                    .collect()
            }),
            unknown: self.unknown.clone(),
            p_active: self.p_active.clone(),
            orders: self.orders.clone(),
            extraction: self.extraction.clone(),
            actor: self.actor.clone(),
            ..ChangeSet::default()
        }
    }

    /// Resolves this body against `template`'s initial state (nothing active, everyone
    /// indifferent); errors name this body's fields.
    pub fn resolve(&self, template: &Template) -> Result<Resolved, Rejection> {
        resolve(&Session::new(template), &self.as_change_set()).map_err(|mut p| {
            // The change set calls `active` `activate`.
            if let Some(rest) = p.field.as_deref().and_then(|f| f.strip_prefix("activate")) {
                p.field = Some(format!("active{rest}"));
            }
            p
        })
    }
}

impl ChangeSet {
    /// Whether the change set changes nothing: no field but `actor`, or only empty lists and maps.
    pub fn is_empty(&self) -> bool {
        fn none<T>(list: &Option<Vec<T>>) -> bool {
            list.as_ref().is_none_or(Vec::is_empty)
        }
        none(&self.activate)
            && none(&self.deactivate)
            && none(&self.add_arguments)
            && none(&self.add_relations)
            && self.base_scores.as_ref().is_none_or(BTreeMap::is_empty)
            && self.preferences.as_ref().is_none_or(|p| p.is_empty())
            && self.semantics.is_none()
            && self.tie_policy.is_none()
            && self.labels.as_ref().is_none_or(BTreeMap::is_empty)
            && self.unknown.is_none()
            && self.p_active.is_none()
            && self.orders.as_ref().is_none_or(BTreeMap::is_empty)
            && self.extraction.is_none()
    }
}

/// Resolves a `PATCH` body: as [`resolve`], but a change set that changes nothing is refused, since
/// it would record an event and a new version for nothing.
pub fn resolve_patch(session: &Session, change: &ChangeSet) -> Result<Resolved, Rejection> {
    let empty = || {
        Rejection::new(
            RejectKind::EmptyChange,
            "the change set changes nothing: give at least one of activate, deactivate, \
             base_scores, preferences, add_arguments, add_relations, semantics, tie_policy, \
             labels (that change a label), unknown (that changes the unknowns) or orders",
        )
    };
    if change.is_empty() {
        return Err(empty());
    }
    let resolved = resolve(session, change)?;
    // Labels set to the values they have (or removed while absent) change nothing either.
    let only_labels = ChangeSet {
        labels: None,
        ..change.clone()
    }
    .is_empty();
    if only_labels && resolved.change.labels.is_none() {
        return Err(empty());
    }
    // Unknowns set to the ones the session has change nothing either.
    let only_unknowns = ChangeSet {
        unknown: None,
        p_active: None,
        ..change.clone()
    }
    .is_empty();
    if only_unknowns && change.unknown.is_some() && resolved.next.unknown() == session.unknown() {
        return Err(empty());
    }
    Ok(resolved)
}

impl DirectChange for ChangeSet {
    fn named(&self) -> Vec<(String, &str)> {
        let mut named = Vec::new();
        for (name, list) in [
            ("activate", &self.activate),
            ("deactivate", &self.deactivate),
        ] {
            for (i, id) in list.iter().flatten().enumerate() {
                named.push((format!("{name}[{i}]"), id.as_str()));
            }
        }
        for id in self.base_scores.iter().flat_map(BTreeMap::keys) {
            named.push((format!("base_scores.{id}"), id.as_str()));
        }
        // An unknown shared observation is not known in any feature: only the interaction says so.
        for (i, id) in self.unknown.iter().flatten().enumerate() {
            named.push((format!("unknown[{i}]"), id.as_str()));
        }
        for (i, a) in self.add_arguments.iter().flatten().enumerate() {
            named.push((format!("add_arguments[{i}].id"), a.id.as_str()));
        }
        // A relation into a shared argument bears on it in this feature alone: on its strength,
        // and through a support on whether it is active, now or once its other supporters go.
        for (i, r) in self.add_relations.iter().flatten().enumerate() {
            named.push((format!("add_relations[{i}].to"), r.to.as_str()));
        }
        named
    }

    fn label_keys(&self) -> Vec<&str> {
        self.labels
            .iter()
            .flat_map(BTreeMap::keys)
            .map(String::as_str)
            .collect()
    }

    fn added(&self) -> (usize, usize) {
        (
            self.add_arguments.as_ref().map_or(0, Vec::len),
            self.add_relations.as_ref().map_or(0, Vec::len),
        )
    }

    fn resolve(&self, session: &Session) -> Result<Resolved, Rejection> {
        resolve_patch(session, self)
    }
}

/// Checks a change of labels against the session's `current` ones; the labels that actually
/// change (`None` when none does). Errors name `labels.<key>`, or `labels` for the count.
pub fn resolve_labels(
    current: &domain::Labels,
    change: &BTreeMap<String, Option<String>>,
) -> Result<Option<domain::LabelChange>, Rejection> {
    let mut after = current.clone();
    let mut changed = domain::LabelChange::new();
    for (key, value) in change {
        let field = format!("labels.{key}");
        let key_ok = (1..=MAX_LABEL_KEY_LEN).contains(&key.len())
            && key.bytes().all(|b| {
                b.is_ascii_lowercase()
                    || b.is_ascii_digit()
                    || matches!(b, b'_' | b'.' | b'-' | b'/')
            });
        if !key_ok {
            return Err(Rejection::invalid(
                field,
                format!(
                    "label keys are 1-{MAX_LABEL_KEY_LEN} characters of a-z, 0-9, _ . - /, not {key:?}"
                ),
            ));
        }
        match value {
            Some(value) => {
                let n = value.chars().count();
                if n == 0 || n > MAX_LABEL_VALUE_LEN || value.chars().any(char::is_control) {
                    return Err(Rejection::invalid(
                        field,
                        format!(
                            "label values are 1-{MAX_LABEL_VALUE_LEN} characters without control characters"
                        ),
                    ));
                }
                if after.get(key) != Some(value) {
                    after.insert(key.clone(), value.clone());
                    changed.insert(key.clone(), Some(value.clone()));
                }
            }
            None => {
                if after.remove(key).is_some() {
                    changed.insert(key.clone(), None);
                }
            }
        }
    }
    if after.len() > MAX_LABELS {
        return Err(Rejection::invalid(
            "labels",
            format!(
                "a session carries at most {MAX_LABELS} labels; this change would leave it {}",
                after.len()
            ),
        ));
    }
    Ok((!changed.is_empty()).then_some(changed))
}

/// Resolves a change set against `session`, validating all of it: every error is a 422 naming the
/// field (and the argument ids) at fault. Within a change set, added arguments and relations come
/// first (so the other fields may name them), then deactivations, activations, base scores,
/// preferences, semantics and tie policy.
pub fn resolve(session: &Session, change: &ChangeSet) -> Result<Resolved, Rejection> {
    if let Some(actor) = &change.actor {
        validate_actor(actor)?;
    }
    let labels = match &change.labels {
        Some(l) => resolve_labels(session.labels(), l)?,
        None => None,
    };
    let add_arguments = change
        .add_arguments
        .as_ref()
        .map(|list| {
            list.iter()
                .enumerate()
                .map(|(i, a)| {
                    let field = format!("add_arguments[{i}]");
                    a.check_owner(&field, session.framework().users())?;
                    a.parse(&field)?;
                    Ok(ArgumentDef::from(a))
                })
                .collect::<Result<Vec<_>, Rejection>>()
        })
        .transpose()?;
    let add_relations: Option<Vec<RelationDef>> = change
        .add_relations
        .as_ref()
        .map(|l| l.iter().map(RelationDef::from).collect());
    let extended = session
        .extend(
            add_arguments.as_deref().unwrap_or(&[]),
            add_relations.as_deref().unwrap_or(&[]),
        )
        .map_err(apply_problem)?;
    let f = extended.framework();
    let q = f.qbaf();

    let deactivate = resolve_ids(q, change.deactivate.as_deref(), "deactivate")?;
    let activate = resolve_ids(q, change.activate.as_deref(), "activate")?;
    for (i, &a) in deactivate.iter().enumerate() {
        if f.is_option(a) {
            return Err(Rejection::invalid(
                format!("deactivate[{i}]"),
                format!("{} is an option; options are always active", q.id(a)),
            )
            .with_argument(q.id(a).as_str()));
        }
        if let Some(j) = activate.iter().position(|&b| b == a) {
            return Err(Rejection::invalid(
                format!("activate[{j}]"),
                format!("{} is both activated and deactivated", q.id(a)),
            )
            .with_argument(q.id(a).as_str()));
        }
    }
    for (j, &a) in activate.iter().enumerate() {
        if f.is_option(a) {
            return Err(Rejection::invalid(
                format!("activate[{j}]"),
                format!("{} is an option; options are always active", q.id(a)),
            )
            .with_argument(q.id(a).as_str()));
        }
    }

    let base_scores = change
        .base_scores
        .as_ref()
        .map(|scores| {
            scores
                .iter()
                .map(|(id, &score)| {
                    let field = format!("base_scores.{id}");
                    if q.index_of(id).is_none() {
                        return Err(
                            Rejection::invalid(&field, format!("unknown argument {id:?}"))
                                .with_argument(id),
                        );
                    }
                    let score = BaseScore::new(score).map_err(|e| {
                        Rejection::invalid(&field, format!("argument {id}: {e}")).with_argument(id)
                    })?;
                    Ok((id.clone(), score.get()))
                })
                .collect::<Result<BTreeMap<_, _>, Rejection>>()
        })
        .transpose()?;

    // Each named user's row, completed over every option: what the preferences became.
    let preferences = change
        .preferences
        .as_ref()
        .map(|prefs| {
            let option_ids = f.option_ids();
            let stated = parse_preferences(prefs, f.users(), &option_ids, "preferences", false)?;
            Ok::<_, Rejection>(
                f.users()
                    .iter()
                    .enumerate()
                    .filter(|(_, user)| prefs.contains_key(*user))
                    .map(|(u, user)| {
                        let row = option_ids
                            .iter()
                            .enumerate()
                            .map(|(k, o)| (o.to_string(), stated.sign(u, k)))
                            .collect();
                        (user.clone(), row)
                    })
                    .collect(),
            )
        })
        .transpose()?;

    if let Some(policy) = &change.tie_policy {
        policy
            .check(&f.option_ids())
            .map_err(|e| Rejection::invalid("tie_policy", e.to_string()))?;
    }

    // Orders become base scores beside the explicit ones (an argument has one or the other).
    let explicit_scores = change.base_scores.as_ref();
    let ordered = order_base_scores(
        q,
        |a, user| f.info(a).owner.as_deref() == Some(user),
        change.orders.as_ref(),
        change.extraction.as_deref(),
        |a| explicit_scores.is_some_and(|s| s.contains_key(q.id(a).as_str())),
    )?;
    let base_scores = if ordered.is_empty() {
        base_scores
    } else {
        let mut all = base_scores.unwrap_or_default();
        all.extend(ordered.iter().map(|&(a, s)| (q.id(a).to_string(), s.get())));
        Some(all)
    };
    let unknown = change
        .unknown
        .as_ref()
        .map(|ids| {
            if ids.len() > MAX_SESSION_UNKNOWNS {
                return Err(Rejection::invalid(
                    "unknown",
                    format!(
                        "a session has at most {MAX_SESSION_UNKNOWNS} unknowns, not {}",
                        ids.len()
                    ),
                )
                .with_limit("unknown", MAX_SESSION_UNKNOWNS as u64));
            }
            unknown_indices(q, ids)
        })
        .transpose()?;
    if unknown.is_none() && change.p_active.is_some() {
        return Err(needs_unknown("p_active"));
    }

    let resolved = Change {
        add_arguments,
        add_relations,
        deactivate: change.deactivate.clone(),
        activate: change.activate.clone(),
        base_scores,
        preferences,
        semantics: change.semantics,
        tie_policy: change.tie_policy.clone(),
        labels,
        unknown: change.unknown.clone(),
        p_active: change.p_active.clone(),
        orders: change.orders.clone().filter(|o| !o.is_empty()),
        extraction: change.extraction.clone(),
        revision: None,
    };
    // The additions are in `extended` already; the rest only sets values.
    let next = extended
        .apply(&Change {
            add_arguments: None,
            add_relations: None,
            ..resolved.clone()
        })
        .map_err(apply_problem)?;

    // A derived argument cannot be switched off while a supporter keeps it active: accepting the
    // change would record an event that changes nothing.
    if !deactivate.is_empty() {
        let f = next.framework();
        let active = activation::closure(f, &next.state().explicit, &[]);
        for (i, &a) in deactivate.iter().enumerate() {
            let by = activation::kept_active_by(f, &active, a);
            if !by.is_empty() {
                let supporters: Vec<&str> = by.iter().map(|&b| q.id(b).as_str()).collect();
                return Err(Rejection::invalid(
                    format!("deactivate[{i}]"),
                    format!(
                        "{} follows its supporters and stays active while {} is active; deactivate those instead",
                        q.id(a),
                        supporters.join(", ")
                    ),
                )
                .with_argument(q.id(a).as_str()));
            }
        }
    }
    // The unknowns are checked against the state the change leaves (an unknown activated by the
    // same change set is refused, as in `POST /v1/evaluate`).
    if let Some(u) = &unknown {
        check_unknowns(
            next.framework(),
            next.state(),
            u,
            change.p_active.as_deref(),
        )?;
    }
    Ok(Resolved {
        change: resolved,
        actor: change.actor.clone(),
        on_behalf_of: None,
        next,
    })
}

/// Additions that break a rule; the other variants cannot follow a successful resolution.
fn apply_problem(e: ApplyError) -> Rejection {
    match e {
        ApplyError::Extend(e) => {
            let mut p = Rejection::from_extend(&e);
            // Structure errors name the template's lists; in a change set they come from these.
            if p.field.as_deref() == Some("relations") {
                p.field = Some("add_relations".into());
            }
            p
        }
        ApplyError::InvalidArgument(id) => {
            Rejection::invalid("add_arguments", format!("argument {id:?} is invalid"))
                .with_argument(id)
        }
        ApplyError::Unknown { field, id } => {
            Rejection::invalid(field, format!("unknown argument {id:?}")).with_argument(id)
        }
        e @ ApplyError::Revision { .. } => Rejection::invalid("revision", e.to_string()),
    }
}

/// Argument indices for a list of ids; unknown ids are a 422 naming all of them.
fn resolve_ids(
    q: &crate::qbaf::Qbaf,
    ids: Option<&[String]>,
    field: &str,
) -> Result<Vec<usize>, Rejection> {
    let ids = ids.unwrap_or(&[]);
    let unknown: Vec<(usize, &String)> = ids
        .iter()
        .enumerate()
        .filter(|(_, id)| q.index_of(id).is_none())
        .collect();
    if let Some(&(first, _)) = unknown.first() {
        let names: Vec<String> = unknown.iter().map(|(_, id)| (*id).clone()).collect();
        let mut p = Rejection::new(
            RejectKind::UnknownArgument,
            format!(
                "{field} names arguments that are not in this session's framework: {}",
                names.join(", ")
            ),
        )
        .with_field(format!("{field}[{first}]"))
        .with_argument(names[0].clone());
        p.arguments = Some(names);
        return Err(p);
    }
    Ok(ids.iter().filter_map(|id| q.index_of(id)).collect())
}

/// An actor's name: 1-[`MAX_ACTOR_LEN`] characters without control characters.
pub fn validate_actor(actor: &str) -> Result<(), Rejection> {
    if actor.is_empty()
        || actor.chars().count() > MAX_ACTOR_LEN
        || actor.chars().any(char::is_control)
    {
        return Err(Rejection::invalid(
            "actor",
            format!("actor must be 1-{MAX_ACTOR_LEN} characters without control characters"),
        ));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::api::framework::builtin_frameworks;
    use crate::store::format::{decode_snapshot, encode_snapshot};

    fn template() -> Template {
        builtin_frameworks()[0].template().unwrap()
    }

    fn change(json: &str) -> ChangeSet {
        serde_json::from_str(json).unwrap()
    }

    fn example1() -> ChangeSet {
        change(
            r#"{"activate":["CG4","CG5","CR3"],
                "preferences":{"caregiver":{"r":"+","not_r":"-"},"care_recipient":{"r":"-","not_r":"+"}}}"#,
        )
    }

    /// `change` resolved against `s` and carried out.
    fn apply(s: &Session, c: &ChangeSet) -> Result<Session, Rejection> {
        resolve(s, c).map(|r| r.next)
    }

    #[test]
    fn example_1_then_t3_with_t1_following() {
        let t = template();
        let s = apply(&Session::new(&t), &example1()).unwrap();
        let d = s.evaluate().decision;
        assert_eq!(d.selected.as_deref(), Some("r"));
        assert!((d.strengths["r"] - 0.6).abs() < 1e-12);
        let s2 = apply(&s, &change(r#"{"activate":["T3"]}"#)).unwrap();
        let e = s2.evaluate();
        assert_eq!(e.decision.selected.as_deref(), Some("not_r"));
        // σ(r) = 0.5 − 0.5·0.01/1.01 (E(r) = −0.1 once T1 = 0.6 attacks r).
        assert!((e.decision.strengths["r"] - (0.5 - 0.5 * 0.01 / 1.01)).abs() < 1e-12);
        let meta = SessionMeta {
            id: "s".into(),
            framework: "frailty-repeat".into(),
            framework_revision: 1,
            version: 2,
            created_at: "t".into(),
            created_ms: 0,
            updated_at: "t".into(),
            updated_ms: 0,
        };
        let decision = domain::SessionDecision {
            decision_id: "d".into(),
            decision: e.decision,
        };
        let v = SessionView::new(&meta, &s2, &decision);
        assert_eq!(v.active, ["T1", "T3", "CG4", "CG5", "CR3"]);
        assert_eq!(v.explicit, ["T3", "CG4", "CG5", "CR3"]);
        assert_eq!(v.base_scores.len(), t.framework.qbaf().len());
        // The original is untouched.
        assert!(!s.state().explicit[s.framework().qbaf().index_of("T3").unwrap()]);
    }

    #[test]
    fn the_resolved_change_replays_to_the_same_session() {
        let t = template();
        let c = change(
            r#"{"activate":["CG1","CR2","X1"],"base_scores":{"CG1":0.9,"CR2":0.7,"X1":0.2},
                "preferences":{"caregiver":{"r":"-"}},
                "add_arguments":[{"id":"X1","owner":"caregiver"}],
                "add_relations":[{"type":"attack","from":"X1","to":"CR2"}],
                "semantics":"df_quad","tie_policy":"first","actor":"robot-1"}"#,
        );
        let start = Session::new(&t);
        let resolved = resolve(&start, &c).unwrap();
        assert_eq!(resolved.actor.as_deref(), Some("robot-1"));
        // Preference rows are completed over every option: what they became.
        let rows = resolved.change.preferences.as_ref().unwrap();
        assert_eq!(rows["caregiver"].len(), 2);
        assert_eq!(rows["caregiver"]["not_r"], crate::mup::Sign::Zero);
        // Replaying the recorded change needs no request validation and gives the same state.
        let replayed = start.apply(&resolved.change).unwrap();
        assert_eq!(replayed.state(), resolved.next.state());
        assert_eq!(ChangeSet::from_change(&resolved.change, None).actor, None);
    }

    #[test]
    fn snapshot_round_trips_through_the_stored_format() {
        let t = template();
        let c = change(
            r#"{"activate":["CG1","CR2","X1"],"base_scores":{"CG1":0.9,"CR2":0.7,"X1":0.2},
                "preferences":{"caregiver":{"r":"-","not_r":"+"}},
                "add_arguments":[{"id":"X1","owner":"caregiver"}],
                "add_relations":[{"type":"attack","from":"X1","to":"CR2"}],
                "semantics":"df_quad","tie_policy":"first"}"#,
        );
        let s = apply(&Session::new(&t), &c).unwrap();
        let snap = s.snapshot();
        let back =
            Session::restore(&t, &decode_snapshot("s", &encode_snapshot(&snap)).unwrap()).unwrap();
        assert_eq!(back.state(), s.state());
        assert_eq!(back.snapshot(), snap);
        assert_eq!(back.evaluate().decision, s.evaluate().decision);
        assert_eq!(
            snap.preferences["care_recipient"]["r"],
            crate::mup::Sign::Zero
        );
    }

    #[test]
    fn invalid_change_sets_name_the_field() {
        let t = template();
        let s = apply(&Session::new(&t), &example1()).unwrap();
        let bad = |json: &str| apply(&s, &change(json)).unwrap_err();
        let p = bad(r#"{"activate":["CG4","nope","zip"]}"#);
        assert_eq!(
            (crate::api::Problem::from(&p).status, p.field.as_deref()),
            (422, Some("activate[1]"))
        );
        assert_eq!(p.arguments, Some(vec!["nope".into(), "zip".into()]));
        let p = bad(r#"{"deactivate":["r"]}"#);
        assert_eq!(
            (p.field.as_deref(), p.argument.as_deref()),
            (Some("deactivate[0]"), Some("r"))
        );
        let p = bad(r#"{"base_scores":{"CG1":1.5}}"#);
        assert_eq!(p.field.as_deref(), Some("base_scores.CG1"));
        let p = bad(r#"{"base_scores":{"ghost":0.5}}"#);
        assert_eq!(p.field.as_deref(), Some("base_scores.ghost"));
        let p = bad(r#"{"preferences":{"caregiver":{"T1":"+"}}}"#);
        assert_eq!(p.field.as_deref(), Some("preferences.caregiver.T1"));
        let p = bad(r#"{"preferences":{"stranger":{"r":"+"}}}"#);
        assert_eq!(p.field.as_deref(), Some("preferences.stranger"));
        let p = bad(r#"{"add_arguments":[{"id":"X"}]}"#);
        assert_eq!(
            (p.field.as_deref(), p.argument.as_deref()),
            (Some("add_relations"), Some("X"))
        );
        let p = bad(r#"{"add_relations":[{"type":"attack","from":"r","to":"T1"}]}"#);
        assert_eq!(p.argument.as_deref(), Some("r"));
        let p = bad(r#"{"tie_policy":"prefer:maybe"}"#);
        assert_eq!(p.field.as_deref(), Some("tie_policy"));
        let p = bad(r#"{"activate":["T2"],"deactivate":["T2"]}"#);
        assert_eq!(p.field.as_deref(), Some("activate[0]"));
        let p = bad(r#"{"actor":""}"#);
        assert_eq!(p.field.as_deref(), Some("actor"));
        // Options are always active: naming one in `activate` is refused like in `deactivate`.
        let p = bad(r#"{"activate":["CG1","not_r"]}"#);
        assert_eq!(
            (p.field.as_deref(), p.argument.as_deref()),
            (Some("activate[1]"), Some("not_r"))
        );
        // An owner must be a framework user, "task" or "option".
        let p = bad(r#"{"add_arguments":[{"id":"X","owner":"nurse"}]}"#);
        assert_eq!(p.field.as_deref(), Some("add_arguments[0].owner"));
    }

    #[test]
    fn a_supported_derived_argument_cannot_be_deactivated_alone() {
        let t = template();
        let s = apply(&Session::new(&t), &change(r#"{"activate":["T3","CG4"]}"#)).unwrap();
        let p = apply(&s, &change(r#"{"deactivate":["T1"]}"#)).unwrap_err();
        assert_eq!(
            (
                crate::api::Problem::from(&p).status,
                p.field.as_deref(),
                p.argument.as_deref()
            ),
            (422, Some("deactivate[0]"), Some("T1"))
        );
        assert!(p.detail.contains("T3"), "{}", p.detail);
        // Deactivating the supporter in the same change set is fine, and T1 follows it out.
        let s = apply(&s, &change(r#"{"deactivate":["T1","T3"]}"#)).unwrap();
        let t1 = s.framework().qbaf().index_of("T1").unwrap();
        assert!(!s.evaluate().active[t1]);
    }

    #[test]
    fn preferences_replace_only_named_users() {
        let t = template();
        let s = apply(&Session::new(&t), &example1()).unwrap();
        let s = apply(
            &s,
            &change(r#"{"preferences":{"caregiver":{"not_r":"+"}}}"#),
        )
        .unwrap();
        let p = s.preferences();
        assert_eq!(p["caregiver"]["r"], crate::mup::Sign::Zero);
        assert_eq!(p["caregiver"]["not_r"], crate::mup::Sign::Plus);
        assert_eq!(p["care_recipient"]["r"], crate::mup::Sign::Minus);
    }
}
