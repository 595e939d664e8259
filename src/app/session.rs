//! The domain of a session (API.md "Sessions"): a framework template, the live state of one
//! interaction, and the resolved changes that move it (paper Sec. 4.2.4, dynamic changes).
//!
//! Values here are already validated: the edge (`api::session`) resolves a request against the
//! current session into a [`Change`], and [`Session::apply`] carries it out without checking
//! request rules again. Restoring from storage goes through the same `apply`, never through
//! request validation.

use std::collections::BTreeMap;
use std::sync::Arc;

use crate::mup::activation;
use crate::mup::framework::ExtendError;
use crate::mup::{
    Activation, ArgumentInfo, Decision, Evaluation, MupFramework, Profile, Sign, State, TiePolicy,
};
use crate::qbaf::{ArgumentId, BaseScore, RelationKind, SemanticsKind};

/// user id → option id → sign.
pub type PreferenceRows = BTreeMap<String, BTreeMap<String, Sign>>;

/// A session's labels: key → value (what the session is about: a subject, a room, a robot).
pub type Labels = BTreeMap<String, String>;

/// A change of labels: key → the new value, or `None` to remove the label.
pub type LabelChange = BTreeMap<String, Option<String>>;

/// An argument as a template declares it or a change set adds it. `None` fields were not given
/// (kept so a framework reads back exactly as it was created).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ArgumentDef {
    pub id: String,
    /// τ; 0.5 when absent.
    pub base_score: Option<f64>,
    pub label: Option<String>,
    /// A user id, `task` or `option`.
    pub owner: Option<String>,
    pub description: Option<String>,
    pub activation: Option<Activation>,
}

impl ArgumentDef {
    /// The id, base score and metadata the framework is built from; `None` when the id or score is
    /// invalid (the edge reports those with their field before this is called).
    pub fn compile(&self) -> Option<(ArgumentId, BaseScore, ArgumentInfo)> {
        let id = ArgumentId::parse(&self.id).ok()?;
        let score = BaseScore::new(self.base_score.unwrap_or(0.5)).ok()?;
        Some((id, score, self.info()))
    }

    pub fn info(&self) -> ArgumentInfo {
        ArgumentInfo {
            label: self.label.clone(),
            owner: self.owner.clone(),
            activation: self.activation.unwrap_or_default(),
        }
    }
}

/// An attack or support between two arguments, by id.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct RelationDef {
    pub kind: RelationKind,
    pub from: String,
    pub to: String,
}

/// A declared user of a framework.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct UserDef {
    pub id: String,
    pub label: Option<String>,
}

/// A MUP-QBAF template as created: options, users, every argument that may occur, relations and
/// the defaults of its sessions.
#[derive(Clone, Debug, PartialEq)]
pub struct FrameworkDef {
    pub id: String,
    pub name: String,
    pub description: Option<String>,
    pub semantics: Option<SemanticsKind>,
    pub tie_policy: Option<TiePolicy>,
    pub options: Vec<ArgumentDef>,
    pub users: Vec<UserDef>,
    pub arguments: Vec<ArgumentDef>,
    pub relations: Vec<RelationDef>,
}

impl FrameworkDef {
    pub fn semantics(&self) -> SemanticsKind {
        self.semantics.unwrap_or_default()
    }

    pub fn tie_policy(&self) -> TiePolicy {
        self.tie_policy.clone().unwrap_or_default()
    }
}

/// One revision of a framework definition with its compiled framework. A revision never changes
/// once stored; a framework changes by new revisions.
#[derive(Clone, Debug)]
pub struct Template {
    pub def: FrameworkDef,
    pub framework: Arc<MupFramework>,
    /// The revision of `def.id` this is (1 until revised).
    pub revision: i64,
}

impl Template {
    pub fn id(&self) -> &str {
        &self.def.id
    }

    /// The same template as revision `revision`.
    pub fn at_revision(mut self, revision: i64) -> Self {
        self.revision = revision;
        self
    }
}

/// A resolved change set: every id exists, every score is in range, every preference row is
/// complete (all options of the framework), and adding the arguments and relations keeps the
/// structure rules. Absent fields were not part of the change set.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Change {
    pub add_arguments: Option<Vec<ArgumentDef>>,
    pub add_relations: Option<Vec<RelationDef>>,
    pub deactivate: Option<Vec<String>>,
    pub activate: Option<Vec<String>>,
    /// New τ by argument id.
    pub base_scores: Option<BTreeMap<String, f64>>,
    /// The new preference row of each named user.
    pub preferences: Option<PreferenceRows>,
    pub semantics: Option<SemanticsKind>,
    pub tie_policy: Option<TiePolicy>,
    /// Labels set (`Some`) or removed (`None`); only labels that actually change.
    pub labels: Option<LabelChange>,
    /// The session's unknown observations from now on (issue 25), replacing the earlier ones.
    /// Activating or deactivating an unknown observes it: it leaves the set without this field.
    pub unknown: Option<Vec<String>>,
    /// P(active) of each of `unknown`, in its order.
    pub p_active: Option<Vec<f64>>,
    /// The preference orders the change gave (user → order), recorded as given; the base scores
    /// they led to are in `base_scores`, so replaying the change needs neither.
    pub orders: Option<BTreeMap<String, String>>,
    /// The extraction function that turned `orders` into base scores, as named.
    pub extraction: Option<String>,
    /// The framework revision the session runs on from this event on: the creation's (absent
    /// when it is 1) and a migration's.
    pub revision: Option<RevisionSwitch>,
}

/// A session's move onto another revision of its framework (issue 24): at its creation (`from`
/// absent) or by a migration.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct RevisionSwitch {
    pub from: Option<i64>,
    pub to: i64,
    /// What the new revision no longer declares, so the migration deactivated it.
    pub deactivated: Vec<String>,
}

impl Change {
    /// The size of the change in items (ids, scores, preference entries, added arguments and
    /// relations; at least 1): what its event writes, in the unit of [`Session::weight`].
    pub fn weight(&self) -> u64 {
        fn len<T>(list: &Option<Vec<T>>) -> usize {
            list.as_ref().map_or(0, Vec::len)
        }
        let items = len(&self.add_arguments)
            + len(&self.add_relations)
            + len(&self.deactivate)
            + len(&self.activate)
            + self.base_scores.as_ref().map_or(0, BTreeMap::len)
            + self
                .preferences
                .as_ref()
                .map_or(0, |rows| rows.values().map(BTreeMap::len).sum())
            + self.labels.as_ref().map_or(0, BTreeMap::len)
            + len(&self.unknown);
        items.max(1) as u64
    }
}

/// A session's state as stored: the change that turns its template's initial state into it.
#[derive(Clone, Debug, PartialEq)]
pub struct Snapshot {
    pub explicit: Vec<String>,
    pub base_scores: BTreeMap<String, f64>,
    pub preferences: PreferenceRows,
    pub added_arguments: Vec<ArgumentDef>,
    pub added_relations: Vec<RelationDef>,
    pub semantics: SemanticsKind,
    pub tie_policy: TiePolicy,
    pub labels: Labels,
    /// The unknown observations and their priors.
    pub unknown: Unknowns,
    /// The framework revision the state is of (1 in documents written before revisions).
    pub framework_revision: i64,
}

/// A session's unknown observations (issue 25): argument ids whose activation is not known, and
/// optionally P(active) of each, in the same order. Never active, never options or derived
/// (`analysis::unknown::check`).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Unknowns {
    pub ids: Vec<String>,
    pub p_active: Option<Vec<f64>>,
}

impl Unknowns {
    pub fn is_empty(&self) -> bool {
        self.ids.is_empty()
    }

    /// Without the observed `ids` (and their priors).
    fn without<'a>(&self, observed: impl IntoIterator<Item = &'a String>) -> Self {
        let observed: Vec<&String> = observed.into_iter().collect();
        let kept: Vec<usize> = (0..self.ids.len())
            .filter(|&i| !observed.contains(&&self.ids[i]))
            .collect();
        Unknowns {
            ids: kept.iter().map(|&i| self.ids[i].clone()).collect(),
            p_active: self
                .p_active
                .as_ref()
                .map(|p| kept.iter().filter_map(|&i| p.get(i).copied()).collect()),
        }
    }
}

impl Snapshot {
    fn as_change(&self) -> Change {
        Change {
            add_arguments: Some(self.added_arguments.clone()),
            add_relations: Some(self.added_relations.clone()),
            deactivate: None,
            activate: Some(self.explicit.clone()),
            base_scores: Some(self.base_scores.clone()),
            preferences: Some(self.preferences.clone()),
            semantics: Some(self.semantics),
            tie_policy: Some(self.tie_policy.clone()),
            labels: Some(
                self.labels
                    .iter()
                    .map(|(k, v)| (k.clone(), Some(v.clone())))
                    .collect(),
            ),
            unknown: Some(self.unknown.ids.clone()),
            p_active: self.unknown.p_active.clone(),
            orders: None,
            extraction: None,
            // The template restored onto is of the snapshot's revision.
            revision: None,
        }
    }
}

/// A MUPCR decision with the id the event log and `X-Decision-Id` repeat.
#[derive(Clone, Debug, PartialEq)]
pub struct SessionDecision {
    /// UUID v7: unique and sortable by time.
    pub decision_id: String,
    pub decision: Decision,
}

/// A session's identity and version (the columns beside its state).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct SessionMeta {
    pub id: String,
    pub framework: String,
    /// The revision of `framework` the session runs on (1 for every session stored before
    /// revisions).
    pub framework_revision: i64,
    /// Accepted change sets so far (1 = just created).
    pub version: i64,
    /// RFC 3339, UTC.
    pub created_at: String,
    /// Creation time in milliseconds since the epoch: the list order.
    pub created_ms: i64,
    /// RFC 3339, UTC: time of the latest change set.
    pub updated_at: String,
    /// `updated_at` in milliseconds since the epoch: the list's `order=updated`.
    pub updated_ms: i64,
}

/// One accepted change set of a session's log (version 1 is the creation).
#[derive(Clone, Debug, PartialEq)]
pub struct Event {
    pub version: i64,
    pub time: String,
    /// Who made the change: the API key's name when keys are on, else what the request said.
    pub actor: Option<String>,
    /// With API keys on, the `actor` the request named (a person the key's holder acted for).
    pub on_behalf_of: Option<String>,
    pub change: Change,
    /// The decision it led to.
    pub decision: SessionDecision,
}

/// Why a resolved change could not be carried out. With changes resolved at the edge this only
/// happens for stored data that no longer fits its framework.
#[derive(Debug, thiserror::Error)]
pub enum ApplyError {
    #[error(transparent)]
    Extend(#[from] ExtendError),
    #[error("an added argument is invalid: {0:?}")]
    InvalidArgument(String),
    #[error("{field} names {id:?}, which is not in the session's framework")]
    Unknown { field: &'static str, id: String },
    #[error("the change moves the session onto revision {to}, but it is applied on revision {on}")]
    Revision { to: i64, on: i64 },
}

/// A session's live state: its (possibly extended) framework and the evaluation state.
#[derive(Clone, Debug)]
pub struct Session {
    framework: Arc<MupFramework>,
    state: State,
    // Shared between versions: a change copies them only when it adds to them, so replaying a
    // session's events after its checkpoint copies O(state) per event, not every added string.
    added_arguments: Arc<Vec<ArgumentDef>>,
    added_relations: Arc<Vec<RelationDef>>,
    labels: Arc<Labels>,
    unknown: Arc<Unknowns>,
    /// The revision of its framework the session's template is.
    revision: i64,
}

impl Session {
    /// The template's initial state: nothing activated, the template's base scores, every user
    /// indifferent, the template's semantics and tie policy.
    pub fn new(template: &Template) -> Self {
        let f = &template.framework;
        Session {
            state: State {
                explicit: vec![false; f.qbaf().len()],
                base: f.qbaf().base_scores().to_vec(),
                profile: Profile::new(f.users().to_vec(), f.options().len()),
                semantics: template.def.semantics(),
                tie_policy: template.def.tie_policy(),
            },
            framework: template.framework.clone(),
            added_arguments: Arc::default(),
            added_relations: Arc::default(),
            labels: Arc::default(),
            unknown: Arc::default(),
            revision: template.revision,
        }
    }

    /// Rebuilds a stored session from its template (of the snapshot's revision).
    pub fn restore(template: &Template, snapshot: &Snapshot) -> Result<Self, ApplyError> {
        if template.revision != snapshot.framework_revision {
            return Err(ApplyError::Revision {
                to: snapshot.framework_revision,
                on: template.revision,
            });
        }
        Self::new(template).apply(&snapshot.as_change())
    }

    /// The revision of its framework the session runs on.
    pub fn revision(&self) -> i64 {
        self.revision
    }

    pub fn framework(&self) -> &MupFramework {
        &self.framework
    }

    pub fn state(&self) -> &State {
        &self.state
    }

    pub fn added_arguments(&self) -> &[ArgumentDef] {
        &self.added_arguments
    }

    pub fn added_relations(&self) -> &[RelationDef] {
        &self.added_relations
    }

    pub fn labels(&self) -> &Labels {
        &self.labels
    }

    /// The unknown observations.
    pub fn unknown(&self) -> &Unknowns {
        &self.unknown
    }

    /// The unknown observations as argument indices, in their order (every id is an argument:
    /// they were resolved when they were set).
    pub fn unknown_indices(&self) -> Vec<usize> {
        let q = self.framework.qbaf();
        self.unknown
            .ids
            .iter()
            .filter_map(|id| q.index_of(id))
            .collect()
    }

    /// Estimated heap bytes this session holds beyond what it shares with its template: its state
    /// and, once it added arguments or relations, its own copy of the framework. An estimate for
    /// the cache's byte budget (per-item costs of the compiled graph, measured roughly), not an
    /// exact count.
    pub fn estimated_bytes(&self) -> usize {
        const PER_ARGUMENT: usize = 160;
        const PER_RELATION: usize = 96;
        const STATE_PER_ARGUMENT: usize = 16;
        let q = self.framework.qbaf();
        let mut bytes = 512 + q.len() * STATE_PER_ARGUMENT;
        if !(self.added_arguments.is_empty() && self.added_relations.is_empty()) {
            bytes += q.len() * PER_ARGUMENT + q.relations().len() * PER_RELATION;
            bytes += self
                .added_arguments
                .iter()
                .map(|a| {
                    std::mem::size_of::<ArgumentDef>()
                        + a.id.len()
                        + [&a.label, &a.owner, &a.description]
                            .iter()
                            .map(|s| s.as_ref().map_or(0, String::len))
                            .sum::<usize>()
                })
                .sum::<usize>();
            bytes += self.added_relations.len() * (std::mem::size_of::<RelationDef>() + 32);
        }
        bytes
    }

    /// A copy with the arguments and relations added (inactive); the structure rules are
    /// re-checked, and the receiver is unchanged on error.
    pub fn extend(
        &self,
        arguments: &[ArgumentDef],
        relations: &[RelationDef],
    ) -> Result<Self, ApplyError> {
        let mut next = self.clone();
        if arguments.is_empty() && relations.is_empty() {
            return Ok(next);
        }
        let compiled = arguments
            .iter()
            .map(|a| {
                a.compile()
                    .ok_or_else(|| ApplyError::InvalidArgument(a.id.clone()))
            })
            .collect::<Result<Vec<_>, _>>()?;
        let scores: Vec<f64> = compiled.iter().map(|(_, s, _)| s.get()).collect();
        let relations_by_id = relations
            .iter()
            .map(|r| (r.kind, r.from.clone(), r.to.clone()))
            .collect();
        let framework = self.framework.extend(compiled, relations_by_id)?;
        next.state.explicit.resize(framework.qbaf().len(), false);
        next.state.base.extend(scores);
        next.framework = Arc::new(framework);
        Arc::make_mut(&mut next.added_arguments).extend_from_slice(arguments);
        Arc::make_mut(&mut next.added_relations).extend_from_slice(relations);
        Ok(next)
    }

    /// Carries out a resolved change on a copy: additions first, then deactivations, activations,
    /// base scores, preference rows, semantics and tie policy.
    pub fn apply(&self, change: &Change) -> Result<Self, ApplyError> {
        // A move onto another revision needs that revision's template: the replay carries the
        // session there first (`app::revise`), so here it can only confirm.
        if let Some(switch) = &change.revision
            && switch.to != self.revision
        {
            return Err(ApplyError::Revision {
                to: switch.to,
                on: self.revision,
            });
        }
        let mut next = self.extend(
            change.add_arguments.as_deref().unwrap_or(&[]),
            change.add_relations.as_deref().unwrap_or(&[]),
        )?;
        let f = next.framework.clone();
        let q = f.qbaf();
        let index = |field: &'static str, id: &str| {
            q.index_of(id).ok_or_else(|| ApplyError::Unknown {
                field,
                id: id.to_string(),
            })
        };
        for id in change.deactivate.iter().flatten() {
            next.state.explicit[index("deactivate", id)?] = false;
        }
        for id in change.activate.iter().flatten() {
            let a = index("activate", id)?;
            // Options are always active; a stored flag on one would be meaningless.
            next.state.explicit[a] = !f.is_option(a);
        }
        // An observation settles an unknown, whichever way it went.
        let observed = change.activate.iter().chain(&change.deactivate).flatten();
        if !next.unknown.is_empty() && observed.clone().next().is_some() {
            next.unknown = Arc::new(next.unknown.without(observed));
        }
        if let Some(ids) = &change.unknown {
            for id in ids {
                index("unknown", id)?;
            }
            next.unknown = Arc::new(Unknowns {
                ids: ids.clone(),
                p_active: change.p_active.clone(),
            });
        }
        for (id, &score) in change.base_scores.iter().flatten() {
            next.state.base[index("base_scores", id)?] = score;
        }
        if let Some(rows) = &change.preferences {
            let options = f.option_ids();
            for (user, row) in rows {
                let u = f.users().iter().position(|x| x == user).ok_or_else(|| {
                    ApplyError::Unknown {
                        field: "preferences",
                        id: user.clone(),
                    }
                })?;
                for (k, option) in options.iter().enumerate() {
                    next.state
                        .profile
                        .set(u, k, row.get(*option).copied().unwrap_or_default());
                }
            }
        }
        if let Some(s) = change.semantics {
            next.state.semantics = s;
        }
        if let Some(policy) = &change.tie_policy {
            next.state.tie_policy = policy.clone();
        }
        if let Some(labels) = change.labels.as_ref().filter(|l| !l.is_empty()) {
            let current = Arc::make_mut(&mut next.labels);
            for (key, value) in labels {
                match value {
                    Some(value) => current.insert(key.clone(), value.clone()),
                    None => current.remove(key),
                };
            }
        }
        Ok(next)
    }

    /// The size of the stored state in items (arguments, relations, preference entries): what a
    /// checkpoint writes, in the unit of [`Change::weight`].
    pub fn weight(&self) -> u64 {
        let f = &self.framework;
        let items =
            2 * f.qbaf().len() + self.added_relations.len() + f.users().len() * f.options().len();
        items as u64
    }

    /// Evaluates the current state (paper Alg. 1 over the active sub-framework).
    pub fn evaluate(&self) -> Evaluation {
        self.framework.evaluate(&self.state)
    }

    /// The state to store.
    pub fn snapshot(&self) -> Snapshot {
        Snapshot {
            explicit: self.explicit_ids(),
            base_scores: self.base_scores(),
            preferences: self.preferences(),
            added_arguments: self.added_arguments.to_vec(),
            added_relations: self.added_relations.to_vec(),
            semantics: self.state.semantics,
            tie_policy: self.state.tie_policy.clone(),
            labels: self.labels.as_ref().clone(),
            unknown: self.unknown.as_ref().clone(),
            framework_revision: self.revision,
        }
    }

    /// The effectively active non-option arguments, in framework order.
    pub fn active_ids(&self) -> Vec<String> {
        self.ids_where(&activation::closure(
            &self.framework,
            &self.state.explicit,
            &[],
        ))
    }

    /// The explicitly activated non-option arguments, in framework order.
    pub fn explicit_ids(&self) -> Vec<String> {
        self.ids_where(&self.state.explicit)
    }

    /// σ of every active argument (options included).
    pub fn active_strengths(&self, evaluation: &Evaluation) -> BTreeMap<String, f64> {
        let q = self.framework.qbaf();
        (0..q.len())
            .filter(|&a| evaluation.active[a])
            .map(|a| (q.id(a).to_string(), evaluation.strengths[a]))
            .collect()
    }

    /// τ of every argument (options, template and added arguments).
    pub fn base_scores(&self) -> BTreeMap<String, f64> {
        let q = self.framework.qbaf();
        (0..q.len())
            .map(|a| (q.id(a).to_string(), self.state.base[a]))
            .collect()
    }

    /// p̂ for every declared user, every option filled in.
    pub fn preferences(&self) -> PreferenceRows {
        let options = self.framework.option_ids();
        let profile = &self.state.profile;
        profile
            .users()
            .iter()
            .enumerate()
            .map(|(u, user)| {
                let row = options
                    .iter()
                    .enumerate()
                    .map(|(k, o)| (o.to_string(), profile.sign(u, k)))
                    .collect();
                (user.clone(), row)
            })
            .collect()
    }

    /// Non-option argument ids whose flag is set, in framework order.
    fn ids_where(&self, flags: &[bool]) -> Vec<String> {
        let q = self.framework.qbaf();
        (0..q.len())
            .filter(|&a| flags[a] && !self.framework.is_option(a))
            .map(|a| q.id(a).to_string())
            .collect()
    }
}

/// Why a stored definition no longer compiles (the edge validates definitions before they are
/// stored, so this is an inconsistency, not a client error).
#[derive(Debug, thiserror::Error)]
pub enum CompileError {
    #[error("argument {0:?} has an invalid id or base score")]
    InvalidArgument(String),
    #[error(transparent)]
    Qbaf(#[from] crate::qbaf::QbafError),
    #[error(transparent)]
    Structure(#[from] crate::mup::StructureError),
}

impl Template {
    /// Builds the framework of a definition: options first, then the other arguments, each in list
    /// order. Request validation with field paths is the edge's (`api::framework::validate`).
    pub fn compile(def: FrameworkDef) -> Result<Self, CompileError> {
        let mut qbaf = crate::qbaf::Qbaf::default();
        let mut info = Vec::new();
        for a in def.options.iter().chain(&def.arguments) {
            let (id, score, meta) = a
                .compile()
                .ok_or_else(|| CompileError::InvalidArgument(a.id.clone()))?;
            qbaf.push_argument(id, score)?;
            info.push(meta);
        }
        for (i, r) in def.relations.iter().enumerate() {
            qbaf.push_relation(r.kind, &r.from, &r.to, i)?;
        }
        let options = (0..def.options.len()).collect();
        let users = def.users.iter().map(|u| u.id.clone()).collect();
        let framework = MupFramework::new(qbaf, options, info, users)?;
        Ok(Self {
            def,
            framework: Arc::new(framework),
            revision: 1,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mup::Activation;

    fn arg(id: &str, owner: &str, activation: Option<Activation>) -> ArgumentDef {
        ArgumentDef {
            id: id.into(),
            base_score: Some(0.5),
            owner: Some(owner.into()),
            activation,
            ..ArgumentDef::default()
        }
    }

    fn support(from: &str, to: &str) -> RelationDef {
        RelationDef {
            kind: RelationKind::Support,
            from: from.into(),
            to: to.into(),
        }
    }

    /// Options `o1`, `o2`; an observation `t` and a derived `d` it supports (as T3 and T1).
    fn template() -> Template {
        Template::compile(FrameworkDef {
            id: "f".into(),
            name: "f".into(),
            description: None,
            semantics: None,
            tie_policy: None,
            options: vec![arg("o1", "option", None), arg("o2", "option", None)],
            users: vec![UserDef {
                id: "u".into(),
                label: None,
            }],
            arguments: vec![
                arg("t", "task", None),
                arg("d", "task", Some(Activation::AnySupporter)),
            ],
            relations: vec![support("t", "d"), support("d", "o2")],
        })
        .unwrap()
    }

    #[test]
    fn apply_carries_out_a_change_on_a_copy() {
        let s = Session::new(&template());
        let change = Change {
            activate: Some(vec!["t".into()]),
            base_scores: Some(BTreeMap::from([("t".to_string(), 0.9)])),
            ..Change::default()
        };
        let next = s.apply(&change).unwrap();
        // The derived argument follows its supporter; the original is untouched.
        assert_eq!(next.active_ids(), ["t", "d"]);
        assert_eq!(next.explicit_ids(), ["t"]);
        assert_eq!(next.base_scores()["t"], 0.9);
        assert!(s.active_ids().is_empty());
        // σ(o2) grows with the support through d: the decision moves to o2.
        assert_eq!(next.evaluate().decision.selected.as_deref(), Some("o2"));
        assert_eq!(change.weight(), 2);
    }

    #[test]
    fn a_snapshot_restores_the_same_session() {
        let t = template();
        let next = Session::new(&t)
            .apply(&Change {
                activate: Some(vec!["t".into()]),
                ..Change::default()
            })
            .unwrap();
        let restored = Session::restore(&t, &next.snapshot()).unwrap();
        assert_eq!(restored.snapshot(), next.snapshot());
        assert_eq!(restored.active_ids(), next.active_ids());
    }

    #[test]
    fn an_unknown_id_is_refused_not_ignored() {
        let s = Session::new(&template());
        let e = s
            .apply(&Change {
                activate: Some(vec!["zz".into()]),
                ..Change::default()
            })
            .unwrap_err();
        assert!(matches!(e, ApplyError::Unknown { id, .. } if id == "zz"));
    }
}
