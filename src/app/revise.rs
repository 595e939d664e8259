//! A session on another revision of its framework (issue 24: impact before publishing, audited
//! migration): [`carry`] is the one reading of "this session's state on that framework", which
//! the impact report and the migration both call.
//!
//! The state carried is what the session chose, not what its framework gave it: explicit
//! activations, base scores that differ from the framework's, preference rows, unknowns, labels,
//! semantics, tie policy and the arguments and relations its change sets added. A base score the
//! session never changed follows the new revision (a revised reliability of a test reaches every
//! session), one it changed stays the session's. The carried state is rebuilt through
//! [`Session::restore`], the same `apply` every stored session is rebuilt through.

use std::collections::BTreeMap;

use super::rejection::Rejection;
use super::session::{ApplyError, ArgumentDef, RelationDef, Session, Snapshot, Template, Unknowns};
use crate::mup::Sign;

/// A session's state on another framework revision.
#[derive(Clone, Debug)]
pub struct Carried {
    /// The session as it would be on the other revision.
    pub session: Session,
    /// Arguments the session had activated that the other revision no longer has (in the
    /// session's framework order): they are deactivated.
    pub deactivated: Vec<String>,
    /// Unknown observations the other revision no longer has: nothing is left to observe.
    pub unknown_dropped: Vec<String>,
    /// Arguments the session had added that the other revision now declares alike: they are
    /// the revision's from now on, so the session no longer adds them.
    pub adopted_arguments: Vec<String>,
}

/// The state of `session` restored onto `to` (another revision of its framework, or a candidate).
/// Refused, naming the session's field and why, when the state cannot be carried: a preference of
/// a user the revision removed, a sign for a removed option, an added argument the revision now
/// declares differently, an added relation the revision's arguments or structure rules no longer
/// admit, a tie policy preferring a removed option, an unknown that is now an option or derived.
pub fn carry(session: &Session, to: &Template) -> Result<Carried, Rejection> {
    let from = session.framework();
    let old = from.qbaf();
    let target = to.framework.qbaf();
    let declared: BTreeMap<&str, &ArgumentDef> = to
        .def
        .options
        .iter()
        .chain(&to.def.arguments)
        .map(|a| (a.id.as_str(), a))
        .collect();

    // The carried additions, and the index of each in the session's lists (errors name those).
    let (mut added_arguments, mut argument_at) = (Vec::new(), Vec::new());
    let mut adopted_arguments = Vec::new();
    for (i, added) in session.added_arguments().iter().enumerate() {
        match declared.get(added.id.as_str()) {
            None => {
                added_arguments.push(added.clone());
                argument_at.push(i);
            }
            Some(now) if alike(added, now) && target.index_of(&added.id).is_some() => {
                let is_option = to.def.options.iter().any(|o| o.id == added.id);
                if is_option {
                    return Err(redeclared(i, added, "an option"));
                }
                adopted_arguments.push(added.id.clone());
            }
            Some(_) => return Err(redeclared(i, added, "differently")),
        }
    }
    let exists = |id: &str| declared.contains_key(id) || added_arguments.iter().any(|a| a.id == id);

    let (mut added_relations, mut relation_at): (Vec<RelationDef>, Vec<usize>) = (vec![], vec![]);
    for (i, r) in session.added_relations().iter().enumerate() {
        let field = format!("added_relations[{i}]");
        for end in [&r.from, &r.to] {
            if !exists(end) {
                return Err(Rejection::invalid(
                    field,
                    format!(
                        "the session added a {} from {:?} to {:?}, and the revision no longer has \
                         {end:?}",
                        r.kind, r.from, r.to
                    ),
                )
                .with_argument(end.as_str()));
            }
        }
        let declared_already = to.def.relations.iter().any(|d| d == r);
        if !declared_already {
            added_relations.push(r.clone());
            relation_at.push(i);
        }
    }

    let users: Vec<&str> = to.def.users.iter().map(|u| u.id.as_str()).collect();
    let options: Vec<&str> = to.def.options.iter().map(|o| o.id.as_str()).collect();
    let mut preferences = BTreeMap::new();
    for (user, row) in session.preferences() {
        let stated: Vec<(&String, &Sign)> = row.iter().filter(|(_, s)| **s != Sign::Zero).collect();
        if !users.contains(&user.as_str()) {
            if stated.is_empty() {
                // An indifferent user states nothing that could be lost.
                continue;
            }
            return Err(Rejection::invalid(
                format!("preferences.{user}"),
                format!("the session holds preferences of {user:?}, a user the revision removed"),
            ));
        }
        if let Some((option, _)) = stated.iter().find(|(o, _)| !options.contains(&o.as_str())) {
            return Err(Rejection::invalid(
                format!("preferences.{user}.{option}"),
                format!("{user:?} has a preference on {option:?}, an option the revision removed"),
            )
            .with_argument(option.as_str()));
        }
        preferences.insert(user, row);
    }

    let state = session.state();
    if let Err(e) = state.tie_policy.check(&options) {
        return Err(Rejection::invalid(
            "tie_policy",
            format!("the session's tie policy cannot be carried: {e}"),
        ));
    }

    let mut explicit = Vec::new();
    let mut deactivated = Vec::new();
    for id in session.explicit_ids() {
        if exists(&id) {
            explicit.push(id);
        } else {
            deactivated.push(id);
        }
    }
    // Only the scores the session set: the others are the revision's.
    let base_scores = (0..old.len())
        .filter(|&a| state.base[a] != old.base_scores()[a] && exists(old.id(a).as_str()))
        .map(|a| (old.id(a).to_string(), state.base[a]))
        .collect();
    let unknown = session.unknown();
    let (mut ids, mut p_active, mut unknown_dropped) = (Vec::new(), Vec::new(), Vec::new());
    for (k, id) in unknown.ids.iter().enumerate() {
        if exists(id) {
            ids.push(id.clone());
            p_active.extend(unknown.p_active.as_ref().and_then(|p| p.get(k)));
        } else {
            unknown_dropped.push(id.clone());
        }
    }
    let snapshot = Snapshot {
        explicit,
        base_scores,
        preferences,
        added_arguments,
        added_relations,
        semantics: state.semantics,
        tie_policy: state.tie_policy.clone(),
        labels: session.labels().clone(),
        framework_revision: to.revision,
        unknown: Unknowns {
            p_active: unknown.p_active.as_ref().map(|_| p_active),
            ids,
        },
    };
    let carried = Session::restore(to, &snapshot).map_err(|e| match e {
        ApplyError::Extend(e) => {
            Rejection::from_extend(&e).with_field(extend_field(&e, &argument_at, &relation_at))
        }
        other => Rejection::invalid("framework", other.to_string()),
    })?;
    let indices = carried.unknown_indices();
    crate::analysis::unknown::check(
        carried.framework(),
        carried.state(),
        &indices,
        carried.unknown().p_active.as_deref(),
    )
    .map_err(|e| Rejection::invalid("unknown", format!("an unknown cannot be carried: {e}")))?;
    Ok(Carried {
        session: carried,
        deactivated,
        unknown_dropped,
        adopted_arguments,
    })
}

/// Whether an argument the session added is the one the revision now declares: the same owner,
/// activation rule and base score (labels and descriptions are words, not the model).
fn alike(added: &ArgumentDef, declared: &ArgumentDef) -> bool {
    added.owner == declared.owner
        && added.activation.unwrap_or_default() == declared.activation.unwrap_or_default()
        && added.base_score.unwrap_or(0.5) == declared.base_score.unwrap_or(0.5)
}

fn redeclared(i: usize, added: &ArgumentDef, how: &str) -> Rejection {
    Rejection::invalid(
        format!("added_arguments[{i}]"),
        format!(
            "the session added {:?}, which the revision now declares {how}",
            added.id
        ),
    )
    .with_argument(added.id.as_str())
}

/// The session field an extension error is about: its added arguments or relations, by their
/// index in the session (`argument_at`/`relation_at` map the carried lists back).
fn extend_field(
    e: &crate::mup::framework::ExtendError,
    argument_at: &[usize],
    relation_at: &[usize],
) -> String {
    use crate::mup::framework::ExtendError;
    let at = |map: &[usize], i: usize| map.get(i).copied().unwrap_or(i);
    match e {
        ExtendError::Argument(i, _) => format!("added_arguments[{}]", at(argument_at, *i)),
        ExtendError::Relation(i, _) => format!("added_relations[{}]", at(relation_at, *i)),
        ExtendError::Structure(_) => "added_relations".to_string(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::app::session::{Change, FrameworkDef, UserDef};
    use crate::mup::TiePolicy;
    use crate::qbaf::RelationKind;

    fn arg(id: &str, owner: &str, score: f64) -> ArgumentDef {
        ArgumentDef {
            id: id.into(),
            base_score: Some(score),
            owner: Some(owner.into()),
            ..ArgumentDef::default()
        }
    }

    fn rel(kind: RelationKind, from: &str, to: &str) -> RelationDef {
        RelationDef {
            kind,
            from: from.into(),
            to: to.into(),
        }
    }

    /// Options o1, o2, o3; users u, v; observations t (supports o2), s (supports o1); u's c
    /// attacks o2.
    fn def() -> FrameworkDef {
        FrameworkDef {
            id: "f".into(),
            name: "f".into(),
            description: None,
            semantics: None,
            tie_policy: None,
            options: vec![
                arg("o1", "option", 0.5),
                arg("o2", "option", 0.5),
                arg("o3", "option", 0.5),
            ],
            users: ["u", "v"]
                .map(|id| UserDef {
                    id: id.into(),
                    label: None,
                })
                .to_vec(),
            arguments: vec![
                arg("t", "task", 0.5),
                arg("s", "task", 0.5),
                arg("c", "u", 0.5),
            ],
            relations: vec![
                rel(RelationKind::Support, "t", "o2"),
                rel(RelationKind::Support, "s", "o1"),
                rel(RelationKind::Attack, "c", "o2"),
            ],
        }
    }

    fn compile(d: FrameworkDef) -> Template {
        Template::compile(d).expect("the test framework compiles")
    }

    /// The session every case starts from: t and c activated, τ(s) set to 0.8, u prefers o2,
    /// an added argument n (u's) supporting o3 and activated, labels and an unknown s.
    fn session(template: &Template) -> Session {
        let change = Change {
            add_arguments: Some(vec![arg("n", "u", 0.6)]),
            add_relations: Some(vec![rel(RelationKind::Support, "n", "o3")]),
            activate: Some(vec!["t".into(), "c".into(), "n".into()]),
            base_scores: Some(BTreeMap::from([("s".to_string(), 0.8)])),
            preferences: Some(BTreeMap::from([(
                "u".to_string(),
                BTreeMap::from([("o2".to_string(), Sign::Plus)]),
            )])),
            labels: Some(BTreeMap::from([(
                "room".to_string(),
                Some("3B".to_string()),
            )])),
            unknown: Some(vec!["s".into()]),
            p_active: Some(vec![0.3]),
            ..Change::default()
        };
        Session::new(template)
            .apply(&change)
            .expect("the test change applies")
    }

    type Check = fn(&Carried);
    /// A case: its name, how the revision differs, and what carrying gives (a check, or the
    /// field the refusal names).
    type Case = (
        &'static str,
        fn(&mut FrameworkDef),
        Result<Check, &'static str>,
    );

    #[test]
    fn a_session_is_carried_or_refused_naming_its_field() {
        let cases: Vec<Case> = vec![
            (
                "the same framework",
                |_| {},
                Ok(|c| {
                    assert!(c.deactivated.is_empty() && c.unknown_dropped.is_empty());
                    assert_eq!(c.session.explicit_ids(), ["t", "c", "n"]);
                    assert_eq!(c.session.base_scores()["s"], 0.8);
                    assert_eq!(c.session.labels()["room"], "3B");
                    assert_eq!(c.session.unknown().ids, ["s"]);
                    assert_eq!(c.session.unknown().p_active, Some(vec![0.3]));
                    assert_eq!(c.session.preferences()["u"]["o2"], Sign::Plus);
                }),
            ),
            (
                "a removed observation is deactivated and named",
                |d| {
                    d.arguments.retain(|a| a.id != "t");
                    d.relations.retain(|r| r.from != "t");
                },
                Ok(|c| {
                    assert_eq!(c.deactivated, ["t"]);
                    assert_eq!(c.session.explicit_ids(), ["c", "n"]);
                }),
            ),
            (
                "a removed unknown is dropped",
                |d| {
                    d.arguments.retain(|a| a.id != "s");
                    d.relations.retain(|r| r.from != "s");
                },
                Ok(|c| {
                    assert_eq!(c.unknown_dropped, ["s"]);
                    assert!(c.session.unknown().is_empty());
                    assert_eq!(c.session.unknown().p_active, Some(vec![]));
                    assert!(!c.session.base_scores().contains_key("s"));
                }),
            ),
            (
                "a revised base score reaches what the session did not set",
                |d| {
                    d.arguments[0].base_score = Some(0.9);
                    d.arguments[1].base_score = Some(0.1);
                },
                Ok(|c| {
                    assert_eq!(c.session.base_scores()["t"], 0.9);
                    assert_eq!(
                        c.session.base_scores()["s"],
                        0.8,
                        "the session's own score stays"
                    );
                }),
            ),
            (
                "an added argument the revision declares alike is adopted",
                |d| {
                    d.arguments.push(arg("n", "u", 0.6));
                    d.relations.push(rel(RelationKind::Support, "n", "o3"));
                },
                Ok(|c| {
                    assert_eq!(c.adopted_arguments, ["n"]);
                    assert!(c.session.added_arguments().is_empty());
                    assert!(c.session.added_relations().is_empty());
                    assert_eq!(c.session.explicit_ids(), ["t", "c", "n"]);
                }),
            ),
            (
                "a new user and option start indifferent",
                |d| {
                    d.users.push(UserDef {
                        id: "w".into(),
                        label: None,
                    });
                    d.options.push(arg("o4", "option", 0.5));
                },
                Ok(|c| {
                    assert_eq!(c.session.preferences()["w"]["o4"], Sign::Zero);
                    assert_eq!(c.session.preferences()["u"]["o2"], Sign::Plus);
                }),
            ),
            (
                "an added argument declared differently",
                |d| {
                    d.arguments.push(arg("n", "v", 0.6));
                    d.relations.push(rel(RelationKind::Support, "n", "o3"));
                },
                Err("added_arguments[0]"),
            ),
            (
                "an added argument that became an option",
                |d| {
                    d.options.push(arg("n", "option", 0.6));
                },
                Err("added_arguments[0]"),
            ),
            (
                "a preference of a removed user",
                |d| {
                    d.users.retain(|u| u.id != "u");
                    d.arguments.retain(|a| a.id != "c");
                    d.relations.retain(|r| r.from != "c");
                },
                Err("preferences.u"),
            ),
            (
                "a preference on a removed option",
                |d| {
                    d.options.retain(|o| o.id != "o2");
                    for r in d.relations.iter_mut().filter(|r| r.to == "o2") {
                        r.to = "o1".into();
                    }
                },
                Err("preferences.u.o2"),
            ),
            (
                "an added relation into a removed option",
                |d| {
                    d.options.retain(|o| o.id != "o3");
                },
                Err("added_relations[0]"),
            ),
            (
                "an unknown that is now derived",
                |d| {
                    d.arguments[1].activation = Some(crate::mup::Activation::AnySupporter);
                    d.relations.push(rel(RelationKind::Support, "t", "s"));
                },
                Err("unknown"),
            ),
        ];
        let from = compile(def());
        let s = session(&from);
        for (name, revise, expected) in cases {
            let mut d = def();
            revise(&mut d);
            let to = compile(d);
            match (carry(&s, &to), expected) {
                (Ok(c), Ok(check)) => {
                    check(&c);
                    // The carried session is one the revision can restore from its snapshot.
                    let again = Session::restore(&to, &c.session.snapshot())
                        .unwrap_or_else(|e| panic!("{name}: {e}"));
                    assert_eq!(again.snapshot(), c.session.snapshot(), "{name}");
                }
                (Err(r), Err(field)) => {
                    assert_eq!(r.field.as_deref(), Some(field), "{name}: {}", r.detail);
                    assert!(!r.detail.is_empty(), "{name}");
                }
                (Ok(_), Err(field)) => panic!("{name}: carried, expected a refusal on {field}"),
                (Err(r), Ok(_)) => panic!("{name}: refused on {:?}: {}", r.field, r.detail),
            }
        }
    }

    #[test]
    fn a_tie_policy_preferring_a_removed_option_is_refused() {
        let from = compile(def());
        let s = Session::new(&from)
            .apply(&Change {
                tie_policy: Some(TiePolicy::Prefer("o3".into())),
                ..Change::default()
            })
            .expect("applies");
        let mut d = def();
        d.options.retain(|o| o.id != "o3");
        let r = carry(&s, &compile(d)).expect_err("o3 is gone");
        assert_eq!(r.field.as_deref(), Some("tie_policy"));
    }
}
