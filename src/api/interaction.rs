//! Interactions at the edge: the wire shapes of creating and changing an interaction (one robot
//! deciding several features at once, each a session of its own framework) and their
//! resolution against the features' sessions. A shared observation is one fact: an argument id
//! that several features' frameworks have is changed in every one of them, and a change that
//! would leave its activation or base score different between them is refused.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

use crate::app::Resolved;
use crate::app::session::{Change, Session, Template};
use crate::app::sessions::ResolvedInteraction;
use crate::app::sessions::membership::one_fact;
use crate::mup::TiePolicy;
use crate::qbaf::SemanticsKind;

use super::dto::{Preferences, present};
use super::session::{ChangeSet, resolve, resolve_labels, resolve_patch, validate_actor};
use super::unknowns::{check_prior_count, needs_unknown, not_an_argument};
use crate::app::rejection::{RejectKind, Rejection};

/// Most features of one interaction.
pub const MAX_FEATURES: usize = 16;
pub use crate::app::sessions::membership::LINK_LABELS;

/// One feature of `POST /v1/interactions`: its framework and the users' preferences over its
/// options.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
#[serde(deny_unknown_fields)]
pub struct FeatureSpec {
    /// Framework (template) id.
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
    /// Overrides the framework's semantics for this feature.
    #[serde(
        default,
        skip_serializing_if = "Option::is_none",
        deserialize_with = "present"
    )]
    #[schema(nullable = false)]
    pub semantics: Option<SemanticsKind>,
    /// Overrides the framework's tie policy for this feature.
    #[serde(
        default,
        skip_serializing_if = "Option::is_none",
        deserialize_with = "present"
    )]
    #[schema(nullable = false)]
    pub tie_policy: Option<TiePolicy>,
}

/// Body of `POST /v1/interactions` (and of `mupqbaf evaluate` for a stateless answer).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
#[serde(deny_unknown_fields)]
#[schema(example = json!({"features": {
    "repeat": {"framework": "frailty-repeat", "preferences": {"caregiver": {"r": "+", "not_r": "-"}, "care_recipient": {"r": "-", "not_r": "+"}}},
    "speed": {"framework": "robot-speed", "preferences": {"caregiver": {"fast": "+"}, "care_recipient": {"very_slow": "+"}}}},
    "active": ["CG4", "CG5", "CR3", "CGS1", "CRS2"], "labels": {"room": "3B"}, "actor": "robot-1"}))]
pub struct CreateInteraction {
    /// Feature name (1-63 characters of `a-z 0-9 _ -`) → its framework and preferences; 1-16
    /// features.
    pub features: BTreeMap<String, FeatureSpec>,
    /// Arguments to activate, in every feature whose framework has them (each id must be known
    /// to at least one feature).
    #[serde(
        default,
        skip_serializing_if = "Option::is_none",
        deserialize_with = "present"
    )]
    #[schema(nullable = false)]
    pub active: Option<Vec<String>>,
    /// Base scores τ overriding the templates', by argument id, in every feature that has it.
    #[serde(
        default,
        skip_serializing_if = "Option::is_none",
        deserialize_with = "present"
    )]
    #[schema(nullable = false)]
    pub base_scores: Option<BTreeMap<String, f64>>,
    /// The interaction's labels (the sessions' label rules; at most 14, since every session
    /// also carries `interaction` and `feature`, which are reserved).
    #[serde(
        default,
        skip_serializing_if = "Option::is_none",
        deserialize_with = "present"
    )]
    #[schema(nullable = false)]
    pub labels: Option<BTreeMap<String, String>>,
    /// Who created the interaction (recorded in every creation event).
    #[serde(
        default,
        skip_serializing_if = "Option::is_none",
        deserialize_with = "present"
    )]
    #[schema(nullable = false)]
    pub actor: Option<String>,
}

/// Body of `PATCH /v1/interactions/{id}`: one change set of observations and scores, applied
/// atomically to every feature whose framework has the named arguments.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
#[serde(deny_unknown_fields)]
#[schema(example = json!({"activate": ["T3"], "actor": "robot-1"}))]
pub struct InteractionChange {
    /// Arguments to activate.
    #[serde(
        default,
        skip_serializing_if = "Option::is_none",
        deserialize_with = "present"
    )]
    #[schema(nullable = false)]
    pub activate: Option<Vec<String>>,
    /// Arguments to deactivate.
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
    /// The unknown observations from now on (issue 25), as in a session's change set: each
    /// feature's unknowns become the ones its framework has (`[]` clears them all).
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
    /// Who made the change, recorded in the interaction's event and every session's.
    #[serde(
        default,
        skip_serializing_if = "Option::is_none",
        deserialize_with = "present"
    )]
    #[schema(nullable = false)]
    pub actor: Option<String>,
}

impl InteractionChange {
    /// A recorded shared change as the change set it amounts to.
    pub fn from_change(c: &Change, actor: Option<String>) -> Self {
        Self {
            activate: c.activate.clone(),
            deactivate: c.deactivate.clone(),
            base_scores: c.base_scores.clone(),
            unknown: c.unknown.clone(),
            p_active: c.p_active.clone(),
            actor,
        }
    }

    fn as_change(&self) -> Change {
        Change {
            activate: self.activate.clone(),
            deactivate: self.deactivate.clone(),
            base_scores: self.base_scores.clone(),
            unknown: self.unknown.clone(),
            p_active: self.p_active.clone(),
            ..Change::default()
        }
    }
}

/// The part of a shared change one feature's framework knows, as that feature's change set, and
/// where each of its ids stands in the shared change (to name the shared change's field).
struct Part {
    set: ChangeSet,
    activate: Vec<usize>,
    deactivate: Vec<usize>,
    unknown: Vec<usize>,
}

/// Splits `change` over the features' sessions: each id goes to every feature whose framework
/// has it; an id no feature has is a 422 naming its field.
fn split(
    sessions: &BTreeMap<String, &Session>,
    change: &InteractionChange,
) -> Result<BTreeMap<String, Part>, Rejection> {
    let knows = |s: &Session, id: &str| s.framework().qbaf().index_of(id).is_some();
    let unknown = |field: String, id: &str| {
        Rejection::new(
            RejectKind::UnknownArgument,
            format!("{field} names {id:?}, which no feature of this interaction has"),
        )
        .with_field(field)
        .with_argument(id)
    };
    for (name, list) in [
        ("activate", &change.activate),
        ("deactivate", &change.deactivate),
    ] {
        for (i, id) in list.iter().flatten().enumerate() {
            if !sessions.values().any(|s| knows(s, id)) {
                return Err(unknown(format!("{name}[{i}]"), id));
            }
        }
    }
    for id in change.base_scores.iter().flat_map(BTreeMap::keys) {
        if !sessions.values().any(|s| knows(s, id)) {
            return Err(unknown(format!("base_scores.{id}"), id));
        }
    }
    // Unknowns are read as everywhere else: an id no feature has is not an argument.
    for (i, id) in change.unknown.iter().flatten().enumerate() {
        if !sessions.values().any(|s| knows(s, id)) {
            return Err(not_an_argument(i, id));
        }
    }
    let mut parts = BTreeMap::new();
    for (feature, session) in sessions {
        let pick = |list: &Option<Vec<String>>| -> (Vec<String>, Vec<usize>) {
            list.iter()
                .flatten()
                .enumerate()
                .filter(|(_, id)| knows(session, id))
                .map(|(i, id)| (id.clone(), i))
                .unzip()
        };
        let (activate, activate_at) = pick(&change.activate);
        let (deactivate, deactivate_at) = pick(&change.deactivate);
        let base_scores: BTreeMap<String, f64> = change
            .base_scores
            .iter()
            .flatten()
            .filter(|(id, _)| knows(session, id))
            .map(|(id, &v)| (id.clone(), v))
            .collect();
        let (unknown, unknown_at) = pick(&change.unknown);
        let p_active: Option<Vec<f64>> = change.p_active.as_ref().map(|p| {
            unknown_at
                .iter()
                .filter_map(|&i| p.get(i).copied())
                .collect()
        });
        // A feature whose unknowns stay as they are is not changed by them.
        let same = session.unknown().ids == unknown && session.unknown().p_active == p_active;
        let unknown = (change.unknown.is_some() && !same).then_some(unknown);
        if activate.is_empty()
            && deactivate.is_empty()
            && base_scores.is_empty()
            && unknown.is_none()
        {
            continue;
        }
        let set = ChangeSet {
            activate: (!activate.is_empty()).then_some(activate),
            deactivate: (!deactivate.is_empty()).then_some(deactivate),
            base_scores: (!base_scores.is_empty()).then_some(base_scores),
            p_active: p_active.filter(|_| unknown.is_some()),
            unknown,
            actor: change.actor.clone(),
            ..ChangeSet::default()
        };
        let part = Part {
            set,
            activate: activate_at,
            deactivate: deactivate_at,
            unknown: unknown_at,
        };
        parts.insert(feature.clone(), part);
    }
    Ok(parts)
}

/// A feature's problem as the shared change's: its `activate[j]` is the shared change's
/// `activate[i]`, and the detail says which feature refused it.
fn in_feature(mut p: Rejection, feature: &str, part: &Part) -> Rejection {
    if let Some(field) = p.field.clone() {
        for (name, at) in [
            ("activate", &part.activate),
            ("deactivate", &part.deactivate),
            ("unknown", &part.unknown),
            ("p_active", &part.unknown),
        ] {
            let index = field
                .strip_prefix(name)
                .and_then(|r| r.strip_prefix('['))
                .and_then(|r| r.strip_suffix(']'))
                .and_then(|j| j.parse::<usize>().ok());
            if let Some(&i) = index.and_then(|j| at.get(j)) {
                p.field = Some(format!("{name}[{i}]"));
            }
        }
    }
    p.detail = format!("feature {feature}: {}", p.detail);
    p
}

/// Resolves a `PATCH /v1/interactions/{id}` body against the features' current sessions.
pub fn resolve_interaction_change(
    sessions: &BTreeMap<String, &Session>,
    change: &InteractionChange,
) -> Result<ResolvedInteraction, Rejection> {
    if let Some(actor) = &change.actor {
        validate_actor(actor)?;
    }
    let empty = change.activate.as_ref().is_none_or(Vec::is_empty)
        && change.deactivate.as_ref().is_none_or(Vec::is_empty)
        && change.base_scores.as_ref().is_none_or(BTreeMap::is_empty)
        && change.unknown.is_none()
        && change.p_active.is_none();
    let nothing = || {
        Rejection::new(
            RejectKind::EmptyChange,
            "the change set changes nothing: give at least one of activate, deactivate, \
             base_scores or unknown (that changes the unknowns)",
        )
    };
    if empty {
        return Err(nothing());
    }
    match &change.unknown {
        Some(u) => check_prior_count(u, change.p_active.as_deref())?,
        None if change.p_active.is_some() => return Err(needs_unknown("p_active")),
        None => {}
    }
    let parts = split(sessions, change)?;
    if parts.is_empty() {
        return Err(nothing());
    }
    let mut features = BTreeMap::new();
    for (feature, part) in &parts {
        let resolved = resolve_patch(sessions[feature], &part.set)
            .map_err(|p| in_feature(p, feature, part))?;
        features.insert(feature.clone(), resolved);
    }
    let mut after = sessions.clone();
    for (feature, r) in &features {
        after.insert(feature.clone(), &r.next);
    }
    // The field the change used that moves facts: its activations, else its deactivations, else
    // its base scores.
    let field = if change.activate.as_ref().is_some_and(|l| !l.is_empty()) {
        "activate"
    } else if change.deactivate.as_ref().is_some_and(|l| !l.is_empty()) {
        "deactivate"
    } else if change.base_scores.is_none() {
        "unknown"
    } else {
        "base_scores"
    };
    one_fact(sessions, &after, field)?;
    Ok(ResolvedInteraction {
        change: change.as_change(),
        actor: change.actor.clone(),
        on_behalf_of: None,
        features,
    })
}

/// A feature name: 1-63 characters of `a-z 0-9 _ -`.
fn check_feature_name(name: &str) -> Result<(), Rejection> {
    let ok = (1..=63).contains(&name.len())
        && name
            .bytes()
            .all(|b| b.is_ascii_lowercase() || b.is_ascii_digit() || b == b'_' || b == b'-');
    if ok {
        Ok(())
    } else {
        Err(Rejection::invalid(
            format!("features.{name}"),
            format!("feature names are 1-63 characters of a-z, 0-9, _ and -, not {name:?}"),
        ))
    }
}

/// A validated `POST /v1/interactions`: each feature's resolved initial state (its session's
/// creation, labelled with the interaction's labels and the link labels) and the shared change.
pub struct NewInteraction {
    pub features: Vec<(String, Resolved)>,
    pub labels: crate::app::session::Labels,
    pub creation: ResolvedInteraction,
}

impl CreateInteraction {
    /// Resolves the body against the features' `templates` (by feature name, as the body
    /// names them) for the interaction `id`; errors name this body's fields.
    pub fn resolve(
        &self,
        id: &str,
        templates: &BTreeMap<String, std::sync::Arc<Template>>,
    ) -> Result<NewInteraction, Rejection> {
        if let Some(actor) = &self.actor {
            validate_actor(actor)?;
        }
        if self.features.is_empty() || self.features.len() > MAX_FEATURES {
            return Err(Rejection::invalid(
                "features",
                format!("an interaction has 1-{MAX_FEATURES} features"),
            ));
        }
        let labels = self.labels.clone().unwrap_or_default();
        for key in LINK_LABELS {
            if labels.contains_key(key) {
                return Err(Rejection::invalid(
                    format!("labels.{key}"),
                    format!("the label {key:?} is set by the interaction on its sessions"),
                ));
            }
        }
        let change: BTreeMap<String, Option<String>> = labels
            .iter()
            .map(|(k, v)| (k.clone(), Some(v.clone())))
            .collect();
        let max = super::session::MAX_LABELS - LINK_LABELS.len();
        if labels.len() > max {
            return Err(Rejection::invalid(
                "labels",
                format!("an interaction carries at most {max} labels"),
            ));
        }
        resolve_labels(&BTreeMap::new(), &change)?;
        let initial: BTreeMap<String, Session> = templates
            .iter()
            .map(|(f, t)| (f.clone(), Session::new(t)))
            .collect();
        let shared = InteractionChange {
            activate: self.active.clone(),
            base_scores: self.base_scores.clone(),
            actor: self.actor.clone(),
            ..InteractionChange::default()
        };
        let sessions: BTreeMap<String, &Session> =
            initial.iter().map(|(f, s)| (f.clone(), s)).collect();
        let mut parts = split(&sessions, &shared).map_err(|mut p| {
            if let Some(rest) = p.field.as_deref().and_then(|f| f.strip_prefix("activate")) {
                p.field = Some(format!("active{rest}"));
            }
            p
        })?;
        let mut features = Vec::with_capacity(self.features.len());
        for (name, spec) in &self.features {
            check_feature_name(name)?;
            let mut set = parts.remove(name).map(|p| p.set).unwrap_or_default();
            let mut session_labels = change.clone();
            session_labels.insert("interaction".into(), Some(id.to_string()));
            session_labels.insert("feature".into(), Some(name.clone()));
            set.labels = Some(session_labels);
            set.preferences = spec.preferences.clone();
            set.semantics = spec.semantics;
            set.tie_policy = spec.tie_policy.clone();
            set.actor = self.actor.clone();
            let resolved = resolve(&initial[name], &set).map_err(|mut p| {
                let field = match p.field.as_deref() {
                    Some(f @ ("preferences" | "semantics" | "tie_policy")) => {
                        format!("features.{name}.{f}")
                    }
                    Some(f) if f.starts_with("preferences") => format!("features.{name}.{f}"),
                    Some(f) if f.starts_with("activate") => f.replacen("activate", "active", 1),
                    Some(f) => f.to_string(),
                    None => format!("features.{name}"),
                };
                p.field = Some(field);
                p.detail = format!("feature {name}: {}", p.detail);
                p
            })?;
            features.push((name.clone(), resolved));
        }
        let after: BTreeMap<String, &Session> =
            features.iter().map(|(f, r)| (f.clone(), &r.next)).collect();
        // Every shared fact must agree from the start (the "before" has none touched).
        one_fact(&BTreeMap::new(), &after, "active")?;
        Ok(NewInteraction {
            features,
            labels,
            creation: ResolvedInteraction {
                change: shared.as_change(),
                actor: self.actor.clone(),
                on_behalf_of: None,
                features: BTreeMap::new(),
            },
        })
    }
}

/// One feature of a stateless interaction answer (`mupqbaf evaluate` with an interaction body).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct FeatureAnswer {
    pub framework: String,
    pub decision: super::wire::Decision,
    /// σ of every active argument, options included.
    pub strengths: BTreeMap<String, f64>,
    /// The decision in a sentence for people.
    pub summary: String,
}

/// A stateless interaction answer: every feature's decision (the robot's action parameters)
/// and each feature's numbers, as `GET /v1/interactions/{id}` would give right after creation.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct InteractionAnswer {
    pub decisions: BTreeMap<String, Option<String>>,
    pub features: BTreeMap<String, FeatureAnswer>,
}

/// Decides a `POST /v1/interactions` body without storing anything, over the built-in
/// frameworks (the only ones a process without a database has).
pub fn evaluate_interaction(req: &CreateInteraction) -> Result<InteractionAnswer, Rejection> {
    let builtins = super::framework::builtin_frameworks();
    let mut templates = BTreeMap::new();
    for (feature, spec) in &req.features {
        let found = builtins.iter().find(|b| b.id == spec.framework);
        let template = found.map(|b| b.template()).transpose()?.ok_or_else(|| {
            let ids: Vec<&str> = builtins.iter().map(|b| b.id.as_str()).collect();
            Rejection::invalid(
                format!("features.{feature}.framework"),
                format!(
                    "no built-in framework with id {:?} (a stateless answer knows {})",
                    spec.framework,
                    ids.join(", ")
                ),
            )
        })?;
        templates.insert(feature.clone(), std::sync::Arc::new(template));
    }
    let new = req.resolve("stateless", &templates)?;
    let mut decisions = BTreeMap::new();
    let mut features = BTreeMap::new();
    for (feature, resolved) in &new.features {
        let session = &resolved.next;
        let evaluation = session.evaluate();
        let f = session.framework();
        let explanation = crate::explain::explain_decision(
            f,
            session.state(),
            &evaluation,
            f.options(),
            &crate::explain::ExplainOptions::default(),
        );
        decisions.insert(feature.clone(), evaluation.decision.selected.clone());
        let answer = FeatureAnswer {
            framework: templates[feature].id().to_string(),
            decision: (&evaluation.decision).into(),
            strengths: session.active_strengths(&evaluation),
            summary: explanation.summary.clone(),
        };
        features.insert(feature.clone(), answer);
    }
    Ok(InteractionAnswer {
        decisions,
        features,
    })
}

#[cfg(test)]
mod tests {
    use std::sync::Arc;

    use super::*;
    use crate::app::sessions::Membership;

    fn paper_and_speed() -> CreateInteraction {
        serde_json::from_value(serde_json::json!({
            "features": {
                "repeat": {"framework": "frailty-repeat", "preferences": {
                    "caregiver": {"r": "+", "not_r": "-"},
                    "care_recipient": {"r": "-", "not_r": "+"}}},
                "speed": {"framework": "robot-speed", "preferences": {
                    "caregiver": {"fast": "+", "very_slow": "-"},
                    "care_recipient": {"fast": "-", "very_slow": "+"}}}
            },
            "active": ["CG4", "CG5", "CR3", "CGS1", "CGS2", "CRS2", "T3"]
        }))
        .unwrap()
    }

    #[test]
    fn one_observation_decides_both_features_statelessly() {
        let answer = evaluate_interaction(&paper_and_speed()).unwrap();
        // Example 1 with T3 (T1 follows): σ(not_r) = 51/101 > σ(r) = 50/101.
        assert_eq!(answer.decisions["repeat"].as_deref(), Some("not_r"));
        assert_eq!(answer.decisions["speed"].as_deref(), Some("very_slow"));
        let r = answer.features["repeat"].strengths["r"];
        // Closed form of the paper's table; 1e-12 absorbs the float noise of one division.
        assert!((r - 50.0 / 101.0).abs() < 1e-12, "{r}");
        assert_eq!(answer.features["speed"].strengths["T1"], 0.6);
    }

    /// The features' initial sessions, by feature name.
    fn sessions() -> BTreeMap<String, Session> {
        let builtins = crate::api::framework::builtin_frameworks();
        [("repeat", 0), ("speed", 1)]
            .into_iter()
            .map(|(f, i)| {
                (
                    f.to_string(),
                    Session::new(&builtins[i].template().unwrap()),
                )
            })
            .collect()
    }

    fn change(json: serde_json::Value) -> InteractionChange {
        serde_json::from_value(json).unwrap()
    }

    #[test]
    fn a_feature_refusal_names_the_shared_change_field() {
        let owned = sessions();
        let by_name: BTreeMap<String, &Session> =
            owned.iter().map(|(f, s)| (f.clone(), s)).collect();
        // Only the speed feature has `fast` (its first id there, the second here).
        let c = change(serde_json::json!({"activate": ["CG4", "fast"]}));
        let p = resolve_interaction_change(&by_name, &c).err().unwrap();
        assert_eq!(p.field.as_deref(), Some("activate[1]"));
        assert!(p.detail.starts_with("feature speed:"), "{}", p.detail);
        // Each feature gets the ids its framework has; T3 goes to both.
        let c = change(serde_json::json!({"activate": ["CG4", "T3", "CGS1"]}));
        let r = resolve_interaction_change(&by_name, &c).unwrap();
        assert_eq!(
            r.features["repeat"].change.activate,
            Some(vec!["CG4".to_string(), "T3".to_string()])
        );
        assert_eq!(
            r.features["speed"].change.activate,
            Some(vec!["T3".to_string(), "CGS1".to_string()])
        );
        assert_eq!(r.change.activate.as_ref().map(Vec::len), Some(3));
    }

    #[test]
    fn an_argument_no_feature_has_is_named() {
        let mut req = paper_and_speed();
        req.active = Some(vec!["T3".into(), "Z1".into()]);
        let p = evaluate_interaction(&req).unwrap_err();
        assert_eq!(p.field.as_deref(), Some("active[1]"));
        let mut req = paper_and_speed();
        req.features.get_mut("speed").unwrap().framework = "nope".into();
        let p = evaluate_interaction(&req).unwrap_err();
        assert_eq!(p.field.as_deref(), Some("features.speed.framework"));
    }

    #[test]
    fn a_direct_change_may_not_move_a_shared_observation() {
        let owned = sessions();
        let siblings = BTreeMap::from([("speed".to_string(), Arc::new(owned["speed"].clone()))]);
        let m = Membership::of("ix-1", "repeat", siblings);
        let repeat = &owned["repeat"];
        let set = |json: serde_json::Value| -> ChangeSet { serde_json::from_value(json).unwrap() };
        for (json, field) in [
            (
                serde_json::json!({"activate": ["CG4", "T3"]}),
                "activate[1]",
            ),
            (serde_json::json!({"deactivate": ["T1"]}), "deactivate[0]"),
            (
                serde_json::json!({"base_scores": {"T1": 0.9}}),
                "base_scores.T1",
            ),
            (
                serde_json::json!({"add_arguments": [{"id": "CGS1", "owner": "caregiver"}]}),
                "add_arguments[0].id",
            ),
            (
                serde_json::json!({"add_relations": [{"type": "support", "from": "T6", "to": "T1"}]}),
                "add_relations[0].to",
            ),
        ] {
            let p = m.check_direct(repeat, &set(json)).unwrap_err();
            assert_eq!(
                (crate::api::Problem::from(&p).status, p.field.as_deref()),
                (409, Some(field))
            );
            assert!(
                p.detail.contains("PATCH /v1/interactions/ix-1"),
                "{}",
                p.detail
            );
        }
        let p = m
            .check_direct(
                repeat,
                &set(serde_json::json!({"labels": {"feature": null}})),
            )
            .unwrap_err();
        assert_eq!(
            (crate::api::Problem::from(&p).status, p.field.as_deref()),
            (409, Some("labels.feature"))
        );
        // The feature's own arguments, its users' preferences and other labels change directly;
        // an id neither has is left to the change's own validation.
        for json in [
            serde_json::json!({"activate": ["CG4"], "labels": {"room": "3B"}}),
            serde_json::json!({"preferences": {"caregiver": {"r": "-", "not_r": "+"}}}),
            serde_json::json!({"activate": ["fast"]}),
        ] {
            assert_eq!(m.check_direct(repeat, &set(json)), Ok(()));
        }
        // An added supporter of T1 (X1), activated, makes T1 active here alone: the relation into
        // T1 is refused by name, and the resulting state would be refused too (the check that
        // also guards a feature-only supporter a framework itself declares).
        let c = set(serde_json::json!({
            "add_arguments": [{"id": "X1", "owner": "task"}],
            "add_relations": [{"type": "support", "from": "X1", "to": "T1"}],
            "activate": ["X1"]}));
        let p = m.check_direct(repeat, &c).unwrap_err();
        assert_eq!(p.field.as_deref(), Some("add_relations[0].to"));
        let next = crate::api::session::resolve_patch(repeat, &c).unwrap().next;
        let p = m.check_facts(repeat, "add_relations", &next).unwrap_err();
        assert_eq!(p.field.as_deref(), Some("add_relations"));
        assert_eq!(
            (crate::api::Problem::from(&p).status, p.argument.as_deref()),
            (409, Some("T1"))
        );
        assert!(
            p.detail.contains("PATCH /v1/interactions/ix-1"),
            "{}",
            p.detail
        );
        // A change of preferences leaves every fact as it was.
        let c = set(serde_json::json!({"preferences": {"caregiver": {"r": "-", "not_r": "+"}}}));
        let next = crate::api::session::resolve_patch(repeat, &c).unwrap().next;
        assert_eq!(m.check_facts(repeat, "add_relations", &next), Ok(()));
    }
}
