//! The one rule chain every direct change of a session passes, whichever path it comes by (PATCH,
//! what-if, the CLI): the interaction rules first (a shared observation is one fact), the growth
//! limits, then the change resolved against the session, then the facts it would leave. The
//! session cap is the store's, checked in the creating transaction (exact under concurrency) and
//! refused as [`SessionLimits::too_many_sessions`]. What one path refuses, every path refuses with
//! the same [`Rejection`].

use super::membership::Membership;
use crate::app::Resolved;
use crate::app::rejection::{RejectKind, Rejection};
use crate::app::session::Session;

/// A change set as a front end received it, seen by the rules before it is resolved: which ids it
/// names under which request fields, and how much it adds. The edge's change set implements it,
/// so the rules need no wire type.
pub trait DirectChange: Sync {
    /// Every argument id the change names, with the request field naming it, in the request's
    /// order: `activate[i]`, `deactivate[i]`, `base_scores.<id>`, `add_arguments[i].id`,
    /// `add_relations[i].to` (a relation bears on its target).
    fn named(&self) -> Vec<(String, &str)>;
    /// The label keys the change sets or removes.
    fn label_keys(&self) -> Vec<&str>;
    /// How many arguments and relations the change adds.
    fn added(&self) -> (usize, usize);
    /// The change resolved against `session`: ids, scores, preferences and structure checked.
    fn resolve(&self, session: &Session) -> Result<Resolved, Rejection>;
}

/// The field of a change that can move an observation without naming it: the relations or
/// arguments it adds, else its activations.
fn derived_field(change: &dyn DirectChange) -> &'static str {
    let named = change.named();
    if named.iter().any(|(f, _)| f.starts_with("add_relations")) {
        "add_relations"
    } else if named.iter().any(|(f, _)| f.starts_with("add_arguments")) {
        "add_arguments"
    } else {
        "activate"
    }
}

/// How much a session may grow by its own change sets.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct SessionLimits {
    /// Arguments a session may add (`add_arguments`), in total over all its change sets.
    pub max_added_arguments: usize,
    /// Relations a session may add (`add_relations`), in total over all its change sets.
    pub max_added_relations: usize,
}

impl Default for SessionLimits {
    fn default() -> Self {
        Self {
            max_added_arguments: 1_000,
            max_added_relations: 5_000,
        }
    }
}

impl SessionLimits {
    /// What a change adds, counted with what the session added before.
    pub fn check_growth(&self, session: &Session, added: (usize, usize)) -> Result<(), Rejection> {
        let (arguments, relations) = added;
        let at_most = |field: &str, name: &str, count: usize, max: usize, what: &str| {
            if count > max {
                Err(Rejection::exceeded(field, name, count, max, what))
            } else {
                Ok(())
            }
        };
        at_most(
            "add_arguments",
            "max_session_added_arguments",
            session.added_arguments().len() + arguments,
            self.max_added_arguments,
            "arguments added to this session, with this change set's",
        )?;
        at_most(
            "add_relations",
            "max_session_added_relations",
            session.added_relations().len() + relations,
            self.max_added_relations,
            "relations added to this session, with this change set's",
        )
    }

    /// The refusal of a session beyond `--max-sessions`.
    pub fn too_many_sessions(max: u64) -> Rejection {
        Rejection::new(
            RejectKind::LimitExceeded,
            format!(
                "the server holds {max} sessions, its limit max_sessions = {max}; delete finished \
                 sessions or raise --max-sessions"
            ),
        )
        .with_limit("max_sessions", max)
    }
}

/// The chain: interaction rules on what the change names, growth limits, resolution, then the
/// facts the resolved change would leave (an observation derived through the session's own
/// arguments). `membership` is the session's interaction, if any.
pub fn direct(
    session: &Session,
    change: &dyn DirectChange,
    membership: Option<&Membership>,
    limits: &SessionLimits,
) -> Result<Resolved, Rejection> {
    if let Some(m) = membership {
        m.check_direct(session, change)?;
    }
    limits.check_growth(session, change.added())?;
    let resolved = change.resolve(session)?;
    if let Some(m) = membership {
        m.check_facts(session, derived_field(change), &resolved.next)?;
    }
    Ok(resolved)
}

#[cfg(test)]
mod tests {
    use std::collections::BTreeMap;
    use std::sync::Arc;

    use super::*;
    use crate::app::session::{ArgumentDef, Change, FrameworkDef, RelationDef, Template, UserDef};
    use crate::qbaf::RelationKind;

    fn arg(id: &str, owner: &str) -> ArgumentDef {
        ArgumentDef {
            id: id.into(),
            base_score: Some(0.5),
            owner: Some(owner.into()),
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

    /// Two options, an observation `t` every feature shares, and an argument `own` of this one.
    fn template(id: &str, own: &str) -> Template {
        Template::compile(FrameworkDef {
            id: id.into(),
            name: id.into(),
            description: None,
            semantics: None,
            tie_policy: None,
            options: vec![arg("o1", "option"), arg("o2", "option")],
            users: vec![UserDef {
                id: "u".into(),
                label: None,
            }],
            arguments: vec![arg("t", "task"), arg(own, "u")],
            relations: vec![support("t", "o1"), support(own, "o2")],
        })
        .unwrap()
    }

    /// A change as a front end would hand it over: names by field, and its resolution.
    struct Fake {
        named: Vec<(String, String)>,
        labels: Vec<String>,
        added: (usize, usize),
        activate: Vec<String>,
    }

    impl Fake {
        fn activating(ids: &[&str]) -> Self {
            Fake {
                named: ids
                    .iter()
                    .enumerate()
                    .map(|(i, id)| (format!("activate[{i}]"), id.to_string()))
                    .collect(),
                labels: vec![],
                added: (0, 0),
                activate: ids.iter().map(|s| s.to_string()).collect(),
            }
        }
    }

    impl DirectChange for Fake {
        fn named(&self) -> Vec<(String, &str)> {
            self.named
                .iter()
                .map(|(f, id)| (f.clone(), id.as_str()))
                .collect()
        }
        fn label_keys(&self) -> Vec<&str> {
            self.labels.iter().map(String::as_str).collect()
        }
        fn added(&self) -> (usize, usize) {
            self.added
        }
        fn resolve(&self, session: &Session) -> Result<Resolved, Rejection> {
            let change = Change {
                activate: Some(self.activate.clone()),
                ..Change::default()
            };
            let next = session
                .apply(&change)
                .map_err(|e| Rejection::invalid("activate", e.to_string()))?;
            Ok(Resolved {
                change,
                actor: None,
                on_behalf_of: None,
                next,
            })
        }
    }

    fn membership(session_of_other: Session) -> Membership {
        Membership::of(
            "ix",
            "mine",
            BTreeMap::from([("other".to_string(), Arc::new(session_of_other))]),
        )
    }

    #[test]
    fn a_plain_change_resolves() {
        let s = Session::new(&template("f", "a"));
        let r = direct(
            &s,
            &Fake::activating(&["a"]),
            None,
            &SessionLimits::default(),
        )
        .unwrap();
        assert!(r.next.active_ids().contains(&"a".to_string()));
    }

    #[test]
    fn growth_is_counted_with_what_the_session_added_before() {
        let s = Session::new(&template("f", "a"));
        let limits = SessionLimits {
            max_added_arguments: 2,
            max_added_relations: 1,
        };
        let mut c = Fake::activating(&["a"]);
        c.added = (3, 0);
        let r = direct(&s, &c, None, &limits).unwrap_err();
        assert_eq!(r.kind, RejectKind::LimitExceeded);
        assert_eq!(r.field.as_deref(), Some("add_arguments"));
        assert_eq!(
            r.limit.as_ref().unwrap().name,
            "max_session_added_arguments"
        );
        c.added = (2, 2);
        let r = direct(&s, &c, None, &limits).unwrap_err();
        assert_eq!(r.field.as_deref(), Some("add_relations"));
        c.added = (2, 1);
        assert!(direct(&s, &c, None, &limits).is_ok());
    }

    #[test]
    fn a_feature_may_not_move_a_shared_observation_on_its_own() {
        let mine = Session::new(&template("f", "a"));
        let m = membership(Session::new(&template("g", "b")));
        // `t` is the other feature's too: refused by name before anything is resolved.
        let r = direct(
            &mine,
            &Fake::activating(&["a", "t"]),
            Some(&m),
            &SessionLimits::default(),
        )
        .unwrap_err();
        assert_eq!(r.kind, RejectKind::SharedObservation);
        assert_eq!(r.field.as_deref(), Some("activate[1]"));
        assert_eq!(r.argument.as_deref(), Some("t"));
        assert!(
            r.detail.contains("PATCH /v1/interactions/ix"),
            "{}",
            r.detail
        );
        // Its own argument changes directly.
        assert!(
            direct(
                &mine,
                &Fake::activating(&["a"]),
                Some(&m),
                &SessionLimits::default()
            )
            .is_ok()
        );
        // The link labels are the interaction's.
        let mut c = Fake::activating(&["a"]);
        c.labels = vec!["room".into(), "feature".into()];
        let r = direct(&mine, &c, Some(&m), &SessionLimits::default()).unwrap_err();
        assert_eq!(r.kind, RejectKind::InteractionLabel);
        assert_eq!(r.field.as_deref(), Some("labels.feature"));
    }

    #[test]
    fn the_shared_fact_check_sees_what_the_change_leads_to() {
        let mine = Session::new(&template("f", "a"));
        let other = Session::new(&template("g", "b"));
        let m = membership(other);
        // A result in which `t` is active here alone (as if derived through this session's own
        // arguments) is refused, naming the field that can move it without naming it.
        let after = mine
            .apply(&Change {
                activate: Some(vec!["t".into()]),
                ..Change::default()
            })
            .unwrap();
        let r = m.check_facts(&mine, "add_relations", &after).unwrap_err();
        assert_eq!(r.kind, RejectKind::SharedObservation);
        assert_eq!(r.field.as_deref(), Some("add_relations"));
        assert_eq!(r.argument.as_deref(), Some("t"));
        assert!(m.check_facts(&mine, "activate", &mine).is_ok());
        assert_eq!(m.erasure_refused().kind, RejectKind::InteractionFeature);
    }

    #[test]
    fn a_refusal_of_the_resolution_passes_unchanged() {
        let s = Session::new(&template("f", "a"));
        let r = direct(
            &s,
            &Fake::activating(&["zz"]),
            None,
            &SessionLimits::default(),
        )
        .unwrap_err();
        assert_eq!(r.field.as_deref(), Some("activate"));
    }
}
