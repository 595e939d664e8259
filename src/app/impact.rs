//! Impact before publishing (issue 24 item 3): what a framework revision would change.
//!
//! (a) For stored sessions: each one's decision now, its decision carried onto the other
//! revision ([`super::revise::carry`], the reading the migration uses too), whether it changes,
//! and when it does the change explanation between the two (the caller's `explain`, the same
//! renderer what-if uses). (b) Over every activation pattern of the framework's observations
//! (the free arguments of the combination analysis, with a path to an option in either
//! revision), on each revision's initial state: how many patterns decide differently, the
//! transitions between outcomes, and the changing patterns with the fewest observations.
//!
//! The patterns are the completions of the unknown-observation analysis (the combination
//! analysis' Gray-code plan, recording each pattern's outcome), walked once per revision; the
//! two tables are then compared pattern by pattern on the union of both revisions' observations.

use super::compute::Estimate;
use super::error::AppError;
use super::rejection::{RejectKind, Rejection};
use super::revise::{Carried, carry};
use super::service::Service;
use super::session::{Labels, Session, Template};
use super::store::{ListCursor, SessionFilter};
use crate::analysis::split_free;
use crate::analysis::unknown::{self, Outcome};
use crate::explain::cost::{self as units, Cost};
use crate::mup::{Decision, MupFramework};
use crate::qbaf::interrupt::interrupted;

/// How many changing patterns the table lists.
pub const SMALLEST_PATTERNS: usize = 10;

/// What to ask for instead of a too costly impact.
pub const IMPACT_REMEDY: &str =
    "ask for fewer sessions (limit) or narrow them with label filters, or patterns=false";

/// One session's impact.
#[derive(Clone, Debug)]
pub struct SessionImpact<E> {
    pub id: String,
    pub version: i64,
    pub labels: Labels,
    /// The decision on the session's own revision.
    pub before: Decision,
    pub carried: Result<CarriedImpact<E>, Rejection>,
}

/// A carried session's decision and, when it changed, why.
#[derive(Clone, Debug)]
pub struct CarriedImpact<E> {
    pub after: Decision,
    pub decision_changed: bool,
    /// Arguments the session had activated that the revision no longer has.
    pub deactivated: Vec<String>,
    /// Unknown observations the revision no longer has.
    pub unknown_dropped: Vec<String>,
    /// The change explanation, when the decision changed.
    pub explanation: Option<E>,
}

/// Whether two decisions differ: another option selected, or a tie where there was none (or the
/// reverse).
pub fn decision_changed(before: &Decision, after: &Decision) -> bool {
    before.selected != after.selected || before.status != after.status
}

/// One session carried and evaluated, before its explanation: what the estimate is made from.
pub struct Prepared {
    id: String,
    version: i64,
    labels: Labels,
    before: (Session, Decision),
    carried: Result<(Carried, Decision), Rejection>,
}

impl Prepared {
    /// Carries `session` onto `to` and evaluates both (linear work).
    pub fn new(id: &str, version: i64, session: &Session, to: &Template) -> Self {
        let before = session.evaluate().decision;
        let carried = carry(session, to).map(|c| {
            let after = c.session.evaluate().decision;
            (c, after)
        });
        Prepared {
            id: id.to_string(),
            version,
            labels: session.labels().clone(),
            before: (session.clone(), before),
            carried,
        }
    }

    pub fn decision_changed(&self) -> bool {
        matches!(&self.carried, Ok((_, after)) if decision_changed(&self.before.1, after))
    }

    /// What explaining it costs: the change explanation's rule when the decision changes.
    pub fn estimate(&self) -> Cost {
        match &self.carried {
            Ok((c, _)) if self.decision_changed() => {
                super::compute::change_estimate(&self.before.0, &c.session).units
            }
            _ => Cost::default(),
        }
    }

    /// The impact, explained by `explain` (before, after) when the decision changed.
    pub fn finish<E>(self, explain: &dyn Fn(&Session, &Session) -> E) -> SessionImpact<E> {
        let changed = self.decision_changed();
        let (session, before) = self.before;
        let carried = self.carried.map(|(c, after)| CarriedImpact {
            explanation: changed.then(|| explain(&session, &c.session)),
            decision_changed: changed,
            after,
            deactivated: c.deactivated,
            unknown_dropped: c.unknown_dropped,
        });
        SessionImpact {
            id: self.id,
            version: self.version,
            labels: self.labels,
            before,
            carried,
        }
    }
}

/// A pattern's outcome by option id (options are positions of one revision).
#[derive(Clone, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum PatternOutcome {
    Selected(String),
    /// The tied options, in the revision's option order.
    Tie(Vec<String>),
}

impl PatternOutcome {
    fn of(framework: &MupFramework, outcome: &Outcome) -> Self {
        let ids = framework.option_ids();
        let id = |k: usize| ids.get(k).map_or_else(String::new, |s| s.to_string());
        match outcome {
            Outcome::Selected(k) => PatternOutcome::Selected(id(*k)),
            Outcome::Tie(tied) => PatternOutcome::Tie(tied.iter().map(|&k| id(k)).collect()),
        }
    }
}

/// A changing pattern: the observations active in it (the others inactive) and its outcomes.
#[derive(Clone, Debug, PartialEq)]
pub struct PatternChange {
    pub active: Vec<String>,
    pub before: PatternOutcome,
    pub after: PatternOutcome,
}

/// Patterns going from one outcome to another.
#[derive(Clone, Debug, PartialEq)]
pub struct Transition {
    pub before: PatternOutcome,
    pub after: PatternOutcome,
    pub patterns: u64,
}

/// The impact over every pattern of the observations.
#[derive(Clone, Debug, PartialEq)]
pub struct PatternImpact {
    /// The observations enumerated: free arguments with a path to an option in either revision.
    pub observations: Vec<String>,
    /// Free arguments of either revision with no path to an option: they change no outcome and
    /// are not enumerated.
    pub ignored: Vec<String>,
    /// 2^observations.
    pub patterns: u64,
    /// Patterns whose outcome differs between the revisions.
    pub changed: u64,
    /// Every (before, after) pair of outcomes with its pattern count, most patterns first.
    pub transitions: Vec<Transition>,
    /// The changing patterns with the fewest active observations (then in the order of
    /// `observations`' bits), at most [`SMALLEST_PATTERNS`].
    pub smallest: Vec<PatternChange>,
}

/// Both revisions' observations: the union by id (the old revision's order, then the new's), each
/// revision's own indices of them, and the ignored ones.
struct Observations {
    ids: Vec<String>,
    ignored: Vec<String>,
    /// Per revision: the argument index of each union observation it has.
    sides: [Vec<Option<usize>>; 2],
}

impl Observations {
    fn of(from: &MupFramework, to: &MupFramework) -> Self {
        let mut ids: Vec<String> = Vec::new();
        let mut ignored: Vec<String> = Vec::new();
        for f in [from, to] {
            let (free, idle) = split_free(f, &[], None);
            for a in free {
                let id = f.qbaf().id(a).to_string();
                if !ids.contains(&id) {
                    ids.push(id);
                }
            }
            for a in idle {
                let id = f.qbaf().id(a).to_string();
                if !ignored.contains(&id) {
                    ignored.push(id);
                }
            }
        }
        ignored.retain(|id| !ids.contains(id));
        let side = |f: &MupFramework| {
            ids.iter()
                .map(|id| {
                    f.qbaf()
                        .index_of(id)
                        .filter(|&a| !f.is_option(a) && !f.is_derived(a))
                })
                .collect()
        };
        let sides = [side(from), side(to)];
        Observations {
            ids,
            ignored,
            sides,
        }
    }
}

/// What [`patterns`] costs (each revision's completions walked, then one step per pattern), or
/// its refusal when the union of the observations is beyond the enumeration's bound.
pub fn patterns_estimate(from: &Template, to: &Template) -> Result<Estimate, Rejection> {
    let obs = Observations::of(&from.framework, &to.framework);
    let bits = obs.ids.len();
    if bits > unknown::MAX_ENUMERATED_LIMIT {
        return Err(Rejection::new(
            RejectKind::TooManyPatterns,
            format!(
                "the two revisions have {bits} observations with a path to an option; at most {} \
                 are enumerated exactly (2^{} patterns): ask with patterns=false",
                unknown::MAX_ENUMERATED_LIMIT,
                unknown::MAX_ENUMERATED_LIMIT
            ),
        )
        .with_field("patterns")
        .with_limit("patterns", 1u64 << unknown::MAX_ENUMERATED_LIMIT));
    }
    let size = |f: &MupFramework, side: &[Option<usize>]| {
        let q = f.qbaf();
        (q.len(), q.relations().len(), side.iter().flatten().count())
    };
    let units = units::impact_patterns(
        size(&from.framework, &obs.sides[0]),
        size(&to.framework, &obs.sides[1]),
        bits,
    );
    Ok(Estimate::new(units, "patterns", IMPACT_REMEDY))
}

/// The pattern impact of going from `from` to `to`, on each revision's initial state (nothing
/// explicitly active, its base scores, every user indifferent, its semantics and tie policy).
/// Stops early when the request is interrupted (the caller's runner then reports it).
pub fn patterns(from: &Template, to: &Template) -> Result<PatternImpact, Rejection> {
    patterns_estimate(from, to)?;
    let obs = Observations::of(&from.framework, &to.framework);
    let table = |t: &Template, side: &[Option<usize>]| {
        let f = &t.framework;
        let state = Session::new(t).state().clone();
        let present: Vec<usize> = side.iter().flatten().copied().collect();
        let c = unknown::completions(f, &state, &present, None, unknown::MAX_ENUMERATED_LIMIT)
            .map_err(|e| Rejection::invalid("patterns", e.to_string()))?;
        // Union bit → the completion bit it sets in this revision (0 when it has no such
        // observation, or the observation reaches no option through what can be active).
        let bit: Vec<u64> = side
            .iter()
            .map(|a| {
                a.and_then(|a| c.enumerated.iter().position(|&e| e == a))
                    .map_or(0, |k| 1u64 << k)
            })
            .collect();
        let outcomes: Vec<PatternOutcome> = c
            .distinct()
            .iter()
            .map(|o| PatternOutcome::of(f, o))
            .collect();
        Ok::<_, Rejection>((c, bit, outcomes))
    };
    let (old, old_bit, old_outcomes) = table(from, &obs.sides[0])?;
    let (new, new_bit, new_outcomes) = table(to, &obs.sides[1])?;
    let same: Vec<Vec<bool>> = old_outcomes
        .iter()
        .map(|o| new_outcomes.iter().map(|n| n == o).collect())
        .collect();
    let bits = obs.ids.len();
    let total = 1u64 << bits;
    let mut counts = vec![vec![0u64; new_outcomes.len()]; old_outcomes.len()];
    // The fewest-observation changing patterns, by popcount (at most SMALLEST_PATTERNS each).
    let mut by_size: Vec<Vec<u64>> = vec![Vec::new(); bits + 1];
    let (mut pattern, mut at_old, mut at_new) = (0u64, 0u64, 0u64);
    for i in 0..total {
        if i > 0 {
            if i % 4096 == 0 && interrupted() {
                break;
            }
            // Gray code: one observation toggles per step, and its bit in each revision with it.
            let b = i.trailing_zeros() as usize;
            pattern ^= 1 << b;
            at_old ^= old_bit[b];
            at_new ^= new_bit[b];
        }
        let (o, n) = (
            old.outcome_index(at_old as usize).unwrap_or_default(),
            new.outcome_index(at_new as usize).unwrap_or_default(),
        );
        counts[o][n] += 1;
        if !same[o][n] {
            let size = &mut by_size[pattern.count_ones() as usize];
            if size.len() < SMALLEST_PATTERNS {
                size.push(pattern);
            }
        }
    }
    let mut transitions: Vec<Transition> = Vec::new();
    let mut changed = 0;
    for (o, row) in counts.iter().enumerate() {
        for (n, &patterns) in row.iter().enumerate() {
            if patterns == 0 {
                continue;
            }
            if !same[o][n] {
                changed += patterns;
            }
            transitions.push(Transition {
                before: old_outcomes[o].clone(),
                after: new_outcomes[n].clone(),
                patterns,
            });
        }
    }
    transitions.sort_by(|a, b| {
        b.patterns
            .cmp(&a.patterns)
            .then_with(|| (&a.before, &a.after).cmp(&(&b.before, &b.after)))
    });
    let outcome_of = |c: &unknown::Completions, bits: &[u64], outcomes: &[PatternOutcome], p| {
        let at = (0..bits.len())
            .filter(|&b| p >> b & 1 == 1)
            .fold(0u64, |m, b| m | bits[b]);
        outcomes[c.outcome_index(at as usize).unwrap_or_default()].clone()
    };
    let smallest = by_size
        .into_iter()
        .flat_map(|mut size| {
            size.sort_unstable();
            size
        })
        .take(SMALLEST_PATTERNS)
        .map(|p| PatternChange {
            active: (0..bits)
                .filter(|&b| p >> b & 1 == 1)
                .map(|b| obs.ids[b].clone())
                .collect(),
            before: outcome_of(&old, &old_bit, &old_outcomes, p),
            after: outcome_of(&new, &new_bit, &new_outcomes, p),
        })
        .collect();
    Ok(PatternImpact {
        observations: obs.ids,
        ignored: obs.ignored,
        patterns: total,
        changed,
        transitions,
        smallest,
    })
}

/// What an impact request asks: the two templates, which stored sessions (a page of them) and
/// whether to enumerate the patterns.
#[derive(Clone)]
pub struct ImpactQuery {
    pub from: std::sync::Arc<Template>,
    pub to: std::sync::Arc<Template>,
    /// Sessions of `from`'s framework matching it (its `framework` and `framework_revision` are
    /// set by the service: the sessions running on `from`).
    pub filter: SessionFilter,
    pub after: Option<ListCursor>,
    pub limit: u32,
    pub patterns: bool,
}

/// The answer: a page of sessions, the position after its last one when more follow, and the
/// pattern impact when asked.
#[derive(Clone, Debug)]
pub struct Impact<E> {
    pub sessions: Vec<SessionImpact<E>>,
    /// `(key, id)` of the page's last session in the list order, when more follow.
    pub next: Option<ListCursor>,
    pub patterns: Option<PatternImpact>,
}

impl Service {
    /// The impact of going from `query.from` to `query.to` over a page of stored sessions and,
    /// when asked, every pattern. Carrying and evaluating every session of the page is linear
    /// work; the explanations of the changed decisions and the patterns are estimated from it
    /// and admitted like every heavy computation ([`super::compute::admit`]).
    /// The sessions are those of `query.from`'s framework running on its revision (a session
    /// keeps its revision until migrated); a page lists at most `limit` sessions of the
    /// framework running on revision `from` (the store filters by it, so pages are full).
    pub async fn impact<E: Send + 'static>(
        &self,
        query: ImpactQuery,
        explain: fn(&Session, &Session) -> E,
    ) -> Result<Impact<E>, AppError> {
        let mut filter = query.filter.clone();
        filter.framework = Some(query.from.id().to_string());
        filter.framework_revision = Some(query.from.revision);
        let order = filter.order;
        let mut records = self
            .list(&filter, query.after.clone(), query.limit + 1)
            .await?;
        let next = if records.len() > query.limit as usize {
            records.truncate(query.limit as usize);
            records.last().map(|r| {
                let key = match order {
                    super::store::ListOrder::Created => r.meta.created_ms,
                    super::store::ListOrder::Updated => r.meta.updated_ms,
                };
                (key, r.meta.id.clone())
            })
        } else {
            None
        };
        let revision = query.from.revision;
        let mut entries = Vec::with_capacity(records.len());
        for r in &records {
            match self.get(&r.meta.id).await {
                Ok(entry) => entries.push(entry),
                // Erased since the list was read: not a session any more.
                Err(AppError::NotFound { .. }) => {}
                Err(e) => return Err(e),
            }
        }
        let (to, from, with_patterns) = (query.to.clone(), query.from.clone(), query.patterns);
        let (sessions, patterns) = self
            .compute_estimated(
                move || {
                    let mut prepared = Vec::with_capacity(entries.len());
                    let mut units = Cost::default();
                    for entry in &entries {
                        if interrupted() {
                            break;
                        }
                        // Migrated since the list was read.
                        if entry.session.revision() != revision {
                            continue;
                        }
                        let p =
                            Prepared::new(&entry.meta.id, entry.meta.version, &entry.session, &to);
                        units = units.plus(p.estimate());
                        prepared.push(p);
                    }
                    let mut estimate = Estimate::new(units, "limit", IMPACT_REMEDY);
                    if with_patterns {
                        estimate = estimate.plus(patterns_estimate(&from, &to)?.units);
                        estimate.field = "patterns";
                    }
                    Ok(((prepared, from, to), estimate))
                },
                move |(prepared, from, to)| {
                    let mut sessions = Vec::with_capacity(prepared.len());
                    for p in prepared {
                        if interrupted() {
                            break;
                        }
                        sessions.push(p.finish(&explain));
                    }
                    let patterns = with_patterns.then(|| patterns(&from, &to)).transpose()?;
                    Ok((sessions, patterns))
                },
            )
            .await?;
        Ok(Impact {
            sessions,
            next,
            patterns,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::app::session::{ArgumentDef, Change, FrameworkDef, RelationDef, UserDef};
    use crate::mup::DecisionStatus;
    use crate::qbaf::RelationKind::{self, Attack, Support};

    fn arg(id: &str, owner: &str, score: f64) -> ArgumentDef {
        ArgumentDef {
            id: id.into(),
            base_score: Some(score),
            owner: Some(owner.into()),
            ..ArgumentDef::default()
        }
    }

    fn compile(arguments: Vec<ArgumentDef>, relations: &[(RelationKind, &str, &str)]) -> Template {
        Template::compile(FrameworkDef {
            id: "f".into(),
            name: "f".into(),
            description: None,
            semantics: None,
            tie_policy: None,
            options: vec![arg("r", "option", 0.5), arg("n", "option", 0.5)],
            users: vec![UserDef {
                id: "u".into(),
                label: None,
            }],
            arguments,
            relations: relations
                .iter()
                .map(|&(kind, from, to)| RelationDef {
                    kind,
                    from: from.into(),
                    to: to.into(),
                })
                .collect(),
        })
        .expect("the test framework compiles")
    }

    /// r ← a, b (support), n ← c (support), n ← a (attack); b weighs more in the revision, which
    /// drops c and adds d (support of n).
    fn revisions() -> (Template, Template) {
        let old = compile(
            vec![
                arg("a", "task", 0.6),
                arg("b", "u", 0.3),
                arg("c", "task", 0.7),
            ],
            &[
                (Support, "a", "r"),
                (Support, "b", "r"),
                (Support, "c", "n"),
                (Attack, "a", "n"),
            ],
        );
        let new = compile(
            vec![
                arg("a", "task", 0.6),
                arg("b", "u", 0.9),
                arg("d", "task", 0.8),
            ],
            &[
                (Support, "a", "r"),
                (Support, "b", "r"),
                (Support, "d", "n"),
                (Attack, "a", "n"),
            ],
        );
        (old, new)
    }

    fn outcome(d: &Decision) -> PatternOutcome {
        match d.status {
            DecisionStatus::Resolved => {
                PatternOutcome::Selected(d.selected.clone().unwrap_or_default())
            }
            DecisionStatus::Tie => PatternOutcome::Tie(d.tied.clone()),
        }
    }

    /// The outcome of `active` (ids the template has) on the template's initial state.
    fn decide(t: &Template, active: &[String]) -> PatternOutcome {
        let present: Vec<String> = active
            .iter()
            .filter(|id| t.framework.qbaf().index_of(id).is_some())
            .cloned()
            .collect();
        let s = Session::new(t)
            .apply(&Change {
                activate: Some(present),
                ..Change::default()
            })
            .expect("activates");
        outcome(&s.evaluate().decision)
    }

    #[test]
    fn the_pattern_impact_is_every_pattern_decided_on_both_revisions() {
        let (old, new) = revisions();
        let p = patterns(&old, &new).expect("small");
        assert_eq!(p.observations, ["a", "b", "c", "d"]);
        assert_eq!(p.patterns, 16);
        let mut changed = 0;
        let mut first_changed = None;
        // Brute force in the same order (popcount, then bits).
        let mut masks: Vec<u64> = (0..16).collect();
        masks.sort_by_key(|m| (m.count_ones(), *m));
        for m in masks {
            let active: Vec<String> = (0..4)
                .filter(|b| m >> b & 1 == 1)
                .map(|b| p.observations[b].clone())
                .collect();
            let (before, after) = (decide(&old, &active), decide(&new, &active));
            if before != after {
                changed += 1;
                first_changed.get_or_insert(PatternChange {
                    active,
                    before,
                    after,
                });
            }
        }
        assert!(changed > 0, "the revision changes some pattern");
        assert_eq!(p.changed, changed);
        assert_eq!(p.smallest.first(), first_changed.as_ref());
        assert_eq!(p.transitions.iter().map(|t| t.patterns).sum::<u64>(), 16);
        let listed: u64 = p
            .transitions
            .iter()
            .filter(|t| t.before != t.after)
            .map(|t| t.patterns)
            .sum();
        assert_eq!(listed, changed);
        // The same revision changes nothing.
        let none = patterns(&old, &old).expect("small");
        assert_eq!((none.patterns, none.changed), (8, 0));
        assert!(none.smallest.is_empty());
    }

    #[test]
    fn a_session_is_explained_only_when_its_decision_changes() {
        let (old, new) = revisions();
        let on = |t: &Template, ids: &[&str]| {
            Session::new(t)
                .apply(&Change {
                    activate: Some(ids.iter().map(|s| s.to_string()).collect()),
                    ..Change::default()
                })
                .expect("activates")
        };
        let explain = |_: &Session, _: &Session| "explained".to_string();
        let mut changes = 0;
        for ids in [&["b", "c"][..], &["a"], &["c"], &["b"]] {
            let s = on(&old, ids);
            let p = Prepared::new("s", 1, &s, &new);
            let impact = p.finish(&explain);
            let carried = impact.carried.expect("carried");
            let expected = outcome(
                &on(
                    &new,
                    &ids.iter()
                        .copied()
                        .filter(|&i| i != "c")
                        .collect::<Vec<_>>(),
                )
                .evaluate()
                .decision,
            );
            assert_eq!(outcome(&carried.after), expected, "{ids:?}");
            let changed = outcome(&impact.before) != expected;
            changes += usize::from(changed);
            assert_eq!(carried.decision_changed, changed, "{ids:?}");
            assert_eq!(carried.explanation.is_some(), changed, "{ids:?}");
            assert_eq!(
                carried.deactivated.contains(&"c".to_string()),
                ids.contains(&"c")
            );
        }
        assert!(changes > 0, "some case changes its decision");
    }
}
