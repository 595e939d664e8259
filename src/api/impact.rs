//! Impact before publishing (`POST /v1/frameworks/{id}/impact`, `mupqbaf impact`): the request
//! (two revisions, or a candidate body against the latest) and the report's shapes, converted
//! once from [`crate::app::impact`].

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};

use super::change::ChangeExplanationView;
use super::framework::FrameworkSpec;
use super::problem::Problem;
use super::wire::Decision;
use crate::app::Rejection;
use crate::app::impact::{
    CarriedImpact, PatternChange, PatternImpact, PatternOutcome, SessionImpact, Transition,
};
use crate::app::session::Template;

/// Body of `POST /v1/frameworks/{id}/impact`: `from` and `to` (two revisions of the framework),
/// or `candidate` (a framework body as `POST /v1/frameworks` takes, against the latest revision).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
#[serde(deny_unknown_fields)]
// The example runs on a fresh server (tests/examples.rs), where every framework has revision 1
// alone: `{"from": 1, "to": 2}` once a revision 2 is published.
#[schema(example = json!({"from": 1, "to": 1}))]
pub struct ImpactRequest {
    /// The revision the sessions run on.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(minimum = 1, nullable = false)]
    pub from: Option<u64>,
    /// The revision they would be carried to.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(minimum = 1, nullable = false)]
    pub to: Option<u64>,
    /// A framework not yet published, validated as `POST /v1/frameworks` validates it; its `id`
    /// is the path's.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(nullable = false)]
    pub candidate: Option<FrameworkSpec>,
    /// Whether to compare every pattern of the observations too (default true; only the first
    /// page carries them).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(nullable = false)]
    pub patterns: Option<bool>,
}

/// What an impact request compares.
#[derive(Clone, Debug)]
pub enum Compare {
    /// Two stored revisions.
    Revisions { from: u64, to: u64 },
    /// The latest revision against a candidate, validated.
    Candidate(Box<Template>),
}

impl ImpactRequest {
    /// Which comparison the body asks for, for framework `id`; 422 naming the field otherwise.
    /// The candidate is validated as a `POST /v1/frameworks` body, its errors named under
    /// `candidate.`.
    pub fn compare(&self, id: &str) -> Result<Compare, Rejection> {
        match (self.from, self.to, &self.candidate) {
            (Some(_), _, Some(_)) | (_, Some(_), Some(_)) => Err(Rejection::invalid(
                "candidate",
                "give either from and to (two revisions) or candidate (a framework body), not both",
            )),
            (None, None, Some(spec)) => {
                if spec.id != id {
                    return Err(Rejection::invalid(
                        "candidate.id",
                        format!(
                            "the candidate's id is {:?}, not the framework's {id:?}",
                            spec.id
                        ),
                    ));
                }
                let template = spec.template().map_err(|mut r| {
                    r.field = Some(match r.field.take() {
                        Some(f) => format!("candidate.{f}"),
                        None => "candidate".to_string(),
                    });
                    r
                })?;
                Ok(Compare::Candidate(Box::new(template)))
            }
            (Some(from), Some(to), None) => {
                for (field, n) in [("from", from), ("to", to)] {
                    if n == 0 {
                        return Err(Rejection::invalid(field, "revisions count from 1"));
                    }
                }
                Ok(Compare::Revisions { from, to })
            }
            (Some(_), None, None) => Err(Rejection::invalid(
                "to",
                "to is required with from: the revision the sessions would be carried to",
            )),
            (None, Some(_), None) => Err(Rejection::invalid(
                "from",
                "from is required with to: the revision the sessions run on",
            )),
            (None, None, None) => Err(Rejection::invalid(
                "from",
                "give from and to (two revisions) or candidate (a framework body)",
            )),
        }
    }

    pub fn patterns(&self) -> bool {
        self.patterns.unwrap_or(true)
    }
}

/// One stored session's impact.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
pub struct SessionImpactView {
    #[schema(format = Uuid)]
    pub id: String,
    /// The session's version the impact was computed on.
    pub version: i64,
    pub labels: BTreeMap<String, String>,
    /// The decision now, on the session's revision.
    pub before: Decision,
    /// The decision on the other revision; absent when the session cannot be carried.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(nullable = false)]
    pub after: Option<Decision>,
    /// Whether the selected option (or the tie) would change.
    pub decision_changed: bool,
    /// Arguments the session activated that the other revision no longer has: they would be
    /// deactivated.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub deactivated: Vec<String>,
    /// Unknown observations the other revision no longer has.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub unknown_dropped: Vec<String>,
    /// When the decision changes: why (the change explanation between the session on its
    /// revision and the same state on the other, in the conditional: it has not happened).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(nullable = false)]
    pub explanation: Option<Box<ChangeExplanationView>>,
    /// The explanation's sentence, repeated for lists.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(nullable = false)]
    pub sentence: Option<String>,
    /// Why the session cannot be carried (its `field` names the session's state), when it
    /// cannot: a migration would refuse it the same way.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(nullable = false)]
    pub problem: Option<Box<Problem>>,
}

impl From<SessionImpact<ChangeExplanationView>> for SessionImpactView {
    fn from(s: SessionImpact<ChangeExplanationView>) -> Self {
        let mut view = SessionImpactView {
            id: s.id,
            version: s.version,
            labels: s.labels,
            before: Decision::from(&s.before),
            after: None,
            decision_changed: false,
            deactivated: Vec::new(),
            unknown_dropped: Vec::new(),
            explanation: None,
            sentence: None,
            problem: None,
        };
        match s.carried {
            Ok(CarriedImpact {
                after,
                decision_changed,
                deactivated,
                unknown_dropped,
                explanation,
            }) => {
                view.after = Some(Decision::from(&after));
                view.decision_changed = decision_changed;
                view.deactivated = deactivated;
                view.unknown_dropped = unknown_dropped;
                view.sentence = explanation.as_ref().map(|e| e.sentence.clone());
                view.explanation = explanation.map(Box::new);
            }
            Err(r) => view.problem = Some(Box::new(Problem::from(&r))),
        }
        view
    }
}

/// A pattern's outcome: the option selected alone, or the tied options.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
pub struct PatternOutcomeView {
    /// The option chosen alone; null for a tie.
    #[schema(required = true)]
    pub selected: Option<String>,
    /// The tied options (empty when one is chosen).
    pub tied: Vec<String>,
}

impl From<&PatternOutcome> for PatternOutcomeView {
    fn from(o: &PatternOutcome) -> Self {
        match o {
            PatternOutcome::Selected(id) => PatternOutcomeView {
                selected: Some(id.clone()),
                tied: Vec::new(),
            },
            PatternOutcome::Tie(tied) => PatternOutcomeView {
                selected: None,
                tied: tied.clone(),
            },
        }
    }
}

/// Patterns going from one outcome to another.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
pub struct TransitionView {
    pub before: PatternOutcomeView,
    pub after: PatternOutcomeView,
    pub patterns: u64,
}

/// A pattern whose outcome changes: the observations active in it (every other inactive).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
pub struct PatternChangeView {
    pub active: Vec<String>,
    pub before: PatternOutcomeView,
    pub after: PatternOutcomeView,
}

/// The impact over every activation pattern of the observations, on each revision's initial
/// state (every user indifferent, the framework's base scores).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
pub struct PatternImpactView {
    /// The observations enumerated: arguments that are neither options nor `any_supporter` and
    /// have a path to an option in either revision.
    pub observations: Vec<String>,
    /// Such arguments without a path to an option: they change no outcome.
    pub ignored: Vec<String>,
    /// 2^observations.
    pub patterns: u64,
    /// Patterns whose outcome differs between the two.
    pub changed: u64,
    /// Every pair of outcomes with its pattern count, most patterns first.
    pub transitions: Vec<TransitionView>,
    /// The changing patterns with the fewest active observations, at most 10.
    pub smallest: Vec<PatternChangeView>,
}

impl From<&PatternImpact> for PatternImpactView {
    fn from(p: &PatternImpact) -> Self {
        let transition = |t: &Transition| TransitionView {
            before: (&t.before).into(),
            after: (&t.after).into(),
            patterns: t.patterns,
        };
        let change = |c: &PatternChange| PatternChangeView {
            active: c.active.clone(),
            before: (&c.before).into(),
            after: (&c.after).into(),
        };
        PatternImpactView {
            observations: p.observations.clone(),
            ignored: p.ignored.clone(),
            patterns: p.patterns,
            changed: p.changed,
            transitions: p.transitions.iter().map(transition).collect(),
            smallest: p.smallest.iter().map(change).collect(),
        }
    }
}

/// The impact report: a page of sessions and, on the first page, the patterns.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize, utoipa::ToSchema)]
pub struct ImpactView {
    pub framework: String,
    /// The revision the sessions run on.
    pub from: u64,
    /// The revision compared with; absent for a candidate.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(nullable = false)]
    pub to: Option<u64>,
    /// Whether `to` is a candidate body, not a stored revision.
    pub candidate: bool,
    /// The page's sessions, in the session list's order (newest first).
    pub sessions: Vec<SessionImpactView>,
    /// The ids of the page's sessions whose decision would change.
    pub changed: Vec<String>,
    /// The ids of the page's sessions that cannot be carried.
    pub not_carried: Vec<String>,
    /// The cursor of the next page (with the same body and filters), when there is one.
    #[schema(required = true)]
    pub next: Option<String>,
    /// Every pattern of the observations compared (first page only, unless `patterns` is false).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[schema(nullable = false)]
    pub patterns: Option<PatternImpactView>,
}

impl ImpactView {
    /// The report of `sessions` (and `patterns`) between `from` and `to` (`None`: a candidate).
    pub fn new(
        framework: &str,
        (from, to): (u64, Option<u64>),
        sessions: Vec<SessionImpact<ChangeExplanationView>>,
        patterns: Option<&PatternImpact>,
        next: Option<String>,
    ) -> Self {
        let sessions: Vec<SessionImpactView> = sessions.into_iter().map(Into::into).collect();
        let ids = |keep: fn(&SessionImpactView) -> bool| {
            sessions
                .iter()
                .filter(|s| keep(s))
                .map(|s| s.id.clone())
                .collect()
        };
        ImpactView {
            framework: framework.to_string(),
            from,
            to,
            candidate: to.is_none(),
            changed: ids(|s| s.decision_changed),
            not_carried: ids(|s| s.problem.is_some()),
            sessions,
            next,
            patterns: patterns.map(Into::into),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_request_names_what_is_missing_or_doubled() {
        let spec = crate::api::framework::builtin_frameworks().remove(0);
        let id = spec.id.clone();
        let cases: Vec<(ImpactRequest, Option<&str>)> = vec![
            (
                ImpactRequest {
                    from: Some(1),
                    to: Some(2),
                    ..ImpactRequest::default()
                },
                None,
            ),
            (
                ImpactRequest {
                    candidate: Some(spec.clone()),
                    ..ImpactRequest::default()
                },
                None,
            ),
            (
                ImpactRequest {
                    from: Some(1),
                    candidate: Some(spec.clone()),
                    ..ImpactRequest::default()
                },
                Some("candidate"),
            ),
            (
                ImpactRequest {
                    from: Some(1),
                    ..ImpactRequest::default()
                },
                Some("to"),
            ),
            (
                ImpactRequest {
                    to: Some(1),
                    ..ImpactRequest::default()
                },
                Some("from"),
            ),
            (ImpactRequest::default(), Some("from")),
            (
                ImpactRequest {
                    from: Some(0),
                    to: Some(1),
                    ..ImpactRequest::default()
                },
                Some("from"),
            ),
            (
                ImpactRequest {
                    candidate: Some(FrameworkSpec {
                        id: "other".into(),
                        ..spec.clone()
                    }),
                    ..ImpactRequest::default()
                },
                Some("candidate.id"),
            ),
            (
                ImpactRequest {
                    candidate: Some(FrameworkSpec {
                        options: Vec::new(),
                        ..spec.clone()
                    }),
                    ..ImpactRequest::default()
                },
                Some("candidate.options"),
            ),
        ];
        for (request, field) in cases {
            let got = request.compare(&id);
            assert_eq!(
                got.as_ref().err().and_then(|r| r.field.as_deref()),
                field,
                "{request:?}"
            );
        }
    }
}
