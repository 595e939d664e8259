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
